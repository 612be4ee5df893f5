"""Render a glTF scene with Blender Cycles (the PyPI `bpy` module) with settings matched to
epbr's, and write a linear float EXR (R, G, B). Run with the Python of .venv-blender:

  .venv-blender/bin/python benches/cycles_render.py SCENE.gltf OUT.exr --spp N
        [--width W --height H] [--max-depth D] [--threads T] [--seed S] [--json PATH]

Matched settings (measured facts in benches/README.md): the scene comes in through Blender's
own glTF importer (`bpy.ops.import_scene.gltf`, lighting mode "Standard": 683 lm/W, as epbr);
Cycles on the CPU; max_bounces = max depth - 2 (epbr counts segments including the camera
ray, as Mitsuba); every per-type bounce limit as high; no clamping (direct and indirect 0);
no denoising; no adaptive sampling; no light threshold; caustics on; a 1-pixel box filter; a
black world (the glTF has no environment); punctual lights made punctual again (the importer
gives point and spot lights a radius and the sun an angle of 0 here; epbr's are points and a
delta direction). Prints and optionally writes a JSON with the render time.
"""
import argparse
import json
import os
import resource
import sys
import time


def cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('scene')
    ap.add_argument('out')
    ap.add_argument('--spp', type=int, required=True)
    ap.add_argument('--width', type=int, default=256)
    ap.add_argument('--height', type=int, default=144)
    ap.add_argument('--max-depth', type=int, default=8)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--time-limit', type=float, default=0.0,
                    help='stop after this many seconds (Cycles time_limit; spp is then the cap)')
    ap.add_argument('--json')
    a = ap.parse_args()

    import bpy
    t_load = time.perf_counter()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=os.path.abspath(a.scene), export_import_convert_lighting_mode='SPEC')
    sc = bpy.context.scene
    cams = [o for o in sc.objects if o.type == 'CAMERA']
    if not cams:
        sys.exit(f'{a.scene}: no camera')
    sc.camera = cams[0]
    for o in sc.objects:
        if o.type == 'LIGHT':
            l = o.data
            if l.type in ('POINT', 'SPOT'):
                l.shadow_soft_size = 0.0
            elif l.type == 'SUN':
                l.angle = 0.0
    # A black world.
    world = bpy.data.worlds.new('black')
    world.use_nodes = True
    bg = world.node_tree.nodes.get('Background')
    bg.inputs['Color'].default_value = (0, 0, 0, 1)
    bg.inputs['Strength'].default_value = 0.0
    sc.world = world

    r = sc.render
    r.engine = 'CYCLES'
    r.resolution_x, r.resolution_y, r.resolution_percentage = a.width, a.height, 100
    r.threads_mode = 'FIXED'
    r.threads = a.threads
    r.use_persistent_data = False
    r.film_transparent = False
    r.filter_size = 1.0  # with the BOX filter below: one pixel
    cy = sc.cycles
    cy.device = 'CPU'
    cy.samples = a.spp
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.seed = a.seed
    cy.time_limit = a.time_limit
    cy.max_bounces = a.max_depth - 2
    for k in ('diffuse_bounces', 'glossy_bounces', 'transmission_bounces', 'volume_bounces',
              'transparent_max_bounces'):
        setattr(cy, k, a.max_depth - 2)
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.light_sampling_threshold = 0.0
    cy.caustics_reflective = True
    cy.caustics_refractive = True
    cy.blur_glossy = 0.0
    cy.pixel_filter_type = 'BOX'
    cy.filter_width = 1.0
    sc.view_settings.view_transform = 'Standard'
    sc.view_settings.look = 'None'
    sc.view_settings.exposure = 0.0
    sc.view_settings.gamma = 1.0
    r.image_settings.file_format = 'OPEN_EXR'
    r.image_settings.color_depth = '32'
    r.image_settings.exr_codec = 'ZIP'
    r.image_settings.color_mode = 'RGB'
    r.filepath = os.path.abspath(a.out)
    load_s = time.perf_counter() - t_load

    c0, t0 = cpu_s(), time.perf_counter()
    bpy.ops.render.render(write_still=True)
    wall, cpu = time.perf_counter() - t0, cpu_s() - c0
    info = dict(renderer='cycles', blender=bpy.app.version_string, spp=a.spp, seed=a.seed,
                width=a.width, height=a.height, max_bounces=cy.max_bounces, threads=a.threads,
                render_s=wall, cpu_s=cpu, load_s=load_s, time_limit=a.time_limit)
    print(json.dumps(info))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(info, f, indent=1)


if __name__ == '__main__':
    main()
