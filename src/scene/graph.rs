//! The scene graph: nodes with a parent and children, local transforms, world transforms
//! propagated top-down and recomputed only below nodes marked dirty.

use super::camera::Camera;
use super::light::Light;
use super::material::Material;
use super::mesh::MeshData;
use glam::{DMat3, DMat4, DQuat, DVec3};

pub type NodeId = usize;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translation: DVec3,
    pub rotation: DQuat,
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self { translation: DVec3::ZERO, rotation: DQuat::IDENTITY, scale: DVec3::ONE }
    }
}

impl Transform {
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    pub fn at(translation: DVec3) -> Self {
        Self { translation, ..Self::default() }
    }
}

/// How finely a generated sphere is tessellated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tessellation {
    /// Chosen each frame from the projected radius so the silhouette error stays <= 0.5 px
    /// (`lod::sphere_tessellation`).
    Auto,
    Fixed {
        slices: u32,
        stacks: u32,
    },
}

/// What a node draws. Spheres and planes are analytic: the reference ray-caster renders them exactly.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Sphere {
        radius: f64,
        tessellation: Tessellation,
    },
    /// A square of side `size` in the node's xz plane, normal +y.
    Plane {
        size: f64,
    },
    Cube {
        size: f64,
    },
    /// A mesh in `Scene::meshes` (loaded from OBJ).
    Mesh(usize),
}

/// Laid out by hand (`repr(C)`, a cache line's alignment): what the frame's build reads of
/// every node — its world transform, shape, material, parent and visibility — fills the first
/// three cache lines, the rest (what edits and files need) the last two. At 100,000 nodes the
/// build streams the nodes from memory, and lines it skips are lines it does not wait for.
#[derive(Clone, Debug)]
#[repr(C, align(64))]
pub struct Node {
    world: DMat4,
    pub shape: Option<Shape>,
    pub material: usize,
    pub parent: Option<NodeId>,
    pub visible: bool,
    dirty: bool,
    local: Transform,
    pub children: Vec<NodeId>,
    pub name: String,
}

// What the frame's build reads lies in the first three cache lines (it prefetches those).
const _: () = assert!(std::mem::offset_of!(Node, dirty) < 192 && std::mem::align_of::<Node>() == 64);

impl Node {
    pub fn local(&self) -> &Transform {
        &self.local
    }

    /// The world transform as of the last [`Scene::update_world`].
    pub fn world(&self) -> DMat4 {
        self.world
    }
}

#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub nodes: Vec<Node>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub camera: Camera,
    /// Further named viewpoints (a glTF's cameras), which the panel offers.
    pub cameras: Vec<(String, Camera)>,
    pub meshes: Vec<MeshData>,
    /// Image textures of the materials (MTL `map_Kd`), which `Material::texture` indexes.
    pub textures: Vec<std::sync::Arc<super::texture::TextureData>>,
    /// Particle emitters (attached to nodes) and the simulation they run under.
    pub emitters: Vec<super::emitter::Emitter>,
    pub simulation: super::emitter::Simulation,
    /// The shapes' and subtrees' world bounding spheres, as of the last `update_world`.
    pub bounds: super::bounds::Bounds,
    /// The environment a scene file asks for (`"environment"`); `None`: the command's.
    pub environment: Option<EnvironmentKey>,
}

/// A scene file's `"environment"`: illum's neutral studio, none, or a Radiance `.hdr` (its
/// path resolved against the file's folder; `common::environment` reads it).
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentKey {
    Neutral,
    Off,
    File(std::path::PathBuf),
}

impl Scene {
    /// Adds a node under `parent` (or as a root) and returns its id.
    pub fn add(
        &mut self,
        parent: Option<NodeId>,
        name: &str,
        local: Transform,
        shape: Option<Shape>,
        material: usize,
    ) -> NodeId {
        let id = self.nodes.len();
        self.nodes.push(Node {
            name: name.into(),
            parent,
            children: Vec::new(),
            local,
            world: DMat4::IDENTITY,
            dirty: true,
            shape,
            material,
            visible: true,
        });
        if let Some(p) = parent {
            self.nodes[p].children.push(id);
        }
        self.bounds.stale = true;
        id
    }

    /// Changes a node's local transform; its subtree's world transforms follow at the next update.
    pub fn set_local(&mut self, id: NodeId, local: Transform) {
        self.nodes[id].local = local;
        self.nodes[id].dirty = true;
        self.bounds.stale = true;
    }

    /// Recomputes world transforms top-down, only for dirty nodes and their descendants, and
    /// then the bounding spheres. Returns how many nodes were recomputed (none, at once, when
    /// nothing changed since the last call).
    pub fn update_world(&mut self) -> usize {
        if self.bounds.current(self) {
            return 0;
        }
        let mut recomputed = 0;
        let mut stack: Vec<(NodeId, bool)> =
            self.nodes.iter().enumerate().filter(|(_, n)| n.parent.is_none()).map(|(i, _)| (i, false)).collect();
        while let Some((id, parent_dirty)) = stack.pop() {
            let dirty = parent_dirty || self.nodes[id].dirty;
            if dirty {
                let parent_world = self.nodes[id].parent.map_or(DMat4::IDENTITY, |p| self.nodes[p].world);
                self.nodes[id].world = parent_world * self.nodes[id].local.matrix();
                self.nodes[id].dirty = false;
                recomputed += 1;
            }
            for &child in &self.nodes[id].children {
                stack.push((child, dirty));
            }
        }
        self.bounds = super::bounds::Bounds::of(self);
        recomputed
    }

    /// The material of a node, or the default material for a bad index.
    pub fn material(&self, node: &Node) -> Material {
        self.materials.get(node.material).cloned().unwrap_or_default()
    }
}

/// The cofactor (adjugate transpose) of the upper 3×3: transforms normals like the inverse
/// transpose up to a positive factor times det's sign, and stays finite for singular matrices.
pub fn cofactor(m: &DMat4) -> DMat3 {
    let a = DMat3::from_mat4(*m);
    DMat3::from_cols(a.y_axis.cross(a.z_axis), a.z_axis.cross(a.x_axis), a.x_axis.cross(a.y_axis))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_a_parent_moves_its_subtree_and_only_dirty_nodes_recompute() {
        let mut s = Scene::default();
        let root = s.add(None, "root", Transform::at(DVec3::X), None, 0);
        let child = s.add(Some(root), "child", Transform::at(DVec3::Y), None, 0);
        let grandchild = s.add(Some(child), "grandchild", Transform::at(DVec3::Z), None, 0);
        let other = s.add(None, "other", Transform::default(), None, 0);
        assert_eq!(s.update_world(), 4);
        assert_eq!(s.update_world(), 0);
        assert_eq!(s.nodes[grandchild].world().w_axis.truncate(), DVec3::new(1.0, 1.0, 1.0));
        s.set_local(root, Transform::at(DVec3::new(5.0, 0.0, 0.0)));
        assert_eq!(s.update_world(), 3);
        assert_eq!(s.nodes[grandchild].world().w_axis.truncate(), DVec3::new(5.0, 1.0, 1.0));
        assert_eq!(s.nodes[other].world(), DMat4::IDENTITY);
    }

    #[test]
    fn cofactor_is_finite_for_zero_scale_and_matches_inverse_transpose() {
        let t =
            Transform { scale: DVec3::new(2.0, 3.0, 0.5), rotation: DQuat::from_rotation_y(0.7), ..Default::default() };
        let m = t.matrix();
        let c = cofactor(&m);
        let it = DMat3::from_mat4(m).inverse().transpose() * DMat3::from_mat4(m).determinant();
        assert!((c.x_axis - it.x_axis).length() < 1e-12 && (c.z_axis - it.z_axis).length() < 1e-12);
        let zero = Transform { scale: DVec3::ZERO, ..Default::default() }.matrix();
        assert!(cofactor(&zero).is_finite());
    }
}
