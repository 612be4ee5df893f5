//! `epbr dataset run/merge`: three shard processes give the same dataset as one process
//! (images bit-identical, metadata equal but for the timing fields); `--view N` reproduces a
//! view alone; reruns skip complete views and re-render damaged ones; a run killed with
//! SIGKILL leaves nothing that looks complete and is not, and its rerun finishes to the same
//! files; bad jobs are errors that write no view; the contact sheet passes the page test in
//! headless Chromium.

mod support;

use epbr::dataset::runner::TIMING_FIELDS;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use support::tools;

fn epbr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epbr"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("epbr_dataset_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A small job: the Cornell box with its camera and the kitchen with sampled cameras, every
/// variation on.
fn small_job(dir: &Path, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "small"
seed = 11
[render]
width = 40
height = 24
max_depth = 4
[budget]
spp = 3
[cameras]
mode = "sample"
yfov_deg = [50.0, 70.0]
[lighting]
env_rotation_deg = [0.0, 360.0]
light_power = [0.5, 1.5]
light_temperature_k = [3000.0, 6500.0]
[materials]
albedo_scale = [0.8, 1.2]
roughness_offset = [-0.1, 0.1]
glass = {{ materials = ["cabinet_paint"], probability = 0.5 }}
mirror = {{ materials = ["wall_paint"], probability = 0.3 }}
{extra}
[[scene]]
path = "{cbox}"
views = 2
split = "val"
cameras = {{ mode = "scene" }}
[[scene]]
path = "{kitchen}"
views = 4
split = "train"
"#,
        cbox = scenes().join("cornell-box").display(),
        kitchen = scenes().join("kitchen").display(),
    );
    let p = dir.join("job.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(job: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    epbr()
        .args(["dataset", "run"])
        .arg(job)
        .arg("--out")
        .arg(out)
        .args(["--threads", "2", "-q", "--checkpoint-seconds", "1000"])
        .args(extra)
        .output()
        .unwrap()
}

fn ok(o: std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "epbr failed: {err}");
    err
}

fn merge(out: &Path) {
    ok(epbr().args(["dataset", "merge"]).arg(out).output().unwrap());
}

fn meta(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("meta.json")).unwrap()).unwrap()
}

fn without_timing(mut m: Value) -> Value {
    for k in TIMING_FIELDS {
        m.as_object_mut().unwrap().remove(k);
    }
    m
}

/// Every file of every view, and the merged files, are the same in two datasets (meta.json
/// except its timing fields).
fn assert_same_dataset(a: &Path, b: &Path, views: u32) {
    for v in 0..views {
        let (da, db) = (
            a.join(format!("views/{v:06}")),
            b.join(format!("views/{v:06}")),
        );
        let files = epbr::dataset::layout::view_files(&da).unwrap();
        assert_eq!(
            files,
            epbr::dataset::layout::view_files(&db).unwrap(),
            "view {v}"
        );
        for f in &files {
            assert!(
                std::fs::read(da.join(f)).unwrap() == std::fs::read(db.join(f)).unwrap(),
                "view {v}: {f} differs"
            );
        }
        assert_eq!(
            without_timing(meta(&da)),
            without_timing(meta(&db)),
            "view {v} meta.json"
        );
    }
    for f in ["manifest.jsonl", "dataset.json", "index.html"] {
        assert_eq!(
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn three_shards_equal_one_run_and_a_view_alone_equals_its_run() {
    let dir = temp("shards");
    let job = small_job(&dir, "");
    let (one, three, alone) = (dir.join("one"), dir.join("three"), dir.join("alone"));
    ok(run(&job, &one, &[]));
    merge(&one);
    // Three shard processes at once, one thread each.
    let children: Vec<_> = (0..3)
        .map(|k| {
            epbr()
                .args(["dataset", "run"])
                .arg(&job)
                .arg("--out")
                .arg(&three)
                .args(["--threads", "1", "-q", "--shard", &format!("{k}/3")])
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        ok(c.wait_with_output().unwrap());
    }
    for k in 0..3 {
        let m =
            std::fs::read_to_string(three.join(format!("manifests/shard-{k}-of-3.jsonl"))).unwrap();
        assert_eq!(m.lines().count(), 2, "shard {k} manifest: {m}");
    }
    merge(&three);
    assert_same_dataset(&one, &three, 6);

    // The merged metadata says what it should.
    let ds: Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("dataset.json")).unwrap()).unwrap();
    assert_eq!(ds["views"], 6);
    assert!(ds["channels"]["x.exr"].as_array().unwrap().len() > 40);
    assert_eq!(
        ds["timing_fields"].as_array().unwrap().len(),
        TIMING_FIELDS.len()
    );
    let m = meta(&one.join("views/000003"));
    let d = &m["dataset"];
    assert_eq!(d["view"], 3);
    assert_eq!(d["budget"]["stopped_by"], "spp");
    assert!(
        d["camera"]["attempts"].as_u64().unwrap() >= 1,
        "a sampled camera: {}",
        d["camera"]
    );
    assert!(m["exposure"]["scale"].as_f64().unwrap() > 0.0);
    assert_eq!(m["complete"], true);
    assert!(d["variation"]["env_rotation_deg"].as_f64().is_some());
    assert!(!d["variation"]["materials"].as_array().unwrap().is_empty());
    // Different views differ (cameras and seeds).
    assert!(
        std::fs::read(one.join("views/000002/beauty.exr")).unwrap()
            != std::fs::read(one.join("views/000003/beauty.exr")).unwrap()
    );

    // --view N alone makes the same files.
    ok(run(&job, &alone, &["--view", "4"]));
    let (a, b) = (one.join("views/000004"), alone.join("views/000004"));
    for f in epbr::dataset::layout::view_files(&a).unwrap() {
        assert!(
            std::fs::read(a.join(&f)).unwrap() == std::fs::read(b.join(&f)).unwrap(),
            "{f}"
        );
    }
    assert!(!alone.join("views/000003").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reruns_skip_complete_views_and_redo_damaged_ones() {
    let dir = temp("rerun");
    let job = small_job(&dir, "");
    let out = dir.join("out");
    ok(run(&job, &out, &[]));
    let stamp = |v: u32| {
        std::fs::metadata(out.join(format!("views/{v:06}/meta.json")))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = (0..6).map(stamp).collect();
    let x = out.join("views/000001/x.exr");
    let good = std::fs::read(&x).unwrap();
    std::fs::write(&x, &good[..good.len() / 2]).unwrap();
    let o = run(&job, &out, &[]);
    ok(o);
    for v in [0, 2, 3, 4, 5] {
        assert_eq!(stamp(v), before[v as usize], "view {v} was rendered again");
    }
    assert_ne!(
        stamp(1),
        before[1],
        "the damaged view was not rendered again"
    );
    assert!(
        std::fs::read(&x).unwrap() == good,
        "the re-rendered view differs"
    );
    // Another override is another dataset: every view is rendered again.
    ok(run(&job, &out, &["--spp", "2"]));
    assert_ne!(stamp(0), before[0]);
    assert_eq!(meta(&out.join("views/000000"))["spp_done"], 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigkill_leaves_nothing_that_looks_complete_and_the_rerun_finishes() {
    let dir = temp("kill");
    let job_text = format!(
        "name = \"kill\"\nseed = 3\n[render]\nwidth = 96\nheight = 64\nmax_depth = 4\n[budget]\nspp = 400\n[[scene]]\npath = \"{}\"\nviews = 2\n",
        scenes().join("cornell-box").display()
    );
    let job = dir.join("job.toml");
    std::fs::write(&job, job_text).unwrap();
    let (full, part) = (dir.join("full"), dir.join("part"));
    ok(run(&job, &full, &[]));
    let mut child = epbr()
        .args(["dataset", "run"])
        .arg(&job)
        .arg("--out")
        .arg(&part)
        .args(["--threads", "2", "-q", "--checkpoint-seconds", "0.1"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let ckpt = part.join("views/000000.inflight/checkpoint.bin");
    while !ckpt.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint appeared"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before the kill"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    // Nothing looks complete that is not: a view folder either passes the full check or has
    // no meta.json saying complete.
    for v in 0..2u32 {
        let d = part.join(format!("views/{v:06}"));
        if let Ok(b) = std::fs::read(d.join("meta.json")) {
            let m: Value = serde_json::from_slice(&b).unwrap();
            if m["complete"] == true {
                let fp = m["dataset"]["fingerprint"].as_str().unwrap();
                assert_eq!(epbr::dataset::layout::incomplete(&d, fp), None, "view {v}");
            }
        }
    }
    assert!(part.join("views/000000.inflight").exists());
    ok(run(&job, &part, &[]));
    assert!(
        !part.join("views/000000.inflight").exists(),
        "in-flight folder left"
    );
    let m = meta(&part.join("views/000000"));
    assert!(
        m["resumed_from_spp"].as_u64().unwrap() > 0,
        "the rerun did not resume from the checkpoint: {}",
        m["resumed_from_spp"]
    );
    merge(&full);
    merge(&part);
    assert_same_dataset(&full, &part, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn target_noise_stops_a_view_or_its_cap_does_and_meta_says_which() {
    let dir = temp("noise");
    let write_job = |name: &str, target: f64| {
        let job = dir.join(format!("{name}.toml"));
        std::fs::write(
            &job,
            format!(
                "name = \"{name}\"\nseed = 3\n[render]\nwidth = 24\nheight = 24\nmax_depth = 3\n[budget]\ntarget_noise = {target}\nmin_spp = 4\nmax_spp = 96\n[[scene]]\npath = \"{}\"\nviews = 1\n",
                scenes().join("cornell-box").display()
            ),
        )
        .unwrap();
        job
    };
    // The issue's measure recomputed from the files: sqrt(mean(var / (mean^2 + 0.01))) over
    // pixels and colour channels, var = x.exr's variance of the pixel mean.
    let measured = |view: &Path| {
        let b = epbr::imageio::exr::read_exr(&view.join("beauty.exr")).unwrap();
        let x = epbr::imageio::exr::read_exr(&view.join("x.exr")).unwrap();
        let mut sum = 0.0f64;
        let mut n = 0usize;
        for (c, v) in [("R", "var.R"), ("G", "var.G"), ("B", "var.B")] {
            let (m, v) = (b.channel(c).unwrap(), x.channel(v).unwrap());
            for (m, v) in m.iter().zip(v) {
                sum += *v as f64 / ((*m as f64).powi(2) + 0.01);
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    };
    // A target the box reaches early (its noise at 4 spp is about 0.3 at 24x24).
    let out = dir.join("reached");
    ok(run(&write_job("reached", 0.15), &out, &[]));
    let v = out.join("views/000000");
    let m = meta(&v);
    let b = &m["dataset"]["budget"];
    assert_eq!(b["stopped_by"], "target_noise", "{b}");
    let (noise, spp) = (
        b["noise"].as_f64().unwrap(),
        m["spp_done"].as_u64().unwrap(),
    );
    assert!(
        noise <= 0.15 && spp >= 4 && spp < 96,
        "noise {noise} at {spp} spp"
    );
    let files = measured(&v);
    assert!(
        (files - noise).abs() <= 1e-4 * noise,
        "meta.json says {noise}, the files give {files}"
    );
    // A target it cannot reach within the cap.
    let out = dir.join("capped");
    ok(run(&write_job("capped", 1e-4), &out, &[]));
    let v = out.join("views/000000");
    let m = meta(&v);
    let b = &m["dataset"]["budget"];
    assert_eq!(b["stopped_by"], "max_spp", "{b}");
    assert_eq!(m["spp_done"].as_u64(), Some(96));
    let noise = b["noise"].as_f64().unwrap();
    assert!(noise > 1e-4 && (measured(&v) - noise).abs() <= 1e-4 * noise);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_sizes_draw_one_size_per_view() {
    let dir = temp("sizes");
    let sizes = [[16u32, 12u32], [20, 10], [12, 12]];
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        format!(
            "name = \"sizes\"\nseed = 5\n[render]\nsizes = [[16, 12], [20, 10], [12, 12]]\nmax_depth = 2\n[budget]\nspp = 1\n[[scene]]\npath = \"{}\"\nviews = 9\n",
            scenes().join("cornell-box").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    ok(run(&job, &out, &[]));
    let mut seen = std::collections::BTreeSet::new();
    for v in 0..9 {
        let m = meta(&out.join(format!("views/{v:06}")));
        let got = [
            m["settings"]["width"].as_u64().unwrap() as u32,
            m["settings"]["height"].as_u64().unwrap() as u32,
        ];
        assert!(sizes.contains(&got), "view {v}: {got:?}");
        seen.insert(got);
    }
    // Nine draws from three sizes: all three appear unless the draw is broken (p = 0.08
    // for a fair draw to miss one; the seed is fixed, so this is deterministic).
    assert!(seen.len() >= 2, "every view drew the same size: {seen:?}");
    // --width/--height still override the list.
    let small = dir.join("small");
    ok(run(
        &job,
        &small,
        &["--view", "0", "--width", "8", "--height", "6"],
    ));
    let m = meta(&small.join("views/000000"));
    assert_eq!(
        (
            m["settings"]["width"].as_u64(),
            m["settings"]["height"].as_u64()
        ),
        (Some(8), Some(6))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_jobs_are_errors_that_write_no_view() {
    let dir = temp("bad");
    let cbox = scenes().join("cornell-box");
    let base = |body: &str| {
        format!(
            "name = \"bad\"\n{body}\n[[scene]]\npath = \"{}\"\nviews = 2\n",
            cbox.display()
        )
    };
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        (base("colour = 3"), vec![], "unknown field `colour`"),
        (
            base("[lighting]\nenv_intensity = [2.0, 1.0]"),
            vec![],
            "is empty",
        ),
        (
            "name = \"bad\"\n[[scene]]\npath = \"nowhere/at/all\"\nviews = 1\n".to_string(),
            vec![],
            "does not exist",
        ),
        (
            base("[cameras]\nmode = \"sample\"\nmin_clearance = 1e6\nmax_attempts = 20"),
            vec![],
            "no camera fits",
        ),
        (
            base("[render]\nsizes = []"),
            vec![],
            "`render.sizes` is empty",
        ),
        (
            base("[render]\nwidth = 8\nsizes = [[8, 8]]"),
            vec![],
            "exclude each other",
        ),
        (base("[render]\nsizes = [[8, 0]]"), vec![], "1..=16384"),
        (base(""), vec!["--shard", "4/3"], "--shard `4/3`"),
        (base(""), vec!["--view", "7"], "--view 7"),
    ];
    for (i, (text, extra, needle)) in cases.iter().enumerate() {
        let job = dir.join(format!("job{i}.toml"));
        std::fs::write(&job, text).unwrap();
        let out = dir.join(format!("out{i}"));
        let o = run(&job, &out, extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "case {i}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "case {i}: {err}"
        );
        if needle != &"does not exist" {
            assert!(
                err.contains("job") || err.contains("--"),
                "case {i} names the file: {err}"
            );
        }
        let views = out.join("views");
        let any_meta = std::fs::read_dir(&views)
            .map(|r| r.flatten().any(|e| e.path().join("meta.json").exists()))
            .unwrap_or(false);
        assert!(!any_meta, "case {i} wrote a view");
    }
    // Merging an unfinished dataset is an error listing what is missing.
    let o = epbr()
        .args(["dataset", "merge"])
        .arg(dir.join("out0"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn contact_sheet_and_python_loader() {
    let dir = tools::artifacts_dir("dataset");
    let job = small_job(&dir, "");
    let out = dir.join("sheet");
    let _ = std::fs::remove_dir_all(&out);
    ok(run(&job, &out, &[]));
    merge(&out);
    // 6 views x (exposed image + 4 buffers), in headless Chromium.
    tools::assert_page_ok(&out.join("index.html"), "dataset/contact_sheet", 30);

    // The Python example loads a view into numpy arrays with OpenImageIO, and its dataset
    // class works without torch.
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python");
    let code = format!(
        r#"
import sys
sys.path.insert(0, {examples:?})
import epbr_dataset as e
ds = e.EpbrDataset(sys.argv[1])
assert len(ds) == 6, len(ds)
it = ds[3]
b = it["beauty"]
assert b.shape == (24, 40, 3) and str(b.dtype) == "float32", (b.shape, b.dtype)
assert it["x"]["N"].shape == (24, 40, 3) and it["x"]["D"].shape == (24, 40)
assert str(it["ids"]["object_id"].dtype) == "uint32"
assert it["ldr"].shape == (24, 40, 3)
assert it["meta"]["dataset"]["view"] == 3 and it["view"] == 3
train = e.EpbrDataset(sys.argv[1], split="train", groups=["A"])
assert all(v["split"] == "train" for v in train.views)
assert set(train[0]["x"]) == {{"A"}} and "object_id" in train[0]["ids"]
assert "torch" not in sys.modules
print(repr(float(b.astype("float64").sum())), int(it["ids"]["object_id"].max()), repr(float(it["x"]["D"][5, 7])))
"#
    );
    let printed = tools::run_python(&code, &[out.as_os_str()]);
    let mut words = printed.split_whitespace();
    let py_sum: f64 = words.next().unwrap().parse().unwrap();
    let py_ids: u32 = words.next().unwrap().parse().unwrap();
    let py_depth: f64 = words.next().unwrap().parse().unwrap();
    // The same numbers read by epbr's own reader.
    let v = out.join("views/000003");
    let beauty = epbr::imageio::exr::read_exr(&v.join("beauty.exr")).unwrap();
    let sum: f64 = ["R", "G", "B"]
        .iter()
        .flat_map(|c| beauty.channel(c).unwrap().iter())
        .map(|&x| x as f64)
        .sum();
    let x = epbr::imageio::exr::read_exr(&v.join("x.exr")).unwrap();
    let ids = x
        .channel("object_id.I")
        .unwrap()
        .iter()
        .fold(0.0f32, |a, &b| a.max(b)) as u32;
    let depth = x.channel("D.Z").unwrap()[5 * 40 + 7] as f64;
    assert!(
        (py_sum - sum).abs() <= 1e-9 * sum.abs().max(1.0),
        "{py_sum} vs {sum}"
    );
    assert_eq!(py_ids, ids);
    assert!(py_depth == depth || (py_depth.is_infinite() && depth.is_infinite()));
}
