//! Math shared by every other module: vector aliases, the local shading frame, colour
//! conversions, sample warps, the deterministic sampler and SIMD lanes with run-time dispatch.
//!
//! This module depends on nothing else in the crate (only `glam`). Everything above it
//! (BSDFs, scenes, integrators, the compositor) may use it.

pub mod color;
pub mod distribution;
pub mod frame;
pub mod prefetch;
pub mod sampler;
pub mod simd;
pub mod warp;

pub use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};

pub use frame::Frame;

/// The largest `f32` below one: where a uniform number is reused (rescaled after a
/// discrete choice), it is clamped to this to stay in [0, 1).
pub const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

/// Luminance of a linear Rec.709 colour.
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Linear interpolation `a + (b - a) t`, componentwise for vectors.
#[inline]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}
