//! Light selection (src/render/lights/): the light groups next-event estimation samples one
//! light each from partition the lights (finite and distant lights apart under the default
//! rule, one group under the power rule); at random receiving points, for both selection
//! rules and each group, the probabilities of the group's lights sum to one where the group
//! can reach the point (and its sampler then always returns a light of the group), equal the
//! frequencies with which `select` chooses them (chi-square with pooling, Šidák-corrected
//! over the points and groups), equal the probability `select` reports to the last bit, and
//! are never zero for a light that can light the point; and the density MIS uses for a
//! light found by a BSDF-sampled ray (traced to the light, or escaping toward the sun or
//! sky) equals the density of its group's light sample that produced that direction.

#[path = "common/chi2.rs"]
mod chi2;
mod support;

use epbr::accel::{Backend, Ray};
use epbr::math::sampler::Sampler;
use epbr::render::lights::{LightCtx, LightGroup, LightSampler};
use epbr::render::surface::SurfaceHit;
use epbr::render::world::World;
use epbr::scene::{Light, Mesh, Scene};
use glam::{Vec2, Vec3};
use support::*;

/// A hash-driven uniform number in [0, 1) (independent per (stream, index, dimension)).
fn uniform(stream: u32, i: u32, dim: u32) -> f32 {
    let mut s = Sampler::new(stream, i, dim);
    s.next_1d()
}

fn unit(stream: u32, i: u32) -> Vec3 {
    let z = 1.0 - 2.0 * uniform(stream, i, 0);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * uniform(stream, i, 1);
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Emissive quads of several sizes, orientations and sidedness, a strip of small emissive
/// triangles, point and spot lights, a sun disk, a directional light and a uniform sky.
fn many_lights() -> Scene {
    let mut meshes: Vec<Mesh> = Vec::new();
    let mut materials = vec![lambert(0.5)];
    for k in 0..6u32 {
        let mut m = lambert(0.2);
        m.emission = Vec3::new(1.0 + k as f32, 2.0, 0.5 + 0.3 * k as f32);
        m.emission_two_sided = k % 3 == 0;
        materials.push(m);
        let c = Vec3::new(
            k as f32 - 2.5,
            1.5 + 0.3 * k as f32,
            (k as f32 * 1.7).sin() * 2.0,
        );
        let n = unit(7, k);
        let u = n.any_orthonormal_vector() * (0.1 + 0.15 * k as f32);
        let v = n.cross(u);
        meshes.push(quad(c, u, v, k + 1));
    }
    // A strip of 40 small triangles (an LED strip), facing down.
    let mut strip = Mesh {
        name: "strip".into(),
        material: 1,
        ..Default::default()
    };
    for i in 0..20u32 {
        let x = -2.0 + 0.2 * i as f32;
        let base = strip.positions.len() as u32;
        strip.positions.extend([
            Vec3::new(x, 3.0, -1.0),
            Vec3::new(x + 0.2, 3.0, -1.0),
            Vec3::new(x + 0.2, 3.0, -0.98),
            Vec3::new(x, 3.0, -0.98),
        ]);
        strip.indices.push([base, base + 2, base + 1]);
        strip.indices.push([base, base + 3, base + 2]);
    }
    meshes.push(strip);
    let mut sc = scene(
        meshes,
        materials,
        camera(Vec3::new(0.0, 1.0, 6.0), Vec3::ZERO, 60.0),
        Some(Vec3::new(0.2, 0.3, 0.5)),
    );
    sc.lights = vec![
        Light::Point {
            position: Vec3::new(1.0, 2.0, 0.5),
            intensity: Vec3::new(3.0, 3.0, 2.0),
        },
        Light::Point {
            position: Vec3::new(-2.0, 0.5, -1.5),
            intensity: Vec3::splat(0.5),
        },
        Light::Spot {
            position: Vec3::new(0.0, 2.5, 0.0),
            direction: Vec3::new(0.2, -1.0, 0.1),
            intensity: Vec3::splat(20.0),
            inner_cone: 0.2,
            outer_cone: 0.5,
        },
        Light::Spot {
            position: Vec3::new(2.0, 0.3, 2.0),
            direction: Vec3::X,
            intensity: Vec3::splat(4.0),
            inner_cone: 0.0,
            outer_cone: 1.2,
        },
        Light::Sun {
            direction: Vec3::new(0.5, 0.6, -0.3).normalize(),
            half_angle: 0.05,
            radiance: Vec3::splat(300.0),
        },
        Light::Directional {
            direction: Vec3::new(-0.3, -1.0, 0.2).normalize(),
            irradiance: Vec3::splat(2.0),
        },
    ];
    sc
}

/// Receiving points in and around the lights, with random normals; every fourth one
/// takes light from both sides.
fn receivers(n: u32) -> Vec<LightCtx> {
    (0..n)
        .map(|i| LightCtx {
            p: Vec3::new(
                6.0 * uniform(3, i, 0) - 3.0,
                4.0 * uniform(3, i, 1) - 0.5,
                6.0 * uniform(3, i, 2) - 3.0,
            ),
            n: unit(5, i),
            transmits: i % 4 == 3,
        })
        .collect()
}

#[test]
fn groups_partition_the_lights() {
    let sc = many_lights();
    let n_finite = 6 * 2 + 40 + 4;
    for (strategy, groups) in [
        (
            LightSampler::Tree,
            vec![LightGroup::Finite, LightGroup::Distant],
        ),
        (LightSampler::Power, vec![LightGroup::All]),
    ] {
        let world = World::with_light_sampler(&sc, Backend::Bvh, strategy);
        let lights = &world.lights;
        assert_eq!(lights.groups(), &groups[..], "{strategy:?}");
        for l in 0..lights.len() as u32 {
            let g = lights.group_of(l);
            let want = match strategy {
                LightSampler::Power => LightGroup::All,
                _ if (l as usize) < n_finite => LightGroup::Finite,
                _ => LightGroup::Distant,
            };
            assert_eq!(g, want, "{strategy:?}: light {l}");
        }
    }
    // A scene with lights of one kind has one group (and draws what the former rule drew).
    let mut finite_only = many_lights();
    finite_only
        .lights
        .retain(|l| matches!(l, Light::Point { .. } | Light::Spot { .. }));
    finite_only.environment = None;
    let world = World::new(&finite_only, Backend::Bvh);
    assert_eq!(world.lights.groups(), &[LightGroup::Finite]);
}

#[test]
fn selection_probabilities_sum_to_one_and_match_frequencies() {
    let sc = many_lights();
    let points = receivers(40);
    let draws = 40_000u32;
    for strategy in [LightSampler::Tree, LightSampler::Power] {
        let world = World::with_light_sampler(&sc, Backend::Bvh, strategy);
        let lights = &world.lights;
        assert_eq!(lights.len(), 6 * 2 + 40 + 4 + 3, "light count");
        let groups = lights.groups().to_vec();
        let alpha = chi2::sidak(0.01, points.len() * groups.len());
        let mut sampled = 0;
        for (pi, ctx) in points.iter().enumerate() {
            for (gi, &group) in groups.iter().enumerate() {
                let what = format!("{strategy:?} point {pi} {group:?}");
                let pmf: Vec<f32> = (0..lights.len() as u32)
                    .map(|l| {
                        let p = lights.pmf(ctx, l);
                        if lights.group_of(l) == group { p } else { 0.0 }
                    })
                    .collect();
                let sum: f64 = pmf.iter().map(|&p| p as f64).sum();
                if sum == 0.0 {
                    // The group cannot reach the point: it takes no sample there.
                    for k in 0..100 {
                        let u = uniform(11 + pi as u32, k, 1 + gi as u32);
                        assert!(lights.select(ctx, group, u).is_none(), "{what}");
                    }
                    continue;
                }
                assert!((sum - 1.0).abs() < 1e-5, "{what}: sum {sum}");
                sampled += 1;
                let mut counts = vec![0u32; lights.len()];
                for k in 0..draws {
                    let u = uniform(11 + pi as u32, k, 1 + gi as u32);
                    let (l, p) = lights.select(ctx, group, u).expect("a light");
                    assert_eq!(lights.group_of(l), group, "{what}: light {l}");
                    assert_eq!(p, pmf[l as usize], "{what}: light {l}");
                    counts[l as usize] += 1;
                }
                let cells: Vec<(f64, f64)> = counts
                    .iter()
                    .zip(&pmf)
                    .map(|(&c, &p)| (c as f64, p as f64 * draws as f64))
                    .collect();
                let r = chi2::chi2_cells(&cells, 5.0);
                assert!(
                    r.p_value >= alpha && r.impossible.is_none(),
                    "{what} {ctx:?}: chi2 {} dof {} p {} < {alpha} {:?}\n{cells:?}",
                    r.statistic,
                    r.dof,
                    r.p_value,
                    r.impossible
                );
            }
        }
        // Most points are reached by every group (the sky reaches all of them).
        assert!(
            sampled >= points.len() * groups.len() * 3 / 4,
            "{strategy:?}: only {sampled} (point, group) pairs sampled"
        );
    }
}

/// The hierarchy never gives probability zero to a light that can light the point: checked
/// for the triangles (by their vertices) and the point lights, whose numbers follow the
/// documented order (emissive triangles in primitive order, then point and spot lights,
/// then directional and sun lights, then the environment).
#[test]
fn lights_that_can_contribute_are_never_skipped() {
    let sc = many_lights();
    let world = World::new(&sc, Backend::Bvh);
    let lights = &world.lights;
    let n_tris = 6 * 2 + 40;
    for ctx in receivers(400) {
        for (l, t) in world.triangles.iter().enumerate() {
            let n = (t.v1 - t.v0).cross(t.v2 - t.v0).normalize();
            let prim = l as u32;
            let li = lights.triangle_light(prim).expect("emissive");
            let two = sc.materials[world.prim_material[l] as usize].emission_two_sided;
            let visible = [t.v0, t.v1, t.v2, (t.v0 + t.v1 + t.v2) / 3.0]
                .iter()
                .any(|&v| {
                    let d = v - ctx.p;
                    (ctx.transmits || d.dot(ctx.n) > 1e-4) && (two || -d.dot(n) > 1e-4)
                });
            if visible {
                assert!(
                    lights.pmf(&ctx, li) > 0.0,
                    "triangle {l} skipped at {ctx:?}"
                );
            }
        }
        for (k, pos) in [Vec3::new(1.0, 2.0, 0.5), Vec3::new(-2.0, 0.5, -1.5)]
            .iter()
            .enumerate()
        {
            if ctx.transmits || (*pos - ctx.p).dot(ctx.n) > 1e-4 {
                assert!(
                    lights.pmf(&ctx, (n_tris + k) as u32) > 0.0,
                    "point {k} skipped"
                );
            }
        }
    }
}

#[test]
fn mis_densities_equal_the_sampling_densities() {
    let sc = many_lights();
    for strategy in [LightSampler::Tree, LightSampler::Power] {
        let world = World::with_light_sampler(&sc, Backend::Bvh, strategy);
        let lights = &world.lights;
        let (mut tris, mut traced, mut distant) = (0, 0, 0);
        for (pi, ctx) in receivers(60).iter().enumerate() {
            for k in 0..400u32 {
                let u_sel = uniform(21 + pi as u32, k, 0);
                let u = Vec2::new(uniform(21 + pi as u32, k, 1), uniform(21 + pi as u32, k, 2));
                let groups = lights.groups();
                let group = groups[k as usize % groups.len()];
                let Some(ls) = lights.sample(ctx, group, u_sel, u) else {
                    continue;
                };
                assert_eq!(lights.group_of(ls.light), group);
                assert!(ls.pdf > 0.0 && ls.pdf.is_finite());
                if ls.delta {
                    assert_eq!(ls.pdf, lights.pmf(ctx, ls.light));
                    continue;
                }
                match ls.point {
                    Some(lp) => {
                        tris += 1;
                        let q = lights.pdf_triangle(lp.prim, ctx, lp.p);
                        assert!(
                            (q / ls.pdf - 1.0).abs() < 1e-4,
                            "{strategy:?}: triangle pdf {q} vs sampled {}",
                            ls.pdf
                        );
                        // What the path tracer does when a BSDF ray finds the light.
                        let ray = Ray::new(ctx.p, ls.wi, f32::INFINITY);
                        if let Some(h) = world.intersect(&ray, u32::MAX) {
                            if h.prim == lp.prim {
                                traced += 1;
                                let hit = SurfaceHit::new(&world, &ray, &h);
                                let q = lights.pdf_triangle(h.prim, ctx, hit.p);
                                assert!((q / ls.pdf - 1.0).abs() < 1e-3, "traced {q} {}", ls.pdf);
                            }
                        }
                    }
                    None => {
                        distant += 1;
                        let q = lights.pdf_distant(ls.light, ctx, ls.wi);
                        assert!(
                            (q / ls.pdf - 1.0).abs() < 1e-5,
                            "{strategy:?}: distant pdf {q} vs sampled {}",
                            ls.pdf
                        );
                    }
                }
            }
        }
        assert!(
            tris > 1000 && traced > 500 && distant > 500,
            "{tris} {traced} {distant}"
        );
    }
}
