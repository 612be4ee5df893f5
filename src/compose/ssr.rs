//! Screen-space ray marching against the depth buffer D (and the normals N): where does the
//! mirror ray of a pixel meet the visible surfaces?
//!
//! The ray starts at the pixel's camera-space point (lifted off the surface by 0.1 % of its
//! depth), is clipped to the near plane and to the screen, and is marched in screen space
//! (perspective-correct: 1/z is linear along the projected segment) in at most
//! [`MAX_STEPS`] equal steps, each shifted by a per-pixel jitter so that banding becomes
//! noise, which the roughness filter then averages. A step hits when the ray's depth range
//! over the step overlaps `[D, D + thickness]` of the pixel it projects to, with
//! `thickness = THICKNESS * D + the step's own depth range` (surfaces are assumed that thick);
//! a hit is refined by [`REFINE`] bisections and accepted only if the surface there faces the
//! ray (a ray cannot see the back of what the camera sees). Background pixels (D = +inf) are
//! never hit.
//!
//! A ray that hits nothing ends one of two ways: if its direction points away from the camera
//! and its vanishing point (where that direction projects) is a background pixel, the
//! environment is visible along it on screen and that pixel's radiance is used (exact for a
//! distant environment); otherwise it is a miss and the caller takes the fallback.

use super::buffers::Intrinsics;
use glam::Vec3;

/// Coarse steps per ray.
pub const MAX_STEPS: usize = 48;
/// Bisection steps after a coarse hit.
pub const REFINE: usize = 5;
/// Assumed surface thickness, relative to depth.
pub const THICKNESS: f32 = 0.03;

/// What a mirror ray found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trace {
    /// A visible surface at image point (x, y), `dist` from the start, `fade` in [0, 1]
    /// (1 away from the screen border).
    Hit {
        x: f32,
        y: f32,
        dist: f32,
        fade: f32,
    },
    /// The environment, seen at background pixel `index` along the ray's direction.
    Sky { index: usize },
    /// Nothing on screen.
    Miss,
}

pub struct Marcher<'a> {
    pub w: usize,
    pub h: usize,
    pub cam: Intrinsics,
    /// Planar depth, +inf on background pixels.
    pub depth: &'a [f32],
    /// Camera-space normals (facing the camera).
    pub normal: &'a [Vec3],
    /// Largest finite depth (bounds the ray length).
    pub max_depth: f32,
}

/// A hash of the pixel index in [0, 1) (the step jitter).
#[inline]
fn jitter(i: usize) -> f32 {
    let mut x = (i as u32).wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

impl Marcher<'_> {
    /// Trace the mirror ray `wr` (unit, camera space) from pixel `i` at camera-space point
    /// `p` with normal `n`.
    pub fn trace(&self, i: usize, p: Vec3, n: Vec3, wr: Vec3) -> Trace {
        let (w, h) = (self.w as f32, self.h as f32);
        let d0 = -p.z;
        let p0 = p + n * (1e-3 * d0);
        let near = 1e-3 * d0.min(1.0);
        // Length: to twice the scene's depth, or to the near plane for rays toward the camera.
        let mut len = 2.0 * self.max_depth + d0;
        if wr.z > 0.0 {
            len = len.min((-near - p0.z) / wr.z);
        }
        if !(len > 0.0) {
            return self.sky_or_miss(wr);
        }
        let p1 = p0 + wr * len;
        let (x0, y0) = self.cam.project(p0);
        let (x1, y1) = self.cam.project(p1);
        let (k0, k1) = (1.0 / -p0.z, 1.0 / -p1.z);
        // Clip the projected segment to the screen: s in [0, s_max].
        let (dx, dy) = (x1 - x0, y1 - y0);
        let mut s_max = 1.0f32;
        for (o, dd, hi) in [(x0, dx, w), (y0, dy, h)] {
            if dd > 0.0 {
                s_max = s_max.min((hi - 1e-3 - o) / dd);
            } else if dd < 0.0 {
                s_max = s_max.min((1e-3 - o) / dd);
            }
        }
        let pixels = dx.abs().max(dy.abs()) * s_max;
        if !(s_max > 0.0) || pixels < 1.0 {
            return self.sky_or_miss(wr);
        }
        let steps = (pixels.ceil() as usize).min(MAX_STEPS);
        let ds = s_max / steps as f32;
        let z_at = |s: f32| 1.0 / (k0 + (k1 - k0) * s);
        let depth_at = |s: f32| -> Option<(usize, f32)> {
            let (x, y) = (x0 + dx * s, y0 + dy * s);
            if !(x >= 0.0 && y >= 0.0 && x < w && y < h) {
                return None;
            }
            let k = y as usize * self.w + x as usize;
            Some((k, self.depth[k]))
        };
        // Start one pixel away so the ray does not find its own pixel.
        let s_start = (1.0 / pixels.max(1.0)) * s_max;
        let j = jitter(i);
        let mut s_prev = s_start;
        let mut z_prev = z_at(s_prev);
        for step in 0..steps {
            let s = (s_start + (step as f32 + j) * ds).min(s_max);
            let z = z_at(s);
            let Some((_, d)) = depth_at(s) else { break };
            let (lo, hi) = (z_prev.min(z), z_prev.max(z));
            if d.is_finite() && hi >= d && lo <= d * (1.0 + THICKNESS) + (hi - lo) {
                // Bisect between the last point in front and this one.
                let (mut a, mut b) = (s_prev, s);
                for _ in 0..REFINE {
                    let m = 0.5 * (a + b);
                    match depth_at(m) {
                        Some((_, dm)) if dm.is_finite() && z_at(m) >= dm => b = m,
                        _ => a = m,
                    }
                }
                let Some((k, dk)) = depth_at(b) else { break };
                if !dk.is_finite() || self.normal[k].dot(wr) >= 0.0 {
                    // The back of a surface, or a sliver: not a usable hit, keep marching.
                    s_prev = s;
                    z_prev = z;
                    continue;
                }
                let (x, y) = (x0 + dx * b, y0 + dy * b);
                let hit = self.cam.dir(x, y) * z_at(b);
                let border = x.min(w - x).min(y).min(h - y);
                let fade = (border / (0.05 * w.min(h))).clamp(0.0, 1.0);
                return Trace::Hit {
                    x,
                    y,
                    dist: (hit - p0).length(),
                    fade,
                };
            }
            s_prev = s;
            z_prev = z;
        }
        self.sky_or_miss(wr)
    }

    /// The environment along `wr` if its vanishing point is a background pixel.
    fn sky_or_miss(&self, wr: Vec3) -> Trace {
        if wr.z < -1e-4 {
            let (x, y) = self.cam.project(wr);
            if x >= 0.0 && y >= 0.0 && x < self.w as f32 && y < self.h as f32 {
                let k = y as usize * self.w + x as usize;
                if self.depth[k] == f32::INFINITY {
                    return Trace::Sky { index: k };
                }
            }
        }
        Trace::Miss
    }
}
