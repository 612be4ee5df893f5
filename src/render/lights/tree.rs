//! The light hierarchy: a four-wide BVH over the finite lights (one light per leaf), sampled
//! by walking from the root, choosing at each node one of its (two to four) children in
//! proportion to their importances at the receiving point ([`Bounds4::importance`], the four
//! in one SIMD pass). It is built as a binary BVH with the surface-area-orientation heuristic
//! of Conty Estevez & Kulla 2018 and then collapsed: a node's children are its binary node's
//! children, each replaced by its own two children where it has them. The walk then visits
//! half as many levels as the binary tree's, and each visit evaluates four clusters side by
//! side from one contiguous block (`bounds4.rs`).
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

use super::LightCtx;
use super::bounds::{LightBounds, NodeBounds};
use super::bounds4::Bounds4;
use super::build::{BinNode, MAX_DEPTH, build_binary};
use glam::{BVec4A, Vec4};

/// Deepest level of the collapsed tree (a leaf at binary depth 63 sits at level 32).
const MAX_LEVEL: usize = MAX_DEPTH.div_ceil(2);

/// A child reference: a node's index, or `LEAF | light`.
const LEAF: u32 = 1 << 31;

/// An interior node: its children's bounds side by side (lane k = child k).
#[derive(Clone, Copy, Debug)]
struct Node {
    children: Bounds4,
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
    /// The CPU has AVX: the walks run in VEX-encoded code (three-operand forms, blends),
    /// the same IEEE operations in the same order (no fused multiply-add), so the same bits.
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
            avx: has_avx(),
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
            children: Bounds4::new(&bounds),
            valid: BVec4A::new(n > 0, n > 1, n > 2, n > 3),
            fixed,
            uniform: lanes(&|_| 1.0 / n as f32),
            child: [0; 4],
        });
        for (k, &c) in children.iter().enumerate() {
            let r = self.collapse(arena, c, level + 1, trail | (k as u64) << (2 * level));
            self.nodes[at].child[k] = r;
        }
        at as u32
    }

    /// The probabilities of the children of `node` at `ctx` (0 in lanes without a child).
    #[inline(always)]
    fn child_probs(node: &Node, ctx: &LightCtx) -> Vec4 {
        if node.fixed.x >= 0.0 {
            return node.fixed;
        }
        let imp = Vec4::select(node.valid, node.children.importance(ctx), Vec4::ZERO);
        let sum = imp.x + imp.y + imp.z + imp.w;
        if sum > 0.0 && sum.is_finite() {
            imp / sum
        } else if sum > 0.0 {
            // Importances near f32::MAX: uniformly among the children that have it.
            let big = Vec4::select(imp.cmpge(Vec4::MAX), Vec4::ONE, Vec4::ZERO);
            big / (big.x + big.y + big.z + big.w)
        } else {
            node.uniform
        }
    }

    /// Choose a light for the receiver `ctx` with the uniform number `u`: (light, probability).
    #[inline]
    pub fn sample(&self, ctx: &LightCtx, u: f32) -> Option<(u32, f32)> {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX.
            return unsafe { self.sample_avx(ctx, u) };
        }
        self.sample_walk(ctx, u)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn sample_avx(&self, ctx: &LightCtx, u: f32) -> Option<(u32, f32)> {
        self.sample_walk(ctx, u)
    }

    #[inline(always)]
    fn sample_walk(&self, ctx: &LightCtx, mut u: f32) -> Option<(u32, f32)> {
        let mut at = self.root?;
        let mut pmf = 1.0f32;
        while at & LEAF == 0 {
            let node = &self.nodes[at as usize];
            let p = Self::child_probs(node, ctx).to_array();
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
            at = node.child[k];
        }
        Some((at & !LEAF, pmf))
    }

    /// Probability that [`LightTree::sample`] chooses `light` at `ctx`.
    #[inline]
    pub fn pmf(&self, ctx: &LightCtx, light: u32) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX.
            return unsafe { self.pmf_avx(ctx, light) };
        }
        self.pmf_walk(ctx, light)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn pmf_avx(&self, ctx: &LightCtx, light: u32) -> f32 {
        self.pmf_walk(ctx, light)
    }

    #[inline(always)]
    fn pmf_walk(&self, ctx: &LightCtx, light: u32) -> f32 {
        let (Some(&trail), Some(mut at)) = (self.trail.get(light as usize), self.root) else {
            return 0.0;
        };
        let mut pmf = 1.0f32;
        for level in 0..=MAX_LEVEL {
            if at & LEAF != 0 {
                debug_assert_eq!(at & !LEAF, light);
                return pmf;
            }
            let node = &self.nodes[at as usize];
            let k = (trail >> (2 * level) & 3) as usize;
            pmf *= Self::child_probs(node, ctx).to_array()[k];
            at = node.child[k];
        }
        0.0
    }
}

const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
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

    #[test]
    fn sampling_follows_pmf_where_some_lights_cannot_reach() {
        // Emitters facing up and down on three levels, narrow and wide emission, some
        // two-sided: at each receiver some clusters have no importance.
        let lights: Vec<LightBounds> = (0..29)
            .map(|i| {
                let f = i as f32;
                let p = Vec3::new(
                    (f * 0.71).sin() * 2.0,
                    (i % 3) as f32 - 1.0,
                    (f * 0.3).cos(),
                );
                LightBounds {
                    lo: p - 0.05,
                    hi: p + 0.05,
                    axis: if i % 2 == 0 { Vec3::Y } else { -Vec3::Y },
                    theta_o: 0.0,
                    theta_e: if i % 4 == 1 {
                        0.3
                    } else {
                        0.5 * std::f32::consts::PI
                    },
                    phi: 1.0 + (i % 7) as f32,
                    two_sided: i % 5 == 0,
                }
            })
            .collect();
        let tree = LightTree::build(&lights);
        for ctx in [
            LightCtx {
                p: Vec3::new(0.2, -0.5, 0.1),
                n: Vec3::Y,
                transmits: false,
            },
            LightCtx {
                p: Vec3::new(-1.0, 0.5, 0.7),
                n: Vec3::new(0.3, -1.0, 0.2).normalize(),
                transmits: true,
            },
        ] {
            let pmf: Vec<f32> = (0..lights.len() as u32)
                .map(|l| tree.pmf(&ctx, l))
                .collect();
            let sum: f32 = pmf.iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "{sum}");
            assert!(pmf.iter().filter(|&&p| p > 0.0).count() > 5, "{pmf:?}");
            // Stratified numbers: each light takes its share of [0, 1), to the rounding.
            const N: usize = 100_000;
            let mut count = vec![0usize; lights.len()];
            for k in 0..N {
                let u = (k as f32 + 0.5) / N as f32;
                let (l, p) = tree.sample(&ctx, u).unwrap();
                assert_eq!(p.to_bits(), pmf[l as usize].to_bits(), "light {l}");
                count[l as usize] += 1;
            }
            for (l, &c) in count.iter().enumerate() {
                let f = c as f32 / N as f32;
                assert!(
                    (f - pmf[l]).abs() <= 2.0 / N as f32 + 1e-5,
                    "light {l}: frequency {f}, pmf {}",
                    pmf[l]
                );
            }
        }
    }

    #[test]
    fn avx_walks_give_the_portable_bits() {
        // Receivers and lights where some clusters have no importance, some a tiny one.
        let lights: Vec<LightBounds> = (0..53)
            .map(|i| {
                let f = i as f32;
                let p = Vec3::new((f * 0.9).sin() * 3.0, (f * 0.4).cos(), (i % 4) as f32);
                LightBounds {
                    lo: p - 0.1 * (i % 3) as f32,
                    hi: p + 0.1,
                    axis: Vec3::new((f * 0.3).cos(), 1.0, (f * 0.5).sin()).normalize(),
                    theta_o: 0.2 * (i % 4) as f32,
                    theta_e: 0.4 + 0.2 * (i % 6) as f32,
                    phi: 0.5 + (i % 9) as f32,
                    two_sided: i % 7 == 0,
                }
            })
            .collect();
        let mut tree = LightTree::build(&lights);
        if !has_avx() {
            eprintln!("no AVX on this CPU: only the portable walk runs");
        }
        let mut state = 99u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut lit = 0;
        for _ in 0..20_000 {
            let ctx = LightCtx {
                p: Vec3::new(rnd() * 8.0 - 4.0, rnd() * 3.0 - 1.5, rnd() * 5.0 - 1.0),
                n: Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5)
                    .try_normalize()
                    .unwrap_or(Vec3::Y),
                transmits: rnd() < 0.3,
            };
            let (u, l) = (rnd() * ONE_MINUS_EPS, (rnd() * 53.0) as u32);
            tree.avx = has_avx();
            let (s1, p1) = (tree.sample(&ctx, u), tree.pmf(&ctx, l));
            tree.avx = false;
            let (s0, p0) = (tree.sample(&ctx, u), tree.pmf(&ctx, l));
            assert_eq!(
                s1.map(|(l, p)| (l, p.to_bits())),
                s0.map(|(l, p)| (l, p.to_bits()))
            );
            assert_eq!(p1.to_bits(), p0.to_bits(), "{ctx:?} light {l}");
            lit += (p0 > 0.0) as usize;
        }
        assert!(lit > 5_000, "too few receivers that light {lit}");
    }

    #[test]
    fn one_light_needs_no_walk() {
        let tree = LightTree::build(&[point(Vec3::ONE, 2.0)]);
        assert!(tree.nodes.is_empty());
        let ctx = LightCtx {
            p: Vec3::ZERO,
            n: Vec3::Y,
            transmits: false,
        };
        assert_eq!(tree.sample(&ctx, 0.7), Some((0, 1.0)));
        assert_eq!(tree.pmf(&ctx, 0), 1.0);
        assert_eq!(tree.pmf(&ctx, 1), 0.0);
    }

    #[test]
    fn collapsed_tree_is_half_as_deep() {
        let lights: Vec<LightBounds> = (0..300)
            .map(|i| {
                let f = i as f32;
                point(
                    Vec3::new(f, (f * 0.7).sin(), (f * 1.3).cos()),
                    1.0 + (i % 3) as f32,
                )
            })
            .collect();
        // The binary build's depth.
        let mut arena = Vec::new();
        let mut items: Vec<u32> = (0..lights.len() as u32).collect();
        let root = build_binary(&mut arena, &lights, &mut items, 0);
        fn depth(arena: &[BinNode], b: usize) -> usize {
            arena[b]
                .kids
                .map_or(0, |[x, y]| 1 + depth(arena, x).max(depth(arena, y)))
        }
        let binary = depth(&arena, root);
        let tree = LightTree::build(&lights);
        let mut deepest = 0;
        for l in 0..lights.len() {
            let mut at = tree.root.unwrap();
            let mut levels = 0;
            while at & LEAF == 0 {
                let k = (tree.trail[l] >> (2 * levels) & 3) as usize;
                at = tree.nodes[at as usize].child[k];
                levels += 1;
            }
            assert_eq!(at & !LEAF, l as u32);
            deepest = deepest.max(levels);
        }
        assert!(binary >= 9, "{binary}");
        assert_eq!(deepest, binary.div_ceil(2), "binary depth {binary}");
    }
}
