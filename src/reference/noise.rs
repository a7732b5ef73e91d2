//! Ken Perlin's Improved Noise (2002) in f64, exactly his reference implementation.

use crate::common::noise_table::PERMUTATION;

fn p(i: i64) -> i64 {
    PERMUTATION[(i & 255) as usize] as i64
}

fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

fn grad(hash: i64, x: f64, y: f64, z: f64) -> f64 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// Improved noise at (x, y, z); 0 at every integer lattice point, period 256.
pub fn perlin_noise(x: f64, y: f64, z: f64) -> f64 {
    let (fx, fy, fz) = (x.floor(), y.floor(), z.floor());
    let (xi, yi, zi) = ((fx as i64) & 255, (fy as i64) & 255, (fz as i64) & 255);
    let (x, y, z) = (x - fx, y - fy, z - fz);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = p(xi) + yi;
    let aa = p(a) + zi;
    let ab = p(a + 1) + zi;
    let b = p(xi + 1) + yi;
    let ba = p(b) + zi;
    let bb = p(b + 1) + zi;
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(p(aa), x, y, z), grad(p(ba), x - 1.0, y, z)),
            lerp(u, grad(p(ab), x, y - 1.0, z), grad(p(bb), x - 1.0, y - 1.0, z)),
        ),
        lerp(
            v,
            lerp(u, grad(p(aa + 1), x, y, z - 1.0), grad(p(ba + 1), x - 1.0, y, z - 1.0)),
            lerp(u, grad(p(ab + 1), x, y - 1.0, z - 1.0), grad(p(bb + 1), x - 1.0, y - 1.0, z - 1.0)),
        ),
    )
}

/// The gradient vector of Perlin's `grad(hash, x, y, z)`: grad = g · (x, y, z).
fn grad_vector(hash: i64) -> [f64; 3] {
    let h = hash & 15;
    let (su, sv) = (if h & 1 == 0 { 1.0 } else { -1.0 }, if h & 2 == 0 { 1.0 } else { -1.0 });
    let mut g = [0.0; 3];
    g[if h < 8 { 0 } else { 1 }] += su;
    g[if h < 4 {
        1
    } else if h == 12 || h == 14 {
        0
    } else {
        2
    }] += sv;
    g
}

/// Improved noise and its analytic gradient at (x, y, z), as the trilinear blend of the eight
/// corners' gradient ramps (weights from the quintic fade, whose derivative is 30 t²(t − 1)²).
/// The value equals [`perlin_noise`] up to rounding; shaders-glsl/include/noise.glsl's
/// `perlin_noise_grad` mirrors it (the particles' curl-noise wind).
pub fn perlin_noise_grad(x: f64, y: f64, z: f64) -> (f64, [f64; 3]) {
    let f = [x.floor(), y.floor(), z.floor()];
    let cell = f.map(|v| (v as i64) & 255);
    let t = [x - f[0], y - f[1], z - f[2]];
    let u = t.map(fade);
    let du = t.map(|t| 30.0 * t * t * (t - 1.0) * (t - 1.0));
    let a = p(cell[0]) + cell[1];
    let b = p(cell[0] + 1) + cell[1];
    // Corner (i, j, k) of the cell: its hash as in perlin_noise.
    let hash = |i: usize, j: usize, k: usize| {
        let row = if i == 0 { a } else { b } + j as i64;
        p(p(row) + cell[2] + k as i64)
    };
    let (mut value, mut gradient) = (0.0, [0.0; 3]);
    for corner in 0..8 {
        let c = [corner & 1, (corner >> 1) & 1, corner >> 2];
        let g = grad_vector(hash(c[0], c[1], c[2]));
        let d = [t[0] - c[0] as f64, t[1] - c[1] as f64, t[2] - c[2] as f64];
        let ramp = g[0] * d[0] + g[1] * d[1] + g[2] * d[2];
        let w = |i: usize| if c[i] == 1 { u[i] } else { 1.0 - u[i] };
        let dw = |i: usize| if c[i] == 1 { du[i] } else { -du[i] };
        let weight = w(0) * w(1) * w(2);
        value += weight * ramp;
        let dweight = [dw(0) * w(1) * w(2), w(0) * dw(1) * w(2), w(0) * w(1) * dw(2)];
        for i in 0..3 {
            gradient[i] += weight * g[i] + ramp * dweight[i];
        }
    }
    (value, gradient)
}

/// The mean of |noise| over space: what band-limited turbulence puts in place of an octave
/// too fine for the pixel (shaders-glsl/include/noise.glsl's `MEAN_ABS_NOISE`).
pub const MEAN_ABS_NOISE: f64 = 0.2204;

/// Perlin (1985) turbulence: Σ |noise(2^i p)| / 2^i over `octaves` octaves.
pub fn turbulence(x: f64, y: f64, z: f64, octaves: u32) -> f64 {
    let (mut sum, mut amplitude, mut scale) = (0.0, 1.0, 1.0);
    for _ in 0..octaves {
        sum += perlin_noise(x * scale, y * scale, z * scale).abs() * amplitude;
        scale *= 2.0;
        amplitude *= 0.5;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_abs_noise_is_measured() {
        // 10^6 points from a fixed LCG over a 256^3 region (the noise's period).
        let mut seed: u64 = 99;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 256.0
        };
        let n = 1_000_000;
        let mean = (0..n).map(|_| perlin_noise(next(), next(), next()).abs()).sum::<f64>() / n as f64;
        assert!((mean - MEAN_ABS_NOISE).abs() < 1e-3, "E|noise| = {mean}");
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is the point Perlin's reference code prints, not π
    fn perlins_reference_value() {
        assert_eq!(perlin_noise(3.14, 42.0, 7.0), 0.13691995878400012);
    }

    #[test]
    fn lattice_points_are_zero_and_period_is_256() {
        for (x, y, z) in [(0.0, 0.0, 0.0), (1.0, 2.0, 3.0), (-5.0, 17.0, 200.0)] {
            assert_eq!(perlin_noise(x, y, z), 0.0);
        }
        for (x, y, z) in [(0.3, 0.7, 0.2), (-1.25, 3.5, 9.75), (10.1, -20.2, 30.3)] {
            let a = perlin_noise(x, y, z);
            let b = perlin_noise(x + 256.0, y - 256.0, z + 512.0);
            assert!((a - b).abs() < 1e-12, "{a} {b}");
            assert!(a.abs() <= 1.0);
        }
    }

    #[test]
    fn the_gradient_matches_the_noise_and_its_differences() {
        for (x, y, z) in [(0.3, 0.7, 0.2), (-1.25, 3.5, 9.75), (10.1, -20.2, 30.3), (3.3, 42.5, 7.9)] {
            let (v, g) = perlin_noise_grad(x, y, z);
            assert!((v - perlin_noise(x, y, z)).abs() < 1e-12);
            let h = 1e-6;
            let fd = [
                (perlin_noise(x + h, y, z) - perlin_noise(x - h, y, z)) / (2.0 * h),
                (perlin_noise(x, y + h, z) - perlin_noise(x, y - h, z)) / (2.0 * h),
                (perlin_noise(x, y, z + h) - perlin_noise(x, y, z - h)) / (2.0 * h),
            ];
            for i in 0..3 {
                assert!((g[i] - fd[i]).abs() < 1e-6, "{g:?} {fd:?}");
            }
        }
    }

    #[test]
    fn varies_in_z_too() {
        // Perlin's reference point has integer z; make sure z matters.
        let a = perlin_noise(0.3, 0.6, 0.2);
        let b = perlin_noise(0.3, 0.6, 0.7);
        assert!((a - b).abs() > 1e-3, "{a} {b}");
    }
}
