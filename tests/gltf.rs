//! glTF scenes no one here wrote (tests/models/gltf/, sources in tests/models/SOURCES.md):
//! Sascha Willems' `treasure_smooth` and `samplebuilding` (what his examples draw), Khronos'
//! CesiumMan (binary, a JPEG texture, a skin) and SimpleSparseAccessor, captured under
//! validation; a scene and the same scene flattened to one world-space OBJ by a reader
//! written here, apart from illum's, cover the same pixels; a file needing a decoder illum
//! lacks is refused by name.

mod common;

use base64::Engine;
use illum::common::settings::{Model, RenderSettings};
use illum::image::RgbaImage;
use std::path::{Path, PathBuf};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models/gltf")
}

/// Pixels where `a` and `b` differ.
fn differing(a: &RgbaImage, b: &RgbaImage) -> Vec<bool> {
    a.data.chunks_exact(4).zip(b.data.chunks_exact(4)).map(|(p, q)| p != q).collect()
}

#[test]
fn real_gltf_files_render_under_validation() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let settings = RenderSettings::default();
    let gooch = RenderSettings { model: Model::Gooch, contours: Some(true), ..RenderSettings::default() };
    let mut failures = Vec::new();
    for name in [
        "treasure_smooth.gltf",
        "samplebuilding.gltf",
        "CesiumMan.glb",
        "SimpleSparseAccessor.gltf",
        "BoxVertexColors.gltf",
    ] {
        let mut scene = illum::scene::staging::load(Some(&models().join(name))).expect("loads");
        let (image, _) = h.capture(&mut scene, &settings, 1).expect("capture");
        let (lined, _) = h.capture(&mut scene, &gooch, 1).expect("capture");
        // Visibility is a node's own (not its subtree's): every node of the file is hidden.
        scene.nodes.iter_mut().filter(|n| n.name != "floor").for_each(|n| n.visible = false);
        let (empty, _) = h.capture(&mut scene, &settings, 1).expect("capture");
        let covered = differing(&image, &empty).iter().filter(|&&d| d).count();
        let share = covered as f64 / (320.0 * 180.0);
        let lines = differing(&image, &lined).iter().filter(|&&d| d).count();
        eprintln!(
            "{name}: {} meshes, {} nodes, covers {:.1} % of the frame",
            scene.meshes.len(),
            scene.nodes.len(),
            share * 100.0
        );
        if !(0.05..0.9).contains(&share) || lines == 0 {
            let _ = image.write_png(&common::artifacts_dir().join(format!("gltf-{name}.png")));
            failures.push(format!("{name}: covers {share:.3} of the frame, Gooch differs at {lines} pixels"));
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_texture_of_a_binary_gltf_is_drawn() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let mut scene = illum::scene::staging::load(Some(&models().join("CesiumMan.glb"))).expect("loads");
    assert_eq!(scene.textures.len(), 1, "CesiumMan's one JPEG");
    let textured = scene.materials.iter().position(|m| m.texture.is_some()).expect("a textured material");
    let settings = RenderSettings::default();
    let (with, _) = h.capture(&mut scene, &settings, 1).expect("capture");
    scene.materials[textured].texture = None;
    let (without, _) = h.capture(&mut scene, &settings, 1).expect("capture");
    let changed = differing(&with, &without).iter().filter(|&&d| d).count();
    eprintln!("CesiumMan: the texture changes {changed} pixels");
    assert!(changed > 500, "the texture changes only {changed} pixels");
    common::finish(h);
}

/// The glTF's triangles in world space, read here with serde_json alone: node TRS (no
/// matrices in this file), f32 positions, u16 or u32 indices, one data-URI buffer.
fn flatten(path: &Path) -> String {
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(path).expect("gltf")).expect("json");
    let uri = doc["buffers"][0]["uri"].as_str().expect("uri");
    let payload = uri.split_once(',').expect("data URI").1;
    let buffer = base64::engine::general_purpose::STANDARD.decode(payload).expect("base64");
    let num = |v: &serde_json::Value| v.as_f64().expect("number");
    let usize_of = |v: &serde_json::Value| v.as_u64().unwrap_or(0) as usize;
    let read = |accessor: usize| -> (Vec<f64>, usize) {
        let a = &doc["accessors"][accessor];
        let v = &doc["bufferViews"][usize_of(&a["bufferView"])];
        let start = usize_of(&v["byteOffset"]) + usize_of(&a["byteOffset"]);
        let (count, width) = (usize_of(&a["count"]), if a["type"] == "VEC3" { 3 } else { 1 });
        let size = match a["componentType"].as_u64() {
            Some(5123) => 2,
            _ => 4,
        };
        let stride = v["byteStride"].as_u64().map_or(size * width, |s| s as usize);
        let mut out = Vec::new();
        for e in 0..count {
            for c in 0..width {
                let b = &buffer[start + e * stride + c * size..];
                out.push(match a["componentType"].as_u64() {
                    Some(5126) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Some(5123) => u16::from_le_bytes([b[0], b[1]]) as f64,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                });
            }
        }
        (out, count)
    };
    let mut obj = String::new();
    let mut base = 1;
    let mut stack: Vec<(usize, glam::DMat4)> = doc["scenes"][0]["nodes"]
        .as_array()
        .expect("roots")
        .iter()
        .map(|n| (usize_of(n), glam::DMat4::IDENTITY))
        .collect();
    while let Some((i, parent)) = stack.pop() {
        let n = &doc["nodes"][i];
        let vec = |key: &str, default: [f64; 4]| -> [f64; 4] {
            let mut out = default;
            for (k, v) in n[key].as_array().into_iter().flatten().enumerate() {
                out[k] = num(v);
            }
            out
        };
        let [tx, ty, tz, _] = vec("translation", [0.0; 4]);
        let [qx, qy, qz, qw] = vec("rotation", [0.0, 0.0, 0.0, 1.0]);
        let [sx, sy, sz, _] = vec("scale", [1.0; 4]);
        let local = glam::DMat4::from_translation(glam::DVec3::new(tx, ty, tz))
            * glam::DMat4::from_quat(glam::DQuat::from_xyzw(qx, qy, qz, qw))
            * glam::DMat4::from_scale(glam::DVec3::new(sx, sy, sz));
        let world = parent * local;
        if let Some(m) = n["mesh"].as_u64() {
            for p in doc["meshes"][m as usize]["primitives"].as_array().expect("primitives") {
                let (positions, count) = read(usize_of(&p["attributes"]["POSITION"]));
                for v in positions.chunks_exact(3) {
                    let w = world.transform_point3(glam::DVec3::new(v[0], v[1], v[2]));
                    obj += &format!("v {} {} {}\n", w.x, w.y, w.z);
                }
                let (indices, _) = read(usize_of(&p["indices"]));
                for t in indices.chunks_exact(3) {
                    obj += &format!("f {} {} {}\n", base + t[0] as usize, base + t[1] as usize, base + t[2] as usize);
                }
                base += count;
            }
        }
        for c in n["children"].as_array().into_iter().flatten() {
            stack.push((usize_of(c), world));
        }
    }
    obj
}

/// A glTF with 67 nodes of rotated, scaled and translated meshes covers the pixels of its own
/// flattened copy: every pixel but those an edge passes through within a rounding of each.
#[test]
fn a_gltf_scene_covers_the_pixels_of_its_flattened_obj() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf-flattened");
    std::fs::create_dir_all(&dir).expect("scratch");
    std::fs::copy(models().join("treasure_smooth.gltf"), dir.join("treasure_smooth.gltf")).expect("copy");
    std::fs::write(dir.join("flat.obj"), flatten(&models().join("treasure_smooth.gltf"))).expect("obj");
    let Some(mut h) = common::headless(480, 270) else { return };
    let scene_with = |shape: &str| {
        format!(
            r#"{{"version": 1,
                 "camera": {{"eye": [-1.65, 1.75, 6.15], "target": [0, 0.3, 0], "fov_y_deg": 60, "near": 0.1, "far": 100}},
                 "materials": [{{"name": "m", "base_color": [0.7, 0.7, 0.7]}}],
                 "nodes": [{{"name": "scene", "material": "m", "shape": {shape}}}]}}"#
        )
    };
    let settings = RenderSettings { aa: illum::common::settings::Antialiasing::Off, ..RenderSettings::default() };
    let mut covers = Vec::new();
    for shape in [r#"{"gltf": {"path": "treasure_smooth.gltf"}}"#, r#"{"obj": {"path": "flat.obj"}}"#] {
        let mut scene = illum::scene::file::parse(&scene_with(shape), "flattened.json", Some(&dir)).expect("loads");
        let (image, _) = h.capture(&mut scene, &settings, 1).expect("capture");
        scene.nodes.iter_mut().for_each(|n| n.visible = false);
        let (empty, _) = h.capture(&mut scene, &settings, 1).expect("capture");
        covers.push(differing(&image, &empty));
    }
    let covered = covers[0].iter().filter(|&&c| c).count();
    let mismatched = covers[0].iter().zip(&covers[1]).filter(|(a, b)| a != b).count();
    eprintln!("treasure_smooth: {covered} pixels covered, {mismatched} covered by only one of glTF and OBJ");
    assert!(covered > 20_000, "the scene covers only {covered} pixels");
    assert!(mismatched * 1000 <= covered, "{mismatched} of {covered} pixels differ in coverage");
    common::finish(h);
}

#[test]
fn a_file_needing_a_decoder_is_refused_by_name() {
    let e = illum::scene::staging::load(Some(&models().join("BoxDraco.gltf"))).expect_err("refused").to_string();
    assert!(e.contains("BoxDraco.gltf") && e.contains("KHR_draco_mesh_compression") && e.contains("Draco"), "{e}");
}

/// The reference on glTF scenes: Sascha Willems' treasure (67 meshes, each node's transform),
/// BoxVertexColors (COLOR_0 interpolated by both) and CesiumMan (untextured here: one ray a pixel samples a minified texture's full level,
/// which the next test's integrated truth averages), with an emission added, on the
/// bare-model stage, floor hidden,
/// against the f64 ray-caster through each mesh's BVH — inside silhouettes, at one sample:
/// mean <= 1/255 and p99 <= 4/255, the bounds of the OBJ models.
#[test]
fn gltf_scenes_match_the_reference() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let mut failures = Vec::new();
    for name in ["treasure_smooth.gltf", "CesiumMan.glb", "BoxVertexColors.gltf"] {
        let mut scene = illum::scene::staging::load(Some(&models().join(name))).expect("loads");
        for node in scene.nodes.iter_mut().filter(|n| n.name == "floor") {
            node.visible = false;
        }
        scene.materials.iter_mut().for_each(|m| m.texture = None);
        // Emission too, on every material: the GPU adds it as the reference does.
        scene.materials.iter_mut().for_each(|m| m.emissive = [0.05, 0.02, 0.0]);
        for model in [Model::BlinnPhong, Model::Gooch] {
            let aa = illum::common::settings::Antialiasing::Off;
            let settings = RenderSettings { model, contours: Some(false), aa, ..RenderSettings::default() };
            let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &settings).expect("render");
            let s = acc.colour;
            let label = format!("gltf-{name}-{}", model.name());
            let mesh_px = reference.node.iter().filter(|n| n.is_some()).count();
            eprintln!(
                "{label}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px ({mesh_px} px in all)",
                s.mean, s.p99, s.max, s.pixels
            );
            assert!(mesh_px > 4000, "{label}: the scene covers the image ({mesh_px} px)");
            if s.mean > 1.0 || s.p99 > 4.0 {
                let at = common::write_failure(&label, &gpu, &reference.image);
                failures.push(format!("{label}: mean {:.3}, p99 {} (images at {at}-*.png)", s.mean, s.p99));
            }
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// CesiumMan's JPEG texture, minified to a few texels a pixel, against the pixel-integrated
/// truth (many rays a pixel, each sampling the full-resolution level) with the default
/// anti-aliasing: all pixels' mean <= 1/255, and the silhouette pixels within 2/255 of the
/// untextured model's (the texture adds the mipmaps' box against the truth's area average).
#[test]
fn a_minified_gltf_texture_matches_the_integrated_truth() {
    use illum::reference::integrated::SAMPLES_PER_AXIS;
    let Some(mut h) = common::headless(384, 216) else { return };
    let mut scene = illum::scene::staging::load(Some(&models().join("CesiumMan.glb"))).expect("loads");
    let settings = RenderSettings { contours: Some(false), particle_time: None, ..RenderSettings::default() };
    let mut errors = Vec::new();
    for textured in [true, false] {
        if !textured {
            scene.materials.iter_mut().for_each(|m| m.texture = None);
        }
        let (_, image, _, truth) =
            illum::accuracy::measure(&mut h, &mut scene, &settings, &settings, Some(SAMPLES_PER_AXIS)).expect("render");
        let truth = truth.expect("integrated");
        let e = illum::accuracy::image_error(&image, &truth);
        eprintln!(
            "CesiumMan, textured {textured}: all px mean {:.3} p99 {:.0} | edge px ({}) mean {:.3} | FLIP {:.4}",
            e.all.mean, e.all.p99, e.edge.pixels, e.edge.mean, e.flip_mean
        );
        if textured && e.all.mean > 1.0 {
            let at = common::write_failure("gltf-cesiumman-integrated", &image, &truth.image);
            panic!("all-pixel mean {:.3} (images at {at}-*.png)", e.all.mean);
        }
        errors.push(e.edge.mean);
    }
    assert!(errors[0] <= errors[1] + 2.0, "edge mean {:.3} textured against {:.3} untextured", errors[0], errors[1]);
    common::finish(h);
}

/// Hot reload watches what a glTF reads: the file, its buffer files and its image files.
#[test]
fn hot_reload_watches_a_gltfs_buffers() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gltf-sources-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let text = std::fs::read_to_string(models().join("SimpleSparseAccessor.gltf")).expect("gltf");
    let doc: serde_json::Value = serde_json::from_str(&text).expect("json");
    let uri = doc["buffers"][0]["uri"].as_str().expect("uri");
    let bytes =
        base64::engine::general_purpose::STANDARD.decode(uri.split_once(',').expect("data URI").1).expect("b64");
    std::fs::write(dir.join("sparse.bin"), bytes).expect("bin");
    let external = text.replace(uri, "sparse.bin");
    let path = dir.join("sparse.gltf");
    std::fs::write(&path, external).expect("gltf");
    let scene = illum::scene::staging::load(Some(&path)).expect("loads with its buffer file");
    let watched = illum::app::hot_reload::sources(&scene, &path);
    for file in [&path, &dir.join("sparse.bin")] {
        assert!(watched.iter().any(|w| w == file), "{} not among {watched:?}", file.display());
    }
}

/// A glTF quad whose texture's alpha is a checkerboard, alpha mode MASK (cutoff 0.5), written
/// here with a PNG made here: what it cuts out shows what is behind, and the GPU agrees with
/// the reference (which lets the ray through the same texels) inside silhouettes.
#[test]
fn an_alpha_mask_cuts_out_what_the_reference_cuts_out() {
    // 8 × 8 texels, opaque red where (x / 2 + y / 2) is even, transparent elsewhere.
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, 8, 8);
        encoder.set_color(png::ColorType::Rgba);
        let mut writer = encoder.write_header().expect("png header");
        let texels: Vec<u8> = (0..64)
            .flat_map(|i| {
                let (x, y) = (i % 8, i / 8);
                let a = if (x / 2 + y / 2) % 2 == 0 { 255 } else { 0 };
                [230, 40, 30, a]
            })
            .collect();
        writer.write_image_data(&texels).expect("png data");
    }
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let positions: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    let uvs: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [0.0, 0.0], [1.0, 0.0]];
    let mut buffer: Vec<u8> = positions.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    buffer.extend(uvs.iter().flatten().flat_map(|v| v.to_le_bytes()));
    buffer.extend([0u16, 1, 2, 2, 1, 3].iter().flat_map(|i| i.to_le_bytes()));
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"alphaMode": "MASK", "doubleSided": true,
                       "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": [{"uri": format!("data:image/png;base64,{}", b64(&png_bytes))}],
        "buffers": [{"byteLength": buffer.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&buffer))}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
            {"buffer": 0, "byteOffset": 80, "byteLength": 12}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ]
    });
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gltf-mask-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let path = dir.join("mask.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).expect("json")).expect("write");
    let Some(mut h) = common::headless(384, 216) else { return };
    let mut scene = illum::scene::staging::load(Some(&path)).expect("loads");
    let masked = scene.materials.iter().position(|m| m.alpha_cutoff == Some(0.5)).expect("the MASK material");
    let settings = RenderSettings {
        contours: Some(false),
        aa: illum::common::settings::Antialiasing::Off,
        ..RenderSettings::default()
    };
    let (cut, _) = h.capture(&mut scene, &settings, 1).expect("capture");
    scene.materials[masked].alpha_cutoff = None;
    let (whole, _) = h.capture(&mut scene, &settings, 1).expect("capture");
    let through = differing(&cut, &whole).iter().filter(|&&d| d).count();
    scene.materials[masked].alpha_cutoff = Some(0.5);
    let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &settings).expect("render");
    eprintln!(
        "mask: {through} pixels cut out; against the reference mean {:.3}/255, p99 {:.0}/255 over {} interior px",
        acc.colour.mean, acc.colour.p99, acc.colour.pixels
    );
    assert!(through > 2000, "only {through} pixels cut out");
    if acc.colour.mean > 1.0 || acc.colour.p99 > 4.0 {
        let at = common::write_failure("gltf-mask", &gpu, &reference.image);
        panic!("mean {:.3}, p99 {} (images at {at}-*.png)", acc.colour.mean, acc.colour.p99);
    }
    common::finish(h);
}
