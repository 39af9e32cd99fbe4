//! One scenario of the Khronos glTF-Render-Fidelity generator (`test/config.json`): image size,
//! orbit camera, environment and background, and the camera the generator gives the glTF
//! Sample Viewer for it. No Vulkan; `piazza render MODEL --scenario S.json` builds on it.
//!
//! The camera is the Sample Viewer's `UserCamera` as the generator drives it
//! (`gltf-sample-viewer.ts`): `setVerticalFoV`, `fitViewToScene` (near and far planes from the
//! scene's bounds and the distance that would fit them), `setRotation(theta, phi - 90)` (a yaw
//! about +Y times a pitch about +X), then `setDistanceFromTarget(radius, target)`. A radius of 0
//! is passed through unchanged, so the camera sits at the target (MetalRoughSpheresNoTextures
//! is framed that way: its target is 0.01 in front of the spheres).

use super::file::{read_jsonc, SceneError, Seg, Source};
use glam::{Quat, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The Sample Viewer's `MaxNearFarRatio`: the near plane is at least far / 10000.
const MAX_NEAR_FAR_RATIO: f32 = 10000.0;

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct RawScenario {
    name: Option<String>,
    lighting: Option<String>,
    dimensions: Option<RawDimensions>,
    target: Option<RawVec3>,
    orbit: Option<RawOrbit>,
    #[serde(rename = "verticalFoV")]
    vertical_fov: Option<f32>,
    render_skybox: Option<bool>,
    // Carried by the generator's config and the packed scenario files; not used here (the model
    // is given on the command line).
    #[allow(dead_code)]
    model: Option<String>,
    #[allow(dead_code)]
    exclude: Option<Vec<String>>,
    #[serde(rename = "pack_model")]
    #[allow(dead_code)]
    pack_model: Option<String>,
    #[serde(rename = "pack_model_present")]
    #[allow(dead_code)]
    pack_model_present: Option<bool>,
    #[serde(rename = "pack_lighting")]
    #[allow(dead_code)]
    pack_lighting: Option<String>,
    #[serde(rename = "pack_lighting_present")]
    #[allow(dead_code)]
    pack_lighting_present: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDimensions {
    width: Option<u32>,
    height: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVec3 {
    x: Option<f32>,
    y: Option<f32>,
    z: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOrbit {
    theta: Option<f32>,
    phi: Option<f32>,
    radius: Option<f32>,
}

/// The generator's defaults (`test/config.json` "defaults"), for fields a scenario leaves out.
pub const DEFAULT_SIZE: (u32, u32) = (768, 768);
pub const DEFAULT_VERTICAL_FOV: f32 = 45.0;
pub const DEFAULT_PHI: f32 = 90.0;

/// A scenario with the generator's defaults filled in.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub file: PathBuf,
    pub name: String,
    /// The HDR environment, resolved against the scenario file (it may not exist: the packed
    /// scenarios name the generator's own layout).
    pub lighting: Option<PathBuf>,
    /// Width and height in CSS pixels (the generator screenshots at twice that).
    pub size: (u32, u32),
    pub target: Vec3,
    /// Degrees of yaw about +Y: 0 looks from +Z, 90 from +X.
    pub theta: f32,
    /// Degrees from +Y: 90 is level, less looks down from above.
    pub phi: f32,
    /// Distance from the target (0: at the target, as the generator passes it on).
    pub radius: f32,
    /// Full vertical field of view in degrees.
    pub vertical_fov: f32,
    /// Draw the environment behind the model; without it the background is transparent.
    pub render_skybox: bool,
}

/// Where the camera is and how it projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenarioCamera {
    pub position: Vec3,
    /// Rotation of a camera that looks down its local -Z with +Y up.
    pub rotation: Quat,
    /// Full vertical angle in radians.
    pub fov_y: f32,
    pub near: f32,
    pub far: f32,
}

impl ScenarioCamera {
    /// The unit direction the camera looks in.
    pub fn forward(&self) -> Vec3 {
        self.rotation * Vec3::NEG_Z
    }
}

impl Scenario {
    /// Reads a scenario file (JSON, comments allowed); unknown fields, wrong types and values
    /// out of range are errors with file, line:column and field.
    pub fn load(file: &Path) -> Result<Scenario, SceneError> {
        let (raw, source): (RawScenario, Source) = read_jsonc(file)?;
        let dims = raw.dimensions.as_ref();
        let size = (
            dims.and_then(|d| d.width).unwrap_or(DEFAULT_SIZE.0),
            dims.and_then(|d| d.height).unwrap_or(DEFAULT_SIZE.1),
        );
        for (value, key) in [(size.0, "width"), (size.1, "height")] {
            if !(1..=16384).contains(&value) {
                let path = [Seg::Key("dimensions".into()), Seg::Key(key.into())];
                return Err(source.error_at(&path, format!("expected 1..=16384 pixels, found {value}")));
            }
        }
        let target = raw
            .target
            .as_ref()
            .map_or(Vec3::ZERO, |t| Vec3::new(t.x.unwrap_or(0.0), t.y.unwrap_or(0.0), t.z.unwrap_or(0.0)));
        let orbit = raw.orbit.as_ref();
        let scenario = Scenario {
            file: file.to_path_buf(),
            name: raw.name.clone().unwrap_or_else(|| file.file_stem().unwrap_or_default().to_string_lossy().into()),
            lighting: raw.lighting.as_ref().map(|l| file.parent().unwrap_or(Path::new(".")).join(l)),
            size,
            target,
            theta: orbit.and_then(|o| o.theta).unwrap_or(0.0),
            phi: orbit.and_then(|o| o.phi).unwrap_or(DEFAULT_PHI),
            radius: orbit.and_then(|o| o.radius).unwrap_or(0.0),
            vertical_fov: raw.vertical_fov.unwrap_or(DEFAULT_VERTICAL_FOV),
            render_skybox: raw.render_skybox.unwrap_or(false),
        };
        let checks: [(bool, &[&str], String); 4] = [
            (target.is_finite(), &["target"], format!("expected finite numbers, found {target}")),
            (
                scenario.theta.is_finite() && scenario.phi.is_finite(),
                &["orbit"],
                "expected finite theta and phi (degrees)".into(),
            ),
            (
                scenario.radius.is_finite() && scenario.radius >= 0.0,
                &["orbit", "radius"],
                format!("expected a distance >= 0, found {}", scenario.radius),
            ),
            (
                scenario.vertical_fov > 0.0 && scenario.vertical_fov < 180.0,
                &["verticalFoV"],
                format!("expected degrees in (0, 180), found {}", scenario.vertical_fov),
            ),
        ];
        for (ok, path, message) in checks {
            if !ok {
                let path: Vec<Seg> = path.iter().map(|k| Seg::Key(k.to_string())).collect();
                return Err(source.error_at(&path, message));
            }
        }
        Ok(scenario)
    }

    /// The Sample Viewer's camera for this scenario, for a scene whose extents (as its
    /// `getSceneExtents` computes them: `app::scenario::scene_bounds`) are `min`..`max`, at
    /// `aspect` = width / height.
    pub fn camera(&self, min: Vec3, max: Vec3, aspect: f32) -> ScenarioCamera {
        let fov_y = self.vertical_fov.to_radians();
        // fitDistanceToExtents: the distance that fits the larger of the x and y extents (the
        // viewer scales the angle, not its tangent, by the aspect; reproduced as it is).
        let extent = (max.x - min.x).max(max.y - min.y);
        let y_zoom = extent / 2.0 / (fov_y / 2.0).tan();
        let x_zoom = extent / 2.0 / (fov_y * aspect / 2.0).tan();
        let fitted = y_zoom.max(x_zoom);
        // fitCameraPlanesToExtents, from the fitted distance (the generator sets the radius
        // after the planes are fitted, and they are not refitted).
        let longest = 10.0 * (max - min).length();
        let far = fitted + longest * 0.6;
        let near = (fitted - longest * 0.6).max(far / MAX_NEAR_FAR_RATIO);
        let rotation =
            Quat::from_rotation_y(self.theta.to_radians()) * Quat::from_rotation_x((self.phi - 90.0).to_radians());
        let position = self.target - rotation * Vec3::NEG_Z * self.radius;
        ScenarioCamera { position, rotation, fov_y, near, far }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(theta: f32, phi: f32, radius: f32, target: Vec3) -> Scenario {
        Scenario {
            file: "s.json".into(),
            name: "s".into(),
            lighting: None,
            size: (768, 768),
            target,
            theta,
            phi,
            radius,
            vertical_fov: 45.0,
            render_skybox: false,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn level_orbit_at_theta_0_looks_from_plus_z() {
        let c = scenario(0.0, 90.0, 4.0, Vec3::new(0.0, 1.0, 0.0)).camera(Vec3::splat(-1.0), Vec3::ONE, 1.0);
        assert!(close(c.position, Vec3::new(0.0, 1.0, 4.0)), "{}", c.position);
        assert!(close(c.forward(), Vec3::NEG_Z));
        assert!(close(c.rotation * Vec3::Y, Vec3::Y));
    }

    #[test]
    fn theta_90_looks_from_plus_x() {
        let c = scenario(90.0, 90.0, 2.0, Vec3::ZERO).camera(Vec3::splat(-1.0), Vec3::ONE, 1.0);
        assert!(close(c.position, Vec3::new(2.0, 0.0, 0.0)), "{}", c.position);
        assert!(close(c.forward(), Vec3::NEG_X));
    }

    #[test]
    fn theta_30_phi_60_is_above_and_to_the_right() {
        // By hand: pitch -30 tips the view down to (0, -sin 30, -cos 30); yaw 30 turns it to
        // (-cos30 sin30, -sin30, -cos30 cos30); the camera is radius back along it.
        let c = scenario(30.0, 60.0, 2.38, Vec3::ZERO).camera(Vec3::splat(-0.5), Vec3::splat(0.5), 1.0);
        let (s, k) = (0.5f32, 3f32.sqrt() / 2.0);
        let forward = Vec3::new(-k * s, -s, -k * k);
        assert!(close(c.forward(), forward), "{}", c.forward());
        assert!(close(c.position, -forward * 2.38), "{}", c.position);
        // Horizon stays level: the camera's right vector has no y.
        assert!((c.rotation * Vec3::X).y.abs() < 1e-6);
    }

    #[test]
    fn radius_0_puts_the_camera_at_the_target() {
        let target = Vec3::new(0.003, 0.003, 0.01);
        let c =
            scenario(0.0, 90.0, 0.0, target).camera(Vec3::new(0.0, 0.0, -0.0005), Vec3::new(0.006, 0.006, 0.0005), 1.0);
        assert!(close(c.position, target));
        assert!(close(c.forward(), Vec3::NEG_Z));
    }

    #[test]
    fn planes_follow_the_viewers_fit() {
        // A 2-unit cube at 45 degrees: fitted distance 1 / tan(22.5) = 2.41421; the diagonal is
        // 2 sqrt 3, so far = fitted + 0.6 * 10 * 2 sqrt 3, and fitted - 20.8 < 0 leaves the near
        // plane at far / 10000.
        let c = scenario(0.0, 90.0, 6.0, Vec3::ZERO).camera(Vec3::splat(-1.0), Vec3::ONE, 1.0);
        let fitted = 1.0 / 22.5f32.to_radians().tan();
        let far = fitted + 6.0 * 12f32.sqrt();
        assert!((c.far - far).abs() < 1e-4, "{}", c.far);
        assert!((c.near - far / 10000.0).abs() < 1e-7, "{}", c.near);
        assert!((c.fov_y - 45f32.to_radians()).abs() < 1e-7);
    }

    #[test]
    fn matches_the_sample_viewers_own_camera_for_khronos_box() {
        // What tools/refrender's Sample Viewer reported for khronos-Box (theta 30, phi 60,
        // radius 2.38): position [1.03057, 1.19, 1.785], znear 0.00200908, zfar 20.09077; its
        // extents are the cube around the unit box's bounding sphere (radius sqrt(3) / 2).
        let r = 3f32.sqrt() / 2.0;
        let c = scenario(30.0, 60.0, 2.38, Vec3::ZERO).camera(Vec3::splat(-r), Vec3::splat(r), 1.0);
        assert!(close(c.position, Vec3::new(1.0305703, 1.19, 1.785)), "{}", c.position);
        assert!((c.far - 20.09077).abs() < 1e-3, "{}", c.far);
        assert!((c.near - 0.00200908).abs() < 1e-7, "{}", c.near);
    }

    #[test]
    fn loads_a_packed_scenario_and_applies_defaults() {
        let dir = std::env::temp_dir().join(format!("piazza-scenario-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("khronos-X.json");
        std::fs::write(
            &file,
            r#"{ "name": "khronos-X", "lighting": "env/a.hdr", "orbit": { "radius": 3, "theta": -35 },
                 "dimensions": { "height": 500 }, "pack_model": "m.glb", "exclude": ["vray"] }"#,
        )
        .unwrap();
        let s = Scenario::load(&file).unwrap();
        assert_eq!(s.size, (768, 500));
        assert_eq!((s.theta, s.phi, s.radius), (-35.0, 90.0, 3.0));
        assert_eq!(s.lighting, Some(dir.join("env/a.hdr")));
        assert!(!s.render_skybox);
        std::fs::write(&file, "{\n  \"orbit\": { \"radius\": -1 }\n}").unwrap();
        let e = Scenario::load(&file).unwrap_err().to_string();
        assert!(e.contains(":2:") && e.contains("orbit.radius") && e.contains(">= 0"), "{e}");
        std::fs::write(&file, "{ \"orbits\": {} }").unwrap();
        let e = Scenario::load(&file).unwrap_err().to_string();
        assert!(e.contains(":1:") && e.contains("orbits"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
