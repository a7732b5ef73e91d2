//! sRGB encoding (IEC 61966-2-1): what an sRGB attachment stores for a linear colour, and back.

use glam::DVec3;

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse transfer function: the linear value of an sRGB-encoded one in [0, 1].
pub fn srgb_decode(encoded: f64) -> f64 {
    let c = encoded.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear colour to the 8-bit sRGB value an sRGB attachment stores.
pub fn to_srgb8(c: DVec3) -> [u8; 4] {
    let q = |x: f64| (srgb_encode(x) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}
