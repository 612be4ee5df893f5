//! Importance sampling of the environment: by texel luminance times sin(theta) for maps,
//! uniformly over the sphere for a constant colour.

use crate::math::distribution::Distribution2D;
use crate::math::prefetch::prefetch;
use crate::math::{luminance, warp};
use crate::scene::environment::{Environment, EnvironmentKind, neighbourhood_max};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

pub struct EnvSampler {
    env: Environment,
    dist: Option<Distribution2D>,
    mean_luminance: f32,
}

impl EnvSampler {
    /// `None` for an environment that emits nothing.
    pub fn new(env: &Environment) -> Option<Self> {
        match &env.kind {
            EnvironmentKind::Constant(c) => {
                let l = luminance(*c * env.scale);
                (l > 0.0).then(|| EnvSampler {
                    env: env.clone(),
                    dist: None,
                    mean_luminance: l,
                })
            }
            EnvironmentKind::Map {
                width,
                height,
                texels,
            } => {
                let (w, h) = (*width as usize, *height as usize);
                let mut weights = Vec::with_capacity(w * h);
                let mut sum = 0.0f64;
                for y in 0..h {
                    let s = (PI * (y as f32 + 0.5) / h as f32).sin();
                    for x in 0..w {
                        // The bilinear radiance's bound over the texel (positive
                        // wherever the radiance is), so MIS never meets a zero density.
                        let l = luminance(neighbourhood_max(
                            *width, *height, texels, x as u32, y as u32,
                        ))
                        .max(0.0);
                        sum += (luminance(texels[y * w + x]).max(0.0) * s) as f64;
                        weights.push(l * s);
                    }
                }
                // Mean radiance over the sphere: sum l sin dtheta dphi / (4 pi).
                let mean = (sum * (PI as f64 / h as f64) * (2.0 * PI as f64 / w as f64)
                    / (4.0 * PI as f64)) as f32
                    * env.scale;
                (mean > 0.0).then(|| EnvSampler {
                    env: env.clone(),
                    dist: Some(Distribution2D::new(&weights, w, h)),
                    mean_luminance: mean,
                })
            }
        }
    }

    pub fn mean_luminance(&self) -> f32 {
        self.mean_luminance
    }

    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        self.env.radiance(dir)
    }

    /// Direction and solid-angle density.
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        match &self.dist {
            None => Some((
                warp::square_to_uniform_sphere(u),
                warp::uniform_sphere_pdf(),
            )),
            Some(d) => {
                let (uv, pdf_uv) = d.sample(u);
                self.prefetch_texels(uv);
                let sin_t = (PI * uv.y).sin();
                if !(sin_t > 0.0) || !(pdf_uv > 0.0) {
                    return None;
                }
                Some((
                    self.env.uv_to_direction(uv.x, uv.y),
                    pdf_uv / (2.0 * PI * PI * sin_t),
                ))
            }
        }
    }

    /// Ask for the cache lines of the texels a bilinear lookup at `uv` reads: the caller of
    /// [`EnvSampler::sample`] looks up the radiance in the sampled direction, and the
    /// direction's sines and cosines and their inverse (uv and back, five libm calls) now
    /// run while those lines arrive. The texels of the direction's uv, which may differ from
    /// `uv` by a rounding: a hint, it changes no result.
    #[inline]
    fn prefetch_texels(&self, uv: Vec2) {
        if let EnvironmentKind::Map {
            width,
            height,
            texels,
        } = &self.env.kind
        {
            let (w, h) = (*width as usize, *height as usize);
            // (Float-to-integer conversions saturate: no wrap, a hint needs none.)
            let x0 = ((uv.x * w as f32 - 0.5) as usize).min(w - 1);
            let y0 = ((uv.y * h as f32 - 0.5) as usize).min(h - 1);
            let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
            for y in [y0, y1] {
                if let (Some(a), Some(b)) = (texels.get(y * w + x0), texels.get(y * w + x1)) {
                    prefetch(a);
                    prefetch(b);
                }
            }
        }
    }

    /// Ask for the cache lines of the sampling distribution that [`EnvSampler::sample`] at
    /// `u` will read (a large map's are misses, perf on the large interior), for a path some
    /// lanes ahead (`wavefront::pipeline::environment_ahead`). A hint only. (Its texels too,
    /// tried: the bilinear lookup's misses fell, but the stage was no faster.)
    #[inline]
    pub fn prefetch_sample(&self, u: Vec2) {
        if let Some(d) = &self.dist {
            d.prefetch_sample(u);
        }
    }

    pub fn pdf(&self, dir: Vec3) -> f32 {
        match &self.dist {
            None => warp::uniform_sphere_pdf(),
            Some(d) => {
                let (u, v) = self.env.direction_to_uv(dir);
                let sin_t = (PI * v).sin();
                if sin_t <= 0.0 {
                    0.0
                } else {
                    d.pdf(Vec2::new(u, v)) / (2.0 * PI * PI * sin_t)
                }
            }
        }
    }
}
