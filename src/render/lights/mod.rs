//! The lights the integrator samples for next-event estimation, chosen by power: emissive
//! triangles (sampled by area), point and spot lights, directional lights, the sun disk and
//! the environment (importance-sampled). Also the densities that MIS needs when a BSDF-sampled
//! ray finds a light by itself.
//!
//! Densities are per unit solid angle at the receiving point and include the probability of
//! choosing the light; delta lights report their selection probability and `delta = true`.

mod envmap;

use crate::accel::Triangle;
use crate::math::distribution::Distribution1D;
use crate::math::{Frame, luminance, warp};
use crate::render::world::PrimRef;
use crate::scene::{Light, Scene};
use envmap::EnvSampler;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
enum LightKind {
    /// An emissive triangle: its primitive, first vertex, edges, unit normal and area.
    Triangle {
        prim: u32,
        v0: Vec3,
        e1: Vec3,
        e2: Vec3,
        n: Vec3,
        area: f32,
    },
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
        direction: Vec3,
        irradiance: Vec3,
    },
    Sun {
        direction: Vec3,
        cos_max: f32,
        radiance: Vec3,
    },
    Environment,
}

/// A sampled point on an emissive triangle.
#[derive(Clone, Copy, Debug)]
pub struct LightPoint {
    pub p: Vec3,
    /// Unit geometric (front-face) normal.
    pub n: Vec3,
    pub prim: u32,
    /// Barycentrics of vertices 1 and 2.
    pub b: Vec2,
}

/// A light sample seen from a receiving point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the receiver toward the light.
    pub wi: Vec3,
    /// Distance to the light point (infinite for distant lights).
    pub dist: f32,
    /// The sampled point on an emissive triangle and its primitive (for the shadow ray).
    pub point: Option<LightPoint>,
    /// Radiance (or, for delta lights, intensity / dist^2 or irradiance) arriving.
    pub value: Vec3,
    pub pdf: f32,
    pub delta: bool,
}

pub struct LightSet {
    kinds: Vec<LightKind>,
    select: Option<Distribution1D>,
    /// Light index of each primitive (u32::MAX when it does not emit).
    prim_light: Vec<u32>,
    env: Option<EnvSampler>,
    env_index: Option<u32>,
    sun_indices: Vec<u32>,
}

impl LightSet {
    pub fn new(
        scene: &Scene,
        prims: &[PrimRef],
        tris: &[Triangle],
        _center: Vec3,
        radius: f32,
    ) -> Self {
        let mut kinds = Vec::new();
        let mut power = Vec::new();
        let mut prim_light = vec![u32::MAX; prims.len()];
        let disk = PI * radius * radius;
        for (i, pr) in prims.iter().enumerate() {
            let mat = &scene.materials[scene.meshes[pr.mesh as usize].material as usize];
            if !mat.is_emissive() {
                continue;
            }
            let t = tris[i];
            let area = 0.5 * (t.v1 - t.v0).cross(t.v2 - t.v0).length();
            if !(area > 0.0) {
                continue;
            }
            let sides = if mat.emission_two_sided { 2.0 } else { 1.0 };
            prim_light[i] = kinds.len() as u32;
            let (e1, e2) = (t.v1 - t.v0, t.v2 - t.v0);
            kinds.push(LightKind::Triangle {
                prim: i as u32,
                v0: t.v0,
                e1,
                e2,
                n: e1.cross(e2).normalize(),
                area,
            });
            power.push(luminance(mat.emission) * area * PI * sides);
        }
        let mut sun_indices = Vec::new();
        for l in &scene.lights {
            let (kind, p) = match *l {
                Light::Point {
                    position,
                    intensity,
                } => (
                    LightKind::Point {
                        position,
                        intensity,
                    },
                    4.0 * PI * luminance(intensity),
                ),
                Light::Spot {
                    position,
                    direction,
                    intensity,
                    inner_cone,
                    outer_cone,
                } => {
                    let cos_outer = outer_cone.cos();
                    let cos_inner = inner_cone.cos().max(cos_outer + 1e-6);
                    let p = 2.0 * PI * (1.0 - 0.5 * (cos_inner + cos_outer)) * luminance(intensity);
                    (
                        LightKind::Spot {
                            position,
                            direction: direction.normalize(),
                            intensity,
                            cos_inner,
                            cos_outer,
                        },
                        p,
                    )
                }
                Light::Directional {
                    direction,
                    irradiance,
                } => (
                    LightKind::Directional {
                        direction: direction.normalize(),
                        irradiance,
                    },
                    disk * luminance(irradiance),
                ),
                Light::Sun {
                    direction,
                    half_angle,
                    radiance,
                } => {
                    let cos_max = half_angle.cos();
                    sun_indices.push(kinds.len() as u32);
                    let solid = 2.0 * PI * (1.0 - cos_max);
                    (
                        LightKind::Sun {
                            direction: direction.normalize(),
                            cos_max,
                            radiance,
                        },
                        disk * solid * luminance(radiance),
                    )
                }
            };
            kinds.push(kind);
            power.push(p);
        }
        let env = scene.environment.as_ref().and_then(EnvSampler::new);
        let env_index = env.as_ref().map(|e| {
            kinds.push(LightKind::Environment);
            power.push(disk * 4.0 * PI * e.mean_luminance());
            (kinds.len() - 1) as u32
        });
        let select = if kinds.is_empty() {
            None
        } else {
            Some(Distribution1D::new(&power))
        };
        LightSet {
            kinds,
            select,
            prim_light,
            env,
            env_index,
            sun_indices,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }

    pub fn environment(&self) -> Option<&EnvSampler> {
        self.env.as_ref()
    }

    /// Radiance of the distant lights (environment plus sun disks) along an escaping ray.
    pub fn escaped_radiance(&self, dir: Vec3) -> Vec3 {
        self.escaped_radiance_mis(dir, None)
    }

    /// Radiance along an escaping ray; with `bsdf_pdf`, each distant light's term carries its
    /// MIS weight against that BSDF density (power heuristic), without it weight 1.
    pub fn escaped_radiance_mis(&self, dir: Vec3, bsdf_pdf: Option<f32>) -> Vec3 {
        let Some(sel) = &self.select else {
            return Vec3::ZERO;
        };
        let weight = |light: u32, pdf: f32| match bsdf_pdf {
            Some(b) => power_heuristic(b, sel.pmf[light as usize] * pdf),
            None => 1.0,
        };
        let mut l = Vec3::ZERO;
        if let (Some(e), Some(i)) = (&self.env, self.env_index) {
            let w = if bsdf_pdf.is_some() {
                weight(i, e.pdf(dir))
            } else {
                1.0
            };
            l += e.radiance(dir) * w;
        }
        for &i in &self.sun_indices {
            if let LightKind::Sun {
                direction,
                cos_max,
                radiance,
            } = self.kinds[i as usize]
            {
                if dir.dot(direction) >= cos_max {
                    l += radiance * weight(i, warp::uniform_cone_pdf(cos_max));
                }
            }
        }
        l
    }

    /// Density (solid angle at `from`, selection included) with which light sampling would
    /// have produced the point `p` on emissive primitive `prim` with unit normal `n`.
    pub fn pdf_triangle(&self, prim: u32, from: Vec3, p: Vec3) -> f32 {
        let (Some(sel), Some(&li)) = (&self.select, self.prim_light.get(prim as usize)) else {
            return 0.0;
        };
        if li == u32::MAX {
            return 0.0;
        }
        let LightKind::Triangle { n, area, .. } = self.kinds[li as usize] else {
            return 0.0;
        };
        let d = p - from;
        let d2 = d.length_squared();
        let cos = (n.dot(d) / d2.sqrt()).abs();
        if cos <= 0.0 || area <= 0.0 {
            return 0.0;
        }
        sel.pmf[li as usize] * d2 / (cos * area)
    }

    /// Sample a light as seen from point `p`. `value` is the unoccluded radiance arriving
    /// (before the emitter's face rule for triangles, which the caller applies).
    pub fn sample(&self, p: Vec3, u_sel: f32, u: Vec2) -> Option<LightSample> {
        let sel = self.select.as_ref()?;
        let (i, prob, _) = sel.sample(u_sel);
        match &self.kinds[i] {
            &LightKind::Triangle {
                prim,
                v0,
                e1,
                e2,
                n,
                area,
            } => {
                let b = warp::square_to_uniform_triangle(u);
                let q = v0 + e1 * b.x + e2 * b.y;
                let d = q - p;
                let d2 = d.length_squared();
                let dist = d2.sqrt();
                let wi = d / dist;
                let cos = n.dot(wi).abs();
                if !(cos > 1e-7) || !(dist > 0.0) {
                    return None;
                }
                Some(LightSample {
                    wi,
                    dist,
                    point: Some(LightPoint { p: q, n, prim, b }),
                    value: Vec3::ZERO, // filled by the caller from the material
                    pdf: prob * d2 / (cos * area),
                    delta: false,
                })
            }
            LightKind::Point {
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
                    pdf: prob,
                    delta: true,
                })
            }
            LightKind::Spot {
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
                let cos = (-wi).dot(*direction);
                let falloff = smooth_falloff(cos, *cos_outer, *cos_inner);
                if falloff <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    wi,
                    dist,
                    point: None,
                    value: *intensity * falloff / d2,
                    pdf: prob,
                    delta: true,
                })
            }
            LightKind::Directional {
                direction,
                irradiance,
            } => Some(LightSample {
                wi: -*direction,
                dist: f32::INFINITY,
                point: None,
                value: *irradiance,
                pdf: prob,
                delta: true,
            }),
            LightKind::Sun {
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
                    pdf: prob * warp::uniform_cone_pdf(*cos_max),
                    delta: false,
                })
            }
            LightKind::Environment => {
                let env = self.env.as_ref()?;
                let (wi, pdf) = env.sample(u)?;
                Some(LightSample {
                    wi,
                    dist: f32::INFINITY,
                    point: None,
                    value: env.radiance(wi),
                    pdf: prob * pdf,
                    delta: false,
                })
            }
        }
    }
}

/// glTF's spot falloff: smoothstep-free linear ramp in cos between the cones, squared
/// (as the glTF spec's reference implementation suggests).
#[inline]
fn smooth_falloff(cos: f32, cos_outer: f32, cos_inner: f32) -> f32 {
    let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
    t * t
}

/// Power heuristic (beta = 2) weight of strategy `a` against `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 && a2.is_finite() {
        a2 / (a2 + b2)
    } else if a2.is_infinite() {
        1.0
    } else {
        0.0
    }
}
