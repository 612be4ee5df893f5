//! The lighting and material variation of a view: drawn from the view's random streams
//! (`random.rs`) within the job's ranges, recorded in its meta.json, and applied to the
//! scene from its loaded state (never cumulatively), so a view is a pure function of
//! (job, view index). Geometry is never changed: the acceleration structure is kept.

use super::job::{Lighting, Materials, Range};
use super::random::{Stream, ViewRng};
use crate::math::luminance;
use crate::scene::{Environment, Light, Material, Scene};
use glam::{Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// What a view changed, in the order the scene lists lights and materials.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Variation {
    /// Degrees added to the environment's rotation about +Y (the sun and directional
    /// lights turn with it).
    pub env_rotation_deg: f32,
    pub env_intensity: f32,
    /// The sun's new elevation, when the job varies it.
    pub sun_elevation_deg: Option<f32>,
    /// Per light of the scene (punctual lights and the sun).
    pub lights: Vec<LightChange>,
    /// Per emissive material.
    pub emitters: Vec<LightChange>,
    /// Per varied material.
    pub materials: Vec<MaterialChange>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LightChange {
    /// Index in the scene's lights or materials.
    pub index: usize,
    pub name: String,
    pub power: f32,
    /// Linear RGB of luminance 1 replacing the light's colour (None: its own).
    pub colour: Option<[f32; 3]>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwapKind {
    Glass,
    Mirror,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialChange {
    pub index: usize,
    pub name: String,
    pub albedo_scale: [f32; 3],
    pub roughness_offset: f32,
    pub metallic_offset: f32,
    /// Turned into glass or a mirror (of this roughness), replacing the above.
    pub swap: Option<(SwapKind, f32)>,
}

/// The parts of a scene a variation changes, as loaded.
#[derive(Clone, Debug)]
pub struct BaseState {
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub environment: Option<Environment>,
}

impl BaseState {
    pub fn of(scene: &Scene) -> Self {
        BaseState {
            materials: scene.materials.clone(),
            lights: scene.lights.clone(),
            environment: scene.environment.clone(),
        }
    }
}

fn draw(r: &mut ViewRng, range: Option<Range>, default: f32) -> f32 {
    let u = r.next();
    range.map(|x| x.lerp(u)).unwrap_or(default)
}

/// `*` matches any run of characters, `?` one character.
pub fn glob(pattern: &str, name: &str) -> bool {
    fn go(p: &[char], n: &[char]) -> bool {
        match p.first() {
            None => n.is_empty(),
            Some('*') => (0..=n.len()).any(|k| go(&p[1..], &n[k..])),
            Some('?') => !n.is_empty() && go(&p[1..], &n[1..]),
            Some(c) => n.first() == Some(c) && go(&p[1..], &n[1..]),
        }
    }
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    go(&p, &n)
}

fn light_name(l: &Light) -> &'static str {
    match l {
        Light::Point { .. } => "point",
        Light::Spot { .. } => "spot",
        Light::Directional { .. } => "directional",
        Light::Sun { .. } => "sun",
    }
}

/// Draw the variation of view `view`.
pub fn sample(
    base: &BaseState,
    lighting: &Lighting,
    materials: &Materials,
    seed: u32,
    view: u32,
) -> Variation {
    let mut r = ViewRng::new(seed, view, Stream::Lighting);
    let env_rotation_deg = draw(&mut r, lighting.env_rotation_deg, 0.0);
    let env_intensity = draw(&mut r, lighting.env_intensity, 1.0);
    let elev = r.next();
    let sun_elevation_deg = lighting.sun_elevation_deg.map(|x| x.lerp(elev));
    let change = |index: usize, name: String, r: &mut ViewRng| {
        let power = draw(r, lighting.light_power, 1.0);
        let u = r.next();
        let colour = lighting
            .light_temperature_k
            .map(|t| blackbody_rgb(t.lerp(u)).to_array());
        LightChange {
            index,
            name,
            power,
            colour,
        }
    };
    let vary_lights = lighting.light_power.is_some() || lighting.light_temperature_k.is_some();
    let mut lights = Vec::new();
    let mut emitters = Vec::new();
    if vary_lights {
        for (i, l) in base.lights.iter().enumerate() {
            lights.push(change(i, light_name(l).to_string(), &mut r));
        }
        for (i, m) in base.materials.iter().enumerate() {
            if m.is_emissive() {
                emitters.push(change(i, m.name.clone(), &mut r));
            }
        }
    }
    let mut r = ViewRng::new(seed, view, Stream::Materials);
    let mut changes = Vec::new();
    let any = materials.albedo_scale.is_some()
        || materials.roughness_offset.is_some()
        || materials.metallic_offset.is_some()
        || materials.glass.is_some()
        || materials.mirror.is_some();
    for (i, m) in base.materials.iter().enumerate() {
        if !any || m.is_emissive() || materials.exclude.iter().any(|p| glob(p, &m.name)) {
            continue;
        }
        let albedo_scale = [0, 1, 2].map(|_| draw(&mut r, materials.albedo_scale, 1.0));
        let roughness_offset = draw(&mut r, materials.roughness_offset, 0.0);
        let metallic_offset = draw(&mut r, materials.metallic_offset, 0.0);
        let mut swap = None;
        for (kind, s) in [
            (SwapKind::Glass, &materials.glass),
            (SwapKind::Mirror, &materials.mirror),
        ] {
            let (u, ur) = (r.next(), r.next());
            if let Some(s) = s {
                let candidate = s.materials.iter().any(|p| glob(p, &m.name));
                if swap.is_none() && candidate && u < s.probability {
                    swap = Some((kind, s.roughness.lerp(ur)));
                }
            }
        }
        changes.push(MaterialChange {
            index: i,
            name: m.name.clone(),
            albedo_scale,
            roughness_offset,
            metallic_offset,
            swap,
        });
    }
    Variation {
        env_rotation_deg,
        env_intensity,
        sun_elevation_deg,
        lights,
        emitters,
        materials: changes,
    }
}

/// Rotate `d` about +Y by `deg` degrees (counter-clockwise seen from above, as the
/// environment's `rotation_y`).
fn rotate_y(d: Vec3, deg: f32) -> Vec3 {
    let (s, c) = deg.to_radians().sin_cos();
    Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)
}

fn recolour(c: Vec3, change: &LightChange) -> Vec3 {
    let c = match change.colour {
        Some(rgb) => Vec3::from_array(rgb) * luminance(c),
        None => c,
    };
    c * change.power
}

/// Set the scene's materials, lights and environment to the base state changed by `v`.
pub fn apply(base: &BaseState, v: &Variation, scene: &mut Scene) {
    scene.materials = base.materials.clone();
    scene.lights = base.lights.clone();
    scene.environment = base.environment.clone();
    if let Some(env) = scene.environment.as_mut() {
        env.rotation_y += v.env_rotation_deg.to_radians();
        env.scale *= v.env_intensity;
    }
    for (i, l) in scene.lights.iter_mut().enumerate() {
        let ch = v.lights.iter().find(|c| c.index == i);
        match l {
            Light::Point { intensity, .. } | Light::Spot { intensity, .. } => {
                if let Some(ch) = ch {
                    *intensity = recolour(*intensity, ch);
                }
            }
            Light::Directional {
                direction,
                irradiance,
            } => {
                *direction = rotate_y(*direction, v.env_rotation_deg);
                if let Some(ch) = ch {
                    *irradiance = recolour(*irradiance, ch);
                }
            }
            Light::Sun {
                direction,
                radiance,
                ..
            } => {
                let mut d = rotate_y(*direction, v.env_rotation_deg);
                if let Some(e) = v.sun_elevation_deg {
                    let flat = Vec3::new(d.x, 0.0, d.z).normalize_or(Vec3::X);
                    let (s, c) = e.to_radians().sin_cos();
                    d = flat * c + Vec3::Y * s;
                }
                *direction = d.normalize();
                if let Some(ch) = ch {
                    *radiance = recolour(*radiance, ch);
                }
            }
        }
    }
    for ch in &v.emitters {
        let m = &mut scene.materials[ch.index];
        m.emission = recolour(m.emission, ch);
    }
    for ch in &v.materials {
        let m = &mut scene.materials[ch.index];
        match ch.swap {
            Some((kind, roughness)) => {
                m.base_color_tex = None;
                m.metallic_roughness_tex = None;
                m.transmission_tex = None;
                m.specular_tex = None;
                m.roughness = roughness;
                m.specular = 1.0;
                match kind {
                    SwapKind::Glass => {
                        m.base_color = Vec4::new(1.0, 1.0, 1.0, m.base_color.w);
                        m.transmission = 1.0;
                        m.metallic = 0.0;
                        m.ior = 1.5;
                    }
                    SwapKind::Mirror => {
                        m.base_color = Vec4::new(0.95, 0.95, 0.95, m.base_color.w);
                        m.transmission = 0.0;
                        m.metallic = 1.0;
                    }
                }
            }
            None => {
                let s = Vec3::from_array(ch.albedo_scale);
                let rgb = (m.base_color.truncate() * s).clamp(Vec3::ZERO, Vec3::ONE);
                m.base_color = rgb.extend(m.base_color.w);
                m.roughness = (m.roughness + ch.roughness_offset).clamp(0.0, 1.0);
                m.metallic = (m.metallic + ch.metallic_offset).clamp(0.0, 1.0);
            }
        }
    }
}

/// Linear Rec.709 RGB of luminance 1 of a blackbody at `kelvin` (1667..25000 K): the
/// Planckian locus in CIE xy by the cubic fits of Kim et al. (2002), then XYZ to linear
/// sRGB; negative components are clipped.
pub fn blackbody_rgb(kelvin: f32) -> Vec3 {
    let t = kelvin.clamp(1667.0, 25000.0) as f64;
    let (t2, t3) = (t * t, t * t * t);
    let x = if t <= 4000.0 {
        -0.2661239e9 / t3 - 0.2343589e6 / t2 + 0.8776956e3 / t + 0.179910
    } else {
        -3.0258469e9 / t3 + 2.1070379e6 / t2 + 0.2226347e3 / t + 0.240390
    };
    let (x2, x3) = (x * x, x * x * x);
    let y = if t <= 2222.0 {
        -1.1063814 * x3 - 1.34811020 * x2 + 2.18555832 * x - 0.20219683
    } else if t <= 4000.0 {
        -0.9549476 * x3 - 1.37418593 * x2 + 2.09137015 * x - 0.16748867
    } else {
        3.0817580 * x3 - 5.87338670 * x2 + 3.75112997 * x - 0.37001483
    };
    let (xx, yy, zz) = (x / y, 1.0, (1.0 - x - y) / y);
    let rgb = Vec3::new(
        (3.2406 * xx - 1.5372 * yy - 0.4986 * zz) as f32,
        (-0.9689 * xx + 1.8758 * yy + 0.0415 * zz) as f32,
        (0.0557 * xx - 0.2040 * yy + 1.0570 * zz) as f32,
    )
    .max(Vec3::ZERO);
    rgb / luminance(rgb).max(1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob("*", "anything"));
        assert!(glob("wood*", "wood_floor"));
        assert!(glob("*glass*", "cabinet_glass_door"));
        assert!(glob("a?c", "abc") && !glob("a?c", "ac"));
        assert!(!glob("wood", "wood_floor"));
    }

    #[test]
    fn blackbody_is_warm_to_cold_with_unit_luminance() {
        let warm = blackbody_rgb(2700.0);
        let d65 = blackbody_rgb(6504.0);
        let cold = blackbody_rgb(12000.0);
        assert!(warm.x > warm.z && cold.z > cold.x);
        // Near D65 the blackbody is close to white (the locus passes near the white point).
        assert!((d65.x - d65.z).abs() < 0.15, "{d65}");
        for c in [warm, d65, cold] {
            assert!((luminance(c) - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn rotation_is_counter_clockwise_from_above() {
        // +X turned by 90 degrees counter-clockwise seen from above (+Y) goes to -Z.
        let d = rotate_y(Vec3::X, 90.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-6, "{d}");
    }
}
