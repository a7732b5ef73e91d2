//! glTF 2.0's metallic-roughness BRDF in f64 (the specification's Appendix B, "BRDF
//! Implementation"), the formulas of shaders-glsl/include/lighting.glsl's `pbr`: GGX
//! (Trowbridge-Reitz) distribution, height-correlated Smith visibility (Heitz 2014,
//! "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs"), Schlick's
//! Fresnel, Lambert diffuse for the dielectric part. Energy compensation scales the specular
//! lobe by 1 + F0 (1 / E(μ_o) − 1), E the lobe's directional albedo with F = 1 (Fdez-Agüera
//! 2019, "A Multiple-Scattering Microfacet Model for Real-Time Image-based Lighting"; the
//! scale Filament applies to punctual lights), from [`AlbedoTable`], which both this module
//! and the GPU read.

use crate::common::settings::PbrParams;
use crate::scene::light::Light;
use crate::scene::material::Material;
use glam::DVec3;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The smallest α = roughness² the BRDF uses: at 0 the distribution is a delta, and D at its
/// peak, 1 / (π α²), is about 8·10⁴ here, inside f32 (Filament's clamp).
pub const MIN_ALPHA: f64 = 0.002;

/// GGX's distribution of normals at `ndh` = n·h, written with |n × h|² = 1 − (n·h)² so the
/// peak keeps its precision in f32 (Filament's form): D = α² / (π ((n·h)²(α² − 1) + 1)²).
/// The denominator is at least α² for a unit h; the bound keeps D finite where h is not one
/// (l = −v).
pub fn distribution(ndh: f64, cross2: f64, a2: f64) -> f64 {
    let k = a2.sqrt() / (cross2 + ndh * ndh * a2).max(a2);
    k * k / PI
}

/// Height-correlated Smith visibility V = G / (4 n·l n·v); `ndl`, `ndv` > 0.
pub fn visibility(ndl: f64, ndv: f64, a2: f64) -> f64 {
    let gv = ndl * (ndv * ndv * (1.0 - a2) + a2).sqrt();
    let gl = ndv * (ndl * ndl * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl).max(1e-30)
}

/// Schlick's Fresnel at `vdh` = |v·h|.
pub fn fresnel(f0: DVec3, vdh: f64) -> DVec3 {
    let m = (1.0 - vdh).clamp(0.0, 1.0);
    let m5 = m * m * m * m * m;
    f0 + (DVec3::ONE - f0) * m5
}

/// The material's α² (roughness², squared), clamped to [`MIN_ALPHA`]², plus `kernel_a2` (the
/// specular anti-aliasing's widening; 0 for the exact BRDF), at most 1.
pub fn alpha2(roughness: f64, kernel_a2: f64) -> f64 {
    let alpha = (roughness * roughness).max(MIN_ALPHA);
    (alpha * alpha + kernel_a2).min(1.0)
}

/// π · f(l, v) · (n·l) of one light of unit irradiance (the BRDF times π: a white Lambert
/// surface facing the light gives 1, as Blinn-Phong's diffuse does), with the specular lobe
/// scaled by `compensation`. `base` is the material's base colour.
pub fn lit(n: DVec3, v: DVec3, l: DVec3, base: DVec3, metallic: f64, a2: f64, compensation: DVec3) -> DVec3 {
    let ndl = n.dot(l);
    let ndv = n.dot(v).max(1e-4); // the visible side; grazing clamped (V divides by it)
    if ndl <= 0.0 {
        return DVec3::ZERO;
    }
    let lv = l + v;
    let h = lv / lv.dot(lv).max(1e-16).sqrt();
    let ndh = n.dot(h).max(0.0);
    let cross2 = n.cross(h).length_squared();
    let f0 = DVec3::splat(0.04).lerp(base, metallic);
    let f = fresnel(f0, v.dot(h).abs());
    let diffuse = (DVec3::ONE - f) * base * (1.0 - metallic);
    let specular = f * compensation * (PI * distribution(ndh, cross2, a2) * visibility(ndl, ndv, a2));
    (diffuse + specular) * ndl
}

/// The specular lobe's scale for energy compensation at view cosine `ndv`: 1 + F0 (1/E − 1).
pub fn compensation(base: DVec3, metallic: f64, ndv: f64, a2: f64, options: &PbrParams) -> DVec3 {
    if !options.energy_compensation {
        return DVec3::ONE;
    }
    let e = AlbedoTable::get().lookup(ndv, a2);
    let f0 = DVec3::splat(0.04).lerp(base, metallic);
    DVec3::ONE + f0 * (1.0 / e - 1.0)
}

/// The roughness at a point of colour `base`: the material's, and where wood is drawn
/// (`wood`) blended towards the dark rings' by where `base` lies between the ring colours
/// (lighting.glsl's `pbr_roughness`).
pub fn roughness_at(base: DVec3, m: &Material, wood: bool) -> f64 {
    let roughness = m.metallic_roughness().1;
    if !wood {
        return roughness;
    }
    let (light, span) = (DVec3::from(m.wood_light), DVec3::from(m.wood_dark) - DVec3::from(m.wood_light));
    let ring = ((base - light).dot(span) / span.length_squared().max(1e-8)).clamp(0.0, 1.0);
    roughness + (m.late_wood_roughness() - roughness) * ring
}

/// The model's colour: ambient · k_a · base · (1 − metallic) + Σ lights π f E (n·l) + emission.
/// `kernel_a2`: the specular anti-aliasing's widening of α² (0: the exact BRDF).
#[allow(clippy::too_many_arguments)]
pub fn pbr(
    n: DVec3,
    v: DVec3,
    pos: DVec3,
    base: DVec3,
    m: &Material,
    roughness: f64,
    lights: &[Light],
    kernel_a2: f64,
    options: &PbrParams,
) -> DVec3 {
    let metallic = m.metallic_roughness().0;
    let a2 = alpha2(roughness, kernel_a2);
    let scale = compensation(base, metallic, n.dot(v).max(1e-4), a2, options);
    let mut color = base * (m.ambient * (1.0 - metallic));
    for light in lights {
        let (l, arriving) = light.arriving(pos);
        color += arriving * lit(n, v, l, base, metallic, a2, scale);
    }
    color + DVec3::from(m.emissive)
}

/// The directional albedo E(μ_o, r) = ∫ D V (n·l) dl of the specular lobe with F = 1
/// (white furnace), over a grid of view cosines μ_o and perceptual roughness r = (α²)^¼ (even
/// steps in r resolve the smooth end, where E changes fastest); read bilinearly. Computed once
/// in f64 by importance-sampling GGX's half vectors on a stratified grid.
pub struct AlbedoTable {
    pub values: [[f32; TABLE_SIZE]; TABLE_SIZE],
}

/// Entries per axis: μ_o = i / (N − 1) (the first at 10⁻³, grazing) and r = j / (N − 1).
pub const TABLE_SIZE: usize = crate::shader_interface::BRDF_TABLE_SIZE;

impl AlbedoTable {
    pub fn get() -> &'static AlbedoTable {
        static TABLE: OnceLock<AlbedoTable> = OnceLock::new();
        TABLE.get_or_init(|| Self::of(|mu, a2| specular_albedo(mu, a2, 64)))
    }

    /// The Schlick term's share B(μ_o, r) = ∫ D V (n·l) (1 − v·h)⁵ dl: with E = A + B, the lobe
    /// with Fresnel reflects F0 A + B (Karis 2013's split sum; its environment light).
    pub fn bias() -> &'static AlbedoTable {
        static TABLE: OnceLock<AlbedoTable> = OnceLock::new();
        TABLE.get_or_init(|| Self::of(|mu, a2| specular_fresnel_bias(mu, a2, 64)))
    }

    fn of(entry: impl Fn(f64, f64) -> f64) -> Self {
        let mut values = [[0.0f32; TABLE_SIZE]; TABLE_SIZE];
        for (i, row) in values.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                let last = (TABLE_SIZE - 1) as f64;
                let (mu, r) = ((i as f64 / last).max(1e-3), j as f64 / last);
                *e = entry(mu, alpha2(r, 0.0)) as f32;
            }
        }
        AlbedoTable { values }
    }

    /// Bilinear in (μ_o, (α²)^¼), clamped to the grid: lighting.glsl's `specular_albedo`.
    pub fn lookup(&self, mu: f64, a2: f64) -> f64 {
        let last = (TABLE_SIZE - 1) as f64;
        let x = (mu * last).clamp(0.0, last);
        let y = (a2.sqrt().sqrt() * last).clamp(0.0, last);
        let (i, j) = ((x as usize).min(TABLE_SIZE - 2), (y as usize).min(TABLE_SIZE - 2));
        let (fx, fy) = (x - i as f64, y - j as f64);
        let at = |a: usize, b: usize| self.values[a][b] as f64;
        let top = at(i, j) * (1.0 - fy) + at(i, j + 1) * fy;
        let bottom = at(i + 1, j) * (1.0 - fy) + at(i + 1, j + 1) * fy;
        top * (1.0 - fx) + bottom * fx
    }
}

/// The half vector (about +z) that GGX of `a2` distributes, with density D (n·h), at the
/// point (`u1`, `u2`) of the unit square: its inverse CDF in cos²θ_h, and φ = 2π u2.
pub fn ggx_half_vector(u1: f64, u2: f64, a2: f64) -> DVec3 {
    let cos2 = (1.0 - u1) / (1.0 + (a2 - 1.0) * u1);
    let (cos_h, sin_h) = (cos2.sqrt(), (1.0 - cos2).max(0.0).sqrt());
    let phi = 2.0 * PI * u2;
    DVec3::new(sin_h * phi.cos(), sin_h * phi.sin(), cos_h)
}

/// ∫ D V (n·l) dl over the hemisphere for view cosine `mu`, estimated with `k`² half vectors
/// drawn from D (n·h) on a stratified grid: each weighs 4 V (n·l)(v·h) / (n·h).
pub fn specular_albedo(mu: f64, a2: f64, k: usize) -> f64 {
    lobe_integral(mu, a2, k, |_| 1.0)
}

/// [`specular_albedo`] with each sample weighted by Schlick's (1 − v·h)⁵.
pub fn specular_fresnel_bias(mu: f64, a2: f64, k: usize) -> f64 {
    lobe_integral(mu, a2, k, |vdh| (1.0 - vdh).powi(5))
}

/// ∫ D V (n·l) w(v·h) dl, as [`specular_albedo`] estimates it.
fn lobe_integral(mu: f64, a2: f64, k: usize, weight: impl Fn(f64) -> f64) -> f64 {
    let v = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let mut sum = 0.0;
    for a in 0..k {
        for b in 0..k {
            let h = ggx_half_vector((a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / k as f64, a2);
            let vdh = v.dot(h);
            let l = h * (2.0 * vdh) - v;
            if l.z <= 0.0 || vdh <= 0.0 {
                continue;
            }
            sum += 4.0 * visibility(l.z, mu, a2) * l.z * vdh / h.z * weight(vdh);
        }
    }
    sum / (k * k) as f64
}

/// Q(μ_o): the mean of Schlick's (1 − v·h)⁵ over cosine-weighted light directions — the
/// Lambert part's Fresnel loss under light from everywhere is F0 + (1 − F0) Q (the glTF
/// BRDF's (1 − F(v·h)) weight); `TABLE_SIZE` entries at μ_o = i / (N − 1), read linearly
/// (lighting.glsl's `fresnel_cosine`).
pub fn fresnel_cosine_table() -> &'static [f32; TABLE_SIZE] {
    static TABLE: OnceLock<[f32; TABLE_SIZE]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut out = [0.0f32; TABLE_SIZE];
        for (i, q) in out.iter_mut().enumerate() {
            let mu = (i as f64 / (TABLE_SIZE - 1) as f64).max(1e-3);
            let v = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
            let k = 128;
            let mut sum = 0.0;
            for a in 0..k {
                for b in 0..4 * k {
                    let (u1, u2) = ((a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / (4 * k) as f64);
                    let (r, phi) = (u1.sqrt(), 2.0 * PI * u2);
                    let l = DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
                    let h = (l + v).normalize_or_zero();
                    sum += (1.0 - v.dot(h).abs()).clamp(0.0, 1.0).powi(5);
                }
            }
            *q = (sum / (4 * k * k) as f64) as f32;
        }
        out
    })
}

/// [`fresnel_cosine_table`] read linearly at `mu`.
pub fn fresnel_cosine(mu: f64) -> f64 {
    let table = fresnel_cosine_table();
    let last = (TABLE_SIZE - 1) as f64;
    let x = (mu * last).clamp(0.0, last);
    let i = (x as usize).min(TABLE_SIZE - 2);
    let f = x - i as f64;
    table[i] as f64 * (1.0 - f) + table[i + 1] as f64 * f
}

/// The directional albedo of the whole BRDF (white light from every direction: a furnace)
/// seen from view cosine `mu`, integrated on a `k` × 4k grid of light directions (cosine-weighted
/// for the diffuse part's sake; the lobe's peak is resolved by sampling D separately).
pub fn furnace(mu: f64, base: DVec3, metallic: f64, roughness: f64, options: &PbrParams, k: usize) -> DVec3 {
    let v = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let a2 = alpha2(roughness, 0.0);
    let scale = compensation(base, metallic, mu, a2, options);
    let f0 = DVec3::splat(0.04).lerp(base, metallic);
    let mut diffuse = DVec3::ZERO;
    let mut specular = DVec3::ZERO;
    let count = (k * 4 * k) as f64;
    for a in 0..k {
        for b in 0..4 * k {
            // Diffuse: cosine-weighted directions, each weighing (1 − F) c_diff.
            let (u1, u2) = ((a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / (4 * k) as f64);
            let (r, phi) = (u1.sqrt(), 2.0 * PI * u2);
            let l = DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
            let lv = l + v;
            let h = lv / lv.length().max(1e-16);
            diffuse += (DVec3::ONE - fresnel(f0, v.dot(h).abs())) * base * (1.0 - metallic);
            // Specular: half vectors drawn from D (n·h), each weighing F · 4 V (n·l)(v·h)/(n·h).
            let h = ggx_half_vector(u1, u2, a2);
            let vdh = v.dot(h);
            let l = h * (2.0 * vdh) - v;
            if l.z > 0.0 && vdh > 0.0 {
                specular += fresnel(f0, vdh) * scale * (4.0 * visibility(l.z, mu, a2) * l.z * vdh / h.z);
            }
        }
    }
    (diffuse + specular) / count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distribution_integrates_to_one_over_projected_area() {
        // ∫ D (n·h) dω_h = 1 for every α (the normal distribution's defining property).
        for a2 in [1e-4, 0.01, 0.1, 0.5, 1.0] {
            let steps = 200_000;
            let mut sum = 0.0;
            for i in 0..steps {
                // θ_h over [0, π/2] in cos: dω = 2π d(cos θ).
                let c = (i as f64 + 0.5) / steps as f64;
                sum += distribution(c, 1.0 - c * c, a2) * c * 2.0 * PI / steps as f64;
            }
            assert!((sum - 1.0).abs() < 0.02, "α² {a2}: {sum}");
        }
    }

    #[test]
    fn a_white_matte_surface_facing_its_light_is_as_bright_as_lambert() {
        let c = lit(DVec3::Z, DVec3::Z, DVec3::Z, DVec3::ONE, 0.0, alpha2(1.0, 0.0), DVec3::ONE);
        // The Lambert share is 1 − F(0°) = 0.96; the rough lobe adds F D V π = 0.04 · 0.25.
        assert!((c.x - (0.96 + 0.04 * 0.25)).abs() < 1e-12, "{c}");
    }

    const ROUGHNESS: [f64; 6] = [0.0, 0.1, 0.3, 0.5, 0.7, 1.0];
    const VIEW_COSINES: [f64; 6] = [0.02, 0.1, 0.3, 0.6, 0.8, 1.0];

    /// White furnace: a white metal (F = 1) reflects at most what arrives at every roughness
    /// and angle, and single scattering loses most for rough metals seen head-on (Kulla &
    /// Conty 2017); energy compensation gives that loss back — the albedo is 1 within the
    /// table's interpolation. The glTF specification's dielectric (Lambert weighted by
    /// 1 − F(v·h) under the lobe) reflects more than arrives at grazing views of smooth
    /// surfaces: measured here, bounded where it holds.
    #[test]
    fn furnace_albedo_at_every_roughness_and_angle() {
        let plain = PbrParams { specular_aa: crate::common::settings::SpecularAa::Off, energy_compensation: false };
        let compensated = PbrParams { energy_compensation: true, ..plain };
        let (mut worst_metal, mut worst_compensated, mut worst_dielectric) = (0.0f64, 0.0f64, (0.0f64, 0.0, 0.0));
        for r in ROUGHNESS {
            for mu in VIEW_COSINES {
                let metal = furnace(mu, DVec3::ONE, 1.0, r, &plain, 128).x;
                assert!(metal <= 1.002, "single-scattering metal r {r} μ {mu}: albedo {metal}");
                worst_metal = worst_metal.max(metal);
                let kept = furnace(mu, DVec3::ONE, 1.0, r, &compensated, 128).x;
                let bound = if mu >= 0.1 { 0.02 } else { 0.07 };
                assert!((kept - 1.0).abs() <= bound, "compensated metal r {r} μ {mu}: albedo {kept}");
                worst_compensated = worst_compensated.max((kept - 1.0).abs());
                let dielectric = furnace(mu, DVec3::ONE, 0.0, r, &plain, 128).x;
                if mu >= 0.6 {
                    assert!(dielectric <= 1.01, "dielectric r {r} μ {mu}: albedo {dielectric}");
                }
                if dielectric > worst_dielectric.0 {
                    worst_dielectric = (dielectric, r, mu);
                }
            }
        }
        let rough_loss = 1.0 - furnace(1.0, DVec3::ONE, 1.0, 1.0, &plain, 128).x;
        assert!(rough_loss > 0.6, "a rough metal head-on loses most: {rough_loss}");
        eprintln!(
            "furnace: single-scattering metal at most {worst_metal:.4} (rough head-on loses {rough_loss:.3}); \
             compensated metal within {worst_compensated:.4} of 1; dielectric at most {:.3} (r {}, μ {})",
            worst_dielectric.0, worst_dielectric.1, worst_dielectric.2
        );
    }

    /// No NaN or infinity anywhere: n·v → 0 and below, roughness 0, metallic 1 with a black
    /// base, light at grazing, behind, and exactly opposite the view (l = −v).
    #[test]
    fn the_brdf_is_finite_at_every_failure_mode() {
        let compensated = PbrParams::default();
        let mut count = 0;
        for r in [0.0, 1e-6, 0.05, 1.0] {
            for metallic in [0.0, 1.0] {
                for base in [DVec3::ZERO, DVec3::ONE] {
                    for view in [1.0, 1e-3, 1e-7, 0.0, -0.1] {
                        for light in [1.0, 1e-7, 0.0, -0.5] {
                            let v = DVec3::new((1.0f64 - view * view).max(0.0).sqrt(), 0.0, view);
                            for l in [DVec3::new(-(1.0f64 - light * light).sqrt(), 0.0, light), -v, v] {
                                let a2 = alpha2(r, 0.0);
                                let scale = compensation(base, metallic, view.max(1e-4), a2, &compensated);
                                let c = lit(DVec3::Z, v, l, base, metallic, a2, scale);
                                assert!(c.is_finite() && c.min_element() >= 0.0, "r {r} m {metallic} v {v} l {l}: {c}");
                                count += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(count, 4 * 2 * 2 * 5 * 4 * 3);
    }
}
