//! The frame plan of every settings combination the CLI, the viewer's keys and panel, and
//! scene files can reach, built without a GPU: each must be one a renderer can record
//! (`FramePlan::check`), and hold no step of a mode that is off.

use super::draws::MeshKey;
use super::frame_data::{self, FrameData};
use super::passes::{Draw, PassId, PipelineKey};
use super::plan::{Capabilities, Extras, FramePlan, Stamp, Step};
use crate::common::settings::{Antialiasing, ContourDetector, Model, RenderSettings};
use crate::scene::graph::{Scene, Shape, Transform};
use ash::vk;

/// The demo (spheres, planes, a cube, wood, particles) with a mesh node added (a loaded OBJ's
/// draws: no analytic outline, two material groups).
fn scenes() -> Vec<(&'static str, Scene)> {
    let demo = crate::scene::demo::demo().expect("demo scene");
    let mut with_mesh = crate::scene::demo::demo().expect("demo scene");
    let obj = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/torus.obj");
    let mesh = crate::scene::obj::load(&obj, obj.parent().expect("a folder")).expect("torus.obj");
    with_mesh.meshes.push(mesh);
    let index = with_mesh.meshes.len() - 1;
    with_mesh.add(None, "torus", Transform::default(), Some(Shape::Mesh(index)), 0);
    with_mesh.update_world();
    vec![("demo", demo), ("demo + mesh", with_mesh)]
}

/// Every combination of the settings a user reaches, and the bench's variants.
fn settings() -> Vec<RenderSettings> {
    let mut all = Vec::new();
    for aa in Antialiasing::ALL {
        for model in Model::ALL {
            for contours in [None, Some(true), Some(false)] {
                for (wood, compare, per_vertex, reversed_z) in bools4() {
                    for (particles, visible, splat, wide) in bools4() {
                        let mut s =
                            RenderSettings { aa, model, contours, wood, compare, reversed_z, ..Default::default() };
                        s.bench.per_vertex = per_vertex;
                        s.particle_time = particles.then_some(2.0);
                        s.particles_visible = visible;
                        s.particle_splat = splat;
                        s.contour.width = if wide { 3 } else { 1 };
                        s.band_limited_wood = !wide;
                        s.contour.detector = match (splat, wide) {
                            (true, _) => ContourDetector::Geometry,
                            (false, true) => ContourDetector::DepthNormal,
                            (false, false) => ContourDetector::AbsoluteDepth,
                        };
                        all.push(s);
                    }
                }
            }
        }
    }
    all
}

fn bools4() -> impl Iterator<Item = (bool, bool, bool, bool)> {
    (0..16u32).map(|i| (i & 1 != 0, i & 2 != 0, i & 4 != 0, i & 8 != 0))
}

const EXTENT: vk::Extent2D = vk::Extent2D { width: 96, height: 54 };

/// The modes a plan's steps belong to, each checked against the settings that turn it on.
fn check_modes(data: &FrameData, caps: Capabilities, extras: Extras, plan: &FramePlan) -> Result<(), String> {
    let s = &data.settings;
    let draws: Vec<_> = plan.draws().collect();
    let has = |f: &dyn Fn(&PipelineKey) -> bool| draws.iter().any(|d| f(&d.key));
    let expect = |what: &str, present: bool, wanted: bool| match present == wanted {
        true => Ok(()),
        false => Err(format!("{what}: in the plan {present}, asked {wanted}")),
    };
    let particles = data.particles.as_ref();
    expect("simulation", plan.has(&Step::Simulate), particles.is_some())?;
    expect("splat", plan.has(&Step::Splat), particles.is_some_and(|p| p.visible))?;
    expect(
        "impostors",
        draws.iter().any(|d| matches!(d.draw, Draw::Impostors { .. })),
        particles.is_some_and(|p| p.visible && !p.emitters.is_empty()),
    )?;
    let resolve = particles.is_some_and(|p| p.visible && p.splat) && caps.splat;
    expect("resolve", draws.iter().any(|d| d.draw == Draw::Resolve), resolve)?;
    expect("background copy", plan.has(&Step::CopyBackground), caps.copied_background)?;
    expect(
        "drawn background",
        has(&|k| matches!(k, PipelineKey::Background(_))),
        data.direct && !caps.copied_background,
    )?;
    expect("post pass", plan.has(&Step::Begin(PassId::Post)), !data.direct)?;
    let msaa = s.aa == Antialiasing::Msaa;
    expect("MSAA shading", has(&|k| matches!(k, PipelineKey::Shade(k) if k.msaa.is_some())), msaa)?;
    let analytic = data.views.iter().any(|v| data.analytic_aa(v))
        && data.draws.iter().any(|d| d.class().outline != super::draws::Outline::None);
    expect("fringe", has(&|k| matches!(k, PipelineKey::Fringe(_))), analytic)?;
    let meshes = data.draws.iter().any(|d| matches!(d.mesh, MeshKey::Loaded(_) | MeshKey::Cube));
    let analytic_view = data.views.iter().any(|v| data.analytic_aa(v));
    expect("kept mesh edges", !data.edges.draws.is_empty(), analytic_view && meshes)?;
    let edges = analytic_view && meshes && (!data.direct || caps.copy_output);
    expect("mesh edges", has(&|k| matches!(k, PipelineKey::MeshEdges(_))), edges)?;
    expect("output copy", plan.has(&Step::CopyOutput), edges && data.direct)?;
    let geometry_lines = s.contour.detector.object_space();
    let line_views = data.views.iter().any(|v| v.contours) && geometry_lines;
    expect("kept line segments", !data.edges.lines.is_empty(), line_views && !data.draws.is_empty())?;
    expect("object-space lines", has(&|k| matches!(k, PipelineKey::Lines(_))), line_views && !data.draws.is_empty())?;
    expect(
        "image-space detector",
        has(&|k| matches!(k, PipelineKey::Post(p) if p.detector.is_some())),
        data.views.iter().any(|v| v.contours) && !geometry_lines,
    )?;
    expect(
        "FXAA",
        has(&|k| matches!(k, PipelineKey::Post(p) if p.fxaa)),
        s.aa == Antialiasing::Fxaa && data.views.iter().any(|v| !v.contours || geometry_lines),
    )?;
    expect(
        "supersampling",
        has(&|k| matches!(k, PipelineKey::Post(p) if p.supersample > 1)),
        s.aa == Antialiasing::Ssaa,
    )?;
    expect("overlay", plan.has(&Step::Overlay), extras.overlay)?;
    expect("readback", plan.has(&Step::Readback), extras.readback)?;
    expect("pick", plan.steps.iter().any(|s| matches!(s, Step::Pick(_))), extras.pick.is_some())?;
    let views = data.views.len();
    let shaded = draws.iter().filter(|d| matches!(d.key, PipelineKey::Shade(_))).count();
    expect("a shading draw per view (MSAA: three)", shaded == views * if msaa { 3 } else { 1 }, true)
}

#[test]
fn every_reachable_frame_plans_a_well_formed_frame() {
    let all = settings();
    let mut plans = 0;
    for (name, scene) in scenes() {
        for settings in &all {
            let data = frame_data::build(&scene, settings, EXTENT);
            for i in 0..16u32 {
                let caps = Capabilities { copied_background: i & 1 != 0, splat: i & 2 != 0, copy_output: i & 8 == 0 };
                let extras = Extras {
                    overlay: i & 4 != 0,
                    readback: i & 4 == 0,
                    pick: (i & 6 == 6).then_some((3, 4)),
                    kept_shadows: if i & 1 != 0 { 0b101 } else { 0 },
                };
                let plan = FramePlan::build(&data, caps, extras);
                let fail = |e: String| panic!("{name}, {settings:?}, {caps:?}, {extras:?}: {e}\n{plan:#?}");
                plan.check().unwrap_or_else(fail);
                check_modes(&data, caps, extras, &plan).unwrap_or_else(fail);
                plans += 1;
            }
        }
    }
    assert!(plans > 10_000, "{plans} plans checked");
}

/// The checks fail on plans that are wrong in the ways a pass module could get them wrong.
#[test]
fn a_wrong_plan_fails_its_check() {
    let scene = crate::scene::demo::demo().expect("demo scene");
    let data = frame_data::build(&scene, &RenderSettings::default(), EXTENT);
    let good = FramePlan::build(&data, Capabilities::default(), Extras::default());
    good.check().expect("the default frame's plan");
    let first_draw = good
        .steps
        .iter()
        .position(|s| matches!(s, Step::Draw(d) if matches!(d.key, PipelineKey::Geometry(_))))
        .expect("a geometry draw");
    let corrupt = |f: &dyn Fn(&mut FramePlan)| {
        let mut plan = good.clone();
        f(&mut plan);
        plan.check()
    };
    // A geometry pipeline made for the post pass's frame (the key says not direct).
    let wrong_pass = corrupt(&|p| {
        if let Step::Draw(d) = &mut p.steps[first_draw] {
            if let PipelineKey::Geometry(k) = &mut d.key {
                k.direct = !k.direct;
            }
        }
    });
    assert!(wrong_pass.is_err_and(|e| e.contains("made for")), "a key for another pass");
    // Timestamps out of order.
    let swapped = corrupt(&|p| {
        let a = p.steps.iter().position(|s| *s == Step::Stamp(Stamp::Simulated)).unwrap_or(0);
        let b = p.steps.iter().position(|s| *s == Step::Stamp(Stamp::Splatted)).unwrap_or(0);
        p.steps.swap(a, b);
    });
    assert!(swapped.is_err_and(|e| e.contains("timestamps")), "stamps swapped");
    // A shading draw in the geometry subpass.
    let no_subpass = corrupt(&|p| p.steps.retain(|s| *s != Step::NextSubpass));
    assert!(no_subpass.is_err(), "no next subpass");
    // A draw after its pass ended.
    let outside = corrupt(&|p| {
        let step = p.steps.remove(first_draw);
        p.steps.push(step);
    });
    assert!(outside.is_err_and(|e| e.contains("outside any pass")), "a draw outside");
    // A full-screen pipeline asked to draw nodes.
    let wrong_draw = corrupt(&|p| {
        let shade = p.steps.iter().position(|s| matches!(s, Step::Draw(d) if matches!(d.key, PipelineKey::Shade(_))));
        if let Some(Step::Draw(d)) = shade.map(|i| &mut p.steps[i]) {
            d.draw = Draw::Nodes(0..1);
        }
    });
    assert!(wrong_draw.is_err_and(|e| e.contains("cannot draw")), "a shading pipeline drawing nodes");
}

/// Spheres under about a pixel get no fringe however many there are (100,000 of 0.45 px
/// radius), where ones of a few pixels (1,000 of 4 px) do.
#[test]
fn only_spheres_of_a_pixel_or_more_get_a_fringe() {
    let extent = vk::Extent2D { width: 640, height: 360 };
    let caps = Capabilities { copy_output: true, ..Capabilities::default() };
    for (n, fringe) in [(100_000, false), (1_000, true)] {
        let scene = crate::scene::demo::grid_overview(n);
        let data = frame_data::build(&scene, &RenderSettings::default(), extent);
        let plan = FramePlan::build(&data, caps, Extras::default());
        let fringes = plan.draws().filter(|d| matches!(d.key, PipelineKey::Fringe(_))).count();
        assert_eq!(fringes > 0, fringe, "{n} spheres: {fringes} fringe draws");
    }
}
