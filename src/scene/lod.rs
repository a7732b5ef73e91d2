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

/// Silhouette error bound, in pixels, of a UV sphere of `slices` × `stacks` at a projected
/// radius of ρ pixels. Each face is inscribed and cyclic (an isosceles trapezoid, or a
/// triangle at a pole), so its split triangles lie inside the spherical cap of its corners'
/// circle, whose angular radius is at most α = ½·√(Δφ² + Δθ²) (the equator's quads; Δφ =
/// 2π/slices, Δθ = π/stacks). The mesh lies at most 1 − cos α inside the unit sphere: that
/// times ρ. For stacks = slices/2, α = √2·π/slices, about twice an inscribed polygon's
/// sagitta 1 − cos(π/slices), which is not the bound for this mesh.
pub fn uv_sphere_error_px(rho: f64, slices: u32, stacks: u32) -> f64 {
    let d_phi = std::f64::consts::TAU / slices.max(3) as f64;
    let d_theta = std::f64::consts::PI / stacks.max(2) as f64;
    rho * (1.0 - (0.5 * (d_phi * d_phi + d_theta * d_theta).sqrt()).cos())
}

/// Slices and stacks of a UV sphere for a projected radius ρ: the fewest slices (stacks =
/// slices/2) with [`uv_sphere_error_px`] ≤ 0.5, i.e. slices ≥ √2·π / acos(1 − 0.5/ρ), rounded
/// up to a multiple of 4 (so tiny camera moves do not re-mesh) and clamped to [8, 256].
#[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN radius takes the finest mesh
pub fn sphere_tessellation(rho: f64) -> (u32, u32) {
    let n = if !(rho < f64::INFINITY) {
        256
    } else if rho <= 0.5 {
        8
    } else {
        let alpha = (1.0 - 0.5 / rho).acos();
        (std::f64::consts::SQRT_2 * std::f64::consts::PI / alpha).ceil().min(256.0) as u32
    };
    let slices = n.div_ceil(4) * 4;
    let slices = slices.clamp(8, 256);
    (slices, slices / 2)
}

/// Projected radius in pixels of a sphere node (its largest world scale applied), or with
/// `centre`, of the object-space sphere (`centre`, `radius`) under `world`.
pub fn bounds_radius_px(
    world: &glam::DMat4,
    centre: glam::DVec3,
    radius: f64,
    camera: &crate::scene::camera::Camera,
    height_px: f64,
) -> f64 {
    let distance = (world.transform_point3(centre) - camera.eye).length();
    let radius = radius * crate::scene::bounds::largest_scale(world);
    projected_radius_px(radius, distance, camera.fov_y_deg.to_radians(), height_px)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_holds_for_the_chosen_mesh() {
        for rho in [0.3, 3.0, 17.0, 57.0, 80.0, 333.0, 2000.0, 3000.0] {
            let (slices, stacks) = sphere_tessellation(rho);
            assert_eq!(stacks * 2, slices);
            assert!(uv_sphere_error_px(rho, slices, stacks) <= 0.5 + 1e-9, "{rho} {slices}");
            // Not finer than needed: four fewer slices break the bound (above the minimum).
            if slices > 8 {
                assert!(uv_sphere_error_px(rho, slices - 4, stacks - 2) > 0.5, "{rho} {slices}");
            }
        }
        assert_eq!(sphere_tessellation(f64::INFINITY), (256, 128));
        assert_eq!(sphere_tessellation(f64::NAN), (256, 128));
    }

    #[test]
    fn a_uv_sphere_dips_twice_as_deep_as_its_equator_polygon() {
        // 16 x 8: the 16-gon's sagitta bound (0.0192 of the radius) is half the mesh's (0.0383).
        let mesh = uv_sphere_error_px(1.0, 16, 8);
        let polygon = 1.0 - (std::f64::consts::PI / 16.0).cos();
        assert!((mesh / polygon - 2.0).abs() < 0.01, "{mesh} {polygon}");
    }

    #[test]
    fn projected_radius() {
        // A unit sphere 10 units away, 90° fov, 200 px tall: 100 / sqrt(99) px.
        let rho = projected_radius_px(1.0, 10.0, std::f64::consts::FRAC_PI_2, 200.0);
        assert!((rho - 100.0 / 99f64.sqrt()).abs() < 1e-9);
        assert_eq!(projected_radius_px(2.0, 1.0, 1.0, 100.0), f64::INFINITY);
    }
}
