//! A mesh's exact feature curves as seen from a camera: silhouette edges (between a face
//! turned towards the eye and one turned away), creases (faces meeting at more than a
//! dihedral angle) and boundary edges (one face), projected with the frame's f64 matrices and
//! kept where visible (a ray from the eye reaches them first, through the mesh's BVH). What
//! the contour pass is compared with on meshes (F1 at 1 px).

use super::bvh::MeshBvh;
use crate::common::settings::RenderSettings;
use crate::common::view::{view_setups, Extent};
use crate::scene::graph::{Scene, Shape};
use glam::{DVec3, DVec4};
use std::collections::HashMap;

/// Pixels the visible feature curves of `scene`'s mesh nodes cross (row-major, `extent`),
/// with creases sharper than `crease_deg`. `update_world` must have run.
pub fn feature_pixels(
    scene: &Scene,
    settings: &RenderSettings,
    extent: impl Into<Extent>,
    crease_deg: f64,
) -> Vec<bool> {
    let extent = extent.into();
    let (w, h) = (extent.width as usize, extent.height as usize);
    let mut mask = vec![false; w * h];
    let views = view_setups(scene, settings, extent);
    let Some(view) = views.first() else { return mask };
    let cos_crease = crease_deg.to_radians().cos();
    for node in scene.nodes.iter().filter(|n| n.visible) {
        let Some(Shape::Mesh(m)) = node.shape else { continue };
        let Some(mesh) = scene.meshes.get(m) else { continue };
        let model = node.world();
        let inverse = model.inverse();
        let eye_object = inverse.transform_point3(view.eye);
        let bvh = MeshBvh::new(mesh);
        let pos = |i: u32| {
            let v = mesh.vertices[i as usize];
            DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
        };
        // Welded edges (by position: crease normals split vertices) → their faces.
        let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let mut edges: HashMap<([u64; 3], [u64; 3]), Vec<usize>> = HashMap::new();
        let triangles = mesh.indices.len() / 3;
        let mut normals = Vec::with_capacity(triangles);
        for t in 0..triangles {
            let [a, b, c] = [0, 1, 2].map(|k| pos(mesh.indices[t * 3 + k]));
            normals.push(((b - a).cross(c - a).normalize_or_zero(), a));
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let (kp, kq) = (key(p), key(q));
                edges.entry(if kp < kq { (kp, kq) } else { (kq, kp) }).or_default().push(t);
            }
        }
        let facing = |t: usize| normals[t].0.dot(eye_object - normals[t].1) > 0.0;
        for ((kp, kq), faces) in &edges {
            let feature = match faces.as_slice() {
                [_] => true,
                [f, g] => facing(*f) != facing(*g) || normals[*f].0.dot(normals[*g].0) < cos_crease,
                _ => true, // non-manifold
            };
            if !feature {
                continue;
            }
            let (p, q) = (kp.map(f64::from_bits), kq.map(f64::from_bits));
            let (p, q) = (DVec3::from(p), DVec3::from(q));
            mark_edge(&mut mask, w, h, view, &model, &bvh, eye_object, p, q);
        }
    }
    mask
}

/// Marks the visible pixels of object-space edge p–q.
#[allow(clippy::too_many_arguments)]
fn mark_edge(
    mask: &mut [bool],
    w: usize,
    h: usize,
    view: &crate::common::view::ViewSetup,
    model: &glam::DMat4,
    bvh: &MeshBvh,
    eye_object: DVec3,
    p: DVec3,
    q: DVec3,
) {
    let r = view.rect;
    let project = |o: DVec3| {
        let c = view.view_proj * DVec4::from((model.transform_point3(o), 1.0));
        (c.w > 0.0).then(|| {
            let (nx, ny) = (c.x / c.w, c.y / c.w);
            (
                r.offset.x as f64 + (nx * 0.5 + 0.5) * r.extent.width as f64,
                r.offset.y as f64 + (ny * 0.5 + 0.5) * r.extent.height as f64,
            )
        })
    };
    let (Some(a), Some(b)) = (project(p), project(q)) else { return };
    let steps = (((b.0 - a.0).hypot(b.1 - a.1)) * 2.0).ceil().clamp(1.0, 1e5) as usize;
    for i in 0..=steps {
        let s = (i as f64 + 0.5) / (steps as f64 + 1.0);
        let point = p.lerp(q, s);
        let (x, y) = (a.0 + (b.0 - a.0) * s, a.1 + (b.1 - a.1) * s);
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            continue;
        }
        // Visible: nothing of the mesh nearer along the ray from the eye (1e-4 slack for the
        // faces meeting at the edge itself).
        let to = point - eye_object;
        let dist = to.length();
        let first = bvh.intersect(eye_object, to / dist, 1e-9).map_or(f64::INFINITY, |hit| hit.t);
        if first >= dist * (1.0 - 1e-4) {
            mask[y as usize * w + x as usize] = true;
        }
    }
}
