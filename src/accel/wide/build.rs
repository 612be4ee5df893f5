//! Building the 8-wide BVH: obvhs builds a binary BVH (PLOC, reinsertion, leaves of at most
//! eight triangles chosen by its SAH collapse); each wide node then takes a binary node's
//! subtree and opens the child of largest surface area until it has eight children (the
//! greedy collapse of Wald et al. 2008, "Getting Rid of Packets"). A subtree of at most
//! eight triangles becomes one leaf, a single packet: testing eight triangles costs one SIMD
//! pass, the same as testing one.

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
    let params = BvhBuildParams {
        max_prims_per_leaf: 8,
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
        for (lane, c) in open(&bvh2, &counts, n2).into_iter().enumerate() {
            let b = &bvh2.nodes[c];
            set_bounds(&mut nodes[slot], lane, &b.aabb);
            nodes[slot].child[lane] = if becomes_leaf(&bvh2, &counts, c) {
                let mut ids = Vec::new();
                subtree_prims(&bvh2, c, &mut ids);
                leaf(&mut packets, triangles, &ids)
            } else {
                nodes.push(empty);
                work.push((c, nodes.len() - 1, level + 1));
                (nodes.len() - 1) as u32
            };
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

/// Pack a leaf's triangles and return its reference.
fn leaf(packets: &mut Vec<Packet>, triangles: &[Triangle], ids: &[u32]) -> u32 {
    let first = packets.len();
    for chunk in ids.chunks(8) {
        packets.push(Packet::new(triangles, chunk));
    }
    let n = packets.len() - first;
    assert!(
        (1..=8).contains(&n) && first < 1 << 28,
        "wide BVH: a leaf of {} triangles at packet {first}",
        ids.len()
    );
    LEAF | ((first as u32) << 3) | (n as u32 - 1)
}
