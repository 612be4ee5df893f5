//! Pinhole cameras with glTF's conventions: the camera looks down its local -Z, +Y is up,
//! +X is image-right; the field of view is vertical.

use glam::{Mat4, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: String,
    /// World-from-camera rigid transform (no scale).
    pub world_from_camera: Mat4,
    /// Vertical field of view in radians.
    pub yfov: f32,
    /// Resolution the scene asks for (the command line may override it).
    pub width: u32,
    pub height: u32,
}

impl Camera {
    /// Camera at `origin` looking at `target`, with `up` as the approximate up vector.
    pub fn look_at(
        name: &str,
        origin: Vec3,
        target: Vec3,
        up: Vec3,
        yfov: f32,
        width: u32,
        height: u32,
    ) -> Self {
        let back = (origin - target).normalize();
        let right = up.cross(back).normalize();
        let true_up = back.cross(right);
        let world_from_camera = Mat4::from_cols(
            right.extend(0.0),
            true_up.extend(0.0),
            back.extend(0.0),
            origin.extend(1.0),
        );
        Camera {
            name: name.to_string(),
            world_from_camera,
            yfov,
            width,
            height,
        }
    }

    pub fn origin(&self) -> Vec3 {
        self.world_from_camera.w_axis.truncate()
    }

    /// Unit world-space optical axis (the camera's -Z).
    pub fn forward(&self) -> Vec3 {
        -self.world_from_camera.z_axis.truncate().normalize()
    }

    /// Focal length in pixels for an image of height `height`.
    pub fn focal_px(&self, height: u32) -> f32 {
        0.5 * height as f32 / (0.5 * self.yfov).tan()
    }
}
