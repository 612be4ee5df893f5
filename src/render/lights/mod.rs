//! The lights the integrator samples for next-event estimation, and the densities MIS needs
//! when a BSDF-sampled ray finds a light by itself.
//!
//! Lights: emissive triangles, point and spot lights (the *finite* lights), and directional
//! lights, sun disks and the environment (the *distant* lights). How next-event estimation
//! samples them is decided by one rule, [`LightSampler::Tree`] (the default):
//!
//! - **One light sample per group.** The finite lights and the distant lights are two
//!   groups ([`LightGroup`]); at every vertex next-event estimation takes one light sample
//!   from each group the scene has (two shadow rays where both can reach the point, one
//!   where only one can). Neither group's power takes samples from the other, so a sun
//!   indoors never starves the lamps, and the lamps never starve a point the sun lights
//!   through a window; each group's estimate is what it would be if the group were alone.
//!   (A single sample shared by the groups must guess the split, and no guess is safe: a
//!   share by power or unoccluded irradiance sends most shadow rays to a sun most points
//!   of a room cannot see, and a fixed half, this rule's former version, costs a sunlit
//!   point about three times the sun's variance where the sun is one of two distant lights:
//!   a visibility-like estimate taken with probability p has relative variance 1/p - 1,
//!   1.1 for the living room's sun at the power rule's p = 0.48, 3.2 at half of that. The
//!   price of splitting is one more shadow ray per vertex.)
//! - The finite lights sit in a light hierarchy (`tree/`, Conty Estevez & Kulla 2018):
//!   each is chosen with a probability that follows its importance at the point, from
//!   distance, the emitters' orientation and the receiver's normal (`bounds.rs`).
//! - Among the distant lights that can reach the point, one is chosen in proportion to its
//!   power: they share the same apertures (windows), so their powers compare fairly.
//! - "Can reach" uses the receiver's side: an opaque receiver takes nothing from below its
//!   geometric horizon (a distant light wholly below it, or a finite cluster wholly behind
//!   it, gets probability zero); a receiver with rough transmission takes light from both
//!   sides. Where no distant light can reach the point the distant group takes no sample;
//!   where no finite light can, the hierarchy's walk returns a light that gives nothing.
//!
//! [`LightSampler::Power`] is the former rule, kept as a runtime setting for before/after
//! comparisons: a single group, every light in proportion to its power, wherever the point.
//!
//! The selection probability is a pure function of the receiver ([`LightCtx`]: point,
//! normal, side rule) and the light, so [`LightSet::pmf`], the densities for MIS
//! ([`LightSet::pdf_triangle`], [`LightSet::escaped_radiance_mis`]) and sampling agree to the
//! last bit. For MIS each group is one light-sampling technique with one sample: a light
//! found by a BSDF-sampled ray is weighted against the density of its own group's sample.
//! Sampling is allocation-free. Densities are per unit solid angle at the receiving point
//! and include the selection probability; delta lights report the selection probability and
//! `delta = true`.

mod bounds;
mod bounds8;
mod build;
mod emitter;
mod envmap;
mod tree;

use crate::accel::Triangle;
use crate::math::distribution::Distribution1D;
use crate::math::{ONE_MINUS_EPS, luminance, warp};
use crate::render::world::PrimRef;
use crate::scene::{Light, Scene};
use bounds::LightBounds;
use emitter::{Emitter, mean};
pub use emitter::{TriangleLight, TrianglePoint};
pub use envmap::EnvSampler;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use tree::LightTree;

/// How next-event estimation chooses a light (written into `meta.json`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum LightSampler {
    /// One light sample from the hierarchy of finite lights and one from the distant lights
    /// (by power among those that reach the point) at every vertex (default).
    #[default]
    Tree,
    /// One light sample per vertex, every light in proportion to its power, wherever the
    /// shading point (the former rule).
    Power,
}

/// A set of lights next-event estimation takes one sample from (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightGroup {
    /// Every light, by power ([`LightSampler::Power`]).
    All,
    /// Emissive triangles, point and spot lights, by the hierarchy.
    Finite,
    /// Directional lights, sun disks and the environment, by power among those that reach
    /// the point.
    Distant,
}

/// What light selection knows of the receiving point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightCtx {
    pub p: Vec3,
    /// Unit geometric normal on the viewer's side.
    pub n: Vec3,
    /// Light from behind the surface counts (the BSDF has a rough transmission lobe).
    pub transmits: bool,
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
    /// The light's number (see [`LightSet::pmf`]).
    pub light: u32,
}

pub struct LightSet {
    /// Finite lights first (`0..n_finite`, the hierarchy's light numbers), then distant ones.
    emitters: Vec<Emitter>,
    n_finite: usize,
    tree: LightTree,
    /// Weight of each distant light within its group (its power).
    distant_weight: Vec<f32>,
    /// Selection by power (the [`LightSampler::Power`] rule).
    power: Option<Distribution1D>,
    strategy: LightSampler,
    /// The groups next-event estimation samples, one light each (a scene constant).
    groups: Vec<LightGroup>,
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
        radius: f32,
        strategy: LightSampler,
    ) -> Self {
        let mut emitters = Vec::new();
        let mut bounds = Vec::new();
        let mut power = Vec::new();
        let mut prim_light = vec![u32::MAX; prims.len()];
        let disk = PI * radius * radius;
        let env = scene.environment.as_ref().and_then(EnvSampler::new);
        // Finite lights: emissive triangles, then point and spot lights.
        for (i, pr) in prims.iter().enumerate() {
            let material = scene.meshes[pr.mesh as usize].material;
            let mat = &scene.materials[material as usize];
            let t = tris[i];
            let (e1, e2) = (t.v1 - t.v0, t.v2 - t.v0);
            let area = 0.5 * e1.cross(e2).length();
            let phi = mean(mat.emission) * area;
            if !mat.is_emissive() || !(area > 0.0) || !(phi > 0.0 && phi.is_finite()) {
                continue;
            }
            let n = e1.cross(e2).normalize();
            prim_light[i] = emitters.len() as u32;
            let e = Emitter::Triangle(TriangleLight {
                prim: i as u32,
                material,
                v0: t.v0,
                e1,
                e2,
                n,
                area,
            });
            let two = mat.emission_two_sided;
            power.push(e.power(luminance(mat.emission), two, disk, None));
            emitters.push(e);
            bounds.push(LightBounds {
                lo: t.v0.min(t.v1).min(t.v2),
                hi: t.v0.max(t.v1).max(t.v2),
                axis: n,
                theta_o: 0.0,
                theta_e: 0.5 * PI,
                phi,
                two_sided: two,
            });
        }
        for l in &scene.lights {
            let (e, b) = match *l {
                Light::Point {
                    position,
                    intensity,
                } => (
                    Emitter::Point {
                        position,
                        intensity,
                    },
                    LightBounds {
                        lo: position,
                        hi: position,
                        axis: Vec3::Z,
                        theta_o: PI,
                        theta_e: 0.5 * PI,
                        phi: mean(intensity),
                        two_sided: false,
                    },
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
                    let direction = direction.normalize();
                    let e = Emitter::Spot {
                        position,
                        direction,
                        intensity,
                        cos_inner,
                        cos_outer,
                    };
                    let b = LightBounds {
                        lo: position,
                        hi: position,
                        axis: direction,
                        theta_o: 0.0,
                        theta_e: cos_outer.clamp(-1.0, 1.0).acos(),
                        phi: mean(intensity),
                        two_sided: false,
                    };
                    (e, b)
                }
                _ => continue,
            };
            if !(b.phi > 0.0 && b.phi.is_finite() && b.lo.is_finite()) {
                continue;
            }
            power.push(e.power(0.0, false, disk, None));
            emitters.push(e);
            bounds.push(b);
        }
        let n_finite = emitters.len();
        // Distant lights: directional, sun disks, the environment.
        let mut sun_indices = Vec::new();
        for l in &scene.lights {
            let e = match *l {
                Light::Directional {
                    direction,
                    irradiance,
                } => Emitter::Directional {
                    direction: direction.normalize(),
                    irradiance,
                },
                Light::Sun {
                    direction,
                    half_angle,
                    radiance,
                } => {
                    sun_indices.push(emitters.len() as u32);
                    Emitter::Sun {
                        direction: direction.normalize(),
                        cos_max: half_angle.cos(),
                        radiance,
                    }
                }
                _ => continue,
            };
            power.push(e.power(0.0, false, disk, None));
            emitters.push(e);
        }
        let env_index = env.as_ref().map(|e| {
            power.push(Emitter::Environment.power(0.0, false, disk, Some(e)));
            emitters.push(Emitter::Environment);
            (emitters.len() - 1) as u32
        });
        let groups = match strategy {
            LightSampler::Power if !emitters.is_empty() => vec![LightGroup::All],
            LightSampler::Power => vec![],
            LightSampler::Tree => [
                (n_finite > 0).then_some(LightGroup::Finite),
                (emitters.len() > n_finite).then_some(LightGroup::Distant),
            ]
            .into_iter()
            .flatten()
            .collect(),
        };
        LightSet {
            groups,
            n_finite,
            tree: LightTree::build(&bounds),
            distant_weight: power[n_finite..].to_vec(),
            power: (!emitters.is_empty()).then(|| Distribution1D::new(&power)),
            emitters,
            strategy,
            prim_light,
            env,
            env_index,
            sun_indices,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// Number of lights (the range of light numbers [`LightSet::pmf`] takes).
    pub fn len(&self) -> usize {
        self.emitters.len()
    }

    pub fn strategy(&self) -> LightSampler {
        self.strategy
    }

    pub fn environment(&self) -> Option<&EnvSampler> {
        self.env.as_ref()
    }

    /// Light number of an emissive primitive.
    pub fn triangle_light(&self, prim: u32) -> Option<u32> {
        self.prim_light
            .get(prim as usize)
            .copied()
            .filter(|&l| l != u32::MAX)
    }

    /// The groups next-event estimation takes one light sample from at every vertex, in
    /// the order it draws their random numbers (the same for every point of the scene).
    pub fn groups(&self) -> &[LightGroup] {
        &self.groups
    }

    /// The environment's sampler and the position in [`LightSet::groups`] of the group whose
    /// sample may choose it (for prefetching its sample ahead), if the scene has one.
    pub fn environment_group(&self) -> Option<(usize, &EnvSampler)> {
        let env = self.env.as_ref()?;
        let g = self
            .groups
            .iter()
            .position(|g| matches!(g, LightGroup::All | LightGroup::Distant))?;
        Some((g, env))
    }

    /// The group whose sample may choose light `light`.
    pub fn group_of(&self, light: u32) -> LightGroup {
        match self.strategy {
            LightSampler::Power => LightGroup::All,
            LightSampler::Tree if (light as usize) < self.n_finite => LightGroup::Finite,
            LightSampler::Tree => LightGroup::Distant,
        }
    }

    /// The sum of the weights of the distant lights that can reach the receiver `ctx`.
    #[inline]
    fn distant_sum(&self, ctx: &LightCtx) -> f32 {
        let mut sum = 0.0;
        for (j, e) in self.emitters[self.n_finite..].iter().enumerate() {
            if e.distant_reaches(ctx.n, ctx.transmits) {
                sum += self.distant_weight[j];
            }
        }
        sum
    }

    /// Choose a light of `group` for the receiver `ctx` with the uniform number `u`: (light
    /// number, probability). None when no light of the group can reach the point.
    #[inline]
    pub fn select(&self, ctx: &LightCtx, group: LightGroup, u: f32) -> Option<(u32, f32)> {
        match (self.strategy, group) {
            (LightSampler::Power, LightGroup::All) => {
                let (i, p, _) = self.power.as_ref()?.sample(u);
                Some((i as u32, p))
            }
            // No separate test of the root's importance (it would cost one more importance
            // per sample): where it is zero no light of the tree can light the point, the
            // walk goes on where its nodes say nothing, and the light it returns gives
            // nothing there (its kernels or its emission toward the point are zero), so no
            // shadow ray is traced; the walk's probability is still what `pmf` says.
            (LightSampler::Tree, LightGroup::Finite) => {
                self.tree.sample(ctx, u.clamp(0.0, ONE_MINUS_EPS))
            }
            (LightSampler::Tree, LightGroup::Distant) => {
                let sum = self.distant_sum(ctx);
                if !(sum > 0.0) {
                    return None;
                }
                let target = u * sum;
                let mut acc = 0.0;
                let mut chosen = None;
                for (j, e) in self.emitters[self.n_finite..].iter().enumerate() {
                    if e.distant_reaches(ctx.n, ctx.transmits) && self.distant_weight[j] > 0.0 {
                        chosen = Some(j);
                        acc += self.distant_weight[j];
                        if target < acc {
                            break;
                        }
                    }
                }
                let j = chosen?;
                Some(((self.n_finite + j) as u32, self.distant_weight[j] / sum))
            }
            _ => None,
        }
    }

    /// Probability that the sample of light `light`'s group ([`LightSet::group_of`]) chooses
    /// it for the receiver `ctx`. Over the lights of one group the probabilities sum to one,
    /// except for the distant group where none of its lights can reach the point (all zero:
    /// it takes no sample there).
    #[inline]
    pub fn pmf(&self, ctx: &LightCtx, light: u32) -> f32 {
        let l = light as usize;
        if l >= self.emitters.len() {
            return 0.0;
        }
        if self.strategy == LightSampler::Power {
            return self.power.as_ref().map_or(0.0, |d| d.pmf(l));
        }
        if l >= self.n_finite {
            if !self.emitters[l].distant_reaches(ctx.n, ctx.transmits) {
                return 0.0;
            }
            let sum = self.distant_sum(ctx);
            if !(sum > 0.0) {
                return 0.0;
            }
            self.distant_weight[l - self.n_finite] / sum
        } else {
            self.tree.pmf(ctx, light)
        }
    }

    /// Radiance of the distant lights (environment plus sun disks) along an escaping ray.
    pub fn escaped_radiance(&self, dir: Vec3) -> Vec3 {
        self.escaped_radiance_mis(dir, None)
    }

    /// Radiance along an escaping ray; with `from = (receiver, bsdf_pdf)`, each distant
    /// light's term carries its MIS weight (power heuristic) against that BSDF density, with
    /// the light density light sampling would have had at that receiver; without it weight 1.
    pub fn escaped_radiance_mis(&self, dir: Vec3, from: Option<(&LightCtx, f32)>) -> Vec3 {
        let weight = |light: u32| match from {
            Some((ctx, b)) => power_heuristic(b, self.pdf_distant(light, ctx, dir)),
            None => 1.0,
        };
        let mut l = Vec3::ZERO;
        if let (Some(e), Some(i)) = (&self.env, self.env_index) {
            l += e.radiance(dir) * weight(i);
        }
        for &i in &self.sun_indices {
            if let Emitter::Sun {
                direction,
                cos_max,
                radiance,
            } = self.emitters[i as usize]
            {
                if dir.dot(direction) >= cos_max {
                    l += radiance * weight(i);
                }
            }
        }
        l
    }

    /// Density (solid angle at `ctx.p`, selection included) with which light sampling would
    /// have produced direction `dir` from distant light `light` (0 for delta and finite
    /// lights).
    pub fn pdf_distant(&self, light: u32, ctx: &LightCtx, dir: Vec3) -> f32 {
        let pdf = match self.emitters.get(light as usize) {
            Some(Emitter::Environment) => self.env.as_ref().map_or(0.0, |e| e.pdf(dir)),
            Some(&Emitter::Sun {
                direction, cos_max, ..
            }) if dir.dot(direction) >= cos_max => warp::uniform_cone_pdf(cos_max),
            _ => return 0.0,
        };
        self.pmf(ctx, light) * pdf
    }

    /// Density (solid angle at `ctx.p`, selection included) with which light sampling would
    /// have produced the point `p` on emissive primitive `prim`.
    pub fn pdf_triangle(&self, prim: u32, ctx: &LightCtx, p: Vec3) -> f32 {
        let Some(li) = self.triangle_light(prim) else {
            return 0.0;
        };
        let Emitter::Triangle(TriangleLight { n, area, .. }) = self.emitters[li as usize] else {
            return 0.0;
        };
        let d = p - ctx.p;
        let d2 = d.length_squared();
        let cos = (n.dot(d) / d2.sqrt()).abs();
        if !(cos > 0.0) {
            return 0.0;
        }
        self.pmf(ctx, li) * d2 / (cos * area)
    }

    /// Sample a light of `group` for the receiver `ctx`: `u_sel` chooses the light, `u` the
    /// point or direction on it. `value` is the unoccluded radiance arriving (for triangles
    /// left to the caller, who applies the emitter's face rule and textures).
    #[inline]
    pub fn sample(
        &self,
        ctx: &LightCtx,
        group: LightGroup,
        u_sel: f32,
        u: Vec2,
    ) -> Option<LightSample> {
        let (i, prob) = self.select(ctx, group, u_sel)?;
        self.sample_chosen(i, prob, ctx, u)
    }

    /// Light `i` if it is an emissive triangle.
    #[inline(always)]
    pub fn triangle(&self, i: u32) -> Option<&TriangleLight> {
        match self.emitters.get(i as usize) {
            Some(Emitter::Triangle(t)) => Some(t),
            _ => None,
        }
    }

    /// [`LightSet::sample`] once light `i` was chosen with probability `prob`.
    #[inline]
    pub fn sample_chosen(&self, i: u32, prob: f32, ctx: &LightCtx, u: Vec2) -> Option<LightSample> {
        let mut ls = self.emitters[i as usize].sample(ctx.p, u, self.env.as_ref())?;
        ls.pdf *= prob;
        ls.light = i;
        (ls.pdf > 0.0).then_some(ls)
    }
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
