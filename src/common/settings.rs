//! What the user chooses about a frame: illumination model, contours, texture, comparison,
//! and the method variants the bench sweeps.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    BlinnPhong,
    Gooch,
    /// glTF 2.0's metallic-roughness BRDF (its specification's Appendix B).
    Pbr,
}

impl Model {
    pub const ALL: [Model; 3] = [Model::BlinnPhong, Model::Gooch, Model::Pbr];

    pub fn name(self) -> &'static str {
        match self {
            Model::BlinnPhong => "blinn-phong",
            Model::Gooch => "gooch",
            Model::Pbr => "pbr",
        }
    }

    /// The shaders' id of this model (`MODEL_*` in src/shader_interface.rs).
    pub fn index(self) -> u32 {
        match self {
            Model::BlinnPhong => crate::shader_interface::MODEL_BLINN_PHONG,
            Model::Gooch => crate::shader_interface::MODEL_GOOCH,
            Model::Pbr => crate::shader_interface::MODEL_PBR,
        }
    }

    pub fn next(self) -> Model {
        let i = Self::ALL.iter().position(|&m| m == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }
}

/// How a pixel's colour covers its square rather than its centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Antialiasing {
    /// One sample per pixel, at its centre.
    #[value(help = "one sample per pixel")]
    Off,
    /// Supersampling 2×2: the G-buffer and shading at twice the width and height, contours
    /// detected on every sample at twice the distance (the same width in output pixels), the
    /// four samples box-filtered in linear light by the post pass.
    #[value(help = "supersampling 2x2, box-filtered")]
    Ssaa,
    /// MSAA 4×: the G-buffer has 4 samples per pixel (coverage and depth at the standard
    /// sample locations, one fragment shading per pixel and triangle); the shading subpass
    /// shades a pixel once where its samples agree and each sample where they differ (the
    /// deferred-MSAA edge mask) and resolves them in linear light. Contour lines are detected
    /// on the surface most of a pixel's samples hold.
    #[value(help = "MSAA 4x with per-sample shading at edges")]
    Msaa,
    /// FXAA 3.11 (Lottes 2011, the "quality" algorithm) in the post pass on the shaded image,
    /// before contour lines are drawn over it: one sample per pixel, edges found from luma
    /// and blended across.
    #[value(help = "FXAA 3.11 on the shaded image")]
    Fxaa,
    /// Exact coverage of the analytic shapes' outlines (generated spheres' silhouettes,
    /// planes' edges): the G-buffer keeps the pixels an outline covers wholly, and a band along
    /// each outline blends the shape, shaded at the covered part's centre, over what lies
    /// behind by the covered fraction. Meshes keep one sample; views with contour lines too
    /// (the lines are drawn over the silhouettes).
    #[value(help = "exact coverage of analytic outlines (spheres, planes, cubes), edge AA for meshes")]
    Analytic,
}

impl Antialiasing {
    /// In the order the viewer's key steps through them, from the default.
    pub const ALL: [Antialiasing; 5] =
        [Antialiasing::Analytic, Antialiasing::Msaa, Antialiasing::Ssaa, Antialiasing::Fxaa, Antialiasing::Off];

    pub fn name(self) -> &'static str {
        match self {
            Antialiasing::Off => "off",
            Antialiasing::Ssaa => "ssaa",
            Antialiasing::Msaa => "msaa",
            Antialiasing::Fxaa => "fxaa",
            Antialiasing::Analytic => "analytic",
        }
    }

    /// G-buffer pixels per output pixel along each axis.
    pub fn supersample(self) -> u32 {
        match self {
            Antialiasing::Off | Antialiasing::Fxaa | Antialiasing::Analytic | Antialiasing::Msaa => 1,
            Antialiasing::Ssaa => 2,
        }
    }

    /// Samples per G-buffer pixel.
    pub fn samples(self) -> u32 {
        match self {
            Antialiasing::Msaa => 4,
            _ => 1,
        }
    }

    /// Whether the G-buffer is multisampled (MSAA's passes, targets and shader variants).
    pub fn msaa(self) -> bool {
        self.samples() > 1
    }

    pub fn next(self) -> Antialiasing {
        let i = Self::ALL.iter().position(|&a| a == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ContourDetector {
    /// Object-space lines (default): the frame's feature edges — meshes' and cubes'
    /// silhouettes, creases and boundaries, spheres' silhouette circles, planes' edges —
    /// drawn as quads of the line width with exact box-filtered coverage (`passes::lines`).
    #[default]
    Geometry,
    /// Image space: relative second difference of 1/z plus normal angle, on the G-buffer.
    DepthNormal,
    /// Absolute jump in linear depth only: the weak baseline.
    AbsoluteDepth,
}

impl ContourDetector {
    /// Whether the lines are the frame's geometry (`passes::lines`), not found in the
    /// G-buffer by the post pass.
    pub fn object_space(self) -> bool {
        self == ContourDetector::Geometry
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContourParams {
    /// |Δ²(1/z)| / (1/z) above this is a depth edge.
    pub depth_threshold: f64,
    /// Neighbouring normals further apart than this (degrees) are a crease.
    pub crease_angle_deg: f64,
    /// Line width in pixels (1..=8).
    pub width: u32,
    pub color: [f64; 3],
    pub detector: ContourDetector,
    /// World units of linear-depth jump for the absolute detector.
    pub absolute_threshold: f64,
}

impl Default for ContourParams {
    fn default() -> Self {
        Self {
            depth_threshold: 0.05,
            crease_angle_deg: 40.0,
            width: 1,
            color: [0.0, 0.0, 0.0],
            detector: ContourDetector::default(),
            absolute_threshold: 0.1,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoochParams {
    pub b: f64,
    pub y: f64,
    pub alpha: f64,
    pub beta: f64,
    pub highlight: bool,
    pub highlight_color: [f64; 3],
}

impl Default for GoochParams {
    /// SIGGRAPH 99 course-note values.
    fn default() -> Self {
        Self { b: 0.4, y: 0.4, alpha: 0.2, beta: 0.6, highlight: true, highlight_color: [1.0, 1.0, 1.0] }
    }
}

/// The PBR model's specular anti-aliasing: what a pixel's highlight is made of where its
/// normals vary within the pixel (the G-buffer normal's screen-space derivatives say how much).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SpecularAa {
    /// The lobe at the pixel centre's normal alone: a highlight smaller than a pixel is hit or
    /// missed.
    #[default]
    Off,
    /// The lobe averaged over the pixel's 2×2 ordered grid of normals (the pixel's integral of
    /// the lobe over its normals, which vary across it far faster than the light and view
    /// directions do).
    Subpixel,
    /// The lobe at the centre with α² widened by the normal's screen-space variance
    /// (Tokuyoshi & Kaplanyan, "Stable Geometric Specular Antialiasing with Projected-Space
    /// NDF Filtering", JCGT 2021: σ² = 1/(2π), bounded by κ = 0.18).
    Widened,
}

impl SpecularAa {
    pub const ALL: [SpecularAa; 3] = [SpecularAa::Subpixel, SpecularAa::Widened, SpecularAa::Off];

    pub fn name(self) -> &'static str {
        match self {
            SpecularAa::Off => "off",
            SpecularAa::Subpixel => "subpixel",
            SpecularAa::Widened => "widened",
        }
    }

    /// The shaders' id (`SPECULAR_AA_*` in src/shader_interface.rs).
    pub fn index(self) -> u32 {
        use crate::shader_interface as si;
        match self {
            SpecularAa::Off => si::SPECULAR_AA_OFF,
            SpecularAa::Subpixel => si::SPECULAR_AA_SUBPIXEL,
            SpecularAa::Widened => si::SPECULAR_AA_WIDENED,
        }
    }
}

/// How the PBR model is evaluated: the bench's variants, the defaults what a user gets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PbrParams {
    pub specular_aa: SpecularAa,
    /// The specular lobe scaled by the energy single scattering loses (Fdez-Agüera 2019):
    /// rough metals keep their brightness.
    pub energy_compensation: bool,
}

impl Default for PbrParams {
    fn default() -> Self {
        Self { specular_aa: SpecularAa::Subpixel, energy_compensation: true }
    }
}

/// Part of a larger image: the frame shows the pixels of the full `width` × `height` image
/// from (`x`, `y`) on, at the target's size, exactly as the untiled frame would draw them
/// (same camera, tessellation, background) — for captures larger than memory or the device's
/// image limits, rendered tile by tile and stitched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub width: u32,
    pub height: u32,
    pub x: u32,
    pub y: u32,
}

/// The method variants the bench compares that no user setting chooses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BenchOverrides {
    /// Fixed sphere tessellation (slices, stacks); `None` chooses it from screen-space error.
    pub spheres: Option<(u32, u32)>,
    /// Turbulence octaves for every wood material; `None` keeps each material's.
    pub octaves: Option<u32>,
    /// Per-vertex (Gouraud) lighting instead of per-pixel: the weaker baseline.
    pub per_vertex: bool,
    /// Object-space lines covered by the pixel centre alone (`passes::lines`): the lines'
    /// truth, rendered at a multiple of the size with lines as many times wider.
    pub one_sample_lines: bool,
    /// Every light on the global list every pixel loops over, none culled per tile (the
    /// tiled path's baseline).
    pub unculled_lights: bool,
    /// The tiles' lists without depth slices (every depth's lights in a tile: Olsson &
    /// Assarsson's 2D tiles, the clustered path's baseline).
    pub unsliced_lights: bool,
}

/// The time a capture shows the particles at (seconds after the emitters start).
pub const DEFAULT_PARTICLE_TIME: f64 = 2.0;

#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub model: Model,
    /// How scene colours reach the display: clamped (default) or tone-mapped.
    pub tone_map: crate::common::color::ToneMap,
    /// Contour lines; `None` means the model's default (on with Gooch, off with Blinn-Phong).
    pub contours: Option<bool>,
    /// Procedural wood on the materials that ask for it.
    pub wood: bool,
    /// Side by side: one viewport per illumination model.
    pub compare: bool,
    /// Reversed Z (depth 1 at the near plane, compare GREATER): the default; off: standard Z.
    pub reversed_z: bool,
    /// Blinn-Phong's specular scaled by (s + 8) / (8π), the normalization that keeps its
    /// reflected energy constant across exponents (Giesen 2009's approximation).
    pub energy_normalized: bool,
    pub contour: ContourParams,
    pub gooch: GoochParams,
    pub pbr: PbrParams,
    pub shadows: super::shadows::ShadowParams,
    /// The light from an environment (`super::environment`): by default the neutral studio
    /// under PBR alone.
    pub environment: super::environment::Environment,
    pub background_top: [f64; 3],
    pub background_bottom: [f64; 3],
    /// What only the bench and tests vary.
    pub bench: BenchOverrides,
    /// Render one tile of a larger image (tiled captures); `None`: the whole target.
    pub tile: Option<Tile>,
    /// Pixels at the image's left edge the views leave to the viewer's panel (0: none): the
    /// views are laid out beside it, never under it.
    pub panel_width: u32,
    pub aa: Antialiasing,
    /// Wood turbulence keeps only the octaves each pixel resolves (the rest at their mean);
    /// off: every octave of the material everywhere.
    pub band_limited_wood: bool,
    /// Simulate the scene's particle emitters to this time (seconds since they started) and
    /// draw them; `None`: no particles.
    pub particle_time: Option<f64>,
    /// A new value starts every emitter over (the viewer's restart key).
    pub particle_epoch: u64,
    /// Draw the particles (off: they keep being simulated, unseen).
    pub particles_visible: bool,
    /// Particles a few pixels across are splatted by a compute shader (the nearest per pixel
    /// kept by a 64-bit atomic minimum) and resolved once per covered pixel; larger ones, and
    /// all of them when this is off or the device lacks 64-bit atomics, are rasterized as
    /// impostors. The two give the same pixels (tests/particles.rs).
    pub particle_splat: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            model: Model::BlinnPhong,
            tone_map: crate::common::color::ToneMap::Off,
            contours: None,
            wood: true,
            compare: false,
            reversed_z: true,
            energy_normalized: false,
            contour: ContourParams::default(),
            gooch: GoochParams::default(),
            pbr: PbrParams::default(),
            shadows: Default::default(),
            environment: Default::default(),
            background_top: [0.10, 0.11, 0.14],
            background_bottom: [0.02, 0.02, 0.03],
            bench: BenchOverrides::default(),
            tile: None,
            panel_width: 0,
            aa: Antialiasing::Analytic,
            band_limited_wood: true,
            particle_time: Some(DEFAULT_PARTICLE_TIME),
            particle_epoch: 0,
            particles_visible: true,
            particle_splat: true,
        }
    }
}

impl RenderSettings {
    pub fn contours_on(&self, model: Model) -> bool {
        self.contours.unwrap_or(model == Model::Gooch)
    }

    /// Whether a view (`contours`: with contour lines) is anti-aliased by analytic coverage:
    /// the setting, with per-pixel lighting, where no contour lines are drawn over the
    /// silhouettes. (Object-space lines cover them too: analytic coverage under them measured
    /// no better against the lines' truth, and cost more of the frame.)
    pub fn analytic_aa(&self, contours: bool) -> bool {
        self.aa == Antialiasing::Analytic && !self.bench.per_vertex && !contours
    }

    /// The models drawn, one per viewport, left to right.
    pub fn viewport_models(&self) -> Vec<Model> {
        if self.compare {
            Model::ALL.to_vec()
        } else {
            vec![self.model]
        }
    }
}
