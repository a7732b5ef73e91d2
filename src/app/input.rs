//! The viewer's key map: physical keys (layout independent) to actions.

use winit::keyboard::KeyCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    NextModel,
    ToggleContours,
    ToggleTexture,
    ToggleCompare,
    Screenshot,
    ResetCamera,
    SaveState,
    PrintKeys,
    Quit,
    /// Held keys: fly movement (forward, right, up) in units of −1, 0, 1.
    Move(i8, i8, i8),
}

/// (key, action, description) — the key map, printed at start and with H.
pub const KEYMAP: &[(KeyCode, Action, &str)] = &[
    (KeyCode::KeyM, Action::NextModel, "M        switch illumination model (Blinn-Phong / Gooch)"),
    (KeyCode::KeyC, Action::ToggleContours, "C        contour lines on/off"),
    (KeyCode::KeyT, Action::ToggleTexture, "T        procedural wood texture on/off"),
    (KeyCode::KeyV, Action::ToggleCompare, "V        side-by-side comparison (one viewport per model)"),
    (KeyCode::KeyP, Action::Screenshot, "P        save a screenshot PNG"),
    (KeyCode::KeyR, Action::ResetCamera, "R        reset the camera"),
    (KeyCode::F5, Action::SaveState, "F5       save camera and view settings now"),
    (KeyCode::KeyH, Action::PrintKeys, "H        print this key map"),
    (KeyCode::Escape, Action::Quit, "Escape   quit (saves state)"),
    (KeyCode::KeyW, Action::Move(1, 0, 0), "W A S D  fly forward / left / back / right"),
    (KeyCode::KeyS, Action::Move(-1, 0, 0), ""),
    (KeyCode::KeyA, Action::Move(0, -1, 0), ""),
    (KeyCode::KeyD, Action::Move(0, 1, 0), ""),
    (KeyCode::Space, Action::Move(0, 0, 1), "Space / Shift  fly up / down"),
    (KeyCode::ShiftLeft, Action::Move(0, 0, -1), ""),
];

pub fn action_for(key: KeyCode) -> Option<Action> {
    KEYMAP.iter().find(|(k, _, _)| *k == key).map(|(_, a, _)| *a)
}

pub fn keymap_text() -> String {
    let mut s = String::from("illum viewer keys:\n");
    for (_, _, text) in KEYMAP {
        if !text.is_empty() {
            s.push_str("  ");
            s.push_str(text);
            s.push('\n');
        }
    }
    s.push_str("  mouse    left-drag orbits, right-drag looks around (fly), wheel zooms\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_has_a_key() {
        for a in [Action::NextModel, Action::ToggleContours, Action::ToggleTexture, Action::ToggleCompare, Action::Screenshot, Action::ResetCamera, Action::SaveState, Action::PrintKeys, Action::Quit] {
            assert!(KEYMAP.iter().any(|(_, b, _)| *b == a), "{a:?}");
        }
        assert_eq!(action_for(KeyCode::KeyM), Some(Action::NextModel));
        assert_eq!(action_for(KeyCode::KeyZ), None);
    }
}
