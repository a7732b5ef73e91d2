//! The viewer's key map: physical keys (layout independent) to actions.

use winit::keyboard::KeyCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    NextModel,
    ToggleContours,
    ToggleWood,
    ToggleCompare,
    NextAntialiasing,
    ToggleParticles,
    NextShadows,
    PauseParticles,
    RestartParticles,
    Screenshot,
    ResetCamera,
    SaveState,
    PrintKeys,
    TogglePanel,
    Quit,
    /// Held keys: fly movement (forward, right, up) in units of −1, 0, 1.
    Move(i8, i8, i8),
}

/// One row of the key map.
pub struct Binding {
    pub key: KeyCode,
    /// The key's name in scripts (`--script`) and tests: "M", "F5", "Escape", "Space", ...
    pub name: &'static str,
    pub action: Action,
    /// The line printed for it (empty: covered by the line of a neighbouring key).
    pub help: &'static str,
}

const fn bind(key: KeyCode, name: &'static str, action: Action, help: &'static str) -> Binding {
    Binding { key, name, action, help }
}

/// The key map, printed at start and with H; the one list of keys, names and actions.
pub const KEYMAP: &[Binding] = &[
    bind(KeyCode::KeyM, "M", Action::NextModel, "M        switch illumination model (Blinn-Phong / Gooch / PBR)"),
    bind(KeyCode::KeyC, "C", Action::ToggleContours, "C        contour lines on/off"),
    bind(KeyCode::KeyT, "T", Action::ToggleWood, "T        procedural wood texture on/off"),
    bind(KeyCode::KeyV, "V", Action::ToggleCompare, "V        side-by-side comparison (one viewport per model)"),
    bind(
        KeyCode::KeyX,
        "X",
        Action::NextAntialiasing,
        "X        anti-aliasing: analytic / MSAA 4x / SSAA 2x2 / FXAA / off",
    ),
    bind(KeyCode::KeyG, "G", Action::ToggleParticles, "G        particles shown / hidden (they keep moving)"),
    bind(
        KeyCode::KeyB,
        "B",
        Action::NextShadows,
        "B        shadows: auto (the lights that ask, none under Gooch) / on / off",
    ),
    bind(KeyCode::KeyK, "K", Action::PauseParticles, "K        pause / resume the particle simulation"),
    bind(KeyCode::KeyE, "E", Action::RestartParticles, "E        restart the particle emitters"),
    bind(KeyCode::KeyP, "P", Action::Screenshot, "P        save a screenshot PNG"),
    bind(KeyCode::KeyR, "R", Action::ResetCamera, "R        reset the camera"),
    bind(KeyCode::F5, "F5", Action::SaveState, "F5       save camera and view settings now"),
    bind(KeyCode::F1, "F1", Action::TogglePanel, "F1       the panel: live parameters, frame times, scene graph"),
    bind(KeyCode::KeyH, "H", Action::PrintKeys, "H        print this key map"),
    bind(KeyCode::Escape, "Escape", Action::Quit, "Escape   quit (saves state)"),
    bind(KeyCode::KeyW, "W", Action::Move(1, 0, 0), "W A S D  fly forward / left / back / right"),
    bind(KeyCode::KeyS, "S", Action::Move(-1, 0, 0), ""),
    bind(KeyCode::KeyA, "A", Action::Move(0, -1, 0), ""),
    bind(KeyCode::KeyD, "D", Action::Move(0, 1, 0), ""),
    bind(KeyCode::Space, "Space", Action::Move(0, 0, 1), "Space / Shift  fly up / down"),
    bind(KeyCode::ShiftLeft, "Shift", Action::Move(0, 0, -1), ""),
];

pub fn action_for(key: KeyCode) -> Option<Action> {
    KEYMAP.iter().find(|b| b.key == key).map(|b| b.action)
}

/// The key a script names ("M", "m", "F5", "Escape"): letters in either case.
pub fn key_by_name(name: &str) -> Option<KeyCode> {
    KEYMAP.iter().find(|b| b.name.eq_ignore_ascii_case(name)).map(|b| b.key)
}

pub fn keymap_text() -> String {
    let mut s = String::from("illum viewer keys:\n");
    for binding in KEYMAP.iter().filter(|b| !b.help.is_empty()) {
        s.push_str("  ");
        s.push_str(binding.help);
        s.push('\n');
    }
    s.push_str("  mouse    left-drag orbits, right-drag looks around (fly), wheel zooms\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_has_a_key() {
        for a in [
            Action::NextModel,
            Action::ToggleContours,
            Action::ToggleWood,
            Action::ToggleCompare,
            Action::ToggleParticles,
            Action::NextShadows,
            Action::PauseParticles,
            Action::RestartParticles,
            Action::Screenshot,
            Action::ResetCamera,
            Action::SaveState,
            Action::PrintKeys,
            Action::Quit,
        ] {
            assert!(KEYMAP.iter().any(|b| b.action == a), "{a:?}");
        }
        assert_eq!(action_for(KeyCode::KeyM), Some(Action::NextModel));
        assert_eq!(action_for(KeyCode::KeyZ), None);
        assert_eq!(key_by_name("m"), Some(KeyCode::KeyM));
        assert_eq!(key_by_name("Escape"), Some(KeyCode::Escape));
        assert_eq!(key_by_name("F6"), None);
        let names: std::collections::HashSet<_> = KEYMAP.iter().map(|b| b.name.to_ascii_uppercase()).collect();
        assert_eq!(names.len(), KEYMAP.len(), "every key has its own name");
    }
}
