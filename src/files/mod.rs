//! Reading and writing the user's files, one way for every input (OBJ, MTL, scene, state and
//! script files): opened without blocking (a FIFO or device answers at once), accepted only
//! when the opened handle is a regular file, read through a byte limit, a UTF-8 byte-order
//! mark skipped and UTF-16 refused by name; referenced files kept inside their folder
//! (lexically and through symlinks); outputs checked before any work is done.

mod error;

pub use error::{LoadError, LoadErrorKind};

use std::fs::File;
use std::io::Read as _;
use std::os::unix::fs::OpenOptionsExt as _;
use std::path::{Component, Path, PathBuf};

/// User text quoted in messages is cut to this many characters.
pub const QUOTE_CHARS: usize = 80;

/// Opens `path` for reading, checks that the handle is a regular file and reads at most
/// `limit` bytes of it (one more byte read is an error, so a file growing past the limit or a
/// size the file system misreports cannot slip through).
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, LoadError> {
    let origin = path.display().to_string();
    // O_NONBLOCK: opening a FIFO with no writer would otherwise wait for one, for ever.
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| LoadError::io(&origin, e))?;
    let meta = file.metadata().map_err(|e| LoadError::io(&origin, e))?;
    if !meta.is_file() {
        let what = kind_of(&meta.file_type());
        return Err(LoadError::value(origin, format!("is {what}, not a regular file; illum reads only regular files")));
    }
    if meta.len() > limit {
        return Err(LoadError::limit(origin, format!("{} bytes is over the {limit}-byte limit", meta.len())));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| LoadError::io(&origin, e))?;
    if bytes.len() as u64 > limit {
        return Err(LoadError::limit(origin, format!("more than {limit} bytes (it grew while read): over the limit")));
    }
    Ok(bytes)
}

/// [`read_bytes`], then [`text`].
pub fn read_text(path: &Path, limit: u64) -> Result<String, LoadError> {
    let bytes = read_bytes(path, limit)?;
    text(&bytes, &path.display().to_string()).map(str::to_owned)
}

/// The UTF-8 text of `bytes` without a leading byte-order mark; UTF-16 (by its byte-order
/// mark) and other non-UTF-8 bytes are errors that say so.
pub fn text<'a>(bytes: &'a [u8], origin: &str) -> Result<&'a str, LoadError> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        let order = if bytes[0] == 0xFF { "little-endian" } else { "big-endian" };
        let message = format!("UTF-16 text ({order} byte-order mark); save it as UTF-8");
        return Err(LoadError::new(origin, LoadErrorKind::Encoding(message)));
    }
    if let Some(message) = nul_bytes(bytes) {
        return Err(LoadError::new(origin, LoadErrorKind::Encoding(message)));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes)
        .map_err(|e| LoadError::new(origin, LoadErrorKind::Encoding(format!("not UTF-8 text ({e})"))))
}

/// What NUL bytes near the start say about a file no text format here allows them in: UTF-16
/// without a byte-order mark (every other byte NUL: ASCII characters in two bytes), or not text.
fn nul_bytes(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(4096)];
    let zeros = |parity: usize| head.iter().skip(parity).step_by(2).filter(|&&b| b == 0).count();
    let (even, odd) = (zeros(0), zeros(1));
    let pairs = head.len() / 2;
    match (even, odd) {
        (0, 0) => None,
        (0, n) if n * 2 >= pairs => Some("UTF-16 text (little-endian, no byte-order mark); save it as UTF-8".into()),
        (n, 0) if n * 2 >= pairs => Some("UTF-16 text (big-endian, no byte-order mark); save it as UTF-8".into()),
        _ => Some("not text: it holds NUL bytes".into()),
    }
}

/// `text` with a leading UTF-8 byte-order mark removed (for text that arrives as a string).
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// What kind of file system object a non-regular file is, for messages.
fn kind_of(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// `s` cut to at most `max` characters, and whether it was cut.
pub fn truncated(s: &str, max: usize) -> (&str, bool) {
    match s.char_indices().nth(max) {
        Some((at, _)) => (&s[..at], true),
        None => (s, false),
    }
}

/// User text for a message, quoted: at most [`QUOTE_CHARS`] characters, with an ellipsis
/// when cut.
pub fn quote(s: &str) -> String {
    let (head, cut) = truncated(s, QUOTE_CHARS);
    format!("{head:?}{}", if cut { "…" } else { "" })
}

/// User text for a report line, unquoted, cut like [`quote`].
pub fn cut(s: &str) -> String {
    let (head, cut) = truncated(s, QUOTE_CHARS);
    format!("{head}{}", if cut { "…" } else { "" })
}

/// `path` with `.` and `..` components resolved without touching the file system. Relative
/// paths are made absolute first, so a file opened from the current folder cannot reach out
/// with `..` either.
pub fn normalize(path: &Path) -> PathBuf {
    // An empty path (the folder of "model.obj") is the current folder, not "anything".
    let path = if path.as_os_str().is_empty() { Path::new(".") } else { path };
    let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Whether `reference` (as written in a file, relative to `folder`) stays inside `root`:
/// lexically first, so the answer does not depend on what happens to exist on this machine
/// (`../../etc/x` is refused whether or not it resolves); then, where the file exists,
/// through symlinks too.
pub fn contained(reference: &Path, folder: &Path, root: &Path) -> bool {
    if reference.is_absolute() {
        return false;
    }
    let here = |p: &Path| if p.as_os_str().is_empty() { PathBuf::from(".") } else { p.to_path_buf() };
    let (folder, root) = (here(folder), here(root));
    let full = folder.join(reference);
    if !normalize(&full).starts_with(normalize(&root)) {
        return false;
    }
    match (full.canonicalize(), root.canonicalize()) {
        (Ok(f), Ok(r)) => f.starts_with(r),
        _ => true, // missing: the read that follows reports it
    }
}

/// Checks, before any rendering, that `path` can take an output file with extension `ext`:
/// the name ends in `.ext`, its folder exists and is writable, and what is there now (if
/// anything) is a regular file that may be replaced.
pub fn check_output(path: &Path, ext: &str) -> Result<(), String> {
    let shown = path.display();
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
        return Err(format!("{shown}: illum writes {} files; give the name a .{ext} extension", ext.to_uppercase()));
    }
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() {
            return Err(format!("{shown}: is {}; the output must be a regular file", kind_of(&meta.file_type())));
        }
    }
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !folder.is_dir() {
        return Err(format!("{shown}: the folder {} does not exist", folder.display()));
    }
    let probe = folder.join(format!(".illum-write-probe-{}", std::process::id()));
    File::create(&probe).map_err(|e| format!("{shown}: cannot write in {}: {e}", folder.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Writes `bytes` to `path`, refusing to write into anything there that is not a regular
/// file (a FIFO would block, a device would swallow the output).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), String> {
    replaceable(path)?;
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder (created if
/// missing), fsync, rename over `path`, fsync of the folder. A reader sees the old file or
/// the new one, never a part. Refuses a `path` that is not a regular file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    use std::io::Write as _;
    replaceable(path)?;
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("file");
    let tmp = folder.join(format!(".{name}.tmp-{}", std::process::id()));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // Persist the rename itself.
        if let Ok(dir) = std::fs::File::open(folder) {
            let _ = dir.sync_all();
        }
        Ok(())
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

/// Whether `path` may be renamed aside or replaced: it is a regular file (not a device, FIFO
/// or folder — `--state /dev/null` must never move /dev/null). A missing path may be created.
pub fn replaceable(path: &Path) -> Result<bool, String> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_file() => Ok(true),
        Ok(meta) if meta.file_type().is_symlink() => match std::fs::metadata(path) {
            Ok(target) if target.is_file() => Ok(true),
            Ok(target) => Err(format!("{}: is {}, not a regular file", path.display(), kind_of(&target.file_type()))),
            Err(_) => Ok(true),
        },
        Ok(meta) => Err(format!("{}: is {}, not a regular file", path.display(), kind_of(&meta.file_type()))),
        Err(_) => Ok(false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_skips_a_bom_and_names_utf16() {
        assert_eq!(text(b"\xEF\xBB\xBFv 1 2 3", "a.obj").map_err(|e| e.to_string()), Ok("v 1 2 3"));
        let e = text(b"\xFF\xFEv\0", "a.obj").unwrap_err().to_string();
        assert!(e.starts_with("a.obj: UTF-16 text (little-endian"), "{e}");
        assert!(text(b"\xC3", "a.obj").unwrap_err().to_string().contains("not UTF-8"));
        assert_eq!(strip_bom("\u{feff}{}"), "{}");
    }

    #[test]
    fn devices_and_folders_are_refused_at_once() {
        for (path, what) in [("/dev/zero", "a device"), ("/dev/urandom", "a device"), ("/", "a folder")] {
            let e = read_bytes(Path::new(path), 1 << 20).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains("not a regular file"), "{path}: {e}");
        }
    }

    #[test]
    fn quotes_are_bounded() {
        let long = "x".repeat(1000);
        assert_eq!(quote(&long).chars().count(), QUOTE_CHARS + 3);
        assert_eq!(quote("ab"), "\"ab\"");
    }

    #[test]
    fn outputs_are_checked_first() {
        assert!(check_output(Path::new("x.jpg"), "png").unwrap_err().contains("give the name a .png extension"));
        assert!(check_output(Path::new("/no/such/folder/x.png"), "png").unwrap_err().contains("does not exist"));
        assert!(check_output(Path::new("/dev/full"), "png").is_err());
        assert_eq!(replaceable(Path::new("/dev/null")).map_err(|e| e.contains("a device")), Err(true));
    }
}
