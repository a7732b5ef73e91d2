//! The camera and its projection conventions (Vulkan clip space, y down, depth in [0, 1]).

use glam::{DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: DVec3::new(0.0, 1.2, 4.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

/// Limits that keep every matrix finite: near = 0 or fov = 0° and 180° make the projection
/// singular, and far/near beyond about 1e7 exhausts f32 depth precision.
pub const MIN_NEAR: f64 = 1e-6;
pub const MAX_FAR_OVER_NEAR: f64 = 1e9;
pub const MIN_FOV_DEG: f64 = 0.01;
pub const MAX_FOV_DEG: f64 = 179.0;

impl Camera {
    /// The camera with near, far and fov clamped into the ranges that keep matrices finite
    /// (and a degenerate view direction replaced). Idempotent and cheap: the renderer and the
    /// reference call it every frame; [`sanitize_notes`](Self::sanitize_notes) says what it changes.
    pub fn sanitized(&self) -> Camera {
        self.sanitize().0
    }

    /// What [`sanitized`](Self::sanitized) changes, one note per value, for a warning at load.
    pub fn sanitize_notes(&self) -> Vec<String> {
        self.sanitize().1
    }

    // `!(x >= lo)` is meant: a NaN fails every range check and gets clamped.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn sanitize(&self) -> (Camera, Vec<String>) {
        let mut c = *self;
        let mut notes = Vec::new();
        if !(c.near >= MIN_NEAR) {
            notes.push(format!("near {} clamped to {MIN_NEAR}", c.near));
            c.near = MIN_NEAR;
        }
        if !(c.far > c.near * 1.0001) || c.far / c.near > MAX_FAR_OVER_NEAR {
            let far = (c.near * MAX_FAR_OVER_NEAR).min(c.far.max(c.near * 2.0));
            let far = if far.is_finite() { far } else { c.near * 1e3 };
            notes.push(format!("far {} clamped to {far}", c.far));
            c.far = far;
        }
        if !(c.fov_y_deg >= MIN_FOV_DEG && c.fov_y_deg <= MAX_FOV_DEG) {
            let fov = if c.fov_y_deg.is_nan() { 45.0 } else { c.fov_y_deg.clamp(MIN_FOV_DEG, MAX_FOV_DEG) };
            notes.push(format!("fov {} clamped to {fov}", c.fov_y_deg));
            c.fov_y_deg = fov;
        }
        let forward = c.target - c.eye;
        if !(forward.length() > 1e-12) || !forward.is_finite() {
            notes.push("eye equals target: looking down -z".into());
            c.target = c.eye - DVec3::Z;
        }
        if c.up.cross(c.target - c.eye).length_squared() < 1e-24 {
            c.up = if (c.target - c.eye).normalize().y.abs() > 0.9 { DVec3::Z } else { DVec3::Y };
        }
        (c, notes)
    }

    pub fn view(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Perspective projection into Vulkan clip space (y down). Reversed-Z maps near to 1 and
    /// far to 0 (clear to 0, compare GREATER); standard maps near to 0 and far to 1.
    pub fn projection(&self, aspect: f64, reversed_z: bool) -> DMat4 {
        perspective(self.fov_y_deg.to_radians(), aspect, self.near, self.far, reversed_z)
    }
}

/// See [`Camera::projection`]. With z = −z_view: reversed d = n(f − z)/(z(f − n)),
/// standard d = f(z − n)/(z(f − n)).
pub fn perspective(fov_y: f64, aspect: f64, n: f64, f: f64, reversed_z: bool) -> DMat4 {
    let fy = 1.0 / (fov_y * 0.5).tan();
    let fx = fy / aspect;
    let (a, b) = if reversed_z { (n / (f - n), n * f / (f - n)) } else { (f / (n - f), n * f / (n - f)) };
    DMat4::from_cols(
        DVec4::new(fx, 0.0, 0.0, 0.0),
        DVec4::new(0.0, -fy, 0.0, 0.0),
        DVec4::new(0.0, 0.0, a, -1.0),
        DVec4::new(0.0, 0.0, b, 0.0),
    )
}

/// 1 / z_view from a depth value (see shaders-glsl/include/depth.glsl).
pub fn inverse_view_z(d: f64, n: f64, f: f64, reversed_z: bool) -> f64 {
    if reversed_z {
        (n + d * (f - n)) / (n * f)
    } else {
        (f - d * (f - n)) / (n * f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depth_at(z: f64, reversed: bool) -> f64 {
        let p = perspective(1.0, 1.5, 0.1, 100.0, reversed) * DVec4::new(0.0, 0.0, -z, 1.0);
        p.z / p.w
    }

    #[test]
    fn reversed_and_standard_depth_ranges() {
        assert!((depth_at(0.1, true) - 1.0).abs() < 1e-12);
        assert!(depth_at(100.0, true).abs() < 1e-12);
        assert!(depth_at(0.1, false).abs() < 1e-12);
        assert!((depth_at(100.0, false) - 1.0).abs() < 1e-12);
        for reversed in [true, false] {
            for z in [0.2, 1.0, 7.5, 60.0] {
                let w = inverse_view_z(depth_at(z, reversed), 0.1, 100.0, reversed);
                assert!((1.0 / w - z).abs() < 1e-9 * z, "{z} {reversed}");
            }
        }
    }

    #[test]
    fn sanitized_keeps_matrices_finite() {
        let bad = Camera { near: 0.0, far: f64::INFINITY, fov_y_deg: 180.0, ..Camera::default() };
        let (c, notes) = (bad.sanitized(), bad.sanitize_notes());
        assert_eq!(notes.len(), 3);
        assert!(c.projection(1.0, true).is_finite() && c.projection(1.0, false).is_finite());
        let c = Camera { eye: DVec3::ZERO, target: DVec3::ZERO, ..Camera::default() }.sanitized();
        assert!(c.view().is_finite());
    }
}
