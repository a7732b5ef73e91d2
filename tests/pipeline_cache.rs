//! The pipeline cache file: a first run writes it (keyed, checksummed), a second run loads
//! it without a message, and a damaged file is ignored with a message naming it, then
//! replaced by a good one — every run under validation with 0 messages.

mod common;

use std::path::Path;
use std::process::Command;

fn capture(cache: &Path, out: &Path) -> String {
    let run = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["capture", "--frames", "1", "--size", "160x90", "--validation", "--out"])
        .arg(out)
        .env("ILLUM_PIPELINE_CACHE", cache)
        .output()
        .expect("run illum capture");
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned() + &String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("0 validation messages"), "{stderr}");
    stderr
}

fn is_ours(cache: &Path) -> bool {
    std::fs::read(cache).is_ok_and(|b| b.starts_with(b"ILLUMPC1") && b.len() >= 32 + 32)
}

#[test]
fn pipeline_cache_is_written_reused_and_a_damaged_one_replaced() {
    if !common::validation_available() {
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("pipeline-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let (cache, out) = (dir.join("cache").join("pipelines.bin"), dir.join("frame.png"));
    let first = capture(&cache, &out);
    assert!(is_ours(&cache), "the first run writes the cache (its folder created)");
    assert!(!first.contains("pipeline cache"), "no file yet is no message: {first}");
    let second = capture(&cache, &out);
    assert!(!second.contains("ignored"), "{second}");
    // Damage the payload: the checksum catches it.
    let mut bytes = std::fs::read(&cache).expect("cache");
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(&cache, &bytes).expect("damage");
    let third = capture(&cache, &out);
    assert!(third.contains("ignored (damaged"), "{third}");
    assert!(third.contains(&cache.display().to_string()), "the message names the file: {third}");
    assert!(is_ours(&cache), "a damaged cache is replaced by a good one");
    // Not a cache at all.
    std::fs::write(&cache, b"hello").expect("write");
    assert!(capture(&cache, &out).contains("ignored (not an illum pipeline cache"));
    let _ = std::fs::remove_dir_all(&dir);
}
