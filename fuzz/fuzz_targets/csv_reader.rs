//! The CLI's streaming CSV reader (crates/pose-cli/src/input.rs, included as is) on any bytes:
//! no panic; frames carry as many pixels as points and only finite numbers.
#![no_main]

#[path = "../../crates/pose-cli/src/error.rs"]
#[allow(dead_code)]
mod error;
#[path = "../../crates/pose-cli/src/input.rs"]
#[allow(dead_code)]
mod input;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let flags = data.first().copied().unwrap_or(0);
    let src: Box<dyn std::io::Read + Send> =
        Box::new(std::io::Cursor::new(data.get(1..).unwrap_or(&[]).to_vec()));
    let Ok(mut r) = input::FrameReader::from_reader("fuzz.csv", src, "frame", flags & 1 == 1, flags & 2 == 2)
    else {
        return;
    };
    for _ in 0..10_000 {
        match r.next_frame() {
            Ok(Some(f)) => {
                assert_eq!(f.points.len(), f.pixels.len());
                assert!(f.points.iter().all(|p| p.iter().all(|x| x.is_finite())));
                assert!(f.pixels.iter().all(|p| p.iter().all(|x| x.is_finite())));
            }
            _ => break,
        }
    }
});
