//! The image files of one view, written together: `beauty.exr`, `beauty.png`, and with
//! the buffers `x.exr` and `x/*.png`, optionally the exposed `ldr.png`. The film is turned
//! into channels once, in parallel; the files are then written in parallel, and each EXR
//! compresses its blocks in parallel too, all on the caller's rayon pool.

use super::images;
use crate::imageio::exposure::{Exposure, auto_exposure};
use crate::imageio::preview::{Map, Preview, beauty_preview, write_previews, x_previews};
use crate::imageio::{OutputError, exr, find};
use crate::render::film::Film;
use std::path::Path;
use std::time::Instant;

/// Which files a write produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// `beauty.exr` and `beauty.png` only (the periodic write during a render).
    Intermediate,
    /// Everything: also `x.exr` and the buffer previews (when the buffers are estimated).
    All,
}

/// What to write.
#[derive(Clone, Copy, Debug)]
pub struct ViewWrite {
    pub what: Outputs,
    /// The film holds the intrinsic buffers.
    pub want_x: bool,
    /// ... and the mirror-direction radiance `Lm` (`--x-extra mirror`).
    pub mirror: bool,
    /// Half-float storage where allowed ([`super::OutputSettings::half`]).
    pub half: bool,
    /// Also write `ldr.png`, the beauty with automatic exposure.
    pub exposed_ldr: bool,
}

/// What was written.
#[derive(Clone, Debug, Default)]
pub struct Written {
    /// Channels stored as half floats, per file.
    pub half_beauty: Vec<String>,
    pub half_x: Vec<String>,
    /// The exposure of `ldr.png`, when written.
    pub exposure: Option<Exposure>,
    /// Wall-clock seconds the images took.
    pub seconds: f64,
}

/// Write the image files of `film` into `dir` (which must exist).
pub fn write_view(dir: &Path, film: &Film, opts: &ViewWrite) -> Result<Written, OutputError> {
    let t = Instant::now();
    let (w, h) = (film.width, film.height);
    let with_x = opts.want_x && opts.what == Outputs::All;
    let (beauty, x) = rayon::join(
        || images::beauty_channels(film),
        || with_x.then(|| images::x_channels(film, opts.mirror)),
    );
    let beauty_storage = images::storage(&beauty, opts.half);
    let x_storage = x.as_ref().map(|x| images::storage(x, opts.half));
    let exposure = opts.exposed_ldr.then(|| {
        let mask: Vec<bool> = film.pixels.iter().map(|p| p.hits > 0).collect();
        let plane = |n: &str| find(&beauty, n).expect("beauty has R, G, B");
        auto_exposure(plane("R"), plane("G"), plane("B"), &mask)
    });
    let mut beauty_pngs = vec![beauty_preview(&dir.join("beauty.png"))];
    if let Some(e) = exposure {
        beauty_pngs.push(Preview::new(
            dir.join("ldr.png"),
            &["R", "G", "B"],
            Map::Srgb(e.scale),
        ));
    }
    let x_dir = dir.join("x");
    let (r1, (r2, r3)) = rayon::join(
        || exr::write_exr_as(&dir.join("beauty.exr"), w, h, &beauty, &beauty_storage),
        || {
            rayon::join(
                || write_previews(&beauty_pngs, w, h, &beauty),
                || match (&x, &x_storage) {
                    (Some(x), Some(st)) => {
                        let (a, b) = rayon::join(
                            || exr::write_exr_as(&dir.join("x.exr"), w, h, x, st),
                            || {
                                std::fs::create_dir_all(&x_dir).map_err(|e| OutputError::Io {
                                    path: x_dir.clone(),
                                    source: e,
                                })?;
                                write_previews(&x_previews(&x_dir), w, h, x)
                            },
                        );
                        a.and(b)
                    }
                    _ => Ok(()),
                },
            )
        },
    );
    r1.and(r2).and(r3)?;
    Ok(Written {
        half_beauty: images::half_names(&beauty, &beauty_storage),
        half_x: match (&x, &x_storage) {
            (Some(x), Some(st)) => images::half_names(x, st),
            _ => vec![],
        },
        exposure,
        seconds: t.elapsed().as_secs_f64(),
    })
}
