//! Fuzz the Mitsuba XML reader: arbitrary UTF-8 as `scene.xml` of a scratch folder holding a
//! small OBJ (`box.obj`), PLY (`tri.ply`), a texture (`t.png`), an include (`inc.xml`) and an
//! environment map (`env.exr`), so valid inputs reach parsing, substitution, includes, every
//! plugin converter, texture and mesh loading.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

const OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
const PLY: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const INC: &str = r#"<scene version="3.0.0"><bsdf type="diffuse" id="inc"/></scene>"#;
// A 1x1 grey PNG.
const PNG: &[u8] = &[
    0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3A,
    0x7E, 0x9B, 0x55, 0x00, 0x00, 0x00, 0x0A, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9C, 0x63, 0x68,
    0x00, 0x00, 0x00, 0x82, 0x00, 0x81, 0x77, 0xCD, 0x72, 0xB6, 0x00, 0x00, 0x00, 0x00, 0x49,
    0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82,
];

fn root() -> &'static PathBuf {
    static ROOT: OnceLock<PathBuf> = OnceLock::new();
    ROOT.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("epbr-fuzz-mitsuba-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("box.obj"), OBJ).unwrap();
        std::fs::write(dir.join("tri.ply"), PLY).unwrap();
        std::fs::write(dir.join("inc.xml"), INC).unwrap();
        std::fs::write(dir.join("t.png"), PNG).unwrap();
        exr::prelude::write_rgb_file(dir.join("env.exr"), 4, 2, |x, y| (x as f32, y as f32, 1.0))
            .unwrap();
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = epbr::loader::mitsuba::load_mitsuba_str(text, &root().join("scene.xml"));
    }
});
