//! Up to eight triangles in structure-of-arrays form and their ray test, lane by lane the
//! same arithmetic as [`crate::accel::Triangle::intersect`] (Möller-Trumbore, two-sided), so
//! a lane's (t, b1, b2) are that function's bits.

use crate::accel::Triangle;
use crate::math::simd::{F32x8, cross, dot};

#[derive(Clone, Copy, Debug)]
/// 64-byte aligned: its 320 bytes are then exactly five cache lines (at 32-byte alignment
/// half the packets straddled six).
#[repr(C, align(64))]
pub struct Packet {
    /// v0, e1 = v1 - v0, e2 = v2 - v0: x, y, z each. Unused lanes are all zero (det = 0:
    /// never hit).
    pub v0: [[f32; 8]; 3],
    pub e1: [[f32; 8]; 3],
    pub e2: [[f32; 8]; 3],
    /// Primitive ids (indices of the build's triangle slice); u32::MAX in unused lanes.
    pub prim: [u32; 8],
}

impl Packet {
    /// Pack up to eight triangles (ids into `triangles`).
    pub fn new(triangles: &[Triangle], ids: &[u32]) -> Self {
        debug_assert!(ids.len() <= 8);
        let mut p = Packet {
            v0: [[0.0; 8]; 3],
            e1: [[0.0; 8]; 3],
            e2: [[0.0; 8]; 3],
            prim: [u32::MAX; 8],
        };
        for (lane, &id) in ids.iter().enumerate() {
            let t = triangles[id as usize];
            let (e1, e2) = (t.v1 - t.v0, t.v2 - t.v0);
            for a in 0..3 {
                p.v0[a][lane] = t.v0[a];
                p.e1[a][lane] = e1[a];
                p.e2[a][lane] = e2[a];
            }
            p.prim[lane] = id;
        }
        p
    }
}

/// Lanes hit in (0, tmax), and their (t, b1, b2) (meaningful in the hit lanes only).
#[inline(always)]
pub fn intersect<S: F32x8>(p: &Packet, o: [S; 3], d: [S; 3], tmax: f32) -> (u32, S, S, S) {
    let ld = |a: &[[f32; 8]; 3]| [S::load(&a[0]), S::load(&a[1]), S::load(&a[2])];
    let (v0, e1, e2) = (ld(&p.v0), ld(&p.e1), ld(&p.e2));
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    let (zero, one) = (S::splat(0.0), S::splat(1.0));
    let mut ok = S::and(det.ne(zero), det.abs().lt(S::splat(f32::INFINITY)));
    let inv = one.div(det);
    let s = [o[0].sub(v0[0]), o[1].sub(v0[1]), o[2].sub(v0[2])];
    let b1 = dot(s, pv).mul(inv);
    ok = S::and(ok, S::and(b1.ge(zero), b1.le(one)));
    let q = cross(s, e1);
    let b2 = dot(d, q).mul(inv);
    ok = S::and(ok, S::and(b2.ge(zero), b1.add(b2).le(one)));
    let t = dot(e2, q).mul(inv);
    ok = S::and(ok, S::and(t.gt(zero), t.lt(S::splat(tmax))));
    (S::bits(ok), t, b1, b2)
}
