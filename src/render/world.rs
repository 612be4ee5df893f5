//! The scene prepared for tracing: the acceleration structure over every triangle, the
//! per-primitive lookups the integrator needs, and the light set. Built once per render.
//!
//! The geometry part (`Geometry`: triangles, acceleration structure, bounds) depends on the
//! meshes only; the rest on materials and lights. A dataset renders many views of one scene
//! by changing its cameras, lights and materials between views: `into_geometry` takes the
//! geometry back out of a world, and `assemble` builds the next world around it, so the
//! acceleration structure is built once per scene.

use crate::accel::{Accel, Backend, Hit, Ray, Triangle};
use crate::bsdf::Bsdf;
use crate::math::sampler::{hash_combine, u32_to_unit};
use crate::render::lights::{LightSampler, LightSet, TriangleLight};
use crate::render::panes::Panes;
use crate::render::surface::SurfaceHit;
use crate::scene::material::SurfacePoint;
use crate::scene::{AlphaMode, Scene};
use glam::{Vec2, Vec3};

/// Where a primitive comes from.
#[derive(Clone, Copy, Debug)]
pub struct PrimRef {
    pub mesh: u32,
    pub tri: u32,
}

/// What finding a primitive's vertex attributes (normals, UVs, tangents) needs: its mesh
/// and its three vertex indices, in one 16-byte record per primitive. `SurfaceHit::new`
/// reads this one record where it used to load the `PrimRef`, then the mesh's index list:
/// on a large scene those were dependent cache misses (perf, large interior).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub struct PrimVertices {
    pub mesh: u32,
    pub idx: [u32; 3],
}

pub struct World<'s> {
    pub scene: &'s Scene,
    pub accel: Accel,
    pub prims: Vec<PrimRef>,
    /// Per primitive: its mesh and vertex indices (see [`PrimVertices`]).
    pub prim_vertices: Vec<PrimVertices>,
    pub triangles: Vec<Triangle>,
    /// Material of each primitive.
    pub prim_material: Vec<u32>,
    /// Per material: does it need the alpha test on every hit?
    alpha_test: Vec<bool>,
    /// Does any material need the alpha test?
    any_alpha: bool,
    /// Per material: can a shadow ray pass through it (transmission > 0)?
    pub may_transmit: Vec<bool>,
    /// The pane triangles on their own (shadow rays ask it what lies before an occluder);
    /// `None` when no shadow ray can pass through anything (shadow rays are then any-hit
    /// tests).
    pub panes: Option<Panes>,
    /// Per material without textures: its evaluated parameters and BSDF, made once.
    constant: Vec<Option<(SurfacePoint, Bsdf)>>,
    pub lights: LightSet,
    /// Bounding sphere of the geometry (for distant lights).
    pub center: Vec3,
    pub radius: f32,
}

/// The part of a world that depends on the meshes only.
pub struct Geometry {
    pub accel: Accel,
    pub prims: Vec<PrimRef>,
    pub triangles: Vec<Triangle>,
    pub center: Vec3,
    pub radius: f32,
}

impl Geometry {
    /// Triangles of every mesh, their acceleration structure and bounds.
    pub fn build(scene: &Scene, backend: Backend) -> Self {
        let mut prims = Vec::with_capacity(scene.triangle_count());
        let mut triangles = Vec::with_capacity(scene.triangle_count());
        for (mi, mesh) in scene.meshes.iter().enumerate() {
            for (ti, idx) in mesh.indices.iter().enumerate() {
                let [a, b, c] = idx.map(|i| mesh.positions[i as usize]);
                prims.push(PrimRef {
                    mesh: mi as u32,
                    tri: ti as u32,
                });
                triangles.push(Triangle::new(a, b, c));
            }
        }
        let accel = Accel::build(backend, &triangles);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for t in &triangles {
            for v in [t.v0, t.v1, t.v2] {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let (center, radius) = if triangles.is_empty() {
            (Vec3::ZERO, 1.0)
        } else {
            ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1e-3))
        };
        Geometry {
            accel,
            prims,
            triangles,
            center,
            radius,
        }
    }
}

impl<'s> World<'s> {
    /// The world with the default light selection ([`LightSampler::Tree`]).
    pub fn new(scene: &'s Scene, backend: Backend) -> Self {
        Self::with_light_sampler(scene, backend, LightSampler::default())
    }

    pub fn with_light_sampler(scene: &'s Scene, backend: Backend, lights: LightSampler) -> Self {
        Self::assemble_with(scene, Geometry::build(scene, backend), lights)
    }

    /// The world of `scene` around geometry built from a scene with the same meshes (its
    /// materials, lights, environment and cameras may differ), with the default light
    /// selection.
    pub fn assemble(scene: &'s Scene, g: Geometry) -> Self {
        Self::assemble_with(scene, g, LightSampler::default())
    }

    /// [`World::assemble`] with a chosen light selection.
    pub fn assemble_with(scene: &'s Scene, g: Geometry, light_sampler: LightSampler) -> Self {
        assert_eq!(
            g.triangles.len(),
            scene.triangle_count(),
            "World::assemble: the geometry was built from other meshes"
        );
        let Geometry {
            accel,
            prims,
            triangles,
            center,
            radius,
        } = g;
        let alpha_test: Vec<bool> = scene
            .materials
            .iter()
            .map(|m| m.alpha_mode != AlphaMode::Opaque)
            .collect();
        let may_transmit: Vec<bool> = scene
            .materials
            .iter()
            .map(|m| m.transmission > 0.0)
            .collect();
        let constant = scene
            .materials
            .iter()
            .map(|m| {
                m.is_untextured().then(|| {
                    let p = m.eval(&scene.textures, &[Vec2::ZERO; 2]);
                    (p, Bsdf::new(&p.params))
                })
            })
            .collect();
        let prim_material: Vec<u32> = prims
            .iter()
            .map(|p| scene.meshes[p.mesh as usize].material)
            .collect();
        let prim_vertices = prims
            .iter()
            .map(|p| PrimVertices {
                mesh: p.mesh,
                idx: scene.meshes[p.mesh as usize].indices[p.tri as usize],
            })
            .collect();
        let lights = LightSet::new(scene, &prims, &triangles, radius, light_sampler);
        let panes = Panes::build(accel.backend(), &triangles, &prim_material, &may_transmit);
        World {
            scene,
            accel,
            prims,
            prim_vertices,
            triangles,
            prim_material,
            any_alpha: alpha_test.iter().any(|&a| a),
            alpha_test,
            panes,
            may_transmit,
            constant,
            lights,
            center,
            radius,
        }
    }

    /// The geometry back out of the world, to assemble the next one around it.
    pub fn into_geometry(self) -> Geometry {
        Geometry {
            accel: self.accel,
            prims: self.prims,
            triangles: self.triangles,
            center: self.center,
            radius: self.radius,
        }
    }

    /// Texture coordinates (sets 0 and 1) of a primitive at barycentrics (b1, b2).
    #[inline]
    pub fn uvs(&self, prim: u32, b1: f32, b2: f32) -> [Vec2; 2] {
        let pv = self.prim_vertices[prim as usize];
        mesh_uvs(&self.scene.meshes[pv.mesh as usize], pv.idx, b1, b2)
    }

    /// The alpha test: does this candidate hit count? `MASK` compares with the cutoff;
    /// `BLEND` is stochastic coverage with a hash of the ray and the primitive, so it is
    /// deterministic. The traversal calls it for every candidate: the two checks that settle
    /// most candidates are inlined there, the texture lookup is not.
    #[inline(always)]
    pub fn accepts(&self, ray: &Ray, prim: u32, b1: f32, b2: f32) -> bool {
        if !self.any_alpha {
            return true;
        }
        let mat_id = self.prim_material[prim as usize] as usize;
        if !self.alpha_test[mat_id] {
            return true;
        }
        self.alpha_accepts(ray, mat_id, prim, b1, b2)
    }

    /// The alpha test of a candidate on material `mat_id`, which has one.
    #[inline(never)]
    fn alpha_accepts(&self, ray: &Ray, mat_id: usize, prim: u32, b1: f32, b2: f32) -> bool {
        let mat = &self.scene.materials[mat_id];
        let alpha = mat.alpha(&self.scene.textures, &self.uvs(prim, b1, b2));
        match mat.alpha_mode {
            AlphaMode::Opaque => true,
            AlphaMode::Mask(cutoff) => alpha >= cutoff,
            AlphaMode::Blend => {
                let h = [
                    ray.origin.x,
                    ray.origin.y,
                    ray.origin.z,
                    ray.dir.x,
                    ray.dir.y,
                    ray.dir.z,
                ]
                .iter()
                .fold(prim, |h, v| hash_combine(h, v.to_bits()));
                u32_to_unit(h) < alpha
            }
        }
    }

    /// Closest accepted hit, ignoring primitive `skip` (the one the ray leaves).
    #[inline]
    pub fn intersect(&self, ray: &Ray, skip: u32) -> Option<Hit> {
        self.accel.intersect(ray, |prim, b1, b2| {
            prim != skip && self.accepts(ray, prim, b1, b2)
        })
    }

    /// Closest hit with its surface data.
    #[inline]
    pub fn intersect_surface(&self, ray: &Ray, skip: u32) -> Option<SurfaceHit> {
        self.intersect(ray, skip)
            .map(|h| SurfaceHit::new(self, ray, &h))
    }
}

impl World<'_> {
    /// The evaluated parameters and BSDF of an untextured material.
    #[inline]
    pub fn constant_material(&self, material: u32) -> Option<(SurfacePoint, Bsdf)> {
        self.constant[material as usize]
    }

    /// Surface derivative dp/du of a primitive (its first edge when it has no UVs), the
    /// tangent for normal mapping on meshes without tangents.
    pub fn dpdu(&self, prim: u32) -> Vec3 {
        let pr = self.prims[prim as usize];
        let mesh = &self.scene.meshes[pr.mesh as usize];
        let t = &self.triangles[prim as usize];
        let (e1, e2) = (t.v1 - t.v0, t.v2 - t.v0);
        if mesh.uvs.is_empty() {
            return e1;
        }
        let idx = mesh.indices[pr.tri as usize].map(|i| mesh.uvs[i as usize]);
        let (d1, d2) = (idx[1] - idx[0], idx[2] - idx[0]);
        let det = d1.x * d2.y - d1.y * d2.x;
        if det.abs() > 1e-12 {
            (e1 * d2.y - e2 * d1.y) / det
        } else {
            e1
        }
    }

    /// Radiance emitted by the light set's triangle `t` at barycentrics `b` in direction `dir`
    /// (unit, leaving the surface): the front face only unless the material is two-sided. From
    /// what the light holds (its edges, the very differences of its vertices, and its
    /// material): the world's triangle and material tables are not read.
    #[inline(always)]
    pub fn light_emission_toward(&self, t: &TriangleLight, b: Vec2, dir: Vec3) -> Vec3 {
        let front = t.e1.cross(t.e2).dot(dir) > 0.0;
        let mat = &self.scene.materials[t.material as usize];
        if !(front || mat.emission_two_sided) {
            return Vec3::ZERO;
        }
        if mat.emission_tex.is_none() {
            return mat.emission;
        }
        mat.emission_at(&self.scene.textures, &self.uvs(t.prim, b.x, b.y))
    }
}

/// Both UV sets of a mesh's triangle (its vertex indices `idx`) at barycentrics (b1, b2),
/// zero where the mesh has none: [`World::uvs`] for a caller that has the triangle at hand.
#[inline]
pub fn mesh_uvs(mesh: &crate::scene::Mesh, idx: [u32; 3], b1: f32, b2: f32) -> [Vec2; 2] {
    let b0 = 1.0 - b1 - b2;
    let interp = |uv: &Vec<Vec2>| {
        if uv.is_empty() {
            Vec2::ZERO
        } else {
            uv[idx[0] as usize] * b0 + uv[idx[1] as usize] * b1 + uv[idx[2] as usize] * b2
        }
    };
    [interp(&mesh.uvs), interp(&mesh.uvs1)]
}
