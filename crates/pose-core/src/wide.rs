//! The hot loops' AVX2 copies on x86-64 with `std`, chosen at run time by the CPU.
//!
//! A loop over lanes of four f64 (or eight f32) sums is two SSE2 registers in the baseline
//! build and one AVX2 register in its copy. The two give the same bits: Rust never contracts
//! `a * b + c` into a fused multiply-add, so only the registers' width differs (the solver's
//! test `wide_pass_is_bitwise_the_baseline`, and `wide_lanes_are_bitwise_the_baseline` for the
//! pixel path). Without `std`, or on another architecture, [`run`] is the closure itself: the
//! firmware builds compile one copy, as before.

/// Whether this CPU runs the AVX2 copies (`POSEKIT_NO_AVX2` set turns them off, for measuring,
/// and for valgrind, which does not count their instructions). `is_x86_feature_detected!`
/// caches its own answer; the environment variable is read once.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
pub(crate) fn enabled() -> bool {
    use core::sync::atomic::{AtomicU8, Ordering};
    static WIDE: AtomicU8 = AtomicU8::new(0);
    match WIDE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let yes = std::is_x86_feature_detected!("avx2") && std::env::var_os("POSEKIT_NO_AVX2").is_none();
            WIDE.store(if yes { 1 } else { 2 }, Ordering::Relaxed);
            yes
        }
    }
}

/// `f()`, compiled for AVX2 where [`enabled`]. `f` and what it calls must be inlined into the
/// copy for it to gain anything (the lane functions are `#[inline(always)]`).
#[inline(always)]
pub(crate) fn run<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if enabled() {
        // SAFETY: the CPU has AVX2 (checked at run time just above), all the copy asks for.
        #[allow(unsafe_code)]
        return unsafe { run_avx2(f) };
    }
    f()
}

/// The AVX2 copy itself (the bitwise tests call it directly against the baseline).
#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx,avx2")]
pub(crate) fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(all(test, feature = "std", target_arch = "x86_64"))]
mod tests {
    use super::run_avx2;
    use crate::camera::{BrownConrady, Camera, Distortion, FullOpenCv, Intrinsics};
    use crate::rng::Rng;
    use crate::{Real, Rotation, Se3};
    use alloc::vec::Vec;
    use nalgebra::{Vector2, Vector3};

    /// The pixel path's AVX2 copies give the baseline's bits: the acceptance sums through every
    /// lens and both undistortions in lanes, for every lane remainder, in both types (where the
    /// CPU has AVX2; else the test says so and checks nothing).
    fn wide_lanes_are_bitwise_the_baseline_for<T: Real>() {
        if !std::is_x86_feature_detected!("avx2") {
            std::eprintln!("skipping: no AVX2 on this CPU");
            return;
        }
        let l = |x: f64| T::lit(x);
        let mut rng = Rng::new(21);
        let k = Intrinsics::with_skew(l(810.0), l(790.0), l(320.0), l(240.0), l(0.5)).unwrap();
        let radial = BrownConrady::new(l(-0.25), l(0.1), l(0.0), l(0.0), l(0.01)).unwrap();
        let full = FullOpenCv::from_opencv(
            &[
                -0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01,
                -0.015,
            ]
            .map(l),
        )
        .unwrap();
        let pose = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(l(0.1), l(-0.2), l(0.05))).unwrap(),
            Vector3::new(l(0.1), l(0.0), l(5.0)),
        );
        let bits = |v: &[T]| v.iter().map(|x| x.to_f64().to_bits()).collect::<Vec<u64>>();
        for n in [1usize, 7, 8, 9, 17, 64, 131] {
            let pts: Vec<Vector3<T>> = (0..n)
                .map(|_| {
                    Vector3::new(
                        rng.range(l(-1.0), l(1.0)),
                        rng.range(l(-1.0), l(1.0)),
                        rng.range(l(-1.0), l(1.0)),
                    )
                })
                .collect();
            let px: Vec<Vector2<T>> = (0..n)
                .map(|_| Vector2::new(rng.range(l(0.0), l(640.0)), rng.range(l(0.0), l(480.0))))
                .collect();
            for d in [Distortion::None, Distortion::BrownConrady(radial), Distortion::FullOpenCv(full)] {
                let cam = Camera::new(k, d);
                let base = crate::solve::lane_sums_lenses(&cam, &pose, &pts, &px);
                // SAFETY: AVX2 checked above.
                #[allow(unsafe_code)]
                let wide = unsafe {
                    run_avx2(
                        #[inline(always)]
                        || crate::solve::lane_sums_lenses(&cam, &pose, &pts, &px),
                    )
                };
                let flat = |s: Option<(T, T)>| s.map(|(a, b)| bits(&[a, b]));
                assert_eq!(flat(base), flat(wide), "{d:?}, N = {n}");
                assert!(base.is_some());
            }
            // Distorted normalized points, some far out (the lanes' fallback to one point).
            let m: Vec<Vector2<T>> = (0..n)
                .map(|i| Vector2::new(l(0.05 * (i % 13) as f64 - 0.3), l(0.04 * (i % 7) as f64 - 0.12)))
                .collect();
            for lanes in [0, 1] {
                let d: Vec<Vector2<T>> =
                    m.iter().map(|x| if lanes == 0 { radial.distort(x) } else { full.distort(x) }).collect();
                let tol = l(1e-3) * T::EPS.fsqrt();
                let run = |out: &mut [Vector2<T>]| {
                    if lanes == 0 {
                        radial.radial_lanes(&d, tol, out)
                    } else {
                        full.lanes(&d, tol, out)
                    }
                };
                let (mut a, mut b) = (alloc::vec![Vector2::zeros(); n], alloc::vec![Vector2::zeros(); n]);
                run(&mut a).unwrap();
                // SAFETY: AVX2 checked above.
                #[allow(unsafe_code)]
                unsafe {
                    run_avx2(
                        #[inline(always)]
                        || run(&mut b),
                    )
                }
                .unwrap();
                let flat = |v: &[Vector2<T>]| bits(&v.iter().flat_map(|p| [p.x, p.y]).collect::<Vec<T>>());
                assert_eq!(flat(&a), flat(&b), "lanes {lanes}, N = {n}");
            }
        }
    }

    #[test]
    fn wide_lanes_are_bitwise_the_baseline() {
        wide_lanes_are_bitwise_the_baseline_for::<f64>();
        wide_lanes_are_bitwise_the_baseline_for::<f32>();
    }
}
