//! `KHR_lights_punctual` into [`Light`]s, converting photometric units to radiometric ones at
//! 683 lm/W: point and spot intensity in candela -> W/sr (I / 683 x colour), directional
//! illuminance in lux -> W/m^2 (E / 683 x colour). Spot cones keep glTF's semantics (full
//! intensity inside the inner half-angle, smooth falloff to zero at the outer one). `range` is
//! ignored (a physically based renderer does not cut light off at a distance).

use super::Ctx;
use crate::scene::Light;
use glam::{Mat4, Vec3};

/// Luminous efficacy used for every photometric-to-radiometric conversion (lm/W).
pub const LUMENS_PER_WATT: f32 = 683.0;

pub fn add(ctx: &mut Ctx, light: &gltf::khr_lights_punctual::Light, world: &Mat4) {
    use gltf::khr_lights_punctual::Kind;
    let colour = Vec3::from_array(light.color()).max(Vec3::ZERO);
    let radiometric = colour * light.intensity().max(0.0) / LUMENS_PER_WATT;
    if !radiometric.is_finite() {
        ctx.warn(format!(
            "light {}: non-finite intensity; skipped",
            light.index()
        ));
        return;
    }
    let position = world.transform_point3(Vec3::ZERO);
    let Some(direction) = world.transform_vector3(-Vec3::Z).try_normalize() else {
        ctx.warn(format!(
            "light {}: degenerate node transform; skipped",
            light.index()
        ));
        return;
    };
    let l = match light.kind() {
        Kind::Point => Light::Point {
            position,
            intensity: radiometric,
        },
        Kind::Directional => Light::Directional {
            direction,
            irradiance: radiometric,
        },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = if outer_cone_angle.is_finite() {
                outer_cone_angle.clamp(1e-4, std::f32::consts::FRAC_PI_2)
            } else {
                std::f32::consts::FRAC_PI_4
            };
            let inner = if inner_cone_angle.is_finite() {
                inner_cone_angle.clamp(0.0, outer)
            } else {
                0.0
            };
            Light::Spot {
                position,
                direction,
                intensity: radiometric,
                inner_cone: inner,
                outer_cone: outer,
            }
        }
    };
    ctx.scene.lights.push(l);
}
