//! A scene reloaded with a rewritten OBJ frees the meshes it replaces: 40 versions of a torus
//! growing from 2,500 to 22,000 vertices, each loaded as the viewer's hot reload loads it and
//! rendered for a few frames, leave one loaded mesh on the GPU and the process's live heap
//! (every byte Rust allocated and has not freed, counted by this test's allocator) within
//! 64 KB of what loads of the largest version left.

mod common;

use illum::common::settings::RenderSettings;
use std::fmt::Write;
use std::path::PathBuf;

/// A torus of `n` × `n` quads as OBJ text (no normals: they are made, as for a scan).
fn torus(n: usize) -> String {
    let mut text = String::new();
    for i in 0..n {
        for j in 0..n {
            let (u, v) = (i as f64 / n as f64 * std::f64::consts::TAU, j as f64 / n as f64 * std::f64::consts::TAU);
            let r = 1.0 + 0.35 * v.cos();
            let _ = writeln!(text, "v {:.6} {:.6} {:.6}", r * u.cos(), 0.35 * v.sin(), r * u.sin());
        }
    }
    for i in 0..n {
        for j in 0..n {
            let at = |a: usize, b: usize| (a % n) * n + (b % n) + 1;
            let _ = writeln!(text, "f {} {} {} {}", at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    text
}

/// The system allocator, counting the bytes live. Resident memory would not do: it moves
/// between two levels about 30 MB apart from one load to the next and stays at either for a
/// while (the driver's and the C allocator's own), whatever was loaded.
struct Counting;

static LIVE: std::sync::atomic::AtomicIsize = std::sync::atomic::AtomicIsize::new(0);

// SAFETY: every call is forwarded to the system allocator with the caller's layout; the count
// is only bookkeeping beside it.
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, std::sync::atomic::Ordering::Relaxed);
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        LIVE.fetch_sub(layout.size() as isize, std::sync::atomic::Ordering::Relaxed);
        // SAFETY: `ptr` came from this allocator (the system's) with `layout`.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size as isize - layout.size() as isize, std::sync::atomic::Ordering::Relaxed);
        // SAFETY: `ptr` came from this allocator with `layout`, as realloc requires.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The bytes Rust has allocated in this process and not freed.
fn resident() -> u64 {
    LIVE.load(std::sync::atomic::Ordering::Relaxed).max(0) as u64
}

#[test]
fn reloading_a_rewritten_obj_frees_what_it_replaces() {
    let Some(mut h) = common::headless(160, 90) else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("model.obj");
    let settings = RenderSettings { particle_time: None, ..RenderSettings::default() };
    let load = |h: &mut common::TestGpu, n: usize| {
        std::fs::write(&path, torus(n)).expect("write the OBJ");
        let mut scene = illum::scene::staging::load(Some(&path)).expect("load");
        h.capture(&mut scene, &settings, 3).expect("render");
    };
    // A first small load (the driver's lazily made state: compiled shaders, its allocator's
    // first blocks, which a fresh clone's first run measured as growth), one load of the
    // largest version (148 × 148: 21,904 vertices), then the 40 rewrites.
    load(&mut h, 50);
    load(&mut h, 148);
    // Each end is the least of three loads of the largest version: a leak raises that floor.
    let floor = |h: &mut common::TestGpu| {
        (0..3)
            .map(|_| {
                load(h, 148);
                resident()
            })
            .min()
            .unwrap_or(0)
    };
    let (first, meshes_first) = (floor(&mut h), h.renderer.resident_meshes());
    for version in 0..40 {
        load(&mut h, 50 + version * 98 / 39);
    }
    let (last, meshes_last) = (floor(&mut h), h.renderer.resident_meshes());
    eprintln!(
        "live heap {} bytes after the first loads, {} after 40 reloads; meshes on the GPU {meshes_first} -> {meshes_last}",
        first, last
    );
    assert_eq!(meshes_last, meshes_first, "the old versions' meshes stay on the GPU");
    // One version's mesh alone is over half a megabyte: a leak of any would show many times.
    assert!(last < first + (64 << 10), "the live heap grew {first} -> {last}");
    common::finish(h);
}
