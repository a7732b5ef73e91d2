//! Blinn-Phong and Gooch in f64: the formulas of shaders-glsl/include/lighting.glsl.

use crate::render::settings::GoochParams;
use crate::scene::light::Light;
use crate::scene::material::Material;
use glam::DVec3;

/// Ambient + Σ lights (diffuse + specular with the halfway vector), every failure mode guarded
/// as in the shader: specular gated on n·l > 0, h safe at l = −v, pow base and exponent clamped.
pub fn blinn_phong(
    n: DVec3,
    v: DVec3,
    pos: DVec3,
    kd: DVec3,
    m: &Material,
    lights: &[Light],
    energy_normalized: bool,
) -> DVec3 {
    let mut color = kd * m.ambient;
    let shininess = m.shininess.max(1e-4);
    let norm = if energy_normalized { (shininess + 8.0) / (8.0 * std::f64::consts::PI) } else { 1.0 };
    for light in lights {
        let l = light.direction_from(pos);
        let ndl = n.dot(l);
        let lv = l + v;
        let h = lv / lv.dot(lv).max(1e-8).sqrt();
        let ndh = n.dot(h).max(0.0);
        let spec = if ndl > 0.0 { m.specular * norm * ndh.powf(shininess) } else { 0.0 };
        color += light.radiance() * (kd * ndl.max(0.0) + DVec3::splat(spec));
    }
    color
}

/// Gooch warm/cool with the correct weights and the RTR highlight, lit by the key light.
pub fn gooch(n: DVec3, v: DVec3, pos: DVec3, kd: DVec3, key: &Light, g: &GoochParams) -> DVec3 {
    let l = key.direction_from(pos);
    let ndl = n.dot(l);
    let t = (1.0 + ndl) * 0.5;
    let cool = DVec3::new(0.0, 0.0, g.b) + kd * g.alpha;
    let warm = DVec3::new(g.y, g.y, 0.0) + kd * g.beta;
    let color = warm * t + cool * (1.0 - t);
    let r = n * (2.0 * ndl) - l;
    let s = if g.highlight && ndl > 0.0 { (100.0 * r.dot(v) - 97.0).clamp(0.0, 1.0) } else { 0.0 };
    color.lerp(DVec3::from(g.highlight_color), s)
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear colour to the 8-bit sRGB value an sRGB attachment stores.
pub fn to_srgb8(c: DVec3) -> [u8; 4] {
    let q = |x: f64| (srgb_encode(x) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::light::LightKind;

    fn light(dir: DVec3) -> Light {
        Light { kind: LightKind::Directional, vector: dir, color: [1.0; 3], intensity: 1.0 }
    }

    #[test]
    fn no_specular_leak_behind_the_surface_and_no_nan_at_l_equals_minus_v() {
        let m = Material { ambient: 0.0, shininess: 0.0, ..Material::default() };
        let n = DVec3::Y;
        // Light slightly below the horizon, viewer such that n·h > 0: no specular allowed.
        let c = blinn_phong(
            n,
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::ZERO,
            DVec3::ONE,
            &m,
            &[light(DVec3::new(1.0, -0.1, 0.0))],
            false,
        );
        assert_eq!(c, DVec3::ZERO);
        // l = −v.
        let c = blinn_phong(n, DVec3::new(0.0, -1.0, 0.0), DVec3::ZERO, DVec3::ONE, &m, &[light(DVec3::Y)], false);
        assert!(c.is_finite());
        for s in [0.0, 1e-9, 1.0, 1e4] {
            let m = Material { shininess: s, ..Material::default() };
            assert!(blinn_phong(n, n, DVec3::ZERO, DVec3::ONE, &m, &[light(DVec3::Y)], true).is_finite());
        }
    }

    #[test]
    fn gooch_weights_sum_to_one() {
        let g = GoochParams { highlight: false, ..GoochParams::default() };
        let kd = DVec3::new(0.5, 0.5, 0.5);
        let lit = gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &light(DVec3::Y), &g);
        let unlit = gooch(-DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &light(DVec3::Y), &g);
        // n·l = 1 is pure warm, n·l = −1 pure cool.
        assert!((lit - (DVec3::new(g.y, g.y, 0.0) + kd * g.beta)).length() < 1e-12);
        assert!((unlit - (DVec3::new(0.0, 0.0, g.b) + kd * g.alpha)).length() < 1e-12);
    }

    #[test]
    fn srgb_round_trip_points() {
        assert_eq!(to_srgb8(DVec3::ZERO)[0], 0);
        assert_eq!(to_srgb8(DVec3::ONE)[0], 255);
        assert_eq!(to_srgb8(DVec3::splat(0.5))[0], 188);
    }
}
