//! The binary build of the light hierarchy: the surface-area-orientation heuristic of Conty
//! Estevez & Kulla 2018 over bucketed centroids, median splits deep down. `tree/`
//! collapses its result into the four-wide tree it samples; nothing here is read while
//! rendering.

use super::bounds::{LightBounds, NodeBounds};

/// Deepest leaf of the binary build: it falls back to median splits from depth
/// [`SAH_DEPTH`], which ends any input of at most 2^31 lights by this depth.
pub const MAX_DEPTH: usize = 63;
const SAH_DEPTH: usize = 32;
const BUCKETS: usize = 12;

/// A node of the binary build.
pub struct BinNode {
    pub bounds: NodeBounds,
    /// Interior: the two children (indices into the build's arena). Leaf: `None`.
    pub kids: Option<[usize; 2]>,
    /// Leaf: its light.
    pub light: u32,
}

/// Build the binary tree over `items` into `arena`: the index of its root.
pub fn build_binary(
    arena: &mut Vec<BinNode>,
    lights: &[LightBounds],
    items: &mut [u32],
    depth: usize,
) -> usize {
    let bounds = items
        .iter()
        .skip(1)
        .fold(lights[items[0] as usize], |b, &i| {
            b.union(&lights[i as usize])
        });
    let kids = (items.len() > 1).then(|| {
        let mid = split(lights, items, &bounds, depth);
        let (a, b) = items.split_at_mut(mid);
        [
            build_binary(arena, lights, a, depth + 1),
            build_binary(arena, lights, b, depth + 1),
        ]
    });
    arena.push(BinNode {
        bounds: bounds.compact(),
        kids,
        light: items[0],
    });
    arena.len() - 1
}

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
