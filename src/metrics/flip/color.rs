//! The colour spaces of ꟻLIP (Andersson et al. 2020): linear sRGB (D65) to CIE XYZ, the
//! opponent space YCxCz in which the contrast sensitivity filters act, and CIELAB with the Hunt
//! adjustment, in which the HyAB colour distance is measured. All in f32 with the paper's
//! constants, in the order of operations of NVIDIA's reference implementation, so that our
//! error maps agree with `flip-evaluator` to float rounding.

#![allow(clippy::excessive_precision)] // the reference's nine-digit constants, kept verbatim

pub type Rgb = [f32; 3];

/// D65 reference white in XYZ and its reciprocal.
const WHITE: Rgb = [0.950428545, 1.000000000, 1.088900371];
const INV_WHITE: Rgb = [1.052156925, 1.000000000, 0.918357670];

/// Linear sRGB to XYZ (D65); the matrix written as exact fractions.
pub fn rgb_to_xyz(c: Rgb) -> Rgb {
    const M: [[f32; 3]; 3] = [
        [
            10135552.0 / 24577794.0,
            8788810.0 / 24577794.0,
            4435075.0 / 24577794.0,
        ],
        [
            2613072.0 / 12288897.0,
            8788810.0 / 12288897.0,
            887015.0 / 12288897.0,
        ],
        [
            1425312.0 / 73733382.0,
            8788810.0 / 73733382.0,
            70074185.0 / 73733382.0,
        ],
    ];
    M.map(|r| r[0] * c[0] + r[1] * c[1] + r[2] * c[2])
}

/// XYZ (D65) to linear sRGB.
pub fn xyz_to_rgb(c: Rgb) -> Rgb {
    const M: [[f32; 3]; 3] = [
        [3.241003275, -1.537398934, -0.498615861],
        [-0.969224334, 1.875930071, 0.041554224],
        [0.055639423, -0.204011202, 1.057148933],
    ];
    M.map(|r| r[0] * c[0] + r[1] * c[1] + r[2] * c[2])
}

fn times(a: Rgb, b: Rgb) -> Rgb {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

/// XYZ to YCxCz (the linearised CIELAB of the paper: Y = 116 y - 16, Cx, Cz).
pub fn xyz_to_ycxcz(c: Rgb) -> Rgb {
    let c = times(c, INV_WHITE);
    [
        116.0 * c[1] - 16.0,
        500.0 * (c[0] - c[1]),
        200.0 * (c[1] - c[2]),
    ]
}

/// YCxCz back to XYZ.
pub fn ycxcz_to_xyz(c: Rgb) -> Rgb {
    let y = (c[0] + 16.0) / 116.0;
    let cx = c[1] / 500.0;
    let cz = c[2] / 200.0;
    times([y + cx, y, y - cz], WHITE)
}

/// XYZ to CIELAB (D65 white).
pub fn xyz_to_lab(c: Rgb) -> Rgb {
    let delta = 6.0f32 / 29.0;
    let delta2 = delta * delta;
    let delta3 = delta * delta2;
    let factor = 1.0 / (3.0 * delta2);
    let term = 4.0f32 / 29.0;
    let f = |v: f32| {
        if v > delta3 {
            v.powf(1.0 / 3.0)
        } else {
            factor * v + term
        }
    };
    let c = times(c, INV_WHITE).map(f);
    [
        116.0 * c[1] - 16.0,
        500.0 * (c[0] - c[1]),
        200.0 * (c[1] - c[2]),
    ]
}

/// CIELAB with the Hunt effect applied to the chroma axes: (L, 0.01 L a, 0.01 L b).
pub fn hunt(lab: Rgb) -> Rgb {
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

/// The HyAB distance: city block on L, Euclidean on (a, b).
pub fn hyab(a: Rgb, b: Rgb) -> f32 {
    let (da, db) = (a[1] - b[1], a[2] - b[2]);
    (a[0] - b[0]).abs() + (da * da + db * db).sqrt()
}

/// Linear sRGB to Hunt-adjusted CIELAB.
pub fn rgb_to_lab_hunt(c: Rgb) -> Rgb {
    hunt(xyz_to_lab(rgb_to_xyz(c)))
}

/// Luminance of linear sRGB (Rec. 709 weights).
pub fn luminance(c: Rgb) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips() {
        let c = [0.2, 0.5, 0.9];
        let back = xyz_to_rgb(rgb_to_xyz(c));
        let y = ycxcz_to_xyz(xyz_to_ycxcz(rgb_to_xyz(c)));
        for k in 0..3 {
            assert!((back[k] - c[k]).abs() < 1e-5, "{back:?}");
            assert!((y[k] - rgb_to_xyz(c)[k]).abs() < 1e-5);
        }
        // White is L = 100, a = b = 0.
        let w = xyz_to_lab(rgb_to_xyz([1.0; 3]));
        assert!((w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-3 && w[2].abs() < 1e-3);
    }
}
