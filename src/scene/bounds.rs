//! World bounding spheres of the scene's shapes and of each subtree, kept with the scene and
//! recomputed only when a transform changed (`Scene::update_world`): frustum culling then
//! costs a test per node it reaches, not a sphere per node every frame.

use super::graph::{Scene, Shape};
use glam::{DMat4, DVec3};

/// A sphere: centre and radius.
pub type Sphere = (DVec3, f64);

#[derive(Clone, Debug, Default)]
pub struct Bounds {
    /// Per node: its shape's world sphere (`None`: no shape).
    pub own: Vec<Option<Sphere>>,
    /// Per node: the sphere around every shape of its subtree.
    pub subtree: Vec<Option<Sphere>>,
    /// Per node: `subtree` is `own` (no descendant adds a shape: a leaf, in most scenes), so
    /// culling reads one sphere, not two (at 100,000 nodes the build is bound by memory
    /// traffic, of which `own` was 40 bytes a node).
    pub own_is_subtree: Vec<bool>,
    /// Per node: one past the last index of its subtree where the subtree is the run of
    /// indices after it (nodes in depth-first order), else the next index: a culled subtree
    /// is passed over in one step, its nodes not even read.
    pub subtree_end: Vec<usize>,
    /// Per node: the shapes in that run (counted as culled when it is passed over).
    pub subtree_shapes: Vec<u32>,
    /// A transform or node changed since they were computed.
    pub(super) stale: bool,
}

impl Bounds {
    /// Whether they describe `scene` as its world transforms stand.
    pub fn current(&self, scene: &Scene) -> bool {
        !self.stale && self.own.len() == scene.nodes.len()
    }

    /// Computes both for `scene` (world transforms up to date).
    pub fn of(scene: &Scene) -> Self {
        let own: Vec<Option<Sphere>> =
            scene.nodes.iter().map(|n| n.shape.as_ref().and_then(|s| shape_sphere(s, &n.world(), scene))).collect();
        // Bottom-up: a parent always comes before its children.
        let n = scene.nodes.len();
        let mut subtree = own.clone();
        let (mut end, mut size): (Vec<usize>, Vec<usize>) = ((1..=n).collect(), vec![1; n]);
        let mut shapes: Vec<u32> = own.iter().map(|s| s.is_some() as u32).collect();
        for i in (0..n).rev() {
            if let Some(p) = scene.nodes[i].parent {
                if let Some(s) = subtree[i] {
                    subtree[p] = Some(subtree[p].map_or(s, |q| union(q, s)));
                }
                end[p] = end[p].max(end[i]);
                size[p] += size[i];
                shapes[p] += shapes[i];
            }
        }
        // Contiguous only where the run after i holds exactly its descendants.
        for i in 0..n {
            if end[i] - i != size[i] {
                (end[i], shapes[i]) = (i + 1, own[i].is_some() as u32);
            }
        }
        let own_is_subtree = own.iter().zip(&subtree).map(|(o, s)| o == s).collect();
        Self { own, subtree, own_is_subtree, subtree_end: end, subtree_shapes: shapes, stale: false }
    }
}

/// The largest length of `m`'s three axes: how much it can stretch a length.
pub fn largest_scale(m: &DMat4) -> f64 {
    m.x_axis.truncate().length().max(m.y_axis.truncate().length()).max(m.z_axis.truncate().length())
}

/// The world bounding sphere of a shape drawn with `world` (None: nothing to draw).
pub fn shape_sphere(shape: &Shape, world: &DMat4, scene: &Scene) -> Option<Sphere> {
    let scale = largest_scale(world);
    let (center, radius) = match *shape {
        Shape::Sphere { radius, .. } => (DVec3::ZERO, radius),
        Shape::Plane { size } => (DVec3::ZERO, size * std::f64::consts::FRAC_1_SQRT_2),
        Shape::Cube { size } => (DVec3::ZERO, size * 0.75f64.sqrt()),
        Shape::Mesh(i) => {
            let (c, r) = scene.meshes.get(i)?.bounding_sphere();
            (c.as_dvec3(), r as f64)
        }
    };
    Some((world.transform_point3(center), radius * scale))
}

/// The smallest sphere around two spheres.
pub fn union(a: Sphere, b: Sphere) -> Sphere {
    let d = b.0.distance(a.0);
    if d + b.1 <= a.1 {
        return a;
    }
    if d + a.1 <= b.1 {
        return b;
    }
    let radius = (d + a.1 + b.1) * 0.5;
    let center = a.0 + (b.0 - a.0) * ((radius - a.1) / d.max(f64::MIN_POSITIVE));
    (center, radius)
}
