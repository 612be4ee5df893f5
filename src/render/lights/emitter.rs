//! One light of the light set and how a point or direction on it is sampled once it has
//! been chosen: emissive triangles by area, point and spot lights (deltas), directional
//! lights (deltas), the sun disk uniformly in its cone, the environment by its own
//! importance map. Densities here exclude the probability of choosing the light.

use super::envmap::EnvSampler;
use super::{LightPoint, LightSample};
use crate::math::{Frame, luminance, warp};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// An emissive triangle: its primitive, first vertex, edges, unit normal and area.
#[derive(Clone, Copy, Debug)]
pub struct TriangleLight {
    pub prim: u32,
    /// The primitive's material.
    pub material: u32,
    pub v0: Vec3,
    pub e1: Vec3,
    pub e2: Vec3,
    pub n: Vec3,
    pub area: f32,
}

/// A point sampled on a [`TriangleLight`] as seen from a receiver.
#[derive(Clone, Copy, Debug)]
pub struct TrianglePoint {
    /// Unit direction from the receiver toward the point, and its distance.
    pub wi: Vec3,
    pub dist: f32,
    pub p: Vec3,
    /// Barycentrics of vertices 1 and 2.
    pub b: Vec2,
    /// Per unit solid angle at the receiver (the choice of the light excluded).
    pub pdf: f32,
}

impl TriangleLight {
    /// A point uniformly by area, as seen from `p`; `None` where the triangle is seen edge-on
    /// or `p` lies on it. Inlined into next-event estimation (`nee::light_request`), which
    /// keeps the point in registers (returned through memory inside a [`LightSample`], it was
    /// read back with other widths, a store-forwarding stall per light sample, perf).
    #[inline(always)]
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<TrianglePoint> {
        let b = warp::square_to_uniform_triangle(u);
        let q = self.v0 + self.e1 * b.x + self.e2 * b.y;
        let d = q - p;
        let d2 = d.length_squared();
        let dist = d2.sqrt();
        let wi = d / dist;
        let cos = self.n.dot(wi).abs();
        if !(cos > 1e-7) || !(dist > 0.0) {
            return None;
        }
        Some(TrianglePoint {
            wi,
            dist,
            p: q,
            b,
            pdf: d2 / (cos * self.area),
        })
    }
}

#[derive(Clone, Debug)]
pub enum Emitter {
    Triangle(TriangleLight),
    Point {
        position: Vec3,
        intensity: Vec3,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        intensity: Vec3,
        cos_inner: f32,
        cos_outer: f32,
    },
    Directional {
        /// Unit direction the light travels.
        direction: Vec3,
        irradiance: Vec3,
    },
    Sun {
        /// Unit direction toward the sun.
        direction: Vec3,
        cos_max: f32,
        radiance: Vec3,
    },
    Environment,
}

impl Emitter {
    /// Can this distant light reach a receiver with normal `n`? (Any direction of its
    /// support above the horizon, or either side when `transmits`.)
    pub fn distant_reaches(&self, n: Vec3, transmits: bool) -> bool {
        match self {
            Emitter::Directional { direction, .. } => transmits || -direction.dot(n) > 0.0,
            Emitter::Sun {
                direction, cos_max, ..
            } => {
                // The cone around `direction` reaches above the horizon unless its axis is
                // more than (pi/2 + half-angle) from the normal.
                let sin_max = (1.0 - cos_max * cos_max).max(0.0).sqrt();
                transmits || direction.dot(n) > -sin_max
            }
            _ => true,
        }
    }

    /// Sample the light as seen from `p`; `pdf` is per unit solid angle at `p` (or 1 for
    /// delta lights), without the selection probability; `light` is left for the caller. `value` is the unoccluded radiance
    /// arriving (for triangles left to the caller, who applies the face rule and textures).
    #[inline]
    pub fn sample(&self, p: Vec3, u: Vec2, env: Option<&EnvSampler>) -> Option<LightSample> {
        match self {
            Emitter::Triangle(t) => {
                let s = t.sample(p, u)?;
                Some(LightSample {
                    wi: s.wi,
                    dist: s.dist,
                    point: Some(LightPoint {
                        p: s.p,
                        n: t.n,
                        prim: t.prim,
                        b: s.b,
                    }),
                    value: Vec3::ZERO,
                    pdf: s.pdf,
                    delta: false,
                    light: 0,
                })
            }
            Emitter::Point {
                position,
                intensity,
            } => {
                let d = *position - p;
                let d2 = d.length_squared();
                let dist = d2.sqrt();
                Some(LightSample {
                    wi: d / dist,
                    dist,
                    point: None,
                    value: *intensity / d2,
                    pdf: 1.0,
                    delta: true,
                    light: 0,
                })
            }
            Emitter::Spot {
                position,
                direction,
                intensity,
                cos_inner,
                cos_outer,
            } => {
                let d = *position - p;
                let d2 = d.length_squared();
                let dist = d2.sqrt();
                let wi = d / dist;
                let falloff = spot_falloff((-wi).dot(*direction), *cos_outer, *cos_inner);
                if falloff <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    wi,
                    dist,
                    point: None,
                    value: *intensity * falloff / d2,
                    pdf: 1.0,
                    delta: true,
                    light: 0,
                })
            }
            Emitter::Directional {
                direction,
                irradiance,
            } => Some(LightSample {
                wi: -*direction,
                dist: f32::INFINITY,
                point: None,
                value: *irradiance,
                pdf: 1.0,
                delta: true,
                light: 0,
            }),
            Emitter::Sun {
                direction,
                cos_max,
                radiance,
            } => {
                let local = warp::square_to_uniform_cone(u, *cos_max);
                let wi = Frame::from_normal(*direction).to_world(local).normalize();
                Some(LightSample {
                    wi,
                    dist: f32::INFINITY,
                    point: None,
                    value: *radiance,
                    pdf: warp::uniform_cone_pdf(*cos_max),
                    delta: false,
                    light: 0,
                })
            }
            Emitter::Environment => {
                let env = env?;
                let (wi, pdf) = env.sample(u)?;
                Some(LightSample {
                    wi,
                    dist: f32::INFINITY,
                    point: None,
                    value: env.radiance(wi),
                    pdf,
                    delta: false,
                    light: 0,
                })
            }
        }
    }

    /// Power for the selection by power (the old strategy, and the weights among distant
    /// lights): luminous flux for finite lights (`emission` is the luminance of a triangle's
    /// radiance), irradiance times the scene's disk `disk` for distant ones.
    pub fn power(
        &self,
        emission: f32,
        two_sided: bool,
        disk: f32,
        env: Option<&EnvSampler>,
    ) -> f32 {
        match self {
            Emitter::Triangle(TriangleLight { area, .. }) => {
                emission * area * PI * if two_sided { 2.0 } else { 1.0 }
            }
            Emitter::Point { intensity, .. } => 4.0 * PI * luminance(*intensity),
            Emitter::Spot {
                intensity,
                cos_inner,
                cos_outer,
                ..
            } => 2.0 * PI * (1.0 - 0.5 * (cos_inner + cos_outer)) * luminance(*intensity),
            Emitter::Directional { irradiance, .. } => disk * luminance(*irradiance),
            Emitter::Sun {
                cos_max, radiance, ..
            } => disk * 2.0 * PI * (1.0 - cos_max) * luminance(*radiance),
            Emitter::Environment => disk * 4.0 * PI * env.map_or(0.0, |e| e.mean_luminance()),
        }
    }
}

/// Channel mean: the scalar the selection weights use (never zero for a light that emits in
/// any channel).
#[inline]
pub fn mean(c: Vec3) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

/// glTF's spot falloff: a linear ramp in cos between the cones, squared (as the glTF spec's
/// reference implementation suggests).
#[inline]
pub fn spot_falloff(cos: f32, cos_outer: f32, cos_inner: f32) -> f32 {
    let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
    t * t
}
