//! `epbr dataset merge DIR`: checks that every view of the job is complete (meta.json says
//! so and every file matches its size and hash) and made by the same job, then writes
//! `manifest.jsonl` (one line per view, in view order), `dataset.json` (what every view
//! shares: channels, units, conventions, camera model, the timing fields, split counts) and
//! the contact sheet `index.html`.

use super::{contact_sheet, layout, runner};
use crate::app::JobError;
use crate::imageio::write_bytes_atomic;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// What a merge found.
#[derive(Clone, Debug)]
pub struct Merged {
    pub views: usize,
    pub splits: BTreeMap<String, usize>,
    pub bytes: u64,
}

fn read_meta(dir: &Path) -> Option<Value> {
    serde_json::from_slice(&std::fs::read(dir.join("meta.json")).ok()?).ok()
}

/// Merge the views under `out`.
pub fn merge(out: &Path) -> Result<Merged, JobError> {
    let views_dir = out.join("views");
    let entries = std::fs::read_dir(&views_dir).map_err(|e| {
        JobError::Invalid(format!(
            "{}: not a dataset folder ({e}); run `epbr dataset run` first",
            views_dir.display()
        ))
    })?;
    let mut metas: BTreeMap<u32, Value> = BTreeMap::new();
    let mut bad = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Ok(v) = name.parse::<u32>() else {
            continue; // in-flight folders and strays
        };
        let dir = e.path();
        let Some(meta) = read_meta(&dir) else {
            bad.push(format!("view {v}: no readable meta.json"));
            continue;
        };
        let fp = meta["dataset"]["fingerprint"]
            .as_str()
            .unwrap_or("")
            .to_string();
        match layout::incomplete(&dir, &fp) {
            None => {
                metas.insert(v, meta);
            }
            Some(why) => bad.push(format!("view {v}: {why}")),
        }
    }
    let Some(first) = metas.values().next().cloned() else {
        return Err(JobError::Invalid(format!(
            "{}: no complete view to merge{}",
            out.display(),
            if bad.is_empty() {
                String::new()
            } else {
                format!(" ({})", bad.join("; "))
            }
        )));
    };
    let job_fp = first["dataset"]["job_fingerprint"].clone();
    let total = first["dataset"]["views_total"].as_u64().unwrap_or(0) as u32;
    for (v, m) in &metas {
        if m["dataset"]["job_fingerprint"] != job_fp {
            bad.push(format!("view {v}: made by another job or other overrides"));
        }
    }
    let missing: Vec<u32> = (0..total).filter(|v| !metas.contains_key(v)).collect();
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().take(20).map(|v| v.to_string()).collect();
        bad.push(format!(
            "{} of {total} views are not complete: {}{}",
            missing.len(),
            list.join(", "),
            if missing.len() > 20 { ", ..." } else { "" }
        ));
    }
    if !bad.is_empty() {
        return Err(JobError::Invalid(format!(
            "{}: cannot merge: {}",
            out.display(),
            bad.join("; ")
        )));
    }
    // manifest.jsonl: the shards' lines are rebuilt from the views themselves.
    let mut text = String::new();
    let mut splits: BTreeMap<String, usize> = BTreeMap::new();
    let mut bytes = 0u64;
    for (v, m) in &metas {
        let line = runner::manifest_line_of(m, *v);
        *splits
            .entry(m["dataset"]["split"].as_str().unwrap_or("?").to_string())
            .or_default() += 1;
        bytes += line["bytes"].as_u64().unwrap_or(0);
        text.push_str(&serde_json::to_string(&line).expect("serialises"));
        text.push('\n');
    }
    write_bytes_atomic(&out.join("manifest.jsonl"), text.as_bytes())?;
    let dataset = json!({
        "name": first["dataset"]["name"],
        "views": metas.len(),
        "splits": splits,
        "bytes": bytes,
        "bytes_per_view": bytes as f64 / metas.len() as f64,
        "job_fingerprint": job_fp,
        "renderer": first["renderer"],
        "layout": "views/NNNNNN/{beauty.exr, x.exr, beauty.png, ldr.png, x/*.png, meta.json}; manifest.jsonl lists the views",
        "channels": first["channels"],
        "half_channels_possible": crate::channels::HALF_GROUPS,
        "units": {
            "distance": first["scene"]["unit"],
            "radiance": "W/(m^2 sr) per linear Rec.709 channel (HDR)",
            "depth": "D.Z planar depth along the optical axis, dist.Z ray distance, in scene units; +inf where nothing was hit",
        },
        "conventions": first["conventions"],
        "camera_model": first["camera"]["model"],
        "pixel_convention": first["camera"]["pixel_convention"],
        "ldr": "ldr.png = sRGB(clamp(exposure.scale * beauty)); exposure.scale in each meta.json puts the 90th percentile of the luminance of pixels that see geometry at display value 0.8",
        "timing_fields": runner::TIMING_FIELDS,
        "timing_fields_note": "two runs of the same job on the same build give the same files and the same meta.json except these fields",
    });
    let text = serde_json::to_string_pretty(&dataset).expect("serialises");
    write_bytes_atomic(&out.join("dataset.json"), text.as_bytes())?;
    let html = contact_sheet::html(&first["dataset"]["name"], &metas);
    write_bytes_atomic(&out.join("index.html"), html.as_bytes())?;
    Ok(Merged {
        views: metas.len(),
        splits,
        bytes,
    })
}
