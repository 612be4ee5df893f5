//! `epbr compose` on bad input (missing channels, NaN, infinities, mismatched sizes, a PNG
//! where HDR is needed, unknown names, edits a mode cannot honour): a clear error naming the
//! file, channel or edit, a non-zero exit and no output file; and buffers from elsewhere (a
//! folder of separate images and a mapping file), with its defaults and warnings.

use epbr::app::render_job::{RenderJob, run_render};
use epbr::imageio::exr::{ExrImage, read_exr, write_exr};
use epbr::imageio::{Channel, ChannelData};
use epbr::render::XExtra;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn tmp(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("compose_input")
        .join(tag);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One render of the material-spheres scene (sky around it, glass, metals), with Lm.
fn render_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = tmp("render");
        run_render(&RenderJob {
            scene: Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/material-spheres"),
            spp: Some(4),
            width: Some(48),
            height: Some(32),
            max_depth: Some(4),
            out: Some(out.clone()),
            checkpoint_seconds: 1e6,
            quiet: true,
            x_extra: vec![XExtra::Mirror],
            ..Default::default()
        })
        .expect("render");
        out
    })
}

/// A copy of the render folder with x.exr changed by `edit`.
fn variant(tag: &str, edit: impl FnOnce(&mut ExrImage)) -> PathBuf {
    let src = render_dir();
    let dir = tmp(tag);
    for f in ["meta.json", "beauty.exr"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let mut x = read_exr(&src.join("x.exr")).unwrap();
    edit(&mut x);
    let channels: Vec<Channel> = x
        .channels
        .iter()
        .map(|(n, v)| Channel {
            name: n.clone(),
            data: if n.ends_with(".I") {
                ChannelData::U32(v.iter().map(|&f| f as u32).collect())
            } else {
                ChannelData::F32(v.clone())
            },
        })
        .collect();
    write_exr(
        &dir.join("x.exr"),
        x.width as u32,
        x.height as u32,
        &channels,
    )
    .unwrap();
    dir
}

fn set(x: &mut ExrImage, name: &str, i: usize, v: f32) {
    x.channels.iter_mut().find(|(n, _)| n == name).unwrap().1[i] = v;
}

fn run(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_epbr"))
        .arg("compose")
        .args(args)
        .output()
        .expect("run epbr");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

/// The command fails, its message contains every `needles`, and `out` was not written.
fn fails(dir: &Path, extra: &[&str], needles: &[&str]) {
    let out = dir.join("out.exr");
    let mut args = vec![dir.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (ok, err) = run(&args);
    assert!(!ok, "{args:?} succeeded");
    for n in needles {
        assert!(
            err.contains(n),
            "{args:?}: the error does not say `{n}`: {err}"
        );
    }
    assert!(!err.contains("panicked"), "{err}");
    for ext in ["exr", "png", "json"] {
        assert!(
            !out.with_extension(ext).exists(),
            "{args:?} wrote out.{ext}"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    eprintln!("{extra:?}: {}", err.trim());
}

#[test]
fn missing_channels_are_named() {
    let dir = variant("missing", |x| {
        x.channels.retain(|(n, _)| !n.starts_with("S1."))
    });
    fails(&dir, &["--mode", "exact"], &["x.exr", "S1"]);
    // Screen-space mode does not need S1.
    let (ok, err) = run(&[
        dir.to_str().unwrap(),
        "--mode",
        "screen-space",
        "--out",
        dir.join("ss.exr").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let dir = variant("missing-layers", |x| {
        x.channels.retain(|(n, _)| !n.starts_with("Ls."))
    });
    fails(&dir, &["--mode", "layers"], &["Ls"]);
    let dir = variant("missing-lm", |x| {
        x.channels.retain(|(n, _)| !n.starts_with("Lm."))
    });
    fails(
        &dir,
        &["--mode", "screen-space", "--oracle"],
        &["Lm", "--x-extra mirror"],
    );
}

#[test]
fn nan_and_infinities_are_errors_except_depth_on_the_background() {
    let (w, i) = (48usize, 48 * 10 + 20);
    let dir = variant("nan", |x| set(x, "A.G", i, f32::NAN));
    fails(
        &dir,
        &["--mode", "exact"],
        &["x.exr", "A.G", "NaN", "(20, 10)"],
    );
    let dir = variant("inf", |x| set(x, "E.R", i, f32::INFINITY));
    fails(&dir, &["--mode", "screen-space"], &["E.R", "inf"]);
    // D = +inf on a pixel something was hit: an error; on the background it is the miss value.
    let x = read_exr(&render_dir().join("x.exr")).unwrap();
    let alpha = x.channel("alpha.A").unwrap();
    let hit = alpha.iter().position(|&a| a > 0.0).unwrap();
    assert!(
        alpha.iter().any(|&a| a == 0.0),
        "the test render has no background"
    );
    let dir = variant("inf-depth", |x| set(x, "D.Z", hit, f32::INFINITY));
    fails(&dir, &["--mode", "screen-space"], &["D.Z", "background"]);
    let _ = w;
    let dir = variant("nan-beauty", |_| {});
    let mut b = read_exr(&dir.join("beauty.exr")).unwrap();
    b.channels[0].1[3] = f32::NAN;
    let ch: Vec<Channel> = b
        .channels
        .iter()
        .map(|(n, v)| Channel::f32(n, v.clone()))
        .collect();
    write_exr(&dir.join("beauty.exr"), 48, 32, &ch).unwrap();
    fails(
        &dir,
        &["--mode", "screen-space", "--ssr-source", "beauty"],
        &["beauty.exr", "NaN"],
    );
    // A beauty.exr of another size than x.exr: both files and sizes are named.
    let small: Vec<Channel> = ["R", "G", "B"]
        .iter()
        .map(|n| Channel::f32(n, vec![0.5; 24 * 16]))
        .collect();
    write_exr(&dir.join("beauty.exr"), 24, 16, &small).unwrap();
    fails(
        &dir,
        &["--mode", "screen-space", "--ssr-source", "beauty"],
        &["beauty.exr is 24x16", "x.exr is 48x32"],
    );
}

#[test]
fn edits_are_checked_against_names_and_modes() {
    let dir = variant("edits", |_| {});
    fails(
        &dir,
        &["--edit", "material=NoSuchThing:albedo=1"],
        &["unknown material name `NoSuchThing`", "the materials are"],
    );
    fails(
        &dir,
        &["--edit", "material=999:albedo=1"],
        &["no material with id 999"],
    );
    fails(
        &dir,
        &["--edit", "material=1:gloss=1"],
        &["unknown parameter `gloss`"],
    );
    fails(
        &dir,
        &["--edit", "material=1:albedo=1,2"],
        &["albedo takes 1 or 3 values"],
    );
    fails(
        &dir,
        &["--edit", "material=1:roughness=0.1"],
        &["--mode exact", "use --mode screen-space"],
    );
    fails(
        &dir,
        &["--mode", "layers", "--edit", "material=1:roughness=0.1"],
        &["--mode layers", "screen-space"],
    );
    // Transparency on opaque pixels needs Q and B: only screen-space can.
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("meta.json")).unwrap()).unwrap();
    let x = read_exr(&dir.join("x.exr")).unwrap();
    let (t, mid) = (
        x.channel("T.Y").unwrap(),
        x.channel("material_id.I").unwrap(),
    );
    let opaque = (0..t.len()).find(|&i| t[i] == 0.0 && mid[i] > 0.0).unwrap();
    let id = mid[opaque] as u64;
    let name = meta["materials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"] == id)
        .unwrap()["name"]
        .as_str()
        .unwrap()
        .to_string();
    let spec = format!("material={name}:transparency=1");
    fails(&dir, &["--edit", &spec], &["opaque", "screen-space"]);
    fails(
        &dir,
        &["--mode", "layers", "--edit", &spec],
        &["opaque", "--mode layers", "screen-space"],
    );
    // Scaling T where it is 0 changes nothing, so exact mode takes it.
    let (ok, err) = run(&[
        dir.to_str().unwrap(),
        "--edit",
        &format!("material={name}:transparency*=0.5"),
        "--out",
        dir.join("scaled.exr").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let out = dir.join("glass.exr");
    let (ok, err) = run(&[
        dir.to_str().unwrap(),
        "--mode",
        "screen-space",
        "--edit",
        &spec,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok && out.is_file(), "{err}");
    fails(&dir, &["--oracle"], &["--oracle", "--mode screen-space"]);
    let (ok, err) = run(&[
        dir.to_str().unwrap(),
        "--out",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains(".exr") && !dir.join("x.png").exists(),
        "{err}"
    );
    fails(&tmp("empty"), &[], &["neither x.exr", "compose.toml"]);
}

fn write_png(path: &Path, w: u32, h: u32, rgb: &[f32], srgb: bool) {
    let px: Vec<u8> = rgb
        .iter()
        .map(|&v| {
            let v = if srgb {
                epbr::math::color::linear_to_srgb(v)
            } else {
                v.clamp(0.0, 1.0)
            };
            (v * 255.0 + 0.5) as u8
        })
        .collect();
    image::save_buffer(path, &px, w, h, image::ColorType::Rgb8).unwrap();
}

/// A folder of separate images, as a network would write them: each buffer of the render in
/// its own EXR, the albedo as an sRGB PNG, the roughness and metallic in the red and green of
/// one PNG, no T, ior or ks (defaults, with warnings). The composition is the render folder's
/// up to the 8-bit quantisation of A, R and M.
#[test]
fn a_mapping_folder_composes_like_the_render_folder() {
    let src = render_dir();
    let x = read_exr(&src.join("x.exr")).unwrap();
    let (w, h) = (x.width, x.height);
    let dir = tmp("mapping");
    let c = |n: &str| x.channel(n).unwrap().to_vec();
    for (file, names, out_names) in [
        ("normal.exr", ["N.X", "N.Y", "N.Z"], ["X", "Y", "Z"]),
        ("irradiance.exr", ["E.R", "E.G", "E.B"], ["R", "G", "B"]),
        ("emission.exr", ["Le.R", "Le.G", "Le.B"], ["R", "G", "B"]),
        ("background.exr", ["B.R", "B.G", "B.B"], ["R", "G", "B"]),
    ] {
        let ch: Vec<Channel> = names
            .iter()
            .zip(out_names)
            .map(|(n, o)| Channel::f32(o, c(n)))
            .collect();
        write_exr(&dir.join(file), w as u32, h as u32, &ch).unwrap();
    }
    write_exr(
        &dir.join("depth.exr"),
        w as u32,
        h as u32,
        &[Channel::f32("Z", c("D.Z"))],
    )
    .unwrap();
    let a: Vec<f32> = (0..w * h)
        .flat_map(|i| [c("A.R")[i], c("A.G")[i], c("A.B")[i]])
        .collect();
    write_png(&dir.join("albedo.png"), w as u32, h as u32, &a, true);
    let rm: Vec<f32> = (0..w * h)
        .flat_map(|i| [c("R.Y")[i], c("M.Y")[i], 0.0])
        .collect();
    write_png(&dir.join("material.png"), w as u32, h as u32, &rm, false);
    std::fs::copy(src.join("meta.json"), dir.join("unused-meta.json")).unwrap();
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(src.join("meta.json")).unwrap()).unwrap();
    let yfov = meta["camera"]["yfov_deg"].as_f64().unwrap();
    std::fs::write(
        dir.join("compose.toml"),
        format!(
            "[camera]\nyfov_deg = {yfov}\n\n[channels]\nA = \"albedo.png\"\nN = \"normal.exr\"\nD = \"depth.exr\"\nE = \"irradiance.exr\"\nLe = \"emission.exr\"\nB = \"background.exr\"\nR = {{ file = \"material.png\", component = 0 }}\nM = {{ file = \"material.png\", component = 1 }}\n"
        ),
    )
    .unwrap();
    let (ok, err) = run(&[dir.to_str().unwrap(), "--mode", "screen-space"]);
    assert!(ok, "{err}");
    for warned in ["no T buffer", "no ior buffer", "no ks buffer"] {
        assert!(err.contains(warned), "no warning `{warned}`: {err}");
    }
    // The same composition from the render folder, with T, ior, ks at the mapping's defaults
    // where the render agrees with them (opaque dielectric pixels) and A/R/M quantised alike.
    let (ok, err) = run(&[
        src.to_str().unwrap(),
        "--mode",
        "screen-space",
        "--out",
        dir.join("from-render.exr").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let read = |p: &Path| {
        let i = read_exr(p).unwrap();
        (0..w * h)
            .map(|k| i.channel("G").unwrap()[k])
            .collect::<Vec<f32>>()
    };
    let (m, r) = (
        read(&dir.join("composed-screen-space.exr")),
        read(&dir.join("from-render.exr")),
    );
    let (t, ior, ks) = (c("T.Y"), c("ior.Y"), c("ks.Y"));
    let (mut n, mut close) = (0, 0);
    for k in 0..w * h {
        if t[k] == 0.0 && (ior[k] - 1.5).abs() < 1e-6 && ks[k] == 1.0 {
            n += 1;
            close += ((m[k] - r[k]).abs() <= 0.03 * r[k].abs() + 1e-3) as usize;
        }
    }
    eprintln!("mapping vs render folder: {close} of {n} comparable pixels within 3 %");
    assert!(n > 200 && close as f64 >= 0.95 * n as f64, "{close} of {n}");

    // Mismatched sizes, a PNG depth, an irradiance PNG (accepted, with a warning).
    write_exr(
        &dir.join("small.exr"),
        8,
        8,
        &[Channel::f32("Z", vec![1.0; 64])],
    )
    .unwrap();
    let toml = std::fs::read_to_string(dir.join("compose.toml")).unwrap();
    std::fs::write(
        dir.join("compose.toml"),
        toml.replace("depth.exr", "small.exr"),
    )
    .unwrap();
    // The error names both buffers: the ill-sized one and the first one read (A, albedo.png).
    fails(
        &dir,
        &["--mode", "screen-space"],
        &[
            "small.exr",
            "D is 8x8",
            "A (",
            "albedo.png",
            &format!("{w}x{h}"),
        ],
    );
    write_png(
        &dir.join("depth.png"),
        w as u32,
        h as u32,
        &vec![0.5; 3 * w * h],
        false,
    );
    std::fs::write(
        dir.join("compose.toml"),
        toml.replace("depth.exr", "depth.png"),
    )
    .unwrap();
    fails(
        &dir,
        &["--mode", "screen-space"],
        &["depth.png", "HDR", "EXR"],
    );
    let e: Vec<f32> = (0..w * h)
        .flat_map(|i| [c("E.R")[i], c("E.G")[i], c("E.B")[i]])
        .collect();
    write_png(&dir.join("irradiance.png"), w as u32, h as u32, &e, true);
    std::fs::write(
        dir.join("compose.toml"),
        toml.replace("irradiance.exr", "irradiance.png"),
    )
    .unwrap();
    let (ok, err) = run(&[dir.to_str().unwrap(), "--mode", "screen-space"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("no absolute scale") && err.contains("--fit-scale"),
        "{err}"
    );
    std::fs::write(
        dir.join("compose.toml"),
        toml.replace("[channels]", "[channels]\nQ2 = \"x.exr\""),
    )
    .unwrap();
    fails(&dir, &["--mode", "screen-space"], &["unknown channel `Q2`"]);
    // No D, Le or B (a network that predicts only A, N, R, M, E): documented defaults with
    // warnings, and without D every reflection takes the fallback (nothing is marched).
    let bare: String = toml
        .lines()
        .filter(|l| !(l.starts_with("D =") || l.starts_with("Le =") || l.starts_with("B =")))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(
        !bare.contains("depth.exr") && bare.contains("albedo.png"),
        "{bare}"
    );
    std::fs::write(dir.join("compose.toml"), &bare).unwrap();
    let out = dir.join("no-depth.exr");
    let (ok, err) = run(&[
        dir.to_str().unwrap(),
        "--mode",
        "screen-space",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for warned in [
        "no D buffer: no screen-space reflections",
        "fallback",
        "no Le buffer",
        "no B buffer",
        "no T buffer",
    ] {
        assert!(err.contains(warned), "no warning `{warned}`: {err}");
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.with_extension("json")).unwrap()).unwrap();
    let r = &j["outcome"]["reflections"];
    let n = |k: &str| r[k].as_u64().unwrap();
    assert!(n("pixels") > 200, "{r}");
    assert_eq!((n("hits"), n("sky"), n("oracle")), (0, 0, 0), "{r}");
    assert_eq!(n("fallback") + n("filled"), n("pixels"), "{r}");
    assert!(
        j["outcome"]["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("no D buffer")),
        "the warnings are not in the JSON: {j}"
    );
    // Exact mode from the same folder needs the lobe integrals, which it does not have.
    fails(&dir, &["--mode", "exact"], &["S1", "--mode exact"]);
    std::fs::write(
        dir.join("compose.toml"),
        toml.replace("[camera]\nyfov_deg", "[camera]\nfov"),
    )
    .unwrap();
    fails(&dir, &["--mode", "screen-space"], &["compose.toml"]);
}
