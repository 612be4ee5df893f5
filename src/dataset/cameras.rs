//! The camera of a view: one of the scene's own, in turn, or one sampled inside the room and
//! accepted by a probe-ray test (`docs/dataset.md`):
//!
//! 1. **Not inside or behind geometry.** 64 probe rays in directions spread evenly over the
//!    sphere (a spherical Fibonacci set): at most `max_backfaces` of them may hit the back of
//!    a one-sided surface (a camera behind a wall, or inside a closed object, sees backs), and
//!    none may hit closer than `min_clearance`.
//! 2. **Not facing a wall at arm's length.** 48 rays through an 8 x 6 grid over the image:
//!    their median hit distance (misses count as infinitely far) is at least
//!    `min_view_distance`.
//! 3. **Seeing enough content.** At least `min_coverage` of those rays hit geometry, and
//!    they see at least `min_objects` distinct objects.
//!
//! Candidates are drawn from the view's camera stream (eye uniform in the region at a height
//! in `height` above the scene's lowest point, yaw uniform, pitch and fov in their ranges)
//! until one passes, at most `max_attempts` times; then the constraint is reported
//! impossible, with the test that failed most often.

use super::job::Cameras;
use super::random::{Stream, ViewRng};
use crate::accel::Ray;
use crate::render::camera::RayGen;
use crate::render::world::World;
use crate::scene::Camera;
use glam::Vec3;
use std::f32::consts::PI;

/// Probe rays over the sphere.
const SPHERE_PROBES: usize = 64;
/// Rays through the image (columns x rows).
const GRID: (usize, usize) = (8, 6);

/// Which test rejected a candidate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reject {
    Backfaces,
    Clearance,
    ViewDistance,
    Coverage,
    Objects,
}

impl Reject {
    const ALL: [Reject; 5] = [
        Reject::Backfaces,
        Reject::Clearance,
        Reject::ViewDistance,
        Reject::Coverage,
        Reject::Objects,
    ];
    fn describe(self, c: &Cameras) -> String {
        match self {
            Reject::Backfaces => format!(
                "more than {} of the probe rays hit the back of a surface (inside or behind geometry)",
                c.max_backfaces
            ),
            Reject::Clearance => {
                format!("geometry closer than min_clearance = {}", c.min_clearance)
            }
            Reject::ViewDistance => format!(
                "median distance seen below min_view_distance = {}",
                c.min_view_distance
            ),
            Reject::Coverage => format!(
                "less than min_coverage = {} of the view hits geometry",
                c.min_coverage
            ),
            Reject::Objects => format!("fewer than min_objects = {} objects seen", c.min_objects),
        }
    }
}

/// Unit direction `i` of `n` of a spherical Fibonacci set.
fn fibonacci(i: usize, n: usize) -> Vec3 {
    let golden = PI * (3.0 - 5f32.sqrt());
    let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = golden * i as f32;
    Vec3::new(r * phi.cos(), z, r * phi.sin())
}

/// Is the hit on the back of a one-sided surface (seen against its geometric normal)?
fn backface(world: &World, prim: u32, dir: Vec3) -> bool {
    let t = &world.triangles[prim as usize];
    let n = (t.v1 - t.v0).cross(t.v2 - t.v0);
    let m = world.prim_material[prim as usize] as usize;
    n.dot(dir) > 0.0 && !world.scene.materials[m].double_sided
}

fn test(world: &World, cam: &Camera, c: &Cameras) -> Result<(), Reject> {
    let eye = cam.origin();
    let mut backs = 0;
    for i in 0..SPHERE_PROBES {
        let d = fibonacci(i, SPHERE_PROBES);
        if let Some(h) = world.intersect(&Ray::new(eye, d, f32::INFINITY), u32::MAX) {
            if h.t < c.min_clearance {
                return Err(Reject::Clearance);
            }
            backs += backface(world, h.prim, d) as usize;
        }
    }
    if backs as f32 > c.max_backfaces * SPHERE_PROBES as f32 {
        return Err(Reject::Backfaces);
    }
    let rays = RayGen::new(cam, GRID.0 as u32, GRID.1 as u32);
    let mut dists = Vec::new();
    let mut objects = Vec::new();
    for y in 0..GRID.1 {
        for x in 0..GRID.0 {
            let ray = rays.ray(x as f32 + 0.5, y as f32 + 0.5);
            match world.intersect(&ray, u32::MAX) {
                Some(h) => {
                    dists.push(h.t);
                    let mesh = world.prims[h.prim as usize].mesh;
                    if !objects.contains(&mesh) {
                        objects.push(mesh);
                    }
                }
                None => dists.push(f32::INFINITY),
            }
        }
    }
    let n = dists.len();
    let hits = dists.iter().filter(|d| d.is_finite()).count();
    dists.sort_by(f32::total_cmp);
    if dists[n / 2] < c.min_view_distance {
        return Err(Reject::ViewDistance);
    }
    if (hits as f32) < c.min_coverage * n as f32 {
        return Err(Reject::Coverage);
    }
    if (objects.len() as u32) < c.min_objects {
        return Err(Reject::Objects);
    }
    Ok(())
}

/// What the camera sampling of a view produced (recorded in meta.json).
#[derive(Clone, Debug)]
pub struct Chosen {
    pub camera: Camera,
    /// The scene camera used, or None for a sampled one.
    pub scene_camera: Option<String>,
    /// Candidates drawn before one passed (sampled cameras).
    pub attempts: u32,
}

/// The bounding box of the world's triangles.
fn bounds(world: &World) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for t in &world.triangles {
        for v in [t.v0, t.v1, t.v2] {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo, hi)
}

/// The camera of the `k`-th view of a scene (global view index `view`), with the image size
/// it renders at.
pub fn choose(
    world: &World,
    c: &Cameras,
    seed: u32,
    view: u32,
    k: u32,
    size: (u32, u32),
) -> Result<Chosen, String> {
    let mut r = ViewRng::new(seed, view, Stream::Camera);
    let fov = |r: &mut ViewRng, own: f32| {
        let u = r.next();
        c.yfov_deg.map(|f| f.lerp(u).to_radians()).unwrap_or(own)
    };
    if c.mode == super::job::CameraMode::Scene {
        let cams = &world.scene.cameras;
        let mut cam = cams[k as usize % cams.len()].clone();
        cam.yfov = fov(&mut r, cam.yfov);
        (cam.width, cam.height) = size;
        return Ok(Chosen {
            scene_camera: Some(cam.name.clone()),
            camera: cam,
            attempts: 0,
        });
    }
    let (lo, hi) = bounds(world);
    let rmin = c.region_min.map(Vec3::from_array).unwrap_or(lo);
    let rmax = c.region_max.map(Vec3::from_array).unwrap_or(hi);
    let mut fails = [0u32; 5];
    for attempt in 1..=c.max_attempts {
        let (ux, uz, uh, uyaw, upitch) = (r.next(), r.next(), r.next(), r.next(), r.next());
        let eye = Vec3::new(
            rmin.x + (rmax.x - rmin.x) * ux,
            lo.y + c.height.lerp(uh),
            rmin.z + (rmax.z - rmin.z) * uz,
        );
        let yaw = 2.0 * PI * uyaw;
        let pitch = c.pitch_deg.lerp(upitch).to_radians();
        let dir = Vec3::new(
            yaw.sin() * pitch.cos(),
            pitch.sin(),
            -yaw.cos() * pitch.cos(),
        );
        let yfov = fov(&mut r, 60f32.to_radians());
        let cam = Camera::look_at(
            &format!("sampled-{view}"),
            eye,
            eye + dir,
            Vec3::Y,
            yfov,
            size.0,
            size.1,
        );
        match test(world, &cam, c) {
            Ok(()) => {
                return Ok(Chosen {
                    camera: cam,
                    scene_camera: None,
                    attempts: attempt,
                });
            }
            Err(why) => fails[Reject::ALL.iter().position(|w| *w == why).unwrap()] += 1,
        }
    }
    let (worst, n) = Reject::ALL
        .iter()
        .zip(fails)
        .max_by_key(|(_, n)| *n)
        .unwrap();
    Err(format!(
        "no camera fits the constraints after {} candidates (the most common reason, {} times: {})",
        c.max_attempts,
        n,
        worst.describe(c)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibonacci_directions_are_unit_and_balanced() {
        let mut sum = Vec3::ZERO;
        for i in 0..SPHERE_PROBES {
            let d = fibonacci(i, SPHERE_PROBES);
            assert!((d.length() - 1.0).abs() < 1e-5);
            sum += d;
        }
        assert!(sum.length() < 0.5, "{sum}");
    }
}
