//! Which lights cast shadows this frame, into which layers, from which views. Pure data, built
//! each frame from the scene; the pass records it and the lighting shader reads it.

use crate::assets::Aabb;
use crate::render::gpu_types::ShadowView;
use crate::render::prep::shadow_views::{
    directional_cascades, face_half_tangent, perspective_planes, point_face_view_projs, spot_view_proj,
};
use crate::render::scene_input::{Light, LightKind, RenderScene};
use crate::scene::Projection;
use glam::{Vec3, Vec4};

/// Layers of the 2D shadow-map array: cascades of directional lights and spot lights share it.
pub const MAX_2D_LAYERS: u32 = 16;
/// Point lights with cube shadows (six faces each, in a cube-map array).
pub const MAX_POINT_SHADOWS: u32 = 4;

/// Where one shadow render goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadowTarget {
    Layer(u32),
    CubeFace { cube: u32, face: u32 },
}

/// One depth render: a view into a target.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowRender {
    /// Index into [`ShadowPlan::views`].
    pub view: u32,
    pub target: ShadowTarget,
    /// The light's timing span (`light2`); its renders are recorded inside it.
    pub light: String,
    /// The render's own span inside the light's (`cascade0`, `face3`); `None` for a spot light.
    pub part: Option<String>,
    /// The corners of a cascade's slice of the view (world space), which its map must cover;
    /// `None` for spot and point lights.
    pub slice: Option<[Vec3; 8]>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadowPlan {
    pub views: Vec<ShadowView>,
    pub renders: Vec<ShadowRender>,
    /// Per scene light: (first view index, view count) for `GpuLight::cone.zw`, or `(-1, 0)`.
    pub light_slots: Vec<(f32, f32)>,
    pub layers_2d: u32,
    pub cubes: u32,
    /// Shadowed lights beyond the limits, drawn without shadows.
    pub dropped: u32,
}

/// A spot or point view's `ShadowView::params`: a texel's size per unit of depth, the far
/// plane, the layer, and the near plane negated (a positive w is a cascade's depth range).
fn perspective_params(texel_at_unit: f32, range: f32, layer: u32) -> Vec4 {
    let (near, far) = perspective_planes(range);
    Vec4::new(texel_at_unit, far, layer as f32, -near)
}

/// Assigns every shadow-casting light its views, in scene order, until the limits are reached.
pub fn plan_shadows(scene: &RenderScene, aspect: f32, scene_bounds: &Aabb) -> ShadowPlan {
    let settings = &scene.shadows;
    let size = settings.map_size.max(16);
    let cascades = settings.cascades.clamp(1, 4);
    let mut plan = ShadowPlan::default();
    for (i, light) in scene.lights.iter().enumerate() {
        let mut slot = (-1.0, 0.0);
        if light.shadows {
            match light.kind {
                LightKind::Directional => {
                    if plan.layers_2d + cascades <= MAX_2D_LAYERS {
                        let (fov_y, near) = match scene.camera.projection {
                            Projection::Perspective { fov_y, near, .. } => (fov_y, near),
                            // An orthographic camera: cover its box with a wide frustum stand-in.
                            Projection::Orthographic { near, .. } => (1.0, near),
                        };
                        let far = match scene.camera.projection {
                            Projection::Perspective { far, .. } | Projection::Orthographic { far, .. } => far,
                        };
                        let list = directional_cascades(
                            light.direction,
                            &scene.camera.world,
                            fov_y,
                            aspect,
                            near,
                            settings.distance.min(far),
                            cascades as usize,
                            size,
                            scene_bounds,
                        );
                        slot = (plan.views.len() as f32, list.len() as f32);
                        for (c, cascade) in list.iter().enumerate() {
                            let layer = plan.layers_2d;
                            plan.layers_2d += 1;
                            plan.renders.push(ShadowRender {
                                view: plan.views.len() as u32,
                                target: ShadowTarget::Layer(layer),
                                light: format!("light{i}"),
                                part: Some(format!("cascade{c}")),
                                slice: Some(cascade.slice),
                            });
                            plan.views.push(ShadowView {
                                view_proj: cascade.view_proj,
                                params: Vec4::new(
                                    cascade.texel_world,
                                    cascade.split_far,
                                    layer as f32,
                                    cascade.depth_range,
                                ),
                            });
                        }
                    } else {
                        plan.dropped += 1;
                    }
                }
                LightKind::Spot { range, outer_angle, .. } => {
                    if plan.layers_2d < MAX_2D_LAYERS {
                        let layer = plan.layers_2d;
                        plan.layers_2d += 1;
                        slot = (plan.views.len() as f32, 1.0);
                        // World size of a texel at unit distance: the cone's width over the map.
                        let texel_at_unit = 2.0 * (outer_angle.clamp(0.025, 1.5)).tan() / size as f32;
                        plan.renders.push(ShadowRender {
                            view: plan.views.len() as u32,
                            target: ShadowTarget::Layer(layer),
                            light: format!("light{i}"),
                            part: None,
                            slice: None,
                        });
                        plan.views.push(ShadowView {
                            view_proj: spot_view_proj(light.position, light.direction, outer_angle, range),
                            params: perspective_params(texel_at_unit, range, layer),
                        });
                    } else {
                        plan.dropped += 1;
                    }
                }
                LightKind::Point { range } => {
                    if plan.cubes < MAX_POINT_SHADOWS {
                        let cube = plan.cubes;
                        plan.cubes += 1;
                        // The light indexes its first face's view; the shader adds the face.
                        slot = (plan.views.len() as f32, 6.0);
                        let texel_at_unit = 2.0 * face_half_tangent(size) / size as f32;
                        let faces = point_face_view_projs(light.position, range, size);
                        for (face, view_proj) in faces.into_iter().enumerate() {
                            plan.renders.push(ShadowRender {
                                view: plan.views.len() as u32,
                                target: ShadowTarget::CubeFace { cube, face: face as u32 },
                                light: format!("light{i}"),
                                part: Some(format!("face{face}")),
                                slice: None,
                            });
                            plan.views.push(ShadowView {
                                view_proj,
                                params: perspective_params(texel_at_unit, range, cube * 6 + face as u32),
                            });
                        }
                    } else {
                        plan.dropped += 1;
                    }
                }
            }
        }
        plan.light_slots.push(slot);
    }
    plan
}

/// A light's shadow settings as the lighting shader reads them (`GpuLight::shadow`): depth and
/// normal bias in texels, the PCF tent's half-width in texels (`filter` + 1: filter 0 is one
/// bilinear footprint, 2 the default 6 x 6 texels), and the PCSS size (0: off): world units for
/// point and spot lights, the penumbra's growth per unit of blocker distance for the sun.
pub fn gpu_shadow_params(light: &Light, filter: u32) -> Vec4 {
    let soft = match (light.soft, light.kind) {
        (None, _) => 0.0,
        (Some(s), LightKind::Directional) => 2.0 * (0.5 * s.size).tan(),
        (Some(s), _) => s.size,
    };
    Vec4::new(light.shadow_bias, light.shadow_normal_bias, filter.min(4) as f32 + 1.0, soft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene_input::Light;
    use glam::Vec3;

    fn shadowed(mut l: Light) -> Light {
        l.shadows = true;
        l
    }

    #[test]
    fn lights_past_the_limits_are_counted_and_drawn_without_shadows() {
        let mut scene = RenderScene::default();
        for _ in 0..6 {
            scene.lights.push(shadowed(Light::point(Vec3::ZERO, 5.0, Vec3::ONE, 1.0)));
        }
        for _ in 0..5 {
            scene.lights.push(shadowed(Light::directional(Vec3::NEG_Y, Vec3::ONE, 1.0)));
        }
        scene.lights.push(Light::point(Vec3::ZERO, 5.0, Vec3::ONE, 1.0)); // casts nothing
        let plan = plan_shadows(&scene, 1.0, &Aabb::EMPTY);
        assert_eq!(plan.cubes, MAX_POINT_SHADOWS);
        assert_eq!(plan.layers_2d, 16, "four suns of four cascades fill the 2D layers");
        assert_eq!(plan.dropped, 2 + 1);
        assert_eq!(plan.light_slots.len(), scene.lights.len());
        assert_eq!(plan.light_slots[1], (6.0, 6.0), "a point light indexes its first face's view");
        assert_eq!(plan.light_slots[4], (-1.0, 0.0), "the fifth point light has no cube");
        assert_eq!(plan.light_slots[6], (0.0 + 24.0, 4.0), "the first sun's cascades follow the cube faces' views");
        assert_eq!(*plan.light_slots.last().unwrap(), (-1.0, 0.0));
        assert_eq!(plan.renders.len(), 4 * 6 + 16);
    }
}
