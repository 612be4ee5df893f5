//! The contact sheet `index.html`: one card per view with the exposed image and a few
//! buffers (albedo, normals, depth, diffuse illumination), its scene, split and sample
//! count. A static page with relative links, so it opens from the dataset folder. Images load
//! eagerly: lazily loaded images below the fold never decode in a headless page test.

use serde_json::Value;
use std::collections::BTreeMap;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Buffers shown beside the exposed image: (file under x/, label).
pub const SHOWN: [(&str, &str); 4] = [
    ("A.png", "albedo"),
    ("N.png", "normal"),
    ("D.png", "depth"),
    ("E.png", "E"),
];

/// The page for the views `metas` (by view index).
pub fn html(name: &Value, metas: &BTreeMap<u32, Value>) -> String {
    let name = esc(name.as_str().unwrap_or("dataset"));
    let mut cards = String::new();
    for (v, m) in metas {
        let dir = format!("views/{v:06}");
        let d = &m["dataset"];
        let mut imgs = format!(
            "<figure><img src=\"{dir}/ldr.png\" alt=\"view {v} exposed\"><figcaption>image</figcaption></figure>"
        );
        for (file, label) in SHOWN {
            imgs.push_str(&format!(
                "<figure><img src=\"{dir}/x/{file}\" alt=\"view {v} {label}\"><figcaption>{label}</figcaption></figure>"
            ));
        }
        cards.push_str(&format!(
            "<section class=\"view\" id=\"v{v}\"><h2>{v:06} · {scene} · {split}</h2><p>{w}×{h}, {spp} spp ({stop}), exposure ×{exp:.3}</p><div class=\"imgs\">{imgs}</div></section>\n",
            scene = esc(m["scene"]["name"].as_str().unwrap_or("")),
            split = esc(d["split"].as_str().unwrap_or("")),
            w = m["camera"]["width"],
            h = m["camera"]["height"],
            spp = m["spp_done"],
            stop = esc(d["budget"]["stopped_by"].as_str().unwrap_or("")),
            exp = m["exposure"]["scale"].as_f64().unwrap_or(1.0),
        ));
    }
    format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}: contact sheet</title>\n<style>\nbody{{font-family:sans-serif;margin:1em;background:#fafafa}}\n.view{{margin:0 0 1em 0;padding:.5em;background:#fff;border:1px solid #ddd}}\nh2{{font-size:1em;margin:0}}p{{margin:.2em 0;color:#555;font-size:.9em}}\n.imgs{{display:flex;flex-wrap:wrap;gap:4px}}figure{{margin:0}}img{{height:110px;display:block;image-rendering:pixelated}}\nfigcaption{{font-size:.75em;color:#666;text-align:center}}\n</style></head>\n<body><h1>{name}</h1><p>{n} views: the exposed image (<code>ldr.png</code>) and the albedo, normal, depth and diffuse-illumination previews of each; files under <code>views/</code>, described in <code>dataset.json</code> and <code>manifest.jsonl</code>.</p>\n{cards}</body></html>\n",
        n = metas.len()
    )
}
