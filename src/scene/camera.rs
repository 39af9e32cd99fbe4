//! Cameras: a projection on an object that looks down its local -Z.

use glam::Mat4;

/// How a camera projects; depth is reverse-Z (1 at `near`, 0 at `far`) for Vulkan's 0..1 range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `fov_y` is the full vertical angle in radians.
    Perspective { fov_y: f32, near: f32, far: f32 },
    /// `height` is the world-space height of the view; width follows the aspect ratio.
    Orthographic { height: f32, near: f32, far: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub projection: Projection,
}

pub const DEFAULT_FOV_DEGREES: f32 = 60.0;
pub const DEFAULT_NEAR: f32 = 0.1;
pub const DEFAULT_FAR: f32 = 500.0;
pub const DEFAULT_ORTHO_HEIGHT: f32 = 10.0;

impl Camera {
    pub fn near(&self) -> f32 {
        match self.projection {
            Projection::Perspective { near, .. } | Projection::Orthographic { near, .. } => near,
        }
    }

    pub fn far(&self) -> f32 {
        match self.projection {
            Projection::Perspective { far, .. } | Projection::Orthographic { far, .. } => far,
        }
    }

    /// Reverse-Z projection for `aspect` = width / height (the negative-height viewport makes
    /// NDC +Y up, so there is no Y flip here).
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective { fov_y, near, far } => Mat4::perspective_rh(fov_y, aspect, far, near),
            Projection::Orthographic { height, near, far } => {
                let (h, w) = (height * 0.5, height * 0.5 * aspect);
                Mat4::orthographic_rh(-w, w, -h, h, far, near)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn perspective_is_reverse_z() {
        let c = Camera { projection: Projection::Perspective { fov_y: 1.0, near: 0.5, far: 100.0 } };
        let p = c.projection_matrix(1.5);
        assert!((p.project_point3(Vec3::new(0.0, 0.0, -0.5)).z - 1.0).abs() < 1e-5);
        assert!(p.project_point3(Vec3::new(0.0, 0.0, -100.0)).z.abs() < 1e-5);
    }

    #[test]
    fn orthographic_is_reverse_z_and_spans_its_height() {
        let c = Camera { projection: Projection::Orthographic { height: 4.0, near: 1.0, far: 11.0 } };
        let p = c.projection_matrix(2.0);
        assert!((p.project_point3(Vec3::new(4.0, 2.0, -1.0)) - Vec3::new(1.0, 1.0, 1.0)).length() < 1e-5);
        assert!(p.project_point3(Vec3::new(0.0, 0.0, -11.0)).z.abs() < 1e-5);
    }
}
