//! `<transform>`: `translate`, `rotate` (degrees, right-handed about an axis), `scale`,
//! `matrix` (4x4 or 3x3, row-major) and `lookat`, each applied after the previous ones
//! (M = op x M), as Mitsuba does. `lookat` is Mitsuba's camera frame: local +Z looks at the
//! target, +Y is up and +X = up x forward (image-left).

use super::parse::Elem;
use super::props::{parse_f32, parse_vec3, xyz};
use crate::loader::error::LoadError;
use glam::{Mat3, Mat4, Vec3};

/// Parse a `<transform>` element into a matrix.
pub fn parse(t: &Elem) -> Result<Mat4, LoadError> {
    let mut m = Mat4::IDENTITY;
    for op in &t.children {
        let step = match op.tag.as_str() {
            "translate" => Mat4::from_translation(xyz(op, 0.0)?),
            "scale" => {
                let s = match op.attr("value") {
                    Some(v) => parse_vec3(op, v)?,
                    None => xyz(op, 1.0)?,
                };
                Mat4::from_scale(s)
            }
            "rotate" => {
                // No axis: a 2D rotation (texture to_uv), about +Z.
                let axis = if ["x", "y", "z", "value"]
                    .iter()
                    .any(|k| op.attr(k).is_some())
                {
                    xyz(op, 0.0)?
                } else {
                    Vec3::Z
                };
                let angle = parse_f32(
                    op,
                    op.attr("angle")
                        .ok_or_else(|| op.err("<rotate> needs an angle"))?,
                )?;
                let axis = axis
                    .try_normalize()
                    .ok_or_else(|| op.err("<rotate> needs a non-zero axis"))?;
                Mat4::from_axis_angle(axis, angle.to_radians())
            }
            "matrix" => {
                let v = op
                    .attr("value")
                    .ok_or_else(|| op.err("<matrix> needs a value"))?;
                let n: Vec<f32> = v
                    .split(|c: char| c == ',' || c.is_whitespace())
                    .filter(|p| !p.is_empty())
                    .map(|p| parse_f32(op, p))
                    .collect::<Result<_, _>>()?;
                match n.len() {
                    // Row-major in the file; glam is column-major.
                    16 => Mat4::from_cols_array(&n.try_into().unwrap()).transpose(),
                    9 => Mat4::from_mat3(Mat3::from_cols_array(&n.try_into().unwrap()).transpose()),
                    k => return Err(op.err(format!("<matrix> needs 16 or 9 numbers, not {k}"))),
                }
            }
            "lookat" => {
                let get = |k: &str| -> Result<Vec3, LoadError> {
                    parse_vec3(
                        op,
                        op.attr(k)
                            .ok_or_else(|| op.err(format!("<lookat> needs `{k}`")))?,
                    )
                };
                let origin = get("origin")?;
                let target = get("target")?;
                let up = if op.attr("up").is_some() {
                    get("up")?
                } else {
                    Vec3::Y
                };
                look_at(origin, target, up)
                    .ok_or_else(|| op.err("<lookat>: origin, target and up are degenerate"))?
            }
            other => {
                return Err(op.err(format!(
                    "<{other}> is not a transform step (translate, rotate, scale, matrix, lookat)"
                )));
            }
        };
        m = step * m;
    }
    if !m.is_finite() {
        return Err(t.err("the transform is not finite"));
    }
    Ok(m)
}

/// Mitsuba's look-at frame: columns (left, up, forward, origin).
pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Mat4> {
    let dir = (target - origin).try_normalize()?;
    let left = up.cross(dir).try_normalize()?;
    let new_up = dir.cross(left);
    Some(Mat4::from_cols(
        left.extend(0.0),
        new_up.extend(0.0),
        dir.extend(0.0),
        origin.extend(1.0),
    ))
}
