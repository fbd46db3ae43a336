//! pose-core's integration tests, one binary: every module below is what was once its own
//! `tests/*.rs` (each a separate binary that linked the crate and monomorphised the generic
//! solvers for f32 and f64 again, at the test profile's opt-level 2; CI builds the suite three
//! times: no features, every feature, aarch64). Run one module with
//! `cargo test -p pose-core --features alloc --test suite ransac::`.

mod common;

mod calib;
mod calib_models;
mod camera;
mod degenerate;
mod dlt;
mod fuzz_regressions;
mod lens_models;
mod lie;
mod peer_regressions;
mod posit;
mod ransac;
mod ransac_loop;
mod refine;
mod rotations;
mod scipy_reference;
mod sophus_cases;
mod subset;
mod toolkit;
mod track;
