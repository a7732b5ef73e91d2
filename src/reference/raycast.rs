//! The exact CPU reference renderer: rays through the same f64 camera
//! matrices as the GPU, intersected with analytic spheres and planes, shaded in f64 with the
//! same formulas, then contours by the same detector on the exact depth and normals.

use super::bvh::MeshBvh;
use super::contour::{detect, GBufferSample};
use super::particle_spheres::{grain_offset, ParticleSpheres};
use super::shading::{blinn_phong, gooch_shadowed};
use super::wood::wood_color;
use crate::common::color::to_srgb8;
use crate::common::settings::{Model, RenderSettings};
use crate::common::view::{view_setups, Extent, ViewSetup};
use crate::image::RgbaImage;
use crate::scene::graph::{cofactor, Scene, Shape};
use crate::scene::material::Material;
use glam::{DMat3, DMat4, DVec3, DVec4};

/// What the reference produced: the image and, per pixel, coverage and contour flags.
pub struct ReferenceImage {
    pub image: RgbaImage,
    /// Index of the node hit (None: background).
    pub node: Vec<Option<usize>>,
    pub contour: Vec<bool>,
    /// Linear colour before contours and sRGB quantization.
    pub linear: Vec<DVec3>,
}

struct Hit {
    t: f64,
    node: usize,
    object_pos: DVec3,
    normal: DVec3,
    /// A mesh triangle's geometric normal (world): the side it shows is decided by it, as
    /// `gl_FrontFacing` decides on the GPU, not by the interpolated normal.
    facing: Option<DVec3>,
    /// A mesh part's own material (an OBJ's MTL group), over the node's.
    material: Option<usize>,
    /// A mesh's interpolated texture coordinates and tangent frame, and vertex colour, where it
    /// has them.
    surface: super::texture::SurfacePoint,
    color: Option<DVec3>,
}

/// Each scene mesh's BVH (`None` where no visible node draws it).
fn mesh_bvhs(scene: &Scene) -> Vec<Option<MeshBvh>> {
    let used: Vec<bool> = (0..scene.meshes.len())
        .map(|i| scene.nodes.iter().any(|n| n.visible && n.shape == Some(Shape::Mesh(i))))
        .collect();
    scene.meshes.iter().zip(used).map(|(m, used)| used.then(|| MeshBvh::new(m))).collect()
}

fn intersect(scene: &Scene, meshes: &[Option<MeshBvh>], origin: DVec3, dir: DVec3) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (i, node) in scene.nodes.iter().enumerate() {
        let Some(shape) = &node.shape else { continue };
        if !node.visible {
            continue;
        }
        let size = match *shape {
            Shape::Sphere { radius, .. } => radius,
            Shape::Plane { size } => size,
            Shape::Mesh(_) => 1.0,
            Shape::Cube { size } => size,
        };
        let model = node.world() * DMat4::from_scale(DVec3::splat(size));
        if model.determinant().abs() < 1e-300 {
            continue;
        }
        let inv = model.inverse();
        let o = inv.transform_point3(origin);
        let d = inv.transform_vector3(dir);
        let (mut facing, mut material, mut color) = (None, None, None);
        let mut surface = super::texture::SurfacePoint::default();
        let hit = match shape {
            Shape::Mesh(m) => meshes.get(*m).and_then(Option::as_ref).and_then(|bvh| {
                let mesh = &scene.meshes[*m];
                let opaque =
                    |tri: usize, bary: (f64, f64)| !super::texture::cut_out(scene, mesh, node.material, tri, bary);
                let h = bvh.intersect_where(o, d, 1e-9, opaque)?;
                facing = Some(h.face_normal);
                material = mesh.part_of(h.triangle).and_then(|p| p.material);
                surface = super::texture::SurfacePoint {
                    uv: super::texture::interpolated_uv(mesh, h.triangle, h.barycentric),
                    uv2: super::texture::interpolated_uv2(mesh, h.triangle, h.barycentric),
                    tangent: super::texture::interpolated_tangent(
                        mesh,
                        h.triangle,
                        h.barycentric,
                        &DMat3::from_mat4(model),
                    ),
                };
                color = super::texture::interpolated_color(mesh, h.triangle, h.barycentric);
                Some((h.t, o + d * h.t, h.normal))
            }),
            Shape::Sphere { .. } => {
                let a = d.dot(d);
                let b = o.dot(d);
                let c = o.dot(o) - 1.0;
                let disc = b * b - a * c;
                if disc < 0.0 {
                    None
                } else {
                    let sq = disc.sqrt();
                    let t0 = (-b - sq) / a;
                    let t1 = (-b + sq) / a;
                    let t = if t0 > 1e-9 { t0 } else { t1 };
                    (t > 1e-9).then(|| {
                        let p = o + d * t;
                        (t, p, p)
                    })
                }
            }
            Shape::Cube { .. } => slab(o, d),
            _ => {
                if d.y.abs() < 1e-300 {
                    None
                } else {
                    let t = -o.y / d.y;
                    let p = o + d * t;
                    (t > 1e-9 && p.x.abs() <= 0.5 && p.z.abs() <= 0.5).then_some((t, p, DVec3::Y))
                }
            }
        };
        if let Some((t, p, n_obj)) = hit {
            if best.as_ref().is_none_or(|b| t < b.t) {
                let cof = cofactor(&model);
                let sign = DMat3::from_mat4(model).determinant().signum();
                let n = (cof * n_obj * sign).normalize_or_zero();
                let facing = facing.map(|f| cof * f * sign);
                // The bitangent's sign times det's: gbuffer.frag's cross(n, t) · w with the
                // mirror undone.
                let surface =
                    super::texture::SurfacePoint { tangent: surface.tangent.map(|(t, w)| (t, w * sign)), ..surface };
                best = Some(Hit { t, node: i, object_pos: p, normal: n, facing, material, surface, color });
            }
        }
    }
    best
}

/// The ray o + t d against the unit cube [-1/2, 1/2]³ (the slab test): the nearest t > 0,
/// its point and the outward normal of the face it lies on.
fn slab(o: DVec3, d: DVec3) -> Option<(f64, DVec3, DVec3)> {
    let (mut enter, mut leave) = ((f64::NEG_INFINITY, DVec3::ZERO), (f64::INFINITY, DVec3::ZERO));
    for axis in 0..3 {
        let (oa, da) = (o[axis], d[axis]);
        let mut n = DVec3::ZERO;
        if da.abs() < 1e-300 {
            if oa.abs() > 0.5 {
                return None;
            }
            continue;
        }
        let (t1, t2) = ((-0.5 - oa) / da, (0.5 - oa) / da);
        // Entering through the face the ray meets first: −axis when it travels along +axis.
        n[axis] = if da > 0.0 { -1.0 } else { 1.0 };
        let (near, far) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
        if near > enter.0 {
            enter = (near, n);
        }
        if far < leave.0 {
            leave = (far, -n);
        }
    }
    if enter.0 > leave.0 {
        return None;
    }
    let (t, n) = if enter.0 > 1e-9 { enter } else { leave };
    (t > 1e-9).then(|| (t, o + d * t, n))
}

/// One ray's result: the G-buffer sample the contour detector reads, the colour before
/// contours (linear) and the node hit.
#[derive(Clone, Copy, Debug, Default)]
pub struct RaySample {
    pub gbuffer: GBufferSample,
    pub linear: DVec3,
    pub node: Option<usize>,
}

/// Casts rays through any point of the image: the views, camera and scene of one frame.
pub struct Caster<'a> {
    scene: &'a Scene,
    settings: &'a RenderSettings,
    pub views: Vec<ViewSetup>,
    /// Each view's inverse view-projection (rays are unprojected through it).
    inverse: Vec<DMat4>,
    view_matrix: DMat4,
    near: f64,
    far: f64,
    height: f64,
    /// The frame's particles as exact spheres; their node id is `scene.nodes.len() + index`.
    particles: ParticleSpheres,
    meshes: Vec<Option<MeshBvh>>,
    /// Per scene light: it casts shadows (`common::shadows::casting`), in the views whose
    /// model draws them.
    casting: Vec<bool>,
    /// Per side of the grids an environment's light is integrated over at a point
    /// (`reference::environment`): fewer where many rays a pixel average it.
    pub environment_samples: usize,
    /// Per view, the environment its model is lit by (none: only its lights).
    environments: Vec<Option<std::sync::Arc<crate::common::environment::EnvironmentLight>>>,
}

impl<'a> Caster<'a> {
    pub fn new(scene: &'a Scene, settings: &'a RenderSettings, extent: impl Into<Extent>) -> Self {
        let extent = extent.into();
        let camera = scene.camera.sanitized();
        let views = view_setups(scene, settings, extent);
        let particles = ParticleSpheres::new(scene, settings, &views, extent.width, extent.height);
        let environments = views.iter().map(|v| settings.environment.for_model(v.model)).collect();
        Self {
            particles,
            meshes: mesh_bvhs(scene),
            casting: crate::common::shadows::casting(&scene.lights, settings),
            scene,
            settings,
            inverse: views.iter().map(|v| v.view_proj.inverse()).collect(),
            views,
            view_matrix: camera.view(),
            near: camera.near,
            far: camera.far,
            height: extent.height as f64,
            environment_samples: super::environment::SAMPLES,
            environments,
        }
    }

    /// The view (index into `views`) whose pixels hold column `x`.
    pub fn view_of(&self, x: usize) -> usize {
        self.views.iter().rposition(|v| x as i32 >= v.rect.offset.x).unwrap_or(0)
    }

    /// The ray through image point (`x`, `y`) in pixels (pixel centres at +0.5) of view `view`.
    pub fn sample(&self, view_index: usize, x: f64, y: f64) -> RaySample {
        let (scene, settings) = (self.scene, self.settings);
        let view = &self.views[view_index];
        let r = view.rect;
        let ndc_x = (x - r.offset.x as f64) / r.extent.width as f64 * 2.0 - 1.0;
        let ndc_y = y / r.extent.height as f64 * 2.0 - 1.0;
        let p = self.inverse[view_index] * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
        let target = p.truncate() / p.w;
        let dir = (target - view.eye).normalize();
        let background =
            DVec3::from(settings.background_top).lerp(DVec3::from(settings.background_bottom), y / self.height);
        let miss = RaySample { linear: background, ..RaySample::default() };
        let mut hit = intersect(scene, &self.meshes, view.eye, dir);
        let mut particle = None;
        if let Some((t, i)) = self.particles.hit(view_index, x, y, view.eye, dir) {
            if hit.as_ref().is_none_or(|h| t < h.t) {
                let s = &self.particles.spheres[i];
                let n = (view.eye + dir * t - s.center) / s.radius;
                hit = Some(Hit {
                    t,
                    node: scene.nodes.len() + i,
                    object_pos: n * s.radius + grain_offset(s.key),
                    normal: n,
                    facing: None,
                    material: None,
                    surface: Default::default(),
                    color: None,
                });
                particle = Some(s.material);
            }
        }
        let Some(hit) = hit else { return miss };
        let pos = view.eye + dir * hit.t;
        let z_view = -(self.view_matrix.transform_point3(pos)).z;
        if z_view < self.near || z_view > self.far {
            return miss;
        }
        let mut material = match particle.or(hit.material) {
            Some(m) => scene.materials.get(m).cloned().unwrap_or_default(),
            None => scene.material(&scene.nodes[hit.node]),
        };
        if let Some(octaves) = settings.bench.octaves {
            material.octaves = octaves.clamp(1, 8);
        }
        let v = -dir;
        // Two-sided: a surface seen from behind is shaded as its visible side (for a mesh
        // triangle, the side its geometric normal shows, as the rasterizer decides it).
        let seen_from_behind = hit.facing.map_or(hit.normal.dot(v) < 0.0, |f| f.dot(v) < 0.0);
        let wooden = material.wood && settings.wood;
        // A normal texture turns the normal before the side seen is decided (as gbuffer.frag).
        let normal = if wooden { hit.normal } else { hit.surface.mapped_normal(scene, &material, hit.normal) };
        let n = if seen_from_behind { -normal } else { normal };
        let kd = if wooden {
            wood_color(hit.object_pos, &material)
        } else {
            // An image texture multiplies k_d where the mesh has coordinates, and vertex
            // colours where it has them (as on the GPU).
            let uv = if material.maps.base_second_uv { hit.surface.uv2 } else { hit.surface.uv };
            let texture = material.texture.and_then(|t| scene.textures.get(t)).zip(uv);
            let tint = texture.map_or(DVec3::ONE, |(t, uv)| super::texture::sample_texture(t, uv).0);
            DVec3::from(material.base_color) * tint * hit.color.unwrap_or(DVec3::ONE)
        };
        // The material's other textures at the point (none with wood, which replaces them).
        let occlusion = if wooden { 1.0 } else { hit.surface.occlusion(scene, &material) };
        if !wooden {
            material = hit.surface.material(scene, &material, kd);
        }
        // An environment's light, integrated at the point: its grids shifted per ray (rays
        // averaged into one pixel sample different directions).
        let environment = &self.environments[view_index];
        let sampling = super::environment::Sampling {
            k: self.environment_samples,
            jitter: (0.0, (x * 0.754_877_666 + y * 0.569_840_291).fract()),
        };
        let (shadowed, visible);
        let (lights, visible) = match self.settings.shadows_in(view.model) && self.casting.iter().any(|&c| c) {
            true => {
                visible = self.visibility(pos, hit.facing.map_or(n, |f| f * f.dot(n).signum()));
                shadowed = hidden_lights(&scene.lights, &visible);
                (&shadowed, &visible[..])
            }
            false => (&scene.lights, &[][..]),
        };
        // Under an environment Blinn-Phong's ambient light is its mean radiance around n, and
        // PBR's indirect light is the environment's alone (times the occlusion).
        let unlit = Material { ambient: 0.0, ..material.clone() };
        let linear = match (view.model, environment) {
            (Model::BlinnPhong, None) => blinn_phong(n, v, pos, kd, &material, lights, settings.energy_normalized),
            (Model::BlinnPhong, Some(light)) => {
                blinn_phong(n, v, pos, kd, &unlit, lights, settings.energy_normalized)
                    + kd * material.ambient * super::environment::irradiance(n, light, sampling)
            }
            (Model::Gooch, _) => gooch_shadowed(n, v, pos, kd, &material, (&scene.lights, visible), &settings.gooch),
            (Model::Pbr, None) => {
                let roughness = super::brdf::roughness_at(kd, &material, material.wood && settings.wood);
                super::brdf::pbr(n, v, pos, kd, &material, roughness, lights, 0.0, &settings.pbr)
            }
            (Model::Pbr, Some(light)) => {
                let roughness = super::brdf::roughness_at(kd, &material, material.wood && settings.wood);
                let direct = super::brdf::pbr(n, v, pos, kd, &unlit, roughness, lights, 0.0, &settings.pbr);
                let (metallic, a2) = (material.metallic_roughness().0, super::brdf::alpha2(roughness, 0.0));
                let scale = super::brdf::compensation(kd, metallic, n.dot(v).max(1e-4), a2, &settings.pbr);
                let indirect = super::environment::pbr(n, v, kd, metallic, a2, scale, light, sampling);
                direct + indirect * occlusion
            }
        };
        RaySample {
            gbuffer: GBufferSample { covered: true, inverse_z: 1.0 / z_view, z: z_view, normal: n },
            // As the display receives it: the frame's tone mapping applies to scene colours
            // (before a pixel's samples are averaged; the background is not scene light).
            linear: settings.tone_map.apply(linear),
            node: Some(hit.node),
        }
    }
}

impl Caster<'_> {
    /// Per scene light, whether it reaches `pos` (on a surface whose normal, on the side the
    /// view sees, is `n`): 0 for a casting light that a ray from `pos` meets something on its
    /// way to, else 1. Hard shadows, exactly: the truth the shadow maps approximate.
    fn visibility(&self, pos: DVec3, n: DVec3) -> Vec<f64> {
        let origin = pos + n.normalize_or_zero() * 1e-7 * pos.length().max(1.0);
        let scene = self.scene;
        scene
            .lights
            .iter()
            .zip(&self.casting)
            .map(|(light, &casts)| {
                let l = light.direction_from(pos);
                let reach = match light.kind {
                    crate::scene::light::LightKind::Directional => f64::INFINITY,
                    _ => (light.vector - pos).length(),
                };
                // Facing away, the surface is its own caster (the ray would leave through it).
                let blocked = casts
                    && (l.dot(n) <= 0.0 || intersect(scene, &self.meshes, origin, l).is_some_and(|h| h.t < reach));
                if blocked {
                    0.0
                } else {
                    1.0
                }
            })
            .collect()
    }
}

/// `lights` as they arrive past their casters: a hidden one (`visible` 0) dark.
fn hidden_lights(lights: &[crate::scene::light::Light], visible: &[f64]) -> Vec<crate::scene::light::Light> {
    let arriving = |(light, &v): (&crate::scene::light::Light, &f64)| crate::scene::light::Light {
        intensity: light.intensity * v,
        ..*light
    };
    lights.iter().zip(visible).map(arriving).collect()
}

/// Renders `scene` (spheres and planes) with `settings` at `extent`, one ray per pixel
/// centre. `update_world` must have run.
pub fn render(scene: &Scene, settings: &RenderSettings, extent: impl Into<Extent>) -> ReferenceImage {
    let extent = extent.into();
    let caster = Caster::new(scene, settings, extent);
    let (w, h) = (extent.width as usize, extent.height as usize);
    let mut samples = vec![GBufferSample::default(); w * h];
    let mut linear = vec![DVec3::ZERO; w * h];
    let mut nodes = vec![None; w * h];
    for y in 0..h {
        for x in 0..w {
            let s = caster.sample(caster.view_of(x), x as f64 + 0.5, y as f64 + 0.5);
            let i = y * w + x;
            (samples[i], linear[i], nodes[i]) = (s.gbuffer, s.linear, s.node);
        }
    }
    let mut contour = vec![false; w * h];
    let mut image = RgbaImage::new(extent.width, extent.height);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let view = &caster.views[caster.view_of(x)];
            let mut color = linear[i];
            if view.contours && detect(&samples, w, view.rect, x, y, &settings.contour) {
                contour[i] = true;
                color = DVec3::from(settings.contour.color);
            }
            image.set(x as u32, y as u32, to_srgb8(color));
        }
    }
    ReferenceImage { image, node: nodes, contour, linear }
}
