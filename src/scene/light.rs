//! Lights: directional (from a direction), point (at a position) and spot (at a position,
//! shining down a cone), with colour and intensity; point and spot lights with the
//! inverse-square falloff and range window of KHR_lights_punctual where `falloff` is set.

use glam::DVec3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightKind {
    /// `vector` is the direction towards the light.
    Directional,
    /// `vector` is the light's position.
    Point,
    /// `vector` is the light's position; it shines along `direction` within its cone.
    Spot,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Light {
    pub kind: LightKind,
    pub vector: DVec3,
    pub color: [f64; 3],
    pub intensity: f64,
    /// Point and spot lights: irradiance falls as the inverse square of the distance
    /// (KHR_lights_punctual). Off by default, so a scene written before lights fell off keeps
    /// its look; glTF's lights have it.
    #[serde(skip_serializing_if = "is_false")]
    pub falloff: bool,
    /// With `falloff`: the distance where the light ends, reached smoothly (KHR_lights_punctual's
    /// window); none: infinite.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<f64>,
    /// Spot lights: the direction the cone points (need not be unit length).
    #[serde(skip_serializing_if = "is_down")]
    pub direction: DVec3,
    /// Spot lights: the half-angles (degrees) where the cone's falloff begins and ends.
    #[serde(skip_serializing_if = "is_zero")]
    pub inner_cone_deg: f64,
    #[serde(skip_serializing_if = "is_default_outer")]
    pub outer_cone_deg: f64,
    /// The light casts shadows (where the frame's shadow mode is `auto`, the default). Off
    /// by default, so a scene written before lights cast shadows keeps its look.
    #[serde(skip_serializing_if = "is_false")]
    pub shadows: bool,
}

fn is_false(v: &bool) -> bool {
    !v
}
fn is_down(v: &DVec3) -> bool {
    *v == DVec3::NEG_Y
}
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
fn is_default_outer(v: &f64) -> bool {
    *v == DEFAULT_OUTER_CONE_DEG
}

/// KHR_lights_punctual's default outer cone half-angle (π/4).
pub const DEFAULT_OUTER_CONE_DEG: f64 = 45.0;

impl Default for Light {
    fn default() -> Self {
        Self {
            kind: LightKind::Directional,
            vector: DVec3::new(0.5, 1.0, 0.8),
            color: [1.0, 1.0, 1.0],
            intensity: 1.0,
            falloff: false,
            range: None,
            direction: DVec3::NEG_Y,
            inner_cone_deg: 0.0,
            outer_cone_deg: DEFAULT_OUTER_CONE_DEG,
            shadows: false,
        }
    }
}

impl Light {
    /// The light colour times intensity.
    pub fn radiance(&self) -> DVec3 {
        DVec3::from(self.color) * self.intensity
    }

    /// Unit direction from `pos` towards the light (zero when undefined).
    pub fn direction_from(&self, pos: DVec3) -> DVec3 {
        let v = match self.kind {
            LightKind::Directional => self.vector,
            LightKind::Point | LightKind::Spot => self.vector - pos,
        };
        v * (1.0 / v.dot(v).max(1e-16).sqrt())
    }

    /// What reaches `pos`: the unit direction towards the light and the colour it arrives
    /// with — `radiance()` times the distance falloff (with `falloff`: KHR_lights_punctual's
    /// max(min(1 − (d/range)⁴, 1), 0) / d², d at least [`MIN_DISTANCE`]) and a spot's cone
    /// (its reference code: clamp((cos θ − cos outer) / (cos inner − cos outer), 0, 1)², θ from
    /// the cone's axis) — the one lighting path every model shades with.
    pub fn arriving(&self, pos: DVec3) -> (DVec3, DVec3) {
        let l = self.direction_from(pos);
        if self.kind == LightKind::Directional {
            return (l, self.radiance());
        }
        let mut scale = 1.0;
        if self.falloff {
            let d = (self.vector - pos).length().max(MIN_DISTANCE);
            let window = self.range.map_or(1.0, |r| (1.0 - (d / r).powi(4)).clamp(0.0, 1.0));
            scale = window / (d * d);
        }
        if self.kind == LightKind::Spot {
            let (angle_scale, angle_offset) = self.cone();
            let axis = self.direction * (1.0 / self.direction.length().max(1e-16));
            let cd = axis.dot(-l);
            scale *= (cd * angle_scale + angle_offset).clamp(0.0, 1.0).powi(2);
        }
        (l, self.radiance() * scale)
    }

    /// A spot's cone as the shader takes it: (scale, offset) with attenuation
    /// clamp(cos θ · scale + offset, 0, 1)².
    pub fn cone(&self) -> (f64, f64) {
        let (inner, outer) = (self.inner_cone_deg.to_radians().cos(), self.outer_cone_deg.to_radians().cos());
        let scale = 1.0 / (inner - outer).max(1e-3);
        (scale, -outer * scale)
    }

    /// Checks the values a scene file may give: finite, a range above 0, the cone's angles
    /// in 0 ≤ inner < outer ≤ 90°. The message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let finite = self.vector.is_finite()
            && self.direction.is_finite()
            && self.intensity.is_finite()
            && self.color.iter().all(|c| c.is_finite());
        if !finite {
            return Err("has a non-finite value".into());
        }
        if self.range.is_some_and(|r| !(r > 0.0 && r.is_finite())) {
            return Err(format!("range must be a positive number, got {:?}", self.range));
        }
        let (inner, outer) = (self.inner_cone_deg, self.outer_cone_deg);
        if !(0.0 <= inner && inner < outer && outer <= 90.0) {
            return Err(format!(
                "inner_cone_deg {inner} and outer_cone_deg {outer} must satisfy 0 <= inner < outer <= 90"
            ));
        }
        Ok(())
    }
}

/// The nearest distance the falloff divides by: a surface through the light's position is lit
/// as if a millimetre away (finite, where 1/d² would be infinite).
pub const MIN_DISTANCE: f64 = 1e-3;

#[cfg(test)]
mod tests {
    use super::*;

    fn point(falloff: bool, range: Option<f64>) -> Light {
        Light { kind: LightKind::Point, vector: DVec3::ZERO, falloff, range, ..Light::default() }
    }

    #[test]
    fn falloff_is_inverse_square_inside_its_window_and_off_by_default() {
        let at = |l: &Light, d: f64| l.arriving(DVec3::new(d, 0.0, 0.0)).1.x;
        assert_eq!(at(&point(false, None), 3.0), 1.0, "a scene file's point light keeps its look");
        let square = point(true, None);
        assert!((at(&square, 2.0) - 0.25).abs() < 1e-12 && (at(&square, 4.0) - 1.0 / 16.0).abs() < 1e-12);
        let windowed = point(true, Some(4.0));
        // d = 2: (1 − (1/2)⁴) / 4; at and beyond the range, nothing.
        assert!((at(&windowed, 2.0) - (1.0 - 1.0 / 16.0) / 4.0).abs() < 1e-12);
        assert_eq!((at(&windowed, 4.0), at(&windowed, 9.0)), (0.0, 0.0));
        assert!(at(&square, 0.0).is_finite(), "at the light itself");
    }

    #[test]
    fn a_spot_is_full_inside_its_inner_cone_and_dark_outside_its_outer_one() {
        let spot = Light {
            kind: LightKind::Spot,
            vector: DVec3::new(0.0, 1.0, 0.0),
            direction: DVec3::NEG_Y,
            inner_cone_deg: 20.0,
            outer_cone_deg: 40.0,
            ..Light::default()
        };
        let at = |deg: f64| {
            let r = deg.to_radians();
            spot.arriving(DVec3::new(r.tan(), 0.0, 0.0)).1.x
        };
        assert!((at(0.0) - 1.0).abs() < 1e-12 && (at(19.0) - 1.0).abs() < 1e-12);
        assert_eq!(at(41.0), 0.0);
        let (c20, c40, c30) = (20f64.to_radians().cos(), 40f64.to_radians().cos(), 30f64.to_radians().cos());
        assert!((at(30.0) - ((c30 - c40) / (c20 - c40)).powi(2)).abs() < 1e-12);
    }
}
