//! The light hierarchy: a binary BVH over the finite lights (one light per leaf), built with
//! the surface-area-orientation heuristic of Conty Estevez & Kulla 2018, and sampled by
//! walking from the root, choosing each child in proportion to its importance at the
//! receiving point ([`NodeBounds::importance`]).
//!
//! Sampling and [`LightTree::pmf`] make the same floating-point operations in the same
//! order, so the probability MIS uses for a light found by a BSDF-sampled ray is the very
//! number light sampling would have produced. Where both children of a node have importance
//! zero (possible below a node whose looser bounds gave it some), the walk goes on uniformly,
//! so the probabilities over all lights always sum to one. A node whose two children have
//! the same bounds but for their power (the two triangles of an axis-aligned quad share a
//! box and a normal) splits in the ratio of their powers, which is what the importances
//! would give wherever they are not both zero, without evaluating them.
//! Each interior node holds its two children's bounds side by side (`bounds4.rs`), so one
//! SIMD pass over one contiguous block gives both importances; a tree of one light has no
//! node and no walk. Allocation-free after the build; the depth is at most [`MAX_DEPTH`], so
//! a light's path from the root fits one `u64`.

use super::LightCtx;
use super::bounds::{LightBounds, NodeBounds};
use super::bounds4::Bounds4;

/// Deepest leaf: the build falls back to median splits from depth [`SAH_DEPTH`], which ends
/// any input of at most 2^31 lights by this depth.
pub const MAX_DEPTH: usize = 63;
const SAH_DEPTH: usize = 32;
const BUCKETS: usize = 12;

/// A child reference: a node's index, or `LEAF | light`.
const LEAF: u32 = 1 << 31;

/// An interior node: its two children's bounds side by side, so one SIMD pass gives both
/// importances ([`Bounds4::importance`], lanes 0 and 1) from one contiguous block.
#[derive(Clone, Copy, Debug)]
struct Node {
    children: Bounds4,
    /// The children: node index, or `LEAF | light`.
    child: [u32; 2],
    /// Where the two children have the same spatial and directional bounds (the two
    /// triangles of an axis-aligned quad, say): the first child's probability, the same at
    /// every point because importance is proportional to power there. Negative otherwise.
    fixed_first: f32,
}

#[derive(Clone, Debug, Default)]
pub struct LightTree {
    /// Interior nodes, the root first.
    nodes: Vec<Node>,
    /// The root: node 0, or `LEAF | 0` for a tree of one light (no walk at all); `None`
    /// without lights.
    root: Option<u32>,
    /// Per light: its path from the root, bit k set = second child at depth k.
    trail: Vec<u64>,
}

impl LightTree {
    /// A tree over `lights` (index = light number). Lights with `phi <= 0` must not be given.
    pub fn build(lights: &[LightBounds]) -> Self {
        let mut tree = LightTree {
            nodes: Vec::with_capacity(lights.len()),
            root: None,
            trail: vec![0; lights.len()],
        };
        if !lights.is_empty() {
            let mut items: Vec<u32> = (0..lights.len() as u32).collect();
            tree.root = Some(tree.build_node(lights, &mut items, 0, 0).0);
        }
        tree
    }

    /// Build the subtree over `items`: its reference and its bounds.
    fn build_node(
        &mut self,
        lights: &[LightBounds],
        items: &mut [u32],
        depth: usize,
        trail: u64,
    ) -> (u32, NodeBounds) {
        let bounds = items
            .iter()
            .skip(1)
            .fold(lights[items[0] as usize], |b, &i| {
                b.union(&lights[i as usize])
            });
        if items.len() == 1 {
            self.trail[items[0] as usize] = trail;
            return (LEAF | items[0], bounds.compact());
        }
        let at = self.nodes.len();
        self.nodes.push(Node {
            children: Bounds4::new(&[]),
            child: [0; 2],
            fixed_first: -1.0,
        });
        let mid = split(lights, items, &bounds, depth);
        let (a, b) = items.split_at_mut(mid);
        let (ra, ba) = self.build_node(lights, a, depth + 1, trail);
        let (rb, bb) = self.build_node(lights, b, depth + 1, trail | (1u64 << depth));
        let node = &mut self.nodes[at];
        node.children = Bounds4::new(&[ba, bb]);
        node.child = [ra, rb];
        if ba.same_shape(&bb) {
            node.fixed_first = ba.phi / (ba.phi + bb.phi);
        }
        (at as u32, bounds.compact())
    }

    /// Probability of the first child of `node` at `ctx`.
    #[inline]
    fn first_child_prob(node: &Node, ctx: &LightCtx) -> f32 {
        let fixed = node.fixed_first;
        if fixed >= 0.0 {
            return fixed;
        }
        let imp = node.children.importance(ctx);
        let (a, b) = (imp.x, imp.y);
        let sum = a + b;
        if sum > 0.0 { a / sum } else { 0.5 }
    }

    /// Choose a light for the receiver `ctx` with the uniform number `u`: (light, probability).
    #[inline]
    pub fn sample(&self, ctx: &LightCtx, mut u: f32) -> Option<(u32, f32)> {
        let mut at = self.root?;
        let mut pmf = 1.0f32;
        while at & LEAF == 0 {
            let node = &self.nodes[at as usize];
            let p = Self::first_child_prob(node, ctx);
            if u < p {
                pmf *= p;
                u = (u / p).min(ONE_MINUS_EPS);
                at = node.child[0];
            } else {
                pmf *= 1.0 - p;
                u = ((u - p) / (1.0 - p)).clamp(0.0, ONE_MINUS_EPS);
                at = node.child[1];
            }
        }
        Some((at & !LEAF, pmf))
    }

    /// Probability that [`LightTree::sample`] chooses `light` at `ctx`.
    #[inline]
    pub fn pmf(&self, ctx: &LightCtx, light: u32) -> f32 {
        let (Some(&trail), Some(mut at)) = (self.trail.get(light as usize), self.root) else {
            return 0.0;
        };
        let mut pmf = 1.0f32;
        for depth in 0..=MAX_DEPTH {
            if at & LEAF != 0 {
                debug_assert_eq!(at & !LEAF, light);
                return pmf;
            }
            let node = &self.nodes[at as usize];
            let p = Self::first_child_prob(node, ctx);
            if trail >> depth & 1 == 0 {
                pmf *= p;
                at = node.child[0];
            } else {
                pmf *= 1.0 - p;
                at = node.child[1];
            }
        }
        0.0
    }
}

const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

/// Reorder `items` into two non-empty halves and return the size of the first: the bucket
/// split of least surface-area-orientation cost, or a median split on the widest axis deep
/// down (or when the centroids coincide).
fn split(lights: &[LightBounds], items: &mut [u32], bounds: &LightBounds, depth: usize) -> usize {
    let c = |i: u32| lights[i as usize].centroid();
    let (mut clo, mut chi) = (c(items[0]), c(items[0]));
    for &i in items.iter() {
        clo = clo.min(c(i));
        chi = chi.max(c(i));
    }
    let ext = chi - clo;
    let widest = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let median = |items: &mut [u32]| {
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |&a, &b| {
            c(a)[widest].total_cmp(&c(b)[widest]).then(a.cmp(&b))
        });
        mid
    };
    if depth >= SAH_DEPTH || !(ext.max_element() > 0.0) {
        return median(items);
    }
    // Boxes are padded by a little of the node's extent, so that clusters of point lights
    // (boxes of area zero) still prefer compact groups.
    let pad = 0.01 * ext.max_element();
    let diag = (bounds.hi - bounds.lo).max(glam::Vec3::splat(1e-30));
    let mut best = (f32::INFINITY, 0usize, 0usize);
    for axis in 0..3 {
        if !(ext[axis] > 0.0) {
            continue;
        }
        let bucket = |i: u32| {
            let t = (c(i)[axis] - clo[axis]) / ext[axis];
            ((t * BUCKETS as f32) as usize).min(BUCKETS - 1)
        };
        let mut acc: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
        for &i in items.iter() {
            let b = &mut acc[bucket(i)];
            let l = &lights[i as usize];
            *b = Some(b.map_or(*l, |x| x.union(l)));
        }
        let merge = |x: Option<LightBounds>, y: &Option<LightBounds>| match (x, y) {
            (Some(a), Some(b)) => Some(a.union(b)),
            (a, b) => a.or(*b),
        };
        // Kr: elongated nodes prefer splits across their long side.
        let kr = diag.max_element() / diag[axis].max(1e-30 * diag.max_element());
        let cost = |b: &Option<LightBounds>| {
            b.map_or(0.0, |b| {
                let e = b.hi - b.lo + glam::Vec3::splat(pad);
                let area = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
                b.phi * b.orientation_measure() * area
            })
        };
        // Costs of every split from a sweep in each direction.
        let mut right_cost = [0.0f32; BUCKETS];
        let mut acc_r: Option<LightBounds> = None;
        for s in (1..BUCKETS).rev() {
            acc_r = merge(acc_r, &acc[s]);
            right_cost[s] = if acc_r.is_some() {
                cost(&acc_r)
            } else {
                f32::NAN
            };
        }
        let mut acc_l: Option<LightBounds> = None;
        for s in 1..BUCKETS {
            acc_l = merge(acc_l, &acc[s - 1]);
            if acc_l.is_none() || right_cost[s].is_nan() {
                continue;
            }
            let total = kr * (cost(&acc_l) + right_cost[s]);
            if total < best.0 {
                best = (total, axis, s);
            }
        }
    }
    if !best.0.is_finite() {
        return median(items);
    }
    let (_, axis, s) = best;
    let in_first = |i: u32| {
        let t = (c(i)[axis] - clo[axis]) / ext[axis];
        (((t * BUCKETS as f32) as usize).min(BUCKETS - 1)) < s
    };
    // Stable partition (deterministic and independent of the input's sort algorithm).
    let (mut a, mut b): (Vec<u32>, Vec<u32>) = items.iter().partition(|&&i| in_first(i));
    let n = a.len();
    a.append(&mut b);
    items.copy_from_slice(&a);
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn point(p: Vec3, phi: f32) -> LightBounds {
        LightBounds {
            lo: p,
            hi: p,
            axis: Vec3::Z,
            theta_o: std::f32::consts::PI,
            theta_e: 0.5 * std::f32::consts::PI,
            phi,
            two_sided: false,
        }
    }

    #[test]
    fn siblings_of_one_shape_split_by_power_everywhere() {
        // The two triangles of a quad facing down at height 1: one box, one normal.
        let tri = |phi| LightBounds {
            lo: Vec3::new(-0.5, 1.0, -0.5),
            hi: Vec3::new(0.5, 1.0, 0.5),
            axis: -Vec3::Y,
            theta_o: 0.0,
            theta_e: 0.5 * std::f32::consts::PI,
            phi,
            two_sided: false,
        };
        let tree = LightTree::build(&[tri(1.0), tri(3.0)]);
        for (p, n) in [
            (Vec3::ZERO, Vec3::Y),
            (Vec3::new(2.0, 0.3, -1.0), Vec3::X),
            // Behind the quad and facing away: the importances are both zero.
            (Vec3::new(0.0, 2.0, 0.0), Vec3::Y),
        ] {
            let ctx = LightCtx {
                p,
                n,
                transmits: false,
            };
            assert_eq!(tree.pmf(&ctx, 0), 0.25);
            assert_eq!(tree.pmf(&ctx, 1), 0.75);
            assert_eq!(tree.sample(&ctx, 0.2), Some((0, 0.25)));
            assert_eq!(tree.sample(&ctx, 0.3), Some((1, 0.75)));
        }
    }

    #[test]
    fn pmf_matches_sampling_and_sums_to_one() {
        let lights: Vec<LightBounds> = (0..37)
            .map(|i| {
                let f = i as f32;
                point(
                    Vec3::new((f * 0.37).sin() * 3.0, (f * 1.1).cos(), f * 0.1),
                    1.0 + (i % 5) as f32,
                )
            })
            .collect();
        let tree = LightTree::build(&lights);
        let ctx = LightCtx {
            p: Vec3::new(0.3, -2.0, 1.0),
            n: Vec3::Y,
            transmits: false,
        };
        let sum: f32 = (0..lights.len() as u32).map(|l| tree.pmf(&ctx, l)).sum();
        assert!((sum - 1.0).abs() < 1e-5, "{sum}");
        for k in 0..1000 {
            let u = (k as f32 + 0.5) / 1000.0;
            let (l, p) = tree.sample(&ctx, u).unwrap();
            assert_eq!(p, tree.pmf(&ctx, l), "light {l}");
        }
    }

    #[test]
    fn coincident_lights_build_a_balanced_tree() {
        let lights = vec![point(Vec3::ONE, 1.0); 1000];
        let tree = LightTree::build(&lights);
        let ctx = LightCtx {
            p: Vec3::ZERO,
            n: Vec3::ONE.normalize(),
            transmits: false,
        };
        for l in [0u32, 500, 999] {
            assert!((tree.pmf(&ctx, l) - 1e-3).abs() < 1e-5);
        }
    }
}
