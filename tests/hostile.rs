//! Hostile input: every file in tests/hostile/ gives its clear error (naming the file), never
//! a panic; and random or mutated bytes never panic the OBJ, scene or state loaders.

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
        let path = corpus().join(name);
        let result = catch_unwind(AssertUnwindSafe(|| illum::app::scene_arg::load(Some(&path))));
        count += 1;
        match result {
            Err(_) => failures.push(format!("{name}: PANICKED")),
            Ok(Ok(_)) => failures.push(format!("{name}: loaded without error")),
            Ok(Err(error)) => {
                let message = error.to_string();
                if !message.contains(expected) {
                    failures.push(format!("{name}: error {message:?} lacks {expected:?}"));
                }
                if !message.contains(name) {
                    failures.push(format!("{name}: error {message:?} does not name the file"));
                }
                if message.contains('\n') {
                    failures.push(format!("{name}: error is not one line: {message:?}"));
                }
            }
        }
    }
    assert!(count >= 20, "the corpus has only {count} files");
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
    let mut rng = Rng(0x9E3779B97F4A7C15);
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
