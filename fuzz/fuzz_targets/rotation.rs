//! The rotation constructors and conversions from any numbers: no panic; every `Ok` is a
//! finite rotation (orthonormal to the type's tolerance), and the Euler decomposition of any
//! rotation in any sequence recomposes to it. Then the toolkit on those rotations and
//! fuzzed weights, parameters and vectors: means, slerp/nlerp, the spline, SE(3) interpolation,
//! align_vectors and every Jacobian; every `Ok` finite.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use nalgebra::Matrix3;
use pose_core::lie::{self, Side};
use pose_core::register::align_vectors;
use pose_core::rotation::interp::{catmull_rom, Keyframes};
use pose_core::rotation::mean::{chordal_mean, geodesic_mean};
use pose_core::{EulerSequence, Real, Rotation, Se3, UnitQuaternion};

fn check<T: Real>(r: &Rotation<T>, what: &str) {
    let m = r.matrix();
    assert!(m.iter().all(|x| x.finite()), "{what}: {m}");
    let e = (m.transpose() * m - Matrix3::identity()).amax();
    assert!(e <= T::lit(64.0) * T::EPS, "{what}: not orthonormal: {e}");
}

fn run<T: Real>(u: &mut Unstructured) -> arbitrary::Result<()> {
    let v = common::v3::<T>(u)?;
    let mut rots = vec![];
    if let Ok(r) = Rotation::from_rotation_vector(&v) {
        rots.push((r, "from_rotation_vector"));
    }
    if let Ok(r) = Rotation::from_axis_angle(&v, common::num(u)?) {
        rots.push((r, "from_axis_angle"));
    }
    if let Ok(q) = UnitQuaternion::try_new(common::num(u)?, common::num(u)?, common::num(u)?, common::num(u)?)
    {
        rots.push((Rotation::from(q), "UnitQuaternion::try_new"));
    }
    if let Ok(q) =
        UnitQuaternion::normalize(common::num(u)?, common::num(u)?, common::num(u)?, common::num(u)?)
    {
        rots.push((Rotation::from(q), "UnitQuaternion::normalize"));
    }
    let m = Matrix3::from_fn(|_, _| common::num::<T>(u).unwrap_or(T::zero()));
    if let Ok(r) = Rotation::project(&m) {
        rots.push((r, "project"));
    }
    if let Ok(r) = Rotation::try_from_matrix(&m) {
        rots.push((r, "try_from_matrix"));
    }
    let names: [&[u8; 3]; 4] = [b"ZYX", b"xyz", b"ZXZ", b"yzy"];
    let name = core::str::from_utf8(names[u.choose_index(4)?]).unwrap_or("ZYX");
    let seq = EulerSequence::parse(name).expect("valid sequence");
    if let Ok(r) = Rotation::from_euler(seq, [common::num(u)?, common::num(u)?, common::num(u)?]) {
        rots.push((r, "from_euler"));
    }
    for (r, what) in &rots {
        check(r, what);
        let log = r.log();
        assert!(log.iter().all(|x| x.finite()));
        let d = r.to_euler(seq);
        for s in d.solutions {
            assert!(s.iter().all(|x| x.finite()), "{s:?}");
            let back = Rotation::from_euler(seq, s).expect("finite angles");
            assert!(
                back.angle_to(r) <= T::lit(1e3) * T::EPS.fsqrt().max(T::EPS * T::lit(1e4)),
                "{what} {name}: {s:?}"
            );
        }
    }
    toolkit(u, &rots.iter().map(|(r, _)| *r).collect::<Vec<_>>())
}

fn finite<T: Real>(xs: &[T], what: &str) {
    assert!(xs.iter().all(|x| x.finite()), "{what}: {xs:?}");
}

fn toolkit<T: Real>(u: &mut Unstructured, rots: &[Rotation<T>]) -> arbitrary::Result<()> {
    let weights: Vec<T> = rots.iter().map(|_| common::num(u).unwrap_or(T::one())).collect();
    for w in [None, Some(&weights[..])] {
        if let Ok(m) = chordal_mean(rots, w) {
            check(&m, "chordal_mean");
        }
        if let Ok(m) = geodesic_mean(rots, w) {
            check(&m, "geodesic_mean");
        }
    }
    let t: T = common::num(u)?;
    if let [a, b, ..] = rots {
        if let Ok(r) = a.slerp(b, t) {
            check(&r, "slerp");
        }
        if let Ok(r) = a.nlerp(b, t) {
            check(&r, "nlerp");
        }
        let (ta, tb) = (Se3::new(*a, common::v3(u)?), Se3::new(*b, common::v3(u)?));
        if let Ok(m) = ta.interpolate(&tb, t) {
            check(&m.rotation, "interpolate");
            finite(m.translation.as_slice(), "interpolate");
        }
        if let Ok((ja, jb)) = lie::se3_compose_jacobians(&ta, &tb, Side::Right) {
            finite(ja.as_slice(), "compose");
            finite(jb.as_slice(), "compose");
        }
        if let Ok(j) = lie::se3_log_jacobian(&ta, Side::Left) {
            finite(j.as_slice(), "se3 log");
        }
        if let Ok(j) = lie::se3_inverse_jacobian(&tb, Side::Left) {
            finite(j.as_slice(), "se3 inverse");
        }
        if let Ok((jt, jp)) = lie::se3_act_jacobians(&ta, &common::v3(u)?, Side::Right) {
            finite(jt.as_slice(), "se3 act");
            finite(jp.as_slice(), "se3 act");
        }
    }
    if let Ok(r) = catmull_rom(rots, t) {
        check(&r, "catmull_rom");
    }
    let times: Vec<T> = rots.iter().map(|_| common::num(u).unwrap_or(T::zero())).collect();
    if let Ok(k) = Keyframes::new(&times, rots) {
        if let Ok(r) = k.slerp(t) {
            check(&r, "Keyframes::slerp");
        }
    }
    let w = common::v3::<T>(u)?;
    let xi = nalgebra::Vector6::new(common::num(u)?, common::num(u)?, common::num(u)?, w.x, w.y, w.z);
    for side in [Side::Left, Side::Right] {
        if let Ok(j) = lie::so3_exp_jacobian(&w, side) {
            finite(j.as_slice(), "so3 exp");
        }
        if let Ok(j) = lie::se3_exp_jacobian(&xi, side) {
            finite(j.as_slice(), "se3 exp");
        }
        if let Ok(t) = lie::se3_perturb(&Se3::identity(), &xi, side) {
            check(&t.rotation, "se3_perturb");
        }
    }
    for r in rots {
        if let Ok(j) = lie::so3_log_jacobian(r, Side::Right) {
            finite(j.as_slice(), "so3 log");
        }
        if let Ok((jr, _)) = lie::so3_act_jacobians(r, &w, Side::Left) {
            finite(jr.as_slice(), "so3 act");
        }
    }
    // Wahba on up to 8 fuzzed pairs.
    let n = u.int_in_range(0..=8)?;
    let (mut a, mut b, mut ws) = (vec![], vec![], vec![]);
    for _ in 0..n {
        a.push(common::v3::<T>(u)?);
        b.push(common::v3::<T>(u)?);
        ws.push(common::num::<T>(u)?);
    }
    for w in [None, Some(&ws[..])] {
        if let Ok((r, rssd)) = align_vectors(&a, &b, w) {
            check(&r, "align_vectors");
            assert!(rssd.finite() && rssd >= T::zero(), "rssd {rssd}");
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
