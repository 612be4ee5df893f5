//! Write a render folder (beauty.exr, x.exr, meta.json) for a scene built in code, the way
//! `epbr render` does, so `epbr compose` can read it. Used by the compositor tests.
#![allow(dead_code)]

use epbr::app::meta::view_meta;
use epbr::imageio::exr::write_exr;
use epbr::output::images;
use epbr::render::RenderSettings;
use epbr::render::film::Film;
use epbr::scene::Scene;
use std::path::Path;

/// Render `sc`'s first camera with `s` (ids included) into `dir`; returns the film.
pub fn write_render_dir(sc: &Scene, dir: &Path, s: &RenderSettings) -> Film {
    let film = super::support::render_with_ids(sc, s);
    let (w, h) = (s.width, s.height);
    std::fs::create_dir_all(dir).unwrap();
    write_exr(
        &dir.join("beauty.exr"),
        w,
        h,
        &images::beauty_channels(&film),
    )
    .unwrap();
    let x = images::x_channels(&film, s.want_mirror());
    write_exr(&dir.join("x.exr"), w, h, &x).unwrap();
    let meta = view_meta(sc, 0, s, &film, 0.0, 0.0, 0.0, true);
    std::fs::write(dir.join("meta.json"), meta.to_string()).unwrap();
    film
}
