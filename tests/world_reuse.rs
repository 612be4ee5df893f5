//! A dataset renders many views of a scene around one acceleration structure: a world
//! assembled from reused geometry after the lights, materials and camera changed renders
//! exactly what a world built from scratch for the changed scene renders.

mod support;

use epbr::accel::Backend;
use epbr::dataset::job::{Lighting, Materials, Range, Swap};
use epbr::dataset::variations::{BaseState, apply, sample};
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{render_ids, render_pass};
use std::path::Path;

fn film(world: &World, w: u32, h: u32) -> Film {
    let settings = support::settings(2, 4);
    let rays = RayGen::new(&world.scene.cameras[0], w, h);
    let mut f = Film::new(w, h);
    render_ids(world, &rays, &mut f);
    render_pass(
        world,
        &rays,
        &epbr::render::RenderSettings {
            width: w,
            height: h,
            ..settings
        },
        &mut f,
        0,
        2,
        &|_| {},
    );
    f
}

#[test]
fn reused_geometry_renders_like_a_new_world() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/living-room");
    let mut scene = epbr::loader::load_scene(&dir).unwrap();
    let base = BaseState::of(&scene);
    let lighting = Lighting {
        env_rotation_deg: Some(Range(10.0, 350.0)),
        env_intensity: Some(Range(0.5, 2.0)),
        sun_elevation_deg: Some(Range(20.0, 60.0)),
        light_power: Some(Range(0.5, 2.0)),
        light_temperature_k: Some(Range(2700.0, 6500.0)),
    };
    let materials = Materials {
        albedo_scale: Some(Range(0.5, 1.5)),
        roughness_offset: Some(Range(-0.3, 0.3)),
        metallic_offset: Some(Range(0.0, 0.5)),
        exclude: vec![],
        glass: Some(Swap {
            materials: vec!["*".into()],
            probability: 0.3,
            roughness: Range(0.0, 0.0),
        }),
        mirror: Some(Swap {
            materials: vec!["*".into()],
            probability: 0.3,
            roughness: Range(0.0, 0.1),
        }),
    };
    let geometry = World::new(&scene, Backend::preferred()).into_geometry();
    let v = sample(&base, &lighting, &materials, 5, 3);
    assert!(v.materials.iter().any(|m| m.swap.is_some()), "{v:?}");
    apply(&base, &v, &mut scene);
    scene.cameras.swap(0, 1);
    let (w, h) = (24, 16);
    let reused = World::assemble(&scene, geometry);
    let a = film(&reused, w, h);
    let fresh = World::new(&scene, Backend::preferred());
    let b = film(&fresh, w, h);
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        assert_eq!(p.sum, q.sum);
        assert_eq!(p.x, q.x);
    }
    // And the variation changed the image (it is not a no-op).
    let geometry = reused.into_geometry();
    let plain = epbr::loader::load_scene(&dir).unwrap();
    let mut plain = plain;
    plain.cameras.swap(0, 1);
    let c = film(&World::assemble(&plain, geometry), w, h);
    assert!(a.pixels.iter().zip(&c.pixels).any(|(p, q)| p.sum != q.sum));
}
