//! Textures: linear float RGBA texels with bilinear filtering and glTF wrap modes.
//! Colour textures are sRGB-decoded by the loader; data textures (roughness, normals) are
//! stored as read.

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
    pub texels: Vec<Vec4>,
    pub wrap_s: WrapMode,
    pub wrap_t: WrapMode,
    pub filter: Filter,
}

/// Texel indices of the two neighbours around `coord` (in texel units, centres at
/// integers) along an axis of `n` texels, and the fractional weight of the second; computed
/// in floating point, so there is no integer division per lookup.
#[inline]
fn axis(coord: f32, n: u32, mode: WrapMode) -> (usize, usize, f32) {
    let nf = n as f32;
    let last = n as usize - 1;
    match mode {
        WrapMode::Repeat => {
            let t = coord - nf * (coord / nf).floor();
            let i0 = (t as usize).min(last);
            let f = (t - i0 as f32).clamp(0.0, 1.0);
            (i0, if i0 == last { 0 } else { i0 + 1 }, f)
        }
        WrapMode::MirroredRepeat => {
            let p = 2.0 * nf;
            let t = coord - p * (coord / p).floor();
            let k0 = (t as usize).min(2 * n as usize - 1);
            let f = (t - k0 as f32).clamp(0.0, 1.0);
            let k1 = if k0 + 1 == 2 * n as usize { 0 } else { k0 + 1 };
            let m = |k: usize| if k <= last { k } else { 2 * n as usize - 1 - k };
            (m(k0), m(k1), f)
        }
        WrapMode::ClampToEdge => {
            let fl = coord.floor();
            let f = coord - fl;
            let i0 = fl.clamp(0.0, last as f32) as usize;
            let i1 = (fl + 1.0).clamp(0.0, last as f32) as usize;
            (i0, i1, f)
        }
    }
}

impl Texture {
    /// A 1x1 texture of one value (tests and defaults).
    pub fn constant(name: &str, v: Vec4) -> Self {
        Texture {
            name: name.to_string(),
            width: 1,
            height: 1,
            texels: vec![v],
            wrap_s: WrapMode::Repeat,
            wrap_t: WrapMode::Repeat,
            filter: Filter::Bilinear,
        }
    }

    #[inline]
    fn texel(&self, x: usize, y: usize) -> Vec4 {
        self.texels[y * self.width as usize + x]
    }

    /// Filtered lookup at texture coordinates `uv` (texel centres at half-integers).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        if !uv.is_finite() || uv.abs().max_element() > 1e6 {
            return self.texels[0];
        }
        match self.filter {
            Filter::Nearest => {
                let (x, _, _) = axis(uv.x * self.width as f32, self.width, self.wrap_s);
                let (y, _, _) = axis(uv.y * self.height as f32, self.height, self.wrap_t);
                self.texel(x, y)
            }
            Filter::Bilinear => {
                let (x0, x1, fx) = axis(uv.x * self.width as f32 - 0.5, self.width, self.wrap_s);
                let (y0, y1, fy) = axis(uv.y * self.height as f32 - 0.5, self.height, self.wrap_t);
                let a = self.texel(x0, y0).lerp(self.texel(x1, y0), fx);
                let b = self.texel(x0, y1).lerp(self.texel(x1, y1), fx);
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
        t.texels = vec![Vec4::ZERO, Vec4::ONE];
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
}
