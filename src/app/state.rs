//! The viewer's persisted state as versioned JSON in the user's config folder: per scene (the
//! demo, each scene file, each bare OBJ) its camera and view — model, contours, wood, side by
//! side; for every scene the anti-aliasing, the orbit's direction and the window's placement
//! (which scene a view is: `scene_key`). Written atomically
//! (temp file in the same folder, fsync, rename), never
//! with non-finite values; a corrupt or invalid file is kept aside and reported, never
//! silently overwritten; a missing file is the first run.

use super::rig::CameraRig;
pub use super::scene_key::{FileMark, SceneKey};
use crate::common::settings::{Antialiasing, Model};
use crate::common::shadows::ShadowMode;
use crate::files::{self, LoadError, LoadErrorKind};
use crate::scene::up::Up;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const STATE_VERSION: u32 = 2;

/// The key of the built-in demo scene.
pub const DEMO_KEY: &str = "demo";

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewState {
    pub model: Model,
    pub contours: bool,
    /// Procedural wood (written `texture` before it had its own name).
    #[serde(alias = "texture")]
    pub wood: bool,
    pub compare: bool,
    /// Absent in files written before anti-aliasing existed: off.
    #[serde(default = "no_aa")]
    pub aa: Antialiasing,
    /// A bare OBJ's up axis (`--up`, the panel's "up axis"): kept per scene.
    #[serde(default, skip_serializing_if = "is_y")]
    pub up: Up,
    /// Orbiting against the cursor (the panel's "invert orbit"): the same for every scene.
    #[serde(default, skip_serializing_if = "is_false")]
    pub invert_orbit: bool,
    /// Which lights cast shadows (B, the panel, `--shadows`); absent in older files: auto.
    #[serde(default, skip_serializing_if = "is_auto")]
    pub shadows: ShadowMode,
}

fn is_auto(mode: &ShadowMode) -> bool {
    *mode == ShadowMode::Auto
}

fn is_y(up: &Up) -> bool {
    *up == Up::Y
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn no_aa() -> Antialiasing {
    Antialiasing::Off
}

impl Default for ViewState {
    fn default() -> Self {
        let aa = crate::common::settings::RenderSettings::default().aa;
        Self {
            model: Model::BlinnPhong,
            contours: false,
            wood: true,
            compare: false,
            aa,
            up: Up::Y,
            invert_orbit: false,
            shadows: ShadowMode::Auto,
        }
    }
}

/// Where the viewer's window was: its inner size in pixels and, where the window system
/// reports it, its outer position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowPlacement {
    pub size: [u32; 2],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[i32; 2]>,
}

/// What one scene keeps of its view.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneLook {
    pub model: Model,
    pub contours: bool,
    pub wood: bool,
    pub compare: bool,
    /// A bare OBJ's up axis, turned to +y (absent: y).
    #[serde(default, skip_serializing_if = "is_y")]
    pub up: Up,
    /// Which lights cast shadows (B; absent in older files: auto).
    #[serde(default, skip_serializing_if = "is_auto")]
    pub shadows: ShadowMode,
}

/// A scene's saved view, and what finds it again when its file moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneView {
    pub camera: CameraRig,
    pub look: SceneLook,
    /// The scene's file: its name and a hash of its length and first MiB.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<FileMark>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedState {
    pub version: u32,
    /// Anti-aliasing: a method choice, the same for every scene.
    pub aa: Antialiasing,
    /// Orbit against the cursor (`ViewState::invert_orbit`), the same for every scene.
    #[serde(default, skip_serializing_if = "is_false")]
    pub invert_orbit: bool,
    /// Each scene's view, by [`SceneKey::key`].
    pub scenes: std::collections::BTreeMap<String, SceneView>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<WindowPlacement>,
}

impl Default for SavedState {
    fn default() -> Self {
        Self {
            version: STATE_VERSION,
            aa: ViewState::default().aa,
            invert_orbit: false,
            scenes: Default::default(),
            window: None,
        }
    }
}

/// Version 1: one camera and view for every scene (read, turned into the demo's).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedStateV1 {
    #[allow(dead_code)] // checked by `parse` before this is read
    version: u32,
    camera: CameraRig,
    view: ViewState,
    #[serde(default)]
    window: Option<WindowPlacement>,
}

impl SavedState {
    /// The view saved for `scene`: under its key, else (a moved file) under the one key whose
    /// file has the same name and bytes, said on stderr.
    pub fn view_of(&self, scene: &SceneKey) -> Option<&SceneView> {
        if let Some(view) = self.scenes.get(&scene.key) {
            return Some(view);
        }
        let mark = scene.file.as_ref()?;
        let (old, view) = self.scenes.iter().find(|(_, v)| v.file.as_ref() == Some(mark))?;
        eprintln!("illum: {} has no saved view; using that of {old}, the same file (moved?)", scene.key);
        Some(view)
    }
}

/// What loading found.
#[derive(Debug, PartialEq)]
pub enum Loaded {
    /// No file yet: the first run.
    FirstRun,
    Restored(SavedState),
    /// The file was unreadable or invalid; it was renamed to `kept`, defaults apply.
    Corrupt {
        reason: String,
        kept: PathBuf,
    },
    /// What is at the path is not a regular file (a FIFO, a device, a folder): it is left
    /// exactly as it is, defaults apply, and nothing will be saved over it.
    NotAFile {
        reason: String,
    },
}

/// The saved state is small; a larger file is not one.
pub const MAX_STATE_BYTES: u64 = 1 << 20;

/// `$XDG_CONFIG_HOME/illum/state.json`, else `$HOME/.config/illum/state.json`.
pub fn default_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .filter(|v| !v.is_empty() && Path::new(v).is_absolute())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").filter(|v| !v.is_empty()).map(|h| PathBuf::from(h).join(".config")))?;
    Some(base.join("illum").join("state.json"))
}

/// Where screenshots go: `$XDG_PICTURES_DIR`, else the pictures folder `user-dirs.dirs`
/// names (xdg-user-dirs), else `$HOME/Pictures`; `None` without a home.
pub fn pictures_folder() -> Option<PathBuf> {
    let absolute = |v: std::ffi::OsString| Some(PathBuf::from(v)).filter(|p| p.is_absolute());
    if let Some(dir) = std::env::var_os("XDG_PICTURES_DIR").and_then(absolute) {
        return Some(dir);
    }
    let home = std::env::var_os("HOME").filter(|v| !v.is_empty()).map(PathBuf::from)?;
    let config = std::env::var_os("XDG_CONFIG_HOME").and_then(absolute).unwrap_or_else(|| home.join(".config"));
    // Lines like XDG_PICTURES_DIR="$HOME/Pictures" (the file's own format).
    let named = std::fs::read_to_string(config.join("user-dirs.dirs")).ok().and_then(|text| {
        let line = text.lines().find_map(|l| l.trim().strip_prefix("XDG_PICTURES_DIR="))?;
        let value = line.trim_matches('"');
        let path = match value.strip_prefix("$HOME") {
            Some(rest) => home.join(rest.trim_start_matches('/')),
            None => PathBuf::from(value),
        };
        Some(path).filter(|p| p.is_absolute())
    });
    Some(named.unwrap_or_else(|| home.join("Pictures")))
}

/// Parses and validates state JSON (errors name the line).
pub fn parse(text: &str, origin: &str) -> Result<SavedState, LoadError> {
    let text = files::strip_bom(text);
    let json = |e: serde_json::Error| LoadError::json_in(origin, text, &e);
    let version =
        serde_json::from_str::<serde_json::Value>(text).map_err(json)?.get("version").and_then(|v| v.as_u64());
    let state = match version {
        Some(1) => {
            let old: SavedStateV1 = serde_json::from_str(text).map_err(json)?;
            let look = SceneLook::from(old.view);
            let demo = SceneView { camera: old.camera, look, file: None };
            let scenes = [(DEMO_KEY.to_string(), demo)].into();
            SavedState { version: STATE_VERSION, aa: old.view.aa, invert_orbit: false, scenes, window: old.window }
        }
        Some(v) if v == STATE_VERSION as u64 => serde_json::from_str::<SavedState>(text).map_err(json)?,
        Some(v) => return Err(LoadError::value(origin, format!("state version {v} is not 1 or {STATE_VERSION}"))),
        None => return Err(LoadError::value(origin, "no \"version\" number")),
    };
    for (key, view) in &state.scenes {
        view.camera.validate().map_err(|e| LoadError::value(origin, format!("scene {}: {e}", files::quote(key))))?;
    }
    if let Some(w) = state.window {
        if !w.size.iter().all(|v| (1..=16384).contains(v)) {
            return Err(LoadError::value(origin, format!("window size {:?} is outside 1..=16384", w.size)));
        }
    }
    Ok(state)
}

pub fn load(path: &Path) -> Loaded {
    match files::replaceable(path) {
        Ok(false) => return Loaded::FirstRun,
        Ok(true) => {}
        Err(reason) => return Loaded::NotAFile { reason },
    }
    let origin = path.display().to_string();
    let parsed = files::read_bytes(path, MAX_STATE_BYTES).and_then(|bytes| {
        let text = files::text(&bytes, &origin)?;
        parse(text, &origin)
    });
    match parsed {
        Ok(state) => Loaded::Restored(state),
        Err(LoadError { kind: LoadErrorKind::Io(e), .. }) if e.kind() == std::io::ErrorKind::NotFound => {
            Loaded::FirstRun
        }
        Err(error) => keep_aside(path, error),
    }
}

fn keep_aside(path: &Path, error: LoadError) -> Loaded {
    let reason = error.to_string();
    // Only a regular file is ever moved: what became something else since is left alone.
    if let Err(why) = files::replaceable(path) {
        return Loaded::NotAFile { reason: format!("{reason}; {why}") };
    }
    let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let mut kept = path.with_extension(format!("json.corrupt-{stamp}"));
    let mut n = 1;
    while kept.exists() {
        kept = path.with_extension(format!("json.corrupt-{stamp}-{n}"));
        n += 1;
    }
    match std::fs::rename(path, &kept) {
        Ok(()) => Loaded::Corrupt { reason, kept },
        // Could not move it: still never overwrite it; report where it stays.
        Err(e) => {
            Loaded::Corrupt { reason: format!("{reason} (and it could not be renamed: {e})"), kept: path.to_path_buf() }
        }
    }
}

/// Writes the state atomically. Refuses non-finite values rather than writing `null`, and
/// anything at the path that is not a regular file (the rename would replace a device node).
pub fn save(path: &Path, state: &SavedState) -> Result<(), String> {
    for view in state.scenes.values() {
        view.camera.validate().map_err(|e| format!("not saving {}: {e}", path.display()))?;
    }
    files::replaceable(path).map_err(|e| format!("not saving over it: {e}"))?;
    let mut json = serde_json::to_string_pretty(state).map_err(|e| e.to_string())?;
    json.push('\n');
    files::write_atomic(path, json.as_bytes())
}

/// What the viewer starts from: the saved state (the other scenes' views, kept when it
/// saves), this scene's camera and view, and the window's placement. A scene with no saved
/// view starts from `home` (its own camera) and the default view; an unusable file gives the
/// defaults with a one-line message.
pub fn restore(path: Option<&Path>, scene: &SceneKey, home: CameraRig) -> (SavedState, CameraRig, ViewState) {
    let saved = match path.map(load) {
        None | Some(Loaded::FirstRun) => SavedState::default(),
        Some(Loaded::Restored(s)) => s,
        Some(Loaded::NotAFile { reason }) => {
            eprintln!("illum: the saved state was unusable ({reason}); left it as it is and started from defaults");
            SavedState::default()
        }
        Some(Loaded::Corrupt { reason, kept }) => {
            eprintln!(
                "illum: the saved state was unusable ({reason}); kept it as {} and started from defaults",
                kept.display()
            );
            SavedState::default()
        }
    };
    let (rig, look) = match saved.view_of(scene) {
        Some(v) => (v.camera, v.look),
        None => (home, scene.first_look()),
    };
    let view = ViewState {
        model: look.model,
        contours: look.contours,
        wood: look.wood,
        compare: look.compare,
        aa: saved.aa,
        up: look.up,
        invert_orbit: saved.invert_orbit,
        shadows: look.shadows,
    };
    (saved, rig, view)
}

impl From<ViewState> for SceneLook {
    fn from(v: ViewState) -> Self {
        SceneLook {
            model: v.model,
            contours: v.contours,
            wood: v.wood,
            compare: v.compare,
            up: v.up,
            shadows: v.shadows,
        }
    }
}

impl SavedState {
    /// The state with `scene`'s camera and view (and the global anti-aliasing) set.
    pub fn with_view(
        &self,
        scene: &SceneKey,
        camera: CameraRig,
        view: ViewState,
        window: Option<WindowPlacement>,
    ) -> Self {
        let mut state = self.clone();
        let entry = SceneView { camera, look: SceneLook::from(view), file: scene.file.clone() };
        state.scenes.insert(scene.key.clone(), entry);
        state.aa = view.aa;
        state.invert_orbit = view.invert_orbit;
        state.window = window.or(self.window);
        state
    }
}

/// [`save`], saying on stderr when it cannot.
pub fn save_or_say(path: &Path, state: &SavedState) {
    if let Err(e) = save(path, state) {
        eprintln!("illum: could not save the view state: {e}");
    }
}
