//! The viewer's panel (F1): shown or hidden, and run each frame with the scene, the view and
//! the timings it shows and edits.

use super::Viewer;
use anyhow::Result;

impl Viewer {
    /// Shows or hides the panel, making it on first use.
    pub(super) fn toggle_panel(&mut self) {
        if let (Some(gpu), Some(window)) = (self.gpu.as_ref(), self.window.as_ref()) {
            crate::app::overlay::toggle(&mut self.overlay, gpu, window);
        }
    }

    /// Runs the panel's UI for this frame (its edits apply to this frame).
    pub(super) fn run_panel(&mut self) -> Result<()> {
        let (Some(overlay), Some(window), Some(gpu)) = (self.overlay.as_mut(), self.window.as_ref(), self.gpu.as_ref())
        else {
            return Ok(());
        };
        let edits = crate::app::panel::Edits {
            scene: &mut self.scene,
            view: &mut self.controls.view,
            base: &mut self.base,
            selected: &mut self.panel_material,
            selection: &mut self.selection.node,
            save_to: self
                .reloader
                .as_ref()
                .map(crate::app::hot_reload::Reloader::path)
                .filter(|p| !crate::scene::staging::is_model(p)),
            saved: &mut self.panel_saved,
            save_as: &mut self.panel_save_as,
            request: &mut self.panel_request,
            obj: self.reloader.as_ref().is_some_and(|r| crate::scene::staging::is_model(r.path())),
        };
        let reload_error = self.reloader.as_ref().and_then(|r| r.error.as_deref());
        crate::app::overlay::run_frame(overlay, window, gpu, &self.stats, reload_error, edits)?;
        match self.panel_request.take() {
            // The new file is the scene from now on: watched, and what "Save" writes.
            Some(crate::app::panel::Request::Follow(path)) => {
                if let Some(r) = self.reloader.as_mut() {
                    r.follow(&self.scene, &path);
                }
            }
            Some(crate::app::panel::Request::View(camera)) => {
                self.controls.rig = crate::app::rig::CameraRig::from_camera(&camera);
            }
            None => {}
        }
        Ok(())
    }
}
