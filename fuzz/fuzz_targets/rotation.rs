//! The rotation constructors and conversions from any numbers: no panic; every `Ok` is a
//! finite rotation (orthonormal to the type's tolerance), and the Euler decomposition of any
//! rotation in any sequence recomposes to it.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use nalgebra::Matrix3;
use pose_core::{EulerSequence, Real, Rotation, UnitQuaternion};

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
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
