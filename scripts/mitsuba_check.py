#!/usr/bin/env python3
"""Does Mitsuba 3 render what epbr renders? Small scenes that exercise the Mitsuba mapping
(src/loader/mitsuba/mapping.rs), each rendered by epbr, exported with `epbr export mitsuba`,
rendered by Mitsuba 3, and compared in means and per pixel.

Usage (from the repository root; needs the bench venv: scripts/setup_python.sh bench, and a
release build: cargo build --release):
  .venv/bin/python scripts/mitsuba_check.py [--scenes a,b] [--spp 1024] [--res 64]
        [--variant scalar_rgb] [--json docs/mitsuba_check.json] [--work out/mitsuba_check]

For every scene (written by this script into WORK/NAME/: a glTF, its textures and a
scene.toml):
  1. epbr renders it (--sampler independent, so var.* is the variance of each pixel mean);
  2. `epbr export mitsuba` writes WORK/NAME/mitsuba/scene.xml;
  3. Mitsuba renders that export in --seeds independent passes (their spread gives each
     pixel's variance); some scenes also render a hand-written Mitsuba XML read by epbr
     (the reader's direction).
Comparison (linear RGB, float64): the image means with their standard errors and the z of
their difference; per pixel z = (a - b) / sqrt(var_a + var_b) and the fraction of pixels with
|z| > 4 (a Gaussian gives 6e-5; with 16 seeds Mitsuba's variance has 15 degrees of freedom, so
expect up to ~0.2 %); 8x8-pixel blocks: the largest relative difference of block means and
its z. A scene agrees when every channel's |z_mean| < 4 and at most 1 % of pixels have
|z| > 4. The JSON records every number, the versions and the load.
"""
import argparse
import base64
import datetime
import json
import math
import os
import struct
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
import compare  # noqa: E402  (EXR reading)

# ----------------------------------------------------------------------------- images
def write_exr(path, arr):
    import OpenImageIO as oiio
    arr = np.ascontiguousarray(arr, dtype=np.float32)
    h, w, c = arr.shape
    spec = oiio.ImageSpec(w, h, c, oiio.FLOAT)
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(arr)
    out.close()


def write_png(path, arr8):
    import OpenImageIO as oiio
    arr8 = np.ascontiguousarray(arr8, dtype=np.uint8)
    h, w, c = arr8.shape
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(w, h, c, oiio.UINT8))
    out.write_image(arr8)
    out.close()


# ----------------------------------------------------------------------------- glTF
class Gltf:
    """A minimal glTF 2.0 writer: triangle meshes, ePBR materials, PNG textures."""

    def __init__(self):
        self.bin = bytearray()
        self.j = dict(asset=dict(version='2.0', generator='epbr scripts/mitsuba_check.py'),
                      scene=0, scenes=[dict(nodes=[])], nodes=[], meshes=[], materials=[],
                      accessors=[], bufferViews=[], buffers=[], extensionsUsed=[])

    def _ext(self, name):
        if name not in self.j['extensionsUsed']:
            self.j['extensionsUsed'].append(name)

    def _acc(self, arr, typ, comp, target):
        arr = np.ascontiguousarray(arr)
        while len(self.bin) % 4:
            self.bin.append(0)
        off = len(self.bin)
        self.bin += arr.tobytes()
        self.j['bufferViews'].append(dict(buffer=0, byteOffset=off, byteLength=arr.nbytes, target=target))
        a = dict(bufferView=len(self.j['bufferViews']) - 1, componentType=comp, count=len(arr), type=typ)
        if typ == 'VEC3' and comp == 5126:
            a['min'] = arr.min(axis=0).tolist()
            a['max'] = arr.max(axis=0).tolist()
        self.j['accessors'].append(a)
        return len(self.j['accessors']) - 1

    def texture(self, png, nearest=True):
        j = self.j
        j.setdefault('images', []).append(dict(uri=png))
        f = 9728 if nearest else 9729
        j.setdefault('samplers', []).append(dict(magFilter=f, minFilter=f, wrapS=10497, wrapT=10497))
        j.setdefault('textures', []).append(dict(source=len(j['images']) - 1, sampler=len(j['samplers']) - 1))
        return len(j['textures']) - 1

    def material(self, name, albedo=(0.8, 0.8, 0.8), r=1.0, m=0.0, t=0.0, ior=1.5, ks=1.0,
                 emission=None, tex=None, transform=None, double_sided=True):
        pbr = dict(baseColorFactor=list(albedo) + [1.0], roughnessFactor=r, metallicFactor=m)
        ext = {}
        if tex is not None:
            info = dict(index=tex)
            if transform is not None:
                info['extensions'] = dict(KHR_texture_transform=transform)
                self._ext('KHR_texture_transform')
            pbr['baseColorTexture'] = info
        if t > 0:
            ext['KHR_materials_transmission'] = dict(transmissionFactor=t)
        if ior != 1.5:
            ext['KHR_materials_ior'] = dict(ior=ior)
        if ks != 1.0:
            ext['KHR_materials_specular'] = dict(specularFactor=ks)
        mat = dict(name=name, pbrMetallicRoughness=pbr, doubleSided=double_sided)
        if emission is not None:
            s = max(emission)
            mat['emissiveFactor'] = [c / s for c in emission]
            ext['KHR_materials_emissive_strength'] = dict(emissiveStrength=s)
        for k in ext:
            self._ext(k)
        if ext:
            mat['extensions'] = ext
        self.j['materials'].append(mat)
        return len(self.j['materials']) - 1

    def mesh(self, name, pos, nrm, uv, idx, material):
        attrs = dict(POSITION=self._acc(np.asarray(pos, np.float32), 'VEC3', 5126, 34962),
                     NORMAL=self._acc(np.asarray(nrm, np.float32), 'VEC3', 5126, 34962),
                     TEXCOORD_0=self._acc(np.asarray(uv, np.float32), 'VEC2', 5126, 34962))
        ind = self._acc(np.asarray(idx, np.uint32).reshape(-1), 'SCALAR', 5125, 34963)
        self.j['meshes'].append(dict(name=name, primitives=[dict(attributes=attrs, indices=ind, material=material)]))
        self.j['nodes'].append(dict(name=name, mesh=len(self.j['meshes']) - 1))
        self.j['scenes'][0]['nodes'].append(len(self.j['nodes']) - 1)

    def quad(self, name, corner, eu, ev, material):
        """A rectangle corner + s eu + t ev, UV (s, t), facing eu x ev."""
        c, eu, ev = (np.asarray(x, np.float64) for x in (corner, eu, ev))
        n = np.cross(eu, ev)
        n /= np.linalg.norm(n)
        pos = [c, c + eu, c + eu + ev, c + ev]
        uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
        self.mesh(name, pos, [n] * 4, uv, [0, 1, 2, 0, 2, 3], material)

    def sphere(self, name, center, radius, material, nu=64, nv=32):
        pos, nrm, uv, idx = [], [], [], []
        for j in range(nv + 1):
            th = math.pi * j / nv
            for i in range(nu + 1):
                ph = 2 * math.pi * i / nu
                d = np.array([math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)])
                pos.append(np.asarray(center) + radius * d)
                nrm.append(d)
                uv.append((i / nu, j / nv))
        for j in range(nv):
            for i in range(nu):
                a, b = j * (nu + 1) + i, (j + 1) * (nu + 1) + i
                idx += [a, b, a + 1, a + 1, b, b + 1]
        self.mesh(name, pos, nrm, uv, idx, material)

    def write(self, path):
        j = dict(self.j)
        if not j['extensionsUsed']:
            del j['extensionsUsed']
        j['buffers'] = [dict(byteLength=len(self.bin),
                             uri='data:application/octet-stream;base64,' + base64.b64encode(bytes(self.bin)).decode())]
        with open(path, 'w') as f:
            json.dump(j, f)


def checker_png(path, n=8):
    """An n x n texture of distinct colours (any shift, flip or rotation shows)."""
    img = np.zeros((n, n, 3), np.uint8)
    for y in range(n):
        for x in range(n):
            img[y, x] = (40 + 200 * x // (n - 1), 40 + 200 * y // (n - 1), 230 if (x + y) % 2 else 30)
    write_png(path, img)


def sky_exr(path, w=512, h=256):
    """An equirectangular map in epbr's convention (+Y up, the centre column looks down -Z,
    u grows toward +X) with a warm blob toward -Z, a green one toward +X, a blue sky."""
    v = (np.arange(h) + 0.5) / h
    u = (np.arange(w) + 0.5) / w
    th = v[:, None] * math.pi
    ph = (u[None, :] - 0.5) * 2 * math.pi
    d = np.stack([np.sin(th) * np.sin(ph), np.cos(th) + 0 * ph, -np.sin(th) * np.cos(ph)], axis=-1)
    img = np.zeros((h, w, 3))
    img += np.clip(d[..., 1:2], 0, 1) * np.array([0.3, 0.5, 1.0]) + 0.15
    for c, col, k in [((0, 0.3, -1), (6.0, 3.0, 1.0), 40), ((1, 0.2, 0), (0.5, 5.0, 0.5), 60),
                      ((-0.7, 0.5, 0.7), (1.0, 0.5, 4.0), 30)]:
        c = np.asarray(c) / np.linalg.norm(c)
        img += np.exp(k * ((d @ c) - 1))[..., None] * np.asarray(col)
    write_exr(path, img.astype(np.float32))


# ----------------------------------------------------------------------------- scenes
def toml_camera(origin, target, yfov, w, h, up=(0, 1, 0)):
    f = lambda v: '[' + ', '.join(repr(float(x)) for x in v) + ']'
    return (f'[[camera]]\nname = "main"\norigin = {f(origin)}\ntarget = {f(target)}\nup = {f(up)}\n'
            f'yfov_deg = {yfov}\nwidth = {w}\nheight = {h}\n')


def room(g, albedo=(0.7, 0.7, 0.7), size=2.0):
    """An open-fronted box [-size, size]^2 x [0, 2 size] (floor y = 0), facing +Z."""
    s = size
    wall = g.material('wall', albedo=albedo, ks=0.0)
    g.quad('floor', (-s, 0, s), (2 * s, 0, 0), (0, 0, -2 * s), wall)
    g.quad('back', (-s, 0, -s), (2 * s, 0, 0), (0, 2 * s, 0), wall)
    g.quad('left', (-s, 0, s), (0, 0, -2 * s), (0, 2 * s, 0), g.material('red', albedo=(0.6, 0.1, 0.1), ks=0.0))
    g.quad('right', (s, 0, -s), (0, 0, 2 * s), (0, 2 * s, 0), g.material('green', albedo=(0.1, 0.6, 0.1), ks=0.0))
    g.quad('ceiling', (-s, 2 * s, -s), (2 * s, 0, 0), (0, 0, 2 * s), wall)


def scene_uv_transform(d, res, depth):
    """A textured plane seen head-on, KHR_texture_transform offset + scale + rotation."""
    g = Gltf()
    checker_png(os.path.join(d, 'checker.png'))
    t = g.texture('checker.png')
    mat = g.material('textured', tex=t, ks=0.0,
                     transform=dict(offset=[0.3, 0.1], scale=[2.0, 1.5], rotation=0.3))
    g.quad('plane', (-1, -1, 0), (2, 0, 0), (0, 2, 0), mat)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[environment]\nconstant = [1.0, 1.0, 1.0]\n'
            + toml_camera((0, 0, 3), (0, 0, 0), 40.0, res, res))


def scene_uv_offset(d, res, depth):
    """The same plane with an offset only (Mitsuba's to_uv translation)."""
    g = Gltf()
    checker_png(os.path.join(d, 'checker.png'))
    t = g.texture('checker.png')
    mat = g.material('textured', tex=t, ks=0.0, transform=dict(offset=[0.3, 0.1]))
    g.quad('plane', (-1, -1, 0), (2, 0, 0), (0, 2, 0), mat)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[environment]\nconstant = [1.0, 1.0, 1.0]\n'
            + toml_camera((0, 0, 3), (0, 0, 0), 40.0, res, res))


def scene_fov_axis(d, res, depth):
    """A wide image (2:1) of the textured plane: the exported fov along y, Mitsuba's aspect."""
    body = scene_uv_offset(d, res, depth).split('[[camera]]')[0]
    return body + toml_camera((0.3, 0.2, 2.5), (0, 0, 0), 50.0, 2 * res, res)


def scene_area_light(d, res, depth):
    """A room lit by a ceiling quad light (front face down), a diffuse box."""
    g = Gltf()
    room(g)
    lamp = g.material('lamp', albedo=(0, 0, 0), ks=0.0, emission=(12.0, 10.0, 8.0), double_sided=False)
    g.quad('lamp', (-0.5, 3.99, -0.5), (1, 0, 0), (0, 0, 1), lamp)
    box = g.material('box', albedo=(0.6, 0.6, 0.2), ks=0.0)
    g.quad('box_top', (-0.6, 1.0, 0.4), (1.2, 0, 0), (0, 0, -1.2), box)
    g.quad('box_front', (-0.6, 0.0, 0.4), (1.2, 0, 0), (0, 1.0, 0), box)
    g.quad('box_left', (-0.6, 0.0, -0.8), (0, 0, 1.2), (0, 1.0, 0), box)
    g.write(os.path.join(d, 'scene.gltf'))
    return '[[model]]\npath = "scene.gltf"\n' + toml_camera((0, 2, 7.5), (0, 1.6, 0), 40.0, res, res)


def scene_point_light(d, res, depth):
    g = Gltf()
    room(g)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[[light]]\ntype = "point"\nposition = [0.5, 3.0, 0.5]\n'
            'intensity = [10.0, 8.0, 6.0]\n' + toml_camera((0, 2, 7.5), (0, 1.6, 0), 40.0, res, res))


def scene_spot_light(d, res, depth):
    g = Gltf()
    room(g)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[[light]]\ntype = "spot"\nposition = [0.0, 3.8, 0.0]\n'
            'direction = [0.2, -1.0, -0.3]\nintensity = [30.0, 30.0, 30.0]\ninner_cone_deg = 15.0\n'
            'outer_cone_deg = 35.0\n' + toml_camera((0, 2, 7.5), (0, 1.6, 0), 40.0, res, res))


def sky_scene(d, res, mat_kwargs, rot=0.0):
    g = Gltf()
    sky_exr(os.path.join(d, 'sky.exr'))
    floor = g.material('floor', albedo=(0.5, 0.5, 0.5), ks=0.0)
    g.quad('floor', (-3, 0, 3), (6, 0, 0), (0, 0, -6), floor)
    g.sphere('ball', (0, 1, 0), 1.0, g.material('ball', **mat_kwargs))
    g.write(os.path.join(d, 'scene.gltf'))
    return (f'[[model]]\npath = "scene.gltf"\n[environment]\nmap = "sky.exr"\nrotation_deg = {rot}\n'
            + toml_camera((0, 1.8, 4.5), (0, 0.9, 0), 40.0, res, res))


def scene_rough_conductor(d, res, depth):
    return sky_scene(d, res, dict(albedo=(0.95, 0.64, 0.54), m=1.0, r=0.4))


def scene_smooth_conductor(d, res, depth):
    return sky_scene(d, res, dict(albedo=(0.9, 0.9, 0.9), m=1.0, r=0.0))


def scene_plastic(d, res, depth):
    return sky_scene(d, res, dict(albedo=(0.2, 0.4, 0.8), r=0.3))


def scene_half_metal(d, res, depth):
    return sky_scene(d, res, dict(albedo=(0.8, 0.5, 0.2), m=0.5, r=0.5))


def scene_diffuse(d, res, depth):
    return sky_scene(d, res, dict(albedo=(0.8, 0.6, 0.4), ks=0.0))


def scene_envmap_rotation(d, res, depth):
    """The camera sees the rotated map directly and on a mirror ball."""
    return sky_scene(d, res, dict(albedo=(0.9, 0.9, 0.9), m=1.0, r=0.0), rot=60.0).replace(
        'yfov_deg = 40.0', 'yfov_deg = 70.0')


def glass_scene(d, res, r):
    g = Gltf()
    checker_png(os.path.join(d, 'checker.png'))
    t = g.texture('checker.png')
    back = g.material('back', tex=t, ks=0.0, transform=dict(scale=[3.0, 3.0]))
    g.quad('back', (-3, -1, -2), (6, 0, 0), (0, 5, 0), back)
    floor = g.material('floor', albedo=(0.5, 0.5, 0.5), ks=0.0)
    g.quad('floor', (-3, -1, 3), (6, 0, 0), (0, 0, -5), floor)
    glass = g.material('glass', albedo=(1, 1, 1), t=1.0, r=r, ior=1.5)
    g.quad('pane', (-1.2, -1, 0.5), (2.4, 0, 0), (0, 2.5, 0), glass)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[environment]\nconstant = [1.0, 1.0, 1.0]\n'
            + toml_camera((0.5, 0.8, 4.0), (0, 0.3, 0), 45.0, res, res))


def scene_smooth_glass(d, res, depth):
    return glass_scene(d, res, 0.0)


def scene_rough_glass(d, res, depth):
    return glass_scene(d, res, 0.3)


def scene_sun_window(d, res, depth):
    """A closed room with a smooth glass window in the ceiling, lit by the sun: daylight
    through glass, as the benchmark's interior."""
    g = Gltf()
    wall = g.material('wall', albedo=(0.7, 0.7, 0.7), ks=0.0)
    s = 2.0
    g.quad('floor', (-s, 0, s), (2 * s, 0, 0), (0, 0, -2 * s), wall)
    g.quad('back', (-s, 0, -s), (2 * s, 0, 0), (0, 2 * s, 0), wall)
    g.quad('front', (s, 0, s), (-2 * s, 0, 0), (0, 2 * s, 0), wall)
    g.quad('left', (-s, 0, s), (0, 0, -2 * s), (0, 2 * s, 0), wall)
    g.quad('right', (s, 0, -s), (0, 0, 2 * s), (0, 2 * s, 0), wall)
    # Ceiling with a 1.6 x 1.6 hole, glazed.
    for c, eu, ev in [((-s, 4, -s), (2 * s, 0, 0), (0, 0, s - 0.8)), ((-s, 4, 0.8), (2 * s, 0, 0), (0, 0, s - 0.8)),
                      ((-s, 4, -0.8), (s - 0.8, 0, 0), (0, 0, 1.6)), ((0.8, 4, -0.8), (s - 0.8, 0, 0), (0, 0, 1.6))]:
        g.quad('ceiling', c, eu, ev, wall)
    glass = g.material('glass', albedo=(1, 1, 1), t=1.0, r=0.0)
    g.quad('window', (-0.8, 3.99, -0.8), (1.6, 0, 0), (0, 0, 1.6), glass)
    g.write(os.path.join(d, 'scene.gltf'))
    return ('[[model]]\npath = "scene.gltf"\n[environment]\nconstant = [0.5, 0.6, 0.8]\n'
            '[sun]\ndirection = [0.3, 1.0, 0.2]\nangular_diameter_deg = 3.0\nradiance = [2000.0, 1900.0, 1800.0]\n'
            + toml_camera((0, 2, 1.95), (0, 1.2, -1), 75.0, res, res))


SCENES = {
    'uv_transform': scene_uv_transform,
    'uv_offset': scene_uv_offset,
    'fov_axis': scene_fov_axis,
    'area_light': scene_area_light,
    'point_light': scene_point_light,
    'spot_light': scene_spot_light,
    'diffuse': scene_diffuse,
    'plastic': scene_plastic,
    'rough_conductor': scene_rough_conductor,
    'smooth_conductor': scene_smooth_conductor,
    'half_metal': scene_half_metal,
    'smooth_glass': scene_smooth_glass,
    'rough_glass': scene_rough_glass,
    'envmap_rotation': scene_envmap_rotation,
    'sun_window': scene_sun_window,
}


# ----------------------------------------------------------------------------- renders
def epbr_render(a, scene, out):
    cmd = [a.epbr, 'render', scene, '--spp', str(a.spp), '--max-depth', str(a.max_depth),
           '--sampler', 'independent', '--threads', str(a.threads), '--out', out, '-q']
    t = time.time()
    subprocess.run(cmd, check=True)
    img, names = compare.read_image(os.path.join(out, 'beauty.exr'))
    x, xn = compare.read_image(os.path.join(out, 'x.exr'))
    var = np.stack([x[..., xn.index(f'var.{c}')] for c in 'RGB'], axis=-1)
    rgb = np.stack([img[..., names.index(c)] for c in 'RGB'], axis=-1)
    return rgb.astype(np.float64), var.astype(np.float64), time.time() - t


class Mitsuba:
    def __init__(self, variant, threads):
        import mitsuba as mi
        mi.set_variant(variant)
        mi.set_log_level(mi.LogLevel.Warn)
        if threads:
            import drjit as dr
            dr.set_thread_count(threads)
        self.mi = mi
        self.version = mi.__version__

    def render(self, xml, spp, seeds, max_depth):
        mi = self.mi
        t = time.time()
        scene = mi.load_file(xml)
        per = max(1, spp // seeds)
        imgs = []
        for s in range(seeds):
            img = np.array(mi.render(scene, spp=per, seed=1000 + s), dtype=np.float64)[..., :3]
            imgs.append(img)
        imgs = np.stack(imgs)
        mean = imgs.mean(axis=0)
        var = imgs.var(axis=0, ddof=1) / seeds
        return mean, var, time.time() - t


def set_max_depth(xml, depth):
    s = open(xml).read()
    import re
    s = re.sub(r'(<integer name="max_depth" value=")-?\d+', lambda m: m.group(1) + str(depth), s)
    open(xml, 'w').write(s)


# ----------------------------------------------------------------------------- comparison
def compare_images(a, va, b, vb, block=8):
    n = a.shape[0] * a.shape[1]
    res = {}
    ma, mb = a.mean(axis=(0, 1)), b.mean(axis=(0, 1))
    sa, sb = np.sqrt(va.sum(axis=(0, 1))) / n, np.sqrt(vb.sum(axis=(0, 1))) / n
    res['mean_epbr'] = ma.tolist()
    res['mean_mitsuba'] = mb.tolist()
    res['se_epbr'] = sa.tolist()
    res['se_mitsuba'] = sb.tolist()
    res['ratio_mitsuba_over_epbr'] = (mb / np.maximum(ma, 1e-12)).tolist()
    res['z_mean'] = ((mb - ma) / np.sqrt(sa ** 2 + sb ** 2 + 1e-30)).tolist()
    z = (b - a) / np.sqrt(va + vb + 1e-12)
    # Pixels black in both (no variance) have z = 0.
    res['frac_abs_z_gt_4'] = float((np.abs(z) > 4).mean())
    res['mean_z'] = float(z.mean())
    h, w = a.shape[0] // block, a.shape[1] // block
    if h and w:
        crop = lambda x: x[:h * block, :w * block].reshape(h, block, w, block, 3)
        ba, bb = crop(a).mean(axis=(1, 3)), crop(b).mean(axis=(1, 3))
        vba, vbb = crop(va).sum(axis=(1, 3)) / block ** 4, crop(vb).sum(axis=(1, 3)) / block ** 4
        la, lb = ba.mean(axis=-1), bb.mean(axis=-1)
        rel = (lb - la) / np.maximum(la, 1e-3 * max(la.max(), 1e-12))
        bz = (lb - la) / np.sqrt(vba.mean(axis=-1) / 3 + vbb.mean(axis=-1) / 3 + 1e-30)
        k = np.unravel_index(np.argmax(np.abs(rel) * (np.abs(bz) > 4)), rel.shape)
        res['block_max_rel_diff'] = float(rel[k]) if abs(bz[k]) > 4 else 0.0
        res['block_max_rel_diff_z'] = float(bz[k])
        res['block_frac_abs_z_gt_4'] = float((np.abs(bz) > 4).mean())
    res['agrees'] = bool(all(abs(x) < 4 for x in res['z_mean']) and res['frac_abs_z_gt_4'] <= 0.01)
    return res


def diff_png(a, b, path, scale=0.25):
    la, lb = a.mean(axis=-1), b.mean(axis=-1)
    d = np.clip((lb - la) / (la + 0.01) / scale, -1, 1)
    img = np.ones(a.shape[:2] + (3,))
    img[..., 0] -= np.clip(-d, 0, 1)
    img[..., 1] -= np.abs(d)
    img[..., 2] -= np.clip(d, 0, 1)
    write_png(path, (img * 255).round())


def tonemap_png(x, path):
    y = np.clip(x, 0, None) / (1 + np.clip(x, 0, None))
    y = np.where(y <= 0.0031308, 12.92 * y, 1.055 * np.power(y, 1 / 2.4) - 0.055)
    write_png(path, (np.clip(y, 0, 1) * 255).round())


def loadavg():
    try:
        return float(open('/proc/loadavg').read().split()[0])
    except OSError:
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--scenes', default=','.join(SCENES))
    ap.add_argument('--spp', type=int, default=1024)
    ap.add_argument('--seeds', type=int, default=16)
    ap.add_argument('--res', type=int, default=64)
    ap.add_argument('--max-depth', type=int, default=6)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--variant', default='scalar_rgb')
    ap.add_argument('--epbr', default=os.path.join(ROOT, 'target', 'release', 'epbr'))
    ap.add_argument('--work', default=os.path.join(ROOT, 'out', 'mitsuba_check'))
    ap.add_argument('--json', default=None, help='write the results here (default: WORK/results.json)')
    a = ap.parse_args()
    if not os.path.exists(a.epbr):
        sys.exit(f'{a.epbr} missing: cargo build --release')
    mit = Mitsuba(a.variant, a.threads)
    results = []
    for name in a.scenes.split(','):
        if name not in SCENES:
            sys.exit(f'unknown scene {name} (one of {", ".join(SCENES)})')
        d = os.path.join(a.work, name)
        os.makedirs(d, exist_ok=True)
        toml = SCENES[name](d, a.res, a.max_depth)
        open(os.path.join(d, 'scene.toml'), 'w').write(f'name = "{name}"\n' + toml)
        ep, ev, et = epbr_render(a, os.path.join(d, 'scene.toml'), os.path.join(d, 'epbr'))
        xd = os.path.join(d, 'mitsuba')
        p = subprocess.run([a.epbr, 'export', 'mitsuba', os.path.join(d, 'scene.toml'), xd,
                            '--max-depth', str(a.max_depth)], check=True, capture_output=True, text=True)
        notes = [l.strip() for l in (p.stdout + p.stderr).splitlines() if l.strip()]
        mm, mv, mt = mit.render(os.path.join(xd, 'scene.xml'), a.spp, a.seeds, a.max_depth)
        if mm.shape != ep.shape:
            sys.exit(f'{name}: Mitsuba rendered {mm.shape}, epbr {ep.shape}')
        r = compare_images(ep, ev, mm, mv)
        r.update(scene=name, doc=SCENES[name].__doc__ or '', epbr_seconds=round(et, 2),
                 mitsuba_seconds=round(mt, 2), export_notes=notes, load=loadavg())
        results.append(r)
        tonemap_png(ep, os.path.join(d, 'epbr.png'))
        tonemap_png(mm, os.path.join(d, 'mitsuba.png'))
        diff_png(ep, mm, os.path.join(d, 'diff.png'))
        write_exr(os.path.join(d, 'mitsuba.exr'), mm.astype(np.float32))
        print(f"{name:18s} {'agrees ' if r['agrees'] else 'DIFFERS'}  mitsuba/epbr "
              + ' '.join(f'{x:.4f}' for x in r['ratio_mitsuba_over_epbr'])
              + '  z ' + ' '.join(f'{x:+.1f}' for x in r['z_mean'])
              + f"  |z|>4: {100 * r['frac_abs_z_gt_4']:.2f} %"
              + f"  block max {100 * r.get('block_max_rel_diff', 0):+.1f} %"
              + f"  ({et:.0f} s + {mt:.0f} s)", flush=True)
    out = dict(what='epbr vs Mitsuba 3 on the exported scene (scripts/mitsuba_check.py)',
               date=datetime.date.today().isoformat(), mitsuba=mit.version, variant=a.variant,
               spp=a.spp, mitsuba_seeds=a.seeds, res=a.res, max_depth=a.max_depth,
               epbr_commit=subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=ROOT,
                                          capture_output=True, text=True).stdout.strip(),
               results=results)
    path = a.json or os.path.join(a.work, 'results.json')
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w') as f:
        json.dump(out, f, indent=1)
    print(f'wrote {path}; images in {a.work}/NAME/')


if __name__ == '__main__':
    main()
