//! The geometric and albedo buffers against Mitsuba 3's AOVs of the same Cornell box
//! (refs/cornell-box: `albedo`, `depth` = ray distance, `sh_normal` = world-space shading
//! normal, each averaged over 64 box-filtered samples per pixel), at 512x512.

mod support;

use epbr::channels::off;
use epbr::imageio::exr::{ExrImage, read_exr};
use epbr::render::RenderSettings;
use epbr::render::film::Film;
use std::path::Path;
use std::sync::OnceLock;
use support::*;

const W: usize = 512;

fn reference(name: &str) -> ExrImage {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("refs/cornell-box")
        .join(name);
    let img = read_exr(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert_eq!((img.width, img.height), (W, W), "{name}");
    img
}

/// Channel `c` of `img`, or the first of `alternatives` present (names printed on failure).
fn channel<'a>(img: &'a ExrImage, alternatives: &[&str], what: &str) -> &'a [f32] {
    for a in alternatives {
        if let Some(c) = img.channel(a) {
            return c;
        }
    }
    let names: Vec<&str> = img.channels.iter().map(|(n, _)| n.as_str()).collect();
    panic!("{what}: none of {alternatives:?} in {names:?}");
}

/// Our render at 512x512, pixel-centre mode (the geometric buffers are the values at the pixel
/// centre; Mitsuba's are box-filtered means: equal on interior pixels up to the curvature of
/// the quantity over one pixel, which for planar faces is tiny). Depth 1: the geometric and
/// material buffers need no light paths.
fn ours() -> &'static Film {
    static FILM: OnceLock<Film> = OnceLock::new();
    FILM.get_or_init(|| {
        let sc = cornell_box();
        render_with_ids(
            &sc,
            &RenderSettings {
                spp: 1,
                max_depth: 1,
                width: W as u32,
                height: W as u32,
                pixel_center: true,
                ..Default::default()
            },
        )
    })
}

/// Interior pixels: the object id is the same at the pixel and its 8 neighbours (so neither
/// our centre sample nor Mitsuba's box-filtered mean straddles an edge), we hit something,
/// and Mitsuba's depth says it did too.
fn interior(film: &Film, mitsuba_depth: &[f32]) -> Vec<bool> {
    let m = interior_mask(&film.object_id, W, W);
    (0..W * W)
        .map(|i| {
            m[i] && film.object_id[i] != 0
                && film.pixels[i].alpha() == 1.0
                && mitsuba_depth[i] > 0.0
        })
        .collect()
}

/// [`interior`], and also away from creases inside one object (the boxes' edges: one mesh,
/// several faces): our normal is the same at the 8 neighbours' centres.
fn interior_flat(film: &Film, mitsuba_depth: &[f32]) -> Vec<bool> {
    let m = interior(film, mitsuba_depth);
    let n = |i: usize| glam::Vec3::from_slice(&film.pixels[i].x_mean()[off::NW..off::NW + 3]);
    (0..W * W)
        .map(|i| {
            let (x, y) = (i % W, i / W);
            m[i] && (y - 1..=y + 1)
                .all(|yy| (x - 1..=x + 1).all(|xx| n(yy * W + xx).dot(n(i)) > 0.99999))
        })
        .collect()
}

#[test]
fn reference_channel_names() {
    for f in [
        "cbox_aov_albedo.exr",
        "cbox_aov_depth.exr",
        "cbox_aov_sh_normal.exr",
        "cbox_ref.exr",
    ] {
        let img = reference(f);
        let names: Vec<&str> = img.channels.iter().map(|(n, _)| n.as_str()).collect();
        eprintln!("{f}: {names:?}");
    }
}

#[test]
fn albedo_matches_mitsuba_on_interior_pixels() {
    let r = reference("cbox_aov_albedo.exr");
    let depth = reference("cbox_aov_depth.exr");
    let mask = interior(ours(), channel(&depth, &["Y", "depth.Y", "R"], "depth"));
    let rgb = [
        channel(&r, &["R", "albedo.R"], "albedo"),
        channel(&r, &["G", "albedo.G"], "albedo"),
        channel(&r, &["B", "albedo.B"], "albedo"),
    ];
    let (mut n, mut worst, mut bad) = (0usize, 0.0f64, 0usize);
    for i in (0..W * W).filter(|&i| mask[i]) {
        let x = ours().pixels[i].x_mean();
        n += 1;
        let mut e = 0.0f64;
        for c in 0..3 {
            e = e.max((x[off::A + c] as f64 - rgb[c][i] as f64).abs());
        }
        worst = worst.max(e);
        bad += (e > 1e-3) as usize;
    }
    eprintln!("albedo: {n} interior pixels, max |A - albedo AOV| = {worst:.2e}, {bad} above 1e-3");
    assert!(n > W * W / 2, "only {n} interior pixels");
    assert_eq!(
        bad, 0,
        "{bad} of {n} interior pixels differ from Mitsuba's albedo by more than 1e-3 (worst {worst})"
    );
    // Orientation: the red wall (albedo R >> G) is on the image's left in both.
    let left = W * (W / 2) + 10;
    assert!(
        rgb[0][left] > 2.0 * rgb[1][left],
        "Mitsuba's left-middle pixel is not red"
    );
    let x = ours().pixels[left].x_mean();
    assert!(
        x[off::A] > 2.0 * x[off::A + 1],
        "our left-middle pixel is not red"
    );
}

/// Mitsuba's near clip (cbox_anchor.xml: `near_clip` = 10 scene units).
const MITSUBA_NEAR_CLIP: f64 = 10.0;

/// Mitsuba 3's perspective camera starts its rays on the near-clip plane (`ray.o += ray.d *
/// near_clip / d.z` in `perspective.cpp`), so its `depth` AOV is the ray distance *from the
/// near plane*: `t = dist - near_clip / cos(theta)`, with `cos(theta) = D / dist`. With
/// near_clip = 10 that is 10.0 at the image centre and 10.6 at the edges (measured: our
/// dist / Mitsuba's depth = 1.0092 at the centre, 1.0126 at the edges, without the
/// correction). We compare `dist (1 - near_clip / D)` with it; this checks dist and, through
/// the correction, that D / dist is the cosine of the ray's angle to the optical axis.
#[test]
fn dist_matches_mitsuba_depth_on_interior_pixels() {
    let d = reference("cbox_aov_depth.exr");
    let dm = channel(&d, &["Y", "depth.Y", "R"], "depth");
    let mask = interior_flat(ours(), dm);
    let f = ours();
    let near = |i: usize| {
        let x = f.pixels[i].x_mean();
        x[off::DIST] as f64 * (1.0 - MITSUBA_NEAR_CLIP / x[off::D] as f64)
    };
    let (mut n, mut worst, mut bad, mut above_plain, mut sum) =
        (0usize, 0.0f64, 0usize, 0usize, 0.0f64);
    let mut planar_differs = 0usize;
    for i in (0..W * W).filter(|&i| mask[i]) {
        let x = f.pixels[i].x_mean();
        let ours_t = near(i);
        let e = (ours_t / dm[i] as f64 - 1.0).abs();
        // Mitsuba's value is the mean of 64 uniformly jittered samples of a quantity with
        // gradient g across the pixel (ours is the exact centre value): its noise is
        // |g| / sqrt(12 * 64). On grazing surfaces (the floor near the camera) that reaches a
        // few 1e-4, so the tolerance is 1e-3 relative plus 5 of those standard deviations.
        let (gx, gy) = (
            (near(i + 1) - near(i - 1)) / 2.0,
            (near(i + W) - near(i - W)) / 2.0,
        );
        let sigma = (gx * gx + gy * gy).sqrt() / (12.0f64 * 64.0).sqrt() / ours_t;
        n += 1;
        sum += e;
        worst = worst.max(e);
        above_plain += (e > 1e-3) as usize;
        bad += (e > 1e-3 + 5.0 * sigma) as usize;
        // D (planar) is not the ray distance away from the image centre: dist = D / cos.
        planar_differs += ((x[off::D] as f64 / x[off::DIST] as f64 - 1.0).abs() > 1e-3) as usize;
    }
    eprintln!(
        "dist: {n} interior pixels, mean relative difference {:.2e}, max {worst:.2e}; {above_plain} above 1e-3, {bad} above 1e-3 + 5 sigma of Mitsuba's pixel average; D/dist differs from 1 by > 1e-3 on {planar_differs}",
        sum / n as f64
    );
    assert!(n > W * W / 2, "only {n} interior pixels");
    assert_eq!(
        bad, 0,
        "{bad} of {n} interior pixels: dist differs from Mitsuba's depth beyond 1e-3 + 5 sigma (worst {worst})"
    );
    assert!(
        above_plain * 1000 <= n,
        "{above_plain} of {n} interior pixels differ by more than 1e-3"
    );
    assert!(
        planar_differs > n / 2,
        "D equals the ray distance almost everywhere: is D planar?"
    );
}

/// Interior here also excludes creases inside one object (a box's edge is one object id, and
/// Mitsuba's box-filtered normal there is the average of two faces': dot 0.59 measured).
/// Mitsuba's `sh_normal` is `si.sh_frame.n`, the interpolated shading normal as the mesh
/// defines it (not flipped toward the camera); ours (`Nw`) is flipped toward the camera. In
/// this scene every face points into the room, i.e. toward the camera wherever it is seen,
/// so both conventions give the same vectors here and the comparison cannot tell them apart;
/// we compare the raw vectors (no sign fix-up) and count how many would need a flip (0).
#[test]
fn world_normals_match_mitsuba_shading_normal_on_interior_pixels() {
    let nref = reference("cbox_aov_sh_normal.exr");
    let depth = reference("cbox_aov_depth.exr");
    let mask = interior_flat(ours(), channel(&depth, &["Y", "depth.Y", "R"], "depth"));
    let xyz = [
        channel(&nref, &["R", "X", "sh_normal.X"], "normal"),
        channel(&nref, &["G", "Y", "sh_normal.Y"], "normal"),
        channel(&nref, &["B", "Z", "sh_normal.Z"], "normal"),
    ];
    let (mut n, mut worst, mut bad, mut flipped) = (0usize, 1.0f64, 0usize, 0usize);
    for i in (0..W * W).filter(|&i| mask[i]) {
        let x = ours().pixels[i].x_mean();
        let a = glam::DVec3::new(
            x[off::NW] as f64,
            x[off::NW + 1] as f64,
            x[off::NW + 2] as f64,
        );
        let b = glam::DVec3::new(xyz[0][i] as f64, xyz[1][i] as f64, xyz[2][i] as f64)
            .normalize_or_zero();
        let d = a.dot(b);
        n += 1;
        worst = worst.min(d);
        bad += (d <= 0.999) as usize;
        flipped += (d < -0.999) as usize;
    }
    eprintln!(
        "normals: {n} interior pixels, min dot(Nw, sh_normal) = {worst:.6}, {bad} at or below 0.999 ({flipped} opposite)"
    );
    assert!(n > W * W / 2, "only {n} interior pixels");
    assert_eq!(
        bad, 0,
        "{bad} of {n} interior pixels: normals disagree (min dot {worst}; {flipped} opposite)"
    );
}

/// The camera-space normal N is Nw rotated into the camera frame (+Z toward the viewer), and
/// being flipped toward the camera it points to the viewer's side: dot(Nw, -view ray) > 0.
#[test]
fn camera_space_normals_face_the_viewer() {
    let film = ours();
    let sc = cornell_box();
    let rays = epbr::render::camera::RayGen::new(&sc.cameras[0], W as u32, W as u32);
    let mut checked = 0;
    for i in (0..W * W).step_by(97) {
        let x = film.pixels[i].x_mean();
        if film.pixels[i].alpha() != 1.0 {
            continue;
        }
        let nc = glam::Vec3::from_slice(&x[off::N..off::N + 3]);
        let nw = glam::Vec3::from_slice(&x[off::NW..off::NW + 3]);
        assert!(
            (rays.world_from_camera * nc - nw).length() < 1e-4,
            "pixel {i}: N {nc} is not Nw {nw} in camera space"
        );
        let d = rays.ray((i % W) as f32 + 0.5, (i / W) as f32 + 0.5).dir;
        assert!(
            nw.dot(-d) > 0.0,
            "pixel {i}: the normal faces away from the camera"
        );
        checked += 1;
    }
    assert!(checked > 1000);
}
