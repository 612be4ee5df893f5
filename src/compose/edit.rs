//! Material edits in X: `--edit material=NAME|ID:PARAM=VALUE[:PARAM*=FACTOR]...` (or
//! `object=...`), applied to the pixels whose `material_id` (`object_id`) matches.
//!
//! PARAM is `albedo` (A, three values or one), `roughness` (R), `metallic` (M),
//! `transparency` (T) or `specular` (ks: the material's own k_s, `ksm`); `=` sets, `*=`
//! scales; results are clamped to [0, 1]. After the edits, as in the BSDF: `ks = lerp(ksm, 1,
//! M)`, and M = 0 wherever T > 0. Which mode honours which edit: [`Param::honoured_by`].

use super::ComposeError;
use super::Mode;
use super::buffers::{Buffers, Ch};
use crate::math::lerp;
use glam::Vec3;

/// An editable parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Param {
    Albedo,
    Roughness,
    Metallic,
    Transparency,
    Specular,
}

impl Param {
    fn parse(s: &str) -> Option<Param> {
        Some(match s {
            "albedo" | "A" => Param::Albedo,
            "roughness" | "R" => Param::Roughness,
            "metallic" | "M" => Param::Metallic,
            "transparency" | "T" => Param::Transparency,
            "specular" | "ks" => Param::Specular,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Param::Albedo => "albedo",
            Param::Roughness => "roughness",
            Param::Metallic => "metallic",
            Param::Transparency => "transparency",
            Param::Specular => "specular",
        }
    }

    /// Exact and layers modes keep the rendered light integrals E, S1, S2, Q, which depend on
    /// the roughness (S1, S2, Q) and exist for transmission only where T > 0 (Q, B): they
    /// take A, M and ks everywhere and T where T > 0 already; screen-space takes everything.
    pub fn honoured_by(self, mode: Mode) -> bool {
        match mode {
            Mode::ScreenSpace => true,
            Mode::Exact | Mode::Layers => self != Param::Roughness,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Op {
    Set(Vec3),
    Scale(Vec3),
}

/// Which pixels an edit selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Material,
    Object,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Edit {
    /// As given on the command line.
    pub spec: String,
    pub kind: Kind,
    /// A name or an id.
    pub selector: String,
    pub ops: Vec<(Param, Op)>,
}

fn bad(spec: &str, m: impl std::fmt::Display) -> ComposeError {
    ComposeError::Edit(format!(
        "--edit {spec}: {m} (form: material=NAME|ID:albedo=0.8,0.2,0.2:roughness*=0.5; params albedo, roughness, metallic, transparency, specular)"
    ))
}

/// Parse one `--edit` value.
pub fn parse(spec: &str) -> Result<Edit, ComposeError> {
    let mut parts = spec.split(':');
    let target = parts.next().unwrap_or("");
    let (kind, selector) = match target.split_once('=') {
        Some(("material", s)) => (Kind::Material, s),
        Some(("object", s)) => (Kind::Object, s),
        _ => return Err(bad(spec, "it must start with material=... or object=...")),
    };
    if selector.is_empty() {
        return Err(bad(spec, "no material or object named"));
    }
    let mut ops = vec![];
    for p in parts {
        let (name, scale, value) = if let Some((n, v)) = p.split_once("*=") {
            (n, true, v)
        } else if let Some((n, v)) = p.split_once('=') {
            (n, false, v)
        } else {
            return Err(bad(
                spec,
                format!("`{p}` is not PARAM=VALUE or PARAM*=FACTOR"),
            ));
        };
        let param =
            Param::parse(name).ok_or_else(|| bad(spec, format!("unknown parameter `{name}`")))?;
        let nums: Vec<f32> = value
            .split(',')
            .map(|v| v.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad(spec, format!("`{value}` is not a number list")))?;
        if nums.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(bad(
                spec,
                format!("`{value}`: values must be finite and >= 0"),
            ));
        }
        let v = match (param, nums.len()) {
            (Param::Albedo, 3) => Vec3::new(nums[0], nums[1], nums[2]),
            (_, 1) => Vec3::splat(nums[0]),
            (Param::Albedo, _) => return Err(bad(spec, "albedo takes 1 or 3 values")),
            _ => return Err(bad(spec, format!("{} takes one value", param.name()))),
        };
        ops.push((param, if scale { Op::Scale(v) } else { Op::Set(v) }));
    }
    if ops.is_empty() {
        return Err(bad(spec, "no parameter to change"));
    }
    Ok(Edit {
        spec: spec.to_string(),
        kind,
        selector: selector.to_string(),
        ops,
    })
}

/// The ids an edit's selector names: every id with that name, else the number itself.
fn ids(edit: &Edit, buf: &Buffers) -> Result<Vec<u32>, ComposeError> {
    let (list, what) = match edit.kind {
        Kind::Material => (&buf.names.materials, "material"),
        Kind::Object => (&buf.names.objects, "object"),
    };
    let by_name: Vec<u32> = list
        .iter()
        .filter(|(_, n)| *n == edit.selector)
        .map(|(i, _)| *i)
        .collect();
    if !by_name.is_empty() {
        return Ok(by_name);
    }
    if let Ok(id) = edit.selector.parse::<u32>() {
        if id > 0 && (list.is_empty() || list.iter().any(|(i, _)| *i == id)) {
            return Ok(vec![id]);
        }
        return Err(bad(&edit.spec, format!("there is no {what} with id {id}")));
    }
    let mut known: Vec<String> = list.iter().map(|(i, n)| format!("{n} ({i})")).collect();
    known.dedup();
    Err(ComposeError::Edit(if known.is_empty() {
        format!(
            "--edit {}: unknown {what} name `{}` (no names are known: meta.json or the mapping file's [{what}s] lists them; an id works too)",
            edit.spec, edit.selector
        )
    } else {
        format!(
            "--edit {}: unknown {what} name `{}`; the {what}s are: {}",
            edit.spec,
            edit.selector,
            known.join(", ")
        )
    }))
}

fn buf_missing_r(e: &Edit) -> ComposeError {
    ComposeError::Edit(format!("--edit {}: there is no R buffer to edit", e.spec))
}

/// The error for an edit `mode` cannot honour, naming the mode that can.
pub fn not_honoured(e: &Edit, p: Param, mode: Mode) -> ComposeError {
    ComposeError::Edit(format!(
        "--edit {}: {} edits are not exact in --mode {} (S1, S2 and Q were integrated with the rendered roughness); use --mode screen-space",
        e.spec,
        p.name(),
        mode.name()
    ))
}

/// The pixels an edit selects.
pub fn mask(edit: &Edit, buf: &Buffers) -> Result<Vec<bool>, ComposeError> {
    let ids = ids(edit, buf)?;
    let ch = match edit.kind {
        Kind::Material => Ch::MaterialId,
        Kind::Object => Ch::ObjectId,
    };
    let plane = buf.ids(ch, &format!("--edit {}", edit.spec))?;
    Ok(plane.iter().map(|id| ids.contains(id)).collect())
}

fn apply_op(v: f32, op: Op, c: usize) -> f32 {
    match op {
        Op::Set(s) => s[c],
        Op::Scale(s) => v * s[c],
    }
    .clamp(0.0, 1.0)
}

/// Apply `edits` to the buffers for `mode` (an error if the mode cannot honour one). Returns
/// the union of the edited pixels.
pub fn apply(buf: &mut Buffers, edits: &[Edit], mode: Mode) -> Result<Vec<bool>, ComposeError> {
    let n = buf.len();
    let mut any = vec![false; n];
    if edits.is_empty() {
        return Ok(any);
    }
    let what = "an edit";
    let mut a = buf.rgb(Ch::A, what)?.to_vec();
    // (R is needed only by an edit of it, which only screen-space mode, which reads R, takes.)
    let mut r = buf.scalar_opt(Ch::R).map(|v| v.to_vec());
    let mut m = buf.scalar(Ch::M, what)?.to_vec();
    let mut t = buf.scalar(Ch::T, what)?.to_vec();
    let ks = buf.scalar(Ch::Ks, what)?.to_vec();
    // The material's own k_s: from ksm, else recovered from ks = lerp(ksm, 1, M).
    let mut ksm: Vec<f32> = match buf.scalar_opt(Ch::Ksm) {
        Some(v) => v.to_vec(),
        None => ks
            .iter()
            .zip(&m)
            .map(|(&k, &m)| {
                if m < 1.0 {
                    ((k - m) / (1.0 - m)).clamp(0.0, 1.0)
                } else {
                    1.0
                }
            })
            .collect(),
    };
    let t_rendered = t.clone();
    for e in edits {
        let sel = mask(e, buf)?;
        let count = sel.iter().filter(|&&s| s).count();
        if count == 0 {
            buf.warnings.push(format!(
                "--edit {}: no pixel shows it; nothing changed",
                e.spec
            ));
        }
        for &(p, op) in &e.ops {
            if !p.honoured_by(mode) {
                return Err(not_honoured(e, p, mode));
            }
            if p == Param::Transparency && mode != Mode::ScreenSpace {
                let opaque =
                    (0..n).find(|&i| sel[i] && t_rendered[i] == 0.0 && apply_op(0.0, op, 0) > 0.0);
                if let Some(i) = opaque {
                    return Err(ComposeError::Edit(format!(
                        "--edit {}: pixel ({}, {}) is opaque (T = 0) in the render, where Q and B do not exist, so --mode {} cannot make it transparent; use --mode screen-space",
                        e.spec,
                        i % buf.width,
                        i / buf.width,
                        mode.name()
                    )));
                }
            }
            for i in (0..n).filter(|&i| sel[i]) {
                match p {
                    Param::Albedo => {
                        a[i] = Vec3::new(
                            apply_op(a[i].x, op, 0),
                            apply_op(a[i].y, op, 1),
                            apply_op(a[i].z, op, 2),
                        )
                    }
                    Param::Roughness => {
                        let r = r.as_mut().ok_or_else(|| buf_missing_r(e))?;
                        r[i] = apply_op(r[i], op, 0)
                    }
                    Param::Metallic => m[i] = apply_op(m[i], op, 0),
                    Param::Transparency => t[i] = apply_op(t[i], op, 0),
                    Param::Specular => ksm[i] = apply_op(ksm[i], op, 0),
                }
            }
        }
        for i in 0..n {
            any[i] |= sel[i];
        }
    }
    let mut metal_glass = 0usize;
    let mut ks_new = ks;
    for i in (0..n).filter(|&i| any[i]) {
        if t[i] > 0.0 && m[i] > 0.0 {
            metal_glass += 1;
            m[i] = 0.0;
        }
        ks_new[i] = lerp(ksm[i], 1.0, m[i]);
    }
    if metal_glass > 0 {
        buf.warnings.push(format!(
            "{metal_glass} edited pixels have T > 0 and M > 0: M is 0 there (the ePBR rule t > 0 => m = 0)"
        ));
    }
    buf.set_rgb(Ch::A, a);
    if let Some(r) = r {
        buf.set_scalar(Ch::R, r);
    }
    buf.set_scalar(Ch::M, m);
    buf.set_scalar(Ch::T, t);
    buf.set_scalar(Ch::Ksm, ksm);
    buf.set_scalar(Ch::Ks, ks_new);
    Ok(any)
}
