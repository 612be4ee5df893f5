//! The 8-wide BVH (`--accel wide`): nodes of eight child boxes in structure-of-arrays form,
//! tested against a ray in one SIMD pass, and leaves of up to eight triangles tested the same
//! way. Built by collapsing obvhs's binary BVH (PLOC, reinsertion-optimised) three levels at a
//! time (`build.rs`); traversed with a small stack (`traverse.rs`); the
//! triangle packets and their Möller-Trumbore test (`packet.rs`) give the very bits
//! [`super::Triangle::intersect`] gives, lane by lane.
//!
//! The SIMD code is written once over [`crate::math::simd::F32x8`] and compiled twice: with
//! AVX2 + FMA (chosen at run time when the CPU has them) and portably.

mod build;
mod packet;
mod traverse;

use super::{Hit, Ray, Triangle};
use crate::math::simd::{Isa, Portable};
use packet::Packet;
use std::mem::MaybeUninit;

/// Eight child boxes and their references: 224 bytes, 32-byte aligned (at 64 they were
/// padded to 256), four cache lines either way.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Node {
    /// `[min x, min y, min z, max x, max y, max z]`, one lane per child; an empty slot has
    /// min = +inf and max = -inf, which no ray hits.
    pub bounds: [[f32; 8]; 6],
    /// Per child: an inner node's index, or [`LEAF`] | packet << 6 | first lane << 3 |
    /// (lanes - 1): a leaf is a run of lanes of one packet, which sibling leaves may share.
    pub child: [u32; 8],
}

/// Marks a leaf reference.
pub const LEAF: u32 = 1 << 31;
/// An empty child slot.
pub const EMPTY: u32 = u32::MAX;

/// Deepest tree the traversal's fixed stack serves (16 entries per level, see
/// `WideBvh::stack_size`); deeper trees (pathological inputs) traverse with a heap stack.
const STACK: usize = 512;

pub struct WideBvh {
    /// Root first; empty for an empty scene.
    nodes: Vec<Node>,
    packets: Vec<Packet>,
    /// Levels of nodes below the root, for the stack size.
    depth: usize,
    isa: Isa,
}

impl WideBvh {
    pub fn build(triangles: &[Triangle]) -> Self {
        Self::build_with(triangles, Isa::detect())
    }

    /// Build for a given instruction set (tests use the portable one on an AVX2 machine).
    pub fn build_with(triangles: &[Triangle], isa: Isa) -> Self {
        let (nodes, packets, depth) = build::build(triangles);
        WideBvh {
            nodes,
            packets,
            depth,
            isa,
        }
    }

    /// Bytes held by the nodes and the triangle packets.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + self.packets.len() * std::mem::size_of::<Packet>()
    }

    /// Entries the traversals' stacks need. Any hit: seven pending children per level.
    /// Closest hit, which opens the top two entries together when both are inner nodes: a
    /// node is opened only once everything pushed after its own entry was popped (or it is
    /// the second of a pair), so a level holds the pending children of at most two opened
    /// nodes, sixteen entries; one level more of slack for the step that pushes.
    fn stack_size(&self) -> usize {
        16 * (self.depth + 2) + 1
    }

    #[inline]
    pub fn intersect<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, accept: F) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        if self.stack_size() > STACK {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size()];
            return traverse::closest::<Portable, F>(self, ray, accept, &mut stack);
        }
        // Not zeroed: 2 KiB of stores per ray would cost more than a small scene's traversal.
        let mut stack = [MaybeUninit::uninit(); STACK];
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is Avx2 only when the CPU has AVX2 and FMA.
            Isa::Avx2 => unsafe { closest_avx2(self, ray, accept, &mut stack) },
            _ => traverse::closest::<Portable, F>(self, ray, accept, &mut stack),
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, accept: F) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        if self.stack_size() > STACK {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size()];
            return traverse::any::<Portable, F>(self, ray, accept, &mut stack);
        }
        let mut stack = [MaybeUninit::uninit(); STACK];
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2 => unsafe { any_avx2(self, ray, accept, &mut stack) },
            _ => traverse::any::<Portable, F>(self, ray, accept, &mut stack),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn closest_avx2<F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    ray: &Ray,
    accept: F,
    stack: &mut [MaybeUninit<(u32, f32)>],
) -> Option<Hit> {
    traverse::closest::<crate::math::simd::Avx2, F>(bvh, ray, accept, stack)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn any_avx2<F: FnMut(u32, f32, f32) -> bool>(
    bvh: &WideBvh,
    ray: &Ray,
    accept: F,
    stack: &mut [MaybeUninit<u32>],
) -> bool {
    traverse::any::<crate::math::simd::Avx2, F>(bvh, ray, accept, stack)
}
