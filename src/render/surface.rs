//! A surface point hit by a ray, and the BSDF wrapper that applies the shading-normal policy.
//!
//! Policy (one rule for BSDF sampling, light sampling and evaluation): the **geometric**
//! normal decides which side a direction is on: reflection means wi on wo's geometric side,
//! transmission the other side. The shading normal (interpolated, normal-mapped, flipped to
//! wo's geometric side) orients the lobes and gives the cosines. A direction whose
//! shading-frame side disagrees with its geometric side contributes zero.

use crate::accel::{Hit, Ray};
use crate::bsdf::{Bsdf, BsdfSample, Kernels, LobeProbabilities};
use crate::math::Frame;
use crate::render::lights::LightCtx;
use crate::render::world::{World, mesh_uvs};
use glam::{Vec2, Vec3};

/// Geometry at a hit, before the material is looked at.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    pub p: Vec3,
    /// Unit geometric normal of the front face (counter-clockwise winding).
    pub ng: Vec3,
    /// Unit interpolated vertex normal (ng when the mesh has none), not yet flipped.
    pub ns: Vec3,
    pub uv: [Vec2; 2],
    /// Tangent (xyz) and handedness (w) for normal mapping, if the mesh has them.
    pub tangent: Option<glam::Vec4>,
    pub prim: u32,
    pub mesh: u32,
    pub material: u32,
    pub t: f32,
    /// True when the ray arrived at the front face.
    pub front: bool,
}

impl SurfaceHit {
    /// Inlined into the stages: its result, returned through memory, was copied out in
    /// 16-byte loads just after it was written (perf: a stall at those loads).
    #[inline(always)]
    pub fn new(world: &World, ray: &Ray, h: &Hit) -> Self {
        let pv = world.prim_vertices[h.prim as usize];
        let mesh = &world.scene.meshes[pv.mesh as usize];
        let idx = pv.idx;
        let tri = world.triangles[h.prim as usize];
        let (b1, b2) = (h.b1, h.b2);
        let b0 = 1.0 - b1 - b2;
        let p = tri.v0 * b0 + tri.v1 * b1 + tri.v2 * b2;
        let e1 = tri.v1 - tri.v0;
        let e2 = tri.v2 - tri.v0;
        let ng = e1.cross(e2).normalize_or(Vec3::Z);
        let ns = if mesh.normals.is_empty() {
            ng
        } else {
            let n = mesh.normals[idx[0] as usize] * b0
                + mesh.normals[idx[1] as usize] * b1
                + mesh.normals[idx[2] as usize] * b2;
            n.try_normalize().unwrap_or(ng)
        };
        let tangent = if mesh.tangents.is_empty() {
            None
        } else {
            Some(
                mesh.tangents[idx[0] as usize] * b0
                    + mesh.tangents[idx[1] as usize] * b1
                    + mesh.tangents[idx[2] as usize] * b2,
            )
        };
        SurfaceHit {
            p,
            ng,
            ns,
            uv: mesh_uvs(mesh, idx, b1, b2),
            tangent,
            prim: h.prim,
            mesh: pv.mesh,
            material: mesh.material,
            t: h.t,
            front: ray.dir.dot(ng) < 0.0,
        }
    }
}

impl SurfaceHit {
    /// Origin for a ray leaving this point in direction `dir` ([`offset_origin`] along the
    /// geometric normal).
    #[inline]
    pub fn spawn(&self, dir: Vec3) -> Vec3 {
        offset_origin(self.p, self.ng, dir)
    }
}

/// Offset a ray origin off a surface along its geometric normal, to the side of `dir`, by a
/// few ulps (Wächter & Binder 2019, "A Fast and Robust Method for Avoiding
/// Self-Intersection"): robust at any distance from the origin.
#[inline]
pub fn offset_origin(p: Vec3, ng: Vec3, dir: Vec3) -> Vec3 {
    let n = if dir.dot(ng) < 0.0 { -ng } else { ng };
    #[cfg(target_arch = "x86_64")]
    return offset_sse2(p, n);
    #[cfg(not(target_arch = "x86_64"))]
    return offset_scalar(p, n);
}

const OFFSET_ORIGIN: f32 = 1.0 / 32.0;
const OFFSET_FLOAT_SCALE: f32 = 1.0 / 65536.0;
const OFFSET_INT_SCALE: f32 = 256.0;

/// The offset, one component at a time: the definition (release arithmetic: the integer
/// sums wrap, which only an absurd normal could reach).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
fn offset_scalar(p: Vec3, n: Vec3) -> Vec3 {
    let shift = |p: f32, n: f32| {
        let of = (OFFSET_INT_SCALE * n) as i32;
        let of = if p < 0.0 { of.wrapping_neg() } else { of };
        let pi = f32::from_bits((p.to_bits() as i32).wrapping_add(of) as u32);
        if p.abs() < OFFSET_ORIGIN {
            p + OFFSET_FLOAT_SCALE * n
        } else {
            pi
        }
    };
    Vec3::new(shift(p.x, n.x), shift(p.y, n.y), shift(p.z, n.z))
}

/// [`offset_scalar`] for the three components at once in SSE2 (part of x86-64, so no
/// detection), bit for bit: `f32 as i32` saturates and sends NaN to 0, where `cvttps` gives
/// i32::MIN for both; the two masks below restore Rust's result. Measured: the scalar form
/// was about 50 instructions a call, 3 calls per path vertex.
#[cfg(target_arch = "x86_64")]
#[inline]
fn offset_sse2(p: Vec3, n: Vec3) -> Vec3 {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 CPU; these intrinsics only compute on registers.
    unsafe {
        let pv = _mm_set_ps(0.0, p.z, p.y, p.x);
        let nv = _mm_set_ps(0.0, n.z, n.y, n.x);
        let x = _mm_mul_ps(_mm_set1_ps(OFFSET_INT_SCALE), nv);
        let of = _mm_cvttps_epi32(x);
        // x >= 2^31 (i32::MIN from cvttps): i32::MAX; NaN: 0.
        let of = _mm_xor_si128(
            of,
            _mm_castps_si128(_mm_cmpge_ps(x, _mm_set1_ps(2_147_483_648.0))),
        );
        let of = _mm_and_si128(of, _mm_castps_si128(_mm_cmpord_ps(x, x)));
        // -of where p < 0: (of ^ m) - m with m all ones.
        let neg = _mm_castps_si128(_mm_cmplt_ps(pv, _mm_setzero_ps()));
        let of = _mm_sub_epi32(_mm_xor_si128(of, neg), neg);
        let pi = _mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(pv), of));
        let pf = _mm_add_ps(pv, _mm_mul_ps(_mm_set1_ps(OFFSET_FLOAT_SCALE), nv));
        let near = _mm_cmplt_ps(
            _mm_andnot_ps(_mm_set1_ps(-0.0), pv),
            _mm_set1_ps(OFFSET_ORIGIN),
        );
        let r = _mm_or_ps(_mm_and_ps(near, pf), _mm_andnot_ps(near, pi));
        Vec3::new(
            _mm_cvtss_f32(r),
            _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(r, r)),
            _mm_cvtss_f32(_mm_shuffle_ps::<0b10_10_10_10>(r, r)),
        )
    }
}

/// A hit point with its material evaluated: what the integrator scatters from.
#[derive(Clone, Copy, Debug)]
pub struct Shading {
    pub hit: SurfaceHit,
    /// Geometric normal flipped to the viewer's side.
    pub ng: Vec3,
    /// Shading frame, its normal flipped to the viewer's geometric side.
    pub frame: Frame,
    /// The BSDF (the material's evaluated parameters are `bsdf.params`); its lobe floor is
    /// set when the point is shaded ([`Shading::with_lobe_floor`]), so that the selection
    /// probabilities below agree with it.
    pub bsdf: Bsdf,
    /// Direction toward the viewer (world), and in the shading frame.
    pub wo: Vec3,
    pub wo_local: Vec3,
    /// The BSDF's lobe-selection probabilities for `wo_local`, computed once per vertex for
    /// the BSDF sample and every light sample's density.
    probs: LobeProbabilities,
    /// What light selection needs of this point ([`Shading::light_ctx`]), built once with
    /// the rest and lent out (it was assembled anew for each light sample and for the MIS
    /// state, through stack temporaries).
    ctx: LightCtx,
    /// Emitted radiance toward the viewer (front face only unless two-sided).
    pub le: Vec3,
    /// A back face of a one-sided material: black, no scattering, no emission.
    pub absorbing: bool,
}

impl Shading {
    /// Evaluate the material at `hit` seen from direction `wo` (unit, toward the viewer).
    /// Inlined, as [`Shading::with_lobe_floor`] is: out of line, its result was
    /// built on the stack and copied out.
    #[inline(always)]
    pub fn new(world: &World, hit: &SurfaceHit, wo: Vec3) -> Self {
        Self::with_lobe_floor(world, hit, wo, 0.0)
    }

    /// [`Shading::new`] with a floor on the BSDF's lobe-selection probabilities
    /// ([`Bsdf::with_lobe_floor`]; 0 = none), e.g. at the camera ray's first hit.
    #[inline(always)]
    pub fn with_lobe_floor(world: &World, hit: &SurfaceHit, wo: Vec3, floor: f32) -> Self {
        let mat = &world.scene.materials[hit.material as usize];
        // Untextured materials were evaluated once, when the world was built.
        let (point, bsdf) = match world.constant_material(hit.material) {
            Some(c) => c,
            None => {
                let p = mat.eval(&world.scene.textures, &hit.uv);
                (p, Bsdf::new(&p.params))
            }
        };
        let bsdf = bsdf.with_lobe_floor(floor);
        let ng = if wo.dot(hit.ng) >= 0.0 {
            hit.ng
        } else {
            -hit.ng
        };
        let absorbing = !hit.front && !mat.double_sided;
        // Shading normal: normal-mapped, flipped to the viewer's geometric side.
        let mut ns = if hit.ns.dot(ng) < 0.0 {
            -hit.ns
        } else {
            hit.ns
        };
        if let Some(nt) = point.normal_ts {
            let (t, w) = match hit.tangent {
                Some(t4) => (t4.truncate(), if t4.w < 0.0 { -1.0 } else { 1.0 }),
                None => (world.dpdu(hit.prim), 1.0),
            };
            // The tangent frame follows the unflipped vertex normal; flip the result after.
            let base = Frame::from_normal_tangent(hit.ns, t);
            let mapped = (base.s * nt.x + base.t * (nt.y * w) + hit.ns * nt.z)
                .try_normalize()
                .unwrap_or(hit.ns);
            ns = if mapped.dot(ng) < 0.0 {
                -mapped
            } else {
                mapped
            };
        }
        // A shading normal that puts the viewer below its horizon gives no valid lobes:
        // fall back to the geometric normal there.
        if wo.dot(ns) <= 1e-4 {
            ns = ng;
        }
        // The BSDF is isotropic: any frame around the shading normal will do.
        let frame = Frame::from_normal(ns);
        let emits = !absorbing && (hit.front || mat.emission_two_sided);
        let le = if emits { point.emission } else { Vec3::ZERO };
        let wo_local = frame.to_local(wo);
        let ctx = LightCtx {
            p: hit.p,
            n: ng,
            transmits: bsdf.params.transparency > 0.0 && !bsdf.is_smooth(),
        };
        Shading {
            hit: *hit,
            ng,
            frame,
            bsdf,
            wo,
            wo_local,
            probs: bsdf.lobe_probabilities(wo_local),
            ctx,
            le,
            absorbing,
        }
    }

    /// Is the world direction `wi` consistent between geometric and shading sides?
    #[inline]
    fn consistent(&self, wi: Vec3, wi_local: Vec3) -> bool {
        let geo = wi.dot(self.ng);
        (geo > 0.0 && wi_local.z > 0.0) || (geo < 0.0 && wi_local.z < 0.0)
    }

    /// Lobe kernels toward the world direction `wi` (zero where the policy says so).
    #[inline]
    pub fn eval_kernels(&self, wi: Vec3) -> Kernels {
        let wi_l = self.frame.to_local(wi);
        if !self.consistent(wi, wi_l) {
            return Kernels::default();
        }
        self.bsdf.eval_kernels(self.wo_local, wi_l)
    }

    /// The BSDF sample's density for the world direction `wi` (zero where the policy says so).
    #[inline]
    pub fn pdf(&self, wi: Vec3) -> f32 {
        self.eval_with_pdf(wi).1
    }

    /// [`Shading::eval_kernels`] and [`Shading::pdf`] at once (the same numbers).
    #[inline]
    pub fn eval_with_pdf(&self, wi: Vec3) -> (Kernels, f32) {
        let wi_l = self.frame.to_local(wi);
        if !self.consistent(wi, wi_l) {
            return (Kernels::default(), 0.0);
        }
        self.bsdf.eval_with_pdf(&self.probs, self.wo_local, wi_l)
    }

    /// Sample a world direction; `None` when the sample does not exist or breaks the policy.
    /// Inlined into the tracers: its ~100-byte result, returned through memory, was read
    /// back with other widths than it was written (store-forwarding stalls, perf).
    #[inline(always)]
    pub fn sample(&self, u_lobe: f32, u: Vec2) -> Option<(Vec3, BsdfSample)> {
        let s = self
            .bsdf
            .sample_with(&self.probs, self.wo_local, u_lobe, u)?;
        let wi = self.frame.to_world(s.wi).normalize();
        if !self.consistent(wi, s.wi) {
            return None;
        }
        Some((wi, s))
    }

    /// The lobe-selection probabilities at this point (the BSDF sample's and the light
    /// samples' densities use them).
    #[inline]
    pub fn probabilities(&self) -> &LobeProbabilities {
        &self.probs
    }

    /// Can a path cross this surface by a smooth pane's straight-through transmission?
    #[inline]
    pub fn can_cross(&self) -> bool {
        self.bsdf.transmission_probability(self.wo_local) > 0.0
    }

    /// |cos| between a world direction and the shading normal.
    #[inline]
    pub fn abs_cos(&self, wi: Vec3) -> f32 {
        wi.dot(self.frame.n).abs()
    }

    /// What light selection needs of this point: position, the viewer-side geometric
    /// normal (a direction below it contributes nothing, see the policy above), and whether
    /// light from behind counts (only a rough transmission lobe evaluates there; a smooth
    /// pane's delta lobe cannot be reached by light sampling).
    #[inline]
    pub fn light_ctx(&self) -> &LightCtx {
        &self.ctx
    }

    /// Origin for a ray leaving this point in direction `dir`.
    #[inline]
    pub fn spawn(&self, dir: Vec3) -> Vec3 {
        self.hit.spawn(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE2 offset gives the definition's bits, for ordinary and degenerate input.
    #[test]
    fn offset_origin_matches_its_definition() {
        let mut rng = 0x9e37_79b9_u32;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            rng
        };
        let special = [
            0.0,
            -0.0,
            1.0 / 32.0,
            -1.0 / 32.0,
            f32::from_bits((1.0f32 / 32.0).to_bits() - 1),
            1e-30,
            -1e-30,
            1.0,
            -1.0,
            3e38,
            -3e38,
            8.4e6,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::MAX,
            f32::MIN_POSITIVE,
            2_147_483_648.0 / 256.0,
            -2_147_483_648.0 / 256.0,
            1e9,
            -1e9,
        ];
        let mut vals: Vec<f32> = special.to_vec();
        for _ in 0..3000 {
            let r = next();
            // Random bits (any float), and moderate values of either sign.
            vals.push(f32::from_bits(r));
            vals.push((r as f32 / u32::MAX as f32 - 0.5) * 40.0);
        }
        let bits = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        for (i, &a) in vals.iter().enumerate() {
            for k in 0..8 {
                let b = vals[(i * 7 + k * 131 + 1) % vals.len()];
                let c = vals[(i * 13 + k * 17 + 2) % vals.len()];
                let p = Vec3::new(a, b, c);
                let n = Vec3::new(c, a, b);
                let unit = n.normalize_or(Vec3::Z);
                for n in [n, unit] {
                    for dir in [n, -n] {
                        let m = if dir.dot(n) < 0.0 { -n } else { n };
                        assert_eq!(
                            bits(offset_origin(p, n, dir)),
                            bits(offset_scalar(p, m)),
                            "p {p} n {n} dir {dir}"
                        );
                    }
                }
            }
        }
    }
}
