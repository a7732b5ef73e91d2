//! The method variants the bench sweeps, each a change to the default settings.

use crate::common::settings::{Antialiasing, BenchOverrides, ContourDetector, RenderSettings};

#[derive(Clone, Debug)]
pub struct Variant {
    pub name: String,
    /// What the variant changes: "default", "shading", "tessellation", "octaves", "depth",
    /// "contours", "anti-aliasing", "render scale".
    pub family: &'static str,
    pub settings: RenderSettings,
    /// Internal resolution relative to the output (upscaled with nearest for comparison).
    pub scale: f64,
    pub fixed_slices: Option<u32>,
}

/// The default configuration is the program's own (what `illum` renders): Blinn-Phong, wood,
/// no contours (they come with Gooch), reversed-Z, auto-LOD.
pub fn default_settings() -> RenderSettings {
    RenderSettings::default()
}

/// What every variant is measured against: the exact reference of the ideal method — the same
/// model, texture and contours, with converged turbulence (8 octaves, within 2⁻⁸ of the
/// infinite sum) and the depth-normal contour detector on exact depth and normals. The settings
/// only a GPU method has (tessellation, depth mapping, lighting rate, anti-aliasing) are
/// reset, so variants that differ only there share one truth.
pub fn truth(settings: &RenderSettings) -> RenderSettings {
    let program = RenderSettings::default();
    RenderSettings {
        bench: BenchOverrides { octaves: Some(8), ..Default::default() },
        contour: crate::common::settings::ContourParams {
            detector: ContourDetector::DepthNormal,
            ..Default::default()
        },
        reversed_z: program.reversed_z,
        aa: Antialiasing::Off,
        band_limited_wood: false,
        ..settings.clone()
    }
}

/// The overrides of a variant with `n` turbulence octaves everywhere.
fn with_octaves(n: u32) -> BenchOverrides {
    BenchOverrides { octaves: Some(n), ..Default::default() }
}

pub fn all(quick: bool) -> Vec<Variant> {
    let base = default_settings();
    let v = |name: String, family, settings: RenderSettings| Variant {
        name,
        family,
        settings,
        scale: 1.0,
        fixed_slices: None,
    };
    let mut out = vec![v("default (auto-LOD)".into(), "default", base.clone())];
    out.push(v(
        "per-vertex (Gouraud)".into(),
        "shading",
        RenderSettings { bench: BenchOverrides { per_vertex: true, ..Default::default() }, ..base.clone() },
    ));
    let tessellations: &[u32] = if quick { &[8, 64, 256] } else { &[8, 16, 32, 64, 128, 256] };
    for &n in tessellations {
        let mut variant = v(
            format!("sphere {n}x{}", n / 2),
            "tessellation",
            RenderSettings {
                bench: BenchOverrides { spheres: Some((n, n / 2)), ..Default::default() },
                ..base.clone()
            },
        );
        variant.fixed_slices = Some(n);
        out.push(variant);
    }
    let octaves: &[u32] = if quick { &[1, 8] } else { &[1, 2, 3, 4, 5, 6, 7, 8] };
    for &o in octaves {
        out.push(v(
            format!("wood {o} octaves"),
            "octaves",
            RenderSettings { bench: with_octaves(o), band_limited_wood: false, ..base.clone() },
        ));
    }
    // Band-limited turbulence (the default, up to the material's octaves) up to 8 octaves.
    out.push(v(
        "wood band-limited (8 max)".into(),
        "octaves",
        RenderSettings { bench: with_octaves(8), band_limited_wood: true, ..base.clone() },
    ));
    out.push(v("standard Z".into(), "depth", RenderSettings { reversed_z: false, ..base.clone() }));
    // The contour methods, drawn over the default (contours cost a post-pass variant). Judged
    // like every variant, against the reference's lines (the depth-normal detector on exact
    // depth and normals); tests/lines.rs judges each against its own 8× truth.
    let with_contours = RenderSettings { contours: Some(true), ..base.clone() };
    out.push(v("lines: geometry (vs detector truth)".into(), "contours", with_contours.clone()));
    for (name, detector) in [
        ("lines: depth + normal", ContourDetector::DepthNormal),
        ("lines: absolute depth", ContourDetector::AbsoluteDepth),
    ] {
        let mut variant = with_contours.clone();
        variant.contour.detector = detector;
        out.push(v(name.into(), "contours", variant));
    }
    for aa in Antialiasing::ALL.into_iter().filter(|&a| a != base.aa) {
        out.push(v(format!("aa {}", aa.name()), "anti-aliasing", RenderSettings { aa, ..base.clone() }));
    }
    for scale in [0.5, 0.75] {
        let mut variant = v(format!("render scale {scale}"), "render scale", base.clone());
        variant.scale = scale;
        out.push(variant);
    }
    out
}
