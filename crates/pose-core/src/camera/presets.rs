//! The thesis' device calibrations (thesis 1.5), exactly as printed. The thesis calibrated
//! without distortion ("La distorsion radial no se tomo en cuenta"), so the presets have none.
//! The iPad 2 at 480x360 is the 960x720 calibration halved, as the thesis did (1.5.3), with
//! the values rounded as it prints them.

use super::{Camera, Distortion, Intrinsics};
use crate::{Error, Real, Result};

/// One calibration of the thesis.
///
/// ```
/// use pose_core::camera::presets::PRESETS;
/// let ipad = PRESETS.iter().find(|p| p.name == "ipad-2").unwrap();
/// assert_eq!((ipad.width, ipad.height) > (0, 0), true);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Device name as [`preset`] looks it up.
    pub name: &'static str,
    /// Device, as the thesis names it.
    pub device: &'static str,
    /// Image width of the calibration, pixels.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// `fx, fy, cx, cy` as printed (skew is zero in every calibration).
    pub k: [f64; 4],
    /// Thesis section.
    pub source: &'static str,
}

/// Every preset as `name@WIDTHxHEIGHT`, in [`PRESETS`]' order (what [`Error::UnknownPreset`]
/// lists; a test keeps it equal to the table).
///
/// ```
/// use pose_core::camera::presets::NAMES;
/// assert!(NAMES.starts_with("ipod-touch-4@640x480"));
/// ```
pub const NAMES: &str =
    "ipod-touch-4@640x480 ipod-touch-4@960x720 iphone-4@640x480 iphone-4@352x288 ipad-2@960x720 ipad-2@480x360";

/// Every calibration in the thesis.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "ipod-touch-4",
        device: "iPod Touch 4th generation",
        width: 640,
        height: 480,
        k: [746.36170, 745.43429, 292.80331, 217.56288],
        source: "thesis 1.5.1",
    },
    Preset {
        name: "ipod-touch-4",
        device: "iPod Touch 4th generation",
        width: 960,
        height: 720,
        k: [1154.46114, 1152.02675, 473.51550, 418.95929],
        source: "thesis 1.5.1",
    },
    Preset {
        name: "iphone-4",
        device: "iPhone 4",
        width: 640,
        height: 480,
        k: [621.54488, 617.33033, 345.63801, 235.04564],
        source: "thesis 1.5.2",
    },
    Preset {
        name: "iphone-4",
        device: "iPhone 4",
        width: 352,
        height: 288,
        k: [355.72881, 348.80501, 222.56769, 139.91097],
        source: "thesis 1.5.2",
    },
    Preset {
        name: "ipad-2",
        device: "iPad 2",
        width: 960,
        height: 720,
        k: [1178.28066, 1161.50785, 410.22957, 331.82398],
        source: "thesis 1.5.3",
    },
    Preset {
        name: "ipad-2",
        device: "iPad 2",
        width: 480,
        height: 360,
        k: [589.141, 580.754, 205.115, 165.912],
        source: "thesis 1.5.3 (960x720 halved)",
    },
];

impl Preset {
    /// The camera of this calibration.
    ///
    /// ```
    /// use pose_core::camera::presets::PRESETS;
    /// let cam = PRESETS[0].camera::<f64>();
    /// assert_eq!(cam.size, Some((PRESETS[0].width, PRESETS[0].height)));
    /// assert_eq!(cam.intrinsics.fx, PRESETS[0].k[0]);
    /// ```
    pub fn camera<T: Real>(&self) -> Camera<T> {
        let [fx, fy, cx, cy] = self.k.map(T::lit);
        Camera {
            intrinsics: Intrinsics { fx, fy, cx, cy, skew: T::zero() },
            distortion: Distortion::None,
            size: Some((self.width, self.height)),
        }
    }
}

/// The camera of a device at a resolution. Without a resolution, the device's first
/// calibration. At a resolution the thesis did not calibrate, the calibration of the same
/// aspect ratio nearest in size is scaled (thesis 1.5.3); with none of that aspect ratio,
/// [`Error::UnknownPreset`], whose message lists every preset. Names are matched ignoring
/// case, spaces and underscores (`"iPad 2"`, `"ipad_2"`).
///
/// ```
/// use pose_core::camera::presets::preset;
/// let c = preset::<f64>("ipad-2", Some((480, 360))).unwrap();
/// assert_eq!(c.intrinsics.fx, 589.141);
/// let big = preset::<f64>("iPad 2", Some((1920, 1440))).unwrap(); // scaled from 960x720
/// assert!((big.intrinsics.fx - 2356.56132).abs() < 1e-9);
/// let err = preset::<f64>("ipad-3", None).unwrap_err();
/// assert!(err.to_string().contains("iphone-4@352x288"));
/// ```
pub fn preset<T: Real>(name: &str, size: Option<(u32, u32)>) -> Result<Camera<T>> {
    let mut key = [0u8; 32];
    let mut n = 0;
    for c in name.bytes() {
        if c == b' ' || c == b'_' || c == b'-' {
            continue;
        }
        if n == key.len() {
            return Err(Error::UnknownPreset { known: NAMES });
        }
        key[n] = c.to_ascii_lowercase();
        n += 1;
    }
    let matches = |p: &&Preset| {
        let mut m = 0;
        for c in p.name.bytes().filter(|c| *c != b'-') {
            if m >= n || key[m] != c {
                return false;
            }
            m += 1;
        }
        m == n
    };
    let mut device = PRESETS.iter().filter(matches).peekable();
    let first = *device.peek().ok_or(Error::UnknownPreset { known: NAMES })?;
    let Some((w, h)) = size else {
        return Ok(first.camera());
    };
    if w == 0 || h == 0 {
        return Err(Error::InvalidArgument {
            what: "image size",
            reason: "width and height must be positive",
        });
    }
    let mut best: Option<(&Preset, f64)> = None;
    for p in device {
        if p.width == w && p.height == h {
            return Ok(p.camera());
        }
        // Same aspect ratio: w / h = p.width / p.height exactly.
        if (w as u64) * (p.height as u64) == (h as u64) * (p.width as u64) {
            let ratio = w as f64 / p.width as f64;
            let dist = if ratio > 1.0 { ratio } else { 1.0 / ratio };
            if best.is_none_or(|(_, d)| dist < d) {
                best = Some((p, dist));
            }
        }
    }
    let (p, _) = best.ok_or(Error::UnknownPreset { known: NAMES })?;
    let s = T::lit(w as f64 / p.width as f64);
    let mut cam = p.camera::<T>().scaled(s, s)?;
    cam.size = Some((w, h));
    Ok(cam)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::string::String;
    use std::vec::Vec;

    #[test]
    fn names_list_the_table() {
        let listed: Vec<String> =
            super::PRESETS.iter().map(|p| std::format!("{}@{}x{}", p.name, p.width, p.height)).collect();
        assert_eq!(super::NAMES, listed.join(" "));
    }
}
