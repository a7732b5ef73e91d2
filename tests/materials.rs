//! glTF 2.0's material textures as the file means them, each against an equivalent file without
//! it (written here, with PNGs made here): a uniform metallic-roughness texel against the same
//! factors, an occlusion texel against the same ambient, an emissive texel against the same
//! emissive factor, a uniform tilted normal texel against vertex normals tilted the same way —
//! with the file's tangents, MikkTSpace's and mirrored texture coordinates — under PBR and
//! Blinn-Phong, within 2/255 at p99 over every pixel; and textures that vary, sampled with a
//! clamping, nearest sampler, against the f64 reference inside silhouettes.

mod common;

use base64::Engine;
use illum::common::settings::{Antialiasing, Model, RenderSettings};
use illum::image::RgbaImage;
use serde_json::{json, Value};
use std::path::PathBuf;

/// A PNG of `w` × `h` RGBA texels `texel(x, y)`.
fn png(w: u32, h: u32, texel: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(png::ColorType::Rgba);
    let mut writer = encoder.write_header().expect("png header");
    let data: Vec<u8> = (0..w * h).flat_map(|i| texel(i % w, i / w)).collect();
    writer.write_image_data(&data).expect("png data");
    drop(writer);
    bytes
}

fn uniform_png(texel: [u8; 4]) -> Vec<u8> {
    png(4, 4, |_, _| texel)
}

/// A mesh's vertex attributes, glTF's: positions, normals, texture coordinates (v down) and
/// optional tangents, with its triangles.
struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    tangents: Option<Vec<[f32; 4]>>,
    indices: Vec<u16>,
}

/// A UV sphere of radius 1 (u around, v from the top down).
fn sphere() -> Mesh {
    let (slices, stacks) = (32u16, 16u16);
    let mut m = Mesh { positions: vec![], normals: vec![], uvs: vec![], tangents: None, indices: vec![] };
    for j in 0..=stacks {
        for i in 0..=slices {
            let (u, v) = (i as f32 / slices as f32, j as f32 / stacks as f32);
            let (theta, phi) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
            let p = [phi.sin() * theta.cos(), phi.cos(), -phi.sin() * theta.sin()];
            m.positions.push(p);
            m.normals.push(p);
            m.uvs.push([u, v]);
        }
    }
    let row = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b) = (j * row + i, (j + 1) * row + i);
            m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

/// A glTF of `mesh` with `material` (its textures naming `images`, PNG bytes) as JSON.
fn gltf(mesh: &Mesh, material: Value, images: &[Vec<u8>], samplers: Value) -> Value {
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let mut buffer: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut attributes = serde_json::Map::new();
    let mut add = |name: &str, bytes: Vec<u8>, count: usize, kind: &str, extra: Value| {
        views.push(json!({"buffer": 0, "byteOffset": buffer.len(), "byteLength": bytes.len()}));
        let mut accessor = json!({"bufferView": views.len() - 1, "componentType": 5126, "count": count, "type": kind});
        if let Value::Object(e) = extra {
            accessor.as_object_mut().expect("object").extend(e);
        }
        accessors.push(accessor);
        buffer.extend(bytes);
        while buffer.len() % 4 != 0 {
            buffer.push(0);
        }
        if !name.is_empty() {
            attributes.insert(name.into(), json!(accessors.len() - 1));
        }
    };
    let floats = |v: Vec<f32>| v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
    let (lo, hi) = mesh.positions.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])], [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])])
    });
    let count = mesh.positions.len();
    add("POSITION", floats(mesh.positions.concat()), count, "VEC3", json!({"min": lo, "max": hi}));
    add("NORMAL", floats(mesh.normals.concat()), count, "VEC3", json!({}));
    add("TEXCOORD_0", floats(mesh.uvs.concat()), count, "VEC2", json!({}));
    if let Some(t) = &mesh.tangents {
        add("TANGENT", floats(t.concat()), count, "VEC4", json!({}));
    }
    let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    views.push(json!({"buffer": 0, "byteOffset": buffer.len(), "byteLength": index_bytes.len()}));
    accessors.push(
        json!({"bufferView": views.len() - 1, "componentType": 5123, "count": mesh.indices.len(), "type": "SCALAR"}),
    );
    buffer.extend(index_bytes);
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": accessors.len() - 1, "material": 0}]}],
        "materials": [material],
        "textures": (0..images.len()).map(|i| json!({"source": i, "sampler": 0})).collect::<Vec<_>>(),
        "samplers": [samplers],
        "images": images.iter().map(|b| json!({"uri": format!("data:image/png;base64,{}", b64(b))})).collect::<Vec<_>>(),
        "buffers": [{"byteLength": buffer.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&buffer))}],
        "bufferViews": views,
        "accessors": accessors,
    })
}

fn scratch() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("materials-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    dir
}

fn load(doc: &Value, name: &str) -> illum::scene::graph::Scene {
    let path = scratch().join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_vec(doc).expect("json")).expect("write");
    illum::scene::staging::load(Some(&path)).expect("loads")
}

/// The p99 and max of the per-pixel largest channel difference, in /255, and the share of
/// pixels that differ at all.
fn difference(a: &RgbaImage, b: &RgbaImage) -> (f64, f64, f64) {
    let mut d: Vec<u8> = a
        .data
        .chunks_exact(4)
        .zip(b.data.chunks_exact(4))
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
        .collect();
    let differing = d.iter().filter(|&&x| x > 0).count() as f64 / d.len() as f64;
    d.sort_unstable();
    (d[(d.len() * 99) / 100] as f64, *d.last().unwrap_or(&0) as f64, differing)
}

/// Without an environment: its light's own error against the reference is tests/environment.rs'
/// subject (and the factors' files cannot say what occlusion does to it); under one, occlusion is
/// tested apart (`occlusion_darkens_an_environments_light`).
fn settings(model: Model) -> RenderSettings {
    RenderSettings {
        model,
        contours: Some(false),
        aa: Antialiasing::Off,
        particle_time: None,
        environment: illum::common::environment::Environment::Off,
        ..Default::default()
    }
}

const WIDTH: u32 = 192;
const HEIGHT: u32 = 144;

/// Renders `textured` and `plain` under PBR and Blinn-Phong; each pair within 2/255 at p99;
/// `changed`: `plain` with the material's factors as authored differs from it somewhere (the
/// texture matters, so the test could fail).
fn compare(
    h: &mut common::TestGpu,
    label: &str,
    textured: &mut illum::scene::graph::Scene,
    plain: &mut illum::scene::graph::Scene,
    bare: &mut illum::scene::graph::Scene,
    failures: &mut Vec<String>,
) {
    for model in [Model::Pbr, Model::BlinnPhong] {
        let s = settings(model);
        let (a, _) = h.capture(textured, &s, 1).expect("capture");
        let (b, _) = h.capture(plain, &s, 1).expect("capture");
        let (c, _) = h.capture(bare, &s, 1).expect("capture");
        let (p99, max, _) = difference(&a, &b);
        let (_, bare_max, bare_share) = difference(&a, &c);
        eprintln!(
            "{label} ({}): textured vs equivalent p99 {p99}/255, max {max}/255; vs without the texture: max {bare_max}/255 on {:.1} % of pixels",
            model.name(),
            100.0 * bare_share
        );
        if p99 > 2.0 {
            let at = common::write_failure(&format!("materials-{label}-{}", model.name()), &a, &b);
            failures.push(format!("{label} ({}): p99 {p99}/255 (images at {at}-*.png)", model.name()));
        }
        if bare_max < 8.0 || bare_share < 0.05 {
            failures.push(format!(
                "{label} ({}): the texture changes too little to test ({bare_max}/255 on {:.1} %)",
                model.name(),
                100.0 * bare_share
            ));
        }
    }
}

#[test]
fn uniform_material_textures_equal_their_factors() {
    let Some(mut h) = common::headless(WIDTH, HEIGHT) else { return };
    let mut failures = Vec::new();
    let trilinear = json!({});
    let base = [0.8, 0.5, 0.3, 1.0];
    let srgb_decode = |c: u8| illum::common::color::srgb_decode(c as f64 / 255.0);
    let ball = sphere();

    // Metallic-roughness: G roughness, B metalness, times factors of 1.
    let (g, b) = (140u8, 190u8);
    let mr = |metallic: f64, roughness: f64, texture: bool| {
        let mut pbr = json!({"baseColorFactor": base, "metallicFactor": metallic, "roughnessFactor": roughness});
        if texture {
            pbr["metallicRoughnessTexture"] = json!({"index": 0});
        }
        json!({"pbrMetallicRoughness": pbr})
    };
    let images = [uniform_png([255, g, b, 255])];
    let mut textured = load(&gltf(&ball, mr(1.0, 1.0, true), &images, trilinear.clone()), "mr");
    let mut plain = load(&gltf(&ball, mr(b as f64 / 255.0, g as f64 / 255.0, false), &[], trilinear.clone()), "mr-f");
    let mut bare = load(&gltf(&ball, mr(1.0, 1.0, false), &[], trilinear.clone()), "mr-bare");
    compare(&mut h, "metallic-roughness", &mut textured, &mut plain, &mut bare, &mut failures);

    // Occlusion: R 90 at strength 0.8 scales the ambient term (the equivalent: the ambient
    // strength scaled the same, as no glTF field says it).
    let occlusion = |texture: bool| {
        let mut m =
            json!({"pbrMetallicRoughness": {"baseColorFactor": base, "metallicFactor": 0.0, "roughnessFactor": 0.6}});
        if texture {
            m["occlusionTexture"] = json!({"index": 0, "strength": 0.8});
        }
        m
    };
    let images = [uniform_png([90, 255, 255, 255])];
    let mut textured = load(&gltf(&ball, occlusion(true), &images, trilinear.clone()), "ao");
    let mut plain = load(&gltf(&ball, occlusion(false), &[], trilinear.clone()), "ao-f");
    let mut bare = load(&gltf(&ball, occlusion(false), &[], trilinear.clone()), "ao-bare");
    let factor = 1.0 + 0.8 * (90.0 / 255.0 - 1.0);
    // A stronger ambient so the occlusion shows: the same in all three (the file's material
    // only, not the stage's floor).
    let own = |scene: &mut illum::scene::graph::Scene| {
        scene.materials.iter_mut().filter(|m| m.name == "materials[0]").for_each(|m| m.ambient = 0.9);
    };
    [&mut textured, &mut plain, &mut bare].into_iter().for_each(own);
    plain.materials.iter_mut().filter(|m| m.name == "materials[0]").for_each(|m| m.ambient *= factor);
    compare(&mut h, "occlusion", &mut textured, &mut plain, &mut bare, &mut failures);

    // Emission: the texel (sRGB) times a factor of 1 against the decoded colour as the factor.
    let texel = [200u8, 90, 30];
    let emissive = |factor: [f64; 3], texture: bool| {
        let mut m = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.2, 0.2, 1.0], "metallicFactor": 0.0},
                           "emissiveFactor": factor});
        if texture {
            m["emissiveTexture"] = json!({"index": 0});
        }
        m
    };
    let images = [uniform_png([texel[0], texel[1], texel[2], 255])];
    let mut textured = load(&gltf(&ball, emissive([1.0; 3], true), &images, trilinear.clone()), "em");
    let decoded = texel.map(srgb_decode);
    let mut plain = load(&gltf(&ball, emissive(decoded, false), &[], trilinear.clone()), "em-f");
    let mut bare = load(&gltf(&ball, emissive([1.0; 3], false), &[], trilinear.clone()), "em-bare");
    compare(&mut h, "emissive", &mut textured, &mut plain, &mut bare, &mut failures);

    // Normal: a uniform texel tilted in x and y, at scale 0.7, on the ball, against the ball
    // with vertex normals tilted the same way in its tangent frame: the tangent along u (the
    // position's derivative, or its opposite for mirrored coordinates), the bitangent
    // cross(n, t) · w up the image (against glTF's v, which runs down; §3.9.3's "+Y up").
    let nt = [200u8, 150, 220];
    let scale = 0.7;
    let t = nt.map(|c| c as f32 / 255.0 * 2.0 - 1.0);
    let normal_material = |texture: bool| {
        let mut m =
            json!({"pbrMetallicRoughness": {"baseColorFactor": base, "metallicFactor": 0.0, "roughnessFactor": 0.4}});
        if texture {
            m["normalTexture"] = json!({"index": 0, "scale": scale});
        }
        m
    };
    let images = [uniform_png([nt[0], nt[1], nt[2], 255])];
    for (case, mirrored, file_tangents) in [
        ("file tangents", false, true),
        ("MikkTSpace", false, false),
        ("mirrored, file tangents", true, true),
        ("mirrored, MikkTSpace", true, false),
    ] {
        let mut mesh = sphere();
        let (mut tilted, mut tangents) = (Vec::new(), Vec::new());
        for (p, uv) in mesh.positions.iter().zip(&mesh.uvs) {
            let n = glam::Vec3::from(*p);
            let (theta, phi) = (uv[0] * std::f32::consts::TAU, uv[1] * std::f32::consts::PI);
            let du = glam::Vec3::new(-theta.sin(), 0.0, -theta.cos()) * if mirrored { -1.0 } else { 1.0 };
            let dv = glam::Vec3::new(phi.cos() * theta.cos(), -phi.sin(), -phi.cos() * theta.sin());
            let w = if n.cross(du).dot(dv) > 0.0 { -1.0 } else { 1.0 };
            let b = n.cross(du) * w;
            tilted.push((du * t[0] * scale + b * t[1] * scale + n * t[2]).normalize().to_array());
            tangents.push([du.x, du.y, du.z, w]);
        }
        if mirrored {
            mesh.uvs.iter_mut().for_each(|uv| uv[0] = 1.0 - uv[0]);
        }
        if file_tangents {
            mesh.tangents = Some(tangents);
        }
        let mut tilted_mesh = sphere();
        tilted_mesh.normals = tilted;
        let mut textured = load(&gltf(&mesh, normal_material(true), &images, trilinear.clone()), "nm");
        let mut plain = load(&gltf(&tilted_mesh, normal_material(false), &[], trilinear.clone()), "nm-f");
        let mut bare = load(&gltf(&sphere(), normal_material(false), &[], trilinear.clone()), "nm-b");
        compare(&mut h, &format!("normal, {case}"), &mut textured, &mut plain, &mut bare, &mut failures);
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Textures that vary (a checkerboard of metalness and roughness, a bumpy normal texture, an
/// emissive stripe, occlusion), read through a clamping, nearest sampler with coordinates
/// beyond [0, 1], against the f64 reference (which samples the same texels the same way) inside
/// silhouettes at one sample a pixel: mean <= 1/255, p99 <= 4/255, the mesh bounds.
#[test]
fn varying_material_textures_match_the_reference() {
    let Some(mut h) = common::headless(WIDTH, HEIGHT) else { return };
    let mut ball = sphere();
    // Coordinates from −0.25 to 1.25: the clamped edge texels cover the rest.
    ball.uvs.iter_mut().for_each(|uv| *uv = [uv[0] * 1.5 - 0.25, uv[1] * 1.5 - 0.25]);
    let images = [
        png(8, 8, |x, y| if (x + y) % 2 == 0 { [255, 60, 255, 255] } else { [255, 220, 0, 255] }),
        png(8, 8, |x, _| [if x % 4 < 2 { 90 } else { 170 }, 128, 230, 255]),
        png(8, 8, |_, y| if y == 3 { [255, 160, 40, 255] } else { [0, 0, 0, 255] }),
        png(8, 8, |x, y| [(60 + 24 * ((x + y) % 8)) as u8, 0, 0, 255]),
    ];
    let material = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.7, 0.5, 1.0], "metallicRoughnessTexture": {"index": 0}},
        "normalTexture": {"index": 1},
        "emissiveTexture": {"index": 2},
        "emissiveFactor": [0.5, 0.5, 0.5],
        "occlusionTexture": {"index": 3},
    });
    // NEAREST, CLAMP_TO_EDGE.
    let samplers = json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071});
    let mut scene = load(&gltf(&ball, material, &images, samplers), "varying");
    let maps = scene.materials.iter().find(|m| m.maps.normal.is_some()).expect("the normal texture is read").maps;
    assert!(maps.metallic_roughness.is_some() && maps.emissive.is_some() && maps.occlusion.is_some(), "{maps:?}");
    assert!(scene.meshes.iter().any(|m| m.tangents.iter().any(|t| t[3] != 0.0)), "MikkTSpace made tangents");
    let mut failures = Vec::new();
    for model in [Model::Pbr, Model::BlinnPhong, Model::Gooch] {
        let s = settings(model);
        let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &s).expect("render");
        let c = acc.colour;
        eprintln!(
            "varying textures ({}): mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px",
            model.name(),
            c.mean,
            c.p99,
            c.max,
            c.pixels
        );
        assert!(c.pixels > 3000, "the ball covers the image ({} px)", c.pixels);
        if c.mean > 1.0 || c.p99 > 4.0 {
            let at = common::write_failure(&format!("materials-varying-{}", model.name()), &gpu, &reference.image);
            failures.push(format!("{}: mean {:.3}, p99 {} (images at {at}-*.png)", model.name(), c.mean, c.p99));
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Under an environment (the neutral studio, no light), an occlusion texel of R = 90 at strength
/// 1 scales the ball's light, all of it indirect, by 90/255 under PBR and Blinn-Phong (whose
/// ambient light the environment gives): every bright enough pixel's linear value within 3 %
/// of that share of the unoccluded one's.
#[test]
fn occlusion_darkens_an_environments_light() {
    let Some(mut h) = common::headless(WIDTH, HEIGHT) else { return };
    let ball = sphere();
    let material = |texture: bool| {
        let mut m = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.7, 1.0], "metallicFactor": 0.3, "roughnessFactor": 0.5}});
        if texture {
            m["occlusionTexture"] = json!({"index": 0});
        }
        m
    };
    let images = [uniform_png([90, 255, 255, 255])];
    let mut occluded = load(&gltf(&ball, material(true), &images, json!({})), "ao-env");
    let mut open = load(&gltf(&ball, material(false), &[], json!({})), "ao-env-open");
    let linear = |c: u8| illum::common::color::srgb_decode(c as f64 / 255.0);
    let mut failures = Vec::new();
    for model in [Model::Pbr, Model::BlinnPhong] {
        let s = RenderSettings {
            environment: illum::common::environment::Environment::parse("neutral").expect("neutral"),
            ..settings(model)
        };
        for scene in [&mut occluded, &mut open] {
            scene.lights.clear();
            // The stage's floor hidden: only the ball, with Blinn-Phong's ambient strength 1.
            scene.nodes.iter_mut().filter(|n| n.name == "floor").for_each(|n| n.visible = false);
            scene.materials.iter_mut().filter(|m| m.name == "materials[0]").for_each(|m| m.ambient = 1.0);
        }
        let (a, _) = h.capture(&mut occluded, &s, 1).expect("capture");
        let (b, _) = h.capture(&mut open, &s, 1).expect("capture");
        let expected = 90.0 / 255.0;
        let ratios: Vec<f64> = a
            .data
            .chunks_exact(4)
            .zip(b.data.chunks_exact(4))
            .filter(|(_, q)| linear(q[0]) > 0.2 && q != &&[0, 0, 0, 255][..])
            .map(|(p, q)| linear(p[0]) / linear(q[0]))
            .collect();
        let worst = ratios.iter().map(|r| (r / expected - 1.0).abs()).fold(0.0, f64::max);
        eprintln!(
            "occlusion under the studio ({}): {} px, worst ratio {:.1} % from {expected:.3}",
            model.name(),
            ratios.len(),
            100.0 * worst
        );
        if ratios.len() < 2000 || worst > 0.03 {
            failures.push(format!("{}: {} px, worst {:.1} %", model.name(), ratios.len(), 100.0 * worst));
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}
