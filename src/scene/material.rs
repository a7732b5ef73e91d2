//! Surface materials: Blinn-Phong coefficients and the procedural wood parameters.

use crate::files::quote;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    pub name: String,
    /// Linear RGB diffuse colour k_d (used when the wood texture is off).
    pub base_color: [f64; 3],
    /// Opacity (a glTF base colour factor's alpha), times the texture's and vertex colour's
    /// alpha; it matters only with `alpha_cutoff`.
    pub alpha: f64,
    /// Where set, a pixel whose alpha is under it is not drawn (glTF's alpha mode MASK):
    /// leaves and fences cut out of their quads.
    pub alpha_cutoff: Option<f64>,
    /// Linear RGB radiance the surface emits, added under every model (a glTF's emissive
    /// factor times its emissive strength); black by default.
    pub emissive: [f64; 3],
    pub ambient: f64,
    pub specular: f64,
    pub shininess: f64,
    /// The PBR model's metalness, 0 (dielectric) … 1 (metal), as glTF's `metallicFactor`
    /// (an MTL's `Pm`); unset: 0.
    pub metallic: Option<f64>,
    /// The PBR model's perceptual roughness, 0 … 1, as glTF's `roughnessFactor` (an MTL's
    /// `Pr`); unset: the one whose lobe matches the shininess ([`Material::metallic_roughness`]).
    pub roughness: Option<f64>,
    /// Whether this material is textured with procedural wood.
    pub wood: bool,
    pub wood_light: [f64; 3],
    pub wood_dark: [f64; 3],
    /// Noise frequency per object-space unit.
    pub wood_frequency: f64,
    /// Rings per unit of (noise-space) radius.
    pub ring_scale: f64,
    /// How far turbulence pushes the ring radius, in rings.
    pub wobble: f64,
    /// Turbulence octaves (1..=8). Default 8: converged (within 2⁻⁸ of the infinite sum);
    /// the band-limited default evaluates only the octaves a pixel resolves.
    pub octaves: u32,
    /// Fraction of each ring taken by the sine-smoothed falling edge of the saw wave.
    pub ring_fall: f64,
    /// An image texture (into `Scene::textures`) multiplying the base colour where the mesh
    /// has texture coordinates: an MTL's `map_Kd`. Not a scene-file field.
    #[serde(skip)]
    pub texture: Option<usize>,
    /// glTF's other core textures (and which coordinate set the base colour texture reads).
    /// Not a scene-file field.
    #[serde(skip)]
    pub maps: Maps,
}

/// A texture a material samples: into `Scene::textures`, and whether it reads the mesh's
/// second coordinate set (`MeshData::uvs2`) rather than its first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapRef {
    pub texture: usize,
    pub second_uv: bool,
}

/// glTF 2.0's material textures besides the base colour (§3.9.2–§3.9.3), each read per texel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Maps {
    /// B: metalness, G: perceptual roughness, times `metallic` and `roughness`.
    pub metallic_roughness: Option<MapRef>,
    /// A tangent-space normal ((2 · texel − 1) · (scale, scale, 1), normalized).
    pub normal: Option<MapRef>,
    pub normal_scale: f64,
    /// R: how much indirect light (the ambient term) reaches the point, blended towards 1 by
    /// `occlusion_strength` (1 + strength · (R − 1)).
    pub occlusion: Option<MapRef>,
    pub occlusion_strength: f64,
    /// sRGB colour multiplying `emissive`.
    pub emissive: Option<MapRef>,
    /// The base colour texture reads the second coordinate set.
    pub base_second_uv: bool,
}

impl Default for Maps {
    fn default() -> Self {
        Self {
            metallic_roughness: None,
            normal: None,
            normal_scale: 1.0,
            occlusion: None,
            occlusion_strength: 1.0,
            emissive: None,
            base_second_uv: false,
        }
    }
}

impl Maps {
    /// Whether a pixel's metalness, roughness, occlusion or emission come from its texels
    /// (the G-buffer then holds them: `render::targets::MATERIAL_FORMAT`).
    pub fn per_texel(&self) -> bool {
        self.metallic_roughness.is_some() || self.occlusion.is_some() || self.emissive.is_some()
    }

    /// Every texture these name, with the base colour's `base`.
    pub fn textures(&self, base: Option<usize>) -> impl Iterator<Item = usize> {
        let maps = [self.metallic_roughness, self.normal, self.occlusion, self.emissive];
        base.into_iter().chain(maps.into_iter().flatten().map(|m| m.texture))
    }

    /// Every texture index moved by `f` (a scene adopting a file's textures).
    pub fn map_textures(&mut self, f: impl Fn(usize) -> Option<usize>) {
        for slot in [&mut self.metallic_roughness, &mut self.normal, &mut self.occlusion, &mut self.emissive] {
            *slot = slot.and_then(|m| f(m.texture).map(|texture| MapRef { texture, ..m }));
        }
    }
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            base_color: [0.6, 0.6, 0.6],
            emissive: [0.0; 3],
            alpha: 1.0,
            alpha_cutoff: None,
            ambient: 0.15,
            specular: 0.5,
            shininess: 48.0,
            metallic: None,
            roughness: None,
            wood: false,
            wood_light: [0.80, 0.55, 0.30],
            wood_dark: [0.40, 0.20, 0.07],
            wood_frequency: 2.0,
            ring_scale: 4.0,
            wobble: 0.6,
            octaves: 8,
            ring_fall: 0.25,
            texture: None,
            maps: Maps::default(),
        }
    }
}

impl Material {
    /// Checks every value is finite and in range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            // The GPU receives every value as f32.
            if (v as f32).is_finite() {
                Ok(())
            } else {
                Err(format!("material {}: {name} is not finite (in f32, as the GPU receives it)", quote(&self.name)))
            }
        };
        for (name, c) in [
            ("base_color", self.base_color),
            ("emissive", self.emissive),
            ("wood_light", self.wood_light),
            ("wood_dark", self.wood_dark),
        ] {
            for v in c {
                finite(name, v)?;
            }
        }
        for (name, v) in [
            ("ambient", self.ambient),
            ("specular", self.specular),
            ("shininess", self.shininess),
            ("wood_frequency", self.wood_frequency),
            ("ring_scale", self.ring_scale),
            ("wobble", self.wobble),
            ("ring_fall", self.ring_fall),
        ] {
            finite(name, v)?;
        }
        if !(1..=8).contains(&self.octaves) {
            return Err(format!("material {}: octaves must be 1..=8, got {}", quote(&self.name), self.octaves));
        }
        if !(self.ring_fall > 0.0 && self.ring_fall < 1.0) {
            return Err(format!("material {}: ring_fall must be in (0, 1), got {}", quote(&self.name), self.ring_fall));
        }
        if !(0.0..=1.0).contains(&self.alpha) || self.alpha_cutoff.is_some_and(|c| !(0.0..=1.0).contains(&c)) {
            return Err(format!("material {}: alpha and alpha_cutoff must be in 0..=1", quote(&self.name)));
        }
        for (name, v) in [("metallic", self.metallic), ("roughness", self.roughness)] {
            if v.is_some_and(|v| !(0.0..=1.0).contains(&v)) {
                return Err(format!("material {}: {name} must be in 0..=1", quote(&self.name)));
            }
        }
        if self.shininess < 0.0 {
            return Err(format!("material {}: shininess must be >= 0, got {}", quote(&self.name), self.shininess));
        }
        Ok(())
    }

    /// The PBR model's metallic and roughness: the material's, or where unset 0 and the
    /// roughness r = (2 / (s + 2))^¼ of shininess s — the inverse of the mapping glTF materials
    /// get for Blinn-Phong (s = 2 / α² − 2, α = r²), so a material written for Blinn-Phong keeps
    /// its highlight's width.
    pub fn metallic_roughness(&self) -> (f64, f64) {
        let from_shininess = || (2.0 / (self.shininess.max(0.0) + 2.0)).powf(0.25);
        (self.metallic.unwrap_or(0.0), self.roughness.unwrap_or_else(from_shininess))
    }

    /// The roughness of procedural wood's dark (late-wood) rings under PBR, where the rings
    /// blend from the material's roughness in the light rings: half of it — late wood is
    /// denser and takes a glossier finish than the open-pored early wood (a stated choice).
    pub fn late_wood_roughness(&self) -> f64 {
        self.metallic_roughness().1 * 0.5
    }

    pub fn plain(name: &str, rgb: [f64; 3]) -> Self {
        Self { name: name.into(), base_color: rgb, ..Self::default() }
    }

    pub fn wooden(name: &str) -> Self {
        Self { name: name.into(), wood: true, specular: 0.3, shininess: 24.0, ..Self::default() }
    }
}
