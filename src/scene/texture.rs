//! Textures: RGBA texels with bilinear filtering and glTF wrap modes. Lookups return linear
//! floats; the texels are held as [`Texels`] (floats, or 8-bit values decoded through a table
//! at lookup: sRGB for colour textures, as stored for data textures such as roughness and
//! normals).

pub use super::texels::{Table8, Texels};
use glam::{Vec2, Vec4};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WrapMode {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    #[default]
    Bilinear,
    Nearest,
}

#[derive(Clone, Debug)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Row-major, row 0 at the top (v = 0, glTF's convention).
    pub texels: Texels,
    pub wrap_s: WrapMode,
    pub wrap_t: WrapMode,
    pub filter: Filter,
}

/// Texel indices of the two neighbours around `coord` (in texel units, centres at
/// integers) along an axis of `n` texels, and the fractional weight of the second; computed
/// in floating point, so there is no integer division per lookup.
#[inline(always)]
fn axis(coord: f32, n: u32, mode: WrapMode) -> (usize, usize, f32) {
    let nf = n as f32;
    let last = n as usize - 1;
    match mode {
        WrapMode::Repeat => {
            let t = coord - nf * floor(div(coord, n));
            let i0 = index(t).min(last);
            let f = (t - i0 as f32).clamp(0.0, 1.0);
            (i0, if i0 == last { 0 } else { i0 + 1 }, f)
        }
        WrapMode::MirroredRepeat => {
            let p = 2.0 * nf;
            let t = coord - p * floor(div(coord, 2 * n));
            let k0 = index(t).min(2 * n as usize - 1);
            let f = (t - k0 as f32).clamp(0.0, 1.0);
            let k1 = if k0 + 1 == 2 * n as usize { 0 } else { k0 + 1 };
            let m = |k: usize| if k <= last { k } else { 2 * n as usize - 1 - k };
            (m(k0), m(k1), f)
        }
        WrapMode::ClampToEdge => {
            let fl = floor(coord);
            let f = coord - fl;
            let i0 = fl.clamp(0.0, last as f32) as usize;
            let i1 = (fl + 1.0).clamp(0.0, last as f32) as usize;
            (i0, i1, f)
        }
    }
}

/// `x / n as f32`, bit for bit; a multiplication where `n` is a power of two (2^-k is exact
/// and both operations round the same real number x * 2^-k once), else the division.
#[inline(always)]
fn div(x: f32, n: u32) -> f32 {
    if n.is_power_of_two() {
        x * f32::from_bits((127 - n.trailing_zeros()) << 23)
    } else {
        x / n as f32
    }
}

/// `x.floor()`, bit for bit, without the libm call the x86-64 baseline makes for it (its
/// rounding instruction is SSE4.1): below 2^23 through the truncating conversion, at and above
/// it every float is an integer already. The sign is `x`'s, as `floor` keeps it (-0 for -0).
#[inline(always)]
fn floor(x: f32) -> f32 {
    if x.abs() < 8_388_608.0 {
        // SAFETY: |x| < 2^23, so its truncation fits an i32.
        let i = unsafe { x.to_int_unchecked::<i32>() } as f32;
        let r = if i > x { i - 1.0 } else { i };
        r.copysign(x)
    } else {
        x
    }
}

/// `t as usize` wherever the result is then capped at a bound below 2^31 (as the folds cap
/// theirs at the last texel): the same saturating conversion through 32 bits, with fewer
/// instructions than through 64 (NaN and negatives give 0, values past i32 the cap).
#[inline(always)]
fn index(t: f32) -> usize {
    (t as i32).max(0) as usize
}

impl Texture {
    /// A 1x1 texture of one value (tests and defaults).
    pub fn constant(name: &str, v: Vec4) -> Self {
        Texture {
            name: name.to_string(),
            width: 1,
            height: 1,
            texels: Texels::F32(vec![v]),
            wrap_s: WrapMode::Repeat,
            wrap_t: WrapMode::Repeat,
            filter: Filter::Bilinear,
        }
    }

    /// Filtered lookup at texture coordinates `uv` (texel centres at half-integers).
    #[inline]
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        self.sample_at(self.footprint(uv))
    }

    /// Same size, wrap modes and filter: every `uv` selects the same texels and weights.
    #[inline]
    pub fn same_grid(&self, o: &Texture) -> bool {
        (
            self.width,
            self.height,
            self.wrap_s,
            self.wrap_t,
            self.filter,
        ) == (o.width, o.height, o.wrap_s, o.wrap_t, o.filter)
    }

    /// The texels and weights the filter and wrap modes select at `uv`. Inlined: returned
    /// through memory, its footprint was read back in other widths than written (a
    /// store-forwarding stall per lookup, perf).
    #[inline(always)]
    pub fn footprint(&self, uv: Vec2) -> Footprint {
        if !uv.is_finite() || uv.abs().max_element() > 1e6 {
            return Footprint::Texel(0);
        }
        let w = self.width as usize;
        match self.filter {
            Filter::Nearest => {
                let (x, _, _) = axis(uv.x * self.width as f32, self.width, self.wrap_s);
                let (y, _, _) = axis(uv.y * self.height as f32, self.height, self.wrap_t);
                Footprint::Texel(y * w + x)
            }
            Filter::Bilinear => {
                let (x0, x1, fx) = axis(uv.x * self.width as f32 - 0.5, self.width, self.wrap_s);
                let (y0, y1, fy) = axis(uv.y * self.height as f32 - 0.5, self.height, self.wrap_t);
                let (r0, r1) = (y0 * w, y1 * w);
                Footprint::Bilinear {
                    i: [r0 + x0, r0 + x1, r1 + x0, r1 + x1],
                    fx,
                    fy,
                }
            }
        }
    }

    /// The lookup at a footprint of this texture or of one on the same grid.
    #[inline]
    pub fn sample_at(&self, f: Footprint) -> Vec4 {
        match &self.texels {
            Texels::F32(v) => f.read(|i| v[i]),
            Texels::Rgba8 {
                data,
                colour,
                alpha,
            } => {
                let (c, a) = Table8::pair(*colour, *alpha);
                f.read(|i| super::texels::decode8(data[i], c, a))
            }
            Texels::Pal8 { index, palette } => f.read(|i| palette[index[i] as usize]),
        }
    }
}

impl Texture {
    /// Ask for the cache lines of the texels a lookup at `f` will read (a hint: no effect on
    /// any value).
    #[inline]
    pub fn prefetch(&self, f: Footprint) {
        use crate::math::prefetch::prefetch;
        let idx = match f {
            Footprint::Texel(i) => [i; 4],
            Footprint::Bilinear { i, .. } => i,
        };
        // The two rows of a footprint are apart; the texels of a row usually share a line.
        for i in [idx[0], idx[1], idx[2], idx[3]] {
            match &self.texels {
                Texels::F32(v) => v.get(i).map(prefetch),
                Texels::Rgba8 { data, .. } => data.get(i).map(prefetch),
                Texels::Pal8 { index, .. } => index.get(i).map(prefetch),
            };
        }
    }
}

/// Where a lookup reads: the texels (row-major indices) and weights one `uv` selects.
/// Textures on the same grid ([`Texture::same_grid`]) select the same ones, so a material
/// whose textures share their UVs computes it once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Footprint {
    /// One texel: the nearest filter, or a coordinate that is not finite or too far out.
    Texel(usize),
    /// Texels (x0, y0), (x1, y0), (x0, y1), (x1, y1), blended by `fx` along x, then `fy`.
    Bilinear { i: [usize; 4], fx: f32, fy: f32 },
}

impl Footprint {
    #[inline(always)]
    fn read(self, texel: impl Fn(usize) -> Vec4) -> Vec4 {
        match self {
            Footprint::Texel(i) => texel(i),
            Footprint::Bilinear { i, fx, fy } => {
                let a = texel(i[0]).lerp(texel(i[1]), fx);
                let b = texel(i[2]).lerp(texel(i[3]), fx);
                a.lerp(b, fy)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_and_wrap() {
        let mut t = Texture::constant("t", Vec4::ZERO);
        t.width = 2;
        t.texels = Texels::F32(vec![Vec4::ZERO, Vec4::ONE]);
        // Between the two texel centres.
        assert!((t.sample(Vec2::new(0.5, 0.5)).x - 0.5).abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.25, 0.5)).x - 0.0).abs() < 1e-6);
        assert!((t.sample(Vec2::new(1.25, 0.5)).x - 0.0).abs() < 1e-6);
        t.wrap_s = WrapMode::ClampToEdge;
        assert!((t.sample(Vec2::new(-3.0, 0.5)).x).abs() < 1e-6);
        assert!((t.sample(Vec2::new(7.0, 0.5)).x - 1.0).abs() < 1e-6);
        t.wrap_s = WrapMode::MirroredRepeat;
        assert!((t.sample(Vec2::new(1.25, 0.5)).x - 1.0).abs() < 1e-6);
        assert!((t.sample(Vec2::new(-0.25, 0.5)).x - 0.0).abs() < 1e-6);
    }

    /// The helpers `axis` uses instead of libm's floor, a division and a 64-bit conversion
    /// give the same bits as those, on special values and random bit patterns.
    #[test]
    fn floor_div_and_index_equal_their_definitions() {
        let mut vals = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_608.0,
            16_777_217.0,
            2_147_483_520.0,
            2_147_483_648.0,
            -2_147_483_648.0,
            3e9,
            -3e9,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let mut state = 0x2545_f491_u32;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            vals.push(f32::from_bits(state));
            vals.push((state >> 8) as f32 / (1 << 24) as f32 * 2048.0 - 1024.0);
        }
        let sizes = [
            1u32,
            2,
            3,
            7,
            64,
            255,
            256,
            512,
            1000,
            4096,
            1 << 20,
            1 << 31,
        ];
        for &x in &vals {
            if x.is_nan() {
                continue;
            }
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "floor {x:e}");
            for &n in &sizes {
                assert_eq!(div(x, n).to_bits(), (x / n as f32).to_bits(), "{x:e} / {n}");
                let cap = n as usize - 1;
                assert_eq!(
                    index(x).min(cap),
                    (x as usize).min(cap),
                    "index {x:e} cap {cap}"
                );
            }
        }
        assert!(floor(f32::NAN).is_nan());
        assert_eq!(index(f32::NAN), 0);
    }

    #[test]
    fn wrap_modes_match_integer_reference() {
        // The float fold equals the integer definition of each wrap mode.
        let reference = |i: i64, n: i64, mode: WrapMode| -> usize {
            (match mode {
                WrapMode::Repeat => i.rem_euclid(n),
                WrapMode::ClampToEdge => i.clamp(0, n - 1),
                WrapMode::MirroredRepeat => {
                    let p = i.rem_euclid(2 * n);
                    if p < n { p } else { 2 * n - 1 - p }
                }
            }) as usize
        };
        for mode in [
            WrapMode::Repeat,
            WrapMode::MirroredRepeat,
            WrapMode::ClampToEdge,
        ] {
            for n in [1u32, 2, 3, 7] {
                for k in -40..40 {
                    let c = k as f32 * 0.37;
                    let (i0, i1, f) = axis(c, n, mode);
                    let fl = c.floor() as i64;
                    assert_eq!(i0, reference(fl, n as i64, mode), "{mode:?} n {n} c {c}");
                    assert_eq!(
                        i1,
                        reference(fl + 1, n as i64, mode),
                        "{mode:?} n {n} c {c}"
                    );
                    assert!((f - (c - c.floor())).abs() < 1e-5);
                }
            }
        }
    }

    /// The lookup before texels were kept compact: a copy of the old `sample` over floats
    /// decoded at load, the reference the compact storage must equal bit for bit.
    fn reference_sample(t: &Texture, texels: &[Vec4], uv: Vec2) -> Vec4 {
        let texel = |x: usize, y: usize| texels[y * t.width as usize + x];
        if !uv.is_finite() || uv.abs().max_element() > 1e6 {
            return texels[0];
        }
        match t.filter {
            Filter::Nearest => {
                let (x, _, _) = axis(uv.x * t.width as f32, t.width, t.wrap_s);
                let (y, _, _) = axis(uv.y * t.height as f32, t.height, t.wrap_t);
                texel(x, y)
            }
            Filter::Bilinear => {
                let (x0, x1, fx) = axis(uv.x * t.width as f32 - 0.5, t.width, t.wrap_s);
                let (y0, y1, fy) = axis(uv.y * t.height as f32 - 0.5, t.height, t.wrap_t);
                let a = texel(x0, y0).lerp(texel(x1, y0), fx);
                let b = texel(x0, y1).lerp(texel(x1, y1), fx);
                a.lerp(b, fy)
            }
        }
    }

    /// A `w` x `h` texture of `texels` under every filter and pair of wrap modes.
    fn every_filter_and_wrap(w: u32, h: u32, texels: &Texels) -> Vec<Texture> {
        let modes = [
            WrapMode::Repeat,
            WrapMode::MirroredRepeat,
            WrapMode::ClampToEdge,
        ];
        let mut all = Vec::new();
        for filter in [Filter::Bilinear, Filter::Nearest] {
            for wrap_s in modes {
                for wrap_t in modes {
                    all.push(Texture {
                        name: "t".into(),
                        width: w,
                        height: h,
                        texels: texels.clone(),
                        wrap_s,
                        wrap_t,
                        filter,
                    });
                }
            }
        }
        all
    }

    /// A palette texture filters to the bits of its 8-bit texels, for every filter and wrap.
    #[test]
    fn palette_lookup_equals_rgba8_lookup_bit_for_bit() {
        let mut state = 0x51_7cc1_b727_220au64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let (w, h) = (67u32, 71u32);
        let colours: Vec<[u8; 4]> = (0..37)
            .map(|_| next().to_le_bytes()[..4].try_into().unwrap())
            .collect();
        let data: Vec<[u8; 4]> = (0..w * h)
            .map(|_| colours[next() as usize % colours.len()])
            .collect();
        let texels = Texels::Rgba8 {
            data,
            colour: Table8::SrgbDiv,
            alpha: Table8::Div,
        };
        let mut checked = 0;
        for t in every_filter_and_wrap(w, h, &texels) {
            let mut p = t.clone();
            p.texels.compact();
            assert!(matches!(p.texels, Texels::Pal8 { .. }));
            for k in 0..2000 {
                let r = |x: u64| (x >> 40) as f32 / (1u64 << 24) as f32 * 5.0 - 2.0;
                let uv = if k == 0 {
                    Vec2::new(f32::NAN, 0.5)
                } else {
                    Vec2::new(r(next()), r(next()))
                };
                let (a, b) = (p.sample(uv), t.sample(uv));
                assert_eq!(
                    a.to_array().map(f32::to_bits),
                    b.to_array().map(f32::to_bits),
                    "{:?} {:?}/{:?} uv {uv}",
                    t.filter,
                    t.wrap_s,
                    t.wrap_t
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 36_000);
    }

    #[test]
    fn compact_lookup_equals_float_lookup_bit_for_bit() {
        use crate::math::color::srgb_to_linear;
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut checked = 0usize;
        for (w, h) in [(1u32, 1u32), (2, 1), (3, 5), (7, 4), (64, 32)] {
            let data: Vec<[u8; 4]> = (0..w * h)
                .map(|_| next().to_le_bytes()[..4].try_into().unwrap())
                .collect();
            for (colour, alpha) in [
                (Table8::SrgbDiv, Table8::Div),
                (Table8::Div, Table8::Div),
                (Table8::SrgbMulRecip, Table8::MulRecip),
                (Table8::MulRecip, Table8::MulRecip),
            ] {
                // What the loader stored before: to_rgba32f's floats, sRGB-decoded for colour.
                let unorm = |t: Table8, v: u8| match t {
                    Table8::Div | Table8::SrgbDiv => v as f32 / 255.0,
                    Table8::MulRecip | Table8::SrgbMulRecip => v as f32 * (1.0f32 / 255.0),
                };
                let c = |v: u8| match colour {
                    Table8::SrgbDiv | Table8::SrgbMulRecip => srgb_to_linear(unorm(colour, v)),
                    _ => unorm(colour, v),
                };
                let floats: Vec<Vec4> = data
                    .iter()
                    .map(|p| Vec4::new(c(p[0]), c(p[1]), c(p[2]), unorm(alpha, p[3])))
                    .collect();
                let texels = Texels::Rgba8 {
                    data: data.clone(),
                    colour,
                    alpha,
                };
                for t in every_filter_and_wrap(w, h, &texels) {
                    let (filter, wrap_s, wrap_t) = (t.filter, t.wrap_s, t.wrap_t);
                    let mut uvs: Vec<Vec2> = (0..400)
                        .map(|_| {
                            let r = |x: u64| (x >> 40) as f32 / (1u64 << 24) as f32;
                            Vec2::new(r(next()) * 6.0 - 3.0, r(next()) * 6.0 - 3.0)
                        })
                        .collect();
                    // Texel centres and edges, far and non-finite coordinates.
                    for k in -2..=2 * w.max(h) as i32 + 2 {
                        let u = k as f32 * 0.5 / w as f32;
                        uvs.push(Vec2::new(u, k as f32 * 0.5 / h as f32));
                        uvs.push(Vec2::new(u, 1.0 - u));
                    }
                    uvs.extend([
                        Vec2::new(1e7, 0.5),
                        Vec2::new(f32::NAN, 0.5),
                        Vec2::new(0.5, f32::INFINITY),
                        Vec2::new(-1e5, 3e5),
                        Vec2::new(-0.0, 1.0),
                    ]);
                    // The float storage goes through the same filter.
                    let tf = Texture {
                        texels: Texels::F32(floats.clone()),
                        ..t.clone()
                    };
                    for uv in uvs {
                        let want = reference_sample(&t, &floats, uv);
                        for got in [t.sample(uv), tf.sample(uv)] {
                            for k in 0..4 {
                                assert_eq!(
                                    got[k].to_bits(),
                                    want[k].to_bits(),
                                    "{w}x{h} {colour:?}/{alpha:?} {filter:?} {wrap_s:?}/{wrap_t:?} uv {uv} channel {k}"
                                );
                            }
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 50_000, "{checked}");
    }
}
