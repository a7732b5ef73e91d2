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

/// How a frame's scene colours (linear HDR) are brought into the display's [0, 1]: clamped
/// (the default), or through a tone mapper.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ToneMap {
    /// Clamped to [0, 1], as every model was designed for.
    #[default]
    Off,
    /// Khronos PBR Neutral: base colours kept exact up to a knee, highlights compressed.
    Neutral,
}

impl ToneMap {
    /// A scene colour (linear) as the display receives it (linear, before the sRGB encoding).
    pub fn apply(self, c: glam::DVec3) -> glam::DVec3 {
        match self {
            ToneMap::Off => c,
            ToneMap::Neutral => pbr_neutral(c),
        }
    }
}

/// Khronos PBR Neutral (Khronos Group, github.com/KhronosGroup/ToneMapping, `PBR_Neutral`,
/// 2024): a toe that lifts nothing, identity up to a peak of 0.76, then the peak compressed
/// towards 1 and desaturated towards it; linear Rec. 709 in, [0, 1] out. The f64 twin of
/// frame.glsl's `display_color`.
pub fn pbr_neutral(c: glam::DVec3) -> glam::DVec3 {
    const START: f64 = 0.8 - 0.04;
    const DESATURATION: f64 = 0.15;
    let c = c.max(glam::DVec3::ZERO);
    let x = c.min_element();
    let c = c - glam::DVec3::splat(if x < 0.08 { x - 6.25 * x * x } else { 0.04 });
    let peak = c.max_element();
    if peak < START {
        return c;
    }
    let d = 1.0 - START;
    let new_peak = 1.0 - d * d / (peak + d - START);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c.lerp(glam::DVec3::splat(new_peak), g)
}

#[cfg(test)]
mod tone_tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn pbr_neutral_keeps_mid_tones_and_brings_highlights_under_one() {
        let mid = DVec3::new(0.5, 0.3, 0.2);
        assert!((pbr_neutral(mid) - (mid - DVec3::splat(0.04))).length() < 1e-12, "beyond the toe: an offset only");
        for v in [1.0, 4.0, 100.0, 1e6] {
            let out = pbr_neutral(DVec3::new(v, v * 0.5, 0.1));
            assert!(out.max_element() <= 1.0 && out.min_element() >= 0.0 && out.is_finite(), "{v}: {out}");
        }
        assert_eq!(pbr_neutral(DVec3::ZERO), DVec3::ZERO);
        assert!(pbr_neutral(DVec3::splat(2.0)).x > pbr_neutral(DVec3::splat(1.0)).x, "monotonic");
    }
}
