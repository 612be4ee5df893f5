//! The masks every metric is also reported over, from the reference's X. They partition the
//! pixels, tested in this order:
//! - background: `alpha = 0` (the camera ray missed everything);
//! - transparent: `T > 0`;
//! - specular: `M > 0.5` or `R < 0.3` (metals and glossy dielectrics);
//! - diffuse: the rest.
//!
//! `all` is the whole image.

use super::input::XChannels;

/// A set of pixels the metrics are reported over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mask {
    All,
    Background,
    Transparent,
    Specular,
    Diffuse,
}

impl Mask {
    /// Every mask, whole image first.
    pub const EVERY: [Mask; 5] = [
        Mask::All,
        Mask::Background,
        Mask::Transparent,
        Mask::Specular,
        Mask::Diffuse,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Mask::All => "all",
            Mask::Background => "background",
            Mask::Transparent => "transparent",
            Mask::Specular => "specular",
            Mask::Diffuse => "diffuse",
        }
    }

    /// The definition, for reports.
    pub fn rule(self) -> &'static str {
        match self {
            Mask::All => "every pixel",
            Mask::Background => "alpha = 0",
            Mask::Transparent => "T > 0",
            Mask::Specular => "(M > 0.5 or R < 0.3) and T = 0",
            Mask::Diffuse => "the rest",
        }
    }

    /// A colour for the mask picture (sRGB 8-bit).
    pub fn colour(self) -> [u8; 3] {
        match self {
            Mask::All => [255, 255, 255],
            Mask::Background => [40, 40, 40],
            Mask::Transparent => [70, 170, 230],
            Mask::Specular => [240, 200, 60],
            Mask::Diffuse => [200, 110, 90],
        }
    }
}

/// The class of one pixel.
pub fn classify(alpha: f32, t: f32, m: f32, r: f32) -> Mask {
    if alpha <= 0.0 {
        Mask::Background
    } else if t > 0.0 {
        Mask::Transparent
    } else if m > 0.5 || r < 0.3 {
        Mask::Specular
    } else {
        Mask::Diffuse
    }
}

/// Per-pixel classes of an image; `None` when there is no X (only `all` is then reported).
#[derive(Clone, Debug, Default)]
pub struct Classes(pub Option<Vec<Mask>>);

impl Classes {
    pub fn from_x(x: &XChannels) -> Self {
        Classes(Some(
            (0..x.alpha.len())
                .map(|i| classify(x.alpha[i], x.t[i], x.m[i], x.r[i]))
                .collect(),
        ))
    }

    /// Whether pixel `i` belongs to `mask`.
    #[inline]
    pub fn contains(&self, mask: Mask, i: usize) -> bool {
        mask == Mask::All || self.0.as_ref().is_some_and(|c| c[i] == mask)
    }

    /// The masks that can be reported: all five with X, else `all` alone.
    pub fn masks(&self) -> &'static [Mask] {
        if self.0.is_some() {
            &Mask::EVERY
        } else {
            &Mask::EVERY[..1]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_order() {
        assert_eq!(classify(0.0, 1.0, 1.0, 0.0), Mask::Background);
        assert_eq!(classify(0.5, 0.2, 1.0, 0.0), Mask::Transparent);
        assert_eq!(classify(1.0, 0.0, 0.6, 0.9), Mask::Specular);
        assert_eq!(classify(1.0, 0.0, 0.0, 0.29), Mask::Specular);
        assert_eq!(classify(1.0, 0.0, 0.5, 0.3), Mask::Diffuse);
    }
}
