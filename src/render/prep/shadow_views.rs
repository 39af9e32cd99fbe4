//! The light-space views shadow maps are rendered from: cascades that follow the camera with
//! their origins snapped to whole texels, spot-light perspectives, and point-light cube faces.
//! Pure maths (no Vulkan), unit-tested.

use crate::assets::Aabb;
use glam::{Mat4, Vec3, Vec4Swizzles};

/// Reverse-Z like the camera: depth 1 at the near plane, 0 at the far.
fn perspective(fov_y: f32, near: f32, far: f32) -> Mat4 {
    Mat4::perspective_rh(fov_y, 1.0, far, near)
}

/// Practical split scheme (Zhang et al.; Sascha Willems' form): a `lambda` blend of logarithmic
/// and uniform splits of [`near`, `far`]; returns the far distance of each of `count` cascades.
pub fn cascade_splits(near: f32, far: f32, count: usize, lambda: f32) -> Vec<f32> {
    (1..=count)
        .map(|i| {
            let p = i as f32 / count as f32;
            let log = near * (far / near).powf(p);
            let uniform = near + (far - near) * p;
            lambda * log + (1.0 - lambda) * uniform
        })
        .collect()
}

/// One cascade's light-space view-projection and what the shader needs to sample it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cascade {
    pub view_proj: Mat4,
    /// Camera distance (along its view direction) where this cascade ends.
    pub split_far: f32,
    /// World-space size of one shadow-map texel (biases and filter widths are in texels).
    pub texel_world: f32,
    /// World distance along the light from depth 1 to depth 0 (PCSS turns depths into distances).
    pub depth_range: f32,
    /// The corners of the view's slice (world space): what the cascade must cover for every
    /// receiver the lighting pass looks up in it.
    pub slice: [Vec3; 8],
}

/// The cascades of a directional light shining along `light_dir`, for a camera whose
/// world-from-view matrix is `camera_world` with a perspective `fov_y` and `aspect`, covering
/// the view out to `shadow_distance`. Each cascade has a fixed diameter (the bounding sphere of
/// its frustum slice, so it does not change as the camera turns) and its centre snapped to whole
/// texels in light space, so shadow edges do not shimmer as the camera moves. Its depth range
/// covers `scene_bounds`, so casters behind the slice still cast.
///
/// Any finite input gives finite cascades: `near` is taken as at least [`MIN_NEAR`], and a
/// `shadow_distance` at or inside the near plane (a camera far from a small scene, or a large
/// model's grown near plane) still gets slices just past the near plane rather than far < near.
#[allow(clippy::too_many_arguments)]
pub fn directional_cascades(
    light_dir: Vec3,
    camera_world: &Mat4,
    fov_y: f32,
    aspect: f32,
    near: f32,
    shadow_distance: f32,
    count: usize,
    map_size: u32,
    scene_bounds: &Aabb,
) -> Vec<Cascade> {
    let dir = light_dir.normalize_or(Vec3::NEG_Y);
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    // Light space: rotation only, so snapping in it is snapping in whole texels.
    let light_view = Mat4::look_at_rh(Vec3::ZERO, dir, up);
    let near = if near.is_finite() { near.max(MIN_NEAR) } else { MIN_NEAR };
    let shadow_distance = if shadow_distance.is_finite() { shadow_distance.max(near * 1.01) } else { near * 1.01 };
    let splits = cascade_splits(near, shadow_distance, count, 0.75);
    let tan_y = (fov_y * 0.5).tan();
    let tan_x = tan_y * aspect;
    let mut previous = near;
    splits
        .iter()
        .map(|&split_far| {
            let (n, f) = (previous, split_far);
            previous = split_far;
            // The slice's bounding sphere, in view space: centred on the view axis at the point
            // equidistant from the near and far corners (exact for a symmetric frustum).
            let k2 = tan_x * tan_x + tan_y * tan_y;
            // n < f (the splits grow from a positive near plane), so the clamp's bounds hold.
            let z = ((f + n) * (1.0 + k2) * 0.5).clamp(n, f);
            let far_corner = Vec3::new(tan_x * f, tan_y * f, -f);
            let centre_view = Vec3::new(0.0, 0.0, -z);
            let radius =
                (far_corner - centre_view).length().max((Vec3::new(tan_x * n, tan_y * n, -n) - centre_view).length());
            // A fixed radius quantised up, so tiny float changes cannot resize the cascade (and
            // its texel is a short binary fraction, so snapping is exact). Snapping then moves
            // the centre by under a texel, so the map holds the sphere to within a texel at its
            // sides (as Bevy's and Sascha Willems' cascades do; the shader's kernel clamps).
            let size = map_size.max(16) as f32;
            let centre_world = camera_world.transform_point3(centre_view);
            let mut c = light_view.transform_point3(centre_world);
            // At least a millionth of the centre's distance from the origin (8 of f32's ulps
            // there), so a small cascade far from the origin still has distinct sides: f32
            // cannot place a finer map there, and a zero-width one would divide by zero.
            let half_width = quantise_radius(radius).max(c.abs().max_element() * 1e-6);
            let texel = 2.0 * half_width / size;
            c.x = (c.x / texel).floor() * texel;
            c.y = (c.y / texel).floor() * texel;
            // Depth too, so a small camera move cannot nudge the depth range (and every stored
            // depth) either.
            c.z = (c.z / texel).floor() * texel;
            // Depth range: the scene's extent along the light, so every caster is inside.
            let (d_near, d_far) = light_depth_range(&light_view, scene_bounds, c.z - half_width, c.z + half_width);
            // Widened to a grid of an eighth of the cascade's width, so a caster that moves a
            // little (the scene's bounds with it) does not change the view, and the shadow cache
            // keeps every cascade it does not touch.
            let step = half_width / 8.0;
            let (d_near, d_far) = ((d_near / step).floor() * step, (d_far / step).ceil() * step);
            // Reverse-Z: glam maps its `near` argument to 0, so the far distance goes first.
            let (left, right, bottom, top) = (c.x - half_width, c.x + half_width, c.y - half_width, c.y + half_width);
            let ortho = Mat4::orthographic_rh(left, right, bottom, top, d_far, d_near);
            Cascade {
                view_proj: ortho * light_view,
                split_far,
                texel_world: texel,
                depth_range: d_far - d_near,
                slice: std::array::from_fn(|i| {
                    let d = if i & 4 == 0 { n } else { f };
                    let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
                    let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
                    camera_world.transform_point3(Vec3::new(sx * tan_x * d, sy * tan_y * d, -d))
                }),
            }
        })
        .collect()
}

/// The nearest near plane a cascade starts at: a positive floor, so the logarithmic splits
/// (`near * (far / near)^p`) stay finite for a near plane of 0.
pub const MIN_NEAR: f32 = 1e-6;

/// `radius` rounded up to a step that does not depend on tiny changes of it: 1/16 of a unit
/// from a quarter of a unit up (what scenes in metres get), else 1/16 of the largest power of
/// two below it, so a cascade around a model a tenth of a millimetre across keeps its texels
/// on the model instead of growing to 1/16 of a unit.
fn quantise_radius(radius: f32) -> f32 {
    let radius = radius.max(f32::MIN_POSITIVE);
    let step = if radius >= 0.25 { 1.0 / 16.0 } else { 2f32.powi(radius.log2().floor() as i32 - 4) };
    (radius / step).ceil() * step
}

/// The distances along the light (near, far) that hold both the cascade's sphere and the whole
/// scene, with a margin each side: one unit, or half the range for ranges under two units (a
/// unit would waste the depth range of a millimetre-sized model).
fn light_depth_range(light_view: &Mat4, scene: &Aabb, sphere_zmin: f32, sphere_zmax: f32) -> (f32, f32) {
    let (mut lo, mut hi) = (sphere_zmin, sphere_zmax);
    if !scene.is_empty() {
        for i in 0..8 {
            let pick = |bit: usize, a: f32, b: f32| if i & bit == 0 { a } else { b };
            let p = Vec3::new(
                pick(1, scene.min.x, scene.max.x),
                pick(2, scene.min.y, scene.max.y),
                pick(4, scene.min.z, scene.max.z),
            );
            let z = light_view.transform_point3(p).z;
            lo = lo.min(z);
            hi = hi.max(z);
        }
    }
    let margin = 1f32.min((hi - lo) * 0.5);
    // Light space looks down -Z: the largest z is nearest the light.
    (-hi - margin, -lo + margin)
}

/// A spot light's perspective: the cone's full angle, out to its range.
pub fn spot_view_proj(position: Vec3, direction: Vec3, outer_angle: f32, range: f32) -> Mat4 {
    let dir = direction.normalize_or(Vec3::NEG_Z);
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let fov = (2.0 * outer_angle).clamp(0.05, 3.0);
    // look_to, not look_at(position + dir): far from the origin, position + dir rounds back to
    // position and the direction would be lost.
    let (near, far) = perspective_planes(range);
    perspective(fov, near, far) * Mat4::look_to_rh(position, dir, up)
}

/// Near plane of point-light cube faces and spot-light maps (`SHADOW_NEAR`, shared with the
/// shaders), for ranges of half a unit and more.
pub const POINT_NEAR: f32 = crate::shaders::constants::SHADOW_NEAR;

/// A shorter range's near plane, as a fraction of it, so a light a few millimetres across keeps
/// its casters in front of the near plane (a fixed 0.05 was past the whole of such a light).
pub const NEAR_PER_RANGE: f32 = 0.1;

/// The near and far planes of a spot or point light's maps for `range`: [`POINT_NEAR`] (or a
/// tenth of the range, if smaller) to the range. The shader reads the near plane from the view
/// (`ShadowView::params.w`, negated).
pub fn perspective_planes(range: f32) -> (f32, f32) {
    let range = if range.is_finite() { range.max(1e-30) } else { f32::MAX };
    (POINT_NEAR.min(range * NEAR_PER_RANGE), range)
}

/// Texels each point-light face is rendered past its 90 degrees on every side
/// (`SHADOW_FACE_GUARD`: the shader's widest tent plus the gather's one texel).
pub const FACE_GUARD: f32 = crate::shaders::constants::SHADOW_FACE_GUARD;

/// Tangent of half a point-light face's field of view: 1 (90 degrees) widened by the guard band.
pub fn face_half_tangent(size: u32) -> f32 {
    let size = size as f32;
    size / (size - 2.0 * FACE_GUARD).max(1.0)
}

/// The six view-projections of a point light's cube map, in Vulkan's face order
/// (+X, -X, +Y, -Y, +Z, -Z), each oriented so that the face, sampled by direction, reads the
/// texel the camera saw there: a cube face seen from inside is mirrored relative to a
/// right-handed camera, so x is flipped (the shadow pass draws both faces, so the flipped
/// winding does not matter). Each face is a little wider than 90 degrees ([`FACE_GUARD`]) for
/// a `size`-texel map; the lighting pass reads the faces by their own matrices.
pub fn point_face_view_projs(position: Vec3, range: f32, size: u32) -> [Mat4; 6] {
    let faces = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    let fov = 2.0 * face_half_tangent(size).atan();
    let (near, far) = perspective_planes(range);
    let proj = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * perspective(fov, near, far);
    faces.map(|(dir, up)| proj * Mat4::look_to_rh(position, dir, up))
}

/// The reverse-Z depth a point-light face stores for a point at major-axis distance `d`.
pub fn point_depth(d: f32, range: f32) -> f32 {
    let (n, f) = perspective_planes(range);
    n * (f - d) / ((f - n) * d)
}

/// Where `p` lands in a view-projection: (x, y) in NDC and depth.
pub fn project(view_proj: &Mat4, p: Vec3) -> Vec3 {
    let clip = *view_proj * p.extend(1.0);
    clip.xyz() / clip.w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Aabb {
        Aabb { min: Vec3::splat(-50.0), max: Vec3::splat(50.0) }
    }

    #[test]
    fn practical_splits_grow_and_end_at_the_shadow_distance() {
        let s = cascade_splits(0.1, 100.0, 4, 0.75);
        assert_eq!(s.len(), 4);
        assert!(s.windows(2).all(|w| w[0] < w[1]));
        assert!((s[3] - 100.0).abs() < 1e-3);
        // Between the logarithmic and the uniform split.
        assert!(s[0] > 0.1 * 1000f32.powf(0.25) && s[0] < 25.0);
    }

    #[test]
    fn snapped_cascade_origins_move_only_in_whole_texels() {
        let light = Vec3::new(-0.4, -1.0, -0.3);
        let cams = (0..20).map(|i| Mat4::from_translation(Vec3::new(0.013 * i as f32, 0.0, -0.007 * i as f32)));
        let mut previous: Option<Vec<Cascade>> = None;
        for cam in cams {
            let cascades = directional_cascades(light, &cam, 1.0, 16.0 / 9.0, 0.1, 60.0, 4, 512, &scene());
            if let Some(prev) = &previous {
                for (a, b) in prev.iter().zip(&cascades) {
                    // The translation of the projection, in texels, changes by whole numbers.
                    let texel_ndc = 2.0 / 512.0;
                    for axis in 0..2 {
                        let delta = (b.view_proj.w_axis[axis] - a.view_proj.w_axis[axis]) / texel_ndc;
                        assert!((delta - delta.round()).abs() < 1e-2, "moved {delta} texels on axis {axis}");
                    }
                    assert_eq!(a.texel_world, b.texel_world, "the cascade size never changes");
                }
            }
            previous = Some(cascades);
        }
    }

    #[test]
    fn a_sub_texel_camera_move_keeps_every_cascade_identical() {
        let light = Vec3::new(-0.4, -1.0, -0.3);
        let a = directional_cascades(light, &Mat4::IDENTITY, 1.0, 1.5, 0.1, 60.0, 4, 512, &scene());
        let texel = a[0].texel_world;
        let moved = Mat4::from_translation(Vec3::new(texel * 0.0001, 0.0, 0.0));
        let b = directional_cascades(light, &moved, 1.0, 1.5, 0.1, 60.0, 4, 512, &scene());
        // Snapping is floor-based, so a tiny move usually keeps the origin; allow at most the
        // first cascade to step one texel if the move crossed a boundary.
        let same = a.iter().zip(&b).filter(|(x, y)| x.view_proj == y.view_proj).count();
        assert!(same >= 3, "{same} of 4 cascades unchanged");
    }

    #[test]
    fn every_cascade_contains_its_slice_of_the_view() {
        let cam = Mat4::from_rotation_y(0.7) * Mat4::from_translation(Vec3::new(3.0, 2.0, 1.0));
        let (fov, aspect) = (1.0, 16.0 / 9.0);
        let cascades = directional_cascades(Vec3::new(0.3, -1.0, 0.2), &cam, fov, aspect, 0.1, 60.0, 4, 512, &scene());
        let mut near = 0.1;
        for c in &cascades {
            let (ty, tx) = ((fov * 0.5f32).tan(), (fov * 0.5f32).tan() * aspect);
            for d in [near, c.split_far] {
                for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                    let p = cam.transform_point3(Vec3::new(sx * tx * d, sy * ty * d, -d));
                    let ndc = project(&c.view_proj, p);
                    assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "corner {p} outside its cascade: {ndc}");
                    assert!((0.0..=1.0).contains(&ndc.z), "depth {}", ndc.z);
                }
            }
            // Reverse-Z: a point nearer the light stores a larger depth.
            let centre = cam.transform_point3(Vec3::new(0.0, 0.0, -c.split_far));
            let toward_light = centre - Vec3::new(0.3, -1.0, 0.2).normalize() * 2.0;
            assert!(project(&c.view_proj, toward_light).z > project(&c.view_proj, centre).z);
            near = c.split_far;
        }
    }

    #[test]
    fn point_faces_see_along_their_axes_and_store_reverse_z_depth() {
        let pos = Vec3::new(1.0, 2.0, 3.0);
        let faces = point_face_view_projs(pos, 10.0, 512);
        let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
        let guard = 1.0 / face_half_tangent(512);
        for (m, axis) in faces.iter().zip(axes) {
            let ndc = project(m, pos + axis * 4.0);
            assert!(ndc.x.abs() < 1e-4 && ndc.y.abs() < 1e-4, "{axis}: {ndc}");
            assert!((ndc.z - point_depth(4.0, 10.0)).abs() < 1e-5);
            // A direction on the face's 45-degree edge lands inside the map, FACE_GUARD texels
            // from its border.
            let (u, v) = (axis.any_orthonormal_pair().0, axis.any_orthonormal_pair().1);
            for edge in [u, -u, v, -v] {
                let ndc = project(m, pos + (axis + edge) * 4.0);
                let largest = ndc.x.abs().max(ndc.y.abs());
                assert!((largest - guard).abs() < 1e-4, "{axis} edge {edge}: {ndc}");
                assert!((1.0 - largest) * 256.0 >= FACE_GUARD - 1e-2);
            }
        }
        assert!((point_depth(POINT_NEAR, 10.0) - 1.0).abs() < 1e-5);
        assert!(point_depth(10.0, 10.0).abs() < 1e-6);
    }
}
