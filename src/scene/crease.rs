//! Normals for meshes that have none, split at creases (the OBJ loader's, for files without
//! `vn`).

use super::mesh::{Attributes, MeshData};
use glam::Vec3;

/// Normals for a mesh that has none: per corner, the angle-weighted average of the normals of
/// the faces around its position whose normal is within `crease_deg` of the corner's own face
/// (Thürmer & Wüthrich's angle weighting, as Blender's auto-smooth; independent of how finely
/// a surface is split). Positions are welded by value first, so vertices the file split (for
/// texture seams) still smooth together. Corners with the same position and normal share a
/// vertex; a crease duplicates it. Returns the vertices and indices of the new mesh.
pub fn crease_normals(positions: &[Vec3], indices: &[u32], crease_deg: f64) -> MeshData {
    crease_normals_with(positions, Attributes::default(), indices, crease_deg)
}

/// [`crease_normals`] carrying texture coordinates and colours along (each one per position, or
/// empty): corners share a vertex only where position, normal and attributes all agree, so a
/// texture seam stays a seam.
pub fn crease_normals_with(positions: &[Vec3], attributes: Attributes, indices: &[u32], crease_deg: f64) -> MeshData {
    let Attributes { uvs, uvs2, colors, .. } = attributes;
    let cos_crease = crease_deg.to_radians().cos() as f32;
    let tris: Vec<[usize; 3]> =
        indices.chunks_exact(3).map(|t| [t[0] as usize, t[1] as usize, t[2] as usize]).collect();
    let (welded, welds) = weld_by_value(positions);
    // Face normals and corner angles, per triangle (on every core).
    let per_face: Vec<(Vec3, [f32; 3])> = parallel_map(&tris, |&[a, b, c]| {
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]).normalize_or_zero();
        let corner = |p: Vec3, q: Vec3, r: Vec3| {
            (q - p).normalize_or_zero().dot((r - p).normalize_or_zero()).clamp(-1.0, 1.0).acos()
        };
        let (pa, pb, pc) = (positions[a], positions[b], positions[c]);
        (n, [corner(pa, pb, pc), corner(pb, pc, pa), corner(pc, pa, pb)])
    });
    // The corners around each welded position, in triangle order (compressed rows).
    let mut start = vec![0u32; welds + 1];
    for t in &tris {
        for &v in t {
            start[welded[v] as usize + 1] += 1;
        }
    }
    for i in 0..welds {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut around = vec![(0u32, 0u8); tris.len() * 3];
    for (f, t) in tris.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            let w = welded[v] as usize;
            around[fill[w] as usize] = (f as u32, k as u8);
            fill[w] += 1;
        }
    }
    // A position with many corners (a big polygon's fan) has its faces' distinct normals
    // summed once, so each corner visits those instead of every corner: linear, not
    // quadratic, in the fan's size.
    let distinct: std::collections::HashMap<usize, Vec<(Vec3, f32)>> = (0..welds)
        .filter(|&w| start[w + 1] - start[w] > MANY_CORNERS)
        .map(|w| (w, distinct_normals(&around[start[w] as usize..start[w + 1] as usize], &per_face)))
        .collect();
    // Each corner's normal: its smooth neighbours' face normals, angle-weighted.
    let corners: Vec<usize> = (0..tris.len() * 3).collect();
    let normals: Vec<Vec3> = parallel_map(&corners, |&c| {
        let (f, k) = (c / 3, c % 3);
        let own = per_face[f].0;
        let w = welded[tris[f][k]] as usize;
        let mut sum = Vec3::ZERO;
        if let Some(normals) = distinct.get(&w) {
            for &(normal, angle) in normals {
                if own.dot(normal) >= cos_crease {
                    sum += normal * angle;
                }
            }
        } else {
            for &(g, corner) in &around[start[w] as usize..start[w + 1] as usize] {
                let (normal, angles) = &per_face[g as usize];
                if own.dot(*normal) >= cos_crease {
                    sum += *normal * angles[corner as usize];
                }
            }
        }
        sum.try_normalize().unwrap_or(if own == Vec3::ZERO { Vec3::Y } else { own })
    });
    // Corners with the same position and normal share a vertex (a list per welded position).
    let mut mesh = MeshData::default();
    let mut head = vec![u32::MAX; welds];
    let mut next: Vec<u32> = Vec::new();
    for (c, n) in normals.iter().enumerate() {
        let v = tris[c / 3][c % 3];
        let w = welded[v] as usize;
        let bits = [n.x.to_bits(), n.y.to_bits(), n.z.to_bits()];
        let (uv, uv2, color) = (uvs.get(v).copied(), uvs2.get(v).copied(), colors.get(v).copied());
        let uv_bits = uv.map(|t| [t[0].to_bits(), t[1].to_bits()]);
        let uv2_bits = uv2.map(|t| [t[0].to_bits(), t[1].to_bits()]);
        let mut at = head[w];
        while at != u32::MAX {
            let e = &mesh.vertices[at as usize];
            let same_uv = uv_bits.is_none_or(|b| mesh.uvs[at as usize].map(f32::to_bits) == b)
                && uv2_bits.is_none_or(|b| mesh.uvs2[at as usize].map(f32::to_bits) == b);
            let same_color = color.is_none_or(|c| mesh.colors[at as usize] == c);
            if [e[3].to_bits(), e[4].to_bits(), e[5].to_bits()] == bits && same_uv && same_color {
                break;
            }
            at = next[at as usize];
        }
        if at == u32::MAX {
            let p = positions[v];
            at = mesh.vertices.len() as u32;
            mesh.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
            mesh.uvs.extend(uv);
            mesh.uvs2.extend(uv2);
            mesh.colors.extend(color);
            next.push(head[w]);
            head[w] = at;
        }
        mesh.indices.push(at);
    }
    mesh
}

/// The crease angle for a mesh whose file has no normals, chosen from its shape: where the
/// median angle between neighbouring faces (positions welded by value) lies between
/// [`COARSE_MEDIAN_DEG`] and `mesh::DEFAULT_CREASE_DEG`, the mesh is a curved surface sampled
/// coarsely by its triangles — a low-resolution scan or sculpt, whose facets and seams the
/// default creases would show — and every edge is smooth (what Blender's Shade Smooth and
/// MeshLab show); else `DEFAULT_CREASE_DEG`'s creases: a CAD part (about 0 between the
/// triangles of its flat faces), a faceted model (every edge sharp), and finely sampled scans,
/// whose contour lines speckle on their noise when every edge is smooth (tests/contour_scans.rs
/// measured Nefertiti's bust at 6 % of its line pixels in specks, against under 2 %).
pub fn auto_crease_deg(positions: &[Vec3], indices: &[u32]) -> f64 {
    let median = median_dihedral_deg(positions, indices);
    let default = super::mesh::DEFAULT_CREASE_DEG;
    if (COARSE_MEDIAN_DEG..default).contains(&median) {
        180.0
    } else {
        default
    }
}

/// From this median angle between neighbouring faces up, a curved mesh is coarse enough for its
/// creased normals to show facets (the cow scan's is 10.7°; the Stanford bunny's and Nefertiti's,
/// finely sampled, about 4°).
pub const COARSE_MEDIAN_DEG: f64 = 8.0;

/// One id per distinct position (by its bits), from a sort rather than a hash map, and how
/// many there are.
fn weld_by_value(positions: &[Vec3]) -> (Vec<u32>, usize) {
    let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&i| key(&positions[i as usize]));
    let mut welded = vec![0u32; positions.len()];
    let mut welds = 0u32;
    for (j, &i) in order.iter().enumerate() {
        if j > 0 && key(&positions[i as usize]) != key(&positions[order[j - 1] as usize]) {
            welds += 1;
        }
        welded[i as usize] = welds;
    }
    let count = if positions.is_empty() { 0 } else { welds as usize + 1 };
    (welded, count)
}

/// The median angle (degrees) between the two faces of each edge two faces share, positions
/// welded by value; 0 for a mesh without such edges. O(n log n).
pub fn median_dihedral_deg(positions: &[Vec3], indices: &[u32]) -> f64 {
    let (welded, count) = weld_by_value(positions);
    let mut distinct = vec![Vec3::ZERO; count];
    for (p, &w) in positions.iter().zip(&welded) {
        distinct[w as usize] = *p;
    }
    let tris: Vec<[u32; 3]> = indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]].map(|i| welded[i as usize])).collect();
    let mut angles = super::edges::dihedral_angles(&distinct, &tris);
    super::edges::median(&mut angles) as f64
}

/// Corners around one position above which its faces' normals are summed per distinct normal.
const MANY_CORNERS: u32 = 64;

/// The distinct face normals (by bits) of the corners `around` a position, each with the sum
/// of its corners' angles.
fn distinct_normals(around: &[(u32, u8)], per_face: &[(Vec3, [f32; 3])]) -> Vec<(Vec3, f32)> {
    let mut sums: std::collections::HashMap<[u32; 3], (Vec3, f32)> = Default::default();
    for &(g, corner) in around {
        let (normal, angles) = &per_face[g as usize];
        let entry = sums.entry(normal.to_array().map(f32::to_bits)).or_insert((*normal, 0.0));
        entry.1 += angles[corner as usize];
    }
    sums.into_values().collect()
}

/// `f` over `items` on every core, in order.
fn parallel_map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync) -> Vec<U> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(8);
    if threads == 1 || items.len() < 10_000 {
        return items.iter().map(&f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        let parts: Vec<_> = items.chunks(chunk).map(|c| s.spawn(|| c.iter().map(&f).collect::<Vec<U>>())).collect();
        parts.into_iter().flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
    })
}
