//! The intrinsic buffers X of one camera sample, and the channel table that names them.
//! Channel names, order and meaning follow docs/intrinsic-buffers.md.

use glam::Vec3;

/// Number of floats in one sample's surface record.
pub const NX: usize = 34;

/// EXR channel names of the surface record, in record order.
pub const CHANNELS: [&str; NX] = [
    "N.X", "N.Y", "N.Z", "Nw.X", "Nw.Y", "Nw.Z", "D.Z", "dist.Z", "A.R", "A.G", "A.B", "R.Y",
    "M.Y", "T.Y", "ior.Y", "ks.Y", "Le.R", "Le.G", "Le.B", "E.R", "E.G", "E.B", "S1.R", "S1.G",
    "S1.B", "S2.R", "S2.G", "S2.B", "Q.R", "Q.G", "Q.B", "B.R", "B.G", "B.B",
];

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
}

/// The first-hit record of one camera sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct XSample {
    pub n_cam: Vec3,
    pub n_world: Vec3,
    pub depth: f32,
    pub dist: f32,
    pub albedo: Vec3,
    pub roughness: f32,
    pub metallic: f32,
    pub transparency: f32,
    pub ior: f32,
    pub ks: f32,
    pub le: Vec3,
    pub e: Vec3,
    pub s1: Vec3,
    pub s2: Vec3,
    pub q: Vec3,
    pub b: Vec3,
}

impl XSample {
    pub fn to_array(&self) -> [f32; NX] {
        let mut a = [0.0; NX];
        let mut put3 = |o: usize, v: Vec3| a[o..o + 3].copy_from_slice(&v.to_array());
        put3(off::N, self.n_cam);
        put3(off::NW, self.n_world);
        put3(off::A, self.albedo);
        put3(off::LE, self.le);
        put3(off::E, self.e);
        put3(off::S1, self.s1);
        put3(off::S2, self.s2);
        put3(off::Q, self.q);
        put3(off::B, self.b);
        a[off::D] = self.depth;
        a[off::DIST] = self.dist;
        a[off::R] = self.roughness;
        a[off::M] = self.metallic;
        a[off::T] = self.transparency;
        a[off::IOR] = self.ior;
        a[off::KS] = self.ks;
        a
    }
}

/// What one camera sample produces.
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleRecord {
    pub beauty: Vec3,
    /// Did the camera ray hit geometry?
    pub hit: bool,
    /// For a miss: the environment radiance (the miss value of Le).
    pub miss_le: Vec3,
    pub x: XSample,
}
