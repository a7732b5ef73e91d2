//! OBJ faces to triangles: a triangle as it is, a convex polygon as a fan (after an O(n)
//! check), any other by ear clipping (Eberly, "Triangulation by Ear Clipping", 2002; reflex
//! corners found through a grid, as Mapbox's earcut does) in the polygon's own plane, so a
//! concave face keeps its shape.

use glam::{Vec2, Vec3};

/// Triangles of the faces in `indices`, face `k` having `arities[k]` corners (`arities`
/// empty: every face a triangle, as tobj reports it).
pub fn triangulate(positions: &[Vec3], indices: &[u32], arities: &[u32]) -> Vec<u32> {
    if arities.is_empty() {
        return indices.to_vec();
    }
    let mut out = Vec::with_capacity(indices.len() * 3);
    let mut at = 0usize;
    for &n in arities {
        let face = &indices[at.min(indices.len())..(at + n as usize).min(indices.len())];
        at += n as usize;
        face_triangles(positions, face, &mut out);
    }
    out
}

fn face_triangles(positions: &[Vec3], face: &[u32], out: &mut Vec<u32>) {
    let n = face.len();
    if n < 3 {
        return;
    }
    let point = |i: u32| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO);
    if n == 3 {
        out.extend_from_slice(face);
        return;
    }
    let flat = projected(face.iter().map(|&i| point(i)));
    if convex(&flat) {
        for k in 1..n - 1 {
            out.extend_from_slice(&[face[0], face[k], face[k + 1]]);
        }
        return;
    }
    for [a, b, c] in ear_clip(&flat) {
        out.extend_from_slice(&[face[a], face[b], face[c]]);
    }
}

/// The corners in the plane most nearly the polygon's (Newell's normal: its largest axis
/// dropped), turned counter-clockwise.
fn projected(points: impl Iterator<Item = Vec3> + Clone) -> Vec<Vec2> {
    let pts: Vec<Vec3> = points.collect();
    let mut normal = Vec3::ZERO;
    for (k, p) in pts.iter().enumerate() {
        let q = pts[(k + 1) % pts.len()];
        normal += Vec3::new((p.y - q.y) * (p.z + q.z), (p.z - q.z) * (p.x + q.x), (p.x - q.x) * (p.y + q.y));
    }
    let a = normal.abs();
    let (drop, sign) = if a.x >= a.y && a.x >= a.z {
        (0, normal.x)
    } else if a.y >= a.z {
        (1, normal.y)
    } else {
        (2, normal.z)
    };
    pts.iter()
        .map(|p| {
            let v = match drop {
                0 => Vec2::new(p.y, p.z),
                1 => Vec2::new(p.z, p.x),
                _ => Vec2::new(p.x, p.y),
            };
            if sign < 0.0 {
                Vec2::new(v.y, v.x)
            } else {
                v
            }
        })
        .collect()
}

fn cross(o: Vec2, a: Vec2, b: Vec2) -> f32 {
    (a - o).perp_dot(b - o)
}

/// A turn back by less than this (the sine of its angle) is taken as straight: a finely
/// divided circle written with a few digits wobbles by that much.
const STRAIGHT: f32 = 1e-2;

/// Every turn counter-clockwise (or straight) and the corners going once around.
fn convex(p: &[Vec2]) -> bool {
    let n = p.len();
    let mut angle = 0.0f64;
    for k in 0..n {
        let (a, b, c) = (p[k], p[(k + 1) % n], p[(k + 2) % n]);
        let (u, v) = (b - a, c - b);
        if u.perp_dot(v) < -STRAIGHT * u.length() * v.length() {
            return false;
        }
        angle += (u.perp_dot(v) as f64).atan2(u.dot(v) as f64);
    }
    (angle - std::f64::consts::TAU).abs() < 1e-3
}

/// Ear clipping of a counter-clockwise simple polygon: each ear (a convex corner whose
/// triangle holds no reflex corner) is cut off in turn. Only reflex corners are tested for
/// containment, found through a uniform grid over the polygon (earcut's idea; it hashes by
/// z-order) so an ear's test reads the few near its triangle, and a cut updates only the two
/// corners beside it: O(n) for a wobbly circle whose rounding makes half its corners reflex,
/// where testing every reflex corner was O(n·r). A polygon left with no ear
/// (self-intersecting) is fanned from its first remaining corner.
fn ear_clip(p: &[Vec2]) -> Vec<[usize; 3]> {
    let n = p.len();
    let mut prev: Vec<usize> = (0..n).map(|k| (k + n - 1) % n).collect();
    let mut next: Vec<usize> = (0..n).map(|k| (k + 1) % n).collect();
    let reflex_at = |k: usize, prev: &[usize], next: &[usize]| cross(p[prev[k]], p[k], p[next[k]]) < 0.0;
    let mut reflex: Vec<bool> = (0..n).map(|k| reflex_at(k, &prev, &next)).collect();
    let grid = Grid::new(p, (0..n).filter(|&k| reflex[k]));
    let mut tris = Vec::with_capacity(n - 2);
    let (mut left, mut k, mut since_cut) = (n, 0usize, 0usize);
    while left > 3 {
        let (a, c) = (prev[k], next[k]);
        let ear = !reflex[k]
            && grid.none_in(p[a], p[k], p[c], |r| {
                reflex[r] && r != a && r != c && r != k && inside(p[r], p[a], p[k], p[c])
            });
        if ear {
            tris.push([a, k, c]);
            next[a] = c;
            prev[c] = a;
            left -= 1;
            // A cut turns its neighbours at most from reflex to convex: only theirs change.
            reflex[k] = false;
            reflex[a] = reflex[a] && reflex_at(a, &prev, &next);
            reflex[c] = reflex[c] && reflex_at(c, &prev, &next);
            since_cut = 0;
            k = c;
        } else {
            since_cut += 1;
            k = next[k];
            if since_cut > left {
                break; // no ear: not a simple polygon
            }
        }
    }
    let start = k;
    let mut b = next[start];
    while next[b] != start && tris.len() < n - 2 {
        tris.push([start, b, next[b]]);
        b = next[b];
    }
    tris
}

/// The reflex corners in a uniform grid over the polygon's bounds, about one per cell.
struct Grid {
    origin: Vec2,
    cell: Vec2,
    side: usize,
    cells: Vec<Vec<usize>>,
}

impl Grid {
    fn new(p: &[Vec2], corners: impl Iterator<Item = usize> + Clone) -> Self {
        let (lo, hi) = p.iter().fold((Vec2::MAX, Vec2::MIN), |(lo, hi), q| (lo.min(*q), hi.max(*q)));
        let side = ((corners.clone().count() as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let cell = ((hi - lo) / side as f32).max(Vec2::splat(f32::MIN_POSITIVE));
        let mut grid = Grid { origin: lo, cell, side, cells: vec![Vec::new(); side * side] };
        for k in corners {
            let (x, y) = grid.cell_of(p[k]);
            grid.cells[y * side + x].push(k);
        }
        grid
    }

    fn cell_of(&self, q: Vec2) -> (usize, usize) {
        let c = ((q - self.origin) / self.cell).floor();
        let clamp = |v: f32| (v.max(0.0) as usize).min(self.side - 1);
        (clamp(c.x), clamp(c.y))
    }

    /// Whether no corner in the cells the triangle's bounds reach satisfies `hit`.
    fn none_in(&self, a: Vec2, b: Vec2, c: Vec2, hit: impl Fn(usize) -> bool) -> bool {
        let (x0, y0) = self.cell_of(a.min(b).min(c));
        let (x1, y1) = self.cell_of(a.max(b).max(c));
        (y0..=y1).all(|y| (x0..=x1).all(|x| !self.cells[y * self.side + x].iter().any(|&r| hit(r))))
    }
}

fn inside(q: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    cross(a, b, q) >= 0.0 && cross(b, c, q) >= 0.0 && cross(c, a, q) >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(p: &[Vec2], tris: &[[usize; 3]]) -> f32 {
        tris.iter().map(|&[a, b, c]| 0.5 * cross(p[a], p[b], p[c])).sum()
    }

    #[test]
    fn a_concave_face_keeps_its_area_and_a_convex_one_is_fanned() {
        // An L: area 3, a reflex corner at (1, 1).
        let l = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)].map(|(x, y)| Vec2::new(x, y));
        assert!(!convex(&l));
        let tris = ear_clip(&l);
        assert_eq!(tris.len(), 4);
        assert!((area(&l, &tris) - 3.0).abs() < 1e-6, "{tris:?}");
        assert!(tris.iter().all(|&[a, b, c]| cross(l[a], l[b], l[c]) > 0.0), "every triangle counter-clockwise");
        let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| Vec2::new(x, y));
        assert!(convex(&square));
    }

    /// A circle of 100,000 corners rounded to 6 decimals (as Blender writes OBJ) is not
    /// convex: ear clipping keeps its area, each triangle counter-clockwise.
    #[test]
    fn a_rounded_circle_is_clipped_whole() {
        let n = 100_000;
        let p: Vec<Vec2> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                let round = |v: f64| ((v * 1e6).round() / 1e6) as f32;
                Vec2::new(round(a.cos()), round(a.sin()))
            })
            .collect();
        assert!(!convex(&p), "the rounding makes it concave");
        let started = std::time::Instant::now();
        let tris = ear_clip(&p);
        eprintln!("{n} corners: {} triangles in {:.3} s", tris.len(), started.elapsed().as_secs_f64());
        assert_eq!(tris.len(), n - 2);
        assert!((area(&p, &tris) - std::f32::consts::PI).abs() < 1e-3, "area {}", area(&p, &tris));
        assert!(tris.iter().all(|&[a, b, c]| cross(p[a], p[b], p[c]) >= 0.0), "every triangle counter-clockwise");
    }

    #[test]
    fn faces_keep_their_winding_in_any_plane() {
        // The L in the plane x = 1, seen from -x (clockwise in y, z).
        let pos: Vec<Vec3> = [(0.0, 0.0), (0.0, 2.0), (1.0, 2.0), (1.0, 1.0), (2.0, 1.0), (2.0, 0.0)]
            .iter()
            .map(|&(y, z)| Vec3::new(1.0, y, z))
            .collect();
        let idx: Vec<u32> = (0..6).collect();
        let tris = triangulate(&pos, &idx, &[6]);
        assert_eq!(tris.len(), 12);
        let newell = |t: &[u32]| {
            let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
            (b - a).cross(c - a)
        };
        assert!(tris.chunks_exact(3).all(|t| newell(t).x < 0.0), "the face's own orientation: {tris:?}");
    }
}
