//! Light from an environment in f64, integrated: what the split sum and the irradiance map
//! of lighting.glsl approximate. At a point of normal n seen along v, the PBR model reflects
//! ∫ L(l) f(v, l) (n·l) dl of the environment's radiance L — the glTF BRDF of `brdf`, its lobe
//! scaled by the energy compensation as for a light — and Blinn-Phong's ambient light is the
//! cosine-weighted mean radiance ∫ L(l) (n·l) dl / π. Both on stratified grids: the Lambert
//! part over cosine-weighted directions, the lobe over half vectors drawn from GGX's D (n·h),
//! `k` × 4k of each (their error: `tests/environment.rs` measures it against a finer grid).

use super::brdf::{fresnel, ggx_half_vector, visibility};
use crate::common::environment::EnvironmentLight;
use glam::DVec3;
use std::f64::consts::PI;

/// Samples per axis of the grids the reference integrates with (k × 4k directions each).
pub const SAMPLES: usize = 12;

/// An orthonormal frame (t, b, n) around unit `n` (Duff et al. 2017).
pub fn orthonormal(n: DVec3) -> (DVec3, DVec3) {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// Point `i` of a `k` × 4k stratified grid of the unit square, its azimuths (the second
/// coordinate) turned by `jitter.1` of a column, so that rays averaged together sample
/// different directions; the first coordinate stays at its strata's midpoints (shifted, a
/// half vector drawn next to the horizon weighs without bound).
fn grid(i: usize, k: usize, jitter: (f64, f64)) -> (f64, f64) {
    let (a, c) = (i / (4 * k), i % (4 * k));
    ((a as f64 + 0.5) / k as f64, ((c as f64 + 0.5 + jitter.1) / (4 * k) as f64).fract())
}

/// The cosine-weighted directions of a `k` × 4k grid around `n`.
fn cosine_directions(n: DVec3, k: usize, jitter: (f64, f64)) -> impl Iterator<Item = DVec3> {
    let (t, b) = orthonormal(n);
    (0..k * 4 * k).map(move |i| {
        let (u1, u2) = grid(i, k, jitter);
        let (r, phi) = (u1.sqrt(), 2.0 * PI * u2);
        t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()
    })
}

/// How a point's integrals are sampled: `k` × 4k grids shifted by `jitter`.
#[derive(Clone, Copy, Debug)]
pub struct Sampling {
    pub k: usize,
    pub jitter: (f64, f64),
}

/// The cosine-weighted mean radiance around `n`: irradiance / π.
pub fn irradiance(n: DVec3, light: &EnvironmentLight, s: Sampling) -> DVec3 {
    let k = s.k;
    let sum: DVec3 = cosine_directions(n, k, s.jitter).map(|l| light.radiance(l)).sum();
    sum / (4 * k * k) as f64
}

/// ∫ L(l) f(v, l) (n·l) dl for the glTF BRDF of `base`, `metallic` and `a2`, its lobe scaled by
/// `compensation` (`brdf::compensation`), at unit normal `n` and view `v` (n·v > 0).
#[allow(clippy::too_many_arguments)]
pub fn pbr(
    n: DVec3,
    v: DVec3,
    base: DVec3,
    metallic: f64,
    a2: f64,
    compensation: DVec3,
    light: &EnvironmentLight,
    s: Sampling,
) -> DVec3 {
    let k = s.k;
    let f0 = DVec3::splat(0.04).lerp(base, metallic);
    let count = (4 * k * k) as f64;
    let mut diffuse = DVec3::ZERO;
    for l in cosine_directions(n, k, s.jitter) {
        let h = (l + v).normalize_or_zero();
        diffuse += (DVec3::ONE - fresnel(f0, v.dot(h).abs())) * light.radiance(l);
    }
    let (t, b) = orthonormal(n);
    let ndv = n.dot(v).max(1e-4);
    let mut specular = DVec3::ZERO;
    for i in 0..k * 4 * k {
        let (u1, u2) = grid(i, k, s.jitter);
        let hl = ggx_half_vector(u1, u2, a2);
        let h = t * hl.x + b * hl.y + n * hl.z;
        let vdh = v.dot(h);
        let l = h * (2.0 * vdh) - v;
        let ndl = n.dot(l);
        if ndl <= 0.0 || vdh <= 0.0 {
            continue;
        }
        // Drawn with density D (n·h) / (4 v·h): each weighs F · 4 V (n·l)(v·h) / (n·h).
        specular += fresnel(f0, vdh) * light.radiance(l) * (4.0 * visibility(ndl, ndv, a2) * ndl * vdh / hl.z);
    }
    diffuse * base * (1.0 - metallic) / count + specular * compensation / count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::environment::EnvironmentMap;

    /// A uniform environment: irradiance / π is the radiance, a white metal with the energy
    /// compensation reflects it all.
    #[test]
    fn a_uniform_environment_is_its_own_mean_and_a_compensated_white_metal_returns_it() {
        let light = EnvironmentLight::new("grey".into(), EnvironmentMap::from_fn(8, 4, |_| DVec3::splat(0.5)), None);
        let n = DVec3::new(0.3, 0.8, 0.2).normalize();
        let s = Sampling { k: 8, jitter: (0.0, 0.0) };
        assert!((irradiance(n, &light, s) - DVec3::splat(0.5)).length() < 1e-12);
        let params = crate::common::settings::PbrParams::default();
        for (mu, r) in [(0.9, 1.0), (0.5, 0.6), (0.3, 0.3)] {
            let v = (n * mu + orthonormal(n).0 * (1.0f64 - mu * mu).sqrt()).normalize();
            let a2 = super::super::brdf::alpha2(r, 0.0);
            let scale = super::super::brdf::compensation(DVec3::ONE, 1.0, mu, a2, &params);
            let c = pbr(n, v, DVec3::ONE, 1.0, a2, scale, &light, Sampling { k: 24, jitter: (0.0, 0.0) });
            assert!((c.x - 0.5).abs() < 0.01, "μ {mu}, roughness {r}: {c}");
        }
    }
}
