//! The viewer's click selects the node under the cursor through the GPU's pick pass
//! (`render/pick.rs`). Checked against the exact ray caster: at pixels away from
//! silhouettes (the reference's 3×3 block shows one node) the pick must name the node the
//! reference's ray through that pixel centre hits, background included — on the analytic
//! scene, side by side, and on a real mesh drawn in several material ranges.

mod common;

use illum::common::settings::RenderSettings;
use illum::reference::raycast;
use illum::scene::demo;
use illum::scene::graph::Scene;
use std::path::Path;

const W: u32 = 192;
const H: u32 = 108;

/// Picks every `step`-th pixel whose 3×3 block is one node in the reference; returns
/// (pixels compared, disagreements, nodes seen).
fn compare(
    h: &mut illum::render::headless::Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    step: u32,
) -> (usize, Vec<String>, usize) {
    scene.update_world();
    let reference = raycast::render(scene, settings, ash::vk::Extent2D { width: W, height: H });
    let at = |x: u32, y: u32| reference.node[(y * W + x) as usize];
    let mut compared = 0;
    let mut wrong = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let particles = scene.nodes.len();
    for y in (1..H - 1).step_by(step as usize) {
        for x in (1..W - 1).step_by(step as usize) {
            let expected = at(x, y);
            let uniform = (0..9).all(|k| at(x + k % 3 - 1, y + k / 3 - 1) == expected);
            if !uniform || expected.is_some_and(|n| n >= particles) {
                continue;
            }
            let got = h.pick(scene, settings, (x, y)).expect("pick");
            compared += 1;
            seen.insert(expected);
            if got != expected {
                let name = |n: Option<usize>| n.map_or("nothing".to_string(), |n| scene.nodes[n].name.clone());
                wrong.push(format!("({x}, {y}): picked {}, the reference hits {}", name(got), name(expected)));
            }
        }
    }
    (compared, wrong, seen.len())
}

#[test]
fn a_click_picks_the_node_the_reference_ray_hits() {
    let Some(mut gpu) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    for compare_views in [false, true] {
        let settings = RenderSettings { compare: compare_views, ..RenderSettings::default() };
        let (n, wrong, nodes) = compare(&mut gpu, &mut scene, &settings, 9);
        eprintln!("analytic (side by side {compare_views}): {n} pixels picked, {} wrong, {nodes} nodes", wrong.len());
        assert!(n > 150, "too few pixels compared: {n}");
        assert!(nodes >= 4, "the grid must cross several nodes and the background: {nodes}");
        assert!(wrong.is_empty(), "{wrong:#?}");
    }
    common::finish(gpu);
}

#[test]
fn a_click_picks_a_mesh_drawn_in_material_ranges() {
    let Some(mut gpu) = common::headless(W, H) else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/wild/mtl/boxes.obj");
    let mut scene = illum::scene::staging::load(Some(&path)).expect("boxes.obj loads");
    let settings = RenderSettings::default();
    let (n, wrong, nodes) = compare(&mut gpu, &mut scene, &settings, 6);
    eprintln!("boxes.obj: {n} pixels picked, {} wrong, {nodes} nodes", wrong.len());
    assert!(n > 150, "too few pixels compared: {n}");
    assert!(nodes >= 2, "the grid must cross the model and the floor or background: {nodes}");
    assert!(wrong.is_empty(), "{wrong:#?}");
    common::finish(gpu);
}
