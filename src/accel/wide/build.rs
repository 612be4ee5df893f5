//! Building the 8-wide BVH: obvhs builds a binary BVH (PLOC, reinsertion of 30 % of the
//! nodes, leaves of at most eight triangles chosen by its SAH collapse); each wide node then
//! takes a binary node's subtree and opens the child of largest surface area until it has
//! eight children (the greedy collapse of Wald et al. 2008, "Getting Rid of Packets"). A
//! subtree of at most eight triangles becomes one leaf, a run of lanes of one triangle packet
//! (testing eight triangles costs one SIMD pass, the same as testing one); the small leaves of
//! a node share packets (`pack_leaves`), so they take fewer cache lines.

use super::packet::Packet;
use super::{EMPTY, LEAF, Node};
use crate::accel::Triangle;
use crate::accel::leaves::to_obvhs;
use obvhs::bvh2::{Bvh2, builder::build_bvh2_from_tris};
use obvhs::{BvhBuildParams, aabb::Aabb};
use std::time::Duration;

/// Nodes (root first), triangle packets and the number of levels below the root.
pub fn build(triangles: &[Triangle]) -> (Vec<Node>, Vec<Packet>, usize) {
    if triangles.is_empty() {
        return (Vec::new(), Vec::new(), 0);
    }
    // Six times the medium build's reinsertion: on the large interior (284k triangles) the
    // closest-hit walks take 17 % fewer instructions for 0.2 CPU-s more of build, which a
    // render of a million samples pays back (and a dataset's views share the build). The
    // tree's shape does not change any hit (ties go to the smaller id, `traverse::closest`).
    let params = BvhBuildParams {
        max_prims_per_leaf: 8,
        reinsertion_batch_ratio: 0.3,
        ..BvhBuildParams::medium_build()
    };
    let bvh2 = build_bvh2_from_tris(&to_obvhs(triangles), params, &mut Duration::default());
    let empty = Node {
        bounds: [
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
        ],
        child: [EMPTY; 8],
    };
    let counts = subtree_counts(&bvh2);
    let mut nodes = vec![empty];
    let mut packets = Vec::new();
    let mut depth = 0;
    // (binary node whose subtree fills the wide node, wide node index, its level)
    let mut work = vec![(0usize, 0usize, 0usize)];
    while let Some((n2, slot, level)) = work.pop() {
        depth = depth.max(level);
        // (lane, triangles) of the node's leaf children, packed together below.
        let mut leaves = Vec::new();
        for (lane, c) in open(&bvh2, &counts, n2).into_iter().enumerate() {
            let b = &bvh2.nodes[c];
            set_bounds(&mut nodes[slot], lane, &b.aabb);
            if becomes_leaf(&bvh2, &counts, c) {
                let mut ids = Vec::new();
                subtree_prims(&bvh2, c, &mut ids);
                leaves.push((lane, ids));
            } else {
                nodes.push(empty);
                work.push((c, nodes.len() - 1, level + 1));
                nodes[slot].child[lane] = (nodes.len() - 1) as u32;
            }
        }
        for (lane, r) in pack_leaves(&mut packets, triangles, &leaves) {
            nodes[slot].child[lane] = r;
        }
    }
    (nodes, packets, depth)
}

/// A binary leaf, or a subtree that fits one packet.
fn becomes_leaf(bvh2: &Bvh2, counts: &[usize], n: usize) -> bool {
    counts[n] <= 8 || bvh2.nodes[n].prim_count > 0
}

/// Triangles under each binary node.
fn subtree_counts(bvh2: &Bvh2) -> Vec<usize> {
    let mut counts = vec![0; bvh2.nodes.len()];
    // Post-order without recursion: visit, then fill counts on the way back.
    let mut stack = vec![(0usize, false)];
    while let Some((n, done)) = stack.pop() {
        let node = &bvh2.nodes[n];
        if node.prim_count > 0 {
            counts[n] = node.prim_count as usize;
        } else if done {
            let f = node.first_index as usize;
            counts[n] = counts[f] + counts[f + 1];
        } else {
            let f = node.first_index as usize;
            stack.extend([(n, true), (f, false), (f + 1, false)]);
        }
    }
    counts
}

/// The triangles under a binary node, in leaf order.
fn subtree_prims(bvh2: &Bvh2, n: usize, out: &mut Vec<u32>) {
    let node = &bvh2.nodes[n];
    if node.prim_count > 0 {
        let first = node.first_index as usize;
        out.extend_from_slice(&bvh2.primitive_indices[first..first + node.prim_count as usize]);
    } else {
        let f = node.first_index as usize;
        subtree_prims(bvh2, f, out);
        subtree_prims(bvh2, f + 1, out);
    }
}

/// The up to eight binary nodes under `n2` that a wide node holds: its two children, then
/// repeatedly the one of largest surface area that is not to become a leaf, replaced by its
/// two children.
fn open(bvh2: &Bvh2, counts: &[usize], n2: usize) -> Vec<usize> {
    if becomes_leaf(bvh2, counts, n2) {
        return vec![n2]; // a root that is a leaf
    }
    let node = &bvh2.nodes[n2];
    let first = node.first_index as usize;
    let mut kids = vec![first, first + 1];
    while kids.len() < 8 {
        let widest = kids
            .iter()
            .enumerate()
            .filter(|(_, k)| !becomes_leaf(bvh2, counts, **k))
            .max_by(|a, b| {
                let area = |k: usize| bvh2.nodes[k].aabb.half_area();
                area(*a.1).total_cmp(&area(*b.1))
            })
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let f = bvh2.nodes[kids[i]].first_index as usize;
        kids[i] = f;
        kids.push(f + 1);
    }
    kids
}

fn set_bounds(node: &mut Node, lane: usize, b: &Aabb) {
    for a in 0..3 {
        node.bounds[a][lane] = b.min[a];
        node.bounds[a + 3][lane] = b.max[a];
    }
}

/// Pack the leaf children of one node (`(lane, triangles)`, at most eight triangles each)
/// into new packets, several small leaves sharing one (first fit, largest first: a node's
/// leaves then take fewer cache lines, and siblings hit by one ray come in together), and
/// return each lane's leaf reference. A leaf's triangles keep their order, in consecutive
/// lanes, so its candidates are the same and tested in the same order as alone.
fn pack_leaves(
    packets: &mut Vec<Packet>,
    triangles: &[Triangle],
    leaves: &[(usize, Vec<u32>)],
) -> Vec<(usize, u32)> {
    let mut order: Vec<usize> = (0..leaves.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(leaves[i].1.len()));
    // Per new packet: its triangles so far.
    let mut bins: Vec<Vec<u32>> = Vec::new();
    let mut placed = vec![(0usize, 0usize); leaves.len()];
    for i in order {
        let ids = &leaves[i].1;
        assert!(
            (1..=8).contains(&ids.len()),
            "wide BVH: a leaf of {} triangles",
            ids.len()
        );
        let bin = match bins.iter().position(|b| b.len() + ids.len() <= 8) {
            Some(b) => b,
            None => {
                bins.push(Vec::new());
                bins.len() - 1
            }
        };
        placed[i] = (bin, bins[bin].len());
        bins[bin].extend_from_slice(ids);
    }
    let first = packets.len();
    assert!(
        first + bins.len() <= 1 << 25,
        "wide BVH: more than 2^25 triangle packets"
    );
    packets.extend(bins.iter().map(|ids| Packet::new(triangles, ids)));
    leaves
        .iter()
        .zip(placed)
        .map(|((lane, ids), (bin, start))| (*lane, leaf_ref(first + bin, start, ids.len())))
        .collect()
}

/// A leaf reference: [`LEAF`] | packet << 6 | first lane << 3 | (lanes - 1).
fn leaf_ref(packet: usize, start: usize, lanes: usize) -> u32 {
    debug_assert!(start + lanes <= 8 && lanes >= 1);
    LEAF | ((packet as u32) << 6) | ((start as u32) << 3) | (lanes as u32 - 1)
}
