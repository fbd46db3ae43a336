//! Every pose entry point from pixels (what Python's `solve_pnp`, `solve_pnp_planar`,
//! `softposit`, `register_3d3d` and `initial=`, and the CLI's `solve` and `track` call), from
//! any numbers: no panic; an `Ok` is finite and its RMS is what its pose gives.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use pose_core::refine::Options;
use pose_core::register::register_3d3d;
use pose_core::solve::{
    refine_pnp_pixels, softposit_pixels, solve_planar_pixels, solve_pnp_pixels, track_step, Method,
};
use pose_core::{Real, Rotation, Se3};

fn run<T: Real>(u: &mut Unstructured) -> arbitrary::Result<()> {
    let method = Method::ALL[u.choose_index(Method::ALL.len())?];
    let Some(cam) = common::camera::<T>(u)? else { return Ok(()) };
    let (p, q) = common::pairs::<T>(u, 40)?;
    let mut o = Options::default();
    o.max_iterations = u.int_in_range(0..=60)?;
    let pose = |u: &mut Unstructured| -> arbitrary::Result<Option<Se3<T>>> {
        let Ok(r) = Rotation::from_rotation_vector(&common::v3::<T>(u)?) else { return Ok(None) };
        Ok(Some(Se3::new(r, common::v3::<T>(u)?)))
    };
    match u.int_in_range(0..=5)? {
        0 => {
            if let Ok(e) = solve_pnp_pixels(&p, &q, &cam, method, &o) {
                common::check_estimate(&cam, &e, &p, &q);
            }
        }
        1 => {
            if let Ok(both) = solve_planar_pixels(&p, &q, &cam, &o) {
                for e in both {
                    common::check_estimate(&cam, &e, &p, &q);
                }
            }
        }
        2 => {
            let Some(start) = pose(u)? else { return Ok(()) };
            if let Ok(e) = refine_pnp_pixels(&p, &q, &cam, &start, &o) {
                common::check_estimate(&cam, &e, &p, &q);
            }
        }
        3 => {
            // SoftPOSIT's cost is K x M per iteration: keep the sets small.
            let (p, q) = (&p[..p.len().min(10)], &q[..q.len().min(10)]);
            let starts: Vec<Se3<T>> =
                (0..u.int_in_range(0..=2)?).filter_map(|_| pose(u).ok().flatten()).collect();
            if let Ok((e, matched)) = softposit_pixels(p, q, &cam, &starts) {
                assert_eq!(matched.len(), q.len());
                let (pi, qi): (Vec<_>, Vec<_>) =
                    matched.iter().zip(q).filter_map(|(m, px)| m.map(|i| (p[i], *px))).unzip();
                common::check_estimate(&cam, &e, &pi, &qi);
            }
        }
        4 => {
            let previous = pose(u)?;
            if let Ok((e, _)) = track_step(&p, &q, &cam, previous.as_ref(), method, &o, common::num(u)?) {
                common::check_estimate(&cam, &e, &p, &q);
            }
        }
        _ => {
            let target: Vec<_> = p.iter().map(|_| common::v3::<T>(u)).collect::<arbitrary::Result<_>>()?;
            if let Ok(t) = register_3d3d(&p, &target, None) {
                assert!(t.to_matrix().iter().all(|x| x.finite()), "register_3d3d: {t:?}");
            }
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
