//! What `epbr render` writes: DIR/beauty.exr, DIR/x.exr (one scanline multi-channel EXR with
//! every channel of the spec), DIR/x/*.png previews and DIR/meta.json (channel list,
//! conventions, camera intrinsics and extrinsics); miss values; the identity read back from
//! the files.

mod support;

use epbr::app::render_job::{RenderJob, run_render};
use epbr::imageio::exr::read_exr;
use std::path::{Path, PathBuf};
use support::*;

/// Every channel the spec names for x.exr.
const SPEC_CHANNELS: [&str; 54] = [
    "N.X",
    "N.Y",
    "N.Z",
    "Nw.X",
    "Nw.Y",
    "Nw.Z",
    "D.Z",
    "dist.Z",
    "alpha.A",
    "object_id.I",
    "material_id.I",
    "A.R",
    "A.G",
    "A.B",
    "R.Y",
    "M.Y",
    "T.Y",
    "ior.Y",
    "ks.Y",
    "ksm.Y",
    "Lem.R",
    "Lem.G",
    "Lem.B",
    "Ld.R",
    "Ld.G",
    "Ld.B",
    "Ls.R",
    "Ls.G",
    "Ls.B",
    "Lt.R",
    "Lt.G",
    "Lt.B",
    "Le.R",
    "Le.G",
    "Le.B",
    "E.R",
    "E.G",
    "E.B",
    "S1.R",
    "S1.G",
    "S1.B",
    "S2.R",
    "S2.G",
    "S2.B",
    "Q.R",
    "Q.G",
    "Q.B",
    "B.R",
    "B.G",
    "B.B",
    "var.R",
    "var.G",
    "var.B",
    "spp.Y",
];

/// Previews the renderer writes into DIR/x/.
const PREVIEWS: [&str; 20] = [
    "A", "Le", "E", "S1", "S2", "Q", "B", "N", "Nw", "R", "M", "T", "ks", "alpha", "D", "Lem",
    "Ld", "Ls", "Lt", "ksm",
];

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("epbr_buffers_output_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn job(scene: &Path, out: &Path, w: u32, h: u32, spp: u32) -> RenderJob {
    RenderJob {
        scene: scene.to_path_buf(),
        spp: Some(spp),
        width: Some(w),
        height: Some(h),
        max_depth: Some(4),
        out: Some(out.to_path_buf()),
        pixel_center: true,
        checkpoint_seconds: 1e6,
        quiet: true,
        ..Default::default()
    }
}

#[test]
fn cornell_box_outputs_have_every_channel_previews_and_metadata() {
    let (w, h, spp) = (24u32, 20u32, 3u32);
    let out = temp_dir("cbox");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box");
    let outcomes = run_render(&job(&scene, &out, w, h, spp)).expect("render");
    assert_eq!(outcomes.len(), 1);
    assert_eq!(outcomes[0].dir, out);

    // x.exr: every channel of the spec, nothing unnamed, one scanline image, u32 ids.
    let xpath = out.join("x.exr");
    let x = read_exr(&xpath).expect("read x.exr");
    assert_eq!((x.width, x.height), (w as usize, h as usize));
    let names: Vec<&str> = x.channels.iter().map(|(n, _)| n.as_str()).collect();
    for c in SPEC_CHANNELS {
        assert!(
            names.contains(&c),
            "x.exr lacks channel {c}; it has {names:?}"
        );
    }
    assert_eq!(
        names.len(),
        SPEC_CHANNELS.len(),
        "x.exr has channels the spec does not name: {names:?}"
    );
    let meta = exr::meta::MetaData::read_from_file(&xpath, false).expect("x.exr header");
    assert_eq!(meta.headers.len(), 1, "one layer");
    let header = &meta.headers[0];
    assert_eq!(
        header.blocks,
        exr::meta::BlockDescription::ScanLines,
        "x.exr must be scanline, not tiled"
    );
    for ch in &header.channels.list {
        let want = if ch.name.to_string().ends_with(".I") {
            exr::meta::attribute::SampleType::U32
        } else {
            exr::meta::attribute::SampleType::F32
        };
        assert_eq!(ch.sample_type, want, "channel {}", ch.name);
    }
    let bmeta = exr::meta::MetaData::read_from_file(out.join("beauty.exr"), false)
        .expect("beauty.exr header");
    assert_eq!(
        bmeta.headers[0].blocks,
        exr::meta::BlockDescription::ScanLines,
        "beauty.exr must be scanline"
    );

    // Values: spp everywhere, alpha in [0, 1], ids consistent with coverage.
    let get = |n: &str| x.channel(n).unwrap_or_else(|| panic!("{n}"));
    assert!(get("spp.Y").iter().all(|&v| v == spp as f32));
    assert!(get("alpha.A").iter().all(|&v| (0.0..=1.0).contains(&v)));
    let n_objects = epbr::loader::load_scene(&scene).unwrap().meshes.len() as f32;
    let mut ids: Vec<u32> = get("object_id.I").iter().map(|&v| v as u32).collect();
    ids.sort();
    ids.dedup();
    assert!(
        ids.iter().all(|&v| v as f32 <= n_objects) && ids.len() == n_objects as usize + 1,
        "object ids {ids:?}, expected 0..={n_objects}"
    );
    // (The 24x20 view is wider than the box: a few pixels see past its walls.) In pixel-centre
    // mode id 0 (nothing at the pixel centre) and alpha 0 coincide.
    for (i, (&id, &alpha)) in get("object_id.I").iter().zip(get("alpha.A")).enumerate() {
        assert_eq!(
            id == 0.0,
            alpha == 0.0,
            "pixel {i}: object id {id}, alpha {alpha}"
        );
    }
    assert!(get("var.G").iter().all(|&v| v >= 0.0 && v.is_finite()));

    // The identity, read back from the two files (pixel-centre mode, float32 storage).
    let beauty = read_exr(&out.join("beauty.exr")).expect("read beauty.exr");
    let mut rec = [0.0f32; epbr::channels::NX];
    let mut worst = 0.0f64;
    for i in 0..(w * h) as usize {
        for (k, name) in epbr::channels::CHANNELS.iter().enumerate() {
            // (Lm is written only with --x-extra mirror.)
            rec[k] = x.channel(name).map_or(0.0, |v| v[i]);
        }
        let rhs = identity_rhs(&rec);
        for (c, ch) in ["R", "G", "B"].iter().enumerate() {
            let b = beauty.channel(ch).unwrap()[i] as f64;
            worst = worst.max((b - rhs[c]).abs() / b.abs().max(1e-6));
        }
    }
    eprintln!("identity from beauty.exr and x.exr: max relative error {worst:.2e}");
    assert!(worst < 1e-4, "identity from the files: {worst}");

    // Previews.
    for p in PREVIEWS {
        let path = out.join("x").join(format!("{p}.png"));
        let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!((img.width(), img.height()), (w, h), "{p}.png");
    }
    assert!(out.join("beauty.png").is_file());

    // meta.json: channel list, camera intrinsics and extrinsics, conventions.
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("meta.json")).unwrap()).unwrap();
    let listed: Vec<&str> = meta["channels"]["x.exr"]
        .as_array()
        .expect("channels.x.exr")
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let mut a = listed.clone();
    let mut b = names.clone();
    a.sort();
    b.sort();
    assert_eq!(
        a, b,
        "meta.json's channel list differs from x.exr's channels"
    );
    let cam = &meta["camera"];
    assert_eq!(cam["width"], w);
    assert_eq!(cam["height"], h);
    let yfov = cam["yfov_deg"].as_f64().unwrap();
    assert!((yfov - 39.3077).abs() < 1e-3, "yfov {yfov}");
    let f = cam["focal_length_px"].as_f64().unwrap();
    assert!(
        (f - 0.5 * h as f64 / (0.5 * yfov.to_radians()).tan()).abs() < 1e-3 * f,
        "focal length {f}"
    );
    let pp: Vec<f64> = cam["principal_point_px"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(pp, vec![w as f64 / 2.0, h as f64 / 2.0]);
    let m: Vec<Vec<f64>> = cam["world_from_camera_row_major"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(m.len(), 4);
    // Translation column = the camera origin; the camera looks down its -Z = world +z here,
    // and image-right (+X) = world -x (Mitsuba's Cornell-box orientation).
    let col = |j: usize| [m[0][j], m[1][j], m[2][j]];
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-4);
    assert!(close(col(3), [278.0, 273.0, -800.0]), "origin {:?}", col(3));
    assert!(
        close(col(2), [0.0, 0.0, -1.0]),
        "camera +Z (toward the viewer) {:?}",
        col(2)
    );
    assert!(
        close(col(0), [-1.0, 0.0, 0.0]),
        "camera +X (image right) {:?}",
        col(0)
    );
    assert_eq!(m[3], vec![0.0, 0.0, 0.0, 1.0]);
    for k in [
        "colour_space",
        "depth",
        "normals",
        "E",
        "identity",
        "surface_buffers",
        "var",
    ] {
        assert!(
            meta["conventions"][k].is_string(),
            "conventions.{k} missing"
        );
    }
    assert!(meta["samples_per_second"].as_f64().unwrap() > 0.0);
    assert_eq!(meta["spp_done"], spp);
    let _ = std::fs::remove_dir_all(&out);
}

/// `--no-x` writes the image alone.
#[test]
fn no_x_writes_no_buffers() {
    let out = temp_dir("nox");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box");
    run_render(&RenderJob {
        no_x: true,
        ..job(&scene, &out, 8, 8, 1)
    })
    .expect("render");
    assert!(out.join("beauty.exr").is_file());
    assert!(!out.join("x.exr").exists(), "--no-x wrote x.exr");
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("meta.json")).unwrap()).unwrap();
    assert_eq!(
        meta["channels"]["x.exr"].as_array().map(|a| a.len()),
        Some(0)
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// Miss values: a quad in front of a constant sky, seen with sky around it. Where no sample
/// hit (alpha = 0): D = dist = +inf, N = Nw = 0, material and light buffers 0 except Le = the
/// environment, ids 0. Where every sample hit: finite depth, unit normals, ids 1.
#[test]
fn miss_values_where_nothing_is_hit() {
    let dir = temp_dir("miss_scene");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("quad.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("scene.toml"),
        "name = \"miss\"\n[[camera]]\nname = \"main\"\norigin = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nyfov_deg = 50.0\nwidth = 16\nheight = 16\n\
         [[model]]\npath = \"quad.obj\"\nmaterial = \"grey\"\n[environment]\nconstant = [0.2, 0.3, 0.4]\n[[material]]\nname = \"grey\"\nalbedo = [0.5, 0.5, 0.5]\n",
    )
    .unwrap();
    let out = temp_dir("miss_out");
    run_render(&RenderJob {
        pixel_center: false,
        ..job(&dir, &out, 32, 32, 4)
    })
    .expect("render");
    let x = read_exr(&out.join("x.exr")).expect("read x.exr");
    let get = |n: &str| x.channel(n).unwrap_or_else(|| panic!("{n}"));
    let (mut misses, mut hits) = (0, 0);
    for i in 0..32 * 32 {
        let alpha = get("alpha.A")[i];
        if alpha == 0.0 {
            misses += 1;
            assert_eq!(get("D.Z")[i], f32::INFINITY, "D at a miss");
            assert_eq!(get("dist.Z")[i], f32::INFINITY, "dist at a miss");
            assert_eq!(get("object_id.I")[i], 0.0);
            assert_eq!(get("material_id.I")[i], 0.0);
            for (n, want) in [("Le.R", 0.2f32), ("Le.G", 0.3), ("Le.B", 0.4)] {
                assert!(
                    (get(n)[i] - want).abs() < 1e-6,
                    "{n} at a miss = {} (environment {want})",
                    get(n)[i]
                );
            }
            for n in [
                "N.X", "N.Y", "N.Z", "Nw.X", "Nw.Y", "Nw.Z", "A.R", "R.Y", "M.Y", "T.Y", "ks.Y",
                "E.G", "S1.G", "S2.G", "Q.G", "B.G",
            ] {
                assert_eq!(get(n)[i], 0.0, "{n} at a miss");
            }
        } else if alpha == 1.0 {
            hits += 1;
            assert!(
                get("D.Z")[i].is_finite() && get("D.Z")[i] > 3.9 && get("D.Z")[i] < 4.1,
                "D = {}",
                get("D.Z")[i]
            );
            assert!(
                (get("N.Z")[i] - 1.0).abs() < 1e-5,
                "N faces the camera (+Z)"
            );
            assert!((get("Nw.Z")[i] - 1.0).abs() < 1e-5, "Nw = +z");
            assert_eq!(get("object_id.I")[i], 1.0);
            assert!((get("A.G")[i] - 0.5).abs() < 1e-6);
        }
    }
    eprintln!("miss scene: {misses} pixels with alpha 0, {hits} with alpha 1");
    assert!(misses > 100 && hits > 100, "misses {misses} hits {hits}");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&dir);
}
