//! The environment: radiance arriving from infinitely far away.
//!
//! Equirectangular orientation: +Y is up; the image's horizontal centre looks down -Z;
//! u grows toward +X; v = 0 is the top row (+Y). `rotation_y` turns the map about +Y
//! (radians, counter-clockwise seen from above), and `scale` multiplies its radiance.
//! Maps are filtered bilinearly between texel centres (Mitsuba's and Cycles' default).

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
                bilinear(*width, *height, texels, u, v) * self.scale
            }
        }
    }
}

/// Bilinear lookup between texel centres, as Mitsuba's `envmap` and Cycles' environment
/// texture filter by default: wraps around in u (the map is periodic in longitude), clamps
/// in v (the poles). `u, v` in [0, 1).
pub fn bilinear(width: u32, height: u32, texels: &[Vec3], u: f32, v: f32) -> Vec3 {
    let (w, h) = (width as i64, height as i64);
    let fx = u * width as f32 - 0.5;
    let fy = (v * height as f32 - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    // Wrap only what lies outside the map (no integer division for the usual x0 in 0..w);
    // the lookup's cost is its texel loads (cache misses), not this.
    let x0 = x0 as i64;
    let x0 = if (0..w).contains(&x0) {
        x0
    } else {
        x0.rem_euclid(w)
    };
    let x1 = if x0 + 1 == w { 0 } else { x0 + 1 };
    let y0 = y0 as i64;
    let y1 = (y0 + 1).min(h - 1);
    let at = |x: i64, y: i64| texels[(y * w + x) as usize];
    (at(x0, y0) * (1.0 - tx) + at(x1, y0) * tx) * (1.0 - ty)
        + (at(x0, y1) * (1.0 - tx) + at(x1, y1) * tx) * ty
}

/// The largest value of a texel and its eight neighbours (wrapping in u, clamped in v): a
/// bound of the bilinear radiance over the texel's cell, so a sampling density built from it
/// is positive wherever the radiance is.
pub fn neighbourhood_max(width: u32, height: u32, texels: &[Vec3], x: u32, y: u32) -> Vec3 {
    let (w, h) = (width as i64, height as i64);
    let mut m = Vec3::splat(f32::NEG_INFINITY);
    for dy in -1..=1i64 {
        let yy = (y as i64 + dy).clamp(0, h - 1);
        for dx in -1..=1i64 {
            let xx = (x as i64 + dx).rem_euclid(w);
            m = m.max(texels[(yy * w + xx) as usize]);
        }
    }
    m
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

    #[test]
    fn bilinear_hits_texel_centres_wraps_in_u_and_clamps_in_v() {
        let (w, h) = (4u32, 2u32);
        let texels: Vec<Vec3> = (0..8).map(|i| Vec3::splat(i as f32)).collect();
        for y in 0..h {
            for x in 0..w {
                let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let got = bilinear(w, h, &texels, u, v);
                assert!((got - texels[(y * w + x) as usize]).abs().max_element() < 1e-5);
            }
        }
        // Halfway between the last and the first column of row 0: their mean (wrap).
        let got = bilinear(w, h, &texels, 0.999_999, 0.25);
        assert!((got.x - 1.5).abs() < 1e-3, "{got}");
        // Above the first row's centres: row 0 itself (clamp).
        assert!((bilinear(w, h, &texels, 0.125, 0.0).x - 0.0).abs() < 1e-6);
        // Midway between rows: their mean.
        assert!((bilinear(w, h, &texels, 0.375, 0.5).x - 3.0).abs() < 1e-5);
        // The neighbourhood bound holds everywhere in a texel's cell.
        for i in 0..200 {
            let (u, v) = (
                (i as f32 * 0.618_034).fract(),
                (i as f32 * 0.414_214).fract(),
            );
            let (x, y) = ((u * w as f32) as u32, ((v * h as f32) as u32).min(h - 1));
            let b = neighbourhood_max(w, h, &texels, x, y);
            assert!(bilinear(w, h, &texels, u, v).cmple(b + 1e-5).all());
        }
    }
}
