//! How a texture's texels are held in memory: linear floats, the file's 8-bit values
//! decoded at lookup through a 256-entry table, or, for an image of at most 256 distinct
//! texels, a byte per texel indexing a palette of them decoded.
//!
//! An 8-bit texel takes 4 bytes instead of 16, so the textures of a typical interior fit in
//! the L2 cache. The tables hold exactly the floats the loader used to store (the `image`
//! crate's `v / 255`, then the sRGB decode for colour channels), so a lookup returns the same
//! `f32` either way and every image stays bit-identical. Pure data: no file formats here.

use crate::math::color::srgb_to_linear;
use glam::Vec4;
use std::sync::LazyLock;

/// A table from an 8-bit channel value to the float the loader stores for it. The `image`
/// crate's `to_rgba32f`, which the loader used before texels were kept compact, expands bytes
/// in two ways that differ in the last bit for some values: `v / 255` from RGB and RGBA images,
/// `v * (1 / 255)` from grey ones; colour textures then take the sRGB decode of that
/// (`loader::image` tests each layout against `to_rgba32f` for every byte value).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Table8 {
    /// `v / 255`.
    Div,
    /// `v * (1 / 255)`.
    MulRecip,
    /// sRGB decode of `v / 255`.
    SrgbDiv,
    /// sRGB decode of `v * (1 / 255)`.
    SrgbMulRecip,
}

/// `v / 255`, as the `image` crate converts a byte of an RGB(A) image to a float.
#[inline]
pub fn unorm8_div(v: u8) -> f32 {
    v as f32 / u8::MAX as f32
}

/// `v * (1 / 255)`, as the `image` crate converts a byte of a grey image to a float.
#[inline]
pub fn unorm8_mul(v: u8) -> f32 {
    const R: f32 = 1.0 / u8::MAX as f32;
    v as f32 * R
}

fn build(f: impl Fn(u8) -> f32) -> [f32; 256] {
    std::array::from_fn(|i| f(i as u8))
}

/// The four tables in [`Table8`]'s order, behind one lazy initialisation: a lookup's two
/// tables cost one check of it (each of four statics was an out-of-line call per table).
static TABLES: LazyLock<[[f32; 256]; 4]> = LazyLock::new(|| {
    [
        build(unorm8_div),
        build(unorm8_mul),
        build(|v| srgb_to_linear(unorm8_div(v))),
        build(|v| srgb_to_linear(unorm8_mul(v))),
    ]
});

impl Table8 {
    #[inline]
    fn index(self) -> usize {
        match self {
            Table8::Div => 0,
            Table8::MulRecip => 1,
            Table8::SrgbDiv => 2,
            Table8::SrgbMulRecip => 3,
        }
    }

    #[inline]
    pub fn get(self) -> &'static [f32; 256] {
        &TABLES[self.index()]
    }

    /// The tables of `colour` and `alpha` at once.
    #[inline(always)]
    pub fn pair(colour: Table8, alpha: Table8) -> (&'static [f32; 256], &'static [f32; 256]) {
        let t: &'static [[f32; 256]; 4] = &TABLES;
        (&t[colour.index()], &t[alpha.index()])
    }

    /// The same expansion followed by the sRGB decode.
    pub fn srgb(self) -> Table8 {
        match self {
            Table8::Div | Table8::SrgbDiv => Table8::SrgbDiv,
            Table8::MulRecip | Table8::SrgbMulRecip => Table8::SrgbMulRecip,
        }
    }
}

/// One texel through the tables.
#[inline(always)]
pub fn decode8(p: [u8; 4], colour: &[f32; 256], alpha: &[f32; 256]) -> Vec4 {
    Vec4::new(
        colour[p[0] as usize],
        colour[p[1] as usize],
        colour[p[2] as usize],
        alpha[p[3] as usize],
    )
}

/// A texture's texels, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// An 8-bit image of at most 256 distinct texels ([`Texels::compact`]): one byte a texel,
    /// an index into `palette`, which holds each distinct texel decoded as [`Texels::Rgba8`]
    /// decodes it (unused entries zero). A quarter of the memory, and one load a texel.
    Pal8 {
        index: Vec<u8>,
        palette: Box<[Vec4; 256]>,
    },
    /// Linear float RGBA: 16-bit and float images, constants, textures baked from others.
    F32(Vec<Vec4>),
    /// An 8-bit image's RGBA bytes as the file holds them (grey expanded to RGB, missing alpha
    /// 255), decoded at lookup: R, G, B through `colour`, A through `alpha`.
    Rgba8 {
        data: Vec<[u8; 4]>,
        colour: Table8,
        alpha: Table8,
    },
}

impl From<Vec<Vec4>> for Texels {
    fn from(v: Vec<Vec4>) -> Self {
        Texels::F32(v)
    }
}

/// Fewer texels than this stay [`Texels::Rgba8`]: the palette's 4 kB would not pay.
const PALETTE_MIN_TEXELS: usize = 4096;

impl Texels {
    /// Keep an 8-bit image of at most 256 distinct texels as [`Texels::Pal8`] (when that
    /// takes less memory); every texel reads back the same floats.
    pub fn compact(&mut self) {
        if let Texels::Rgba8 {
            data,
            colour,
            alpha,
        } = self
            && data.len() >= PALETTE_MIN_TEXELS
            && let Some(p) = Texels::palette(data, *colour, *alpha)
        {
            *self = p;
        }
    }

    /// `data` as [`Texels::Pal8`], if it has at most 256 distinct texels.
    pub fn palette(data: &[[u8; 4]], colour: Table8, alpha: Table8) -> Option<Texels> {
        let mut slots: std::collections::HashMap<[u8; 4], u8> = Default::default();
        let mut palette = Box::new([Vec4::ZERO; 256]);
        let (c, a) = Table8::pair(colour, alpha);
        let mut index = Vec::with_capacity(data.len());
        for &p in data {
            let n = slots.len();
            let k = match slots.get(&p) {
                Some(&k) => k,
                None => {
                    let k = u8::try_from(n).ok()?;
                    palette[n] = decode8(p, c, a);
                    slots.insert(p, k);
                    k
                }
            };
            index.push(k);
        }
        Some(Texels::Pal8 { index, palette })
    }

    pub fn len(&self) -> usize {
        match self {
            Texels::F32(v) => v.len(),
            Texels::Rgba8 { data, .. } => data.len(),
            Texels::Pal8 { index, .. } => index.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Texel `i` as linear floats.
    pub fn get(&self, i: usize) -> Vec4 {
        match self {
            Texels::F32(v) => v[i],
            Texels::Rgba8 {
                data,
                colour,
                alpha,
            } => decode8(data[i], colour.get(), alpha.get()),
            Texels::Pal8 { index, palette } => palette[index[i] as usize],
        }
    }

    /// Every texel as linear floats, in order.
    pub fn iter(&self) -> impl Iterator<Item = Vec4> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Bytes of texel memory.
    pub fn bytes(&self) -> usize {
        match self {
            Texels::F32(v) => v.len() * std::mem::size_of::<Vec4>(),
            Texels::Rgba8 { data, .. } => data.len() * 4,
            Texels::Pal8 { index, palette } => index.len() + std::mem::size_of_val(&**palette),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_hold_their_formulas() {
        for v in 0..=255u8 {
            let (d, m) = (v as f32 / 255.0, v as f32 * (1.0f32 / 255.0));
            let bits = |t: Table8| t.get()[v as usize].to_bits();
            assert_eq!(bits(Table8::Div), d.to_bits());
            assert_eq!(bits(Table8::MulRecip), m.to_bits());
            assert_eq!(bits(Table8::SrgbDiv), srgb_to_linear(d).to_bits());
            assert_eq!(bits(Table8::SrgbMulRecip), srgb_to_linear(m).to_bits());
        }
        // The two expansions are different functions (why there are two tables).
        assert!((0..=255u8).any(|v| unorm8_div(v) != unorm8_mul(v)));
        assert_eq!(unorm8_div(255), 1.0);
        assert_eq!(Table8::MulRecip.srgb(), Table8::SrgbMulRecip);
        assert_eq!(Table8::SrgbDiv.srgb(), Table8::SrgbDiv);
    }

    /// A palette reads back what the 8-bit texels decode to, bit for bit; more than 256
    /// distinct texels, or too few texels, stay 8-bit.
    #[test]
    fn palette_texels_equal_the_rgba8_ones() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for distinct in [1usize, 2, 37, 256] {
            let colours: Vec<[u8; 4]> = (0..distinct)
                .map(|k| {
                    let b = next().to_le_bytes();
                    [b[0], b[1], b[2], k as u8]
                })
                .collect();
            let data: Vec<[u8; 4]> = (0..5000)
                .map(|i| {
                    colours[if i < distinct {
                        i
                    } else {
                        next() as usize % distinct
                    }]
                })
                .collect();
            for (colour, alpha) in [
                (Table8::SrgbDiv, Table8::Div),
                (Table8::MulRecip, Table8::MulRecip),
            ] {
                let rgba = Texels::Rgba8 {
                    data: data.clone(),
                    colour,
                    alpha,
                };
                let mut pal = rgba.clone();
                pal.compact();
                assert!(matches!(pal, Texels::Pal8 { .. }));
                assert_eq!(pal.len(), rgba.len());
                assert_eq!(pal.bytes(), 5000 + 4096);
                for i in 0..data.len() {
                    let (a, b) = (pal.get(i), rgba.get(i));
                    assert_eq!(
                        a.to_array().map(f32::to_bits),
                        b.to_array().map(f32::to_bits)
                    );
                }
            }
        }
        let many: Vec<[u8; 4]> = (0..5000u32).map(|i| i.to_le_bytes()).collect();
        assert!(Texels::palette(&many, Table8::Div, Table8::Div).is_none());
        let few = vec![[1u8, 2, 3, 4]; 100];
        let mut small = Texels::Rgba8 {
            data: few,
            colour: Table8::Div,
            alpha: Table8::Div,
        };
        small.compact();
        assert!(matches!(small, Texels::Rgba8 { .. }));
    }

    #[test]
    fn get_and_iter_agree() {
        let t = Texels::Rgba8 {
            data: vec![[0, 128, 255, 7], [1, 2, 3, 4]],
            colour: Table8::SrgbDiv,
            alpha: Table8::Div,
        };
        let v: Vec<Vec4> = t.iter().collect();
        assert_eq!(v.len(), 2);
        assert_eq!(v[1], t.get(1));
        assert_eq!(v[0].z, 1.0);
        assert_eq!(v[0].w, 7.0 / 255.0);
        assert_eq!(t.bytes(), 8);
    }
}
