//! The walks from the root: sampling a light and its probability ([`LightTree::sample_walk`])
//! and the probability of a given light ([`LightTree::pmf_walk`]), generic over the eight
//! lanes they evaluate importances in ([`F32x8`]; `mod.rs` picks AVX2 or the portable lanes).
//! Both take each node's probabilities from [`LightTree::child_probs`], which reads the
//! importances of a favoured child's children from its parent's pass where the walk has them.

use super::{LEAF, LightTree, MAX_LEVEL, NO_FAV, Node};
use crate::math::ONE_MINUS_EPS;
use crate::math::simd::F32x8;
use crate::render::lights::LightCtx;
use glam::Vec4;

impl LightTree {
    /// The probabilities of the children of `node` at `ctx` (0 in lanes without a child),
    /// from the importances `ahead` where the parent's pass gave them, and the importances of
    /// the children of the favoured child where this node's pass gave them.
    #[inline(always)]
    pub(super) fn child_probs<S: F32x8>(
        node: &Node,
        ctx: &LightCtx,
        ahead: Option<Vec4>,
    ) -> (Vec4, Option<Vec4>) {
        if node.fixed.x >= 0.0 {
            return (node.fixed, None);
        }
        let (imp, next) = match ahead {
            Some(imp) => (imp, None),
            None => {
                let lanes = node.bounds.importance::<S>(ctx);
                let next = (node.fav != NO_FAV).then(|| Vec4::from_slice(&lanes[4..]));
                (Vec4::from_slice(&lanes[..4]), next)
            }
        };
        let imp = Vec4::select(node.valid, imp, Vec4::ZERO);
        let sum = imp.x + imp.y + imp.z + imp.w;
        let p = if sum > 0.0 && sum.is_finite() {
            imp / sum
        } else if sum > 0.0 {
            // Importances near f32::MAX: uniformly among the children that have it.
            let big = Vec4::select(imp.cmpge(Vec4::MAX), Vec4::ONE, Vec4::ZERO);
            big / (big.x + big.y + big.z + big.w)
        } else {
            node.uniform
        };
        (p, next)
    }

    #[inline(always)]
    pub(super) fn sample_walk<S: F32x8>(&self, ctx: &LightCtx, mut u: f32) -> Option<(u32, f32)> {
        let mut at = self.root?;
        let mut pmf = 1.0f32;
        let mut ahead = None;
        while at & LEAF == 0 {
            let node = &self.nodes[at as usize];
            let (p, next) = Self::child_probs::<S>(node, ctx, ahead);
            let p = p.to_array();
            // The first child whose share of [0, 1) holds u (the last with a share where
            // rounding leaves u beyond them all). Lanes without a child have no share. (A
            // branch-free choice from the running sums, tried: 86 % fewer mispredicted
            // branches here but no faster, as the next node's evaluation then waits for this
            // one's instead of starting on the predicted child.)
            let mut chosen = None;
            let mut lo = 0.0f32;
            for (k, &pk) in p.iter().enumerate() {
                if pk > 0.0 {
                    chosen = Some((k, lo));
                    let hi = lo + pk;
                    if u < hi {
                        break;
                    }
                    lo = hi;
                }
            }
            let (k, lo) = chosen?;
            pmf *= p[k];
            u = ((u - lo) / p[k]).clamp(0.0, ONE_MINUS_EPS);
            ahead = if k == node.fav { next } else { None };
            at = node.child[k];
        }
        Some((at & !LEAF, pmf))
    }

    #[inline(always)]
    pub(super) fn pmf_walk<S: F32x8>(&self, ctx: &LightCtx, light: u32) -> f32 {
        let (Some(&trail), Some(mut at)) = (self.trail.get(light as usize), self.root) else {
            return 0.0;
        };
        let mut pmf = 1.0f32;
        let mut ahead = None;
        for level in 0..=MAX_LEVEL {
            if at & LEAF != 0 {
                debug_assert_eq!(at & !LEAF, light);
                return pmf;
            }
            let node = &self.nodes[at as usize];
            let k = (trail >> (2 * level) & 3) as usize;
            let (p, next) = Self::child_probs::<S>(node, ctx, ahead);
            pmf *= p.to_array()[k];
            ahead = if k == node.fav { next } else { None };
            at = node.child[k];
        }
        0.0
    }
}
