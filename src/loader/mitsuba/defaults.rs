//! `<default name=... value=...>` and `$name` substitution, and the upgrade of scenes older
//! than version 2.0 (Mitsuba 0.5/0.6 wrote camelCase names) to Mitsuba 3's snake_case, done in
//! memory with a warning as Mitsuba 3 itself does.

use super::parse::Elem;
use crate::loader::error::LoadError;
use std::collections::HashMap;

/// Values of `$name` parameters.
pub type Params = HashMap<String, String>;

/// Collect every `<default>` (first one wins, in document order, after any value given by the
/// caller) and remove them from the tree.
pub fn collect_defaults(e: &mut Elem, params: &mut Params) -> Result<(), LoadError> {
    let mut kept = Vec::with_capacity(e.children.len());
    for mut c in std::mem::take(&mut e.children) {
        if c.tag == "default" {
            let (Some(n), Some(v)) = (c.attr("name"), c.attr("value")) else {
                return Err(c.err("<default> needs a name and a value"));
            };
            params.entry(n.to_string()).or_insert_with(|| v.to_string());
        } else {
            collect_defaults(&mut c, params)?;
            kept.push(c);
        }
    }
    e.children = kept;
    Ok(())
}

/// Replace `$name` in every attribute value. A `$name` without a value is an error naming
/// where it is used.
pub fn substitute(e: &mut Elem, params: &Params) -> Result<(), LoadError> {
    let (file, line) = (e.file.clone(), e.line);
    for (_, v) in e.attrs.iter_mut() {
        if !v.contains('$') {
            continue;
        }
        let mut out = String::with_capacity(v.len());
        let mut rest = v.as_str();
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let n = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..n];
            if name.is_empty() {
                out.push('$');
            } else {
                match params.get(name) {
                    Some(val) => out.push_str(val),
                    None => {
                        return Err(LoadError::Invalid {
                            file: file.as_ref().clone(),
                            message: format!(
                                "line {line}: ${name} has no value: add <default name=\"{name}\" value=\"...\"/>"
                            ),
                        });
                    }
                }
            }
            rest = &after[n..];
        }
        out.push_str(rest);
        *v = out;
    }
    for c in &mut e.children {
        substitute(c, params)?;
    }
    Ok(())
}

/// Major and minor version of a `version="x.y.z"` attribute.
pub fn version(scene: &Elem) -> Result<(u32, u32), LoadError> {
    let Some(v) = scene.attr("version") else {
        return Err(scene.err("<scene> needs a version attribute (e.g. version=\"3.0.0\")"));
    };
    let mut it = v.split('.').map(|p| p.trim().parse::<u32>());
    match (it.next(), it.next()) {
        (Some(Ok(a)), Some(Ok(b))) => Ok((a, b)),
        (Some(Ok(a)), None) => Ok((a, 0)),
        _ => Err(scene.err(format!("version `{v}` is not of the form x.y.z"))),
    }
}

/// camelCase to snake_case, an upper-case run counting as one word (`intIOR` -> `int_ior`).
pub fn snake_case(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len() + 4);
    for i in 0..c.len() {
        let up = c[i].is_ascii_uppercase();
        if up && i > 0 {
            let prev_low = c[i - 1].is_ascii_lowercase() || c[i - 1].is_ascii_digit();
            let next_low = c.get(i + 1).is_some_and(|n| n.is_ascii_lowercase());
            if prev_low || (c[i - 1].is_ascii_uppercase() && next_low) {
                out.push('_');
            }
        }
        out.push(c[i].to_ascii_lowercase());
    }
    out
}

/// Rewrite a pre-2.0 tree: parameter names (`name` attributes) to snake_case, `<lookAt>` to
/// `<lookat>`. Returns how many names changed.
pub fn upgrade(e: &mut Elem) -> usize {
    let mut n = 0;
    if e.tag == "lookAt" {
        e.tag = "lookat".into();
        n += 1;
    }
    for (k, v) in e.attrs.iter_mut() {
        if k == "name" {
            let s = snake_case(v);
            if s != *v {
                *v = s;
                n += 1;
            }
        }
    }
    for c in &mut e.children {
        n += upgrade(c);
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake() {
        for (a, b) in [
            ("intIOR", "int_ior"),
            ("specularReflectance", "specular_reflectance"),
            ("toWorld", "to_world"),
            ("maxDepth", "max_depth"),
            ("fov", "fov"),
            ("alphaU", "alpha_u"),
            ("nearClip", "near_clip"),
        ] {
            assert_eq!(snake_case(a), b);
        }
    }
}
