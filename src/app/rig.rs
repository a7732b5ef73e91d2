//! The viewer's camera rig: orbit around a target (mouse drag, wheel zoom) and fly with
//! yaw/pitch mouse look and WASD. Eye and target are kept consistent with yaw, pitch and
//! distance, so either control can follow the other.

use crate::scene::camera::Camera;
use glam::DVec3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraRig {
    pub eye: DVec3,
    /// The orbit centre ("center").
    pub target: DVec3,
    pub up: DVec3,
    /// Radians around +y; 0 looks down −z.
    pub yaw: f64,
    /// Radians above the horizon.
    pub pitch: f64,
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
}

const MAX_PITCH: f64 = 1.55;

impl CameraRig {
    pub fn from_camera(c: &Camera) -> Self {
        let d = c.target - c.eye;
        let len = d.length().max(1e-9);
        let pitch = (d.y / len).clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH);
        let yaw = d.x.atan2(-d.z);
        let mut rig = Self {
            eye: c.eye,
            target: c.target,
            up: DVec3::Y,
            yaw,
            pitch,
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
        };
        rig.eye = rig.target - rig.forward() * len;
        rig
    }

    pub fn camera(&self) -> Camera {
        Camera {
            eye: self.eye,
            target: self.target,
            up: self.up,
            fov_y_deg: self.fov_y_deg,
            near: self.near,
            far: self.far,
        }
    }

    pub fn forward(&self) -> DVec3 {
        DVec3::new(self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), -self.yaw.cos() * self.pitch.cos())
    }

    pub fn distance(&self) -> f64 {
        (self.target - self.eye).length()
    }

    /// Orbit: turn around the target by mouse motion (radians).
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        let dist = self.distance();
        self.yaw = wrap(self.yaw + d_yaw);
        self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
        self.eye = self.target - self.forward() * dist;
    }

    /// Fly look: turn the view around the eye.
    pub fn look(&mut self, d_yaw: f64, d_pitch: f64) {
        let dist = self.distance();
        self.yaw = wrap(self.yaw + d_yaw);
        self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
        self.target = self.eye + self.forward() * dist;
    }

    /// Zoom: scale the distance to the target (wheel steps; positive comes closer).
    pub fn zoom(&mut self, steps: f64) {
        let dist = (self.distance() * 0.9f64.powf(steps)).clamp(self.near * 2.0, self.far * 0.5);
        self.eye = self.target - self.forward() * dist;
    }

    /// Fly: move eye and target together, in view-relative axes (forward, right, up).
    pub fn fly(&mut self, forward: f64, right: f64, up: f64) {
        let f = self.forward();
        let r = f.cross(DVec3::Y).normalize_or_zero();
        let delta = f * forward + r * right + DVec3::Y * up;
        self.eye += delta;
        self.target += delta;
    }

    pub fn validate(&self) -> Result<(), String> {
        let ok = self.eye.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && [self.yaw, self.pitch, self.fov_y_deg, self.near, self.far].iter().all(|v| v.is_finite());
        if !ok {
            return Err("camera has a non-finite value".into());
        }
        if !(self.near > 0.0 && self.far > self.near && self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Err(format!("camera near {} / far {} / fov {} out of range", self.near, self.far, self.fov_y_deg));
        }
        Ok(())
    }
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_keeps_distance_and_target_look_keeps_eye() {
        let mut r = CameraRig::from_camera(&Camera::default());
        let (t, d) = (r.target, r.distance());
        assert!((r.eye - Camera::default().eye).length() < 1e-9);
        r.orbit(0.5, 0.2);
        assert_eq!(r.target, t);
        assert!((r.distance() - d).abs() < 1e-9);
        let e = r.eye;
        r.look(-0.3, 0.1);
        assert_eq!(r.eye, e);
        r.orbit(0.0, 10.0);
        assert!(r.pitch <= MAX_PITCH);
        r.fly(1.0, 0.5, 0.0);
        r.zoom(3.0);
        assert!(r.validate().is_ok() && r.camera().view().is_finite());
    }
}
