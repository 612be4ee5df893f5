//! The ePBR BSDF (OWNED BY THE BSDF WORK: this file is a stub that fixes the public API).
//!
//! Conventions: local shading frame with n = +z, `wo` points toward the viewer and has
//! wo.z > 0 (the caller flips the frame), `f` excludes the cosine.

use glam::{Vec2, Vec3};

/// Evaluated ePBR parameters at one shading point (after textures).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfParams {
    pub albedo: Vec3,
    pub roughness: f32,
    pub metallic: f32,
    pub transparency: f32,
    pub ior: f32,
    pub specular: f32,
}

impl BsdfParams {
    /// Clamp to the valid ranges and apply the rule t > 0 => m = 0.
    pub fn new(albedo: Vec3, roughness: f32, metallic: f32, transparency: f32, ior: f32, specular: f32) -> Self {
        let c = |x: f32| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
        let t = c(transparency);
        let m = if t > 0.0 { 0.0 } else { c(metallic) };
        BsdfParams {
            albedo: Vec3::new(c(albedo.x), c(albedo.y), c(albedo.z)),
            roughness: c(roughness),
            metallic: m,
            transparency: t,
            ior: if ior.is_finite() && ior >= 1.0 { ior } else { 1.5 },
            specular: c(specular),
        }
    }
}

/// Lobe kernels: the parts of f that do not depend on albedo, metallic or k_s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kernels {
    pub diffuse: f32,
    pub s1: f32,
    pub s2: f32,
    pub q: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lobe {
    Diffuse,
    Specular,
    Transmission,
}

#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub pdf: f32,
    pub delta: bool,
    pub lobe: Lobe,
    pub kernel_weights: Kernels,
    pub weight: Vec3,
}

#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    pub params: BsdfParams,
}

impl Bsdf {
    pub fn new(params: &BsdfParams) -> Self {
        Bsdf { params: *params }
    }
    pub fn with_lobe_floor(self, _floor: f32) -> Self {
        todo!()
    }
    pub fn f0(&self) -> Vec3 {
        todo!()
    }
    pub fn eval_kernels(&self, _wo: Vec3, _wi: Vec3) -> Kernels {
        todo!()
    }
    pub fn combine(&self, _k: &Kernels) -> Vec3 {
        todo!()
    }
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.combine(&self.eval_kernels(wo, wi))
    }
    pub fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f32 {
        todo!()
    }
    pub fn sample(&self, _wo: Vec3, _u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        todo!()
    }
    pub fn is_smooth(&self) -> bool {
        todo!()
    }
    pub fn smooth_transmittance(&self, _cos: f32) -> Option<Vec3> {
        todo!()
    }
    pub fn transmission_probability(&self, _wo: Vec3) -> f32 {
        todo!()
    }
}
