//! The viewer's persisted state: camera and view settings as versioned JSON in the user's
//! config folder. Written atomically (temp file in the same folder, fsync, rename), never
//! with non-finite values; a corrupt or invalid file is kept aside and reported, never
//! silently overwritten; a missing file is the first run.

use super::rig::CameraRig;
use crate::common::settings::{Antialiasing, Model};
use crate::files::{self, LoadError, LoadErrorKind};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const STATE_VERSION: u32 = 1;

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
}

fn no_aa() -> Antialiasing {
    Antialiasing::Off
}

impl Default for ViewState {
    fn default() -> Self {
        let aa = crate::common::settings::RenderSettings::default().aa;
        Self { model: Model::BlinnPhong, contours: false, wood: true, compare: false, aa }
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedState {
    pub version: u32,
    pub camera: CameraRig,
    pub view: ViewState,
    /// Absent in files written before it existed: the window opens at its default size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<WindowPlacement>,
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
    let state: SavedState = serde_json::from_str(text).map_err(|e| LoadError::json_in(origin, text, &e))?;
    if state.version != STATE_VERSION {
        return Err(LoadError::value(origin, format!("state version {} is not {STATE_VERSION}", state.version)));
    }
    state.camera.validate().map_err(|e| LoadError::value(origin, e))?;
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
    state.camera.validate().map_err(|e| format!("not saving {}: {e}", path.display()))?;
    files::replaceable(path).map_err(|e| format!("not saving over it: {e}"))?;
    let mut json = serde_json::to_string_pretty(state).map_err(|e| e.to_string())?;
    json.push('\n');
    files::write_atomic(path, json.as_bytes())
}

/// The camera, view and window placement to start from: the saved ones, or `home` and the
/// defaults (with a one-line message) when there are none or they are unusable.
pub fn restore(path: Option<&Path>, home: CameraRig) -> (CameraRig, ViewState, Option<WindowPlacement>) {
    match path.map(load) {
        None | Some(Loaded::FirstRun) => (home, ViewState::default(), None),
        Some(Loaded::Restored(s)) => (s.camera, s.view, s.window),
        Some(Loaded::NotAFile { reason }) => {
            eprintln!("illum: the saved state was unusable ({reason}); left it as it is and started from defaults");
            (home, ViewState::default(), None)
        }
        Some(Loaded::Corrupt { reason, kept }) => {
            eprintln!(
                "illum: the saved state was unusable ({reason}); kept it as {} and started from defaults",
                kept.display()
            );
            (home, ViewState::default(), None)
        }
    }
}

/// [`save`], saying on stderr when it cannot.
pub fn save_or_say(path: &Path, state: &SavedState) {
    if let Err(e) = save(path, state) {
        eprintln!("illum: could not save the view state: {e}");
    }
}
