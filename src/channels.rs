//! The channel table of `x.exr`: every intrinsic buffer's EXR channel names, in the order of
//! the renderer's per-sample record (surface buffers, then the sums of the per-lobe layers),
//! plus the emission layer, the per-pixel statistics and id channels.
//!
//! It sits below everything that reads or writes the buffers: the renderer fills records in
//! this order, the output layer names EXR channels from it, and the compositor (which needs
//! only images) finds channels by these names. Meanings and units: `docs/conventions.md` and
//! the `conventions` block of every `meta.json`.
//!
//! Depends on nothing.

/// Number of floats in one sample's record: the surface buffers (`..off::LD`) and the sums
/// of the per-lobe layers (`off::LD..`).
pub const NX: usize = 47;

/// Surface buffers `..N_SURFACE` of the record are averaged over the samples that hit
/// geometry (coverage-normalised); the layer sums `N_SURFACE..NX` over all samples (a miss
/// adds 0 to them).
pub const N_SURFACE: usize = 38;

/// EXR channel names of the record, in record order.
pub const CHANNELS: [&str; NX] = [
    "N.X", "N.Y", "N.Z", "Nw.X", "Nw.Y", "Nw.Z", "D.Z", "dist.Z", "A.R", "A.G", "A.B", "R.Y",
    "M.Y", "T.Y", "ior.Y", "ks.Y", "Le.R", "Le.G", "Le.B", "E.R", "E.G", "E.B", "S1.R", "S1.G",
    "S1.B", "S2.R", "S2.G", "S2.B", "Q.R", "Q.G", "Q.B", "B.R", "B.G", "B.B", "ksm.Y", "Lm.R",
    "Lm.G", "Lm.B", "Ld.R", "Ld.G", "Ld.B", "Ls.R", "Ls.G", "Ls.B", "Lt.R", "Lt.G", "Lt.B",
];

/// The directly seen emission layer: not in the record, formed from the sums of `Le` over the
/// hits and of the environment over the misses, divided by all samples.
pub const LEM: [&str; 3] = ["Lem.R", "Lem.G", "Lem.B"];

/// Record channels written only when asked (`epbr render --x-extra mirror`).
pub const MIRROR: [&str; 3] = ["Lm.R", "Lm.G", "Lm.B"];

/// Per-pixel statistics written after the surface record.
pub const STATS: [&str; 5] = ["alpha.A", "var.R", "var.G", "var.B", "spp.Y"];

/// Integer (u32) id channels: of the pixel centre's first hit, 0 = nothing.
pub const IDS: [&str; 2] = ["object_id.I", "material_id.I"];

/// Every channel of `x.exr`, in the order the renderer writes them; `Lm` only with `mirror`.
pub fn x_exr_channels(mirror: bool) -> impl Iterator<Item = &'static str> {
    CHANNELS
        .iter()
        .filter(move |c| mirror || !MIRROR.contains(c))
        .chain(LEM.iter())
        .chain(STATS.iter())
        .chain(IDS.iter())
        .copied()
}

/// Channel groups (the part of a name before the dot) whose content allows half-float
/// storage (`--half`): 11 significant bits, so a relative rounding error of at most 2^-11 =
/// 4.9e-4, and a range up to 65504 (a channel with a larger value in a view is kept in
/// float32 for that view):
/// - unit vectors `N`, `Nw` (an angle error below 0.03 degrees);
/// - material parameters in [0, 1] `A`, `R`, `M`, `T`, `ks`, `ksm`, and `ior` (at 1.5 the
///   error of F0 = 0.04 is under 0.1 %);
/// - radiance and lobe integrals `Le`, `E`, `S1`, `S2`, `Q`, `B`, the per-lobe layers `Lem`,
///   `Ld`, `Ls`, `Lt`, `Lm`, and the beauty `R G B` (HDR images are what half floats were
///   made for);
/// - the coverage `alpha`.
///
/// Always float32 or u32 ([`FULL_GROUPS`]): depth `D` and ray distance `dist` (half would
/// round a depth of 10 m to 8 mm, and +inf marks misses), the variance `var` (its values span
/// more decades than half's range), the sample count `spp` (exact in half only to 2048) and
/// the ids.
pub const HALF_GROUPS: [&str; 21] = [
    "N", "Nw", "A", "R", "M", "T", "ks", "ksm", "ior", "Le", "E", "S1", "S2", "Q", "B", "Lem",
    "Ld", "Ls", "Lt", "Lm", "alpha",
];

/// Channel groups always stored at full precision (see [`HALF_GROUPS`]).
pub const FULL_GROUPS: [&str; 6] = ["D", "dist", "var", "spp", "object_id", "material_id"];

/// May channel `name` (of x.exr, or `R`/`G`/`B` of beauty.exr) be stored as a half float?
pub fn half_allowed(name: &str) -> bool {
    match name.split_once('.') {
        Some((group, _)) => HALF_GROUPS.contains(&group),
        None => matches!(name, "R" | "G" | "B"),
    }
}

/// Offsets of the named groups inside the record.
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
    pub const KSM: usize = 34;
    pub const LM: usize = 35;
    /// The layer sums (normalised by all samples).
    pub const LD: usize = 38;
    pub const LS: usize = 41;
    pub const LT: usize = 44;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every channel of x.exr is classified for half storage, exactly once.
    #[test]
    fn every_channel_has_a_storage_rule() {
        for c in x_exr_channels(true) {
            let group = c.split('.').next().unwrap();
            assert!(
                HALF_GROUPS.contains(&group) != FULL_GROUPS.contains(&group),
                "channel {c}: its group must be in exactly one of HALF_GROUPS and FULL_GROUPS"
            );
        }
        assert!(half_allowed("R") && half_allowed("N.X") && half_allowed("R.Y"));
        assert!(!half_allowed("D.Z") && !half_allowed("object_id.I") && !half_allowed("spp.Y"));
    }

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
            (off::KSM, "ksm"),
            (off::LM, "Lm"),
            (off::LD, "Ld"),
            (off::LS, "Ls"),
            (off::LT, "Lt"),
        ] {
            assert_eq!(first(o), g);
        }
        assert_eq!(off::LD, N_SURFACE);
        assert_eq!(
            off::LM,
            CHANNELS.iter().position(|c| *c == MIRROR[0]).unwrap()
        );
    }

    #[test]
    fn mirror_channels_only_when_asked() {
        let without: Vec<_> = x_exr_channels(false).collect();
        let with: Vec<_> = x_exr_channels(true).collect();
        assert_eq!(with.len(), without.len() + 3);
        assert!(
            MIRROR
                .iter()
                .all(|c| with.contains(c) && !without.contains(c))
        );
        assert!(LEM.iter().all(|c| without.contains(c)));
    }
}
