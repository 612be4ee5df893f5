//! The external tools some tests drive: the project venv's Python (with numpy, OpenImageIO,
//! scikit-image, flip-evaluator, playwright), OpenImageIO's `oiiotool`, and headless Chromium
//! through `scripts/page_check.py`. `scripts/test.sh` installs all of them; a missing tool is a
//! test failure that says so (never a silent skip).

use std::path::{Path, PathBuf};
use std::process::Command;

const SETUP_HINT: &str = "run scripts/test.sh (the project's test command; it installs the \
                          test tools), or scripts/setup_python.sh test and scripts/setup_chromium.sh";

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where tests keep artefacts a person may want to look at (screenshots, reports):
/// `target/test-artifacts/NAME`, created.
pub fn artifacts_dir(name: &str) -> PathBuf {
    let d = root().join("target/test-artifacts").join(name);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("cannot create {}: {e}", d.display()));
    d
}

fn venv_tool(name: &str) -> PathBuf {
    let p = root().join(".venv/bin").join(name);
    if !p.exists() {
        panic!("{} is missing: {SETUP_HINT}", p.display());
    }
    p
}

/// The venv's Python interpreter.
pub fn python() -> PathBuf {
    venv_tool("python")
}

/// OpenImageIO's `oiiotool` (from the venv's openimageio wheel).
pub fn oiiotool() -> PathBuf {
    venv_tool("oiiotool")
}

/// Debian's Chromium (`$CHROMIUM`, else /usr/bin/chromium).
pub fn chromium() -> PathBuf {
    let p = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    if !p.exists() {
        panic!("Chromium is missing at {}: {SETUP_HINT}", p.display());
    }
    p
}

/// Run `program args`, and return its stdout; panic with its stderr when it fails.
pub fn run(program: &Path, args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e} ({SETUP_HINT})", program.display()));
    if !out.status.success() {
        panic!(
            "{} {:?} failed ({}):\n{}{}",
            program.display(),
            args,
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Run a Python program text with the venv's interpreter (`python -c CODE ARGS...`).
pub fn run_python(code: &str, args: &[&std::ffi::OsStr]) -> String {
    let mut all: Vec<&std::ffi::OsStr> = vec!["-c".as_ref(), code.as_ref()];
    all.extend_from_slice(args);
    run(&python(), &all)
}

/// What `scripts/page_check.py` found on a page.
pub struct PageCheck {
    /// The checks passed (exit status 0).
    pub ok: bool,
    /// Its failure lines and summary (stderr).
    pub report: String,
    /// The screenshot it kept.
    pub screenshot: PathBuf,
    /// Its JSON result.
    pub json: serde_json::Value,
}

/// Load `html` in headless Chromium with `scripts/page_check.py`, keeping the screenshot as
/// `target/test-artifacts/<artifact>.png`. Returns what it found; the caller asserts.
pub fn page_check(html: &Path, artifact: &str, min_images: usize) -> PageCheck {
    chromium();
    let shot = root()
        .join("target/test-artifacts")
        .join(format!("{artifact}.png"));
    let out = Command::new(python())
        .arg(root().join("scripts/page_check.py"))
        .arg(html)
        .arg("--screenshot")
        .arg(&shot)
        .arg("--min-images")
        .arg(min_images.to_string())
        .arg("--json")
        .output()
        .unwrap_or_else(|e| panic!("cannot run scripts/page_check.py: {e} ({SETUP_HINT})"));
    let report = String::from_utf8_lossy(&out.stderr).into_owned();
    if out.status.code() == Some(2) {
        panic!("scripts/page_check.py could not run ({SETUP_HINT}):\n{report}");
    }
    let json = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("page_check.py printed no JSON ({e}):\n{report}"));
    PageCheck {
        ok: out.status.success(),
        report,
        screenshot: shot,
        json,
    }
}

/// [`page_check`], and panic with its report unless every check passed.
pub fn assert_page_ok(html: &Path, artifact: &str, min_images: usize) -> PageCheck {
    let r = page_check(html, artifact, min_images);
    assert!(
        r.ok,
        "page check of {} failed:\n{}",
        html.display(),
        r.report
    );
    assert!(
        r.screenshot.exists(),
        "no screenshot {}",
        r.screenshot.display()
    );
    r
}
