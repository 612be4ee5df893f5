//! The light hierarchy: a four-wide BVH over the finite lights (one light per leaf), sampled
//! by walking from the root, choosing at each node one of its (two to four) children in
//! proportion to their importances at the receiving point. It is built as a binary BVH with
//! the surface-area-orientation heuristic of Conty Estevez & Kulla 2018 and then collapsed:
//! a node's children are its binary node's children, each replaced by its own two children
//! where it has them. The walk then visits half as many levels as the binary tree's.
//!
//! Each node keeps its children's bounds in lanes 0..4 of a [`Bounds8`] and, in lanes 4..8,
//! those of the children of its *favoured* child (the interior child of most power whose
//! probabilities are not fixed, see below): one eight-lane pass ([`Bounds8::importance`],
//! one AVX register) gives the node's probabilities and, where the walk goes on to the
//! favoured child, that child's too, so a walk along favoured children evaluates every other
//! level and the two levels' dependent chains of square roots and divisions run side by
//! side (`walk.rs`). A lane's importance does not depend on the lanes beside it, so the
//! probabilities are the same bits as a pass per node would give.
//!
//! Sampling and [`LightTree::pmf`] compute each node's child probabilities with the same
//! function and multiply them in the same order, so the probability MIS uses for a light
//! found by a BSDF-sampled ray is the very number light sampling would have produced. Where
//! all children of a node have importance zero (possible below a node whose looser bounds
//! gave it some), the walk goes on uniformly, so the probabilities over all lights always
//! sum to one. A node whose children all have the same bounds but for their power (the two
//! triangles of an axis-aligned quad share a box and a normal) splits in the ratio of their
//! powers, which is what the importances would give wherever they are not all zero, without
//! evaluating them. A tree of one light has no node and no walk. Allocation-free after the
//! build; the binary depth is at most [`MAX_DEPTH`], so the collapsed tree has at most 32
//! levels and a light's path from the root (two bits a level) fits one `u64`.

mod walk;

use super::LightCtx;
use super::bounds::{LightBounds, NodeBounds};
use super::bounds8::Bounds8;
use super::build::{BinNode, MAX_DEPTH, build_binary};
use crate::math::simd::{Isa, Portable};
use glam::{BVec4A, Vec4};

/// Deepest level of the collapsed tree (a leaf at binary depth 63 sits at level 32).
const MAX_LEVEL: usize = MAX_DEPTH.div_ceil(2);

/// A child reference: a node's index, or `LEAF | light`.
const LEAF: u32 = 1 << 31;

/// `Node::fav` of a node without a favoured child.
const NO_FAV: usize = 4;

/// An interior node: its children's bounds side by side (lane k = child k).
#[derive(Clone, Copy, Debug)]
struct Node {
    /// Lanes 0..4: the children's bounds. Lanes 4..8: the bounds of the children of child
    /// `fav`, if it has any.
    bounds: Bounds8,
    /// The favoured child (0..4), or [`NO_FAV`].
    fav: usize,
    /// The lanes that hold a child.
    valid: BVec4A,
    /// Where all children have the same spatial and directional bounds (the two triangles
    /// of an axis-aligned quad, say): their probabilities, the same at every point because
    /// importance is proportional to power there. Lane 0 negative otherwise.
    fixed: Vec4,
    /// The probabilities where no child has any importance: 1/n in the n lanes that hold
    /// a child.
    uniform: Vec4,
    /// The children: node index, or `LEAF | light` (0 in lanes without a child, which
    /// every probability above leaves at 0).
    child: [u32; 4],
}

#[derive(Clone, Debug, Default)]
pub struct LightTree {
    /// Interior nodes, the root first.
    nodes: Vec<Node>,
    /// The root: node 0, or `LEAF | 0` for a tree of one light; `None` without lights.
    root: Option<u32>,
    /// Per light: its path from the root, two bits a level (bits 2k..2k+1 = the child
    /// taken at level k).
    trail: Vec<u64>,
    /// The CPU has AVX2 (and FMA, which [`Isa::detect`] asks for too): the walks evaluate
    /// eight lanes in one AVX register, the same IEEE operations in the same order (no fused
    /// multiply-add), so the same bits as the portable lanes.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    avx: bool,
}

impl LightTree {
    /// A tree over `lights` (index = light number). Lights with `phi <= 0` must not be given.
    pub fn build(lights: &[LightBounds]) -> Self {
        let mut tree = LightTree {
            nodes: Vec::new(),
            root: None,
            trail: vec![0; lights.len()],
            avx: Isa::detect() == Isa::Avx2,
        };
        if !lights.is_empty() {
            let mut items: Vec<u32> = (0..lights.len() as u32).collect();
            let mut arena = Vec::with_capacity(2 * lights.len());
            let root = build_binary(&mut arena, lights, &mut items, 0);
            tree.root = Some(tree.collapse(&arena, root, 0, 0));
        }
        tree
    }

    /// The four-wide subtree of binary node `b` at `level`, reached along `trail`.
    fn collapse(&mut self, arena: &[BinNode], b: usize, level: usize, trail: u64) -> u32 {
        let Some(kids) = arena[b].kids else {
            self.trail[arena[b].light as usize] = trail;
            return LEAF | arena[b].light;
        };
        let mut children = Vec::with_capacity(4);
        for k in kids {
            match arena[k].kids {
                Some(grand) => children.extend(grand),
                None => children.push(k),
            }
        }
        let bounds: Vec<NodeBounds> = children.iter().map(|&c| arena[c].bounds).collect();
        let n = children.len();
        let lanes = |f: &dyn Fn(usize) -> f32| {
            let mut a = [0.0f32; 4];
            for (k, v) in a.iter_mut().enumerate().take(n) {
                *v = f(k);
            }
            Vec4::from_array(a)
        };
        let phi_sum = bounds.iter().fold(0.0f32, |s, b| s + b.phi);
        let fixed = if bounds.iter().all(|b| b.same_shape(&bounds[0])) {
            lanes(&|k| bounds[k].phi / phi_sum)
        } else {
            Vec4::splat(-1.0)
        };
        let at = self.nodes.len();
        self.nodes.push(Node {
            bounds: Bounds8::new([&bounds, &[]]),
            fav: NO_FAV,
            valid: BVec4A::new(n > 0, n > 1, n > 2, n > 3),
            fixed,
            uniform: lanes(&|_| 1.0 / n as f32),
            child: [0; 4],
        });
        for (k, &c) in children.iter().enumerate() {
            let r = self.collapse(arena, c, level + 1, trail | (k as u64) << (2 * level));
            self.nodes[at].child[k] = r;
        }
        // The favoured child: of the interior children that evaluate their importances,
        // the one of most power.
        let fav = (0..n)
            .filter(|&k| {
                let c = self.nodes[at].child[k];
                c & LEAF == 0 && self.nodes[c as usize].fixed.x < 0.0
            })
            .max_by(|&a, &b| bounds[a].phi.total_cmp(&bounds[b].phi));
        if let Some(k) = fav {
            let c = self.nodes[at].child[k] as usize;
            let upper = self.nodes[c].bounds;
            let node = &mut self.nodes[at];
            node.fav = k;
            node.bounds.set_upper(&upper);
        }
        at as u32
    }

    /// Choose a light for the receiver `ctx` with the uniform number `u`: (light, probability).
    #[inline]
    pub fn sample(&self, ctx: &LightCtx, u: f32) -> Option<(u32, f32)> {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX2 and FMA.
            return unsafe { self.sample_avx(ctx, u) };
        }
        self.sample_walk::<Portable>(ctx, u)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn sample_avx(&self, ctx: &LightCtx, u: f32) -> Option<(u32, f32)> {
        self.sample_walk::<crate::math::simd::Avx2>(ctx, u)
    }

    /// Probability that [`LightTree::sample`] chooses `light` at `ctx`.
    #[inline]
    pub fn pmf(&self, ctx: &LightCtx, light: u32) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX2 and FMA.
            return unsafe { self.pmf_avx(ctx, light) };
        }
        self.pmf_walk::<Portable>(ctx, light)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn pmf_avx(&self, ctx: &LightCtx, light: u32) -> f32 {
        self.pmf_walk::<crate::math::simd::Avx2>(ctx, light)
    }
}

#[cfg(test)]
mod tests;
