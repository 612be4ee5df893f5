//! The tree's tests: probabilities that sum to one, sampling that follows them, the AVX
//! walks' bits, the favoured children's lanes, the collapsed shape.

use super::*;
use crate::math::ONE_MINUS_EPS;
use crate::math::sampler::Sampler;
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
    if !(Isa::detect() == Isa::Avx2) {
        eprintln!("no AVX on this CPU: only the portable walk runs");
    }
    let mut rng = Sampler::new(99, 0, 0);
    let mut rnd = || rng.next_1d();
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
        tree.avx = Isa::detect() == Isa::Avx2;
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

#[test]
fn favoured_lanes_give_a_pass_per_node_bits() {
    // Clusters of different power on several levels, so that nodes have favoured children
    // and walks go both to them and past them.
    let lights: Vec<LightBounds> = (0..200)
        .map(|i| {
            let f = i as f32;
            let p = Vec3::new(
                (f * 0.37).sin() * 4.0,
                (f * 0.11).cos(),
                (i % 13) as f32 * 0.3,
            );
            LightBounds {
                lo: p - 0.05 * (i % 3) as f32,
                hi: p + 0.05,
                axis: Vec3::new((f * 0.3).cos(), -1.0, (f * 0.5).sin()).normalize(),
                theta_o: 0.3 * (i % 3) as f32,
                theta_e: 0.5 + 0.2 * (i % 5) as f32,
                phi: 0.2 + (i % 11) as f32 * (1.0 + (i % 4) as f32),
                two_sided: i % 6 == 0,
            }
        })
        .collect();
    let tree = LightTree::build(&lights);
    assert!(tree.nodes.iter().filter(|n| n.fav != NO_FAV).count() > 10);
    // The probability of `light` with a pass of its own at every node (lanes 0..4 only).
    let per_node = |ctx: &LightCtx, light: u32| {
        let mut at = tree.root.unwrap();
        let mut pmf = 1.0f32;
        let mut level = 0;
        while at & LEAF == 0 {
            let node = &tree.nodes[at as usize];
            let k = (tree.trail[light as usize] >> (2 * level) & 3) as usize;
            pmf *= LightTree::child_probs::<Portable>(node, ctx, None)
                .0
                .to_array()[k];
            at = node.child[k];
            level += 1;
        }
        pmf
    };
    let mut rng = Sampler::new(5, 0, 0);
    let mut rnd = || rng.next_1d();
    let (mut favoured, mut lit) = (0, 0);
    for _ in 0..3000 {
        let ctx = LightCtx {
            p: Vec3::new(rnd() * 10.0 - 5.0, rnd() * 3.0 - 1.5, rnd() * 5.0 - 1.0),
            n: Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5)
                .try_normalize()
                .unwrap_or(Vec3::Y),
            transmits: rnd() < 0.3,
        };
        let (l, p) = tree.sample(&ctx, rnd() * ONE_MINUS_EPS).unwrap();
        assert_eq!(
            p.to_bits(),
            per_node(&ctx, l).to_bits(),
            "{ctx:?} light {l}"
        );
        let l = (rnd() * 200.0) as u32;
        let q = tree.pmf(&ctx, l);
        assert_eq!(
            q.to_bits(),
            per_node(&ctx, l).to_bits(),
            "{ctx:?} light {l}"
        );
        lit += (q > 0.0) as usize;
        // Walks that took the lanes of a favoured child.
        let root = &tree.nodes[0];
        favoured += (tree.trail[l as usize] & 3 == root.fav as u64) as usize;
    }
    assert!(
        lit > 1000 && favoured > 300,
        "lit {lit}, favoured {favoured}"
    );
}
