//! What an OBJ's text must pass before tobj parses it: line endings and encodings made plain,
//! and a first pass that rejects what tobj would take silently (non-finite or out-of-range
//! numbers, material files outside the asset folder), naming the file and line.

use super::MAX_VERTICES;

/// The largest vertex coordinate: squared, still inside f32's range (about 3.4e38), so the
/// lengths and areas the renderer computes from positions stay finite.
const MAX_COORDINATE: f64 = 1e18;
use crate::files::{self, LoadError};
use std::path::Path;

/// OBJ as exporters write it, made plain for the checks and tobj, one output line per input
/// line (so line numbers stay true): CR-only and CRLF line ends become LF, a `#` starts a
/// comment anywhere on a line, a line ending in `\` continues on the next (the joined line
/// keeps the first one's number, an empty line stands for each one joined), and `vp`
/// (parameter-space vertices), `l` (polylines) and `p` (points) are dropped with a note.
pub(super) fn normalize(text: &str) -> (std::borrow::Cow<'_, str>, Vec<String>) {
    if !needs_normalizing(text) {
        // Most files: nothing to change, no copy (the scan is a fraction of what a copy costs).
        return (std::borrow::Cow::Borrowed(text), Vec::new());
    }
    let (out, notes) = normalize_copy(text);
    (std::borrow::Cow::Owned(out), notes)
}

/// Whether `normalize_copy` would change anything: a CR, a comment, a continuation, or a
/// line whose first word is `vp`, `l` or `p`.
pub(super) fn needs_normalizing(text: &str) -> bool {
    if text.contains(['\r', '#', '\\']) {
        return true;
    }
    text.split('\n').any(|line| {
        let t = line.trim_start().as_bytes();
        let tag = |name: &[u8]| t.starts_with(name) && t.get(name.len()).is_none_or(|c| c.is_ascii_whitespace());
        tag(b"vp") || tag(b"l") || tag(b"p")
    })
}

pub(super) fn normalize_copy(text: &str) -> (String, Vec<String>) {
    let text = if text.contains('\r') { text.replace("\r\n", "\n").replace('\r', "\n") } else { text.to_string() };
    let mut out = String::with_capacity(text.len());
    let mut dropped = [("vp", 0usize), ("l", 0), ("p", 0)];
    let mut pending = String::new();
    let mut joined = 0;
    for line in text.split('\n') {
        let line = line.split('#').next().unwrap_or("");
        if let Some(start) = line.trim_end().strip_suffix('\\') {
            pending.push_str(start);
            pending.push(' ');
            joined += 1;
            continue;
        }
        pending.push_str(line);
        let tag = pending.split_whitespace().next().unwrap_or("");
        match dropped.iter_mut().find(|(t, _)| *t == tag) {
            Some((_, count)) => *count += 1,
            None => out.push_str(&pending),
        }
        out.push('\n');
        for _ in 0..joined {
            out.push('\n');
        }
        pending.clear();
        joined = 0;
    }
    out.push_str(&pending);
    let what = |tag: &str| match tag {
        "vp" => "parameter-space vertex",
        "l" => "polyline",
        _ => "point",
    };
    let notes = (dropped.iter().filter(|(_, n)| *n > 0))
        .map(|(tag, n)| format!("ignored {n} `{tag}` line(s) ({}s): illum draws triangles", what(tag)))
        .collect();
    (out, notes)
}

/// Line-numbered checks tobj does not make: numbers finite (in f32 too, which the GPU uses),
/// face indices in range, caps, and mtllib paths inside `asset_root` (absolute, `..` and
/// symlinks out are refused).
pub(super) fn precheck(text: &str, origin: &str, base: &Path, asset_root: &Path) -> Result<(), LoadError> {
    let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
    // The positions' bounds in f64, to tell whether f32 can hold the model (below).
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut words = line.split_whitespace();
        let Some(tag) = words.next() else { continue };
        match tag {
            "v" | "vn" | "vt" => {
                // At least what the reader takes: x y z for positions and normals, u v for
                // texture coordinates (a cut-off file ends in the middle of one).
                let (needed, what) = match tag {
                    "vt" => (2, "u v"),
                    "vn" => (3, "x y z"),
                    _ => (3, "x y z"),
                };
                let given = line.split_whitespace().count() - 1;
                if given < needed {
                    let message = format!("a `{tag}` line needs {needed} numbers ({what}), it has {given}");
                    return Err(LoadError::syntax(origin, message).at_line(n));
                }
                for (axis, w) in words.enumerate() {
                    let x: f64 = w.parse().map_err(|_| {
                        LoadError::syntax(origin, format!("{} is not a number", files::quote(w))).at_line(n)
                    })?;
                    if !x.is_finite() {
                        return Err(LoadError::value(origin, format!("non-finite value {w:?}")).at_line(n));
                    }
                    if !(x as f32).is_finite() {
                        let message = format!("value {} is beyond the f32 range the GPU uses", files::quote(w));
                        return Err(LoadError::value(origin, message).at_line(n));
                    }
                    if tag == "v" && axis < 3 && x.abs() > MAX_COORDINATE {
                        let message = format!(
                            "coordinate {} is beyond ±{MAX_COORDINATE:e}: the GPU's f32 lengths and areas of its \
                             triangles overflow there; scale the model down",
                            files::quote(w)
                        );
                        return Err(LoadError::value(origin, message).at_line(n));
                    }
                    if tag == "v" && axis < 3 {
                        lo[axis] = lo[axis].min(x);
                        hi[axis] = hi[axis].max(x);
                    }
                }
                match tag {
                    "v" => v += 1,
                    "vt" => vt += 1,
                    _ => vn += 1,
                }
                if v as usize > MAX_VERTICES {
                    return Err(LoadError::limit(origin, format!("more than {MAX_VERTICES} vertices")).at_line(n));
                }
            }
            "f" => {
                let mut count = 0;
                for w in words {
                    count += 1;
                    for (k, part) in w.split('/').enumerate() {
                        if part.is_empty() {
                            if k == 0 {
                                let message = format!("face vertex {} has no position index", files::quote(w));
                                return Err(LoadError::syntax(origin, message).at_line(n));
                            }
                            continue;
                        }
                        let idx: i64 = part.parse().map_err(|_| {
                            LoadError::syntax(origin, format!("bad index {}", files::quote(part))).at_line(n)
                        })?;
                        let limit = [v, vt, vn].get(k).copied().unwrap_or(0);
                        // checked_neg: -i64::MIN does not exist.
                        let ok =
                            if idx > 0 { idx <= limit } else { idx.checked_neg().is_some_and(|m| m > 0 && m <= limit) };
                        if !ok {
                            let message = format!("index {idx} out of range (1..={limit} defined so far)");
                            return Err(LoadError::value(origin, message).at_line(n));
                        }
                    }
                }
                if count < 3 {
                    let message = format!("a face needs at least 3 vertices, got {count}");
                    return Err(LoadError::syntax(origin, message).at_line(n));
                }
            }
            "mtllib" => {
                let rest = line.trim_start()[6..].trim();
                if !files::contained(Path::new(rest), base, asset_root) {
                    let rest = files::quote(rest);
                    let message = format!("material library {rest} must be a relative path inside the asset folder");
                    return Err(LoadError::path(origin, message).at_line(n));
                }
            }
            _ => {}
        }
    }
    f32_holds(lo, hi, origin)
}

/// Whether f32 positions keep the model's shape: their spacing at the model's distance from
/// the origin (2⁻²³ of it) must stay under 0.1 % of its size, about one pixel of a model
/// drawn 1,000 pixels wide. A model 1 unit wide at x = 10⁸ (spacing 8) would be drawn
/// collapsed; it is refused with what to do instead.
fn f32_holds(lo: [f64; 3], hi: [f64; 3], origin: &str) -> Result<(), LoadError> {
    let size = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
    let offset = (0..3).map(|i| lo[i].abs().max(hi[i].abs())).fold(0.0, f64::max);
    let spacing = offset * f64::from(f32::EPSILON);
    if size.is_finite() && size > 0.0 && spacing > size * 1e-3 {
        let message = format!(
            "the model is {size:.3e} wide but {offset:.3e} from the origin: f32 positions would be spaced \
             {spacing:.3e} apart ({:.1}% of its size); move its vertices near the origin and place it with a \
             node translation",
            spacing / size * 100.0
        );
        return Err(LoadError::value(origin, message));
    }
    Ok(())
}
