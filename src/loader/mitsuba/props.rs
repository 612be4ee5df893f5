//! Typed access to a plugin's parameters (`<float name=...>`, `<rgb>`, `<texture>`, ...), each
//! read by name. Every parameter read is remembered, so what a plugin did not use can be
//! named in a warning.

use super::parse::Elem;
use crate::loader::error::LoadError;
use crate::math::color::srgb_to_linear;
use glam::Vec3;
use std::cell::RefCell;

/// Tags that carry a named value.
const VALUE_TAGS: &[&str] = &[
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "srgb",
    "spectrum",
    "point",
    "vector",
    "transform",
    "texture",
    "ref",
    "color",
];

pub struct Props<'a> {
    pub elem: &'a Elem,
    used: RefCell<Vec<String>>,
}

/// A colour (or float) parameter: a constant or a texture element (nested or by reference).
#[derive(Clone, Debug)]
pub enum Value<'a> {
    Const(Vec3),
    Texture(&'a Elem),
    /// `<ref name=... id=...>`: resolved by the caller.
    Ref(&'a Elem, String),
}

pub fn parse_f32(e: &Elem, s: &str) -> Result<f32, LoadError> {
    s.trim()
        .parse::<f32>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| e.err(format!("`{s}` is not a finite number")))
}

/// "x, y, z" or "x y z" (or one value for all three).
pub fn parse_vec3(e: &Elem, s: &str) -> Result<Vec3, LoadError> {
    let v: Vec<f32> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .map(|p| parse_f32(e, p))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x] => Ok(Vec3::splat(x)),
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(e.err(format!("`{s}` needs one or three numbers"))),
    }
}

impl<'a> Props<'a> {
    pub fn new(elem: &'a Elem) -> Self {
        Props {
            elem,
            used: RefCell::new(Vec::new()),
        }
    }

    /// The child carrying parameter `name`.
    pub fn child(&self, name: &str) -> Option<&'a Elem> {
        self.used.borrow_mut().push(name.to_string());
        self.elem
            .children
            .iter()
            .find(|c| VALUE_TAGS.contains(&c.tag.as_str()) && c.attr("name") == Some(name))
    }

    fn value_of(
        &self,
        name: &str,
        tags: &[&str],
    ) -> Result<Option<(&'a Elem, &'a str)>, LoadError> {
        let Some(c) = self.child(name) else {
            return Ok(None);
        };
        if !tags.contains(&c.tag.as_str()) {
            return Err(c.err(format!(
                "parameter `{name}` is a <{}>; expected <{}>",
                c.tag,
                tags.join("> or <")
            )));
        }
        let v = c
            .attr("value")
            .ok_or_else(|| c.err(format!("<{}> `{name}` needs a value", c.tag)))?;
        Ok(Some((c, v)))
    }

    pub fn float(&self, name: &str) -> Result<Option<f32>, LoadError> {
        match self.value_of(name, &["float", "integer"])? {
            Some((c, v)) => parse_f32(c, v).map(Some),
            None => Ok(None),
        }
    }

    pub fn float_or(&self, name: &str, d: f32) -> Result<f32, LoadError> {
        Ok(self.float(name)?.unwrap_or(d))
    }

    pub fn int(&self, name: &str) -> Result<Option<i64>, LoadError> {
        match self.value_of(name, &["integer"])? {
            Some((c, v)) => v
                .trim()
                .parse::<i64>()
                .map(Some)
                .map_err(|_| c.err(format!("`{v}` is not an integer"))),
            None => Ok(None),
        }
    }

    pub fn bool_or(&self, name: &str, d: bool) -> Result<bool, LoadError> {
        match self.value_of(name, &["boolean"])? {
            Some((c, v)) => match v.trim() {
                "true" | "1" => Ok(true),
                "false" | "0" => Ok(false),
                _ => Err(c.err(format!("`{v}` is not true or false"))),
            },
            None => Ok(d),
        }
    }

    pub fn string(&self, name: &str) -> Result<Option<&'a str>, LoadError> {
        Ok(self.value_of(name, &["string"])?.map(|(_, v)| v))
    }

    /// A point or vector (`x= y= z=` attributes or `value="x, y, z"`).
    pub fn vec3(&self, name: &str) -> Result<Option<Vec3>, LoadError> {
        let Some(c) = self.child(name) else {
            return Ok(None);
        };
        xyz(c, 0.0).map(Some)
    }

    /// A colour given as rgb, srgb, a uniform spectrum or a float.
    pub fn color(&self, name: &str) -> Result<Option<Vec3>, LoadError> {
        match self.value(name)? {
            Some(Value::Const(c)) => Ok(Some(c)),
            Some(Value::Texture(t)) | Some(Value::Ref(t, _)) => Err(t.err(format!(
                "parameter `{name}` must be a constant colour here, not a texture"
            ))),
            None => Ok(None),
        }
    }

    /// A colour or float parameter that may also be a texture.
    pub fn value(&self, name: &str) -> Result<Option<Value<'a>>, LoadError> {
        let Some(c) = self.child(name) else {
            return Ok(None);
        };
        let v = || {
            c.attr("value")
                .ok_or_else(|| c.err(format!("<{}> `{name}` needs a value", c.tag)))
        };
        Ok(Some(match c.tag.as_str() {
            "texture" => Value::Texture(c),
            "ref" => Value::Ref(
                c,
                c.attr("id")
                    .ok_or_else(|| c.err("<ref> needs an id"))?
                    .to_string(),
            ),
            "rgb" | "color" | "float" | "integer" => Value::Const(parse_vec3(c, v()?)?),
            "srgb" => {
                let s = v()?;
                let lin = if let Some(hex) = s.trim().strip_prefix('#') {
                    let n = u32::from_str_radix(hex, 16)
                        .map_err(|_| c.err(format!("`{s}` is not a #rrggbb colour")))?;
                    Vec3::new(
                        ((n >> 16) & 255) as f32,
                        ((n >> 8) & 255) as f32,
                        (n & 255) as f32,
                    ) / 255.0
                } else {
                    parse_vec3(c, s)?
                };
                Value::Const(Vec3::new(
                    srgb_to_linear(lin.x),
                    srgb_to_linear(lin.y),
                    srgb_to_linear(lin.z),
                ))
            }
            "spectrum" => Value::Const(spectrum(c, v()?)?),
            t => {
                return Err(c.err(format!(
                    "parameter `{name}` is a <{t}>; expected a colour, a float or a texture"
                )));
            }
        }))
    }

    /// Parameters given but never read (for the "ignored" warning).
    pub fn unused(&self) -> Vec<String> {
        let used = self.used.borrow();
        self.elem
            .children
            .iter()
            .filter(|c| VALUE_TAGS.contains(&c.tag.as_str()))
            .filter_map(|c| c.attr("name"))
            .filter(|n| !used.iter().any(|u| u == n))
            .map(String::from)
            .collect()
    }
}

/// `<point x= y= z=>` / `value="x, y, z"`; missing coordinates take `d`.
pub fn xyz(c: &Elem, d: f32) -> Result<Vec3, LoadError> {
    if let Some(v) = c.attr("value") {
        return parse_vec3(c, v);
    }
    let g = |k: &str| c.attr(k).map_or(Ok(d), |s| parse_f32(c, s));
    Ok(Vec3::new(g("x")?, g("y")?, g("z")?))
}

/// A `<spectrum>`: one value (uniform) or `wavelength:value` pairs (their mean, approximate).
fn spectrum(c: &Elem, s: &str) -> Result<Vec3, LoadError> {
    if !s.contains(':') {
        return Ok(Vec3::splat(parse_f32(c, s)?));
    }
    let mut sum = 0.0;
    let mut n = 0;
    for pair in s.split(',') {
        let (_, v) = pair
            .split_once(':')
            .ok_or_else(|| c.err(format!("`{pair}` is not wavelength:value")))?;
        sum += parse_f32(c, v)?;
        n += 1;
    }
    Ok(Vec3::splat(sum / n.max(1) as f32))
}
