//! A scene as Mitsuba 3 XML: `OUT/scene.xml`, meshes as binary PLY in `OUT/meshes/`, textures
//! and environment maps as float EXR in `OUT/textures/`. The plugins are those of the mapping
//! table the reader uses (`crate::loader::mitsuba::mapping`), chosen so that reading the
//! export back gives the same scene (the round-trip test): world-space meshes (identity
//! `to_world`), one BSDF per material, area emitters on the shapes of emissive materials.
//!
//! ePBR -> Mitsuba: k_s = 0, m = 0, t = 0 -> `diffuse`; m = 0, t = 0 -> `roughplastic`
//! (specular_reflectance = k_s, int_ior = eta, GGX alpha = r²; `plastic` when r = 0);
//! m > 0 -> `principled`; t > 0 -> `principledthin`; double-sided -> `twosided`; coverage
//! alpha -> `mask`; normal texture -> `normalmap`. What a target plugin cannot hold (k_s of a
//! metal or of glass, a specular, transmission or emission texture, tangents, a second UV set,
//! a cut-out threshold, the sun disk) is listed in the returned notes.

use crate::imageio::{Channel, OutputError, write_bytes_atomic};
use crate::loader::mitsuba::mapping::{self, Kind};
use crate::scene::environment::EnvironmentKind;
use crate::scene::{AlphaMode, Light, Material, Scene, TexRef, Texture, WrapMode};
use glam::{Mat4, Vec3, Vec4};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The plugins written besides the BSDFs (which come from `mapping::bsdf_for`); each must be
/// a row of the reader's mapping table, so what is exported is what the reader maps back.
pub const EXPORTED: &[(Kind, &str)] = &[
    (Kind::Shape, "ply"),
    (Kind::Bsdf, "twosided"),
    (Kind::Bsdf, "mask"),
    (Kind::Bsdf, "normalmap"),
    (Kind::Texture, "bitmap"),
    (Kind::Emitter, "area"),
    (Kind::Emitter, "point"),
    (Kind::Emitter, "spot"),
    (Kind::Emitter, "directional"),
    (Kind::Emitter, "constant"),
    (Kind::Emitter, "envmap"),
    (Kind::Sensor, "perspective"),
    (Kind::Film, "hdrfilm"),
    (Kind::Filter, "box"),
    (Kind::Integrator, "path"),
];

/// What the export writes besides the scene.
#[derive(Clone, Debug, Default)]
pub struct ExportOptions {
    /// Sampler sample count (default: the scene's, else 64).
    pub spp: Option<u32>,
    /// Integrator max_depth (default: the scene's, else -1 = unbounded).
    pub max_depth: Option<u32>,
}

/// What was written and what could not be expressed exactly.
#[derive(Clone, Debug, Default)]
pub struct ExportReport {
    pub xml: PathBuf,
    pub meshes: usize,
    pub textures: usize,
    pub notes: Vec<String>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn v3(v: Vec3) -> String {
    format!("{:?}, {:?}, {:?}", v.x, v.y, v.z)
}

fn safe_name(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    if t.is_empty() { "x".into() } else { t }
}

struct Writer<'a> {
    out: &'a Path,
    scene: &'a Scene,
    xml: String,
    textures: usize,
    notes: Vec<String>,
}

impl Writer<'_> {
    fn note(&mut self, s: String) {
        if !self.notes.contains(&s) {
            self.notes.push(s);
        }
    }

    /// Write a float RGBA EXR of `f` applied to every texel; returns its relative path.
    fn texture_file(
        &mut self,
        t: &Texture,
        f: impl Fn(Vec4) -> Vec4,
    ) -> Result<String, OutputError> {
        self.textures += 1;
        let rel = format!("textures/{:03}_{}.exr", self.textures, safe_name(&t.name));
        let px: Vec<Vec4> = t.texels.iter().map(f).collect();
        let ch = |name: &str, k: usize| Channel::f32(name, px.iter().map(|p| p[k]).collect());
        let chans = [ch("R", 0), ch("G", 1), ch("B", 2), ch("A", 3)];
        crate::imageio::exr::write_exr(&self.out.join(&rel), t.width, t.height, &chans)?;
        Ok(rel)
    }

    /// A `<texture type="bitmap">` element for `r`, with values mapped by `f`.
    fn bitmap(
        &mut self,
        name: &str,
        r: &TexRef,
        f: impl Fn(Vec4) -> Vec4,
    ) -> Result<String, OutputError> {
        let t = &self.scene.textures[r.texture as usize];
        let rel = self.texture_file(t, f)?;
        let wrap = |w: WrapMode| match w {
            WrapMode::Repeat => "repeat",
            WrapMode::MirroredRepeat => "mirror",
            WrapMode::ClampToEdge => "clamp",
        };
        if t.wrap_s != t.wrap_t {
            self.note(format!(
                "texture `{}`: Mitsuba has one wrap mode; the horizontal one is used",
                t.name
            ));
        }
        if r.texcoord != 0 {
            self.note(format!(
                "texture `{}`: the second UV set is not exported (set 0 is used)",
                t.name
            ));
        }
        let filter = match t.filter {
            crate::scene::texture::Filter::Nearest => "nearest",
            crate::scene::texture::Filter::Bilinear => "bilinear",
        };
        let mut s = format!(
            "<texture type=\"bitmap\" name=\"{name}\"><string name=\"filename\" value=\"{}\"/><boolean name=\"raw\" value=\"true\"/><string name=\"filter_type\" value=\"{filter}\"/><string name=\"wrap_mode\" value=\"{}\"/>",
            esc(&rel),
            wrap(t.wrap_s)
        );
        if r.offset != glam::Vec2::ZERO || r.scale != glam::Vec2::ONE || r.rotation != 0.0 {
            s += &format!(
                "<transform name=\"to_uv\"><scale x=\"{:?}\" y=\"{:?}\"/><rotate z=\"1\" angle=\"{:?}\"/><translate x=\"{:?}\" y=\"{:?}\"/></transform>",
                r.scale.x,
                r.scale.y,
                -r.rotation.to_degrees(),
                r.offset.x,
                r.offset.y
            );
        }
        s += "</texture>";
        Ok(s)
    }

    fn color(&mut self, name: &str, c: Vec3, t: &Option<TexRef>) -> Result<String, OutputError> {
        match t {
            None => Ok(format!("<rgb name=\"{name}\" value=\"{}\"/>", v3(c))),
            Some(r) => self.bitmap(name, r, |x| (x.truncate() * c).extend(1.0)),
        }
    }

    /// A float parameter: the factor, or the texture channel `k` times it, mapped by `g`.
    fn float(
        &mut self,
        name: &str,
        f: f32,
        t: &Option<TexRef>,
        k: usize,
        g: fn(f32) -> f32,
    ) -> Result<String, OutputError> {
        match t {
            None => Ok(format!("<float name=\"{name}\" value=\"{:?}\"/>", g(f))),
            Some(r) => self.bitmap(name, r, |x| Vec4::splat(g(x[k] * f)).with_w(1.0)),
        }
    }

    fn bsdf(&mut self, id: &str, m: &Material) -> Result<(), OutputError> {
        let label = format!("material `{}`", m.name);
        let base = m.base_color.truncate();
        let mr = &m.metallic_roughness_tex;
        let plugin = mapping::bsdf_for(m).plugin;
        let leaf = if plugin == "principledthin" {
            if m.metallic > 0.0 || m.specular != 1.0 {
                self.note(format!("{label}: metallic and k_s of a transmissive material are not exported (principledthin has neither)"));
            }
            format!(
                "<bsdf type=\"principledthin\">{}{}<float name=\"spec_trans\" value=\"{:?}\"/><float name=\"eta\" value=\"{:?}\"/></bsdf>",
                self.color("base_color", base, &m.base_color_tex)?,
                self.float("roughness", m.roughness, mr, 1, |x| x)?,
                m.transmission,
                m.ior
            )
        } else if plugin == "principled" {
            if m.specular != 1.0 {
                self.note(format!("{label}: k_s of a metallic material is not exported (principled has no specular weight)"));
            }
            format!(
                "<bsdf type=\"principled\">{}{}{}<float name=\"eta\" value=\"{:?}\"/></bsdf>",
                self.color("base_color", base, &m.base_color_tex)?,
                self.float("roughness", m.roughness, mr, 1, |x| x)?,
                self.float("metallic", m.metallic, mr, 2, |x| x)?,
                m.ior
            )
        } else if plugin == "diffuse" {
            format!(
                "<bsdf type=\"diffuse\">{}</bsdf>",
                self.color("reflectance", base, &m.base_color_tex)?
            )
        } else {
            let smooth = plugin == "plastic";
            let alpha = if smooth {
                String::new()
            } else {
                // Mitsuba's roughplastic takes a float alpha only (a texture is refused at
                // load): a roughness texture is exported as its mean alpha.
                let alpha = match mr {
                    None => m.roughness * m.roughness,
                    Some(r) => {
                        let t = &self.scene.textures[r.texture as usize];
                        let n = t.texels.len().max(1) as f32;
                        let mean = t
                            .texels
                            .iter()
                            .map(|x| (x[1] * m.roughness) * (x[1] * m.roughness))
                            .sum::<f32>()
                            / n;
                        self.note(format!("{label}: the roughness texture is exported as its mean alpha {mean:.4} (roughplastic takes no texture)"));
                        mean
                    }
                };
                format!(
                    "<float name=\"alpha\" value=\"{alpha:?}\"/><string name=\"distribution\" value=\"ggx\"/>"
                )
            };
            format!(
                "<bsdf type=\"{plugin}\">{}<rgb name=\"specular_reflectance\" value=\"{:?}\"/><float name=\"int_ior\" value=\"{:?}\"/><float name=\"ext_ior\" value=\"1.0\"/>{alpha}</bsdf>",
                self.color("diffuse_reflectance", base, &m.base_color_tex)?,
                m.specular,
                m.ior
            )
        };
        let mut b = leaf;
        if let Some(n) = &m.normal_tex {
            if m.normal_scale != 1.0 {
                self.note(format!(
                    "{label}: normal scale {} is baked into the exported normal map",
                    m.normal_scale
                ));
            }
            let s = m.normal_scale;
            let nm = self.bitmap("normalmap", n, |x| {
                let v = x.truncate() * 2.0 - Vec3::ONE;
                let v = Vec3::new(v.x * s, v.y * s, v.z).normalize_or(Vec3::Z);
                (v * 0.5 + Vec3::splat(0.5)).extend(1.0)
            })?;
            b = format!("<bsdf type=\"normalmap\">{nm}{b}</bsdf>");
        }
        // principledthin is two-sided already, and Mitsuba refuses to nest a transmissive
        // BSDF in twosided ("Only materials without a transmission component can be nested").
        if m.double_sided && plugin != "principledthin" {
            b = format!("<bsdf type=\"twosided\">{b}</bsdf>");
        }
        let coverage =
            m.base_color.w < 1.0 || m.base_color_tex.is_some() && m.alpha_mode != AlphaMode::Opaque;
        if m.alpha_mode != AlphaMode::Opaque && coverage {
            if let AlphaMode::Mask(c) = m.alpha_mode {
                self.note(format!(
                    "{label}: the alpha cut-out at {c} becomes Mitsuba's stochastic mask"
                ));
            }
            let op = match &m.base_color_tex {
                Some(r) => {
                    let a = m.base_color.w;
                    self.bitmap("opacity", r, |x| Vec4::splat(x.w * a).with_w(1.0))?
                }
                None => format!("<float name=\"opacity\" value=\"{:?}\"/>", m.base_color.w),
            };
            b = format!("<bsdf type=\"mask\">{op}{b}</bsdf>");
        }
        let b = b.replacen("<bsdf ", &format!("<bsdf id=\"{id}\" "), 1);
        writeln!(self.xml, "    {b}").unwrap();
        Ok(())
    }

    fn sensors(&mut self, spp: u32) {
        for c in &self.scene.cameras {
            let w = c.world_from_camera;
            // Mitsuba's frame: (-right, up, -back, origin).
            let m = Mat4::from_cols(-w.x_axis, w.y_axis, -w.z_axis, w.w_axis);
            let rows: Vec<String> = (0..4)
                .flat_map(|r| m.row(r).to_array())
                .map(|x| format!("{x:?}"))
                .collect();
            writeln!(
                self.xml,
                "    <sensor type=\"perspective\" id=\"{}\"><string name=\"fov_axis\" value=\"y\"/><float name=\"fov\" value=\"{:?}\"/><transform name=\"to_world\"><matrix value=\"{}\"/></transform><sampler type=\"independent\"><integer name=\"sample_count\" value=\"{spp}\"/></sampler><film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/><integer name=\"height\" value=\"{}\"/><rfilter type=\"box\"/><string name=\"pixel_format\" value=\"rgb\"/></film></sensor>",
                esc(&c.name),
                c.yfov.to_degrees(),
                rows.join(" "),
                c.width,
                c.height
            )
            .unwrap();
        }
    }

    fn lights(&mut self) -> Result<(), OutputError> {
        for l in &self.scene.lights {
            let s = match l {
                Light::Point {
                    position,
                    intensity,
                } => format!(
                    "<emitter type=\"point\"><point name=\"position\" value=\"{}\"/><rgb name=\"intensity\" value=\"{}\"/></emitter>",
                    v3(*position),
                    v3(*intensity)
                ),
                Light::Spot {
                    position,
                    direction,
                    intensity,
                    inner_cone,
                    outer_cone,
                } => {
                    let up = if direction.y.abs() < 0.9 {
                        Vec3::Y
                    } else {
                        Vec3::X
                    };
                    format!(
                        "<emitter type=\"spot\"><transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform><rgb name=\"intensity\" value=\"{}\"/><float name=\"cutoff_angle\" value=\"{:?}\"/><float name=\"beam_width\" value=\"{:?}\"/></emitter>",
                        v3(*position),
                        v3(*position + *direction),
                        v3(up),
                        v3(*intensity),
                        outer_cone.to_degrees(),
                        inner_cone.to_degrees()
                    )
                }
                Light::Directional {
                    direction,
                    irradiance,
                } => format!(
                    "<emitter type=\"directional\"><vector name=\"direction\" value=\"{}\"/><rgb name=\"irradiance\" value=\"{}\"/></emitter>",
                    v3(*direction),
                    v3(*irradiance)
                ),
                Light::Sun {
                    direction,
                    half_angle,
                    radiance,
                } => {
                    self.note("the sun disk is exported as a directional light of the same irradiance (sharper shadows)".into());
                    let solid = 2.0 * std::f32::consts::PI * (1.0 - half_angle.cos());
                    format!(
                        "<emitter type=\"directional\"><vector name=\"direction\" value=\"{}\"/><rgb name=\"irradiance\" value=\"{}\"/></emitter>",
                        v3(-*direction),
                        v3(*radiance * solid)
                    )
                }
            };
            writeln!(self.xml, "    {s}").unwrap();
        }
        if let Some(env) = &self.scene.environment {
            let s = match &env.kind {
                EnvironmentKind::Constant(c) => format!(
                    "<emitter type=\"constant\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                    v3(*c * env.scale)
                ),
                EnvironmentKind::Map {
                    width,
                    height,
                    texels,
                } => {
                    let t = Texture {
                        name: "environment".into(),
                        width: *width,
                        height: *height,
                        texels: texels
                            .iter()
                            .map(|t| t.extend(1.0))
                            .collect::<Vec<_>>()
                            .into(),
                        wrap_s: WrapMode::Repeat,
                        wrap_t: WrapMode::ClampToEdge,
                        filter: crate::scene::texture::Filter::Bilinear,
                    };
                    let rel = self.texture_file(&t, |x| x)?;
                    // Ours is Mitsuba's turned by pi (loader/mitsuba/emitters.rs).
                    let deg = (env.rotation_y - std::f32::consts::PI).to_degrees();
                    format!(
                        "<emitter type=\"envmap\"><string name=\"filename\" value=\"{}\"/><float name=\"scale\" value=\"{:?}\"/><transform name=\"to_world\"><rotate y=\"1\" angle=\"{deg:?}\"/></transform></emitter>",
                        esc(&rel),
                        env.scale
                    )
                }
            };
            writeln!(self.xml, "    {s}").unwrap();
        }
        Ok(())
    }
}

/// Export `scene` into folder `out` (created); see the module documentation.
pub fn export(
    scene: &Scene,
    out: &Path,
    opts: &ExportOptions,
) -> Result<ExportReport, OutputError> {
    for d in [out.to_path_buf(), out.join("meshes"), out.join("textures")] {
        std::fs::create_dir_all(&d).map_err(|e| OutputError::Io {
            path: d.clone(),
            source: e,
        })?;
    }
    for &(k, n) in EXPORTED {
        mapping::plugin(k, n);
    }
    let spp = opts.spp.or(scene.settings.spp).unwrap_or(64);
    let depth = opts
        .max_depth
        .or(scene.settings.max_depth)
        .map_or(-1, |d| d as i64);
    let mut w = Writer {
        out,
        scene,
        xml: String::new(),
        textures: 0,
        notes: Vec::new(),
    };
    writeln!(w.xml, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- Exported by epbr {} from `{}` ({} triangles). -->\n<scene version=\"3.0.0\">", env!("CARGO_PKG_VERSION"), esc(&scene.name), scene.triangle_count()).unwrap();
    writeln!(
        w.xml,
        "    <integrator type=\"path\"><integer name=\"max_depth\" value=\"{depth}\"/></integrator>"
    )
    .unwrap();
    w.sensors(spp);
    for (i, m) in scene.materials.iter().enumerate() {
        w.bsdf(&format!("mat{i}"), m)?;
    }
    w.lights()?;
    for (i, m) in scene.meshes.iter().enumerate() {
        let rel = format!("meshes/{i:05}_{}.ply", safe_name(&m.name));
        write_bytes_atomic(&out.join(&rel), &super::ply::ply_bytes(m))?;
        if !m.tangents.is_empty() || !m.uvs1.is_empty() {
            w.note(format!(
                "mesh `{}`: tangents and the second UV set are not exported",
                m.name
            ));
        }
        let mat = &scene.materials[m.material as usize];
        let emitter = if mat.is_emissive() {
            if mat.emission_two_sided {
                w.note(format!(
                    "material `{}`: two-sided emission is exported one-sided",
                    mat.name
                ));
            }
            format!(
                "<emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                v3(mat.emission)
            )
        } else {
            String::new()
        };
        let fnorm = if m.normals.is_empty() {
            "<boolean name=\"face_normals\" value=\"true\"/>"
        } else {
            ""
        };
        writeln!(
            w.xml,
            "    <shape type=\"ply\" id=\"{}\"><string name=\"filename\" value=\"{}\"/>{fnorm}<ref id=\"mat{}\"/>{emitter}</shape>",
            esc(&format!("{i}_{}", m.name)),
            esc(&rel),
            m.material
        )
        .unwrap();
    }
    w.xml += "</scene>\n";
    let xml = out.join("scene.xml");
    write_bytes_atomic(&xml, w.xml.as_bytes())?;
    Ok(ExportReport {
        xml,
        meshes: scene.meshes.len(),
        textures: w.textures,
        notes: w.notes,
    })
}
