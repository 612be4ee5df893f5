//! The environment: radiance arriving from infinitely far away.
//!
//! Equirectangular orientation: +Y is up; the image's horizontal centre looks down -Z;
//! u grows toward +X; v = 0 is the top row (+Y). `rotation_y` turns the map about +Y
//! (radians, counter-clockwise seen from above), and `scale` multiplies its radiance.

use glam::Vec3;
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub enum EnvironmentKind {
    Constant(Vec3),
    /// Row-major RGB texels, row 0 at the top (+Y).
    Map {
        width: u32,
        height: u32,
        texels: Vec<Vec3>,
    },
}

#[derive(Clone, Debug)]
pub struct Environment {
    pub kind: EnvironmentKind,
    pub rotation_y: f32,
    pub scale: f32,
}

impl Environment {
    pub fn constant(radiance: Vec3) -> Self {
        Environment {
            kind: EnvironmentKind::Constant(radiance),
            rotation_y: 0.0,
            scale: 1.0,
        }
    }

    /// Map a world direction to (u, v) in [0,1)^2 of the equirectangular image.
    pub fn direction_to_uv(&self, d: Vec3) -> (f32, f32) {
        let (s, c) = self.rotation_y.sin_cos();
        // Undo the map's rotation: rotate the direction by -rotation_y about +Y.
        let x = c * d.x - s * d.z;
        let z = s * d.x + c * d.z;
        let phi = x.atan2(-z); // 0 toward -Z, +pi/2 toward +X
        let u = 0.5 + phi / (2.0 * PI);
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        (u.rem_euclid(1.0), v.min(1.0 - 1e-7))
    }

    /// Inverse of [`Environment::direction_to_uv`].
    pub fn uv_to_direction(&self, u: f32, v: f32) -> Vec3 {
        let phi = (u - 0.5) * 2.0 * PI;
        let theta = v * PI;
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        let (x, z) = (st * sp, -st * cp);
        let (s, c) = self.rotation_y.sin_cos();
        Vec3::new(c * x + s * z, ct, -s * x + c * z)
    }

    /// Radiance arriving from direction `d` (unit, pointing away from the scene).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        match &self.kind {
            EnvironmentKind::Constant(c) => *c * self.scale,
            EnvironmentKind::Map {
                width,
                height,
                texels,
            } => {
                let (u, v) = self.direction_to_uv(d);
                let x = ((u * *width as f32) as u32).min(width - 1);
                let y = ((v * *height as f32) as u32).min(height - 1);
                texels[(y * width + x) as usize] * self.scale
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_convention() {
        let mut env = Environment::constant(Vec3::ONE);
        for rot in [0.0, 0.7, -2.0] {
            env.rotation_y = rot;
            for d in [
                Vec3::X,
                -Vec3::Z,
                Vec3::new(0.3, 0.5, -0.8).normalize(),
                Vec3::new(-0.6, -0.2, 0.3).normalize(),
            ] {
                let (u, v) = env.direction_to_uv(d);
                assert!((env.uv_to_direction(u, v) - d).length() < 1e-4, "{d} {rot}");
            }
        }
        env.rotation_y = 0.0;
        let (u, v) = env.direction_to_uv(-Vec3::Z);
        assert!((u - 0.5).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
        let (u, _) = env.direction_to_uv(Vec3::X);
        assert!((u - 0.75).abs() < 1e-6);
        let (_, v) = env.direction_to_uv(Vec3::Y);
        assert!(v < 1e-6);
    }
}
