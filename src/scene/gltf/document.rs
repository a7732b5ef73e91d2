//! A glTF file read into its JSON document and buffers: `.gltf` (buffers in files or data
//! URIs) or `.glb` (the binary container, Khronos glTF 2.0 §4.4), every length checked before
//! it is used and every referenced file kept inside the asset folder.

use crate::files::{self, LoadError, LoadErrorKind};
use base64::Engine;
use std::path::{Path, PathBuf};

/// A glTF file's largest size, and its buffers' together (as an OBJ's).
pub const MAX_GLTF_BYTES: u64 = 1 << 30;

/// Extensions a file may require that illum reads.
const READ: &[&str] =
    &["KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_mesh_quantization"];

/// Extensions that need a decoder illum lacks, with what they hold.
const UNDECODED: &[(&str, &str)] = &[
    ("KHR_draco_mesh_compression", "Draco-compressed meshes"),
    ("EXT_meshopt_compression", "meshopt-compressed buffers"),
    ("KHR_meshopt_compression", "meshopt-compressed buffers"),
    ("KHR_texture_basisu", "KTX2 / Basis Universal textures"),
    ("EXT_texture_webp", "WebP textures"),
    ("MSFT_texture_dds", "DDS textures"),
];

/// A glTF file's document and the bytes of its buffers.
pub struct Asset {
    pub doc: gltf::Document,
    pub buffers: Vec<Vec<u8>>,
    /// The file, as errors name it.
    pub origin: String,
    /// The folder its URIs resolve against, and the asset folder they must stay inside.
    pub folder: PathBuf,
    pub root: PathBuf,
    /// What reading it has said so far.
    pub log: Log,
}

/// What reading a glTF says beside its contents, which the readers of its parts add to while
/// they read the asset.
#[derive(Debug, Default)]
pub struct Log {
    /// Every file read (the glTF, its buffers, its images): what hot reload watches.
    pub sources: Vec<PathBuf>,
    /// One line per thing read differently from the file (ignored extensions, …).
    pub notes: Vec<String>,
}

/// Reads the glTF at `path`; `root` is the asset folder its files must stay inside.
pub fn read(path: &Path, root: &Path) -> Result<Asset, LoadError> {
    let bytes = files::read_bytes(path, MAX_GLTF_BYTES)?;
    let glb_name = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut asset = parse(&bytes, &path.display().to_string(), glb_name, folder, root)?;
    asset.log.sources.insert(0, path.to_path_buf());
    Ok(asset)
}

/// Parses a glTF's bytes (`glb`: named as binary; the magic also tells), named `origin` in
/// errors, its URIs resolved against `folder` inside `root`.
pub fn parse(bytes: &[u8], origin: &str, glb_name: bool, folder: &Path, root: &Path) -> Result<Asset, LoadError> {
    let origin = origin.to_string();
    let (json, bin) = if glb_name || bytes.starts_with(b"glTF") {
        let (json, bin) = split_glb(bytes).map_err(|e| LoadError::value(&origin, e))?;
        (json, Some(bin))
    } else {
        (bytes, None)
    };
    let mut json: gltf::json::Root = gltf::json::deserialize::from_slice(json).map_err(|e| {
        let mut error = LoadError::json(&origin, e.to_string(), &e);
        // A binary file's lines are those of its JSON chunk, and said so.
        if let (Some(_), LoadErrorKind::Syntax(message)) = (bin, &error.kind) {
            let message = format!("JSON chunk, line {}, column {}: {message}", e.line(), e.column());
            error = LoadError::new(&origin, LoadErrorKind::Syntax(message));
        }
        error
    })?;
    let mut notes = Vec::new();
    extensions(&mut json, &origin, &mut notes)?;
    positions_exist(&json).map_err(|e| LoadError::value(&origin, e))?;
    let doc = gltf::Document::from_json(json).map_err(|e| LoadError::value(&origin, validation(e)))?;
    let mut asset = Asset {
        doc,
        buffers: Vec::new(),
        origin,
        folder: folder.to_path_buf(),
        root: root.to_path_buf(),
        log: Log { sources: Vec::new(), notes },
    };
    asset.buffers = buffers(&asset, bin.flatten())?;
    let files: Vec<PathBuf> = asset
        .doc
        .buffers()
        .filter_map(|b| match b.source() {
            gltf::buffer::Source::Uri(uri) => uri_file(&asset, uri),
            gltf::buffer::Source::Bin => None,
        })
        .collect();
    asset.log.sources.extend(files);
    Ok(asset)
}

/// The JSON and BIN chunks of a `.glb` (BIN may be absent), checked: the magic, version 2, the
/// declared length against the file's, each chunk's length against what is left.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let word = |at: usize| bytes.get(at..at + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]));
    if bytes.len() < 12 {
        return Err(format!("truncated .glb: {} bytes, shorter than its 12-byte header", bytes.len()));
    }
    if &bytes[..4] != b"glTF" {
        return Err(format!(
            "not a binary glTF: its magic is {:?}, not \"glTF\"",
            String::from_utf8_lossy(&bytes[..4])
        ));
    }
    let (version, length) = (word(4).unwrap_or(0), word(8).unwrap_or(0) as usize);
    if version != 2 {
        return Err(format!("binary glTF version {version}; illum reads version 2"));
    }
    if length > bytes.len() {
        return Err(format!("truncated .glb: its header declares {length} bytes, the file has {}", bytes.len()));
    }
    let chunk = |at: usize, what: &str| -> Result<(&[u8], [u8; 4]), String> {
        let (Some(len), Some(kind)) = (word(at), bytes.get(at + 4..at + 8)) else {
            return Err(format!("truncated .glb: the {what} chunk's header is cut off at byte {at}"));
        };
        let body = at + 8;
        let end = body.checked_add(len as usize).filter(|&e| e <= length).ok_or_else(|| {
            format!(
                "{what} chunk of {len} bytes at byte {body} runs past the file's {length} bytes (a wrong chunk length)"
            )
        })?;
        Ok((&bytes[body..end], [kind[0], kind[1], kind[2], kind[3]]))
    };
    let (json, kind) = chunk(12, "first")?;
    if &kind != b"JSON" {
        return Err(format!("the first chunk is {:?}, not JSON", String::from_utf8_lossy(&kind)));
    }
    let next = 12 + 8 + json.len().next_multiple_of(4);
    if next + 8 > length {
        return Ok((json, None));
    }
    let (bin, kind) = chunk(next, "second")?;
    Ok((json, (&kind == b"BIN\0").then_some(bin)))
}

/// Refuses a file that requires an extension illum lacks (naming it, and its decoder where
/// that is what is missing); notes, once, the used ones it ignores.
fn extensions(json: &mut gltf::json::Root, origin: &str, notes: &mut Vec<String>) -> Result<(), LoadError> {
    for ext in &json.extensions_required {
        if READ.contains(&ext.as_str()) {
            continue;
        }
        let message = match UNDECODED.iter().find(|(name, _)| name == ext) {
            Some((_, what)) => format!("requires {ext} ({what}), which illum has no decoder for"),
            None => format!("requires the extension {ext}, which illum does not read"),
        };
        return Err(LoadError::value(origin, message));
    }
    let ignored: Vec<&str> = json
        .extensions_used
        .iter()
        .map(String::as_str)
        .filter(|e| !READ.contains(e) && !json.extensions_required.iter().any(|r| r == e))
        .collect();
    if !ignored.is_empty() {
        notes.push(format!("optional extensions ignored: {}", ignored.join(", ")));
    }
    // The gltf crate validates only the extensions it parses; what illum reads itself
    // (quantized attributes are plain accessors) is checked here instead.
    json.extensions_required.retain(|e| e != "KHR_mesh_quantization");
    Ok(())
}

/// Every primitive's POSITION names an accessor the file has: the gltf crate's validation
/// (1.4) reads that accessor's bounds before it checks the index, and would panic on a bad one.
fn positions_exist(json: &gltf::json::Root) -> Result<(), String> {
    let position = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&position).map(|i| i.value()) {
                if index >= json.accessors.len() {
                    let n = json.accessors.len();
                    return Err(format!(
                        "meshes[{m}].primitives[{p}].attributes.POSITION refers to accessors[{index}]; the file has {n}"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The gltf crate's validation errors as one message: the first with its JSON path, and how
/// many more there are.
fn validation(e: gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errors) => {
            let more = match errors.len() {
                0 | 1 => String::new(),
                n => format!(" (and {} more)", n - 1),
            };
            let first = errors.first().map_or_else(String::new, |(path, error)| {
                let what = match error {
                    gltf::json::validation::Error::IndexOutOfBounds => "refers to an index that does not exist",
                    gltf::json::validation::Error::Invalid => "has an invalid value",
                    gltf::json::validation::Error::Missing => "is missing",
                    gltf::json::validation::Error::Oversize => "is too large",
                    gltf::json::validation::Error::Unsupported => "names an unsupported extension",
                };
                format!("{path} {what}")
            });
            format!("{first}{more}")
        }
        other => other.to_string(),
    }
}

/// Every buffer's bytes: the GLB's BIN chunk, a data URI or a file beside the glTF, each at
/// least its declared `byteLength`.
fn buffers(asset: &Asset, bin: Option<&[u8]>) -> Result<Vec<Vec<u8>>, LoadError> {
    let origin = &asset.origin;
    let mut out: Vec<Vec<u8>> = Vec::new();
    let mut total = 0u64;
    for buffer in asset.doc.buffers() {
        let i = buffer.index();
        let at = |message: String| LoadError::value(origin, format!("buffers[{i}]: {message}"));
        let bytes = match buffer.source() {
            gltf::buffer::Source::Bin => match (i, bin) {
                (0, Some(bin)) => bin.to_vec(),
                _ => return Err(at("has no uri and is not the GLB's BIN chunk (the file has none)".into())),
            },
            gltf::buffer::Source::Uri(uri) => uri_bytes(asset, uri, MAX_GLTF_BYTES - total).map_err(at)?,
        };
        if bytes.len() < buffer.length() {
            return Err(at(format!("{} bytes, shorter than its byteLength {}", bytes.len(), buffer.length())));
        }
        total += bytes.len() as u64;
        out.push(bytes);
    }
    Ok(out)
}

/// The bytes a URI names: a base64 data URI, or a file relative to the glTF's folder (percent
/// escapes decoded) that must stay inside the asset folder; at most `limit` bytes.
pub fn uri_bytes(asset: &Asset, uri: &str, limit: u64) -> Result<Vec<u8>, String> {
    if let Some(data) = uri.strip_prefix("data:") {
        let (header, payload) = data.split_once(',').ok_or("a data URI without a comma")?;
        if !header.ends_with(";base64") {
            return Err(format!("a data URI that is not base64 ({})", files::quote(header)));
        }
        if payload.len() as u64 / 4 * 3 > limit {
            return Err(format!("a data URI past the {} MiB limit", limit >> 20));
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim_end())
            .map_err(|e| format!("a data URI that is not valid base64: {e}"));
    }
    let name = percent_decoded(uri);
    if name.contains("://") {
        return Err(format!("{} is not a local file (illum reads no network URIs)", files::quote(uri)));
    }
    if !files::contained(Path::new(&name), &asset.folder, &asset.root) {
        return Err(format!("{} must be a relative path inside the asset folder", files::quote(uri)));
    }
    let path = asset.folder.join(&name);
    files::read_bytes(&path, limit).map_err(|e| e.to_string())
}

/// The file a URI names (`None`: a data URI).
pub fn uri_file(asset: &Asset, uri: &str) -> Option<PathBuf> {
    (!uri.starts_with("data:")).then(|| asset.folder.join(percent_decoded(uri)))
}

/// `uri` with its `%XX` escapes decoded (a file name with spaces is written `a%20b.bin`).
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
        match (bytes[i], hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
        let pad = |v: &[u8], fill: u8| {
            let mut v = v.to_vec();
            v.resize(v.len().next_multiple_of(4), fill);
            v
        };
        let (json, bin) = (pad(json, b' '), bin.map(|b| pad(b, 0)));
        let mut body = Vec::new();
        body.extend((json.len() as u32).to_le_bytes());
        body.extend(b"JSON");
        body.extend(&json);
        if let Some(bin) = &bin {
            body.extend((bin.len() as u32).to_le_bytes());
            body.extend(b"BIN\0");
            body.extend(bin);
        }
        let mut out = b"glTF".to_vec();
        out.extend(2u32.to_le_bytes());
        out.extend(((body.len() + 12) as u32).to_le_bytes());
        out.extend(body);
        out
    }

    #[test]
    fn glb_chunks_are_split_and_every_bad_length_is_named() {
        let file = glb(b"{}", Some(&[1, 2, 3, 4]));
        let (json, bin) = split_glb(&file).unwrap();
        assert_eq!((json.trim_ascii(), bin), (&b"{}"[..], Some(&[1u8, 2, 3, 4][..])));
        assert!(split_glb(&file[..10]).unwrap_err().contains("shorter than its 12-byte header"));
        assert!(split_glb(&file[..file.len() - 2]).unwrap_err().contains("its header declares"));
        let mut wrong = file.clone();
        wrong[..4].copy_from_slice(b"gltf");
        assert!(split_glb(&wrong).unwrap_err().contains("magic"));
        let mut long_chunk = file.clone();
        long_chunk[12..16].copy_from_slice(&1000u32.to_le_bytes());
        assert!(split_glb(&long_chunk).unwrap_err().contains("wrong chunk length"));
        let mut v3 = file;
        v3[4] = 3;
        assert!(split_glb(&v3).unwrap_err().contains("version 3"));
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decoded("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decoded("100%"), "100%");
    }
}
