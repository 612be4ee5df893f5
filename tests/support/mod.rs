//! Scenes built in code for the integrator tests, and a helper that renders them through
//! the library; `tools` locates the external tools (venv Python, oiiotool, Chromium).
#![allow(dead_code)]

pub mod synthetic;
pub mod tools;

use epbr::accel::Backend;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use epbr::scene::{Camera, Environment, Material, Mesh, Scene};
use glam::{Vec2, Vec3, Vec4};

/// A UV sphere of radius `r` at the origin; `inward` winds the faces to face the centre.
pub fn sphere(r: f32, n_theta: u32, n_phi: u32, material: u32, inward: bool) -> Mesh {
    let mut m = Mesh {
        name: "sphere".into(),
        material,
        ..Default::default()
    };
    for i in 0..=n_theta {
        let th = std::f32::consts::PI * i as f32 / n_theta as f32;
        for j in 0..=n_phi {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / n_phi as f32;
            let d = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            m.positions.push(d * r);
            m.uvs.push(Vec2::new(
                j as f32 / n_phi as f32,
                i as f32 / n_theta as f32,
            ));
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
        positions: vec![
            Vec3::new(-h, 0.0, -h),
            Vec3::new(-h, 0.0, h),
            Vec3::new(h, 0.0, h),
            Vec3::new(h, 0.0, -h),
        ],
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
        positions: vec![
            Vec3::new(-h, -h, z),
            Vec3::new(h, -h, z),
            Vec3::new(h, h, z),
            Vec3::new(-h, h, z),
        ],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

pub fn lambert(albedo: f32) -> Material {
    Material {
        name: "lambert".into(),
        base_color: Vec4::new(albedo, albedo, albedo, 1.0),
        specular: 0.0,
        ..Default::default()
    }
}

pub fn camera(origin: Vec3, target: Vec3, yfov_deg: f32) -> Camera {
    Camera::look_at(
        "cam",
        origin,
        target,
        Vec3::Y,
        yfov_deg.to_radians(),
        16,
        16,
    )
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
    render_with(scene, settings, Backend::default())
}

/// Render with a given acceleration backend.
pub fn render_with(scene: &Scene, settings: &RenderSettings, backend: Backend) -> Film {
    let world = World::new(scene, backend);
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
    let var = film
        .pixels
        .iter()
        .map(|p| p.var_of_mean()[c] as f64)
        .sum::<f64>()
        / (n * n);
    (mean, var.sqrt())
}

pub fn settings(spp: u32, max_depth: u32) -> RenderSettings {
    RenderSettings {
        spp,
        max_depth,
        width: 16,
        height: 16,
        ..Default::default()
    }
}

// ---------------------------------------------------------------------------------------
// Helpers of the intrinsic-buffer tests (tests/buffers_*.rs).

/// `m` moved by `d`.
pub fn translated(mut m: Mesh, d: Vec3) -> Mesh {
    for p in &mut m.positions {
        *p += d;
    }
    m
}

/// A parallelogram `c +- u +- v` facing `u x v`, with UVs over [0,1]^2 (v = 0 at `c + v`).
pub fn quad(c: Vec3, u: Vec3, v: Vec3, material: u32) -> Mesh {
    Mesh {
        name: "quad".into(),
        material,
        positions: vec![c - u - v, c + u - v, c + u + v, c - u + v],
        uvs: vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// Render like [`render`] and also fill the object and material ids (as `run_render` does).
pub fn render_with_ids(scene: &Scene, settings: &RenderSettings) -> Film {
    let world = World::new(scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], settings.width, settings.height);
    let mut film = Film::new(settings.width, settings.height);
    epbr::render::render_ids(&world, &rays, &mut film);
    render_pass(&world, &rays, settings, &mut film, 0, settings.spp, &|_| {});
    film
}

/// The Cornell box of `scenes/cornell-box`, through the loader.
pub fn cornell_box() -> Scene {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box");
    epbr::loader::load_scene(&dir).expect("load scenes/cornell-box")
}

/// The right-hand side of the identity from a pixel's normalised buffers, in f64:
/// `Le + (1-T)(1-M) A E + ks (F0 S1 + S2) + T (1-F0) Q`, `F0 = lerp(((ior-1)/(ior+1))^2, A, M)`,
/// with every factor read from the buffers (nothing from the scene), as a compositor would.
pub fn identity_rhs(x: &[f32; epbr::channels::NX]) -> [f64; 3] {
    use epbr::channels::off;
    let g = |o: usize| x[o] as f64;
    let (m, t, ior, ks) = (g(off::M), g(off::T), g(off::IOR), g(off::KS));
    let f0_eta = ((ior - 1.0) / (ior + 1.0)).powi(2);
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let a = g(off::A + c);
        let f0 = f0_eta + (a - f0_eta) * m;
        *o = g(off::LE + c)
            + (1.0 - t) * (1.0 - m) * a * g(off::E + c)
            + ks * (f0 * g(off::S1 + c) + g(off::S2 + c))
            + t * (1.0 - f0) * g(off::Q + c);
    }
    out
}

/// Largest per-channel relative error of the identity at a pixel,
/// `|beauty - rhs| / max(|beauty|, eps)`.
pub fn identity_rel_error(p: &epbr::render::film::PixelAccum, eps: f64) -> f64 {
    let b = p.mean();
    let r = identity_rhs(&p.x_mean());
    (0..3)
        .map(|c| (b[c] as f64 - r[c]).abs() / (b[c] as f64).abs().max(eps))
        .fold(0.0, f64::max)
}

/// Pixels whose 3x3 neighbourhood (clamped at the border) has the same value of `ids`.
pub fn interior_mask(ids: &[u32], width: usize, height: usize) -> Vec<bool> {
    let mut out = vec![false; ids.len()];
    for y in 0..height {
        for x in 0..width {
            let id = ids[y * width + x];
            let mut same = true;
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    if xx < 0 || yy < 0 || xx >= width as i64 || yy >= height as i64 {
                        same = false;
                        continue;
                    }
                    same &= ids[yy as usize * width + xx as usize] == id;
                }
            }
            out[y * width + x] = same;
        }
    }
    out
}
