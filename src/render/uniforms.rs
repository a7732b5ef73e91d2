//! std140 uniform blocks, byte-for-byte the layouts in shaders-glsl/include/frame.glsl and
//! gbuffer.vert. Every field is a multiple of 16 bytes, so `repr(C)` has no hidden padding.

use crate::scene::material::Material;

pub const MAX_VIEWS: usize = 2;
pub const MAX_LIGHTS: usize = 4;
pub const MAX_MATERIALS: usize = 64;

pub type Vec4 = [f32; 4];
pub type Mat4 = [[f32; 4]; 4];

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ViewUniform {
    pub view_proj: Mat4,
    pub inv_view_proj: Mat4,
    pub eye: Vec4,
    pub viewport: Vec4,
    /// near, far, reversed-Z flag, illumination model.
    pub depth: Vec4,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct LightUniform {
    pub position: Vec4,
    pub color: Vec4,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameUniform {
    pub views: [ViewUniform; MAX_VIEWS],
    pub lights: [LightUniform; MAX_LIGHTS],
    pub ambient: Vec4,
    pub gooch: Vec4,
    pub highlight: Vec4,
    pub contour: Vec4,
    pub contour_color: Vec4,
    pub background_top: Vec4,
    pub background_bottom: Vec4,
    pub extent: Vec4,
    pub options: Vec4,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct MaterialUniform {
    pub base_color: Vec4,
    pub coeffs: Vec4,
    pub wood_light: Vec4,
    pub wood_dark: Vec4,
    pub wood_params: Vec4,
}

impl From<&Material> for MaterialUniform {
    fn from(m: &Material) -> Self {
        let c = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
        Self {
            base_color: c(m.base_color, 1.0),
            coeffs: [m.ambient as f32, m.specular as f32, m.shininess as f32, if m.wood { 1.0 } else { 0.0 }],
            wood_light: c(m.wood_light, m.ring_scale),
            wood_dark: c(m.wood_dark, m.wobble),
            wood_params: [m.wood_frequency as f32, m.octaves as f32, m.ring_fall as f32, 0.0],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MaterialsUniform {
    pub materials: [MaterialUniform; MAX_MATERIALS],
}

impl Default for MaterialsUniform {
    fn default() -> Self {
        Self { materials: [MaterialUniform::default(); MAX_MATERIALS] }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct NodeUniform {
    pub model: Mat4,
    pub normal_matrix: [Vec4; 3],
    /// x: material index, y: 1 when det(model) < 0.
    pub info: [u32; 4],
    /// xyz: the eye in object space; w: 1 when the eye is outside the shape.
    pub eye_object: Vec4,
}

/// The bytes of a uniform block.
pub fn bytes_of<T: Copy>(value: &T) -> &[u8] {
    // SAFETY: T is one of the repr(C) blocks above: plain f32/u32 data with no padding and no
    // invalid bit patterns; the slice borrows `value` for its lifetime.
    unsafe { std::slice::from_raw_parts(value as *const T as *const u8, std::mem::size_of::<T>()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_match_std140() {
        assert_eq!(std::mem::size_of::<ViewUniform>(), 176);
        assert_eq!(std::mem::size_of::<FrameUniform>(), 176 * 2 + 32 * 4 + 16 * 9);
        assert_eq!(std::mem::size_of::<MaterialUniform>(), 80);
        assert_eq!(std::mem::size_of::<NodeUniform>(), 144);
    }
}
