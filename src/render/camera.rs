//! Primary rays of a pinhole camera (glTF conventions: looks down local -Z, +Y up, vertical
//! field of view). Pixel (0, 0) is the top-left; a pixel covers [x, x+1) x [y, y+1).

use crate::accel::Ray;
use crate::scene::Camera;
use glam::{Mat3, Vec3};

#[derive(Clone, Debug)]
pub struct RayGen {
    pub origin: Vec3,
    pub world_from_camera: Mat3,
    pub camera_from_world: Mat3,
    pub width: u32,
    pub height: u32,
    tan_half: f32,
    aspect: f32,
}

impl RayGen {
    pub fn new(cam: &Camera, width: u32, height: u32) -> Self {
        let m = cam.world_from_camera;
        let rot = Mat3::from_cols(
            m.x_axis.truncate().normalize(),
            m.y_axis.truncate().normalize(),
            m.z_axis.truncate().normalize(),
        );
        RayGen {
            origin: cam.origin(),
            world_from_camera: rot,
            camera_from_world: rot.transpose(),
            width,
            height,
            tan_half: (0.5 * cam.yfov).tan(),
            aspect: width as f32 / height as f32,
        }
    }

    /// Ray through the image point (x, y) in pixel units.
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let sx = (2.0 * x / self.width as f32 - 1.0) * self.tan_half * self.aspect;
        let sy = (1.0 - 2.0 * y / self.height as f32) * self.tan_half;
        let d = (self.world_from_camera * Vec3::new(sx, sy, -1.0)).normalize();
        Ray::new(self.origin, d, f32::INFINITY)
    }

    /// Focal length in pixels.
    pub fn focal_px(&self) -> f32 {
        0.5 * self.height as f32 / self.tan_half
    }
}
