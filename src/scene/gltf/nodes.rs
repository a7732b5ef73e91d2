//! A glTF scene's node hierarchy (Khronos glTF 2.0 §3.5): local transforms from TRS or a
//! matrix, checked finite; a node that is its own ancestor or has two parents refused; the
//! cameras and KHR_lights_punctual lights its nodes carry.

use super::document::{Asset, Log};
use crate::scene::graph::Transform;
use glam::{DMat4, DQuat, DVec3};

/// One node of the file, as read.
pub struct NodeDesc {
    pub name: String,
    pub local: Transform,
    pub mesh: Option<usize>,
    pub camera: Option<Perspective>,
    pub light: Option<Punctual>,
    pub children: Vec<usize>,
}

/// A perspective camera (§3.10); it looks down its node's −Z with +Y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perspective {
    pub yfov_deg: f64,
    pub znear: f64,
    /// `None`: an infinite projection.
    pub zfar: Option<f64>,
}

/// A KHR_lights_punctual light; it shines down its node's −Z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Punctual {
    pub kind: PunctualKind,
    pub color: [f64; 3],
    /// Lux for directional lights, candela for point and spot lights.
    pub intensity: f64,
    /// Point and spot lights: where their falloff ends (none: infinite).
    pub range: Option<f64>,
    /// Spot lights: the cone's inner and outer half-angles (degrees).
    pub cone_deg: (f64, f64),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PunctualKind {
    Directional,
    Point,
    Spot,
}

/// The nodes of scene `scene` (`None`: the file's default scene, else its first, else every
/// node without a parent) and its roots; orthographic cameras are noted and left out.
pub fn nodes(asset: &Asset, log: &mut Log, scene: Option<usize>) -> Result<(Vec<NodeDesc>, Vec<usize>), String> {
    let doc = &asset.doc;
    let roots: Vec<usize> = match scene {
        Some(s) => {
            let count = doc.scenes().len();
            let scene = doc.scenes().nth(s).ok_or_else(|| format!("scene {s} asked for; the file has {count}"))?;
            scene.nodes().map(|n| n.index()).collect()
        }
        None => match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(scene) => scene.nodes().map(|n| n.index()).collect(),
            None => {
                let mut child = vec![false; doc.nodes().len()];
                doc.nodes().flat_map(|n| n.children()).for_each(|c| child[c.index()] = true);
                (0..child.len()).filter(|&i| !child[i]).collect()
            }
        },
    };
    check_tree(doc, &roots)?;
    let mut orthographic = 0;
    let mut out = Vec::with_capacity(doc.nodes().len());
    for n in doc.nodes() {
        let at = format!("nodes[{}]", n.index());
        let camera = n.camera().and_then(|c| match c.projection() {
            gltf::camera::Projection::Perspective(p) => Some(Perspective {
                yfov_deg: (p.yfov() as f64).to_degrees(),
                znear: p.znear() as f64,
                zfar: p.zfar().map(f64::from),
            }),
            gltf::camera::Projection::Orthographic(_) => {
                orthographic += 1;
                None
            }
        });
        let light = n.light().map(|l| {
            let (kind, cone_deg) = match l.kind() {
                gltf::khr_lights_punctual::Kind::Directional => (PunctualKind::Directional, (0.0, 45.0)),
                gltf::khr_lights_punctual::Kind::Point => (PunctualKind::Point, (0.0, 45.0)),
                gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                    let (inner, outer) =
                        ((inner_cone_angle as f64).to_degrees(), (outer_cone_angle as f64).to_degrees());
                    // The file's angles, kept within 0 <= inner < outer <= 90 as the extension asks.
                    let outer = outer.clamp(1e-3, 90.0);
                    (PunctualKind::Spot, (inner.clamp(0.0, outer - 1e-3), outer))
                }
            };
            let range = l.range().map(f64::from).filter(|r| *r > 0.0 && r.is_finite());
            Punctual { kind, color: l.color().map(f64::from), intensity: l.intensity() as f64, range, cone_deg }
        });
        out.push(NodeDesc {
            name: n.name().map_or_else(|| at.clone(), str::to_string),
            local: transform(&n).map_err(|e| format!("{at}: {e}"))?,
            mesh: n.mesh().map(|m| m.index()),
            camera,
            light,
            children: n.children().map(|c| c.index()).collect(),
        });
    }
    if orthographic > 0 {
        log.notes.push(format!("{orthographic} orthographic cameras left out (illum's camera is perspective)"));
    }
    Ok((out, roots))
}

/// Refuses a hierarchy that is not a forest: a node reached twice from the roots is its own
/// ancestor (a cycle) or has two parents.
fn check_tree(doc: &gltf::Document, roots: &[usize]) -> Result<(), String> {
    let count = doc.nodes().len();
    let mut state = vec![0u8; count]; // 0 unseen, 1 on the path, 2 done
    for &root in roots {
        if state[root] != 0 {
            return Err(format!("nodes[{root}] is listed twice among the scene's roots or under another node"));
        }
        // Depth-first with an explicit stack: (node, next child to visit).
        let mut stack = vec![(root, 0usize)];
        state[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            let children = doc.as_json().nodes[node].children.as_deref().unwrap_or_default();
            match children.get(*next).map(|c| c.value()) {
                Some(child) => {
                    *next += 1;
                    match state[child] {
                        1 => {
                            return Err(format!("nodes[{child}] is its own ancestor (through nodes[{node}].children)"))
                        }
                        2 => return Err(format!("nodes[{child}] has two parents (again in nodes[{node}].children)")),
                        _ => {
                            state[child] = 1;
                            stack.push((child, 0));
                        }
                    }
                }
                None => {
                    state[node] = 2;
                    stack.pop();
                }
            }
        }
    }
    Ok(())
}

/// A node's local transform: its TRS, or its matrix decomposed (a negative determinant gives a
/// negative scale, which flips the winding as glTF asks).
fn transform(n: &gltf::Node) -> Result<Transform, String> {
    let t = match n.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)));
            if !m.is_finite() {
                return Err("matrix has a value that is not finite".into());
            }
            let (scale, rotation, translation) = m.to_scale_rotation_translation();
            Transform { translation, rotation, scale }
        }
        gltf::scene::Transform::Decomposed { translation, rotation, scale } => {
            let q = DQuat::from_array(rotation.map(f64::from));
            if !q.is_finite() || q.length() < 1e-6 {
                return Err(format!("rotation {rotation:?} is not a rotation (a unit quaternion)"));
            }
            Transform {
                translation: DVec3::from_array(translation.map(f64::from)),
                rotation: q.normalize(),
                scale: DVec3::from_array(scale.map(f64::from)),
            }
        }
    };
    let finite = t.translation.is_finite() && t.scale.is_finite() && t.rotation.is_finite();
    let f32_range = t.translation.abs().max_element().max(t.scale.abs().max_element()) < f32::MAX as f64;
    if !(finite && f32_range) {
        return Err("translation or scale is not finite (in f32, as the GPU receives it)".into());
    }
    Ok(t)
}
