//! Which scene a saved view belongs to: the demo, or a file by its absolute path and a mark
//! of its contents (so a moved file finds its view again).

use super::state::{SceneLook, ViewState, DEMO_KEY};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A file's name and the FNV-1a hash of its length and first MiB: the same file under another
/// path.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileMark {
    pub name: String,
    pub hash: String,
}

/// Bytes of a scene's file its mark hashes (with the file's length).
const MARK_BYTES: u64 = 1 << 20;

/// Which scene a view belongs to: the demo, or a file by its absolute path and its mark.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneKey {
    pub key: String,
    pub file: Option<FileMark>,
}

impl SceneKey {
    /// The key of the scene loaded from `path` (`None`: the demo).
    pub fn of(path: Option<&Path>) -> SceneKey {
        let Some(path) = path else { return SceneKey { key: DEMO_KEY.into(), file: None } };
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()).display().to_string();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // The file's length and its first MiB: enough to know a moved file, without reading a
        // large scan a second time.
        let mut head = Vec::new();
        let length = std::fs::File::open(path)
            .and_then(|f| {
                let length = f.metadata()?.len();
                std::io::Read::read_to_end(&mut std::io::Read::take(f, MARK_BYTES), &mut head)?;
                Ok(length)
            })
            .unwrap_or(0);
        let fnv = |h: u64, b: u8| (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        let hash = length.to_le_bytes().iter().chain(&head).fold(0xcbf2_9ce4_8422_2325u64, |h, &b| fnv(h, b));
        SceneKey { key, file: Some(FileMark { name, hash: format!("{hash:016x}") }) }
    }
}

impl SceneKey {
    /// How a scene looks the first time: the default view, but a bare OBJ in its neutral
    /// material (its wood, sized to it, when T or `--texture on` asks).
    pub fn first_look(&self) -> SceneLook {
        let obj = self.file.as_ref().is_some_and(|f| crate::scene::staging::is_model(Path::new(&f.name)));
        SceneLook { wood: !obj, ..SceneLook::from(ViewState::default()) }
    }
}
