//! Traversal of the 8-wide BVH for one ray: each node's eight boxes in one SIMD slab test,
//! leaves tested a packet of eight triangles at a time, the caller's filter applied to every
//! candidate. Closest hit (`closest`): front to back, the children hit pushed farthest first,
//! nearest candidate first within a packet; ties in distance go to the smaller primitive id. Any hit (`any`): no order, leaves tested as soon
//! as their box is, the first inner child descended into without a push.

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
/// boxes, a leaf's packet), so the misses of the siblings overlap instead of coming one
/// after another when they are popped. No effect on results.
#[inline(always)]
fn prefetch(bvh: &WideBvh, child: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        /// Lines at 64-byte steps from `ptr`: `n` of them cover an element of
        /// 64 (n - 1) + 32 bytes at 32-byte alignment (a node: 224 bytes, four), or of 64 n
        /// bytes at 64-byte alignment (a packet: 320 bytes, five).
        #[inline(always)]
        fn lines<const N: usize>(ptr: *const i8) {
            for k in 0..N {
                // SAFETY: a prefetch never faults; the address lies in the element's lines.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(ptr.wrapping_add(64 * k)) };
            }
        }
        const _: () = assert!(std::mem::size_of::<super::Node>() <= 64 * 3 + 32);
        const _: () = assert!(std::mem::size_of::<Packet>() == 64 * 5);
        if child & LEAF != 0 {
            if let Some(p) = bvh.packets.get(((child & !LEAF) >> 6) as usize) {
                lines::<5>(p as *const Packet as *const i8);
            }
        } else if let Some(n) = bvh.nodes.get(child as usize) {
            lines::<4>(n as *const super::Node as *const i8);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (bvh, child);
}

/// The packet of a leaf reference and the lanes that are the leaf's.
#[inline(always)]
fn leaf(bvh: &WideBvh, leaf: u32) -> (&Packet, u32) {
    let packet = ((leaf & !LEAF) >> 6) as usize;
    let lanes = (leaf & 7) + 1;
    let mask = ((1u32 << lanes) - 1) << ((leaf >> 3) & 7);
    debug_assert!(packet < bvh.packets.len());
    // SAFETY: the build made every leaf reference from a packet it pushed.
    (unsafe { bvh.packets.get_unchecked(packet) }, mask)
}

/// The inner node a reference points at.
#[inline(always)]
fn node(bvh: &WideBvh, node_ref: u32) -> &super::Node {
    debug_assert!((node_ref as usize) < bvh.nodes.len());
    // SAFETY: the build made every inner reference from a node it pushed.
    unsafe { bvh.nodes.get_unchecked(node_ref as usize) }
}

/// The float just above a hit distance `t` (positive, finite): the bound of the candidates
/// still of interest, `t' < past(t)` exactly when `t' <= t`, so that a candidate at the same
/// distance is still tested (and wins if its id is smaller).
#[inline(always)]
fn past(t: f32) -> f32 {
    debug_assert!(t > 0.0 && t.is_finite());
    f32::from_bits(t.to_bits() + 1)
}

/// Closest accepted hit in `[0, ray.tmax)`: the least (t, primitive id) of the accepted
/// candidates, so the answer does not depend on the tree's shape or the order of visits (two
/// triangles at the very same distance: the smaller id wins).
///
/// `stack` holds at least [`WideBvh::stack_size`] entries: a step opens one node or two (the
/// top two entries), and pushes at most sixteen children.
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
    let st = stack.as_mut_ptr();
    // Entries below `sp` are initialised; the indices stay below stack.len() (see above).
    // SAFETY (every unsafe block below): indices below sp + 16 <= stack.len() (asserted).
    unsafe { st.write(MaybeUninit::new((0, 0.0))) };
    let mut sp = 1;
    while sp > 0 {
        sp -= 1;
        let (node_ref, t_enter) = unsafe { (*st.add(sp)).assume_init() };
        if t_enter > tmax * FAR_SCALE {
            continue;
        }
        if node_ref & LEAF != 0 {
            let (p, lanes) = leaf(bvh, node_ref);
            let (mask, t, b1, b2) = packet::intersect(p, r.o, r.d, tmax);
            let mut mask = mask & lanes;
            if mask != 0 {
                let (t, b1, b2) = (t.to_array(), b1.to_array(), b2.to_array());
                // Candidates in (t, prim) order: the first one accepted is the packet's least.
                while mask != 0 {
                    let mut lane = mask.trailing_zeros() as usize;
                    let mut m = mask & (mask - 1);
                    while m != 0 {
                        let l = m.trailing_zeros() as usize;
                        if t[l] < t[lane] || (t[l] == t[lane] && p.prim[l] < p.prim[lane]) {
                            lane = l;
                        }
                        m &= m - 1;
                    }
                    // Every candidate has t <= best.t (see `past`): it beats the best hit
                    // if it is nearer or, at the same distance, of a smaller id.
                    if let Some(b) = &best
                        && !(t[lane] < b.t || p.prim[lane] < b.prim)
                    {
                        break;
                    }
                    if accept(p.prim[lane], b1[lane], b2[lane]) {
                        tmax = past(t[lane]);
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
        // When the next entry is an inner node the walk would open too, open it in the same
        // step: the two nodes' loads (both asked for when they were pushed) overlap instead of
        // one waiting for the other. The hit does not depend on the order of visits.
        let a = node(bvh, node_ref);
        let mut b = None;
        if sp > 0 {
            let (next, t_next) = unsafe { (*st.add(sp - 1)).assume_init() };
            if next & LEAF == 0 && t_next <= tmax * FAR_SCALE {
                sp -= 1;
                b = Some(node(bvh, next));
            }
        }
        let (mask_a, tn_a) = boxes(a, &r, tmax);
        let (mask_b, tn_b) = match b {
            Some(b) => boxes(b, &r, tmax),
            None => (0, S::splat(0.0)),
        };
        // Not a debug_assert: the bound of `WideBvh::stack_size` for paired steps is an
        // argument, and a wrong one must not write past the stack.
        assert!(sp + 16 <= stack.len(), "wide BVH stack overflow");
        // Push the children hit, farthest first, so the nearest is popped next.
        let base = sp;
        for (node, mut mask, tn) in [(a, mask_a, tn_a), (b.unwrap_or(a), mask_b, tn_b)] {
            let tn = tn.to_array();
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let e = (node.child[lane], tn[lane]);
                debug_assert!(e.0 != EMPTY);
                prefetch(bvh, e.0);
                let mut i = sp;
                while i > base && unsafe { (*st.add(i - 1)).assume_init().1 } < e.1 {
                    unsafe { *st.add(i) = *st.add(i - 1) };
                    i -= 1;
                }
                unsafe { st.add(i).write(MaybeUninit::new(e)) };
                sp += 1;
            }
        }
    }
    best
}

/// Is anything accepted in the leaf `leaf` within `(0, tmax)`?
#[inline(always)]
fn leaf_any<S: F32x8, F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    leaf: u32,
    r: &RayData<S>,
    tmax: f32,
    accept: &mut F,
) -> bool {
    let (p, lanes) = self::leaf(bvh, leaf);
    let (mask, _, b1, b2) = packet::intersect(p, r.o, r.d, tmax);
    let mut mask = mask & lanes;
    if mask == 0 {
        return false;
    }
    let (b1, b2) = (b1.to_array(), b2.to_array());
    while mask != 0 {
        let lane = mask.trailing_zeros() as usize;
        if accept(p.prim[lane], b1[lane], b2[lane]) {
            return true;
        }
        mask &= mask - 1;
    }
    false
}

/// Is anything accepted in `[0, ray.tmax)`? No distance order: a node's leaf children are
/// tested as soon as its boxes are (an occluder ends the walk early), its first inner child
/// hit is descended into directly and the others are pushed.
///
/// `stack` holds at least [`WideBvh::stack_size`] entries (at most seven pushes per level).
#[inline(always)]
pub fn any<S: F32x8, F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    ray: &Ray,
    mut accept: F,
    stack: &mut [MaybeUninit<u32>],
) -> bool {
    let r = ray_data::<S>(ray);
    let st = stack.as_mut_ptr();
    let mut sp = 0;
    // The root is an inner node (a one-leaf scene's root holds that leaf).
    let mut node_ref = 0u32;
    loop {
        let node = node(bvh, node_ref);
        let (mut mask, _) = boxes(node, &r, ray.tmax);
        let mut next = EMPTY;
        debug_assert!(sp + mask.count_ones() as usize <= stack.len());
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let child = node.child[lane];
            if child & LEAF != 0 {
                if leaf_any(bvh, child, &r, ray.tmax, &mut accept) {
                    return true;
                }
            } else if next == EMPTY {
                next = child;
            } else {
                prefetch(bvh, child);
                // SAFETY: sp < stack.len() (see above).
                unsafe { st.add(sp).write(MaybeUninit::new(child)) };
                sp += 1;
            }
        }
        if next != EMPTY {
            node_ref = next;
        } else if sp > 0 {
            sp -= 1;
            // SAFETY: below sp.
            node_ref = unsafe { (*st.add(sp)).assume_init() };
        } else {
            return false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::WideBvh;
    use crate::accel::{Hit, Ray, Triangle};
    use crate::math::sampler::{Sampler, hash_u32};
    use crate::math::simd::Isa;
    use glam::Vec3;

    /// The least (t, id) of the accepted triangles along `ray`, with the hit's barycentrics.
    fn brute(tris: &[Triangle], ray: &Ray, accept: impl Fn(u32) -> bool) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (i, tri) in tris.iter().enumerate() {
            let Some((t, b1, b2)) = tri.intersect(ray.origin, ray.dir, ray.tmax) else {
                continue;
            };
            let prim = i as u32;
            if accept(prim) && best.is_none_or(|b| t < b.t || (t == b.t && prim < b.prim)) {
                best = Some(Hit { t, prim, b1, b2 });
            }
        }
        best
    }

    fn bits(h: Option<Hit>) -> Option<(u32, u32, u32, u32)> {
        h.map(|h| (h.t.to_bits(), h.prim, h.b1.to_bits(), h.b2.to_bits()))
    }

    /// A scene with many exact ties: copies of a few quads (the same vertices, so the same
    /// t, b1, b2 bits), scattered among a soup so that the copies land in different leaves
    /// and subtrees. Whatever the order the tree visits them in, the closest hit is the least
    /// (t, id) of the accepted candidates, bit for bit what brute force finds, with and
    /// without a filter, with the AVX2 and the portable code.
    #[test]
    fn closest_hit_is_the_least_distance_then_id() {
        let mut rng = Sampler::new(5, 0, 0);
        let mut u = || rng.next_1d();
        let quads: Vec<[Triangle; 2]> = (0..6)
            .map(|q| {
                let z = -2.0 - q as f32 * 1.5;
                let (a, b) = (Vec3::new(-3.0, -3.0, z), Vec3::new(3.0, -3.0, z));
                let (c, d) = (Vec3::new(3.0, 3.0, z), Vec3::new(-3.0, 3.0, z));
                [Triangle::new(a, b, c), Triangle::new(a, c, d)]
            })
            .collect();
        let mut tris = Vec::new();
        for i in 0..3000 {
            if i % 25 == 0 {
                tris.extend(quads[(i / 25) % quads.len()]);
            }
            let c = Vec3::new(u(), u(), u()) * 16.0 - 8.0;
            let mut v = || c + (Vec3::new(u(), u(), u()) - 0.5) * (0.05 + u());
            tris.push(Triangle::new(v(), v(), v()));
        }
        let reject = |i: usize, p: u32| hash_u32(p ^ hash_u32(i as u32)) % 3 == 0;
        let mut ties = 0;
        for isa in [Isa::detect(), Isa::Portable] {
            let bvh = WideBvh::build_with(&tris, isa);
            for k in 0..3000 {
                let o = Vec3::new(u() * 8.0 - 4.0, u() * 8.0 - 4.0, 6.0);
                let d = (Vec3::new(u() - 0.5, u() - 0.5, -1.0)).normalize();
                let ray = Ray::new(o, d, if k % 4 == 0 { 9.0 } else { f32::INFINITY });
                for filter in [false, true] {
                    let ok = |p: u32| !(filter && reject(k, p));
                    let want = brute(&tris, &ray, ok);
                    let got = bvh.intersect(&ray, |p, _, _| ok(p));
                    assert_eq!(bits(got), bits(want), "{isa:?}: ray {k}, filter {filter}");
                    // Count the rays whose hit had a copy at the same distance.
                    if let Some(h) = want
                        && tris.iter().enumerate().any(|(i, t)| {
                            i as u32 != h.prim
                                && t.intersect(o, d, f32::INFINITY).map(|x| x.0) == Some(h.t)
                        })
                    {
                        ties += 1;
                    }
                }
            }
        }
        assert!(ties > 1000, "only {ties} rays with ties");
    }
}
