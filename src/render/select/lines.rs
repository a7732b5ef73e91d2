//! Object-space contour lines' segments (the default `ContourDetector::Geometry`): each frame
//! [`select`] keeps what the frame already knows of every drawn shape's feature lines — a
//! cube's silhouette edges from the eye; a mesh's silhouette on its smooth surface (where the
//! shading normals' n·(p − eye), interpolated over each triangle, changes sign: Hertzmann &
//! Zorin, "Illustrating Smooth Surfaces", SIGGRAPH 2000), and on its creases the edges between a
//! face turned towards the eye and one turned away; creases sharper than the contour crease
//! angle whose faces are seen; boundaries; a sphere's exact silhouette circle, as a polygon
//! whose chords stay within a twentieth of a pixel of it; a plane's four edges.
//! `passes::lines` draws them. Particles get none: at their size an outline is a ring per
//! particle, not a line.

use super::{EdgeDraw, EdgeList};
use crate::common::settings::RenderSettings;
use crate::render::draws::{Draw as NodeDraw, MeshKey};
use crate::render::edge_stream::GpuEdge;
use crate::scene::bounds::largest_scale;
use crate::scene::camera::Camera;
use crate::scene::edges::EdgeRecord;
use crate::scene::graph::{Scene, Shape};
use crate::scene::lod::bounds_radius_px;
use crate::scene::mesh::MeshData;
use crate::shader_interface::{EDGE_BOUNDARY, EDGE_CREASE, EDGE_SMOOTH};
use glam::{DMat4, DVec3, Vec3};
use std::sync::OnceLock;

/// Shapes whose bounding sphere projects smaller than this (pixels of radius) get no lines.
const MIN_RADIUS_PX: f64 = 0.5;
/// How far a sphere's silhouette polygon may lie inside its circle (pixels).
const SPHERE_SAGITTA_PX: f64 = 0.05;

/// Appends the line segments of `draws` (sorted, as the frame draws them) seen from `camera`
/// to `list`: its records, and one run per node in `list.lines`. `height_px`: the height the
/// frame's pixels are measured in.
pub fn select(
    scene: &Scene,
    draws: &[NodeDraw],
    camera: &Camera,
    settings: &RenderSettings,
    height_px: f64,
    list: &mut EdgeList,
) {
    let cos_crease = settings.contour.crease_angle_deg.to_radians().cos() as f32;
    for (index, draw) in draws.iter().enumerate() {
        if draw.range.is_some_and(|(first, _)| first != 0) {
            continue;
        }
        let Some(node) = scene.nodes.get(draw.node_id) else { continue };
        // The node block's object space: the shape's unit mesh scaled by the node.
        let (scale, radius) = match node.shape {
            Some(Shape::Sphere { radius, .. }) => (radius, 1.0),
            Some(Shape::Plane { size }) => (size, 0.5f64.sqrt()),
            Some(Shape::Cube { size }) => (size, 0.75f64.sqrt()),
            Some(Shape::Mesh(i)) => match scene.meshes.get(i) {
                Some(mesh) => (1.0, mesh.bounding_sphere().1 as f64),
                None => continue,
            },
            None => continue,
        };
        let model = node.world() * DMat4::from_scale(DVec3::splat(scale));
        if model.determinant().abs() <= 1e-300 {
            continue;
        }
        let centre = match node.shape {
            Some(Shape::Mesh(i)) => scene.meshes[i].bounding_sphere().0.as_dvec3(),
            _ => DVec3::ZERO,
        };
        let rho = bounds_radius_px(&model, centre, radius, camera, height_px);
        // (NaN from a degenerate matrix fails too.)
        if rho.is_nan() || rho < MIN_RADIUS_PX {
            continue;
        }
        let eye = model.inverse().transform_point3(camera.eye);
        let first = list.records.len();
        match (draw.mesh, &node.shape) {
            (MeshKey::Sphere { .. }, _) => sphere_silhouette(eye, rho, &mut list.records),
            (MeshKey::Plane, _) => keep(plane_edges(), eye.as_vec3(), cos_crease, false, &mut list.records),
            (MeshKey::Cube, _) => keep(cube_edges(), eye.as_vec3(), cos_crease, false, &mut list.records),
            (MeshKey::Loaded(_), Some(Shape::Mesh(i))) => {
                let mesh = &scene.meshes[*i];
                let noise = mesh.smooth_surface().median_dihedral_deg as f64 * CREASE_OVER_NOISE;
                let cos_crease = settings.contour.crease_angle_deg.max(noise).min(180.0).to_radians().cos() as f32;
                keep(mesh.feature_edges(), eye.as_vec3(), cos_crease, true, &mut list.records);
                smooth_silhouettes(mesh, eye.as_vec3(), &mut list.records);
                // Pixels per object unit at the mesh's distance.
                let distance = (model.transform_point3(centre) - camera.eye).length().max(1e-30);
                let px_per_unit = height_px / (2.0 * (camera.fov_y_deg.to_radians() / 2.0).tan()) / distance;
                drop_short_lines(&mut list.records, first, px_per_unit * largest_scale(&model));
            }
            _ => {}
        }
        let count = list.records.len() - first;
        if count > 0 {
            list.lines.push(EdgeDraw { draw: index as u32, first: first as u32, count: count as u32 });
        }
    }
}

/// The edges of `edges` that are lines from `eye` (object space): silhouettes (one face towards
/// the eye, one away; with `smooth_elsewhere`, only where the shading breaks across the edge:
/// [`smooth_silhouettes`] draws the rest), boundaries, and creases sharper than `cos_crease`
/// whose faces both face the eye.
fn keep(edges: &[EdgeRecord], eye: Vec3, cos_crease: f32, smooth_elsewhere: bool, out: &mut Vec<GpuEdge>) {
    for e in edges {
        let a = Vec3::from_slice(&e.a[..3]);
        let (n0, n1) = (Vec3::from_slice(&e.n0[..3]), Vec3::from_slice(&e.n1[..3]));
        let (f0, f1) = (n0.dot(eye - a) > 0.0, n1.dot(eye - a) > 0.0);
        let kind = match e.kind() {
            EDGE_BOUNDARY => Some(EDGE_BOUNDARY),
            EDGE_SMOOTH if smooth_elsewhere => None,
            _ if f0 != f1 => Some(EDGE_BOUNDARY),
            _ if f0 && n0.dot(n1) < cos_crease => Some(EDGE_CREASE),
            _ => None,
        };
        if let Some(kind) = kind {
            let mut a = e.a;
            a[3] = kind as f32;
            out.push(GpuEdge { a, b: e.b });
        }
    }
}

/// The silhouette of the smooth surface `mesh`'s shading normals describe (welded:
/// `scene::edges::smooth_surface`), from `eye` (object space): per triangle, where
/// g = n·(p − eye), linear between its corners, crosses zero — a segment between the crossings
/// on its two edges whose corners' signs differ. Triangles that share an edge share its
/// crossing, computed from the same corner, so the segments join into curves (a corner with g
/// exactly 0 counts as in front, on both sides).
fn smooth_silhouettes(mesh: &MeshData, eye: Vec3, out: &mut Vec<GpuEdge>) {
    let surface = mesh.smooth_surface();
    let g: Vec<f32> = surface.positions.iter().zip(&surface.normals).map(|(p, n)| n.dot(*p - eye)).collect();
    for t in &surface.triangles {
        let corners = [t[0] as usize, t[1] as usize, t[2] as usize];
        let front = corners.map(|i| g[i] >= 0.0);
        if front[0] == front[1] && front[1] == front[2] {
            continue;
        }
        let mut ends = [Vec3::ZERO; 2];
        let mut found = 0;
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            if front[a] != front[b] && found < 2 {
                // From the lower index: the triangle across the edge computes the same point.
                let (i, j) = (corners[a].min(corners[b]), corners[a].max(corners[b]));
                let s = g[i] / (g[i] - g[j]);
                ends[found] = surface.positions[i].lerp(surface.positions[j], s);
                found += 1;
            }
        }
        let [a, b] = ends;
        out.push(GpuEdge { a: [a.x, a.y, a.z, EDGE_BOUNDARY as f32], b: [b.x, b.y, b.z, 0.0] });
    }
}

/// A mesh's creases are at least this many times its median dihedral angle (its noise,
/// `scene::edges::SmoothSurface`): on a scan, edges a few times sharper than the median are
/// its roughness, not its shape; a CAD part's median is near 0, so its creases keep the
/// contour crease angle.
const CREASE_OVER_NOISE: f64 = 12.0;

/// Lines shorter than this (pixels, all their joined segments together) are dropped: on a
/// scanned surface they are the dashes and dots of its noise, not its shape.
const MIN_LINE_PX: f64 = 32.0;

/// Drops the segments of `records[first..]` whose line — the segments of their kind joined to
/// them through shared endpoints — is shorter than [`MIN_LINE_PX`] at `px_per_unit` pixels per
/// object unit. Creases join creases only: a scan's noise branches off its silhouettes in short
/// creases, which a long silhouette would otherwise keep.
fn drop_short_lines(records: &mut Vec<GpuEdge>, first: usize, px_per_unit: f64) {
    let segments = &records[first..];
    let kind = |s: &GpuEdge| (s.a[3] == EDGE_CREASE as f32) as u32;
    let key = |p: &[f32; 4], k: u32| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), k];
    let mut ends: std::collections::HashMap<[u32; 4], usize> =
        std::collections::HashMap::with_capacity(segments.len() * 2);
    let mut parent: Vec<usize> = (0..segments.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, s) in segments.iter().enumerate() {
        for p in [&s.a, &s.b] {
            let other = *ends.entry(key(p, kind(s))).or_insert(i);
            let (ra, rb) = (root(&mut parent, i), root(&mut parent, other));
            parent[ra] = rb;
        }
    }
    let mut length = vec![0.0f64; segments.len()];
    for (i, s) in segments.iter().enumerate() {
        let r = root(&mut parent, i);
        length[r] += Vec3::from_slice(&s.a[..3]).distance(Vec3::from_slice(&s.b[..3])) as f64 * px_per_unit;
    }
    let keep: Vec<bool> = (0..segments.len()).map(|i| length[root(&mut parent, i)] >= MIN_LINE_PX).collect();
    let mut k = keep.iter();
    let mut tail = records.split_off(first);
    tail.retain(|_| *k.next().unwrap_or(&true));
    records.extend(tail);
}

/// The unit sphere's silhouette from `eye` (object space; none from inside): the circle where
/// the cone from the eye touches it, as a polygon of enough sides that its chords lie within
/// [`SPHERE_SAGITTA_PX`] of the circle at projected radius `rho` pixels.
fn sphere_silhouette(eye: DVec3, rho: f64, out: &mut Vec<GpuEdge>) {
    let d2 = eye.length_squared();
    if d2 <= 1.0 {
        return;
    }
    let axis = eye / d2.sqrt();
    // The circle: centre axis / d, radius sqrt(1 − 1/d²).
    let (centre, radius) = (axis / d2.sqrt(), (1.0 - 1.0 / d2).sqrt());
    let (u, v) = axis.any_orthonormal_pair();
    let sides = (std::f64::consts::PI / (1.0 - (SPHERE_SAGITTA_PX / rho).min(1.0)).acos()).ceil();
    let sides = sides.clamp(8.0, 1024.0) as usize;
    let point = |k: usize| {
        let angle = std::f64::consts::TAU * k as f64 / sides as f64;
        (centre + radius * (angle.cos() * u + angle.sin() * v)).as_vec3()
    };
    for k in 0..sides {
        let (a, b) = (point(k), point(k + 1));
        out.push(GpuEdge { a: [a.x, a.y, a.z, EDGE_BOUNDARY as f32], b: [b.x, b.y, b.z, 0.0] });
    }
}

/// The unit cube's edges (its generated mesh's).
fn cube_edges() -> &'static [EdgeRecord] {
    static EDGES: OnceLock<Vec<EdgeRecord>> = OnceLock::new();
    EDGES.get_or_init(|| crate::scene::edges::feature_edges(&crate::scene::mesh::cube(1.0)))
}

/// The unit plane's four boundary edges.
fn plane_edges() -> &'static [EdgeRecord] {
    static EDGES: OnceLock<Vec<EdgeRecord>> = OnceLock::new();
    EDGES.get_or_init(|| crate::scene::edges::feature_edges(&crate::scene::mesh::plane(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ends(e: &GpuEdge) -> [Vec3; 2] {
        [Vec3::from_slice(&e.a[..3]), Vec3::from_slice(&e.b[..3])]
    }

    /// The sphere's polygon lies on the tangent cone from the eye, closed, its chords within the
    /// sagitta bound of the circle at the projected radius it was made for.
    #[test]
    fn a_spheres_silhouette_is_its_tangent_circle() {
        let (eye, rho) = (DVec3::new(0.3, 1.2, 4.0), 150.0);
        let mut out = Vec::new();
        sphere_silhouette(eye, rho, &mut out);
        assert!(out.len() >= 8);
        let d2 = eye.length_squared();
        let radius = (1.0 - 1.0 / d2).sqrt();
        for e in &out {
            for p in ends(e) {
                let p = p.as_dvec3();
                assert!((p.length() - 1.0).abs() < 1e-5, "on the sphere: {p}");
                assert!((p - eye).dot(p).abs() < 1e-5, "the ray from the eye grazes it: {p}");
            }
            let [a, b] = ends(e).map(|p| p.as_dvec3());
            let centre = eye / d2;
            let sagitta_px = (radius - ((a + b) * 0.5 - centre).length()) / radius * rho;
            assert!(sagitta_px <= SPHERE_SAGITTA_PX * 1.01, "{sagitta_px} px");
        }
        assert_eq!(out[0].a[..3], out[out.len() - 1].b[..3], "closed");
        let before = out.len();
        sphere_silhouette(DVec3::new(0.0, 0.5, 0.0), rho, &mut out);
        assert_eq!(out.len(), before, "from inside: nothing added");
    }

    /// A tessellated sphere's smooth silhouette lies close to the exact one (the plane
    /// through the tangent circle), joined into one curve that survives the length rule.
    #[test]
    fn a_meshs_smooth_silhouette_is_one_curve_near_the_exact_one() {
        let mesh = crate::scene::mesh::uv_sphere(1.0, 64, 32);
        let eye = Vec3::new(0.5, 0.8, 3.0);
        let mut out = Vec::new();
        smooth_silhouettes(&mesh, eye, &mut out);
        assert!(out.len() > 32, "{} segments", out.len());
        let axis = eye.normalize();
        for e in &out {
            for p in ends(e) {
                let off_plane = p.dot(axis) - 1.0 / eye.length();
                assert!(off_plane.abs() < 0.01, "{p} is {off_plane} off the silhouette's plane");
            }
        }
        let count = out.len();
        drop_short_lines(&mut out, 0, 100.0);
        assert_eq!(out.len(), count, "one connected curve is kept whole");
        // A lone short segment goes; the curve stays.
        out.push(GpuEdge { a: [5.0, 5.0, 5.0, EDGE_BOUNDARY as f32], b: [5.01, 5.0, 5.0, 0.0] });
        drop_short_lines(&mut out, 0, 100.0);
        assert_eq!(out.len(), count);
    }
}
