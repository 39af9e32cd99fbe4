//! The sheen lobe's directional albedo, E(cos theta_v, roughness): the energy the Charlie sheen
//! lobe of colour 1 reflects, integrated on the CPU here. KHR_materials_sheen scales the base
//! by `1 - max(sheen colour) * E` so the layers together conserve energy; the layered shader
//! reads it from a small table made from [`sheen_albedo`] (`glsl/forward_layered.frag`).

use std::f32::consts::PI;

/// Table size per axis (cos theta_v and sheen roughness, both over [0, 1], texel centres).
pub const SHEEN_LUT_SIZE: u32 = 32;

/// The Charlie distribution (Estevez and Kulla 2017), as `d_charlie` in layered_brdf.glsl.
pub fn d_charlie(sheen_roughness: f32, n_dot_h: f32) -> f32 {
    let alpha = sheen_roughness.max(1e-6).powi(2);
    let inv_r = 1.0 / alpha;
    let sin2h = (1.0 - n_dot_h * n_dot_h).max(0.0);
    (2.0 + inv_r) * sin2h.powf(inv_r * 0.5) / (2.0 * PI)
}

fn lambda_helper(x: f32, alpha: f32) -> f32 {
    let t = (1.0 - alpha).powi(2);
    let mix = |a: f32, b: f32| a + (b - a) * t;
    let (a, b, c) = (mix(21.5473, 25.3245), mix(3.82987, 3.32435), mix(0.19823, 0.16801));
    let (d, e) = (mix(-1.97760, -1.27393), mix(-4.32054, -4.85967));
    a / (1.0 + b * x.powf(c)) + d * x + e
}

fn lambda(cos_theta: f32, alpha: f32) -> f32 {
    if cos_theta.abs() < 0.5 {
        lambda_helper(cos_theta, alpha).exp()
    } else {
        (2.0 * lambda_helper(0.5, alpha) - lambda_helper(1.0 - cos_theta, alpha)).exp()
    }
}

/// The sheen visibility term, as `v_sheen` in layered_brdf.glsl.
pub fn v_sheen(n_dot_l: f32, n_dot_v: f32, sheen_roughness: f32) -> f32 {
    let alpha = sheen_roughness.max(1e-6).powi(2);
    (1.0 / ((1.0 + lambda(n_dot_v, alpha) + lambda(n_dot_l, alpha)) * (4.0 * n_dot_v * n_dot_l))).clamp(0.0, 1.0)
}

/// E(mu_v, roughness) = integral over the hemisphere of D_charlie V_sheen cos theta_l, by a
/// midpoint rule in (cos theta_l, phi): 64 x 64 samples, converged to ~1e-3.
pub fn sheen_albedo(n_dot_v: f32, sheen_roughness: f32) -> f32 {
    let n_dot_v = n_dot_v.clamp(1e-4, 1.0);
    let v = [(1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v];
    let (steps_mu, steps_phi) = (64, 64);
    let mut sum = 0.0;
    for i in 0..steps_mu {
        let mu = (i as f32 + 0.5) / steps_mu as f32;
        let sin = (1.0 - mu * mu).sqrt();
        for j in 0..steps_phi {
            let phi = (j as f32 + 0.5) / steps_phi as f32 * 2.0 * PI;
            let l = [sin * phi.cos(), sin * phi.sin(), mu];
            let h = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
            let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let n_dot_h = h[2] / len;
            sum += d_charlie(sheen_roughness, n_dot_h) * v_sheen(mu, n_dot_v, sheen_roughness) * mu;
        }
    }
    // d(omega) = d(mu) d(phi): each sample covers (1 / steps_mu) x (2 pi / steps_phi).
    sum * (2.0 * PI) / (steps_mu * steps_phi) as f32
}

/// The table's RGBA8 texels, row by row (rows: roughness; columns: cos theta_v), E in red.
/// Integrated once per process (~0.1 s on the build machine) and shared by every renderer.
pub fn sheen_lut_texels() -> &'static [u8] {
    static TEXELS: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    TEXELS.get_or_init(integrate_table)
}

fn integrate_table() -> Vec<u8> {
    let n = SHEEN_LUT_SIZE;
    let mut texels = Vec::with_capacity((n * n * 4) as usize);
    for row in 0..n {
        let roughness = (row as f32 + 0.5) / n as f32;
        for column in 0..n {
            let mu = (column as f32 + 0.5) / n as f32;
            let e = (sheen_albedo(mu, roughness).clamp(0.0, 1.0) * 255.0).round() as u8;
            texels.extend_from_slice(&[e, e, e, 255]);
        }
    }
    texels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_charlie_distribution_is_normalised_over_projected_half_vectors() {
        // A microfacet distribution integrates to 1 over the hemisphere as D(h) (n.h) dh.
        for roughness in [0.3f32, 0.6, 1.0] {
            let steps = 4000;
            let integral: f32 = (0..steps)
                .map(|i| {
                    let mu = (i as f32 + 0.5) / steps as f32;
                    d_charlie(roughness, mu) * mu * 2.0 * PI / steps as f32
                })
                .sum();
            assert!((integral - 1.0).abs() < 0.01, "roughness {roughness}: {integral}");
        }
    }

    #[test]
    fn the_albedo_is_a_fraction_that_grows_with_roughness_at_normal_incidence() {
        let smooth = sheen_albedo(1.0, 0.2);
        let rough = sheen_albedo(1.0, 1.0);
        assert!((0.0..1.0).contains(&smooth) && (0.0..1.0).contains(&rough), "{smooth} {rough}");
        assert!(rough > smooth, "rough sheen scatters more: {rough} vs {smooth}");
        let texels = sheen_lut_texels();
        assert_eq!(texels.len(), (SHEEN_LUT_SIZE * SHEEN_LUT_SIZE * 4) as usize);
    }
}
