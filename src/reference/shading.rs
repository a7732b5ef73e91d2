//! Blinn-Phong and Gooch in f64: the formulas of shaders-glsl/include/lighting.glsl.

use crate::common::settings::GoochParams;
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
        let (l, arriving) = light.arriving(pos);
        let ndl = n.dot(l);
        let lv = l + v;
        let h = lv / lv.dot(lv).max(1e-8).sqrt();
        let ndh = n.dot(h).max(0.0);
        let spec = if ndl > 0.0 { m.specular * norm * ndh.powf(shininess) } else { 0.0 };
        color += arriving * (kd * ndl.max(0.0) + DVec3::splat(spec));
    }
    color + DVec3::from(m.emissive)
}

/// Rec. 709 luminance of a linear colour: how much a light weighs in Gooch's tone.
pub fn luminance(c: DVec3) -> f64 {
    c.dot(DVec3::new(0.2126, 0.7152, 0.0722))
}

/// Gooch warm/cool with the correct weights and the RTR highlight. Gooch et al. 1998 define
/// one key light, t = (1 + n·l)/2; with several lights t is the luminance-weighted mean of
/// each light's t (the paper's with one light, never outside [cool, warm]) and each light
/// adds its highlight scaled by its luminance relative to the brightest. No light: cool.
/// The material's specular strength scales the highlight (clamped to [0, 1]); its emission
/// adds to the tone.
pub fn gooch(n: DVec3, v: DVec3, pos: DVec3, kd: DVec3, m: &Material, lights: &[Light], g: &GoochParams) -> DVec3 {
    gooch_shadowed(n, v, pos, kd, m, (lights, &[]), g)
}

/// [`gooch`] with each light's visibility past its shadow casters (`visible[i]`, 1 where
/// missing): a cast shadow scales the lit side's n·l — the tone goes towards the terminator's
/// as the light is hidden — and the highlight, not the light's weight (lighting.glsl's
/// `gooch`).
pub fn gooch_shadowed(
    n: DVec3,
    v: DVec3,
    pos: DVec3,
    kd: DVec3,
    m: &Material,
    (lights, visible): (&[Light], &[f64]),
    g: &GoochParams,
) -> DVec3 {
    let specular = m.specular;
    let (mut weighted_t, mut weight_sum, mut weight_max, mut highlight) = (0.0, 0.0, 0.0f64, 0.0f64);
    for (i, light) in lights.iter().enumerate() {
        let (l, arriving) = light.arriving(pos);
        let w = luminance(arriving).max(0.0);
        let ndl = n.dot(l);
        let shadow = visible.get(i).copied().unwrap_or(1.0);
        weighted_t += w * (1.0 + if ndl > 0.0 { shadow * ndl } else { ndl }) * 0.5;
        weight_sum += w;
        weight_max = weight_max.max(w);
        let r = n * (2.0 * ndl) - l;
        let s = if g.highlight && ndl > 0.0 { (100.0 * r.dot(v) - 97.0).clamp(0.0, 1.0) } else { 0.0 };
        highlight = highlight.max(s * w * shadow);
    }
    let t = if weight_sum > 0.0 { weighted_t / weight_sum } else { 0.0 };
    let cool = DVec3::new(0.0, 0.0, g.b) + kd * g.alpha;
    let warm = DVec3::new(g.y, g.y, 0.0) + kd * g.beta;
    let color = warm * t + cool * (1.0 - t);
    let s = if weight_max > 0.0 { highlight / weight_max } else { 0.0 };
    color.lerp(DVec3::from(g.highlight_color), s * specular.clamp(0.0, 1.0)) + DVec3::from(m.emissive)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::color::to_srgb8;
    use crate::scene::light::LightKind;

    /// A material of specular strength `s`.
    fn strength(s: f64) -> Material {
        Material { specular: s, ..Material::default() }
    }

    fn light(dir: DVec3) -> Light {
        Light { kind: LightKind::Directional, vector: dir, color: [1.0; 3], intensity: 1.0, ..Light::default() }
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

    /// A cast shadow moves the tone from the lit side's towards the terminator's in step with
    /// the light's visibility, and leaves the unlit side and the light's weight alone: with a
    /// second, unshadowed light the tone moves by the shadowed light's share only.
    #[test]
    fn a_cast_shadow_moves_the_gooch_tone_smoothly() {
        let g = GoochParams { highlight: false, ..GoochParams::default() };
        let kd = DVec3::splat(0.5);
        let (cool, warm) = (DVec3::new(0.0, 0.0, g.b) + kd * g.alpha, DVec3::new(g.y, g.y, 0.0) + kd * g.beta);
        let tone = |t: f64| warm * t + cool * (1.0 - t);
        let m = strength(1.0);
        let shade = |n: DVec3, lights: &[Light], visible: &[f64]| {
            gooch_shadowed(n, DVec3::Y, DVec3::ZERO, kd, &m, (lights, visible), &g)
        };
        let key = [light(DVec3::Y)];
        for v in [0.0, 0.25, 0.5, 1.0] {
            // n·l = 1: t = (1 + v) / 2.
            assert!((shade(DVec3::Y, &key, &[v]) - tone((1.0 + v) / 2.0)).length() < 1e-12, "visibility {v}");
            // Facing away (n·l = −1): the cool tone whatever the visibility.
            assert!((shade(-DVec3::Y, &key, &[v]) - cool).length() < 1e-12);
        }
        assert_eq!(shade(DVec3::Y, &key, &[1.0]), gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &m, &key, &g));
        let both = [light(DVec3::Y), light(DVec3::Y)];
        assert!((shade(DVec3::Y, &both, &[0.0, 1.0]) - tone(0.75)).length() < 1e-12, "half the weight hidden");
    }

    #[test]
    fn gooch_weights_sum_to_one() {
        let g = GoochParams { highlight: false, ..GoochParams::default() };
        let kd = DVec3::new(0.5, 0.5, 0.5);
        let lit = gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(1.0), &[light(DVec3::Y)], &g);
        let unlit = gooch(-DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(1.0), &[light(DVec3::Y)], &g);
        // n·l = 1 is pure warm, n·l = −1 pure cool.
        assert!((lit - (DVec3::new(g.y, g.y, 0.0) + kd * g.beta)).length() < 1e-12);
        assert!((unlit - (DVec3::new(0.0, 0.0, g.b) + kd * g.alpha)).length() < 1e-12);
    }

    #[test]
    fn gooch_highlight_scales_with_specular_and_a_matte_material_has_none() {
        let g = GoochParams::default();
        let kd = DVec3::splat(0.5);
        // n = v = l: r·v = 1, the full highlight.
        let at = |specular| gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(specular), &[light(DVec3::Y)], &g);
        let tone = gooch(
            DVec3::Y,
            DVec3::Y,
            DVec3::ZERO,
            kd,
            &strength(1.0),
            &[light(DVec3::Y)],
            &GoochParams { highlight: false, ..g.clone() },
        );
        assert!((at(0.0) - tone).length() < 1e-12, "specular 0: the tone alone");
        assert!((at(1.0) - DVec3::from(g.highlight_color)).length() < 1e-12, "specular 1: the highlight colour");
        assert!((at(0.5) - tone.lerp(DVec3::from(g.highlight_color), 0.5)).length() < 1e-12);
    }

    #[test]
    fn gooch_with_several_lights_is_the_weighted_tone_and_one_light_is_the_papers() {
        let g = GoochParams { highlight: false, ..GoochParams::default() };
        let kd = DVec3::splat(0.5);
        let (warm, cool) = (DVec3::new(g.y, g.y, 0.0) + kd * g.beta, DVec3::new(0.0, 0.0, g.b) + kd * g.alpha);
        // Intensity does not change a single light's tone (the paper has none).
        let dim = Light { intensity: 0.1, ..light(DVec3::Y) };
        assert!((gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(1.0), &[dim], &g) - warm).length() < 1e-12);
        // A light from above (t = 1) three times as bright as one from below (t = 0): t = 3/4.
        let above = Light { intensity: 0.75, ..light(DVec3::Y) };
        let below = Light { intensity: 0.25, ..light(-DVec3::Y) };
        let both = gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(1.0), &[above, below], &g);
        assert!((both - (warm * 0.75 + cool * 0.25)).length() < 1e-12, "{both}");
        // No light at all: the cool tone, not a NaN.
        assert!((gooch(DVec3::Y, DVec3::Y, DVec3::ZERO, kd, &strength(1.0), &[], &g) - cool).length() < 1e-12);
    }

    #[test]
    fn emission_adds_to_both_models_lit_or_not() {
        let glow = Material { emissive: [0.25, 0.5, 0.0], ..Material::default() };
        let (kd, g, l) = (DVec3::splat(0.5), GoochParams::default(), [light(DVec3::Y)]);
        for n in [DVec3::Y, -DVec3::Y] {
            let added = blinn_phong(n, DVec3::Y, DVec3::ZERO, kd, &glow, &l, false)
                - blinn_phong(n, DVec3::Y, DVec3::ZERO, kd, &Material::default(), &l, false);
            assert!((added - DVec3::new(0.25, 0.5, 0.0)).length() < 1e-12, "{added}");
            let added = gooch(n, DVec3::Y, DVec3::ZERO, kd, &glow, &l, &g)
                - gooch(n, DVec3::Y, DVec3::ZERO, kd, &Material::default(), &l, &g);
            assert!((added - DVec3::new(0.25, 0.5, 0.0)).length() < 1e-12, "{added}");
        }
    }

    #[test]
    fn srgb_round_trip_points() {
        assert_eq!(to_srgb8(DVec3::ZERO)[0], 0);
        assert_eq!(to_srgb8(DVec3::ONE)[0], 255);
        assert_eq!(to_srgb8(DVec3::splat(0.5))[0], 188);
    }
}
