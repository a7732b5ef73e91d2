//! The node the user clicked: a pixel the next frame finds the node of (the GPU's pick pass,
//! `render/pick.rs`), and the answer, which the panel shows and edits.

use crate::scene::graph::{NodeId, Scene, Shape};

#[derive(Default)]
pub struct Selection {
    /// A clicked pixel the next frame picks.
    pub pending: Option<(u32, u32)>,
    pub node: Option<NodeId>,
}

impl Selection {
    /// A click at window position (`x`, `y`) in a window of `size` pixels whose panel covers
    /// `panel_px` at the left (0: hidden).
    pub fn click(&mut self, (x, y): (f64, f64), size: (u32, u32), panel_px: u32) {
        // The panel's strip at the left is the panel's: a click there (on a heading the panel
        // did not report as taken) selects nothing and keeps the selection.
        let inside = x >= panel_px as f64 && y >= 0.0 && x < size.0 as f64 && y < size.1 as f64;
        if inside {
            self.pending = Some((x as u32, y as u32));
        }
    }

    /// Takes the pick's answer: selects that node (or nothing), says so on stdout and returns
    /// the selected node's material, which the panel then edits.
    pub fn picked(&mut self, scene: &Scene, node: Option<NodeId>) -> Option<usize> {
        self.node = node.filter(|&n| n < scene.nodes.len());
        println!("{}", describe(scene, self.node));
        self.node.map(|n| scene.nodes[n].material)
    }
}

/// One line about a selection, e.g. `selected node "ball" (sphere, material "oak")`.
pub fn describe(scene: &Scene, node: Option<NodeId>) -> String {
    let Some(n) = node.and_then(|n| scene.nodes.get(n)) else {
        return "selected nothing (background)".to_string();
    };
    let shape = match &n.shape {
        Some(Shape::Sphere { .. }) => "sphere",
        Some(Shape::Plane { .. }) => "plane",
        Some(Shape::Cube { .. }) => "cube",
        Some(Shape::Mesh(_)) => "mesh",
        None => "group",
    };
    let material = scene.materials.get(n.material).map_or("?", |m| m.name.as_str());
    format!("selected node {:?} ({shape}, material {material:?})", crate::files::cut(&n.name))
}
