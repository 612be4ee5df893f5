//! Folder mode: matching a folder of images (compositions, a network's predictions) to a
//! folder of reference views by name.
//!
//! A reference view is any folder under REFERENCES that holds a `beauty.exr` (a render's or a
//! dataset's view, with its `x.exr` for the masks); its name is its path relative to
//! REFERENCES (`kitchen/cam0`). Where no folder does, every `NAME.exr` directly in REFERENCES is
//! a view `NAME` without X. The image of view `NAME` is, in this order: `IMAGES/NAME.exr`;
//! `IMAGES/NAME/<--image-name>`; the one EXR in `IMAGES/NAME/` other than `x.exr` (or its
//! `beauty.exr` when there are several and one is that). A view without an image is an error;
//! an image without a view is a warning.

use super::input::{CompareError, bad};
use std::path::{Path, PathBuf};

/// One matched view.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewPair {
    pub name: String,
    pub image: PathBuf,
    pub reference: PathBuf,
    /// The reference's `x.exr`, when it has one.
    pub x: Option<PathBuf>,
}

fn sorted_entries(dir: &Path) -> Result<Vec<PathBuf>, CompareError> {
    let rd =
        std::fs::read_dir(dir).map_err(|e| bad(dir, format!("cannot list the folder: {e}")))?;
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            !p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.'))
        })
        .collect();
    v.sort();
    Ok(v)
}

fn is_exr(p: &Path) -> bool {
    p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"))
}

/// Folders holding `beauty.exr`, below `dir` (included), depth first, sorted.
fn view_folders(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), CompareError> {
    if dir.join("beauty.exr").is_file() {
        out.push(dir.to_path_buf());
    }
    for e in sorted_entries(dir)? {
        if e.is_dir() {
            view_folders(&e, out)?;
        }
    }
    Ok(())
}

fn rel_name(root: &Path, p: &Path) -> String {
    let r = p.strip_prefix(root).unwrap_or(p);
    let s: Vec<String> = r
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if s.is_empty() {
        root.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| ".".into())
    } else {
        s.join("/")
    }
}

/// The reference views of `references`: (name, beauty, x).
fn reference_views(
    references: &Path,
) -> Result<Vec<(String, PathBuf, Option<PathBuf>)>, CompareError> {
    let mut folders = Vec::new();
    view_folders(references, &mut folders)?;
    if !folders.is_empty() {
        return Ok(folders
            .into_iter()
            .map(|f| {
                let x = f.join("x.exr");
                (
                    rel_name(references, &f),
                    f.join("beauty.exr"),
                    x.is_file().then_some(x),
                )
            })
            .collect());
    }
    Ok(sorted_entries(references)?
        .into_iter()
        .filter(|p| is_exr(p) && p.file_name().is_some_and(|n| n != "x.exr"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, p, None)
        })
        .collect())
}

/// The image of view `name` under `images`, or why there is none.
fn find_image(
    images: &Path,
    name: &str,
    image_name: Option<&str>,
) -> Result<Option<PathBuf>, String> {
    let flat = images.join(format!("{name}.exr"));
    if flat.is_file() {
        return Ok(Some(flat));
    }
    let dir = images.join(name);
    if !dir.is_dir() {
        return Ok(None);
    }
    if let Some(n) = image_name {
        let p = dir.join(n);
        return Ok(p.is_file().then_some(p));
    }
    let exrs: Vec<PathBuf> = sorted_entries(&dir)
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter(|p| is_exr(p) && p.file_name().is_some_and(|n| n != "x.exr"))
        .collect();
    match exrs.len() {
        0 => Ok(None),
        1 => Ok(exrs.into_iter().next()),
        _ => {
            let beauty = dir.join("beauty.exr");
            if exrs.contains(&beauty) {
                return Ok(Some(beauty));
            }
            let names: Vec<String> = exrs
                .iter()
                .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
                .collect();
            Err(format!(
                "{} holds several images ({}); choose one with --image-name",
                dir.display(),
                names.join(", ")
            ))
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Match the views of `references` with the images in `images`. Returns the pairs and the
/// warnings (images that match no view).
pub fn match_views(
    images: &Path,
    references: &Path,
    image_name: Option<&str>,
) -> Result<(Vec<ViewPair>, Vec<String>), CompareError> {
    let views = reference_views(references)?;
    if views.is_empty() {
        return Err(bad(
            references,
            "holds no reference view (a folder with beauty.exr, or NAME.exr files)",
        ));
    }
    let mut pairs = Vec::new();
    let mut missing = Vec::new();
    for (name, reference, x) in views {
        match find_image(images, &name, image_name) {
            Ok(Some(image)) if same_file(&image, &reference) => {
                return Err(bad(
                    &image,
                    format!(
                        "is view {name}'s reference itself; name the image to compare with \
                         --image-name (e.g. --image-name composed.exr)"
                    ),
                ));
            }
            Ok(Some(image)) => pairs.push(ViewPair {
                name,
                image,
                reference,
                x,
            }),
            Ok(None) => missing.push(name),
            Err(e) => return Err(bad(images, e)),
        }
    }
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(5).map(|s| s.as_str()).collect();
        return Err(bad(
            images,
            format!(
                "has no image for {} of the {} reference view(s): {}{} (looked for NAME.exr and \
                 NAME/ with one EXR)",
                missing.len(),
                missing.len() + pairs.len(),
                shown.join(", "),
                if missing.len() > 5 { ", ..." } else { "" }
            ),
        ));
    }
    // Images that match no view: top-level NAME.exr or folders not used.
    let used: Vec<&Path> = pairs.iter().map(|p| p.image.as_path()).collect();
    let mut warnings = Vec::new();
    for e in sorted_entries(images)? {
        let is_used = used.iter().any(|u| u.starts_with(&e));
        if !is_used && (is_exr(&e) || e.is_dir()) {
            warnings.push(format!(
                "{} matches no reference view; ignored",
                e.display()
            ));
        }
    }
    Ok((pairs, warnings))
}
