//! An interrupted render loses nothing: Ctrl-C (SIGINT) saves a checkpoint and exits 130,
//! `--resume` continues it, and the result equals an uninterrupted render bit for bit.
//! Also: bad command-line input is an error with a message, never a panic.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn epbr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epbr"))
}

fn render_args(out: &Path, spp: u32) -> Vec<String> {
    [
        "render",
        "scenes/cornell-box",
        "--width",
        "96",
        "--height",
        "96",
        "--max-depth",
        "6",
        "--threads",
        "2",
        "-q",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        "--spp".into(),
        spp.to_string(),
        "--out".into(),
        out.display().to_string(),
    ])
    .collect()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Start a render of `spp` into `out`, and interrupt it with `signal` ("INT", "TERM") once a
/// checkpoint exists.
fn render_and_interrupt(
    out: &Path,
    spp: u32,
    extra: &[&str],
    signal: &str,
) -> std::process::ExitStatus {
    let mut child = epbr()
        .args(render_args(out, spp))
        .args(extra)
        .arg("--checkpoint-seconds")
        .arg("0.1")
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join("checkpoint.bin").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint appeared"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("render finished before it could be interrupted: {status}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    child.wait().unwrap()
}

#[test]
fn interrupted_render_resumes_to_the_same_image() {
    // With the buffers (their sums are in the checkpoint) and without (they are not), and
    // with the wavefront integrator.
    for extra in [&[][..], &["--no-x"][..], &["--integrator", "wavefront"][..]] {
        let tmp = std::env::temp_dir().join(format!(
            "epbr_resume_{}_{}",
            std::process::id(),
            extra.len()
        ));
        let _ = std::fs::remove_dir_all(&tmp);
        let (full, part) = (tmp.join("full"), tmp.join("part"));
        let spp = 400;
        let ok = epbr()
            .args(render_args(&full, spp))
            .args(extra)
            .status()
            .unwrap();
        assert!(ok.success());

        let status = render_and_interrupt(&part, spp, extra, "INT");
        assert_eq!(status.code(), Some(130), "interrupted render exits 130");
        assert!(part.join("checkpoint.bin").exists());
        let meta: serde_json::Value =
            serde_json::from_slice(&read(&part.join("meta.json"))).unwrap();
        let done = meta["spp_done"].as_u64().unwrap();
        assert!(done > 0 && done < spp as u64, "interrupted at {done} spp");
        assert_eq!(meta["complete"], false);
        assert!(
            meta["intermediate_writes"]["count"].as_u64().unwrap() >= 1,
            "the periodic writes are counted: {}",
            meta["intermediate_writes"]
        );

        // Resume to the end: identical to the uninterrupted render.
        let ok = epbr()
            .args(render_args(&part, spp))
            .args(extra)
            .arg("--resume")
            .status()
            .unwrap();
        assert!(ok.success());
        assert!(
            !part.join("checkpoint.bin").exists(),
            "checkpoint removed when complete"
        );
        assert!(
            read(&part.join("beauty.exr")) == read(&full.join("beauty.exr")),
            "resumed beauty differs {extra:?}"
        );
        if !extra.contains(&"--no-x") {
            assert!(
                read(&part.join("x.exr")) == read(&full.join("x.exr")),
                "resumed buffers differ"
            );
        } else {
            assert!(!part.join("x.exr").exists());
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
}

#[test]
fn resume_refuses_a_checkpoint_of_other_settings() {
    let tmp = std::env::temp_dir().join(format!("epbr_resume_other_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    assert_eq!(
        render_and_interrupt(&tmp, 4000, &[], "TERM").code(),
        Some(130)
    );
    let out = epbr()
        .args(render_args(&tmp, 4000))
        .args(["--seed", "7", "--resume"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("checkpoint.bin") && err.contains("other settings"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn bad_command_lines_are_errors_not_panics() {
    let tmp = std::env::temp_dir().join(format!("epbr_badcli_{}", std::process::id()));
    let mut cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "render",
                "scenes/cornell-box",
                "--width",
                "100000",
                "--height",
                "100000",
            ],
            "out of range",
        ),
        (
            vec!["render", "scenes/cornell-box", "--width", "0"],
            "out of range",
        ),
        (
            vec!["render", "scenes/cornell-box", "--spp", "0"],
            "out of range",
        ),
        (
            vec!["render", "scenes/cornell-box", "--camera", "nope"],
            "no camera named",
        ),
        (vec!["render", "does/not/exist.gltf"], "does/not/exist.gltf"),
    ];
    if !cfg!(feature = "embree") {
        cases.push((
            vec!["render", "scenes/cornell-box", "--accel", "embree"],
            "--features embree",
        ));
    }
    for (args, needle) in cases {
        let out = epbr().args(&args).arg("--out").arg(&tmp).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn image_is_bit_identical_for_any_thread_count() {
    let tmp = std::env::temp_dir().join(format!("epbr_threads_{}", std::process::id()));
    for integrator in ["path", "wavefront"] {
        let mut images = Vec::new();
        for threads in ["1", "2", "3"] {
            let out = tmp.join(integrator).join(threads);
            let mut args = render_args(&out, 8);
            let i = args.iter().position(|a| a == "--threads").unwrap();
            args[i + 1] = threads.to_string();
            args.extend(["--integrator".to_string(), integrator.to_string()]);
            assert!(epbr().args(&args).status().unwrap().success());
            images.push((read(&out.join("beauty.exr")), read(&out.join("x.exr"))));
        }
        assert!(
            images.windows(2).all(|w| w[0] == w[1]),
            "{integrator}: images differ between thread counts"
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn resume_skips_views_already_complete() {
    let tmp = std::env::temp_dir().join(format!("epbr_resume_views_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let args = |out: &Path| {
        let mut a: Vec<String> = [
            "render",
            "scenes/material-spheres",
            "--camera",
            "all",
            "--spp",
            "2",
            "--width",
            "32",
            "--height",
            "32",
            "--threads",
            "2",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(["--out".to_string(), out.display().to_string()]);
        a
    };
    assert!(
        epbr()
            .args(args(&tmp))
            .arg("-q")
            .status()
            .unwrap()
            .success()
    );
    let before = read(&tmp.join("front/beauty.exr"));
    let stamp = std::fs::metadata(tmp.join("front/meta.json"))
        .unwrap()
        .modified()
        .unwrap();
    let out = epbr().args(args(&tmp)).arg("--resume").output().unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("front: already complete") && err.contains("low: already complete"),
        "{err}"
    );
    assert_eq!(
        std::fs::metadata(tmp.join("front/meta.json"))
            .unwrap()
            .modified()
            .unwrap(),
        stamp
    );
    assert!(read(&tmp.join("front/beauty.exr")) == before);
    // Other settings are rendered anew.
    let out = epbr()
        .args(args(&tmp))
        .args(["--seed", "5", "--resume", "-q"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(
        read(&tmp.join("front/beauty.exr")) != before,
        "a new seed must re-render"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}
