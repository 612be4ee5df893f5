//! The daylight sky: Preetham, Shirley and Smits 1999 ("A Practical Analytic Model for
//! Daylight"), evaluated per texel of an equirectangular map, plus an analytic sun.
//!
//! Luminance and chromaticity come from the paper's Perez-function fits for turbidity T
//! (zenith luminance in kcd/m^2); xyY is converted to linear sRGB (Rec. 709) and from
//! photometric to radiometric units at 683 lm/W, so a texel holds W/(m^2 sr) per unit colour,
//! the project's convention. Below the horizon the map holds a uniform Lambertian ground
//! (albedo 0.2) lit by the sun and the sky above. Orientation: +Y up, the centre column looks
//! down -Z, u grows toward +X, row 0 is the zenith.

use exr::prelude::*;
use glam::Vec3;
use std::f32::consts::PI;
use std::path::Path;

pub struct Sky {
    pub width: usize,
    pub height: usize,
    pub texels: Vec<Vec3>,
    /// Unit vector toward the sun.
    pub sun_dir: Vec3,
    /// Radiance inside the 0.53 degree sun disk, W/(m^2 sr).
    pub sun_radiance: Vec3,
}

pub const SUN_DIAMETER_DEG: f32 = 0.53;

fn perez(c: [f32; 5], cos_theta: f32, gamma: f32) -> f32 {
    let [a, b, cc, d, e] = c;
    (1.0 + a * (b / cos_theta.max(0.01)).exp())
        * (1.0 + cc * (d * gamma).exp() + e * gamma.cos().powi(2))
}

fn xyz_to_srgb(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(
        3.2406 * x - 1.5372 * y - 0.4986 * z,
        -0.9689 * x + 1.8758 * y + 0.0415 * z,
        0.0557 * x - 0.2040 * y + 1.0570 * z,
    )
}

fn xyy_to_srgb(x: f32, y: f32, lum: f32) -> Vec3 {
    xyz_to_srgb(x * lum / y, lum, (1.0 - x - y) * lum / y).max(Vec3::ZERO)
}

/// Direction of texel centre (i, j) of a w x h equirectangular map.
pub fn texel_dir(i: usize, j: usize, w: usize, h: usize) -> Vec3 {
    let u = (i as f32 + 0.5) / w as f32;
    let v = (j as f32 + 0.5) / h as f32;
    let (phi, theta) = ((u - 0.5) * 2.0 * PI, v * PI);
    Vec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        -theta.sin() * phi.cos(),
    )
}

/// Sun transmittance through the atmosphere per channel (Rayleigh + Angstrom aerosol
/// extinction at 680, 550 and 440 nm with Kasten-Young air mass); a simple stand-in for the
/// paper's spectral sun, normalised so the green channel matches its luminous transmittance.
fn sun_transmittance(elev: f32, turbidity: f32) -> Vec3 {
    let z = 90.0 - elev.to_degrees();
    let m = 1.0 / (elev.sin() + 0.50572 * (96.07995 - z).max(0.1).powf(-1.6364));
    let beta = 0.04608 * turbidity - 0.04586; // Angstrom turbidity coefficient (Preetham app. A)
    let tau = |lam_um: f32| 0.008735 * lam_um.powf(-4.08) + beta * lam_um.powf(-1.3);
    Vec3::new(
        (-m * tau(0.68)).exp(),
        (-m * tau(0.55)).exp(),
        (-m * tau(0.44)).exp(),
    )
}

pub fn preetham(width: usize, height: usize, sun_dir: Vec3, turbidity: f32) -> Sky {
    let t = turbidity;
    let s = sun_dir.normalize();
    let theta_s = s.y.clamp(0.0, 1.0).acos();
    let cy = [
        0.1787 * t - 1.4630,
        -0.3554 * t + 0.4275,
        -0.0227 * t + 5.3251,
        0.1206 * t - 2.5771,
        -0.0670 * t + 0.3703,
    ];
    let cx = [
        -0.0193 * t - 0.2592,
        -0.0665 * t + 0.0008,
        -0.0004 * t + 0.2125,
        -0.0641 * t - 0.8989,
        -0.0033 * t + 0.0452,
    ];
    let cyy = [
        -0.0167 * t - 0.2608,
        -0.0950 * t + 0.0092,
        -0.0079 * t + 0.2102,
        -0.0441 * t - 1.6537,
        -0.0109 * t + 0.0529,
    ];
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta_s);
    let yz = ((4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192) * 1000.0; // cd/m^2
    let (t2, th, th2, th3) = (
        t * t,
        theta_s,
        theta_s * theta_s,
        theta_s * theta_s * theta_s,
    );
    let xz = t2 * (0.00166 * th3 - 0.00375 * th2 + 0.00209 * th)
        + t * (-0.02903 * th3 + 0.06377 * th2 - 0.03202 * th + 0.00394)
        + (0.11693 * th3 - 0.21196 * th2 + 0.06052 * th + 0.25886);
    let yzc = t2 * (0.00275 * th3 - 0.00610 * th2 + 0.00317 * th)
        + t * (-0.04214 * th3 + 0.08970 * th2 - 0.04153 * th + 0.00516)
        + (0.15346 * th3 - 0.26756 * th2 + 0.06670 * th + 0.26688);
    let (f0y, f0x, f0yy) = (
        perez(cy, 1.0, theta_s),
        perez(cx, 1.0, theta_s),
        perez(cyy, 1.0, theta_s),
    );
    let mut texels = vec![Vec3::ZERO; width * height];
    let mut e_sky = Vec3::ZERO; // horizontal irradiance from the sky dome
    for j in 0..height {
        for i in 0..width {
            let d = texel_dir(i, j, width, height);
            if d.y <= 0.0 {
                continue;
            }
            let gamma = d.dot(s).clamp(-1.0, 1.0).acos();
            let lum = yz * perez(cy, d.y, gamma) / f0y;
            let x = xz * perez(cx, d.y, gamma) / f0x;
            let y = yzc * perez(cyy, d.y, gamma) / f0yy;
            let l = xyy_to_srgb(x, y, lum) / 683.0;
            texels[j * width + i] = l;
            let theta = (j as f32 + 0.5) / height as f32 * PI;
            let dw = (2.0 * PI / width as f32) * (PI / height as f32) * theta.sin();
            e_sky += l * d.y * dw;
        }
    }
    // Sun: extraterrestrial illuminance 128 klx, attenuated; colour from the transmittance.
    let elev = PI / 2.0 - theta_s;
    let tr = sun_transmittance(elev, t);
    let e_normal = 128_000.0 / 683.0 * tr; // W/m^2 per unit colour, normal incidence
    let half = (SUN_DIAMETER_DEG * 0.5).to_radians();
    let omega = 2.0 * PI * (1.0 - half.cos());
    let sun_radiance = e_normal / omega;
    let ground = 0.2 * (e_sky + e_normal * s.y.max(0.0)) / PI;
    for j in 0..height {
        for i in 0..width {
            if texel_dir(i, j, width, height).y <= 0.0 {
                texels[j * width + i] = ground;
            }
        }
    }
    Sky {
        width,
        height,
        texels,
        sun_dir: s,
        sun_radiance,
    }
}

impl Sky {
    /// Write as a PIZ-compressed half-float RGB EXR.
    pub fn write_exr(&self, path: &Path) {
        let (w, h) = (self.width, self.height);
        let px = |p: Vec2<usize>| {
            let c = self.texels[p.1 * w + p.0];
            (f16::from_f32(c.x), f16::from_f32(c.y), f16::from_f32(c.z))
        };
        let enc = Encoding {
            compression: Compression::PIZ,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        };
        let layer = Layer::new(
            (w, h),
            LayerAttributes::named("sky"),
            enc,
            SpecificChannels::rgb(px),
        );
        Image::from_layer(layer)
            .write()
            .non_parallel()
            .to_file(path)
            .unwrap();
    }
}
