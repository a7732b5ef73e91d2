//! Real models from elsewhere (tests/models/, sources in SOURCES.md), as users bring them.
//! Fandisk, the classic sharp-feature CAD part, has no normals in its file: with crease-angle
//! normals its creases stay hard and the contour pass draws them under Gooch; smoothed across
//! every edge (a crease angle of 180°, what illum did before) they mostly vanish.

mod common;

use illum::accuracy::contour_pixels;
use illum::common::settings::{Model, RenderSettings};
use std::path::PathBuf;

#[test]
fn fandisk_keeps_its_creases_under_gooch() {
    let Some(mut h) = common::headless(320, 240) else { return };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models/fandisk.obj");
    assert!(path.is_file(), "tests/models/fandisk.obj");
    let on = RenderSettings { model: Model::Gooch, contours: Some(true), ..RenderSettings::default() };
    let off = RenderSettings { contours: Some(false), ..on.clone() };
    let mut counts = Vec::new();
    let folder = path.parent().expect("folder");
    for crease in [35.0, 180.0] {
        // A three-quarter view from above, where the part's chamfers and steps face the camera.
        let json = format!(
            r#"{{"version": 1, "camera": {{"eye": [4.0, 3.5, 6.0], "target": [0, 0, 0], "fov_y_deg": 40}},
                 "materials": [{{"name": "part", "base_color": [0.7, 0.7, 0.72]}}],
                 "nodes": [{{"name": "holder", "rotation_deg": [0, 35, 0], "children": [{{"name": "fandisk",
                   "translation": [-2.41, -15.23, 1.34], "material": "part",
                   "shape": {{"obj": {{"path": "fandisk.obj", "crease_angle_deg": {crease}}}}}}}]}}]}}"#
        );
        let mut scene = illum::scene::file::parse(&json, "fandisk.json", Some(folder)).expect("fandisk loads");
        let vertices = scene.meshes[0].vertices.len();
        let (with, _) = h.capture(&mut scene, &on, 1).expect("capture");
        let (without, _) = h.capture(&mut scene, &off, 1).expect("capture");
        let lines = contour_pixels(&with, &without, [0, 0, 0]).iter().filter(|&&c| c).count();
        eprintln!("fandisk, crease angle {crease}°: {vertices} vertices, {lines} contour pixels");
        counts.push((vertices, lines));
    }
    let ((creased_v, creased), (smooth_v, smooth)) = (counts[0], counts[1]);
    assert!(creased_v > smooth_v, "creases split vertices ({creased_v} vs {smooth_v})");
    assert!(creased as f64 > smooth as f64 * 1.3, "creases draw lines: {creased} vs {smooth} contour pixels");
    common::finish(h);
}

/// A bare OBJ is framed: its larger projected extent fills 55-85 % of the image's width or
/// height, centred within 10 %. The model's pixels are those that change when it is hidden.
#[test]
fn bare_models_are_framed() {
    let (w, h) = (320u32, 180u32);
    let Some(mut gpu) = common::headless(w, h) else { return };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let settings = RenderSettings::default();
    let mut failures = Vec::new();
    for name in ["teapot.obj", "fandisk.obj", "cow.obj"] {
        let mut scene = illum::scene::staging::load(Some(&dir.join(name))).expect("model loads");
        let (with, _) = gpu.capture(&mut scene, &settings, 1).expect("capture");
        let model = scene.nodes.iter().position(|n| n.name == "model").expect("model node");
        scene.nodes[model].visible = false;
        let (without, _) = gpu.capture(&mut scene, &settings, 1).expect("capture");
        let (mut x0, mut x1, mut y0, mut y1) = (w, 0, h, 0);
        for y in 0..h {
            for x in 0..w {
                if with.pixel(x, y) != without.pixel(x, y) {
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x + 1), y0.min(y), y1.max(y + 1));
                }
            }
        }
        let (fx, fy) = ((x1 - x0) as f64 / w as f64, (y1 - y0) as f64 / h as f64);
        let (cx, cy) = ((x0 + x1) as f64 / 2.0 / w as f64 - 0.5, (y0 + y1) as f64 / 2.0 / h as f64 - 0.5);
        eprintln!(
            "{name}: fills {:.0} % of the width, {:.0} % of the height; centre off by {:+.1} %, {:+.1} %",
            fx * 100.0,
            fy * 100.0,
            cx * 100.0,
            cy * 100.0
        );
        let fill = fx.max(fy);
        if !(0.55..=0.85).contains(&fill) || cx.abs() > 0.10 || cy.abs() > 0.10 {
            failures.push(format!("{name}: fill {fill:.2}, centre offset ({cx:+.2}, {cy:+.2})"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(gpu);
}

/// Side by side keeps a bare model's size as far as its view's width allows: a tall scan
/// (Nefertiti's bust) in each third of a `--compare` frame is at least three quarters as tall
/// as alone in the frame (without framing by its box it was a third), where a wide one (the
/// cow) still fits across its third.
#[test]
fn side_by_side_keeps_a_models_size() {
    let (w, h) = (640u32, 360u32);
    let Some(mut gpu) = common::headless(w, h) else { return };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let single = RenderSettings { particle_time: None, ..RenderSettings::default() };
    let compare = RenderSettings { compare: true, ..single.clone() };
    // The model's pixels in columns x0..x1 (those that change when it is hidden): their
    // bounding box (x0, x1, y0, y1), or None.
    let mut bounds = |scene: &mut illum::scene::graph::Scene, s: &RenderSettings, (c0, c1): (u32, u32)| {
        let (with, _) = gpu.capture(scene, s, 1).expect("capture");
        let model = scene.nodes.iter().position(|n| n.name == "model").expect("model node");
        scene.nodes[model].visible = false;
        let (without, _) = gpu.capture(scene, s, 1).expect("capture");
        scene.nodes[model].visible = true;
        let mut b: Option<(u32, u32, u32, u32)> = None;
        for y in 0..h {
            for x in c0..c1 {
                if with.pixel(x, y) != without.pixel(x, y) {
                    let (x0, x1, y0, y1) = b.unwrap_or((x, x + 1, y, y + 1));
                    b = Some((x0.min(x), x1.max(x + 1), y0.min(y), y1.max(y + 1)));
                }
            }
        }
        b
    };
    for (name, up) in [("nefertiti", illum::scene::up::Up::Z), ("cow", illum::scene::up::Up::Y)] {
        let options = illum::scene::staging::ObjOptions { up, ..Default::default() };
        let path = dir.join(format!("{name}.obj"));
        let mut scene = illum::scene::staging::load_with(Some(&path), options).expect("model loads");
        let alone = bounds(&mut scene, &single, (0, w)).expect("the model is drawn");
        let third = bounds(&mut scene, &compare, (0, w / 3)).expect("the model is drawn in the left third");
        let (tall_alone, tall_third) = ((alone.3 - alone.2) as f64, (third.3 - third.2) as f64);
        eprintln!("{name}: {tall_alone} px tall alone, {tall_third} px in a third of the frame, {third:?}");
        if name == "nefertiti" {
            assert!(
                tall_third >= 0.75 * tall_alone,
                "{name} keeps its height side by side: {tall_third} vs {tall_alone}"
            );
        }
        assert!(third.0 > 0 && third.1 < w / 3 && third.2 > 0 && third.3 < h, "{name} fits in its third: {third:?}");
    }
    common::finish(gpu);
}

/// The reference on triangle meshes: each shared model on the bare-OBJ stage (the demo's
/// lights, the model framed; the floor hidden) against the f64 ray-caster, which traces the same
/// vertices and normals through a BVH — inside silhouettes, at one sample, both models, wood on
/// and off: mean <= 1/255 and p99 <= 4/255, the bounds of the analytic scene.
#[test]
fn real_models_match_the_reference() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let mut failures = Vec::new();
    for name in ["teapot", "cow", "fandisk"] {
        let mut scene = illum::scene::staging::load(Some(&dir.join(format!("{name}.obj")))).expect("model loads");
        // The floor hidden: every interior pixel measured is the model's.
        for node in scene.nodes.iter_mut().filter(|n| matches!(n.shape, Some(illum::scene::Shape::Plane { .. }))) {
            node.visible = false;
        }
        for (model, texture) in [(Model::BlinnPhong, true), (Model::BlinnPhong, false), (Model::Gooch, false)] {
            // One sample per pixel, as the reference takes: mesh anti-aliasing blends the
            // pixels along creases, which tests/mesh_aa.rs measures against the integrated truth.
            let aa = illum::common::settings::Antialiasing::Off;
            let settings =
                RenderSettings { model, wood: texture, contours: Some(false), aa, ..RenderSettings::default() };
            let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &settings).expect("render");
            let s = acc.colour;
            let label = format!("mesh-{name}-{}-{}", model.name(), if texture { "wood" } else { "plain" });
            let mesh_node = scene.nodes.iter().position(|n| matches!(n.shape, Some(illum::scene::Shape::Mesh(_))));
            let mesh_px = reference.node.iter().filter(|&&n| n.is_some() && n == mesh_node).count();
            eprintln!(
                "{label}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px of the \
                 model ({mesh_px} px in all)",
                s.mean, s.p99, s.max, s.pixels
            );
            assert!(mesh_px > 8000, "{label}: the model covers the image ({mesh_px} px)");
            if s.mean > 1.0 || s.p99 > 4.0 {
                let at = common::write_failure(&label, &gpu, &reference.image);
                failures.push(format!("{label}: mean {:.3}, p99 {} (images at {at}-*.png)", s.mean, s.p99));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

/// MTL materials: `Kd`, `Ks`, `Ns` of each `usemtl` group are drawn (tests/wild/mtl/boxes.obj:
/// a red cube left, a blue one right), and the reference, which reads the same groups,
/// agrees inside silhouettes.
#[test]
fn mtl_colours_are_used() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/wild/mtl/boxes.obj");
    let mut scene = illum::scene::staging::load(Some(&path)).expect("boxes load");
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.parts.len(), 2, "two material groups");
    let names: Vec<_> =
        mesh.parts.iter().map(|p| scene.materials[p.material.expect("MTL material")].name.clone()).collect();
    assert_eq!(names, ["red", "blue"]);
    let settings = RenderSettings { contours: Some(false), ..RenderSettings::default() };
    let (acc, gpu, _) = illum::accuracy::evaluate(&mut h, &mut scene, &settings).expect("render");
    eprintln!(
        "boxes: mean {:.3}/255, p99 {:.0}/255 over {} interior px",
        acc.colour.mean, acc.colour.p99, acc.colour.pixels
    );
    assert!(acc.colour.mean <= 1.0 && acc.colour.p99 <= 4.0, "{:?}", acc.colour);
    // The most saturated pixel of each half: red on the left, blue on the right.
    let most = |x0: u32, x1: u32, channel: usize| {
        let mut best = (0i32, [0u8; 4]);
        for y in 0..gpu.height {
            for x in x0..x1 {
                let p = gpu.pixel(x, y);
                let score = p[channel] as i32 - (p[0] as i32 + p[1] as i32 + p[2] as i32 - p[channel] as i32) / 2;
                if score > best.0 {
                    best = (score, p);
                }
            }
        }
        best
    };
    let (red, blue) = (most(0, 160, 0), most(160, 320, 2));
    eprintln!("left {:?}, right {:?}", red.1, blue.1);
    assert!(red.0 > 100 && blue.0 > 100, "Kd colours drawn: {red:?} {blue:?}");
    common::finish(h);
}

/// Feature lines on meshes: the contour pass against the exact feature curves of the mesh
/// (silhouette edges between front- and back-facing triangles, creases sharper than the
/// detector's crease angle, boundaries; projected with the exact camera, hidden parts removed),
/// F1 with 1 px tolerance, a line pixel being one at least a quarter covered (an
/// anti-aliased line of one pixel straddles two): fandisk's creases and the cubes' edges are
/// drawn, and the cow, a smooth scan, gets no lines across its curvature (precision).
#[test]
fn feature_lines_match_the_exact_feature_curves() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let on = RenderSettings { model: Model::Gooch, contours: Some(true), ..RenderSettings::default() };
    let off = RenderSettings { contours: Some(false), ..on.clone() };
    let mut results = Vec::new();
    for file in
        ["tests/models/fandisk.obj", "tests/wild/mtl/boxes.obj", "tests/models/cow.obj", "tests/models/teapot.obj"]
    {
        let mut scene = illum::scene::staging::load(Some(&root.join(file))).expect("model loads");
        for node in scene.nodes.iter_mut().filter(|n| matches!(n.shape, Some(illum::scene::Shape::Plane { .. }))) {
            node.visible = false;
        }
        let (with, _) = h.capture(&mut scene, &on, 1).expect("capture");
        let (without, _) = h.capture(&mut scene, &off, 1).expect("capture");
        let gpu = illum::accuracy::line_pixels(&with, &without, [0, 0, 0], 0.25);
        let extent = ash::vk::Extent2D { width: 384, height: 216 };
        let exact = illum::reference::features::feature_pixels(&scene, &on, extent, on.contour.crease_angle_deg);
        let (precision, recall, f1) = illum::image::contour_f1(&exact, &gpu, 384, 216, 1);
        let count = |m: &[bool]| m.iter().filter(|&&b| b).count();
        eprintln!(
            "{file}: F1 {f1:.3} (precision {precision:.3}, recall {recall:.3}); {} GPU line px, {} exact feature px",
            count(&gpu),
            count(&exact)
        );
        results.push((file, f1, precision));
    }
    assert!(results[0].1 >= 0.9, "fandisk's creases: {results:?}");
    assert!(results[1].1 >= 0.9, "the cubes' edges: {results:?}");
    assert!(results[2].2 >= 0.85, "no lines across the cow's smooth curvature: {results:?}");
    common::finish(h);
}

/// MTL `map_Kd`: the image texture multiplies `Kd` where the mesh has texture coordinates
/// (tests/wild/textured: a cube whose faces each show a 64×64 checker with a dark mark in one
/// corner, one face a plain MTL colour). Seen face-on, so every pixel magnifies the texture
/// (the full-resolution level, bilinear), the GPU's image agrees with the reference's —
/// which interpolates the coordinates over the triangle and filters the same sRGB texels — within
/// the model bounds of the analytic scene, under both models. In the default three-quarter
/// view both checker colours are drawn.
#[test]
fn mtl_textures_are_sampled_as_the_reference_samples_them() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/wild/textured/textured.obj");
    let mut scene = illum::scene::staging::load(Some(&path)).expect("textured.obj loads");
    assert_eq!(scene.textures.len(), 1, "one texture");
    assert_eq!((scene.textures[0].image.width, scene.textures[0].image.height), (64, 64));
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.uvs.len(), mesh.vertices.len(), "texture coordinates kept");
    let crate_material = scene.materials.iter().find(|m| m.name == "crate").expect("crate");
    assert_eq!(crate_material.texture, Some(0));
    let plain = RenderSettings { contours: Some(false), ..RenderSettings::default() };
    let (gpu, _) = h.capture(&mut scene, &plain, 1).expect("render");
    let count = |f: &dyn Fn([u8; 4]) -> bool| {
        (0..gpu.height).flat_map(|y| (0..gpu.width).map(move |x| (x, y))).filter(|&(x, y)| f(gpu.pixel(x, y))).count()
    };
    let orange = count(&|p| p[0] as i32 - p[2] as i32 > 80);
    let teal = count(&|p| p[2] as i32 - p[0] as i32 > 60);
    assert!(orange > 1000 && teal > 1000, "the checker shows: {orange} orange, {teal} teal px");
    // Face-on: the +z face (its centre at z = 0.5 of the framed cube) fills the middle.
    let node = scene.nodes.iter().position(|n| n.shape.is_some()).expect("the model's node");
    scene.update_world();
    let centre = scene.nodes[node].world().transform_point3(glam::DVec3::ZERO);
    let size = scene.nodes[node].world().transform_vector3(glam::DVec3::X).length();
    scene.camera.target = centre;
    scene.camera.eye = centre + glam::DVec3::Z * 2.6 * size;
    scene.camera.up = glam::DVec3::Y;
    for model in Model::ALL {
        let settings = RenderSettings { model, ..plain.clone() };
        let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &settings).expect("render");
        let s = acc.colour;
        eprintln!(
            "textured cube face-on, {}: mean {:.3}/255, p99 {:.0}/255, max {:.0} over {} interior px",
            model.name(),
            s.mean,
            s.p99,
            s.max,
            s.pixels
        );
        if !(s.pixels > 5_000 && s.mean <= 1.0 && s.p99 <= 4.0) {
            let at = common::write_failure(&format!("textured-{}", model.name()), &gpu, &reference.image);
            panic!("{}: {s:?} (images at {at}-*.png)", model.name());
        }
    }
    common::finish(h);
}

/// A texture that is missing or neither a PNG nor a JPEG is named, and the material drawn without it; one
/// outside the model's folder is refused, as an MTL library outside it is.
#[test]
fn bad_textures_are_named_and_outside_ones_refused() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("bad-textures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("model")).expect("dir");
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n";
    let parse = |mtl: &str| {
        std::fs::write(dir.join("model/m.mtl"), mtl).expect("mtl");
        illum::scene::obj::parse_with_notes(obj.as_bytes(), "m.obj", &dir.join("model"), &dir.join("model"), Some(40.0))
    };
    let (mesh, notes) = parse("newmtl a\nmap_Kd missing.png\n").expect("loads without the texture");
    assert!(mesh.textures.is_empty() && mesh.materials[0].texture.is_none());
    assert!(notes.iter().any(|n| n.contains("missing.png") && n.contains("drawn without it")), "{notes:?}");
    std::fs::write(dir.join("model/fake.png"), b"not a png at all").expect("fake");
    let (_, notes) = parse("newmtl a\nmap_Kd -s 1 1 1 fake.png\n").expect("loads without the texture");
    assert!(notes.iter().any(|n| n.contains("fake.png") && n.contains("neither a PNG nor a JPEG")), "{notes:?}");
    std::fs::write(dir.join("outside.png"), b"x").expect("outside");
    let e = parse("newmtl a\nmap_Kd ../outside.png\n").expect_err("outside the folder");
    assert!(e.to_string().contains("inside the asset folder"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The MTL PBR extension's `Pm` and `Pr` set the PBR model's metallic and roughness; without
/// them the roughness follows the shininess (`Ns`); a value that is no number in 0..=1 is an
/// error naming the file and the key.
#[test]
fn mtl_pm_and_pr_set_metallic_and_roughness() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("mtl-pbr-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
    let parse = |mtl: &str| {
        std::fs::write(dir.join("m.mtl"), mtl).expect("mtl");
        illum::scene::obj::parse_with_notes(obj.as_bytes(), "m.obj", &dir, &dir, Some(40.0))
    };
    let (mesh, _) = parse("newmtl a\nNs 30\nPm 0.75\nPr 0.2\n").expect("loads");
    assert_eq!(mesh.materials[0].metallic_roughness(), (0.75, 0.2));
    let (mesh, _) = parse("newmtl a\nNs 30\n").expect("loads");
    let (metallic, roughness) = mesh.materials[0].metallic_roughness();
    // s = 2 / α² − 2 with α = r²: s = 30 is r = (2 / 32)^¼ = 0.5.
    assert!(metallic == 0.0 && (roughness - 0.5).abs() < 1e-12, "{roughness}");
    let e = parse("newmtl a\nPr 1.5\n").expect_err("out of range");
    assert!(e.to_string().contains("m.obj") && e.to_string().contains("Pr"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model saved z-up (a box 0.2 × 0.2 × 1 along z, as scans and CAD exports are) stands
/// upright on the stage with `--up z`, and lies on its side without: the pixels the model
/// covers (the frame against the same stage with the model hidden) are taller than wide only
/// when turned.
#[test]
fn a_z_up_model_stands_upright_with_up_z() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("up-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("tall-z.obj");
    let mut obj = String::new();
    for k in 0..8 {
        let (x, y, z) = ((k & 1) as f64 * 0.2, ((k >> 1) & 1) as f64 * 0.2, ((k >> 2) & 1) as f64);
        obj.push_str(&format!("v {x} {y} {z}\n"));
    }
    obj.push_str("f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    std::fs::write(&path, obj).expect("write the OBJ");
    let settings = RenderSettings { particle_time: None, wood: false, ..RenderSettings::default() };
    let mut aspect = |up| {
        let options = illum::scene::staging::ObjOptions { up, ..Default::default() };
        let mut scene = illum::scene::staging::load_with(Some(&path), options).expect("load");
        let (with, _) = h.capture(&mut scene, &settings, 1).expect("render");
        let model = scene.nodes.iter().position(|n| n.name == "model").expect("the model node");
        scene.nodes[model].visible = false;
        let (without, _) = h.capture(&mut scene, &settings, 1).expect("render");
        let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
        for (i, (a, b)) in with.data.chunks_exact(4).zip(without.data.chunks_exact(4)).enumerate() {
            if a != b {
                let (x, y) = (i as u32 % with.width, i as u32 / with.width);
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        assert!(x1 > x0 && y1 > y0, "the model covers no pixels");
        (y1 - y0 + 1) as f64 / (x1 - x0 + 1) as f64
    };
    let (upright, lying) = (aspect(illum::scene::mesh::Up::Z), aspect(illum::scene::mesh::Up::Y));
    eprintln!("height / width of the model's pixels: --up z {upright:.2}, default {lying:.2}");
    assert!(upright > 2.0, "with --up z the box stands: {upright:.2}");
    assert!(lying < 1.0, "without, it lies on its side: {lying:.2}");
    common::finish(h);
}

/// A bare OBJ is captured in its neutral material unless wood is asked for (`--texture on`).
#[test]
fn a_bare_obj_is_neutral_unless_wood_is_asked_for() {
    if common::headless(16, 16).is_none() {
        return;
    }
    let torus = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/torus.obj");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("neutral-{}.png", std::process::id()));
    let said = |extra: &[&str]| {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_illum"))
            .args(["capture", "--size", "64x36", "--frames", "1", "--scene"])
            .arg(&torus)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .expect("run capture");
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        String::from_utf8_lossy(&run.stderr).into_owned()
    };
    assert!(said(&[]).contains("(no wood"), "a bare OBJ starts without wood");
    assert!(said(&["--texture", "on"]).contains("(wood"), "--texture on gives it its wood");
}

/// Big and concave OBJ faces: a 100,000-corner circle loads as its fan triangles (a
/// linear check and fan, not quadratic work; the time is printed, the bench's to judge); the
/// same circle written with 6 decimals, as Blender writes OBJ (its rounding makes it slightly
/// concave: ear clipping), keeps its area; an L-shaped face keeps its area (ear clipping, not a
/// fan that would cover the notch).
#[test]
fn big_and_concave_faces_keep_their_shape() {
    let area = |m: &illum::scene::mesh::MeshData| -> f32 {
        let p = |i: u32| glam::Vec3::from_slice(&m.vertices[i as usize][..3]);
        m.indices.chunks_exact(3).map(|t| 0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).z).sum()
    };
    let n = 100_000;
    let mut text = String::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        text += &format!("v {:.7} {:.7} 0\n", a.cos(), a.sin());
    }
    text += "f";
    for i in 1..=n {
        text += &format!(" {i}");
    }
    text += "\n";
    let dir = std::env::temp_dir();
    let started = std::time::Instant::now();
    let circle = illum::scene::obj::parse(text.as_bytes(), "circle.obj", &dir, &dir).expect("loads");
    eprintln!("a {n}-corner face: {:.3} s, {} triangles", started.elapsed().as_secs_f64(), circle.indices.len() / 3);
    // A fan's thinnest slivers (a few, beside its apex) fall under the loader's zero-area test.
    assert!((n - 2 - 16..=n - 2).contains(&(circle.indices.len() / 3)), "{} triangles", circle.indices.len() / 3);
    assert!((area(&circle) - std::f32::consts::PI).abs() < 1e-3, "area {}", area(&circle));
    let mut six = String::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        six += &format!("v {:.6} {:.6} 0\n", a.cos(), a.sin());
    }
    six += &text[text.find("\nf").expect("the face") + 1..];
    let started = std::time::Instant::now();
    let rounded = illum::scene::obj::parse(six.as_bytes(), "circle6.obj", &dir, &dir).expect("loads");
    let seconds = started.elapsed().as_secs_f64();
    eprintln!("a {n}-corner face with 6 decimals: {seconds:.3} s, {} triangles", rounded.indices.len() / 3);
    assert!((area(&rounded) - std::f32::consts::PI).abs() < 1e-3, "area {}", area(&rounded));
    let l = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
    let l = illum::scene::obj::parse(l.as_bytes(), "l.obj", &dir, &dir).expect("loads");
    assert_eq!(l.indices.len(), 12);
    assert!((area(&l) - 3.0).abs() < 1e-5, "the L's area, not a fan's: {}", area(&l));
}

/// The crease angle for normals a file lacks, chosen from the mesh's shape: the cow (a scan
/// without normals) renders as with `--crease-angle 180` (smooth) within 2/255 at p99 over its
/// pixels, and fandisk (a CAD part) still differs from its all-smooth self along its creases.
#[test]
fn scans_are_smooth_and_cad_parts_keep_their_creases_by_default() {
    use illum::scene::staging::{load_with, ObjOptions};
    let Some(mut h) = common::headless(320, 240) else { return };
    let settings = RenderSettings { contours: Some(false), ..RenderSettings::default() };
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let mut results = Vec::new();
    for name in ["cow", "fandisk"] {
        let path = models.join(format!("{name}.obj"));
        let mut auto = load_with(Some(&path), ObjOptions::default()).expect("loads");
        let mut smooth =
            load_with(Some(&path), ObjOptions { crease_deg: Some(180.0), ..Default::default() }).expect("loads");
        let (a, _) = h.capture(&mut auto, &settings, 1).expect("capture");
        let (b, _) = h.capture(&mut smooth, &settings, 1).expect("capture");
        let (floor, _) = {
            let mut bare = load_with(Some(&path), ObjOptions::default()).expect("loads");
            bare.nodes.iter_mut().filter(|n| n.name != "floor").for_each(|n| n.visible = false);
            h.capture(&mut bare, &settings, 1).expect("capture")
        };
        // The model's pixels: where the frame differs from the stage without the model.
        let mut d: Vec<u8> = a
            .data
            .chunks_exact(4)
            .zip(b.data.chunks_exact(4))
            .zip(floor.data.chunks_exact(4))
            .filter(|((p, _), f)| p != f)
            .map(|((p, q), _)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
            .collect();
        d.sort_unstable();
        let (p99, max) = (d[d.len() * 99 / 100], d[d.len() - 1]);
        eprintln!("{name}: default against --crease-angle 180 over {} model px: p99 {p99}/255, max {max}/255", d.len());
        results.push((name, d.len(), p99, max));
    }
    common::finish(h);
    assert!(results[0].1 > 3000 && results[0].2 <= 2, "the cow is smooth by default: {results:?}");
    assert!(results[1].1 > 3000 && results[1].3 >= 40, "fandisk keeps its creases: {results:?}");
}
