//! Level of detail by screen-space error: tessellate a sphere no finer than its projected size needs.

/// Projected radius in pixels of a sphere of radius `r` at distance `d` from the eye, with vertical
/// field of view `fov_y` (radians) and a viewport `height_px` tall: (H/2)·(r/√(d² − r²))/tan(φ/2).
/// Infinite when the eye is inside the sphere.
pub fn projected_radius_px(r: f64, d: f64, fov_y: f64, height_px: f64) -> f64 {
    let under = d * d - r * r;
    if under <= 0.0 {
        return f64::INFINITY;
    }
    height_px * 0.5 * (r / under.sqrt()) / (fov_y * 0.5).tan()
}

/// The fewest sides N of an inscribed polygon whose silhouette error ρ(1 − cos(π/N)) is at most
/// `max_error_px`, for a projected radius of ρ pixels.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN radius takes the coarsest mesh
pub fn min_sides(rho: f64, max_error_px: f64) -> u32 {
    if !(rho > max_error_px) {
        return 3;
    }
    let n = std::f64::consts::PI / (1.0 - max_error_px / rho).acos();
    (n.ceil() as u32).max(3)
}

/// Slices and stacks of a UV sphere for a projected radius: slices >= N, stacks >= N/2,
/// clamped to [8, 256] slices. Slices are rounded up to a multiple of 4 so tiny camera moves
/// do not change the mesh every frame.
pub fn sphere_tessellation(rho: f64) -> (u32, u32) {
    let n = if rho.is_finite() { min_sides(rho, 0.5) } else { 256 };
    let slices = n.div_ceil(4) * 4;
    let slices = slices.clamp(8, 256);
    (slices, (slices / 2).max(4))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_table() {
        // ρ → the fewest sides N with ρ(1 − cos(π/N)) <= 0.5 px, i.e. N = ⌈π / acos(1 − 0.5/ρ)⌉.
        for (rho, n) in [(10.0, 10), (25.0, 16), (50.0, 23), (100.0, 32), (200.0, 45), (400.0, 63), (1000.0, 100)] {
            assert_eq!(min_sides(rho, 0.5), n, "rho {rho}");
        }
    }

    #[test]
    fn error_bound_holds() {
        for rho in [3.0, 17.0, 80.0, 333.0, 2000.0] {
            let (slices, stacks) = sphere_tessellation(rho);
            let err = rho * (1.0 - (std::f64::consts::PI / slices as f64).cos());
            assert!(err <= 0.5 + 1e-9 || slices == 256, "{rho} {slices}");
            assert!(stacks * 2 >= slices);
        }
    }
}
