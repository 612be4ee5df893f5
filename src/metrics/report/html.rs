//! The self-contained HTML pages of `epbr compare` (every image embedded as a data URI, no
//! script, no external resource): one comparison (reference, image, difference and the
//! metric table side by side, then the heat maps), and a folder's aggregate with a row per view.

use super::heatmap::{self, Picture};
use super::{FolderView, METRICS, fmt_metric};
use crate::metrics::compare::MaskMetrics;
use crate::metrics::masks::Mask;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Escape text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn img(p: &Picture, alt: &str, class: &str) -> String {
    format!(
        "<img class=\"{class}\" alt=\"{}\" width=\"{}\" height=\"{}\" src=\"data:image/png;base64,{}\">",
        esc(alt),
        p.width,
        p.height,
        base64(&heatmap::png(p))
    )
}

/// Widest picture embedded in a page: larger ones are box-filtered down (the full-size PNG
/// is written beside the page).
pub const EMBED_MAX_WIDTH: usize = 1024;

fn figure(p: &Picture, title: &str, caption: &str, legend: Option<&str>) -> String {
    format!(
        "<figure><figcaption><b>{}</b> {}</figcaption>{}{}</figure>",
        esc(title),
        caption,
        img(&heatmap::thumbnail(p, EMBED_MAX_WIDTH), title, "shot"),
        legend.unwrap_or("")
    )
}

fn bar(g: colorous::Gradient, lo: &str, hi: &str) -> String {
    format!(
        "<div class=\"legend\"><span>{lo}</span>{}<span>{hi}</span></div>",
        img(&heatmap::colorbar(g, 128, 10), "colour bar", "bar")
    )
}

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:16px;color:#222;background:#fafafa}\
h1{font-size:20px;margin:0 0 4px}h2{font-size:16px;margin:18px 0 6px}.meta{color:#555;margin:0 0 10px}\
.row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}\
figure{margin:0;background:#fff;padding:6px;border:1px solid #ddd;border-radius:4px}\
figcaption{font-size:12px;color:#444;margin-bottom:4px;max-width:210px}\
img.shot{display:block;width:min(210px,17vw);height:auto;image-rendering:pixelated}\
img.thumb{display:block;max-width:160px;height:auto;image-rendering:pixelated}\
.legend{display:flex;align-items:center;gap:4px;font-size:11px;color:#555;margin-top:4px}\
img.bar{width:96px;height:10px}\
table{border-collapse:collapse;background:#fff;font-size:13px}td,th{border:1px solid #ddd;padding:3px 5px;text-align:right}\
th{background:#f0f0f0}td.name,th.name{text-align:left}.sw{display:inline-block;width:10px;height:10px;\
margin-right:5px;border:1px solid #999}.note{color:#555;font-size:12px;max-width:900px}";

fn head(title: &str) -> String {
    format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width\"><title>{}</title>\
         <style>{STYLE}</style></head><body>\n",
        esc(title)
    )
}

fn swatch(m: Mask) -> String {
    let c = m.colour();
    format!(
        "<span class=\"sw\" style=\"background:rgb({},{},{})\"></span>",
        c[0], c[1], c[2]
    )
}

/// The metric table of one comparison.
fn table(metrics: &BTreeMap<Mask, MaskMetrics>) -> String {
    let mut s = String::from("<table><tr><th class=\"name\">mask</th><th>pixels</th>");
    for (name, _) in METRICS {
        let _ = write!(s, "<th>{name}</th>");
    }
    s.push_str("</tr>");
    for (m, v) in metrics {
        let _ = write!(
            s,
            "<tr><td class=\"name\" title=\"{}\">{}{}</td><td>{:.1} %</td>",
            esc(m.rule()),
            swatch(*m),
            m.name(),
            100.0 * v.fraction
        );
        for (name, get) in METRICS {
            let _ = write!(s, "<td>{}</td>", fmt_metric(name, get(v), v.pixels));
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s.push_str(&rules());
    s
}

/// The mask rules, one line under a table.
fn rules() -> String {
    let r: Vec<String> = Mask::EVERY[1..]
        .iter()
        .map(|m| format!("{}: {}", m.name(), esc(m.rule())))
        .collect();
    format!(
        "<p class=\"note\">masks from the reference's X, {}</p>",
        r.join("; ")
    )
}

const NOTE: &str = "<p class=\"note\">relMSE = mean (x − r)² / (r² + 0.01), MAE and RMSE on linear HDR \
values; PSNR (peak 1), SSIM (Wang et al. 2004, Gaussian σ 1.5) and ꟻLIP on the tonemapped pair \
(clamped to [0, 1], sRGB-encoded, as the previews); HDR-ꟻLIP on the HDR pair. A masked SSIM or \
ꟻLIP is the mean of the whole image's map over the mask. LPIPS is not reported: it needs learned \
network weights that this project cannot fetch. Definitions: docs/metrics.md.</p>";

/// Pictures of one comparison, for its page.
pub struct PairPictures {
    pub reference: Picture,
    pub image: Picture,
    pub difference: Picture,
    pub flip: Picture,
    pub hdr_flip: Picture,
    pub ssim: Picture,
    pub relmse: Picture,
    pub masks: Option<Picture>,
}

/// The page of one comparison.
pub fn pair_page(
    title: &str,
    meta: &str,
    metrics: &BTreeMap<Mask, MaskMetrics>,
    p: &PairPictures,
) -> String {
    let mut s = head(&format!("epbr compare: {title}"));
    let _ = write!(
        s,
        "<h1>epbr compare: {}</h1><p class=\"meta\">{meta}</p>",
        esc(title)
    );
    s.push_str("<div class=\"row\">");
    s.push_str(&figure(&p.reference, "reference", "tonemapped", None));
    s.push_str(&figure(&p.image, "image", "tonemapped", None));
    let diff_legend = format!(
        "<div class=\"legend\"><span>−{0:.0} %</span>{1}<span>+{0:.0} %</span></div>",
        100.0 * heatmap::SIGNED_SCALE,
        img(
            &heatmap::colorbar(colorous::RED_BLUE, 128, 10).mirrored(),
            "colour bar",
            "bar"
        )
    );
    s.push_str(&figure(
        &p.difference,
        "difference",
        "of luminance, relative: red brighter, blue darker",
        Some(&diff_legend),
    ));
    let _ = write!(
        s,
        "<div style=\"max-width:620px\"><h2 style=\"margin-top:0\">metrics</h2>{}</div>",
        table(metrics)
    );
    s.push_str("</div><h2>error maps</h2><div class=\"row\">");
    let unit = bar(colorous::MAGMA, "0", "1");
    s.push_str(&figure(
        &p.flip,
        "ꟻLIP",
        "LDR, tonemapped pair",
        Some(&unit),
    ));
    s.push_str(&figure(&p.hdr_flip, "HDR-ꟻLIP", "HDR pair", Some(&unit)));
    s.push_str(&figure(&p.ssim, "1 − SSIM", "tonemapped pair", Some(&unit)));
    let (lo, hi) = heatmap::RELMSE_LOG_RANGE;
    s.push_str(&figure(
        &p.relmse,
        "relMSE",
        "per pixel, log scale",
        Some(&bar(
            colorous::VIRIDIS,
            &format!("1e{lo}"),
            &format!("1e{hi}"),
        )),
    ));
    if let Some(m) = &p.masks {
        let legend: String = heatmap::mask_legend()
            .iter()
            .map(|(m, c)| {
                format!(
                    "<span class=\"sw\" style=\"background:{c}\"></span>{} ",
                    m.name()
                )
            })
            .collect();
        let legend = format!("<div class=\"legend\">{legend}</div>");
        s.push_str(&figure(m, "masks", "from the reference's X", Some(&legend)));
    }
    s.push_str("</div>");
    if p.reference.width > EMBED_MAX_WIDTH {
        let _ = write!(
            s,
            "<p class=\"note\">Pictures are shown reduced to at most {EMBED_MAX_WIDTH} pixels \
             wide; the full-size PNGs are beside this page.</p>"
        );
    }
    s.push_str(NOTE);
    s.push_str("</body></html>\n");
    s
}

/// The page of a folder comparison: the aggregate per mask, then one row per view.
pub fn folder_page(
    title: &str,
    meta: &str,
    aggregate: &BTreeMap<Mask, super::Aggregate>,
    views: &[FolderView],
) -> String {
    let mut s = head(&format!("epbr compare: {title}"));
    let _ = write!(
        s,
        "<h1>epbr compare: {}</h1><p class=\"meta\">{meta}</p><h2>over {} views (mean ± std of \
         the per-view numbers)</h2>",
        esc(title),
        views.len()
    );
    s.push_str("<table><tr><th class=\"name\">mask</th><th>views</th>");
    for (name, _) in METRICS {
        let _ = write!(s, "<th>{name}</th>");
    }
    s.push_str("</tr>");
    for (m, a) in aggregate {
        let _ = write!(
            s,
            "<tr><td class=\"name\" title=\"{}\">{}{}</td><td>{}</td>",
            esc(m.rule()),
            swatch(*m),
            m.name(),
            a.views
        );
        for (name, _) in METRICS {
            let st = &a.metrics[name];
            let cell = match st.mean {
                Some(mean) => format!(
                    "{} ± {}",
                    fmt_metric(name, Some(mean), 1),
                    fmt_metric(name, st.std, 1)
                ),
                None => "–".into(),
            };
            let _ = write!(s, "<td>{cell}</td>");
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s.push_str(&rules());
    s.push_str(
        "<h2>views</h2><table><tr><th class=\"name\">view</th><th>reference</th>\
                <th>image</th><th>ꟻLIP</th>",
    );
    for (name, _) in METRICS {
        let _ = write!(s, "<th>{name}<br><small>all</small></th>");
    }
    s.push_str("</tr>");
    for v in views {
        let _ = write!(
            s,
            "<tr><td class=\"name\">{}</td><td>{}</td><td>{}</td><td>{}</td>",
            esc(&v.name),
            img(&v.thumbs[0], "reference", "thumb"),
            img(&v.thumbs[1], "image", "thumb"),
            img(&v.thumbs[2], "FLIP", "thumb")
        );
        let all = &v.metrics[&Mask::All];
        for (name, get) in METRICS {
            let _ = write!(s, "<td>{}</td>", fmt_metric(name, get(all), all.pixels));
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s.push_str(NOTE);
    s.push_str("</body></html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
