//! What the viewer's input does to its state, free of windows and GPUs (tested directly).

use super::input::Action;
use super::particle_clock::ParticleClock;
use super::rig::CameraRig;
use super::state::ViewState;
use crate::common::settings::{Antialiasing, Model, RenderSettings};

/// Side effects an action asks the viewer for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    None,
    Screenshot,
    Save,
    PrintKeys,
    TogglePanel,
    Quit,
}

pub struct Controls {
    pub rig: CameraRig,
    pub home: CameraRig,
    pub view: ViewState,
    /// Held movement keys: (forward, right, up) per key.
    pub held: Vec<(i8, i8, i8)>,
    pub particles: ParticleClock,
}

impl Controls {
    pub fn new(rig: CameraRig, home: CameraRig, view: ViewState) -> Self {
        Self { rig, home, view, held: Vec::new(), particles: ParticleClock::default() }
    }

    pub fn press(&mut self, action: Action) -> Effect {
        if let Some(view) = view_after(self.view, action) {
            self.view = view;
            return Effect::None;
        }
        match action {
            Action::NextModel
            | Action::ToggleContours
            | Action::ToggleWood
            | Action::ToggleCompare
            | Action::NextAntialiasing
            | Action::NextShadows => {}
            Action::ToggleParticles => self.particles.hidden = !self.particles.hidden,
            Action::PauseParticles => self.particles.toggle_pause(),
            Action::RestartParticles => self.particles.restart(),
            Action::ResetCamera => self.rig = self.home,
            Action::Screenshot => return Effect::Screenshot,
            Action::SaveState => return Effect::Save,
            Action::PrintKeys => return Effect::PrintKeys,
            Action::TogglePanel => return Effect::TogglePanel,
            Action::Quit => return Effect::Quit,
            Action::Move(f, r, u) => {
                if !self.held.contains(&(f, r, u)) {
                    self.held.push((f, r, u));
                }
            }
        }
        Effect::None
    }

    pub fn release(&mut self, action: Action) {
        if let Action::Move(f, r, u) = action {
            self.held.retain(|m| *m != (f, r, u));
        }
    }

    /// Applies held movement for `dt` seconds (speed scales with the orbit distance).
    pub fn tick(&mut self, dt: f64) {
        let (mut f, mut r, mut u) = (0.0, 0.0, 0.0);
        for (a, b, c) in &self.held {
            f += *a as f64;
            r += *b as f64;
            u += *c as f64;
        }
        if f != 0.0 || r != 0.0 || u != 0.0 {
            let speed = self.rig.distance().max(0.5) * dt.clamp(0.0, 0.1);
            self.rig.fly(f * speed, r * speed, u * speed);
        }
    }

    /// The frame's settings: the view's choices over `base`, the particles at the clock's
    /// steps of `time_step` (none where `base` turns them off).
    pub fn settings(&self, base: &RenderSettings, time_step: f64) -> RenderSettings {
        self.settings_of(self.view, base, time_step)
    }

    /// [`settings`](Self::settings) with `view` for the controls' own view.
    pub fn settings_of(&self, view: ViewState, base: &RenderSettings, time_step: f64) -> RenderSettings {
        RenderSettings {
            particle_time: base.particle_time.map(|_| self.particles.steps as f64 * time_step),
            particle_epoch: self.particles.epoch,
            particles_visible: !self.particles.hidden,
            model: view.model,
            contours: Some(view.contours),
            wood: view.wood,
            compare: view.compare,
            aa: view.aa,
            shadows: crate::common::shadows::ShadowParams { mode: view.shadows, ..base.shadows },
            ..base.clone()
        }
    }

    /// "illum — Gooch | contours on | wood on | 12.3 ms"
    /// `frame_ms`: the recent frames' interval, `None` for a still scene drawn on demand.
    pub fn title(&self, frame_ms: Option<f64>, gpu_ms: Option<f64>) -> String {
        let models = if self.view.compare {
            format!("{} (side by side)", Model::ALL.map(label).join(" | "))
        } else {
            label(self.view.model).to_string()
        };
        let gpu = gpu_ms.map(|g| format!(", GPU {g:.1} ms")).unwrap_or_default();
        let frames = frame_ms.map_or("drawn on change".to_string(), |ms| format!("{ms:.1} ms"));
        format!(
            "illum — {models} | contours {} | wood {} | AA {} | shadows {} | {frames}{gpu}",
            if self.view.contours { "on" } else { "off" },
            if self.view.wood { "on" } else { "off" },
            self.view.aa.name(),
            self.view.shadows.name()
        )
    }
}

impl Controls {
    /// The views one key (M, C, T, V) away, and the view under every anti-aliasing method
    /// (X cycles them): what the viewer makes pipelines for while idle.
    pub fn reachable(&self) -> Vec<ViewState> {
        let keys = [Action::NextModel, Action::ToggleContours, Action::ToggleWood, Action::ToggleCompare];
        let mut views: Vec<ViewState> = keys.iter().filter_map(|&a| view_after(self.view, a)).collect();
        views.extend(Antialiasing::ALL.map(|aa| ViewState { aa, ..self.view }));
        views
    }
}

/// The view after `action`, for the actions that change it.
fn view_after(view: ViewState, action: Action) -> Option<ViewState> {
    let mut v = view;
    match action {
        Action::NextModel => {
            v.model = v.model.next();
            // Each model brings its default contours (on with Gooch); C overrides.
            v.contours = v.model == Model::Gooch;
        }
        Action::ToggleContours => v.contours = !v.contours,
        Action::ToggleWood => v.wood = !v.wood,
        Action::ToggleCompare => v.compare = !v.compare,
        Action::NextAntialiasing => v.aa = v.aa.next(),
        Action::NextShadows => v.shadows = v.shadows.next(),
        _ => return None,
    }
    Some(v)
}

pub fn label(model: Model) -> &'static str {
    match model {
        Model::BlinnPhong => "Blinn-Phong",
        Model::Gooch => "Gooch",
        Model::Pbr => "PBR",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::camera::Camera;

    #[test]
    fn keys_change_the_view_state() {
        let rig = CameraRig::from_camera(&Camera::default());
        let mut c = Controls::new(rig, rig, ViewState::default());
        assert_eq!(c.press(Action::NextModel), Effect::None);
        assert_eq!(c.view.model, Model::Gooch);
        assert!(c.view.contours);
        c.press(Action::ToggleContours);
        assert!(!c.view.contours);
        c.press(Action::ToggleWood);
        assert!(!c.view.wood);
        c.press(Action::ToggleCompare);
        assert!(c.view.compare);
        assert!(c.title(Some(10.0), None).contains("side by side"));
        assert!(c.title(None, Some(3.0)).contains("drawn on change, GPU 3.0 ms"), "a still scene: no interval");
        c.press(Action::Move(1, 0, 0));
        c.tick(0.05);
        assert_ne!(c.rig.eye, rig.eye);
        c.release(Action::Move(1, 0, 0));
        c.press(Action::ResetCamera);
        assert_eq!(c.rig, rig);
        assert_eq!(c.press(Action::Quit), Effect::Quit);
        assert_eq!(c.press(Action::Screenshot), Effect::Screenshot);
    }

    /// B cycles the view's shadow mode, which the frame's settings take, the title names and
    /// the saved view keeps (absent from an older file: auto).
    #[test]
    fn b_cycles_the_shadow_mode_of_the_view() {
        use crate::common::shadows::ShadowMode;
        let rig = CameraRig::from_camera(&Camera::default());
        let mut c = Controls::new(rig, rig, ViewState::default());
        assert!(c.title(None, None).contains("shadows auto"));
        for mode in [ShadowMode::On, ShadowMode::Off, ShadowMode::Auto] {
            assert_eq!(c.press(Action::NextShadows), Effect::None);
            assert_eq!(c.view.shadows, mode);
            assert_eq!(c.settings(&RenderSettings::default(), 1.0 / 60.0).shadows.mode, mode);
            assert!(c.title(None, None).contains(&format!("shadows {}", mode.name())), "{}", c.title(None, None));
        }
        c.press(Action::NextShadows);
        let look = super::super::state::SceneLook::from(c.view);
        let text = serde_json::to_string(&look).expect("a scene's look as JSON");
        assert!(text.contains(r#""shadows":"on""#), "{text}");
        let back: super::super::state::SceneLook = serde_json::from_str(&text).expect("read back");
        assert_eq!(back.shadows, ShadowMode::On);
        let older = text.replace(r#","shadows":"on""#, "");
        let older: super::super::state::SceneLook = serde_json::from_str(&older).expect("a look saved before shadows");
        assert_eq!(older.shadows, ShadowMode::Auto);
    }
}
