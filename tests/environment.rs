//! Light from an environment: a white furnace (a uniform environment of radiance 0.5 read from
//! a Radiance .hdr written here, no light, tone mapping off) where a rough white metal returns
//! the radiance within 1 % and a white dielectric within the glTF BRDF's own excess; and the
//! PBR sphere grid under the neutral studio against the reference, which integrates the
//! studio's radiance over the BRDF at every pixel (what the split sum approximates).

mod common;

use illum::common::environment::Environment;
use illum::common::settings::{Antialiasing, Model, RenderSettings, SpecularAa};
use illum::scene::demo;
use illum::scene::graph::Shape;

const W: u32 = 384;
const H: u32 = 216;

fn settings(environment: Environment) -> RenderSettings {
    RenderSettings {
        model: Model::Pbr,
        particle_time: None,
        aa: Antialiasing::Off,
        contours: Some(false),
        environment,
        pbr: illum::common::settings::PbrParams { specular_aa: SpecularAa::Off, ..Default::default() },
        ..RenderSettings::default()
    }
}

/// A uniform `radiance` as a flat RGBE .hdr: mantissa 128 (0.5) at the exponent that makes it.
fn uniform_hdr(radiance: f32) -> std::path::PathBuf {
    let e = (radiance / 0.5).log2().round() as i32 + 128;
    let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 16 +X 32\n".to_vec();
    for _ in 0..16 * 32 {
        bytes.extend([128, 128, 128, e as u8]);
    }
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(format!("uniform-{}.hdr", std::process::id()));
    std::fs::write(&path, bytes).expect("write");
    path
}

fn linear(c: u8) -> f64 {
    illum::common::color::srgb_decode(c as f64 / 255.0)
}

/// The pixels of node `node` whose neighbours two pixels away are the node's too (away from
/// its rim), per the reference's node map.
fn inner(node: &[Option<usize>], of: usize) -> Vec<usize> {
    let (w, h) = (W as usize, H as usize);
    (0..w * h)
        .filter(|&i| {
            let (x, y) = (i % w, i / w);
            x >= 2 && y >= 2 && x + 2 < w && y + 2 < h && {
                let same = |x: usize, y: usize| node[y * w + x] == Some(of);
                same(x, y) && same(x - 2, y) && same(x + 2, y) && same(x, y - 2) && same(x, y + 2)
            }
        })
        .collect()
}

#[test]
fn a_white_furnace_returns_what_the_environment_gives() {
    let Some(mut h) = common::headless(W, H) else { return };
    let path = uniform_hdr(0.5);
    let environment = Environment::parse(path.to_str().expect("utf-8")).expect("reads the .hdr");
    let mut scene = demo::pbr_spheres(false);
    scene.lights.clear();
    // Every sphere white: the grid's metals (rows 2, 3) and dielectrics (row 1).
    scene.materials.iter_mut().for_each(|m| m.base_color = [1.0; 3]);
    let s = settings(environment);
    let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &s).expect("render");
    let mut failures = Vec::new();
    for (i, n) in scene.nodes.iter().enumerate() {
        if !matches!(n.shape, Some(Shape::Sphere { .. })) {
            continue;
        }
        let m = &scene.materials[n.material];
        let (metallic, roughness) = m.metallic_roughness();
        let pixels = inner(&reference.node, i);
        let value = |image: &illum::image::RgbaImage, p: usize| linear(image.data[p * 4]);
        let (lo, hi) =
            pixels.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &p| (lo.min(value(&gpu, p)), hi.max(value(&gpu, p))));
        let (rlo, rhi) = pixels.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &p| {
            (lo.min(value(&reference.image, p)), hi.max(value(&reference.image, p)))
        });
        eprintln!(
            "furnace, metallic {metallic} roughness {roughness}: {} px from {lo:.4} to {hi:.4} (reference {rlo:.4} to {rhi:.4})",
            pixels.len()
        );
        assert!(pixels.len() > 200, "{}: {} px", n.name, pixels.len());
        if metallic == 1.0 && roughness >= 0.5 && (lo < 0.495 || hi > 0.505) {
            failures.push(format!("{}: {lo:.4} to {hi:.4}, not within 1 % of 0.5", n.name));
        }
        // A dielectric: what the glTF BRDF itself reflects (its reference: more than arrives at
        // smooth grazing views, less from rough ones), within 1 % of the radiance.
        if metallic == 0.0 && (lo < rlo - 0.005 || hi > rhi + 0.005) {
            failures.push(format!("{}: {lo:.4} to {hi:.4}, reference {rlo:.4} to {rhi:.4}", n.name));
        }
    }
    eprintln!("furnace against the reference: interior mean {:.3}/255, p99 {:.0}/255", acc.colour.mean, acc.colour.p99);
    if !failures.is_empty() {
        let at = common::write_failure("environment-furnace", &gpu, &reference.image);
        failures.push(format!("images at {at}-*.png"));
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The sphere grid (dielectric, half-metal and metal at five roughnesses) under the neutral
/// studio and its directional light, against the reference inside silhouettes (two pixels in
/// from each sphere's outline) at one sample a pixel. The split sum's error is the metals':
/// all interior pixels' mean <= 1/255; the dielectrics' p99 <= 2/255; the metals' and
/// half-metals' p99 <= 12/255 (measured: up to 10, at roughness 0.5 and 1, where the bright key
/// panel spans the lobe, which the prefiltering assumes seen head-on). And the studio changes
/// the image (its metals are no longer black on their unlit side).
#[test]
fn the_neutral_studio_matches_the_integrated_environment() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::pbr_spheres(false);
    let neutral = settings(Environment::parse("neutral").expect("neutral"));
    let (acc, gpu, reference) = illum::accuracy::evaluate(&mut h, &mut scene, &neutral).expect("render");
    let c = acc.colour;
    eprintln!(
        "neutral studio: interior mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} px",
        c.mean, c.p99, c.max, c.pixels
    );
    let mut failures = Vec::new();
    for (i, n) in scene.nodes.iter().enumerate() {
        let px = inner(&reference.node, i);
        if px.is_empty() {
            continue;
        }
        let mut d: Vec<u8> = px
            .iter()
            .map(|&p| (0..3).map(|c| gpu.data[p * 4 + c].abs_diff(reference.image.data[p * 4 + c])).max().unwrap_or(0))
            .collect();
        d.sort_unstable();
        let mean = d.iter().map(|&x| x as f64).sum::<f64>() / d.len() as f64;
        let p99 = d[d.len() * 99 / 100];
        eprintln!("  {}: mean {mean:.2}/255, p99 {p99}/255, max {}/255", n.name, d[d.len() - 1]);
        let bound = if scene.materials[n.material].metallic_roughness().0 == 0.0 { 2 } else { 12 };
        if p99 > bound {
            failures.push(format!("{}: p99 {p99}/255 > {bound}", n.name));
        }
    }
    let (off, _) = h.capture(&mut scene, &settings(Environment::Off), 1).expect("capture");
    let brighter =
        gpu.data.chunks_exact(4).zip(off.data.chunks_exact(4)).filter(|(a, b)| a[0] > b[0].saturating_add(8)).count();
    eprintln!("{brighter} px brighter by more than 8/255 than without the studio");
    assert!(brighter > 5000, "the studio lights the spheres ({brighter} px)");
    assert!(c.pixels > (W * H / 8) as usize, "too few interior pixels ({})", c.pixels);
    if c.mean > 1.0 {
        failures.push(format!("interior mean {:.3}/255", c.mean));
    }
    if !failures.is_empty() {
        let at = common::write_failure("environment-neutral", &gpu, &reference.image);
        failures.push(format!("images at {at}-*.png"));
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}
