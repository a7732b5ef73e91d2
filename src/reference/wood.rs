//! Procedural wood in f64: the formulas of shaders-glsl/include/wood.glsl.

use super::noise::turbulence;
use crate::scene::material::Material;
use glam::DVec3;

/// Rises linearly over [0, 1 − fall), then falls back to 0 along a half cosine.
pub fn saw_sine(t: f64, fall: f64) -> f64 {
    let rise = 1.0 - fall;
    if t < rise {
        t / rise
    } else {
        0.5 + 0.5 * (std::f64::consts::PI * (t - rise) / fall).cos()
    }
}

/// The wood colour at an object-space point: rings around y, radius wobbled by turbulence.
pub fn wood_color(object_pos: DVec3, m: &Material) -> DVec3 {
    let p = object_pos * m.wood_frequency;
    let turb = turbulence(p.x, p.y, p.z, m.octaves);
    let r = (p.x * p.x + p.z * p.z).sqrt() * m.ring_scale + m.wobble * turb;
    let ring = saw_sine(r - r.floor(), m.ring_fall);
    DVec3::from(m.wood_light).lerp(DVec3::from(m.wood_dark), ring)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saw_is_continuous_and_bounded() {
        for fall in [0.1, 0.25, 0.5] {
            assert!(saw_sine(0.0, fall).abs() < 1e-12);
            assert!((saw_sine(1.0 - fall, fall) - 1.0).abs() < 1e-12);
            assert!(saw_sine(1.0 - 1e-12, fall) < 1e-6);
            for i in 0..100 {
                let v = saw_sine(i as f64 / 100.0, fall);
                assert!((0.0..=1.0).contains(&v));
            }
        }
    }

    #[test]
    fn rings_wobble() {
        // With wobble, points at equal radius get different ring phases.
        let m = Material { wobble: 0.8, ..Material::wooden("w") };
        let a = wood_color(DVec3::new(0.3, 0.1, 0.0), &m);
        let b = wood_color(DVec3::new(0.0, 0.7, 0.3), &m);
        assert!((a - b).length() > 1e-4);
    }
}
