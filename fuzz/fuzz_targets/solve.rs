//! Every pose method of the contract (what Python's `solve_pnp` and the CLI call), from any
//! numbers: no panic; an `Ok` is finite and its RMS is what its pose gives.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use pose_core::refine::Options;
use pose_core::solve::{solve_pnp_pixels, Method, METHOD_NAMES};
use pose_core::Real;

fn run<T: Real>(u: &mut Unstructured) -> arbitrary::Result<()> {
    let method =
        Method::parse(METHOD_NAMES[u.choose_index(METHOD_NAMES.len())?]).expect("contract names parse");
    let Some(cam) = common::camera::<T>(u)? else { return Ok(()) };
    let (p, q) = common::pairs::<T>(u, 40)?;
    let mut o = Options::default();
    o.max_iterations = u.int_in_range(0..=60)?;
    if let Ok(e) = solve_pnp_pixels(&p, &q, &cam, method, &o) {
        common::check_estimate(&cam, &e, &p, &q);
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
