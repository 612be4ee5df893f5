//! The channel table of `x.exr`: every intrinsic buffer's EXR channel names, in the order of
//! the renderer's per-sample surface record, plus the per-pixel statistics and id channels.
//!
//! It sits below everything that reads or writes the buffers: the renderer fills records in
//! this order, the output layer names EXR channels from it, and the compositor (which needs
//! only images) finds channels by these names. Meanings and units: `docs/conventions.md` and
//! the `conventions` block of every `meta.json`.
//!
//! Depends on nothing.

/// Number of floats in one sample's surface record.
pub const NX: usize = 34;

/// EXR channel names of the surface record, in record order.
pub const CHANNELS: [&str; NX] = [
    "N.X", "N.Y", "N.Z", "Nw.X", "Nw.Y", "Nw.Z", "D.Z", "dist.Z", "A.R", "A.G", "A.B", "R.Y",
    "M.Y", "T.Y", "ior.Y", "ks.Y", "Le.R", "Le.G", "Le.B", "E.R", "E.G", "E.B", "S1.R", "S1.G",
    "S1.B", "S2.R", "S2.G", "S2.B", "Q.R", "Q.G", "Q.B", "B.R", "B.G", "B.B",
];

/// Per-pixel statistics written after the surface record.
pub const STATS: [&str; 5] = ["alpha.A", "var.R", "var.G", "var.B", "spp.Y"];

/// Integer (u32) id channels: of the pixel centre's first hit, 0 = nothing.
pub const IDS: [&str; 2] = ["object_id.I", "material_id.I"];

/// Every channel of `x.exr`, in the order the renderer writes them.
pub fn x_exr_channels() -> impl Iterator<Item = &'static str> {
    CHANNELS
        .iter()
        .chain(STATS.iter())
        .chain(IDS.iter())
        .copied()
}

/// Offsets of the named groups inside the surface record.
pub mod off {
    pub const N: usize = 0;
    pub const NW: usize = 3;
    pub const D: usize = 6;
    pub const DIST: usize = 7;
    pub const A: usize = 8;
    pub const R: usize = 11;
    pub const M: usize = 12;
    pub const T: usize = 13;
    pub const IOR: usize = 14;
    pub const KS: usize = 15;
    pub const LE: usize = 16;
    pub const E: usize = 19;
    pub const S1: usize = 22;
    pub const S2: usize = 25;
    pub const Q: usize = 28;
    pub const B: usize = 31;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each offset names the first channel of its group.
    #[test]
    fn offsets_match_names() {
        let first = |o: usize| CHANNELS[o].split('.').next().unwrap();
        for (o, g) in [
            (off::N, "N"),
            (off::NW, "Nw"),
            (off::D, "D"),
            (off::DIST, "dist"),
            (off::A, "A"),
            (off::R, "R"),
            (off::M, "M"),
            (off::T, "T"),
            (off::IOR, "ior"),
            (off::KS, "ks"),
            (off::LE, "Le"),
            (off::E, "E"),
            (off::S1, "S1"),
            (off::S2, "S2"),
            (off::Q, "Q"),
            (off::B, "B"),
        ] {
            assert_eq!(first(o), g);
        }
    }
}
