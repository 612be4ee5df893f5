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

#[inline]
fn wrap(i: i64, n: u32, mode: WrapMode) -> u32 {
    let n = n as i64;
    let j = match mode {
        WrapMode::Repeat => i.rem_euclid(n),
        WrapMode::ClampToEdge => i.clamp(0, n - 1),
        WrapMode::MirroredRepeat => {
            let p = i.rem_euclid(2 * n);
            if p < n { p } else { 2 * n - 1 - p }
        }
    };
    j as u32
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
    fn texel(&self, x: i64, y: i64) -> Vec4 {
        let x = wrap(x, self.width, self.wrap_s);
        let y = wrap(y, self.height, self.wrap_t);
        self.texels[(y as usize) * self.width as usize + x as usize]
    }

    /// Filtered lookup at texture coordinates `uv` (texel centres at half-integers).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        if !uv.is_finite() {
            return self.texels[0];
        }
        let x = uv.x as f64 * self.width as f64 - 0.5;
        let y = uv.y as f64 * self.height as f64 - 0.5;
        match self.filter {
            Filter::Nearest => self.texel((x + 0.5).floor() as i64, (y + 0.5).floor() as i64),
            Filter::Bilinear => {
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let a = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
                let b = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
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
    }
}
