//! The GPU's improved noise equals the f64 reference within 1e-6.

// 3.14 below is the point Perlin's reference code prints its value at, not an approximation of π.
#![allow(clippy::approx_constant)]

mod common;

use illum::reference::noise::{perlin_noise, turbulence};

fn points() -> Vec<[f32; 3]> {
    // A deterministic spread: small coordinates, negatives, non-integer z, near-lattice points
    // and a far point that wraps the 256 period.
    let mut pts =
        vec![[3.14, 42.0, 7.0], [0.5, 0.5, 0.25], [-1.75, 2.125, -3.5], [255.9, 0.1, 17.3], [1000.25, -300.5, 77.75]];
    let mut s: u32 = 12345;
    let mut next = || {
        s = s.wrapping_mul(1664525).wrapping_add(1013904223);
        (s >> 8) as f32 / (1 << 24) as f32
    };
    for _ in 0..4000 {
        pts.push([next() * 40.0 - 20.0, next() * 40.0 - 20.0, next() * 40.0 - 20.0]);
    }
    pts
}

#[test]
fn gpu_noise_matches_reference() {
    let Some(h) = common::headless(16, 16) else { return };
    let pts = points();
    for octaves in [0u32, 1, 4, 8] {
        let gpu = illum::render::noise_probe::evaluate(&h.device, &pts, octaves).expect("noise probe");
        let mut worst = 0.0f64;
        for (p, &g) in pts.iter().zip(&gpu) {
            let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
            let r = if octaves == 0 { perlin_noise(x, y, z) } else { turbulence(x, y, z, octaves) };
            worst = worst.max((g as f64 - r).abs());
        }
        eprintln!("octaves {octaves}: max |gpu - reference| = {worst:.3e} over {} points", pts.len());
        assert!(worst <= 1e-6, "octaves {octaves}: max error {worst}");
    }
    assert!((gpu_at(&h, [3.14, 42.0, 7.0]) - 0.13691995878400012).abs() < 1e-6);
    common::finish(h);
}

fn gpu_at(h: &illum::render::headless::Headless, p: [f32; 3]) -> f64 {
    illum::render::noise_probe::evaluate(&h.device, &[p], 0).expect("noise probe")[0] as f64
}
