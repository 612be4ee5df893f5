//! The metadata JSON written beside every view: settings, camera model, conventions,
//! channel list, timings and counts. Everything a dataset user needs to interpret the EXRs.

use crate::channels;
use crate::render::RenderSettings;
use crate::render::camera::RayGen;
use crate::render::film::Film;
use crate::scene::Scene;
use serde_json::{Value, json};

/// Renderer version, as in Cargo.toml.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[allow(clippy::too_many_arguments)]
pub fn view_meta(
    scene: &Scene,
    ci: usize,
    s: &RenderSettings,
    film: &Film,
    seconds: f64,
    load_seconds: f64,
    sps: f64,
    complete: bool,
) -> Value {
    let cam = &scene.cameras[ci];
    let rays = RayGen::new(cam, s.width, s.height);
    let m = cam.world_from_camera;
    let rows: Vec<[f32; 4]> = (0..4).map(|r| m.row(r).to_array()).collect();
    let channels: Vec<&str> = channels::x_exr_channels(s.want_mirror()).collect();
    let materials: Vec<Value> = scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| json!({ "id": i + 1, "name": m.name }))
        .collect();
    let objects: Vec<Value> = scene
        .meshes
        .iter()
        .enumerate()
        .map(|(i, m)| json!({ "id": i + 1, "name": m.name, "material_id": m.material + 1 }))
        .collect();
    json!({
        "renderer": { "name": "epbr", "version": VERSION },
        "complete": complete,
        "scene": { "name": scene.name, "unit": scene.unit, "triangles": scene.triangle_count(), "warnings": scene.warnings },
        "settings": s,
        "camera": {
            "name": cam.name,
            "model": "pinhole; looks down camera -Z, +Y up, +X right (OpenGL/glTF)",
            "width": s.width, "height": s.height,
            "yfov_deg": cam.yfov.to_degrees(),
            "focal_length_px": rays.focal_px(),
            "principal_point_px": [s.width as f32 * 0.5, s.height as f32 * 0.5],
            "pixel_convention": "pixel (0,0) is the top-left; pixel (x,y) covers [x,x+1) x [y,y+1); box filter of one pixel",
            "world_from_camera_row_major": rows,
        },
        "conventions": {
            "colour_space": "linear Rec.709 (sRGB primaries), HDR radiance in W/(m^2 sr) per channel",
            "depth": "D.Z = planar depth along the optical axis, dist.Z = Euclidean ray distance, both in scene units; +inf where nothing was hit",
            "normals": "N = shading normal in camera space (+X right, +Y up, +Z toward the viewer), flipped toward the camera; Nw = the same in world space",
            "E": "diffuse illumination = irradiance / pi over the viewer's hemisphere, so that diffuse = (1-T)(1-M) A E",
            "identity": "beauty = Le + (1-T)(1-M) A E + ks (F0 S1 + S2) + T (1-F0) Q, F0 = lerp(((ior-1)/(ior+1))^2, A, M)",
            "ks": "ks.Y is the effective specular weight lerp(k_s, 1, M) that multiplies the specular lobe (k_s itself on dielectrics, 1 on metals)",
            "sampler": "Owen-scrambled Sobol pairs by default: var.* is the i.i.d. estimate s^2/n, which over-estimates the error of a QMC mean (conservative)",
            "surface_buffers": "averaged over the samples that hit geometry (alpha = fraction that did); miss values: D = dist = +inf, Le = environment, others 0",
            "ids": "object_id = mesh index + 1, material_id = material index + 1, of the pixel centre's first hit; 0 = nothing; names in `objects` and `materials`",
            "ksm": "ksm.Y is the material's own k_s, before lerp(k_s, 1, M); an edit of M recomputes ks = lerp(ksm, 1, M)",
            "layers": "Lem, Ld, Ls, Lt: each sample's directly seen emission (the environment on misses), diffuse, specular and transmitted radiance toward the camera, averaged over all samples like the beauty, so beauty = Lem + Ld + Ls + Lt on every pixel (Le is the coverage-normalised surface buffer)",
            "Lm": "only with --x-extra mirror: radiance arriving at the first hit along the mirror direction of the camera ray about the shading normal, traced with the render's depth limit; a surface buffer (averaged over the hits); 0 on misses, at back faces of one-sided materials, where the mirror direction is below the geometric surface, and with max_depth 1",
            "var": "variance of the pixel's mean beauty estimate",
            "preview_tonemap": "PNG previews: linear values clamped to [0,1], sRGB-encoded, no exposure change; normals as n*0.5+0.5; depth normalised to its finite range",
            "biased": false,
        },
        "materials": materials,
        "objects": objects,
        "channels": { "beauty.exr": ["R", "G", "B"], "x.exr": if s.want_x { channels } else { vec![] } },
        "spp_done": film.spp_done,
        "dropped_nonfinite_samples": film.dropped(),
        "seconds_render": seconds,
        "seconds_load_and_build": load_seconds,
        "samples_per_second": sps,
    })
}
