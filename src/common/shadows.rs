//! Shadows as a frame is asked for them — which lights cast, with what filter and map — the
//! one decision the renderer's shadow maps and the reference's visibility rays both follow.

use super::settings::{Model, RenderSettings};
use crate::scene::light::Light;
use serde::{Deserialize, Serialize};

/// Which lights cast shadows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ShadowMode {
    /// The lights whose `shadows` key is set, except under Gooch (technical illustration
    /// draws no shadows).
    #[default]
    Auto,
    /// Every light, under every model.
    On,
    /// None.
    Off,
}

impl ShadowMode {
    pub const ALL: [ShadowMode; 3] = [ShadowMode::Auto, ShadowMode::On, ShadowMode::Off];

    pub fn name(self) -> &'static str {
        match self {
            ShadowMode::Auto => "auto",
            ShadowMode::On => "on",
            ShadowMode::Off => "off",
        }
    }

    /// The viewer's key cycles auto → on → off.
    pub fn next(self) -> ShadowMode {
        match self {
            ShadowMode::Auto => ShadowMode::On,
            ShadowMode::On => ShadowMode::Off,
            ShadowMode::Off => ShadowMode::Auto,
        }
    }
}

/// How a shadow map is filtered where a pixel looks it up. Every tap is a bilinear depth
/// comparison (the sampler's 2×2-texel percentage-closer filter, Reeves, Salesin & Cook 1987).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ShadowFilter {
    /// One tap: a 2×2-texel bilinear comparison.
    Hard,
    /// A 2×2 grid of taps a texel apart: a 3×3-texel tent.
    #[default]
    Pcf,
}

impl ShadowFilter {
    pub const ALL: [ShadowFilter; 2] = [ShadowFilter::Pcf, ShadowFilter::Hard];

    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::Hard => "hard",
            ShadowFilter::Pcf => "pcf",
        }
    }

    /// The shaders' id (`SHADOW_FILTER_*`).
    pub fn index(self) -> u32 {
        use crate::shader_interface as si;
        match self {
            ShadowFilter::Hard => si::SHADOW_FILTER_HARD,
            ShadowFilter::Pcf => si::SHADOW_FILTER_PCF,
        }
    }

    /// Texels from the lookup point to the filter's farthest tap, plus the bilinear tap's own
    /// texel: how far the normal offset must lift a receiver (`render::shadow_fit`).
    pub fn reach_texels(self) -> f64 {
        match self {
            ShadowFilter::Hard => 1.0,
            // Taps half a texel out.
            ShadowFilter::Pcf => 1.5,
        }
    }
}

/// What the frame's shadows are: the bench's variants, the defaults what a user gets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShadowParams {
    pub mode: ShadowMode,
    pub filter: ShadowFilter,
    /// Texels along each side of every map (a cascade's, a spot's, a cube face's).
    pub map_size: u32,
    /// The most cascades a directional light's map is split into along the view's depth
    /// (fewer where one already covers the whole scene).
    pub cascades: u32,
}

impl Default for ShadowParams {
    fn default() -> Self {
        Self { mode: ShadowMode::Auto, filter: ShadowFilter::Pcf, map_size: 2048, cascades: 4 }
    }
}

/// The map sizes a frame may ask for.
pub const MAP_SIZES: std::ops::RangeInclusive<u32> = 64..=8192;
pub use crate::shader_interface::MAX_CASCADES;
pub use crate::shader_interface::MAX_SHADOWED_LIGHTS;

impl ShadowParams {
    /// Checks the values a command line or settings file may give.
    pub fn validate(&self) -> Result<(), String> {
        if !MAP_SIZES.contains(&self.map_size) {
            return Err(format!("shadow map size {} is outside {MAP_SIZES:?}", self.map_size));
        }
        if !(1..=MAX_CASCADES).contains(&self.cascades) {
            return Err(format!("shadow cascades {} must be 1 to {MAX_CASCADES}", self.cascades));
        }
        Ok(())
    }
}

impl RenderSettings {
    /// Whether `model`'s views draw shadows at all.
    pub fn shadows_in(&self, model: Model) -> bool {
        match self.shadows.mode {
            ShadowMode::Auto => model != Model::Gooch,
            ShadowMode::On => true,
            ShadowMode::Off => false,
        }
    }
}

/// Which of `lights` cast shadows in a frame with `settings` (in the views whose model
/// `shadows_in`): those asked for, up to [`MAX_SHADOWED_LIGHTS`] of them, in scene order.
pub fn casting(lights: &[Light], settings: &RenderSettings) -> Vec<bool> {
    let mut left = MAX_SHADOWED_LIGHTS;
    let any_view = settings.viewport_models().into_iter().any(|m| settings.shadows_in(m));
    lights
        .iter()
        .map(|l| {
            let asked = match settings.shadows.mode {
                ShadowMode::Auto => l.shadows,
                ShadowMode::On => true,
                ShadowMode::Off => false,
            };
            let casts = asked && left > 0 && any_view;
            left -= casts as usize;
            casts
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_follows_the_lights_and_spares_gooch() {
        let mut settings = RenderSettings::default();
        let lights: Vec<Light> = (0..6).map(|i| Light { shadows: i != 1, ..Light::default() }).collect();
        assert_eq!(casting(&lights, &settings), [true, false, true, true, true, false], "the first four that ask");
        settings.model = Model::Gooch;
        assert!(casting(&lights, &settings).iter().all(|c| !c), "Gooch alone: none");
        settings.compare = true;
        assert!(casting(&lights, &settings)[0] && !settings.shadows_in(Model::Gooch));
        settings.shadows.mode = ShadowMode::On;
        assert_eq!(casting(&lights, &settings), [true, true, true, true, false, false]);
        assert!(settings.shadows_in(Model::Gooch));
        settings.shadows.mode = ShadowMode::Off;
        assert!(casting(&lights, &settings).iter().all(|c| !c));
    }
}
