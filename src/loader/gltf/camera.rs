//! glTF perspective cameras (they look down their local -Z, +Y up, `yfov` vertical).

use super::Ctx;
use crate::scene::Camera;
use glam::Mat4;

/// Image height used when the file gives only an aspect ratio (or nothing).
pub const DEFAULT_HEIGHT: u32 = 720;
/// Aspect ratio used when the camera has none.
pub const DEFAULT_ASPECT: f32 = 16.0 / 9.0;

/// The rigid part of `world` (a camera transform carries no scale).
pub fn rigid(world: &Mat4) -> Option<Mat4> {
    let back = world.z_axis.truncate().try_normalize()?;
    let right = world.y_axis.truncate().cross(back).try_normalize()?;
    let up = back.cross(right);
    Some(Mat4::from_cols(
        right.extend(0.0),
        up.extend(0.0),
        back.extend(0.0),
        world.w_axis.truncate().extend(1.0),
    ))
}

/// Resolution for an aspect ratio: height 720, width rounded (at least 1).
pub fn resolution(aspect: Option<f32>) -> (u32, u32) {
    let a = aspect
        .filter(|a| a.is_finite() && *a > 1e-3 && *a < 1e3)
        .unwrap_or(DEFAULT_ASPECT);
    (
        ((DEFAULT_HEIGHT as f32 * a).round() as u32).max(1),
        DEFAULT_HEIGHT,
    )
}

pub fn add(ctx: &mut Ctx, cam: &gltf::Camera, node: &gltf::Node, world: &Mat4) {
    let gltf::camera::Projection::Perspective(p) = cam.projection() else {
        ctx.warn(format!(
            "camera {}: orthographic cameras are not supported; skipped",
            cam.index()
        ));
        return;
    };
    let yfov = p.yfov();
    if !(yfov.is_finite() && yfov > 1e-4 && yfov < std::f32::consts::PI - 1e-4) {
        ctx.warn(format!(
            "camera {}: yfov {yfov} is outside (0, pi); skipped",
            cam.index()
        ));
        return;
    }
    let Some(world_from_camera) = rigid(world) else {
        ctx.warn(format!(
            "camera {}: degenerate node transform; skipped",
            cam.index()
        ));
        return;
    };
    let base = cam
        .name()
        .or(node.name())
        .map(String::from)
        .unwrap_or_else(|| format!("camera{}", cam.index()));
    // Names must be unique (cameras are chosen by name).
    let mut name = base.clone();
    let mut k = 1;
    while ctx.scene.camera_index(&name).is_some() {
        k += 1;
        name = format!("{base}.{k}");
    }
    let (width, height) = resolution(p.aspect_ratio());
    ctx.scene.cameras.push(Camera {
        name,
        world_from_camera,
        yfov,
        width,
        height,
    });
}
