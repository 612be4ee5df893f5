//! Lighting a scene from the command line (`epbr render --env ...`), and the warning for a
//! scene that has no light at all.
//!
//! `--env constant:R,G,B` is a uniform sky of that radiance; `--env FILE.exr[:ROT[:SCALE]]` an
//! equirectangular map turned by ROT degrees about +Y (counter-clockwise seen from above,
//! exactly as `[environment] rotation_deg` of the scene file) and scaled by SCALE. The file is
//! the user's own: it is resolved from the current folder, not confined to the scene's.

use super::error::LoadError;
use crate::scene::environment::EnvironmentKind;
use crate::scene::{Environment, Scene};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The start of the warning for a scene without any light (removed when `--env` lights it).
pub const NO_LIGHT_WARNING: &str = "the scene has no light at all";

/// A parsed `--env` value.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum EnvSpec {
    Constant([f32; 3]),
    Map {
        path: PathBuf,
        rotation_deg: f32,
        scale: f32,
    },
}

impl std::str::FromStr for EnvSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let usage = "expected `constant:R,G,B` or `FILE.exr[:rotation_deg[:scale]]`";
        if let Some(rgb) = s.strip_prefix("constant:") {
            let v: Vec<f32> = rgb
                .split(',')
                .map(|x| x.trim().parse::<f32>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("`{s}`: R,G,B must be numbers ({usage})"))?;
            let c = match v[..] {
                [g] => [g; 3],
                [r, g, b] => [r, g, b],
                _ => return Err(format!("`{s}`: give one or three values ({usage})")),
            };
            if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(format!("`{s}`: radiance must be finite and >= 0"));
            }
            return Ok(EnvSpec::Constant(c));
        }
        // Up to two trailing numbers; the rest (which may hold ':') is the file.
        let mut parts: Vec<&str> = s.split(':').collect();
        let mut nums = Vec::new();
        while parts.len() > 1 && nums.len() < 2 {
            match parts.last().unwrap().parse::<f32>() {
                Ok(x) => {
                    nums.insert(0, x);
                    parts.pop();
                }
                Err(_) => break,
            }
        }
        let path = parts.join(":");
        if path.is_empty() {
            return Err(format!("`{s}`: no file ({usage})"));
        }
        let rotation_deg = nums.first().copied().unwrap_or(0.0);
        let scale = nums.get(1).copied().unwrap_or(1.0);
        if !rotation_deg.is_finite() || !(scale.is_finite() && scale >= 0.0) {
            return Err(format!(
                "`{s}`: rotation must be finite and scale finite and >= 0"
            ));
        }
        Ok(EnvSpec::Map {
            path: PathBuf::from(path),
            rotation_deg,
            scale,
        })
    }
}

impl EnvSpec {
    /// The environment this spec describes (reads the map).
    pub fn load(&self) -> Result<Environment, LoadError> {
        Ok(match self {
            EnvSpec::Constant(c) => Environment::constant(Vec3::from_array(*c)),
            EnvSpec::Map {
                path,
                rotation_deg,
                scale,
            } => {
                let (width, height, texels) =
                    super::image::load_environment_exr(path, Path::new("--env"))?;
                Environment {
                    kind: EnvironmentKind::Map {
                        width,
                        height,
                        texels,
                    },
                    rotation_y: rotation_deg.to_radians(),
                    scale: *scale,
                }
            }
        })
    }
}

/// Replace the scene's environment by `spec`'s (with a warning when it had one), and drop the
/// no-light warning.
pub fn apply(scene: &mut Scene, spec: &EnvSpec) -> Result<(), LoadError> {
    let env = spec.load()?;
    scene.warnings.retain(|w| !w.contains(NO_LIGHT_WARNING));
    if scene.environment.is_some() {
        scene
            .warnings
            .push("--env replaces the scene's own environment".into());
    }
    scene.environment = Some(env);
    Ok(())
}

/// Whether anything in the scene emits light: a light, an emissive material used by a mesh,
/// or an environment that is not black.
pub fn has_light(scene: &Scene) -> bool {
    if !scene.lights.is_empty() {
        return true;
    }
    if let Some(e) = &scene.environment {
        let bright = match &e.kind {
            EnvironmentKind::Constant(c) => c.max_element() > 0.0,
            EnvironmentKind::Map { texels, .. } => texels.iter().any(|t| t.max_element() > 0.0),
        };
        if bright && e.scale > 0.0 {
            return true;
        }
    }
    scene.meshes.iter().any(|m| {
        scene
            .materials
            .get(m.material as usize)
            .is_some_and(|mat| mat.is_emissive())
    })
}

/// The warning for a scene without light, naming how to light it.
pub fn no_light_warning(file: &Path) -> String {
    format!(
        "{}: {NO_LIGHT_WARNING} (no emitter, light or environment), so it renders black; light it with `--env constant:1,1,1` or `--env sky.exr[:rotation_deg[:scale]]`",
        file.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_forms() {
        assert_eq!(
            "constant:0.5,1,2".parse::<EnvSpec>().unwrap(),
            EnvSpec::Constant([0.5, 1.0, 2.0])
        );
        assert_eq!(
            "constant:3".parse::<EnvSpec>().unwrap(),
            EnvSpec::Constant([3.0; 3])
        );
        assert_eq!(
            "a/sky.exr:90:2.5".parse::<EnvSpec>().unwrap(),
            EnvSpec::Map {
                path: "a/sky.exr".into(),
                rotation_deg: 90.0,
                scale: 2.5
            }
        );
        assert_eq!(
            "sky.exr".parse::<EnvSpec>().unwrap(),
            EnvSpec::Map {
                path: "sky.exr".into(),
                rotation_deg: 0.0,
                scale: 1.0
            }
        );
        for bad in [
            "constant:1,2",
            "constant:x",
            "constant:-1",
            ":90",
            "sky.exr:1:-2",
        ] {
            assert!(bad.parse::<EnvSpec>().is_err(), "{bad}");
        }
    }
}
