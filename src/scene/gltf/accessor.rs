//! Accessors read as f32 or u32 (Khronos glTF 2.0 §3.6): any component type, `normalized`
//! integers mapped to [0, 1] or [−1, 1], plain integers as their values (KHR_mesh_quantization),
//! interleaved views by their `byteStride`, sparse substitutions over a base or zeros. Every
//! byte range is checked against its view and buffer first: a bad file is an error naming the
//! accessor, never a read out of bounds.

use super::document::Asset;
use gltf::accessor::{DataType, Dimensions};

/// Elements one accessor may hold (a bound on what a hostile count could allocate).
pub const MAX_ELEMENTS: usize = 3 * crate::scene::obj::MAX_VERTICES;

/// The accessor's elements, `width` components each, as f32 (`width` must match its type).
pub fn floats(asset: &Asset, a: &gltf::Accessor, width: usize) -> Result<Vec<f32>, String> {
    if components(a.dimensions()) != width {
        return Err(format!("accessors[{}] is a {:?}, where {width} components are read", a.index(), a.dimensions()));
    }
    if a.data_type() == DataType::U32 && a.normalized() {
        return Err(format!("accessors[{}]: normalized is not allowed for 32-bit integers", a.index()));
    }
    let normalized = a.normalized();
    read(asset, a, width, |bytes| component(bytes, a.data_type(), normalized))
}

/// An index accessor (unsigned scalar components) as u32.
pub fn indices(asset: &Asset, a: &gltf::Accessor) -> Result<Vec<u32>, String> {
    if a.dimensions() != Dimensions::Scalar || !matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(format!("accessors[{}] is not a scalar of unsigned integers, as indices must be", a.index()));
    }
    read(asset, a, 1, |bytes| unsigned(bytes, a.data_type()))
}

fn components(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// The elements of `a` (its view, or zeros), then its sparse substitutions, each component
/// decoded by `decode`.
fn read<T: Copy + Default>(
    asset: &Asset,
    a: &gltf::Accessor,
    width: usize,
    decode: impl Fn(&[u8]) -> T,
) -> Result<Vec<T>, String> {
    let (i, count) = (a.index(), a.count());
    if count > MAX_ELEMENTS {
        return Err(format!("accessors[{i}] has {count} elements, more than the {MAX_ELEMENTS} illum reads"));
    }
    let size = a.data_type().size();
    let element = size * width;
    let mut out = vec![T::default(); count * width];
    if let Some(view) = a.view() {
        let (bytes, stride) = view_bytes(asset, &view)?;
        let stride = stride.unwrap_or(element);
        if stride < element {
            return Err(format!(
                "bufferViews[{}]: byteStride {stride} is less than accessors[{i}]'s {element}-byte element",
                view.index()
            ));
        }
        let end = match count {
            0 => 0,
            n => a.offset() + stride * (n - 1) + element,
        };
        if end > bytes.len() {
            return Err(format!(
                "accessors[{i}] ({count} elements from byte {}) runs {} bytes beyond bufferViews[{}] ({} bytes)",
                a.offset(),
                end - bytes.len(),
                view.index(),
                bytes.len()
            ));
        }
        for (e, chunk) in out.chunks_exact_mut(width).enumerate() {
            let at = a.offset() + e * stride;
            for (c, v) in chunk.iter_mut().enumerate() {
                *v = decode(&bytes[at + c * size..at + (c + 1) * size]);
            }
        }
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count();
        let ix = sparse.indices();
        let index_size = match ix.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let index_type = match index_size {
            1 => DataType::U8,
            2 => DataType::U16,
            _ => DataType::U32,
        };
        let (index_bytes, _) = view_bytes(asset, &ix.view())?;
        let (value_bytes, _) = view_bytes(asset, &sparse.values().view())?;
        let (ioff, voff) = (ix.offset(), sparse.values().offset());
        if n > count || ioff + n * index_size > index_bytes.len() || voff + n * element > value_bytes.len() {
            return Err(format!(
                "accessors[{i}].sparse: {n} substitutions run beyond their buffer views or the accessor"
            ));
        }
        for s in 0..n {
            let target =
                unsigned(&index_bytes[ioff + s * index_size..ioff + (s + 1) * index_size], index_type) as usize;
            if target >= count {
                return Err(format!(
                    "accessors[{i}].sparse.indices: index {target} is beyond the accessor's {count} elements"
                ));
            }
            for c in 0..width {
                let at = voff + s * element + c * size;
                out[target * width + c] = decode(&value_bytes[at..at + size]);
            }
        }
    }
    Ok(out)
}

/// A view's bytes within its buffer (checked) and its stride.
fn view_bytes<'a>(asset: &'a Asset, view: &gltf::buffer::View) -> Result<(&'a [u8], Option<usize>), String> {
    let buffer = &asset.buffers[view.buffer().index()];
    let range = view.offset()..view.offset().saturating_add(view.length());
    let bytes = buffer.get(range).ok_or_else(|| {
        format!(
            "bufferViews[{}] (bytes {}..{}) runs beyond buffers[{}] ({} bytes)",
            view.index(),
            view.offset(),
            view.offset().saturating_add(view.length()),
            view.buffer().index(),
            buffer.len()
        )
    })?;
    Ok((bytes, view.stride()))
}

/// One component as f32: floats as they are, normalized integers to [0, 1] or [−1, 1]
/// (signed ones clamped at −1, glTF 2.0 §3.11), other integers as their values.
fn component(b: &[u8], ty: DataType, normalized: bool) -> f32 {
    let (value, scale) = match ty {
        DataType::F32 => return f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::I8 => (b[0] as i8 as f32, 127.0),
        DataType::U8 => (b[0] as f32, 255.0),
        DataType::I16 => (i16::from_le_bytes([b[0], b[1]]) as f32, 32767.0),
        DataType::U16 => (u16::from_le_bytes([b[0], b[1]]) as f32, 65535.0),
        DataType::U32 => (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32, 1.0),
    };
    if normalized {
        (value / scale).max(-1.0)
    } else {
        value
    }
}

fn unsigned(b: &[u8], ty: DataType) -> u32 {
    match ty {
        DataType::U8 => b[0] as u32,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_components_map_to_the_unit_range() {
        assert_eq!(component(&[255], DataType::U8, true), 1.0);
        assert_eq!(component(&[128], DataType::I8, true), -1.0); // −128 clamps to −1
        assert_eq!(component(&(-32767i16).to_le_bytes(), DataType::I16, true), -1.0);
        assert_eq!(component(&300u16.to_le_bytes(), DataType::U16, false), 300.0);
        assert_eq!(component(&1.5f32.to_le_bytes(), DataType::F32, false), 1.5);
    }
}
