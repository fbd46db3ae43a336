#![no_std]
#![no_main]
use panic_semihosting as _;
#[cortex_m_rt::entry]
fn main() -> ! {
    posekit_firmware_m4::exit(true)
}
