//! The job file (TOML): which scenes, how many views of each, the variations, the budget,
//! the splits, all driven by one seed. Unknown keys, empty or reversed ranges, probabilities
//! outside [0, 1] and missing scenes are errors that name the file and the key.
//! `docs/dataset.md` documents every key with its default.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A closed range `[lo, hi]` of a sampled value (`lo == hi` fixes it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Range(pub f32, pub f32);

impl Range {
    pub fn lerp(&self, u: f32) -> f32 {
        self.0 + (self.1 - self.0) * u
    }
    fn check(&self, key: &str, min: f32, max: f32) -> Result<(), String> {
        if !(self.0.is_finite() && self.1.is_finite()) || self.0 > self.1 {
            return Err(format!(
                "`{key}` = [{}, {}] is empty (the first bound must not exceed the second)",
                self.0, self.1
            ));
        }
        if self.0 < min || self.1 > max {
            return Err(format!(
                "`{key}` = [{}, {}] leaves the allowed range [{min}, {max}]",
                self.0, self.1
            ));
        }
        Ok(())
    }
}

/// The whole job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    /// The dataset's name (in dataset.json).
    pub name: String,
    /// The one seed every variation and every view's render seed derive from.
    #[serde(default)]
    pub seed: u32,
    #[serde(default)]
    pub render: RenderSection,
    #[serde(default)]
    pub budget: Budget,
    #[serde(default)]
    pub split: Split,
    #[serde(default)]
    pub cameras: Cameras,
    #[serde(default)]
    pub lighting: Lighting,
    #[serde(default)]
    pub materials: Materials,
    #[serde(rename = "scene")]
    pub scenes: Vec<SceneEntry>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// Image size of every view (the scene's camera size when absent).
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// Image sizes `[[W, H], ...]` to draw one from per view (uniformly, from the view's own
    /// random stream); excludes `width`/`height`. `--width`/`--height` still override.
    pub sizes: Option<Vec<[u32; 2]>>,
    #[serde(default = "default_depth")]
    pub max_depth: u32,
    /// Store the channels that allow it as half floats.
    #[serde(default)]
    pub half: bool,
}

fn default_depth() -> u32 {
    12
}

impl Default for RenderSection {
    fn default() -> Self {
        RenderSection {
            width: None,
            height: None,
            sizes: None,
            max_depth: default_depth(),
            half: false,
        }
    }
}

/// Samples per view: a fixed count, or until a noise level is reached (with a cap).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Fixed samples per pixel (when `target_noise` is absent).
    #[serde(default = "default_spp")]
    pub spp: u32,
    /// Stop when `sqrt(mean(var / (mean^2 + 0.01)))` over pixels and channels falls below
    /// this (var = the variance of the pixel mean).
    pub target_noise: Option<f32>,
    /// Cap with `target_noise`.
    #[serde(default = "default_max_spp")]
    pub max_spp: u32,
    /// Samples before the noise is first measured.
    #[serde(default = "default_min_spp")]
    pub min_spp: u32,
}

fn default_spp() -> u32 {
    16
}
fn default_max_spp() -> u32 {
    1024
}
fn default_min_spp() -> u32 {
    4
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            spp: default_spp(),
            target_noise: None,
            max_spp: default_max_spp(),
            min_spp: default_min_spp(),
        }
    }
}

/// How views are assigned to train / val / test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Split {
    #[serde(default)]
    pub by: SplitBy,
    #[serde(default = "default_train")]
    pub train: f32,
    #[serde(default = "default_other")]
    pub val: f32,
    #[serde(default = "default_other")]
    pub test: f32,
}

fn default_train() -> f32 {
    0.8
}
fn default_other() -> f32 {
    0.1
}

impl Default for Split {
    fn default() -> Self {
        Split {
            by: SplitBy::Scene,
            train: default_train(),
            val: default_other(),
            test: default_other(),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitBy {
    /// Every view of a scene has the scene's split (no scene leaks across splits).
    #[default]
    Scene,
    /// Each view draws its own split.
    View,
}

/// Where the cameras come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cameras {
    #[serde(default)]
    pub mode: CameraMode,
    /// Vertical field of view (sampled cameras; scene cameras keep theirs unless given).
    pub yfov_deg: Option<Range>,
    /// Eye height above the lowest point of the scene, in scene units.
    #[serde(default = "default_height")]
    pub height: Range,
    /// Pitch (up positive), degrees.
    #[serde(default = "default_pitch")]
    pub pitch_deg: Range,
    /// Region the eye is sampled in (scene units); default: the scene's bounding box.
    pub region_min: Option<[f32; 3]>,
    pub region_max: Option<[f32; 3]>,
    /// No probe ray may hit closer than this (scene units).
    #[serde(default = "default_clearance")]
    pub min_clearance: f32,
    /// The median distance seen through the view must be at least this (scene units).
    #[serde(default = "default_view_distance")]
    pub min_view_distance: f32,
    /// Fraction of rays through the view that must hit geometry.
    #[serde(default = "default_coverage")]
    pub min_coverage: f32,
    /// Distinct objects the rays through the view must see.
    #[serde(default = "default_objects")]
    pub min_objects: u32,
    /// Largest fraction of probe rays that may hit the back of a one-sided surface (a
    /// camera behind a wall or inside an object sees backs).
    #[serde(default = "default_backfaces")]
    pub max_backfaces: f32,
    /// Candidates tried per view before the constraint is declared impossible.
    #[serde(default = "default_attempts")]
    pub max_attempts: u32,
}

fn default_height() -> Range {
    Range(1.2, 1.8)
}
fn default_pitch() -> Range {
    Range(-20.0, 10.0)
}
fn default_clearance() -> f32 {
    0.3
}
fn default_view_distance() -> f32 {
    1.0
}
fn default_coverage() -> f32 {
    0.9
}
fn default_objects() -> u32 {
    3
}
fn default_backfaces() -> f32 {
    0.02
}
fn default_attempts() -> u32 {
    2000
}

impl Default for Cameras {
    fn default() -> Self {
        Cameras {
            mode: CameraMode::Scene,
            yfov_deg: None,
            height: default_height(),
            pitch_deg: default_pitch(),
            region_min: None,
            region_max: None,
            min_clearance: default_clearance(),
            min_view_distance: default_view_distance(),
            min_coverage: default_coverage(),
            min_objects: default_objects(),
            max_backfaces: default_backfaces(),
            max_attempts: default_attempts(),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraMode {
    /// The scene's own cameras, in turn.
    #[default]
    Scene,
    /// Sampled inside the room (the probe-ray test of `cameras.rs`).
    Sample,
}

/// Lighting variations (absent = unchanged).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lighting {
    /// Environment rotation about +Y, degrees (counter-clockwise seen from above, as
    /// `docs/conventions.md`); the sun turns with it.
    pub env_rotation_deg: Option<Range>,
    /// Environment radiance multiplier.
    pub env_intensity: Option<Range>,
    /// Sun elevation above the horizon, degrees (replaces the scene's).
    pub sun_elevation_deg: Option<Range>,
    /// Multiplier of each light's power (punctual lights, the sun and emissive materials),
    /// drawn per light.
    pub light_power: Option<Range>,
    /// Colour of each light as a blackbody temperature in kelvin, drawn per light
    /// (normalised to the light's original luminance).
    pub light_temperature_k: Option<Range>,
}

/// Material variations (absent = unchanged). Emissive materials are left alone (their
/// emission varies with `lighting.light_power`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Materials {
    /// Per-channel multiplier of the base colour factor (clamped to [0, 1]).
    pub albedo_scale: Option<Range>,
    /// Offset added to the roughness factor (clamped to [0, 1]).
    pub roughness_offset: Option<Range>,
    /// Offset added to the metallic factor (clamped to [0, 1]).
    pub metallic_offset: Option<Range>,
    /// Materials (name patterns, `*` and `?`) never varied.
    #[serde(default)]
    pub exclude: Vec<String>,
    /// Turn matching materials into clear glass with this probability each.
    pub glass: Option<Swap>,
    /// Turn matching materials into a mirror with this probability each.
    pub mirror: Option<Swap>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Swap {
    /// Name patterns of the candidate materials.
    pub materials: Vec<String>,
    pub probability: f32,
    /// Roughness of the new surface.
    #[serde(default = "zero_range")]
    pub roughness: Range,
}

fn zero_range() -> Range {
    Range(0.0, 0.0)
}

/// One scene of the job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneEntry {
    /// Relative to the job file.
    pub path: PathBuf,
    pub views: u32,
    /// This scene's split (with `split.by = "scene"`); drawn from the seed when absent.
    pub split: Option<SplitName>,
    /// Replaces the job's `[cameras]` for this scene.
    pub cameras: Option<Cameras>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitName {
    Train,
    Val,
    Test,
}

/// Command-line overrides that shrink a job for a trial (part of every view's
/// fingerprint).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Overrides {
    pub spp: Option<u32>,
    pub width: Option<u32>,
    pub height: Option<u32>,
}

/// `--shard K/N`: this process renders the views v with v mod N = K.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "--shard `{s}` must be K/N with 0 <= K < N (as SLURM_ARRAY_TASK_ID with --array=0-(N-1), or JOB_COMPLETION_INDEX)"
            )
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    pub fn owns(&self, view: u32) -> bool {
        view % self.count == self.index
    }
}

/// A job read from its file, with the folder its paths are relative to.
#[derive(Clone, Debug)]
pub struct LoadedJob {
    pub job: Job,
    pub path: PathBuf,
    pub dir: PathBuf,
}

impl LoadedJob {
    /// The scene file or folder of entry `i`.
    pub fn scene_path(&self, i: usize) -> PathBuf {
        self.dir.join(&self.job.scenes[i].path)
    }

    /// Total number of views.
    pub fn view_count(&self) -> u32 {
        self.job.scenes.iter().map(|s| s.views).sum()
    }

    /// The scene entry of global view `v` and the view's index within that scene.
    pub fn locate(&self, v: u32) -> (usize, u32) {
        let mut first = 0;
        for (i, s) in self.job.scenes.iter().enumerate() {
            if v < first + s.views {
                return (i, v - first);
            }
            first += s.views;
        }
        panic!("view {v} is past the job's {} views", self.view_count())
    }

    /// The camera section that applies to scene entry `i`.
    pub fn cameras(&self, i: usize) -> &Cameras {
        self.job.scenes[i]
            .cameras
            .as_ref()
            .unwrap_or(&self.job.cameras)
    }
}

/// Read and check a job file.
pub fn load(path: &Path) -> Result<LoadedJob, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read job file {}: {e}", path.display()))?;
    let job: Job = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let loaded = LoadedJob {
        job,
        path: path.to_path_buf(),
        dir,
    };
    check(&loaded).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(loaded)
}

fn check(l: &LoadedJob) -> Result<(), String> {
    let j = &l.job;
    if j.scenes.is_empty() {
        return Err("the job names no `[[scene]]`".into());
    }
    for (i, s) in j.scenes.iter().enumerate() {
        if s.views == 0 {
            return Err(format!(
                "scene {} (`{}`) has `views = 0`",
                i,
                s.path.display()
            ));
        }
        let p = l.scene_path(i);
        if !p.exists() {
            return Err(format!(
                "scene {} (`{}`): {} does not exist",
                i,
                s.path.display(),
                p.display()
            ));
        }
        check_cameras(s.cameras.as_ref().unwrap_or(&j.cameras))
            .map_err(|e| format!("scene {} (`{}`): {e}", i, s.path.display()))?;
    }
    for (k, v) in [
        ("render.width", j.render.width),
        ("render.height", j.render.height),
    ] {
        if v == Some(0) {
            return Err(format!("`{k}` must be at least 1"));
        }
    }
    if let Some(sizes) = &j.render.sizes {
        if j.render.width.is_some() || j.render.height.is_some() {
            return Err(
                "`render.sizes` and `render.width`/`render.height` exclude each other: give one"
                    .into(),
            );
        }
        if sizes.is_empty() {
            return Err("`render.sizes` is empty: give at least one [W, H]".into());
        }
        if let Some(s) = sizes
            .iter()
            .find(|s| s[0] == 0 || s[1] == 0 || s[0] > 16384 || s[1] > 16384)
        {
            return Err(format!(
                "`render.sizes` entry [{}, {}]: each side must be in 1..=16384",
                s[0], s[1]
            ));
        }
    }
    if j.render.max_depth == 0 || j.render.max_depth > 1024 {
        return Err("`render.max_depth` must be in 1..=1024".into());
    }
    let b = &j.budget;
    if b.spp == 0 || b.max_spp == 0 || b.min_spp == 0 || b.min_spp > b.max_spp {
        return Err(
            "`budget`: spp, min_spp and max_spp must be at least 1, min_spp <= max_spp".into(),
        );
    }
    if let Some(t) = b.target_noise {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!("`budget.target_noise` = {t} must be positive"));
        }
    }
    let sp = &j.split;
    let total = sp.train + sp.val + sp.test;
    if [sp.train, sp.val, sp.test].iter().any(|f| *f < 0.0) || (total - 1.0).abs() > 1e-4 {
        return Err(format!(
            "`split`: train, val and test must be non-negative and add up to 1 (they add up to {total})"
        ));
    }
    let lt = &j.lighting;
    for (k, r, lo, hi) in [
        (
            "lighting.env_rotation_deg",
            lt.env_rotation_deg,
            -3600.0,
            3600.0,
        ),
        ("lighting.env_intensity", lt.env_intensity, 0.0, 1e6),
        (
            "lighting.sun_elevation_deg",
            lt.sun_elevation_deg,
            -90.0,
            90.0,
        ),
        ("lighting.light_power", lt.light_power, 0.0, 1e6),
        (
            "lighting.light_temperature_k",
            lt.light_temperature_k,
            1000.0,
            40000.0,
        ),
        (
            "materials.albedo_scale",
            j.materials.albedo_scale,
            0.0,
            100.0,
        ),
        (
            "materials.roughness_offset",
            j.materials.roughness_offset,
            -1.0,
            1.0,
        ),
        (
            "materials.metallic_offset",
            j.materials.metallic_offset,
            -1.0,
            1.0,
        ),
    ] {
        if let Some(r) = r {
            r.check(k, lo, hi)?;
        }
    }
    for (k, s) in [
        ("materials.glass", &j.materials.glass),
        ("materials.mirror", &j.materials.mirror),
    ] {
        if let Some(s) = s {
            if !(0.0..=1.0).contains(&s.probability) {
                return Err(format!(
                    "`{k}.probability` = {} must be in [0, 1]",
                    s.probability
                ));
            }
            if s.materials.is_empty() {
                return Err(format!("`{k}.materials` is empty"));
            }
            s.roughness.check(&format!("{k}.roughness"), 0.0, 1.0)?;
        }
    }
    Ok(())
}

fn check_cameras(c: &Cameras) -> Result<(), String> {
    if let Some(f) = c.yfov_deg {
        f.check("cameras.yfov_deg", 1.0, 170.0)?;
    }
    c.height.check("cameras.height", -1e6, 1e6)?;
    c.pitch_deg.check("cameras.pitch_deg", -89.0, 89.0)?;
    if let (Some(a), Some(b)) = (c.region_min, c.region_max) {
        if (0..3).any(|k| a[k] > b[k]) {
            return Err(format!(
                "`cameras.region_min` {a:?} exceeds `region_max` {b:?}"
            ));
        }
    }
    for (k, v) in [
        ("cameras.min_coverage", c.min_coverage),
        ("cameras.max_backfaces", c.max_backfaces),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(format!("`{k}` = {v} must be in [0, 1]"));
        }
    }
    if c.min_clearance < 0.0 || c.min_view_distance < 0.0 {
        return Err("`cameras.min_clearance` and `min_view_distance` must not be negative".into());
    }
    if c.max_attempts == 0 {
        return Err("`cameras.max_attempts` must be at least 1".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs() {
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in ["4/3", "3/3", "1/0", "x/2", "1", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard::parse("1/3").unwrap();
        assert!(s.owns(4) && !s.owns(5));
    }
}
