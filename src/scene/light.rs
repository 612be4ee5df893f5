//! Lights that are not surfaces. Emissive triangles are surfaces (their material's
//! emission) and are gathered by the integrator, not listed here.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Isotropic point light; `intensity` is radiant intensity in W/sr per colour channel.
    Point { position: Vec3, intensity: Vec3 },
    /// Spot light (glTF semantics): full intensity inside `inner_cone`, smooth falloff to zero
    /// at `outer_cone` (half-angles in radians) around the unit `direction` it points along.
    Spot {
        position: Vec3,
        direction: Vec3,
        intensity: Vec3,
        inner_cone: f32,
        outer_cone: f32,
    },
    /// Infinitely distant light; `direction` is the unit direction light travels;
    /// `irradiance` in W/m^2 on a surface facing it.
    Directional { direction: Vec3, irradiance: Vec3 },
    /// The sun as a disk of angular radius `half_angle` (radians) of uniform `radiance`;
    /// `direction` is the unit vector from the scene toward the sun.
    Sun {
        direction: Vec3,
        half_angle: f32,
        radiance: Vec3,
    },
}
