//! Pictures of a comparison, as 8-bit sRGB buffers and PNG bytes: the tonemapped images, the
//! error heat maps (ꟻLIP and 1 − SSIM in magma on [0, 1], as ꟻLIP's own tool shows them;
//! relMSE in viridis on a log scale), the signed difference, the mask partition, colour bars.

use crate::metrics::masks::{Classes, Mask};
use colorous::Gradient;

/// An 8-bit RGB picture.
pub struct Picture {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Picture {
    /// Left and right swapped.
    pub fn mirrored(&self) -> Picture {
        let (w, h) = (self.width, self.height);
        let rgb = (0..w * h)
            .flat_map(|i| {
                let j = (i / w) * w + (w - 1 - i % w);
                [self.rgb[3 * j], self.rgb[3 * j + 1], self.rgb[3 * j + 2]]
            })
            .collect();
        Picture {
            width: w,
            height: h,
            rgb,
        }
    }
}

/// The log10 range of the relMSE heat map.
pub const RELMSE_LOG_RANGE: (f32, f32) = (-5.0, 0.0);
/// Relative luminance difference at which the difference picture saturates.
pub const SIGNED_SCALE: f32 = 0.25;

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn from_fn(width: usize, height: usize, f: impl Fn(usize) -> [u8; 3]) -> Picture {
    let rgb = (0..width * height).flat_map(f).collect();
    Picture { width, height, rgb }
}

fn eval(g: Gradient, t: f32) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let c = g.eval_continuous(t as f64);
    [c.r, c.g, c.b]
}

/// Display values in [0, 1] (already tonemapped).
pub fn display(px: &[[f32; 3]], width: usize, height: usize) -> Picture {
    from_fn(width, height, |i| px[i].map(to_u8))
}

/// A map with values in [0, 1] in magma.
pub fn magma(map: &[f32], width: usize, height: usize) -> Picture {
    from_fn(width, height, |i| eval(colorous::MAGMA, map[i]))
}

/// 1 − SSIM in magma.
pub fn ssim_error(map: &[f64], width: usize, height: usize) -> Picture {
    from_fn(width, height, |i| {
        eval(colorous::MAGMA, (1.0 - map[i]) as f32)
    })
}

/// Per-pixel relMSE in viridis, log10 from `RELMSE_LOG_RANGE.0` to `.1`.
pub fn relmse(map: &[f32], width: usize, height: usize) -> Picture {
    let (lo, hi) = RELMSE_LOG_RANGE;
    from_fn(width, height, |i| {
        let l = map[i].max(1e-12).log10();
        eval(colorous::VIRIDIS, (l - lo) / (hi - lo))
    })
}

fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The relative luminance difference `(Y_image - Y_ref) / (Y_ref + 0.01)`: red where the
/// image is brighter, blue where darker, white where equal, saturating at ±`SIGNED_SCALE`.
pub fn signed(image: &[[f32; 3]], reference: &[[f32; 3]], width: usize, height: usize) -> Picture {
    from_fn(width, height, |i| {
        let (yi, yr) = (luminance(image[i]), luminance(reference[i]));
        let s = ((yi - yr) / (yr.abs() + 0.01) / SIGNED_SCALE).clamp(-1.0, 1.0);
        eval(colorous::RED_BLUE, 0.5 - 0.5 * s)
    })
}

/// The mask of each pixel in its colour.
pub fn masks(classes: &Classes, width: usize, height: usize) -> Option<Picture> {
    let c = classes.0.as_ref()?;
    Some(from_fn(width, height, |i| c[i].colour()))
}

/// A horizontal colour bar of `g` (left = 0).
pub fn colorbar(g: Gradient, width: usize, height: usize) -> Picture {
    from_fn(width, height, |i| {
        eval(g, (i % width) as f32 / (width - 1) as f32)
    })
}

/// A box-filtered copy at most `max_width` pixels wide (unchanged when already narrower).
pub fn thumbnail(p: &Picture, max_width: usize) -> Picture {
    if p.width <= max_width {
        return Picture {
            width: p.width,
            height: p.height,
            rgb: p.rgb.clone(),
        };
    }
    let f = p.width.div_ceil(max_width);
    let (w, h) = (p.width / f, (p.height / f).max(1));
    from_fn(w, h, |i| {
        let (x, y) = (i % w, i / w);
        let mut s = [0u32; 3];
        let mut n = 0;
        for yy in y * f..((y + 1) * f).min(p.height) {
            for xx in x * f..(x + 1) * f {
                for c in 0..3 {
                    s[c] += p.rgb[(yy * p.width + xx) * 3 + c] as u32;
                }
                n += 1;
            }
        }
        s.map(|v| ((v + n / 2) / n.max(1)) as u8)
    })
}

/// PNG-encode a picture.
pub fn png(p: &Picture) -> Vec<u8> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(
            &p.rgb,
            p.width as u32,
            p.height as u32,
            image::ExtendedColorType::Rgb8,
        )
        .expect("PNG encoding into memory cannot fail");
    out
}

/// The legend of the mask picture: (mask, CSS colour).
pub fn mask_legend() -> Vec<(Mask, String)> {
    Mask::EVERY[1..]
        .iter()
        .map(|&m| {
            let c = m.colour();
            (m, format!("rgb({},{},{})", c[0], c[1], c[2]))
        })
        .collect()
}
