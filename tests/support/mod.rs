//! Scenes built in code for the integrator tests, and a helper that renders them through
//! the library.
#![allow(dead_code)]

use epbr::accel::Backend;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use epbr::scene::{Camera, Environment, Material, Mesh, Scene};
use glam::{Vec2, Vec3, Vec4};

/// A UV sphere of radius `r` at the origin; `inward` winds the faces to face the centre.
pub fn sphere(r: f32, n_theta: u32, n_phi: u32, material: u32, inward: bool) -> Mesh {
    let mut m = Mesh { name: "sphere".into(), material, ..Default::default() };
    for i in 0..=n_theta {
        let th = std::f32::consts::PI * i as f32 / n_theta as f32;
        for j in 0..=n_phi {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / n_phi as f32;
            let d = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            m.positions.push(d * r);
            m.uvs.push(Vec2::new(j as f32 / n_phi as f32, i as f32 / n_theta as f32));
        }
    }
    let row = n_phi + 1;
    for i in 0..n_theta {
        for j in 0..n_phi {
            let a = i * row + j;
            let (b, c, d) = (a + row, a + row + 1, a + 1);
            // Outward-facing when seen from outside: (a, d, c) and (a, c, b) for this layout.
            let tris = [[a, d, c], [a, c, b]];
            for t in tris {
                let t = if inward { [t[0], t[2], t[1]] } else { t };
                let p = t.map(|k| m.positions[k as usize]);
                if (p[1] - p[0]).cross(p[2] - p[0]).length() > 1e-9 {
                    m.indices.push(t);
                }
            }
        }
    }
    m
}

/// A square in the plane y = 0 of half-size `h`, facing +Y.
pub fn floor_quad(h: f32, material: u32) -> Mesh {
    Mesh {
        name: "floor".into(),
        material,
        positions: vec![Vec3::new(-h, 0.0, -h), Vec3::new(-h, 0.0, h), Vec3::new(h, 0.0, h), Vec3::new(h, 0.0, -h)],
        uvs: vec![Vec2::ZERO, Vec2::Y, Vec2::ONE, Vec2::X],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// A square in the plane z = `z` of half-size `h`, facing +Z.
pub fn wall_quad(h: f32, z: f32, material: u32) -> Mesh {
    Mesh {
        name: "wall".into(),
        material,
        positions: vec![Vec3::new(-h, -h, z), Vec3::new(h, -h, z), Vec3::new(h, h, z), Vec3::new(-h, h, z)],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

pub fn lambert(albedo: f32) -> Material {
    Material { name: "lambert".into(), base_color: Vec4::new(albedo, albedo, albedo, 1.0), specular: 0.0, ..Default::default() }
}

pub fn camera(origin: Vec3, target: Vec3, yfov_deg: f32) -> Camera {
    Camera::look_at("cam", origin, target, Vec3::Y, yfov_deg.to_radians(), 16, 16)
}

pub fn scene(meshes: Vec<Mesh>, materials: Vec<Material>, cam: Camera, env: Option<Vec3>) -> Scene {
    Scene {
        name: "test".into(),
        unit: "m".into(),
        meshes,
        materials,
        cameras: vec![cam],
        environment: env.map(Environment::constant),
        ..Default::default()
    }
}

/// Render `scene`'s first camera and return the film.
pub fn render(scene: &Scene, settings: &RenderSettings) -> Film {
    let world = World::new(scene, Backend::Bvh);
    let rays = RayGen::new(&scene.cameras[0], settings.width, settings.height);
    let mut film = Film::new(settings.width, settings.height);
    render_pass(&world, &rays, settings, &mut film, 0, settings.spp, &|_| {});
    film
}

/// Mean over all pixels of channel `c`, and the standard error of that mean from the
/// per-pixel variances.
pub fn image_mean(film: &Film, c: usize) -> (f64, f64) {
    let n = film.pixels.len() as f64;
    let mean = film.pixels.iter().map(|p| p.mean()[c] as f64).sum::<f64>() / n;
    let var = film.pixels.iter().map(|p| p.var_of_mean()[c] as f64).sum::<f64>() / (n * n);
    (mean, var.sqrt())
}

pub fn settings(spp: u32, max_depth: u32) -> RenderSettings {
    RenderSettings { spp, max_depth, width: 16, height: 16, ..Default::default() }
}
