//! Scene hot reload: watches the files a scene was loaded from (the scene file, its OBJ and
//! MTL files) through `notify`, and says when one of them changed. Their folders are watched,
//! not the files, so an editor that saves by writing a new file and renaming it over the old
//! one is seen too.

use notify::{RecommendedWatcher, RecursiveMode, Watcher};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};

pub struct SceneWatch {
    _watcher: RecommendedWatcher,
    events: Receiver<notify::Result<notify::Event>>,
    files: Vec<PathBuf>,
}

/// A path as the watcher reports it: absolute, through symlinks where it exists.
fn resolved(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (absolute.parent().and_then(|p| p.canonicalize().ok()), absolute.file_name()) {
        (Some(folder), Some(name)) => folder.join(name),
        _ => absolute,
    }
}

impl SceneWatch {
    pub fn new(files: &[PathBuf]) -> notify::Result<Self> {
        let (tx, events) = channel();
        let mut watcher = notify::recommended_watcher(tx)?;
        let files: Vec<PathBuf> = files.iter().map(|f| resolved(f)).collect();
        let mut folders: Vec<&Path> = files.iter().filter_map(|f| f.parent()).collect();
        folders.sort();
        folders.dedup();
        for folder in folders {
            watcher.watch(folder, RecursiveMode::NonRecursive)?;
        }
        Ok(Self { _watcher: watcher, events, files })
    }

    /// Whether a watched file was written, created, renamed or removed since the last call.
    pub fn changed(&self) -> bool {
        let mut changed = false;
        while let Ok(event) = self.events.try_recv() {
            let Ok(event) = event else { continue };
            if event.kind.is_access() {
                continue;
            }
            changed |= event.paths.iter().any(|p| self.files.iter().any(|f| *f == resolved(p)));
        }
        changed
    }
}

/// Everything `scene` was read from, `path` (its scene file or bare OBJ) first.
pub fn sources(scene: &crate::scene::Scene, path: &Path) -> Vec<PathBuf> {
    let mut files = vec![path.to_path_buf()];
    files.extend(scene.meshes.iter().flat_map(|m| m.sources.iter().cloned()));
    files
}

/// A watch of `scene`'s files, or `None` (with a message) where the system refuses one.
pub fn watch(scene: &crate::scene::Scene, path: &Path) -> Option<SceneWatch> {
    match SceneWatch::new(&sources(scene, path)) {
        Ok(w) => Some(w),
        Err(e) => {
            eprintln!("illum: not watching {} for changes: {e}", path.display());
            None
        }
    }
}

/// What a reload did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reload {
    /// Nothing changed.
    None,
    /// The scene was replaced.
    Reloaded,
    /// The files changed but do not load: the scene stays, `Reloader::error` says why.
    Failed,
}

/// The viewer's scene file, watched; reloads it when it or a file it loaded changes.
pub struct Reloader {
    path: PathBuf,
    options: crate::scene::staging::ObjOptions,
    watch: Option<SceneWatch>,
    /// The last reload's error (file:line: …) until a good edit.
    pub error: Option<String>,
    /// Reload at the next poll whether or not a file changed (a bare OBJ's up axis did).
    pending: bool,
}

impl Reloader {
    /// Watches the files `scene` was loaded from `path` with.
    pub fn new(scene: &crate::scene::Scene, path: &Path, options: crate::scene::staging::ObjOptions) -> Self {
        Self { path: path.to_path_buf(), options, watch: watch(scene, path), error: None, pending: false }
    }

    /// Watches the scene at its new file `path` instead ("Save as").
    pub fn follow(&mut self, scene: &crate::scene::Scene, path: &Path) {
        *self = Self::new(scene, path, self.options);
    }

    /// The scene file (or bare OBJ) it reloads.
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn watching(&self) -> bool {
        self.watch.is_some()
    }

    /// A bare OBJ's up axis: another one reloads the model turned at the next poll.
    pub fn set_up(&mut self, up: crate::scene::up::Up) {
        if self.options.up != up && crate::scene::staging::is_model(&self.path) {
            self.options.up = up;
            self.pending = true;
        }
    }

    /// Reloads into `scene` if a watched file changed; a broken edit keeps `scene` as it is
    /// and says what is wrong on stderr. The camera stays the user's.
    pub fn poll(&mut self, scene: &mut crate::scene::Scene) -> Reload {
        if !std::mem::take(&mut self.pending) && !self.watch.as_ref().is_some_and(|w| w.changed()) {
            return Reload::None;
        }
        match crate::scene::staging::load_with(Some(&self.path), self.options) {
            Ok(mut fresh) => {
                fresh.camera = scene.camera;
                *scene = fresh;
                self.error = None;
                self.watch = watch(scene, &self.path);
                println!("reloaded {}", self.path.display());
                Reload::Reloaded
            }
            Err(e) => {
                eprintln!("illum: reload failed, keeping the last good scene: {e}");
                self.error = Some(e.to_string());
                Reload::Failed
            }
        }
    }
}
