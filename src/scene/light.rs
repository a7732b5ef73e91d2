//! Lights: directional (from a direction) or point (at a position), with colour and intensity.

use glam::DVec3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightKind {
    /// `vector` is the direction towards the light.
    Directional,
    /// `vector` is the light's position; no distance falloff.
    Point,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Light {
    pub kind: LightKind,
    pub vector: DVec3,
    pub color: [f64; 3],
    pub intensity: f64,
}

impl Default for Light {
    fn default() -> Self {
        Self { kind: LightKind::Directional, vector: DVec3::new(0.5, 1.0, 0.8), color: [1.0, 1.0, 1.0], intensity: 1.0 }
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
            LightKind::Point => self.vector - pos,
        };
        v * (1.0 / v.dot(v).max(1e-16).sqrt())
    }
}
