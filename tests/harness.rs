//! The test harness itself: the tools scripts/test.sh installs are there, and the page test
//! (scripts/page_check.py in headless Chromium) passes a good page and fails a broken one
//! with its reasons.

mod support;
use support::tools;

fn write_png(path: &std::path::Path, w: u32, h: u32) {
    let rgb: Vec<u8> = (0..w * h)
        .flat_map(|i| [(i * 37 % 256) as u8, 90, 200])
        .collect();
    image::save_buffer(path, &rgb, w, h, image::ColorType::Rgb8).unwrap();
}

#[test]
fn venv_has_the_reference_implementations() {
    let out = tools::run_python(
        "import numpy, OpenImageIO, skimage, flip_evaluator, playwright; \
         print(skimage.__version__, OpenImageIO.VERSION_STRING)",
        &[],
    );
    assert!(
        out.starts_with("0.26"),
        "scikit-image 0.26 expected, got {out}"
    );
    let v = tools::run(&tools::oiiotool(), &["--version".as_ref()]);
    assert!(v.contains("3.2"), "oiiotool 3.2 expected, got {v}");
}

#[test]
fn page_check_passes_a_good_page() {
    let dir = tools::artifacts_dir("harness");
    write_png(&dir.join("tile.png"), 24, 16);
    let html = dir.join("good.html");
    std::fs::write(
        &html,
        "<!doctype html><html><head><meta charset=utf-8><title>good</title></head><body>\
         <h1>page check</h1><img alt=tile src=tile.png width=96><img alt=again src=tile.png>\
         <script>console.log('a log line is not an error')</script></body></html>",
    )
    .unwrap();
    let r = tools::assert_page_ok(&html, "harness/good", 2);
    let images = r.json["images"].as_array().unwrap();
    assert_eq!(images.len(), 2);
    assert_eq!(images[0]["w"].as_u64(), Some(24), "{:?}", images[0]);
    let shot = image::open(&r.screenshot).unwrap();
    assert!(shot.width() >= 800, "screenshot {}", shot.width());
}

#[test]
fn page_check_fails_a_broken_page_with_reasons() {
    let dir = tools::artifacts_dir("harness");
    let html = dir.join("broken.html");
    std::fs::write(
        &html,
        "<!doctype html><html><body><img alt=missing src=no-such-file.png>\
         <img alt=remote src='https://example.invalid/x.png'>\
         <script>console.error('boom')</script></body></html>",
    )
    .unwrap();
    let r = tools::page_check(&html, "harness/broken", 3);
    assert!(!r.ok, "a broken page passed:\n{}", r.report);
    for reason in [
        "console error: boom",
        "image not decoded: missing",
        "network request blocked",
        "2 images, expected at least 3",
    ] {
        assert!(r.report.contains(reason), "no {reason:?} in:\n{}", r.report);
    }
    assert!(
        r.screenshot.exists(),
        "a failing page keeps its screenshot too"
    );
}
