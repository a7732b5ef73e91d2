// What Rust and GLSL share: uniform array sizes, illumination-model ids, pipeline-variant
// values and specialization-constant ids. This file is the one definition: the crate uses it
// as `crate::shader_interface`, and build.rs `include!`s it and hands every entry of
// `GLSL_DEFINES` to shaderc as a macro, so a shader that names one of these reads this value.
// (Plain comments only at the top: an `include!`d file may not carry inner doc comments.)

/// Viewports (the side-by-side comparison) in the frame uniform block.
pub const MAX_VIEWS: usize = 3;
/// Lights the frame block holds: a scene with at most this many is lit by all of them in a
/// loop of known length; with more, every light is in the light buffer and culled per tile.
pub const FRAME_LIGHTS: usize = 4;
/// Lights a scene may hold; a scene with more is refused.
pub const MAX_LIGHTS: usize = 4096;
/// The side of a light-culling tile, in G-buffer pixels (render/light_tiles.rs).
pub const LIGHT_TILE: u32 = 16;
/// Depth slices of each light-culling tile (render/light_tiles.rs: a tile's slice is a cluster).
pub const LIGHT_SLICES: u32 = 16;
/// Entries per axis of the PBR model's albedo table in the frame block (μ_o × α²).
pub const BRDF_TABLE_SIZE: usize = 16;
/// The environment's prefiltered radiance layers (perceptual roughness k / (levels − 1));
/// the irradiance layer follows them (`render::environment`).
pub const ENVIRONMENT_LEVELS: u32 = 6;
/// Materials in the material uniform block; a scene with more is refused.
pub const MAX_MATERIALS: usize = 64;
/// Image textures (MTL `map_Kd`, glTF's material textures) the geometry pipelines' texture set
/// binds, each a combined image sampler: with the globals set's two maps, the 30 that
/// lavapipe's 32 samplers a stage allow (Vulkan guarantees 16; desktop drivers allow far more;
/// `Renderer::new` refuses a device with fewer). Textures beyond are noted and left out.
pub const MAX_TEXTURES: usize = 28;

/// Particle emitters in a scene, particle slots in all, and the shapes particles collide with.
pub const MAX_EMITTERS: usize = 8;
pub const MAX_PARTICLES: usize = 1 << 20;
pub const MAX_COLLIDERS: usize = 64;
/// The particle splat (particle_splat.comp): a particle whose silhouette's pixel box holds
/// more pixels than this is rasterized as an impostor instead; covered pixels are resolved in
/// square tiles of this side.
pub const SPLAT_MAX_PIXELS: usize = 256;
pub const SPLAT_TILE: usize = 16;
/// Contacts particles.comp resolves within one step (then the particle stays at the last).
pub const MAX_BOUNCES: usize = 3;
/// particles.comp's `INTEGRATOR` (`scene::emitter::Integrator`'s order).
pub const INTEGRATOR_EXPLICIT_EULER: u32 = 0;
pub const INTEGRATOR_SEMI_IMPLICIT_EULER: u32 = 1;
pub const INTEGRATOR_EXACT: u32 = 2;
pub const INTEGRATOR_RK4: u32 = 3;

/// Illumination model ids: shade.frag's `MODEL`, gbuffer.vert's `VERTEX_MODEL`.
pub const MODEL_BLINN_PHONG: u32 = 0;
pub const MODEL_GOOCH: u32 = 1;
pub const MODEL_PBR: u32 = 2;
/// lighting.glsl's `SPECULAR_AA` (`common::settings::SpecularAa`).
pub const SPECULAR_AA_OFF: u32 = 0;
pub const SPECULAR_AA_SUBPIXEL: u32 = 1;
pub const SPECULAR_AA_WIDENED: u32 = 2;
/// shade.frag's `MODEL` when subpass 0 already lit the pixel per vertex: copy it through.
pub const SHADE_PASSTHROUGH: u32 = 3;

/// post.frag's `DETECTOR`: no contours, depth + normals (default), absolute depth (baseline).
pub const DETECTOR_NONE: u32 = 0;
pub const DETECTOR_DEPTH_NORMAL: u32 = 1;
pub const DETECTOR_ABSOLUTE_DEPTH: u32 = 2;

/// Specialization-constant ids of gbuffer.vert and gbuffer.frag.
pub const SPEC_WOOD: u32 = 0;
pub const SPEC_PER_VERTEX: u32 = 1;
pub const SPEC_VERTEX_MODEL: u32 = 2;
pub const SPEC_SPHERE: u32 = 3;
pub const SPEC_BAND_LIMIT: u32 = 4;
/// The draw's mesh has texture coordinates and its material an image texture.
pub const SPEC_TEXTURED: u32 = 5;
/// gbuffer.frag's and fringe.vert/.frag's `COVERAGE`: the analytic shape whose exact outline
/// decides a pixel's coverage (analytic anti-aliasing), or none.
pub const SPEC_COVERAGE: u32 = 6;
pub const COVERAGE_NONE: u32 = 0;
pub const COVERAGE_SPHERE: u32 = 1;
pub const COVERAGE_PLANE: u32 = 2;
pub const COVERAGE_CUBE: u32 = 3;
/// fringe.frag's `DIRECT` (its model is `SPEC_VERTEX_MODEL`'s, its wood `SPEC_WOOD`'s).
pub const SPEC_FRINGE_DIRECT: u32 = 7;
/// gbuffer.frag's `ALPHA_MASK`: the material's alpha cutoff discards (glTF's alpha mode MASK).
pub const SPEC_ALPHA_MASK: u32 = 9;
/// Segments of a sphere's fringe ring (fringe.vert): the chord's sagitta stays under 0.25 px
/// up to a silhouette radius of 800 px.
pub const FRINGE_SPHERE_SEGMENTS: u32 = 128;
/// Segments of each edge of a plane's fringe frame.
pub const FRINGE_EDGE_SEGMENTS: u32 = 64;
/// lighting.glsl's `LIGHT_COUNT`, `LIGHT_SHAPED` (some light falls off or is a spot) and
/// `EMISSIVE` (some material emits), in every stage that lights (kept apart from the others).
pub const SPEC_LIGHT_COUNT: u32 = 8;
pub const SPEC_LIGHT_SHAPED: u32 = 10;
pub const SPEC_EMISSIVE: u32 = 11;
pub const SPEC_SPECULAR_AA: u32 = 12;
pub const SPEC_LIGHT_TILED: u32 = 13;
/// lighting.glsl's `SHADOWED` (how many lights' shadow maps the stage looks up) and
/// `SHADOW_FILTER` (`common::shadows::ShadowFilter`).
pub const SPEC_SHADOWS: u32 = 14;
pub const SPEC_SHADOW_FILTER: u32 = 15;
/// gbuffer.frag's and shade.frag's `MATERIAL_TEXELS`: the draw writes the G-buffer's material
/// texel (its material reads metalness, roughness, occlusion or emission from textures); the
/// shading reads it (some draw of the frame does).
pub const SPEC_MATERIAL_TEXELS: u32 = 16;
/// lighting.glsl's `ENVIRONMENT`: the view's model is lit by an environment (PBR's indirect
/// light, Blinn-Phong's ambient).
pub const SPEC_ENVIRONMENT: u32 = 17;
/// A material's `map_params.z` bits (frame.glsl's `Material`): the texture reads the second
/// coordinate set.
pub const MAP_SECOND_UV_BASE: u32 = 1;
pub const MAP_SECOND_UV_METALLIC_ROUGHNESS: u32 = 2;
pub const MAP_SECOND_UV_NORMAL: u32 = 4;
pub const MAP_SECOND_UV_OCCLUSION: u32 = 8;
pub const MAP_SECOND_UV_EMISSIVE: u32 = 16;
/// A material's `map_params.w` bits: Blinn-Phong's and Gooch's parameters from the texel's
/// metalness and roughness.
pub const MAP_FLAG_BLINN_PHONG_PER_TEXEL: u32 = 1;
pub const SHADOW_FILTER_HARD: u32 = 0;
pub const SHADOW_FILTER_PCF: u32 = 1;
/// Shadow map layers the frame block describes: a directional light's cascades, a spot's
/// map, a point light's six cube faces, for at most four lights.
pub const MAX_SHADOW_LAYERS: usize = 24;
/// The most lights that cast shadows in one frame (the scene's first that ask).
pub const MAX_SHADOWED_LIGHTS: usize = 4;
/// The most cascades of a directional light's shadow map.
pub const MAX_CASCADES: u32 = 4;
/// shade.frag's `MODEL` and `DIRECT` (writing the output image: no post pass).
pub const SPEC_SHADE_MODEL: u32 = 0;
pub const SPEC_DIRECT: u32 = 1;
/// shade_ms.frag's `STEP` (MSAA 4×): which of the shading subpass's three draws. The first
/// classifies each pixel into the edge mask (a 1-sample depth: `MSAA_MASK_SAME` where its
/// samples agree, `MSAA_MASK_EDGE` where not, the cleared value where no sample is covered);
/// the others shade the pixels one mask value selects by an early depth test.
pub const SPEC_MSAA_STEP: u32 = 2;
pub const MSAA_CLASSIFY: u32 = 1;
pub const MSAA_SHADE_ONCE: u32 = 2;
pub const MSAA_SHADE_SAMPLES: u32 = 3;
/// The edge mask's depth values (the mask is cleared to `MSAA_MASK_CLEAR`).
pub const MSAA_MASK_SAME: f32 = 0.0;
pub const MSAA_MASK_EDGE: f32 = 1.0;
pub const MSAA_MASK_CLEAR: f32 = 0.5;
/// post.frag's `DETECTOR` and `WIDE`.
pub const SPEC_DETECTOR: u32 = 0;
pub const SPEC_WIDE: u32 = 1;
/// post.frag's `SUPERSAMPLE`: G-buffer pixels per output pixel along each axis (1 or 2).
pub const SPEC_SUPERSAMPLE: u32 = 2;
/// post.frag's `FXAA`: FXAA 3.11 on the image before contours.
pub const SPEC_FXAA: u32 = 3;
/// post.frag's `BACKGROUND_LOADED`: the pass loads the background copied into the output
/// image (`render::background`), so pixels that would show only background keep it.
pub const SPEC_BACKGROUND_LOADED: u32 = 4;

/// particles.comp's `INTEGRATOR` and `DISCRETE` (the collision test).
pub const SPEC_INTEGRATOR: u32 = 0;
pub const SPEC_DISCRETE: u32 = 1;

/// Every constant above as (GLSL macro name, value): what build.rs defines for shaderc.
/// A node block's `bits` (node.glsl, `NodeUniform`): the material index in the low 16 bits,
/// then flags.
pub const NODE_MATERIAL_MASK: u32 = 0xFFFF;
// Every material index fits the mask.
const _: () = assert!(MAX_MATERIALS as u32 <= NODE_MATERIAL_MASK + 1);
/// det(model) < 0: the mesh's winding and normals are mirrored.
pub const NODE_DET_NEGATIVE: u32 = 1 << 16;
/// A cube whose corners are all in front of the eye (its outline is anti-aliased).
pub const NODE_CUBE_IN_FRONT: u32 = 1 << 17;
/// The eye is outside the closed shape (its `eye_object` is set).
pub const NODE_EYE_OUTSIDE: u32 = 1 << 18;

/// A mesh edge's kind (`scene::edges`, mesh_edges.vert): between smoothly shaded faces (drawn
/// where it is a silhouette), a crease (shading breaks across it: drawn where its faces are
/// seen), a boundary (one face, or more than two: always drawn).
pub const EDGE_SMOOTH: u32 = 0;
pub const EDGE_CREASE: u32 = 1;
pub const EDGE_BOUNDARY: u32 = 2;

/// mesh_edges.frag's source: the output's copy (1: final colours) or the post pass's HDR
/// input (0: the background still to add).
pub const SPEC_EDGE_SOURCE_FINAL: u32 = 0;
/// lines.frag's `ONE_SAMPLE`: coverage by the pixel centre alone (the lines' own truth); its
/// supersampling is post.frag's `SPEC_SUPERSAMPLE`.
pub const SPEC_LINE_ONE_SAMPLE: u32 = 0;

pub const GLSL_DEFINES: &[(&str, u32)] = &[
    ("SPEC_EDGE_SOURCE_FINAL", SPEC_EDGE_SOURCE_FINAL),
    ("SPEC_LINE_ONE_SAMPLE", SPEC_LINE_ONE_SAMPLE),
    ("EDGE_SMOOTH", EDGE_SMOOTH),
    ("EDGE_CREASE", EDGE_CREASE),
    ("EDGE_BOUNDARY", EDGE_BOUNDARY),
    ("NODE_MATERIAL_MASK", NODE_MATERIAL_MASK),
    ("NODE_DET_NEGATIVE", NODE_DET_NEGATIVE),
    ("NODE_CUBE_IN_FRONT", NODE_CUBE_IN_FRONT),
    ("NODE_EYE_OUTSIDE", NODE_EYE_OUTSIDE),
    ("MAX_VIEWS", MAX_VIEWS as u32),
    ("FRAME_LIGHTS", FRAME_LIGHTS as u32),
    ("LIGHT_TILE", LIGHT_TILE),
    ("LIGHT_SLICES", LIGHT_SLICES),
    ("BRDF_TABLE_SIZE", BRDF_TABLE_SIZE as u32),
    ("ENVIRONMENT_LEVELS", ENVIRONMENT_LEVELS),
    ("MAX_LIGHTS", MAX_LIGHTS as u32),
    ("MAX_MATERIALS", MAX_MATERIALS as u32),
    ("MAX_TEXTURES", MAX_TEXTURES as u32),
    ("MAX_EMITTERS", MAX_EMITTERS as u32),
    ("MAX_PARTICLES", MAX_PARTICLES as u32),
    ("MAX_COLLIDERS", MAX_COLLIDERS as u32),
    ("MAX_BOUNCES", MAX_BOUNCES as u32),
    ("SPLAT_MAX_PIXELS", SPLAT_MAX_PIXELS as u32),
    ("SPLAT_TILE", SPLAT_TILE as u32),
    ("INTEGRATOR_EXPLICIT_EULER", INTEGRATOR_EXPLICIT_EULER),
    ("INTEGRATOR_SEMI_IMPLICIT_EULER", INTEGRATOR_SEMI_IMPLICIT_EULER),
    ("INTEGRATOR_EXACT", INTEGRATOR_EXACT),
    ("INTEGRATOR_RK4", INTEGRATOR_RK4),
    ("MODEL_BLINN_PHONG", MODEL_BLINN_PHONG),
    ("MODEL_GOOCH", MODEL_GOOCH),
    ("MODEL_PBR", MODEL_PBR),
    ("SPECULAR_AA_OFF", SPECULAR_AA_OFF),
    ("SPECULAR_AA_SUBPIXEL", SPECULAR_AA_SUBPIXEL),
    ("SPECULAR_AA_WIDENED", SPECULAR_AA_WIDENED),
    ("SHADE_PASSTHROUGH", SHADE_PASSTHROUGH),
    ("DETECTOR_NONE", DETECTOR_NONE),
    ("DETECTOR_DEPTH_NORMAL", DETECTOR_DEPTH_NORMAL),
    ("DETECTOR_ABSOLUTE_DEPTH", DETECTOR_ABSOLUTE_DEPTH),
    ("SPEC_WOOD", SPEC_WOOD),
    ("SPEC_PER_VERTEX", SPEC_PER_VERTEX),
    ("SPEC_VERTEX_MODEL", SPEC_VERTEX_MODEL),
    ("SPEC_SPHERE", SPEC_SPHERE),
    ("SPEC_BAND_LIMIT", SPEC_BAND_LIMIT),
    ("SPEC_TEXTURED", SPEC_TEXTURED),
    ("SPEC_ALPHA_MASK", SPEC_ALPHA_MASK),
    ("SPEC_MATERIAL_TEXELS", SPEC_MATERIAL_TEXELS),
    ("SPEC_ENVIRONMENT", SPEC_ENVIRONMENT),
    ("MAP_SECOND_UV_BASE", MAP_SECOND_UV_BASE),
    ("MAP_SECOND_UV_METALLIC_ROUGHNESS", MAP_SECOND_UV_METALLIC_ROUGHNESS),
    ("MAP_SECOND_UV_NORMAL", MAP_SECOND_UV_NORMAL),
    ("MAP_SECOND_UV_OCCLUSION", MAP_SECOND_UV_OCCLUSION),
    ("MAP_SECOND_UV_EMISSIVE", MAP_SECOND_UV_EMISSIVE),
    ("MAP_FLAG_BLINN_PHONG_PER_TEXEL", MAP_FLAG_BLINN_PHONG_PER_TEXEL),
    ("SPEC_LIGHT_SHAPED", SPEC_LIGHT_SHAPED),
    ("SPEC_EMISSIVE", SPEC_EMISSIVE),
    ("SPEC_SPECULAR_AA", SPEC_SPECULAR_AA),
    ("SPEC_LIGHT_TILED", SPEC_LIGHT_TILED),
    ("SPEC_SHADOWS", SPEC_SHADOWS),
    ("SPEC_SHADOW_FILTER", SPEC_SHADOW_FILTER),
    ("SHADOW_FILTER_HARD", SHADOW_FILTER_HARD),
    ("SHADOW_FILTER_PCF", SHADOW_FILTER_PCF),
    ("MAX_SHADOW_LAYERS", MAX_SHADOW_LAYERS as u32),
    ("MAX_CASCADES", MAX_CASCADES),
    ("MAX_SHADOWED_LIGHTS", MAX_SHADOWED_LIGHTS as u32),
    ("SPEC_COVERAGE", SPEC_COVERAGE),
    ("COVERAGE_NONE", COVERAGE_NONE),
    ("COVERAGE_SPHERE", COVERAGE_SPHERE),
    ("COVERAGE_PLANE", COVERAGE_PLANE),
    ("COVERAGE_CUBE", COVERAGE_CUBE),
    ("SPEC_FRINGE_DIRECT", SPEC_FRINGE_DIRECT),
    ("FRINGE_SPHERE_SEGMENTS", FRINGE_SPHERE_SEGMENTS),
    ("FRINGE_EDGE_SEGMENTS", FRINGE_EDGE_SEGMENTS),
    ("SPEC_LIGHT_COUNT", SPEC_LIGHT_COUNT),
    ("SPEC_SHADE_MODEL", SPEC_SHADE_MODEL),
    ("SPEC_DIRECT", SPEC_DIRECT),
    ("SPEC_DETECTOR", SPEC_DETECTOR),
    ("SPEC_WIDE", SPEC_WIDE),
    ("SPEC_SUPERSAMPLE", SPEC_SUPERSAMPLE),
    ("SPEC_FXAA", SPEC_FXAA),
    ("SPEC_BACKGROUND_LOADED", SPEC_BACKGROUND_LOADED),
    ("SPEC_MSAA_STEP", SPEC_MSAA_STEP),
    ("MSAA_CLASSIFY", MSAA_CLASSIFY),
    ("MSAA_SHADE_ONCE", MSAA_SHADE_ONCE),
    ("MSAA_SHADE_SAMPLES", MSAA_SHADE_SAMPLES),
    ("SPEC_INTEGRATOR", SPEC_INTEGRATOR),
    ("SPEC_DISCRETE", SPEC_DISCRETE),
];
