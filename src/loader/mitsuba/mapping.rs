//! The one table of how Mitsuba 3 plugins and parameters map to ePBR, used by the reader
//! (which plugins exist, how exact each is) and by the exporter (which plugin writes each
//! ePBR concept), and printed as the table of docs/mitsuba.md (a test keeps them equal).

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Shape,
    Bsdf,
    Texture,
    Emitter,
    Sensor,
    Film,
    Filter,
    Integrator,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exactness {
    Exact,
    Approximate,
}

pub struct Entry {
    pub kind: Kind,
    pub plugin: &'static str,
    /// Mitsuba parameters read.
    pub params: &'static str,
    /// What it becomes in epbr.
    pub epbr: &'static str,
    pub exactness: Exactness,
    /// What is lost (for approximate entries) or how it is done.
    pub note: &'static str,
}

use Exactness::{Approximate as A, Exact as E};
use Kind::*;

pub const TABLE: &[Entry] = &[
    Entry {
        kind: Shape,
        plugin: "obj",
        params: "filename, face_normals, flip_normals, flip_tex_coords, to_world",
        epbr: "mesh (project OBJ reader; v flipped as Mitsuba does)",
        exactness: E,
        note: "no normals: angle-weighted vertex normals, as Mitsuba",
    },
    Entry {
        kind: Shape,
        plugin: "ply",
        params: "filename, face_normals, flip_normals, to_world",
        epbr: "mesh (x y z, nx ny nz, u v / s t; polygons as fans)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Shape,
        plugin: "serialized",
        params: "filename, shape_index, face_normals, flip_normals, to_world",
        epbr: "mesh (format 3 and 4, zlib)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Shape,
        plugin: "rectangle",
        params: "to_world, flip_normals",
        epbr: "two triangles, [-1,1]^2 at z=0 facing +Z",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Shape,
        plugin: "cube",
        params: "to_world, flip_normals",
        epbr: "12 triangles, [-1,1]^3",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Shape,
        plugin: "sphere",
        params: "center, radius, to_world, flip_normals",
        epbr: "UV sphere of 96x48 quads with exact normals",
        exactness: A,
        note: "tessellated (silhouette within 0.05 % of the radius)",
    },
    Entry {
        kind: Shape,
        plugin: "disk",
        params: "to_world, flip_normals",
        epbr: "fan of 96 triangles",
        exactness: A,
        note: "tessellated",
    },
    Entry {
        kind: Bsdf,
        plugin: "diffuse",
        params: "reflectance",
        epbr: "a = reflectance, k_s = 0 (pure Lambert), one-sided",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Bsdf,
        plugin: "twosided",
        params: "(nested bsdf)",
        epbr: "double_sided = true",
        exactness: E,
        note: "a second, different back BSDF is replaced by the front one",
    },
    Entry {
        kind: Bsdf,
        plugin: "conductor",
        params: "eta, k, material, specular_reflectance",
        epbr: "m = 1, a = F0 = ((eta-1)^2+k^2)/((eta+1)^2+k^2) x specular_reflectance, r = 0",
        exactness: A,
        note: "Schlick Fresnel from F0 instead of the complex Fresnel (differs at grazing angles)",
    },
    Entry {
        kind: Bsdf,
        plugin: "roughconductor",
        params: "eta, k, material, specular_reflectance, alpha (alpha_u, alpha_v), distribution",
        epbr: "as conductor, r = sqrt(alpha)",
        exactness: A,
        note: "Schlick Fresnel; beckmann rendered as GGX of the same alpha; anisotropy at the geometric mean",
    },
    Entry {
        kind: Bsdf,
        plugin: "plastic",
        params: "diffuse_reflectance, specular_reflectance, int_ior, ext_ior",
        epbr: "a = diffuse_reflectance, k_s = mean(specular_reflectance), eta = int_ior/ext_ior, r = 0",
        exactness: A,
        note: "no internal scattering or (1-F) on the diffuse layer",
    },
    Entry {
        kind: Bsdf,
        plugin: "roughplastic",
        params: "as plastic + alpha, distribution",
        epbr: "as plastic, r = sqrt(alpha)",
        exactness: A,
        note: "as plastic; beckmann as GGX",
    },
    Entry {
        kind: Bsdf,
        plugin: "dielectric",
        params: "int_ior, ext_ior",
        epbr: "t = 1, a = 1, eta = int_ior/ext_ior, r = 0, thin (warning)",
        exactness: A,
        note: "thick glass rendered as a thin pane (no refraction)",
    },
    Entry {
        kind: Bsdf,
        plugin: "thindielectric",
        params: "int_ior, ext_ior",
        epbr: "t = 1, a = 1, eta = int_ior/ext_ior, r = 0",
        exactness: A,
        note: "ePBR's thin pane reflects once (no inter-reflection inside the slab)",
    },
    Entry {
        kind: Bsdf,
        plugin: "roughdielectric",
        params: "int_ior, ext_ior, alpha, distribution",
        epbr: "as dielectric, r = sqrt(alpha), thin (warning)",
        exactness: A,
        note: "thick rough glass rendered as a thin rough pane",
    },
    Entry {
        kind: Bsdf,
        plugin: "principled",
        params: "base_color, roughness, metallic, spec_trans, eta, specular",
        epbr: "a, r = roughness, m, t = spec_trans, eta (else from specular), k_s = 1",
        exactness: A,
        note: "sheen, clearcoat, anisotropy, spec_tint dropped (warned); spec_trans as thin glass",
    },
    Entry {
        kind: Bsdf,
        plugin: "principledthin",
        params: "base_color, roughness, spec_trans, eta",
        epbr: "a, r, t = spec_trans, eta, two-sided",
        exactness: A,
        note: "diff_trans, sheen, anisotropy dropped (warned)",
    },
    Entry {
        kind: Bsdf,
        plugin: "mask",
        params: "opacity (float or texture), (nested bsdf)",
        epbr: "alpha = opacity, stochastic coverage (BLEND)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Bsdf,
        plugin: "normalmap",
        params: "normalmap (raw bitmap), (nested bsdf)",
        epbr: "tangent-space normal texture",
        exactness: A,
        note: "tangents from UV derivatives (MikkTSpace-like), not Mitsuba's dp/du frame",
    },
    Entry {
        kind: Bsdf,
        plugin: "bumpmap",
        params: "(nested bsdf)",
        epbr: "the nested BSDF, bumps not rendered (warning)",
        exactness: A,
        note: "height maps are not converted",
    },
    Entry {
        kind: Bsdf,
        plugin: "blendbsdf",
        params: "(two nested bsdfs)",
        epbr: "the first BSDF (warning)",
        exactness: A,
        note: "the blend is not rendered",
    },
    Entry {
        kind: Bsdf,
        plugin: "null",
        params: "",
        epbr: "invisible surface (alpha 0)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Texture,
        plugin: "bitmap",
        params: "filename, filter_type, wrap_mode, raw, to_uv",
        epbr: "texture (sRGB-decoded unless raw); float parameters use its luminance",
        exactness: E,
        note: "to_uv with shear keeps only scale and offset (warning)",
    },
    Entry {
        kind: Texture,
        plugin: "checkerboard",
        params: "color0, color1, to_uv",
        epbr: "2x2 nearest-filtered repeating texture",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Emitter,
        plugin: "area",
        params: "radiance",
        epbr: "emission of the shape's material (front face)",
        exactness: E,
        note: "textured radiance not supported",
    },
    Entry {
        kind: Emitter,
        plugin: "point",
        params: "intensity, position, to_world",
        epbr: "Light::Point (W/sr)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Emitter,
        plugin: "spot",
        params: "intensity, cutoff_angle, beam_width, to_world",
        epbr: "Light::Spot, inner = beam_width, outer = cutoff_angle",
        exactness: A,
        note: "glTF's smooth falloff instead of Mitsuba's linear one between the angles",
    },
    Entry {
        kind: Emitter,
        plugin: "directional",
        params: "irradiance, direction, to_world",
        epbr: "Light::Directional (W/m^2)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Emitter,
        plugin: "constant",
        params: "radiance",
        epbr: "constant environment",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Emitter,
        plugin: "envmap",
        params: "filename (EXR), scale, to_world",
        epbr: "environment map; Mitsuba's u = 0 looks down -Z, ours u = 0.5: rotation_y = pi + the to_world turn about +Y",
        exactness: E,
        note: "a to_world that is not a turn about +Y is resampled (bilinear)",
    },
    Entry {
        kind: Sensor,
        plugin: "perspective",
        params: "fov, fov_axis, to_world, near_clip, far_clip",
        epbr: "pinhole camera, yfov from fov and fov_axis; image-right = -local X",
        exactness: E,
        note: "near/far clip not applied (warning when set)",
    },
    Entry {
        kind: Sensor,
        plugin: "thinlens",
        params: "as perspective",
        epbr: "pinhole camera",
        exactness: A,
        note: "no depth of field (warning)",
    },
    Entry {
        kind: Film,
        plugin: "hdrfilm",
        params: "width, height, rfilter",
        epbr: "resolution",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Filter,
        plugin: "box",
        params: "",
        epbr: "epbr's one-pixel box",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Filter,
        plugin: "gaussian",
        params: "stddev",
        epbr: "one-pixel box (warning)",
        exactness: A,
        note: "slightly sharper images",
    },
    Entry {
        kind: Filter,
        plugin: "tent",
        params: "",
        epbr: "one-pixel box (warning)",
        exactness: A,
        note: "slightly sharper images",
    },
    Entry {
        kind: Integrator,
        plugin: "path",
        params: "max_depth",
        epbr: "path tracer; max_depth (same count; -1 = the default 64)",
        exactness: E,
        note: "",
    },
    Entry {
        kind: Integrator,
        plugin: "volpath",
        params: "max_depth",
        epbr: "path tracer",
        exactness: A,
        note: "no media",
    },
    Entry {
        kind: Integrator,
        plugin: "prb",
        params: "max_depth",
        epbr: "path tracer",
        exactness: E,
        note: "",
    },
];

/// The entry of BSDF plugin `ty`.
pub fn bsdf(ty: &str) -> Option<&'static Entry> {
    find(Kind::Bsdf, ty)
}

pub fn find(kind: Kind, ty: &str) -> Option<&'static Entry> {
    TABLE.iter().find(|e| e.kind == kind && e.plugin == ty)
}

/// The BSDF plugin the exporter writes for an ePBR material (the table read backwards, so
/// that the reader maps it back exactly): transmissive -> `principledthin`, metallic ->
/// `principled`, k_s = 0 -> `diffuse`, else `plastic` (smooth) or `roughplastic`.
pub fn bsdf_for(m: &crate::scene::Material) -> &'static Entry {
    let name = if m.transmission > 0.0 || m.transmission_tex.is_some() {
        "principledthin"
    } else if m.metallic > 0.0 {
        "principled"
    } else if m.specular == 0.0 && m.specular_tex.is_none() {
        "diffuse"
    } else if m.roughness == 0.0 && m.metallic_roughness_tex.is_none() {
        "plastic"
    } else {
        "roughplastic"
    };
    bsdf(name).expect("every exported plugin is in the table")
}

/// The entry of a plugin the exporter writes (panics if the table lacks it: a test covers
/// every exported kind).
pub fn plugin(kind: Kind, ty: &str) -> &'static Entry {
    find(kind, ty).unwrap_or_else(|| panic!("{ty} is missing from the mapping table"))
}

/// Mitsuba's named indices of refraction (the common ones).
pub fn named_ior(name: &str) -> Option<f32> {
    Some(match name {
        "vacuum" => 1.0,
        "air" => 1.000277,
        "water" => 1.333,
        "acetone" => 1.36,
        "ethanol" => 1.361,
        "glycerol" => 1.4729,
        "bk7" => 1.5046,
        "acrylic glass" => 1.49,
        "polypropylene" => 1.49,
        "polycarbonate" => 1.58,
        "pet" => 1.575,
        "diamond" => 2.419,
        "sapphire" => 1.77,
        "fused quartz" => 1.458,
        _ => return None,
    })
}

/// F0 (linear RGB) of Mitsuba's named conductors; "none" is the perfect mirror.
pub fn named_conductor_f0(name: &str) -> Option<Vec3> {
    Some(match name {
        "none" => Vec3::ONE,
        "Au" => Vec3::new(1.0, 0.71, 0.29),
        "Ag" => Vec3::new(0.95, 0.93, 0.88),
        "Cu" | "CuZn" => Vec3::new(0.95, 0.64, 0.54),
        "Al" => Vec3::new(0.91, 0.92, 0.92),
        "Cr" => Vec3::new(0.55, 0.56, 0.55),
        "Fe" => Vec3::new(0.56, 0.57, 0.58),
        _ => return None,
    })
}

/// The table as Markdown (the body of docs/mitsuba.md's table).
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| kind | plugin | parameters read | epbr | exact? | notes |\n|---|---|---|---|---|---|\n",
    );
    for e in TABLE {
        s += &format!(
            "| {:?} | `{}` | {} | {} | {} | {} |\n",
            e.kind,
            e.plugin,
            e.params,
            e.epbr,
            if e.exactness == Exactness::Exact {
                "exact"
            } else {
                "approximate"
            },
            e.note
        );
    }
    s
}
