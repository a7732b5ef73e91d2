//! Hostile input: every file in tests/hostile/ gives its clear error (naming the file), never
//! a panic; syntax seen in the wild (tests/wild/) loads; devices, FIFOs, escaping symlinks and
//! bad output paths are refused at once; every case ends within 5 s and 1 GB, measured; and
//! random or mutated bytes never panic the OBJ, scene or state loaders.

mod common;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/hostile")
}

#[test]
fn every_hostile_file_gives_its_clear_error() {
    let manifest = std::fs::read_to_string(corpus().join("expected.tsv")).expect("manifest");
    let mut count = 0;
    let mut failures = Vec::new();
    for line in manifest.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let (name, expected) = line.split_once('\t').expect("file<TAB>fragment");
        let expected: Vec<&str> = expected.split('\t').collect();
        let path = corpus().join(name);
        let result = catch_unwind(AssertUnwindSafe(|| illum::scene::staging::load(Some(&path))));
        count += 1;
        match result {
            Err(_) => failures.push(format!("{name}: PANICKED")),
            Ok(Ok(_)) => failures.push(format!("{name}: loaded without error")),
            Ok(Err(error)) => {
                let message = error.to_string();
                for fragment in &expected {
                    if !message.contains(fragment) {
                        failures.push(format!("{name}: error {message:?} lacks {fragment:?}"));
                    }
                }
                if !message.contains(name) {
                    failures.push(format!("{name}: error {message:?} does not name the file"));
                }
                if message.contains('\n') {
                    failures.push(format!("{name}: error is not one line: {message:?}"));
                }
                // User text is quoted at most ~80 characters (long-name.json has 5,000).
                if message.chars().count() > 400 {
                    failures.push(format!("{name}: error of {} characters", message.chars().count()));
                }
            }
        }
    }
    assert!(count >= 20, "the corpus has only {count} files");
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Exporters' OBJ syntax and byte-order marks load, with the triangle (or node) count the
/// file holds and the note about what was dropped.
#[test]
fn syntax_from_the_wild_loads() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/wild");
    let manifest = std::fs::read_to_string(dir.join("expected.tsv")).expect("manifest");
    let mut failures = Vec::new();
    for line in manifest.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split('\t').collect();
        let (name, count, note) = (fields[0], fields[1].parse::<usize>().expect("count"), fields[2]);
        let path = dir.join(name);
        let (got, notes) = if name.ends_with(".obj") {
            let bytes = std::fs::read(&path).expect("read");
            match illum::scene::obj::parse_with_notes(&bytes, name, &dir, &dir, None) {
                Ok((mesh, notes)) => (mesh.triangle_count(), notes),
                Err(e) => {
                    failures.push(format!("{name}: {e}"));
                    continue;
                }
            }
        } else {
            match illum::scene::file::load(&path) {
                Ok(scene) => (scene.nodes.len(), Vec::new()),
                Err(e) => {
                    failures.push(format!("{name}: {e}"));
                    continue;
                }
            }
        };
        if got != count {
            failures.push(format!("{name}: {got} instead of {count}"));
        }
        if note != "-" && !notes.iter().any(|n| n.contains(note)) {
            failures.push(format!("{name}: no note {note:?} in {notes:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn errors_name_the_line_and_field() {
    let error = illum::scene::file::parse(
        "{\"version\": 1,\n \"nodes\": [\n  {\"name\": \"a\", \"colour\": 1}\n ]}",
        "x.json",
        None,
    )
    .unwrap_err();
    let message = error.to_string();
    assert!(message.starts_with("x.json:3:"), "{message}");
    assert!(message.contains("colour"), "{message}");
    assert_eq!((error.origin.as_str(), error.line), ("x.json", Some(3)), "the position is typed too");
    assert!(matches!(error.kind, illum::scene::LoadErrorKind::Syntax(_)), "{error:?}");
    let error = illum::scene::obj::parse(b"v 0 0 0\nv 1 0 0\nv 0 nan 0\n", "m.obj", Path::new("."), Path::new("."))
        .unwrap_err();
    let message = error.to_string();
    assert!(message.starts_with("m.obj:3:"), "{message}");
    assert!(matches!(error.kind, illum::scene::LoadErrorKind::Value(_)), "{error:?}");
}

/// A small deterministic generator (no extra dependency).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// `seed` with one to four of the numbers in its first 20 kB (a glTF's JSON) replaced.
fn renumber(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let tokens: [&[u8]; 10] =
        [b"-1", b"0", b"3", b"1e9", b"4294967295", b"99999999999", b"5121", b"5125", b"null", b"[]"];
    let mut bytes = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(bytes.len().min(20_000));
        if bytes[at].is_ascii_digit() {
            let end =
                (at..bytes.len()).find(|&e| !(bytes[e].is_ascii_digit() || bytes[e] == b'.')).unwrap_or(bytes.len());
            let token = tokens[rng.below(tokens.len())];
            bytes.splice(at..end, token.iter().copied());
        }
    }
    bytes
}

fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for _ in 0..1 + rng.below(8) {
        let at = rng.below(bytes.len() + 1);
        match rng.below(4) {
            0 if !bytes.is_empty() => {
                let i = at.min(bytes.len() - 1);
                bytes[i] = rng.next() as u8;
            }
            1 if !bytes.is_empty() => {
                bytes.truncate(at);
            }
            2 => {
                let tokens: [&[u8]; 10] =
                    [b"nan", b"-1", b"1e999", b"\"", b"{", b"]", b"f 1 2 3\n", b"v 1 2 3\n", b"/", b"99999999999"];
                let t = tokens[rng.below(tokens.len())];
                bytes.splice(at..at, t.iter().copied());
            }
            _ => bytes.insert(at, rng.next() as u8),
        }
    }
    bytes
}

#[test]
fn random_and_mutated_bytes_never_panic_the_loaders() {
    let scene_seed = illum::scene::demo::DEMO_JSON.as_bytes();
    let obj_seed =
        std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/torus.obj")).expect("torus.obj");
    let state_seed = br#"{"version":1,"camera":{"eye":[0,1,4],"target":[0,0,0],"up":[0,1,0],"yaw":0,"pitch":-0.2,"fov_y_deg":45,"near":0.1,"far":100},"view":{"model":"gooch","contours":true,"texture":true,"compare":false}}"#;
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models/gltf");
    let gltf_seed = std::fs::read(models.join("SimpleSparseAccessor.gltf")).expect("SimpleSparseAccessor.gltf");
    let glb_seed = std::fs::read(models.join("CesiumMan.glb")).expect("CesiumMan.glb");
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for i in 0..1200 {
        let seed: &[u8] = if i % 2 == 0 { &gltf_seed } else { &glb_seed };
        let bytes = match i % 10 {
            0 => (0..rng.below(300)).map(|_| rng.next() as u8).collect(),
            // A number of the JSON replaced by another (an index, a count, a type): what reaches
            // the validator and the accessors as a well-formed file with a bad value.
            1..=3 => renumber(seed, &mut rng),
            _ => mutate(seed, &mut rng),
        };
        let options = illum::scene::gltf::Options { scene: None, crease_deg: None };
        let result =
            catch_unwind(AssertUnwindSafe(|| illum::scene::gltf::parse(&bytes, "fuzz.gltf", &models, options)));
        assert!(result.is_ok(), "the glTF loader panicked on input {i} (seed {})", i % 2);
        if let Ok(Ok(file)) = result {
            let inserted =
                catch_unwind(AssertUnwindSafe(|| file.insert(&mut illum::scene::Scene::default(), None, None)));
            assert!(inserted.is_ok(), "inserting glTF input {i} panicked");
        }
    }
    for i in 0..3000 {
        let (seed, kind): (&[u8], usize) = match i % 3 {
            0 => (scene_seed, 0),
            1 => (&obj_seed[..obj_seed.len().min(4000)], 1),
            _ => (state_seed, 2),
        };
        let bytes =
            if i % 10 == 0 { (0..rng.below(300)).map(|_| rng.next() as u8).collect() } else { mutate(seed, &mut rng) };
        let result = catch_unwind(AssertUnwindSafe(|| {
            let text = String::from_utf8_lossy(&bytes);
            match kind {
                0 => drop(illum::scene::file::parse(&text, "fuzz.json", None)),
                1 => drop(illum::scene::obj::parse(&bytes, "fuzz.obj", Path::new("."), Path::new("."))),
                _ => drop(illum::app::state::parse(&text, "fuzz-state.json")),
            }
        }));
        assert!(result.is_ok(), "loader {kind} panicked on input {i}: {:?}", String::from_utf8_lossy(&bytes));
    }
}

/// Every hostile file, and the inputs no repository can hold (devices, FIFOs, symlinks made
/// here), through the real binary: each ends within 5 s and 1 GB resident, measured with
/// wait4, and says what is wrong in one line.
#[test]
fn hostile_runs_end_quickly_in_bounded_memory() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("hostile-runs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    for name in ["pipe.json", "pipe.obj"] {
        common::mkfifo(&dir.join(name));
    }
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.obj")).expect("symlink");
    std::fs::write(dir.join("outside.mtl"), "newmtl m\n").expect("mtl");
    std::fs::create_dir_all(dir.join("model")).expect("model dir");
    std::os::unix::fs::symlink("../outside.mtl", dir.join("model/m.mtl")).expect("symlink");
    std::fs::write(dir.join("model/linked.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("obj");
    let out = ["--out", "o.png", "--size", "16x16", "--frames", "1"];
    let capture = |scene: &str| -> Vec<String> {
        let mut a = vec!["capture".to_string(), "--scene".into(), scene.into()];
        a.extend(out.iter().map(|s| s.to_string()));
        a
    };
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        (capture("/dev/zero"), "is a device, not a regular file"),
        (capture("/dev/urandom"), "is a device, not a regular file"),
        (capture("zero.obj"), "is a device, not a regular file"),
        (capture("pipe.json"), "is a FIFO (named pipe), not a regular file"),
        (capture("pipe.obj"), "is a FIFO (named pipe), not a regular file"),
        (capture("model/linked.obj"), "material library \"m.mtl\" must be a relative path inside"),
        (vec!["capture".into(), "--out".into(), "x.jpg".into()], "give the name a .png extension"),
        (vec!["capture".into(), "--out".into(), "no/such/folder/x.png".into()], "does not exist"),
        (vec!["capture".into(), "--out".into(), "/dev/full".into()], "give the name a .png extension"),
    ];
    // Needs a Vulkan driver (CI installs lavapipe); elsewhere the loader's absence is the error.
    if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") || Path::new("/usr/share/vulkan/icd.d").is_dir() {
        cases.push((vec!["devices".into(), "--device".into(), "nosuchgpu".into()], "no Vulkan device matches"));
    }
    let manifest = std::fs::read_to_string(corpus().join("expected.tsv")).expect("manifest");
    for line in manifest.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let (name, expected) = line.split_once('\t').expect("file<TAB>fragment");
        // The first fragment: the command line's own message is the same error.
        let first = expected.split('\t').next().unwrap_or(expected);
        cases.push((capture(&corpus().join(name).display().to_string()), first));
    }
    let mut failures = Vec::new();
    for (args, expected) in &cases {
        let words: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, stderr, seconds, mb) = common::measured_run(&dir, &words);
        let said = stderr.lines().find(|l| l.starts_with("illum: ")).unwrap_or("");
        eprintln!(
            "{:<60} {seconds:>5.2} s {mb:>6.0} MB  {}",
            words.join(" "),
            said.chars().take(120).collect::<String>()
        );
        if ok || !said.contains(expected) || seconds > 5.0 || mb > 1024.0 {
            failures.push(format!(
                "{words:?}: ok {ok}, {seconds:.2} s, {mb:.0} MB, stderr {stderr:?}, expected {expected:?}"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A state path that is a FIFO or a device is read without blocking, left exactly as it is
/// (never renamed aside), and never written over.
#[test]
fn state_paths_that_are_not_regular_files_are_left_alone() {
    use illum::app::state::{self, Loaded};
    use std::os::unix::fs::FileTypeExt as _;
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("state-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let fifo = dir.join("state.json");
    common::mkfifo(&fifo);
    for path in [fifo.clone(), PathBuf::from("/dev/null")] {
        let (tx, rx) = std::sync::mpsc::channel();
        let p = path.clone();
        std::thread::spawn(move || {
            let _ = tx.send(state::load(&p));
        });
        let loaded = rx.recv_timeout(std::time::Duration::from_secs(5)).expect("state::load returns within 5 s");
        assert!(matches!(loaded, Loaded::NotAFile { .. }), "{}: {loaded:?}", path.display());
        let saved = state::SavedState::default().with_view(
            &state::SceneKey::of(None),
            illum::app::rig::CameraRig::from_camera(&illum::scene::camera::Camera::default()),
            state::ViewState::default(),
            None,
        );
        let refused = state::save(&path, &saved).unwrap_err();
        assert!(refused.contains("not a regular file"), "{refused}");
    }
    let meta = std::fs::symlink_metadata(&fifo).expect("the FIFO is still there");
    assert!(meta.file_type().is_fifo(), "still a FIFO, not renamed or replaced");
    assert!(std::fs::metadata("/dev/null").expect("/dev/null").file_type().is_char_device());
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1, "nothing was written beside it");
}

/// An MTL library that is a FIFO neither hangs the OBJ loader nor stops it: the material is
/// left at its default, the mesh loads. A state file with a byte-order mark is restored.
#[test]
fn a_fifo_material_library_and_a_bom_state_file() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("mtl-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    common::mkfifo(&dir.join("pipe.mtl"));
    let obj = b"mtllib pipe.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n".to_vec();
    let (tx, rx) = std::sync::mpsc::channel();
    let folder = dir.clone();
    std::thread::spawn(move || {
        let _ = tx.send(illum::scene::obj::parse(&obj, "m.obj", &folder, &folder).map(|m| m.triangle_count()));
    });
    let loaded = rx.recv_timeout(std::time::Duration::from_secs(5)).expect("the OBJ loads within 5 s");
    assert_eq!(loaded.map_err(|e| e.to_string()), Ok(1));

    let state = "\u{feff}{\"version\":1,\"camera\":{\"eye\":[0,1,4],\"target\":[0,0,0],\"up\":[0,1,0],\"yaw\":0,\
                 \"pitch\":-0.2,\"fov_y_deg\":45,\"near\":0.1,\"far\":100},\"view\":{\"model\":\"gooch\",\
                 \"contours\":true,\"texture\":true,\"compare\":false}}";
    let path = dir.join("state.json");
    std::fs::write(&path, state).expect("state");
    let loaded = illum::app::state::load(&path);
    assert!(matches!(loaded, illum::app::state::Loaded::Restored(_)), "{loaded:?}");
}
