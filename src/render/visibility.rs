//! Frustum culling: a node is drawn only when its shape's world bounding sphere meets some
//! view's frustum, and a whole subtree is skipped when the sphere around all of its shapes
//! meets none. The planes come from the exact f64 view-projection of each view (a tile's
//! cropped one too), so culling never removes a pixel the frame would show.
//!
//! Plane masking (Assarsson & Möller 2000, "Optimized View Frustum Culling Algorithms for
//! Bounding Boxes", §3): a subtree's sphere wholly inside a plane puts every sphere in it
//! inside that plane too, so a node is tested only against the planes its parent's subtree
//! sphere straddles — in a grid seen whole, most nodes against none or two of six.

use super::frame_data::ViewSetup;
use crate::scene::bounds::Bounds;
use crate::scene::graph::Scene;
use glam::{DMat4, DVec3, DVec4};

/// The six planes of a view frustum (Vulkan clip space: -w ≤ x, y ≤ w, 0 ≤ z ≤ w), each with
/// a unit normal pointing inwards.
pub struct Frustum {
    planes: [DVec4; 6],
}

impl Frustum {
    /// Gribb & Hartmann's extraction from the rows of the view-projection matrix.
    pub fn from_view_proj(m: &DMat4) -> Self {
        let row = |i: usize| DVec4::new(m.x_axis[i], m.y_axis[i], m.z_axis[i], m.w_axis[i]);
        let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
        let planes = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2].map(|p| {
            let n = p.truncate().length();
            if n > 0.0 && n.is_finite() {
                p / n
            } else {
                DVec4::new(0.0, 0.0, 0.0, 1.0) // a degenerate plane culls nothing
            }
        });
        Self { planes }
    }

    /// The sphere against the planes in `mask` (bit i: plane i): `None` when it lies wholly
    /// outside one of them, else the planes of `mask` it straddles (those its contents must
    /// still be tested against). A NaN never culls and keeps its planes.
    pub fn classify(&self, center: DVec3, radius: f64, mask: u8) -> Option<u8> {
        let mut straddled = 0;
        for (i, p) in self.planes.iter().enumerate() {
            if mask & (1 << i) == 0 {
                continue;
            }
            let d = p.truncate().dot(center) + p.w;
            if d < -radius {
                return None;
            }
            if d < radius || d.is_nan() {
                straddled |= 1 << i;
            }
        }
        Some(straddled)
    }
}

/// Every plane of a [`Frustum`].
pub const ALL_PLANES: u8 = 0b11_1111;
/// A [`Culler`] mask: the subtree is outside this view.
const OUTSIDE: u8 = 0x80;

/// Per node: whether its shape is seen by some view (`scene.update_world()` must have run).
/// Nodes are visited in index order, where a parent always comes before its children.
pub fn visible_nodes(scene: &Scene, views: &[ViewSetup]) -> Vec<bool> {
    let mut culler = Culler::new(scene, views, &[]);
    scene.nodes.iter().enumerate().map(|(i, node)| culler.visit(i, node.parent)).collect()
}

/// [`visible_nodes`] one node at a time, for a caller that walks the nodes in index order
/// anyway (the frame's build: one pass over the nodes, not two).
pub struct Culler<'a> {
    frustums: Vec<Frustum>,
    /// The spheres `update_world` keeps, or computed here if it has not run since a change.
    kept: &'a Bounds,
    fresh: Option<Bounds>,
    subtree_seen: Vec<bool>,
    /// Per node and view (node-major): the planes its subtree sphere straddles, or `OUTSIDE`.
    masks: Vec<u8>,
}

impl<'a> Culler<'a> {
    /// Culls against `views` and the further view-projections `also` (shadow maps').
    pub fn new(scene: &'a Scene, views: &[ViewSetup], also: &[DMat4]) -> Self {
        let frustums: Vec<Frustum> =
            views.iter().map(|v| &v.view_proj).chain(also).map(Frustum::from_view_proj).collect();
        let count = frustums.len();
        let fresh = (!scene.bounds.current(scene)).then(|| Bounds::of(scene));
        let n = scene.nodes.len();
        Self { frustums, kept: &scene.bounds, fresh, subtree_seen: vec![false; n], masks: vec![OUTSIDE; n * count] }
    }

    /// Where the walk goes on after node `i` was visited: past its subtree (with the number
    /// of shapes passed over) when no view sees it and its nodes are the run after it.
    pub fn next(&self, i: usize) -> (usize, u32) {
        let bounds = self.fresh.as_ref().unwrap_or(self.kept);
        match self.subtree_seen[i] {
            true => (i + 1, 0),
            false => (bounds.subtree_end[i], bounds.subtree_shapes[i] - bounds.own[i].is_some() as u32),
        }
    }

    /// Whether node `i` (whose parent is `parent`) is seen; call for every node, in order,
    /// or go on where [`next`](Self::next) says.
    /// Top-down: a subtree no view sees is skipped whole.
    pub fn visit(&mut self, i: usize, parent: Option<usize>) -> bool {
        let bounds = self.fresh.as_ref().unwrap_or(self.kept);
        let subtree = bounds.subtree[i];
        let own_is_subtree = bounds.own_is_subtree[i];
        let own = if own_is_subtree { subtree } else { bounds.own[i] };
        let parent_seen = parent.is_none_or(|p| self.subtree_seen[p]);
        let views = self.frustums.len();
        let mut subtree_seen = false;
        let mut own_seen = false;
        if let (true, Some(sphere)) = (parent_seen, subtree) {
            for (v, frustum) in self.frustums.iter().enumerate() {
                let inherited = parent.map_or(ALL_PLANES, |p| self.masks[p * views + v]);
                let mask = match inherited {
                    OUTSIDE => OUTSIDE,
                    planes => frustum.classify(sphere.0, sphere.1, planes).unwrap_or(OUTSIDE),
                };
                self.masks[i * views + v] = mask;
                if mask == OUTSIDE {
                    continue;
                }
                subtree_seen = true;
                // A leaf's subtree is its own shape: tested once. Otherwise the shape lies in
                // the subtree's sphere: only the planes that sphere straddles are left.
                own_seen |= own.is_some_and(|s| own_is_subtree || frustum.classify(s.0, s.1, mask).is_some());
            }
        }
        self.subtree_seen[i] = subtree_seen;
        own_seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::settings::RenderSettings;
    use crate::render::frame_data::view_setups;
    use crate::scene::camera::Camera;
    use crate::scene::graph::{Shape, Tessellation, Transform};
    use ash::vk;

    const BALL: Shape = Shape::Sphere { radius: 0.5, tessellation: Tessellation::Fixed { slices: 8, stacks: 4 } };

    fn scene() -> Scene {
        let camera = Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            fov_y_deg: 60.0,
            near: 0.1,
            far: 100.0,
            ..Camera::default()
        };
        Scene { camera, ..Scene::default() }
    }

    fn visible(s: &mut Scene) -> Vec<bool> {
        s.update_world();
        let views = view_setups(s, &RenderSettings::default(), vk::Extent2D { width: 160, height: 90 });
        visible_nodes(s, &views)
    }

    #[test]
    fn spheres_outside_the_frustum_are_culled_and_straddling_ones_kept() {
        let mut s = scene();
        s.add(None, "ahead", Transform::at(DVec3::new(0.0, 0.0, -5.0)), Some(BALL), 0);
        s.add(None, "behind", Transform::at(DVec3::new(0.0, 0.0, 5.0)), Some(BALL), 0);
        s.add(None, "far left", Transform::at(DVec3::new(-50.0, 0.0, -5.0)), Some(BALL), 0);
        // The 16:9 view's left edge at z = -5 is at x = -5·tan(30°)·16/9 ≈ -5.13.
        s.add(None, "on the edge", Transform::at(DVec3::new(-5.4, 0.0, -5.0)), Some(BALL), 0);
        s.add(None, "beyond far", Transform::at(DVec3::new(0.0, 0.0, -101.0)), Some(BALL), 0);
        assert_eq!(visible(&mut s), [true, false, false, true, false]);
    }

    #[test]
    fn a_subtree_behind_the_camera_is_skipped_and_a_seen_child_keeps_its_parent_open() {
        let mut s = scene();
        let hidden = s.add(None, "group behind", Transform::at(DVec3::new(0.0, 0.0, 10.0)), None, 0);
        s.add(Some(hidden), "a", Transform::at(DVec3::X), Some(BALL), 0);
        s.add(Some(hidden), "b", Transform::at(DVec3::NEG_X), Some(BALL), 0);
        // A shape-less parent behind the camera whose child reaches in front of it.
        let open = s.add(None, "group reaching", Transform::at(DVec3::new(0.0, 0.0, 10.0)), None, 0);
        s.add(Some(open), "in front", Transform::at(DVec3::new(0.0, 0.0, -15.0)), Some(BALL), 0);
        assert_eq!(visible(&mut s), [false, false, false, false, true]);
    }

    /// The frame's build passes over a culled subtree in one step where its nodes are the run
    /// after it, and visits them one by one where they are not; either way it draws what
    /// `visible_nodes` sees and counts the rest as culled.
    #[test]
    fn the_build_skips_culled_subtrees_and_draws_what_is_seen() {
        let mut s = scene();
        let hidden = s.add(None, "group behind", Transform::at(DVec3::new(0.0, 0.0, 10.0)), None, 0);
        for x in [-1.0, 0.0, 1.0] {
            s.add(Some(hidden), "in the run", Transform::at(DVec3::new(x, 0.0, 0.0)), Some(BALL), 0);
        }
        let late = s.add(None, "group behind, children later", Transform::at(DVec3::new(0.0, 0.0, 12.0)), None, 0);
        s.add(None, "ahead", Transform::at(DVec3::new(0.0, 0.0, -5.0)), Some(BALL), 0);
        s.add(Some(late), "after another root", Transform::at(DVec3::X), Some(BALL), 0);
        s.add(Some(hidden), "reaching in front", Transform::at(DVec3::new(0.0, 0.0, -15.0)), Some(BALL), 0);
        let seen = visible(&mut s);
        let b = &s.bounds;
        assert_eq!(b.subtree_end[late], late + 1, "its child is not in the run after it");
        assert_eq!(b.subtree_end[hidden], hidden + 1, "its last child comes after other nodes");
        let settings = RenderSettings::default();
        let data = crate::render::frame_data::build(&s, &settings, vk::Extent2D { width: 160, height: 90 });
        let drawn: Vec<usize> = data.draws.iter().map(|d| d.node_id).collect();
        let expected: Vec<usize> = (0..seen.len()).filter(|&i| seen[i]).collect();
        assert_eq!(drawn, expected);
        assert_eq!(data.culled, 4);

        // Depth-first: the hidden group's subtree is one run, passed over whole.
        let mut t = scene();
        let group = t.add(None, "group behind", Transform::at(DVec3::new(0.0, 0.0, 10.0)), None, 0);
        for x in [-1.0, 0.0, 1.0] {
            t.add(Some(group), "in the run", Transform::at(DVec3::new(x, 0.0, 0.0)), Some(BALL), 0);
        }
        t.add(None, "ahead", Transform::at(DVec3::new(0.0, 0.0, -5.0)), Some(BALL), 0);
        let seen = visible(&mut t);
        assert_eq!((t.bounds.subtree_end[group], t.bounds.subtree_shapes[group]), (4, 3));
        let data = crate::render::frame_data::build(&t, &settings, vk::Extent2D { width: 160, height: 90 });
        assert_eq!(data.draws.iter().map(|d| d.node_id).collect::<Vec<_>>(), [4]);
        assert_eq!((seen, data.culled), (vec![false, false, false, false, true], 3));
    }

    /// Plane masking changes no answer: over nested groups straddling every plane, in one view
    /// and in two side by side, each shape is seen exactly when its own sphere meets a view's
    /// frustum, tested against all six planes.
    #[test]
    fn plane_masking_sees_what_testing_every_plane_sees() {
        let mut s = scene();
        let mut seed = 12345u64;
        let mut random = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for g in 0..40 {
            let at = DVec3::new(random() * 40.0 - 20.0, random() * 24.0 - 12.0, -random() * 110.0 + 5.0);
            let group = s.add(None, "group", Transform::at(at), None, 0);
            let inner = s.add(Some(group), "inner", Transform::at(DVec3::new(0.0, 1.0, -1.0)), Some(BALL), 0);
            for k in 0..12 {
                let parent = if k % 3 == 0 { inner } else { group };
                let offset = DVec3::new(random() * 12.0 - 6.0, random() * 12.0 - 6.0, random() * 12.0 - 6.0);
                s.add(Some(parent), "child", Transform::at(offset * (1.0 + g as f64 / 10.0)), Some(BALL), 0);
            }
        }
        s.update_world();
        for compare in [false, true] {
            let settings = RenderSettings { compare, ..RenderSettings::default() };
            let views = view_setups(&s, &settings, vk::Extent2D { width: 160, height: 90 });
            let frustums: Vec<Frustum> = views.iter().map(|v| Frustum::from_view_proj(&v.view_proj)).collect();
            let seen = visible_nodes(&s, &views);
            let mut shown = 0;
            for (i, own) in s.bounds.own.iter().enumerate() {
                let every_plane =
                    own.is_some_and(|o| frustums.iter().any(|f| f.classify(o.0, o.1, ALL_PLANES).is_some()));
                assert_eq!(seen[i], every_plane, "node {i}, compare {compare}");
                shown += every_plane as usize;
            }
            assert!(shown > 50 && shown < 480, "the scene straddles the frustum: {shown} of 520 seen");
        }
    }

    #[test]
    fn spheres_union() {
        use crate::scene::bounds::union;
        let (c, r) = union((DVec3::ZERO, 1.0), (DVec3::new(4.0, 0.0, 0.0), 1.0));
        assert!((c - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12 && (r - 3.0).abs() < 1e-12);
        assert_eq!(union((DVec3::ZERO, 5.0), (DVec3::X, 1.0)), (DVec3::ZERO, 5.0));
    }
}
