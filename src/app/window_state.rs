//! What the viewer knows of its window between frames: the size it last heard of (and
//! whether the swapchain must follow), and the mouse for the camera drags.

use winit::dpi::PhysicalSize;

/// The window's size as the viewer last heard it.
#[derive(Default)]
pub struct WindowSize {
    pub size: PhysicalSize<u32>,
    pub minimized: bool,
    /// The swapchain no longer fits (resized, suboptimal or out of date).
    pub recreate: bool,
    /// Resized events received, repeats included (reported at exit).
    pub events: u64,
}

impl WindowSize {
    pub fn resized(&mut self, size: PhysicalSize<u32>) {
        self.events += 1;
        if size == self.size {
            return; // repeated same-size events change nothing
        }
        self.size = size;
        self.minimized = size.width == 0 || size.height == 0;
        self.recreate |= !self.minimized;
    }
}

/// Mouse state for the camera drags and clicks.
#[derive(Default)]
pub struct Pointer {
    cursor: Option<(f64, f64)>,
    pub left: bool,
    pub right: bool,
    /// How far the cursor went since the left button went down (pixels, summed).
    travel: f64,
}

/// A left press and release that moved the cursor less than this is a click, not a drag.
const CLICK_TRAVEL_PX: f64 = 4.0;
/// Orbit turn per pixel of drag (radians).
const ORBIT_RAD_PER_PX: f64 = 0.006;

/// What a cursor move with a button held does to the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drag {
    /// Left button: orbit by the move in pixels.
    Orbit(f64, f64),
    /// Right button: look around (fly) by the move in pixels.
    Look(f64, f64),
}

impl Pointer {
    /// The left button went down or up; returns the cursor's pixel when that was a click.
    pub fn left_button(&mut self, down: bool) -> Option<(f64, f64)> {
        let click = !down && self.left && self.travel < CLICK_TRAVEL_PX;
        self.left = down;
        if down {
            self.travel = 0.0;
        }
        self.cursor.filter(|_| click)
    }

    /// Records the cursor at (`x`, `y`) and returns the drag since the last position.
    pub fn moved(&mut self, x: f64, y: f64) -> Option<Drag> {
        let drag = self.cursor.and_then(|(px, py)| {
            let (dx, dy) = (x - px, y - py);
            if !(dx.is_finite() && dy.is_finite()) {
                None
            } else if self.left {
                self.travel += dx.hypot(dy);
                Some(Drag::Orbit(dx, dy))
            } else if self.right {
                Some(Drag::Look(dx, dy))
            } else {
                None
            }
        });
        self.cursor = Some((x, y));
        drag
    }
}

/// What the mouse does to the camera: left-drag orbits, right-drag looks around, the wheel
/// zooms. Returns the cursor's pixel when the left button was clicked (pressed and released
/// without dragging): the viewer selects the node there.
pub fn camera_input(
    pointer: &mut Pointer,
    controls: &mut super::controls::Controls,
    event: &winit::event::WindowEvent,
) -> Option<(f64, f64)> {
    let (rig, invert_orbit) = (&mut controls.rig, controls.view.invert_orbit);
    use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
    match event {
        WindowEvent::MouseInput { state, button, .. } => {
            let down = *state == ElementState::Pressed;
            match button {
                MouseButton::Left => return pointer.left_button(down),
                MouseButton::Right => pointer.right = down,
                _ => {}
            }
        }
        WindowEvent::CursorMoved { position, .. } => match pointer.moved(position.x, position.y) {
            Some(Drag::Orbit(dx, dy)) => {
                // The scene follows the cursor, as in Blender and three.js' OrbitControls:
                // dragging right turns it right (the camera left), dragging down tips its top
                // towards the viewer (the camera up).
                let sign = if invert_orbit { -1.0 } else { 1.0 };
                rig.orbit(sign * dx * ORBIT_RAD_PER_PX, -sign * dy * ORBIT_RAD_PER_PX)
            }
            Some(Drag::Look(dx, dy)) => rig.look(dx * 0.004, -dy * 0.004),
            None => {}
        },
        WindowEvent::MouseWheel { delta, .. } => {
            let steps = match delta {
                MouseScrollDelta::LineDelta(_, y) => *y as f64,
                MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
            };
            if steps.is_finite() {
                rig.zoom(steps);
            }
        }
        _ => {}
    }
    None
}

/// The display's event loop, or an error that says what is missing in the user's terms (winit's
/// own message carries the path of its source file).
pub fn open_display() -> anyhow::Result<winit::event_loop::EventLoop<()>> {
    let unset = |name: &str| std::env::var_os(name).is_none_or(|v| v.is_empty());
    if unset("DISPLAY") && unset("WAYLAND_DISPLAY") && unset("WAYLAND_SOCKET") {
        anyhow::bail!(
            "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); `illum capture` renders headless"
        );
    }
    winit::event_loop::EventLoop::new().map_err(|e| {
        let message = e.to_string();
        // "os error at /…/winit-…/src/…/mod.rs:LINE: the reason": keep the reason.
        let reason = message
            .rsplit_once(".rs:")
            .and_then(|(_, rest)| rest.split_once(": "))
            .map_or(message.as_str(), |(_, r)| r);
        anyhow::anyhow!("cannot open a window: {reason}; `illum capture` renders headless")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_drags() {
        let mut ws = WindowSize::default();
        ws.resized(PhysicalSize::new(100, 50));
        assert!(ws.recreate && !ws.minimized);
        ws.recreate = false;
        ws.resized(PhysicalSize::new(100, 50));
        assert!(!ws.recreate, "the same size again changes nothing");
        ws.resized(PhysicalSize::new(0, 0));
        assert!(ws.minimized && !ws.recreate);
        assert_eq!(ws.events, 3);
        let mut p = Pointer::default();
        assert_eq!(p.moved(10.0, 10.0), None);
        p.left = true;
        assert_eq!(p.moved(13.0, 9.0), Some(Drag::Orbit(3.0, -1.0)));
        p.left = false;
        assert_eq!(p.moved(f64::NAN, 0.0), None);
        // A press and release in place is a click at the cursor; a drag is not.
        let mut p = Pointer::default();
        p.moved(40.0, 30.0);
        assert_eq!(p.left_button(true), None);
        assert_eq!(p.left_button(false), Some((40.0, 30.0)));
        p.left_button(true);
        p.moved(43.0, 34.0);
        assert_eq!(p.left_button(false), None, "5 px of drag orbits, it does not select");
        assert_eq!(p.left_button(false), None, "a release without a press is no click");
    }
}
