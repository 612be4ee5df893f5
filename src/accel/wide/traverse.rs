//! Front-to-back traversal of the 8-wide BVH for one ray: each node's eight boxes in one
//! SIMD slab test, the children hit pushed farthest first, leaves tested a packet of eight
//! triangles at a time. Closest hit (`closest`) and any hit (`any`), both with the caller's
//! filter applied to every candidate, nearest candidate first within a packet.

use super::packet::{self, Packet};
use super::{EMPTY, LEAF, WideBvh};
use crate::accel::{Hit, Ray};
use crate::math::simd::F32x8;
use std::mem::MaybeUninit;

/// Far distances are scaled up by this (1 + 2 gamma_3, Ize 2013, "Robust BVH Ray
/// Traversal") so that rounding in the slab test never culls a box the ray touches.
const FAR_SCALE: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON;

/// What the slab test needs of a ray.
struct RayData<S: F32x8> {
    o: [S; 3],
    d: [S; 3],
    inv: [S; 3],
    /// Index into `Node::bounds` of the near (and far) plane per axis.
    near: [usize; 3],
    far: [usize; 3],
}

#[inline(always)]
fn ray_data<S: F32x8>(ray: &Ray) -> RayData<S> {
    // A zero component becomes a tiny one of the same sign, so the inverse is finite and the
    // plane choice agrees with it (for -0.0 too).
    let inv = ray.dir.to_array().map(|c| {
        let c = if c.abs() < 1e-30 {
            1e-30f32.copysign(c)
        } else {
            c
        };
        1.0 / c
    });
    let near = [0, 1, 2].map(|a| if inv[a] >= 0.0 { a } else { a + 3 });
    RayData {
        o: ray.origin.to_array().map(S::splat),
        d: ray.dir.to_array().map(S::splat),
        inv: inv.map(S::splat),
        near,
        far: near.map(|n| if n < 3 { n + 3 } else { n - 3 }),
    }
}

/// The slab test of a node's eight boxes against `[0, tmax]`: the hit mask and entry distances.
#[inline(always)]
fn boxes<S: F32x8>(node: &super::Node, r: &RayData<S>, tmax: f32) -> (u32, S) {
    let t = |plane: usize, a: usize| S::load(&node.bounds[plane]).sub(r.o[a]).mul(r.inv[a]);
    let tn = t(r.near[0], 0)
        .max(t(r.near[1], 1))
        .max(t(r.near[2], 2).max(S::splat(0.0)));
    let tf = t(r.far[0], 0)
        .min(t(r.far[1], 1))
        .min(t(r.far[2], 2).min(S::splat(tmax)));
    (S::bits(tn.le(tf.mul(S::splat(FAR_SCALE)))), tn)
}

/// Ask for the cache lines of what a pushed child reference points at (an inner node's
/// boxes, a leaf's first packet), so the misses of the siblings overlap instead of coming
/// one after another when they are popped. No effect on results.
#[inline(always)]
fn prefetch(bvh: &WideBvh, child: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (ptr, bytes) = if child & LEAF != 0 {
            let first = ((child & !LEAF) >> 3) as usize;
            match bvh.packets.get(first) {
                Some(p) => (
                    p as *const Packet as *const i8,
                    std::mem::size_of::<Packet>(),
                ),
                None => return,
            }
        } else {
            match bvh.nodes.get(child as usize) {
                Some(n) => (
                    n as *const super::Node as *const i8,
                    std::mem::size_of::<super::Node>(),
                ),
                None => return,
            }
        };
        for off in (0..bytes).step_by(64) {
            // SAFETY: a prefetch never faults, and the address lies inside the element.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(ptr.add(off)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (bvh, child);
}

#[inline(always)]
fn packets(bvh: &WideBvh, leaf: u32) -> &[Packet] {
    let first = ((leaf & !LEAF) >> 3) as usize;
    let n = (leaf & 7) as usize + 1;
    &bvh.packets[first..first + n]
}

/// Closest accepted hit in `[0, ray.tmax)`.
#[inline(always)]
pub fn closest<S: F32x8, F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    ray: &Ray,
    mut accept: F,
    stack: &mut [MaybeUninit<(u32, f32)>],
) -> Option<Hit> {
    let r = ray_data::<S>(ray);
    let mut best: Option<Hit> = None;
    let mut tmax = ray.tmax;
    // Entries below `sp` are initialised.
    stack[0].write((0, 0.0));
    let mut sp = 1;
    while sp > 0 {
        sp -= 1;
        // SAFETY: below sp.
        let (node_ref, t_enter) = unsafe { stack[sp].assume_init() };
        if t_enter > tmax * FAR_SCALE {
            continue;
        }
        if node_ref & LEAF != 0 {
            for p in packets(bvh, node_ref) {
                let (mut mask, t, b1, b2) = packet::intersect(p, r.o, r.d, tmax);
                // Nearest candidate first; the first one accepted is the packet's closest.
                while mask != 0 {
                    let mut lane = mask.trailing_zeros() as usize;
                    let mut m = mask & (mask - 1);
                    while m != 0 {
                        let l = m.trailing_zeros() as usize;
                        if t[l] < t[lane] {
                            lane = l;
                        }
                        m &= m - 1;
                    }
                    if accept(p.prim[lane], b1[lane], b2[lane]) {
                        tmax = t[lane];
                        best = Some(Hit {
                            t: t[lane],
                            prim: p.prim[lane],
                            b1: b1[lane],
                            b2: b2[lane],
                        });
                        break;
                    }
                    mask &= !(1 << lane);
                }
            }
            continue;
        }
        let node = &bvh.nodes[node_ref as usize];
        let (mut mask, tn) = boxes(node, &r, tmax);
        if mask == 0 {
            continue;
        }
        let tn = tn.to_array();
        // Push the children hit, farthest first, so the nearest is popped next.
        let base = sp;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let e = (node.child[lane], tn[lane]);
            debug_assert!(e.0 != EMPTY);
            prefetch(bvh, e.0);
            let mut i = sp;
            // SAFETY: base <= i - 1 < sp.
            while i > base && unsafe { stack[i - 1].assume_init().1 } < e.1 {
                stack[i] = stack[i - 1];
                i -= 1;
            }
            stack[i].write(e);
            sp += 1;
        }
    }
    best
}

/// Is anything accepted in `[0, ray.tmax)`?
#[inline(always)]
pub fn any<S: F32x8, F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    ray: &Ray,
    mut accept: F,
    stack: &mut [MaybeUninit<u32>],
) -> bool {
    let r = ray_data::<S>(ray);
    stack[0].write(0);
    let mut sp = 1;
    while sp > 0 {
        sp -= 1;
        // SAFETY: below sp.
        let node_ref = unsafe { stack[sp].assume_init() };
        if node_ref & LEAF != 0 {
            for p in packets(bvh, node_ref) {
                let (mut mask, _, b1, b2) = packet::intersect(p, r.o, r.d, ray.tmax);
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    if accept(p.prim[lane], b1[lane], b2[lane]) {
                        return true;
                    }
                    mask &= mask - 1;
                }
            }
            continue;
        }
        let node = &bvh.nodes[node_ref as usize];
        let (mut mask, _) = boxes(node, &r, ray.tmax);
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            prefetch(bvh, node.child[lane]);
            stack[sp].write(node.child[lane]);
            sp += 1;
        }
    }
    false
}
