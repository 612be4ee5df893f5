#!/usr/bin/env python3
"""A Mitsuba 3 render worker for benches/speed_table.py: loads one scene once, then renders on
request, so the driver can interleave Mitsuba and epbr runs (ABBA) and read this process's
peak memory for exactly this scene.

  mitsuba_worker.py SCENE.xml --width W --height H --max-depth D [--threads 2] [--variant V]

Reads one JSON request per line on stdin: {"spp": N, "seed": S, "out": "img.exr"}; renders in
passes of at most 256 spp (Mitsuba's llvm wavefront holds all samples of a pass at once),
writes the image, and answers one JSON line: render wall seconds (mi.render plus the sync),
user+system CPU seconds of this process during it, and the peak resident set so far (KiB).
The scene's film size, sample count and max depth are replaced by the arguments before
loading (the XML from `epbr export mitsuba` holds literal values)."""
import argparse
import json
import os
import re
import resource
import sys
import time


def cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('scene')
    ap.add_argument('--width', type=int, required=True)
    ap.add_argument('--height', type=int, required=True)
    ap.add_argument('--max-depth', type=int, required=True)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--variant', default='llvm_ad_rgb')
    a = ap.parse_args()
    import mitsuba as mi
    import drjit as dr
    dr.set_thread_count(a.threads)
    mi.set_variant(a.variant)
    text = open(a.scene).read()
    for name, value in (('width', a.width), ('height', a.height), ('max_depth', a.max_depth)):
        text = re.sub(rf'(<integer name="{name}" value=")[^"]*(")', rf'\g<1>{value}\g<2>', text)
    text = re.sub(r'(<integer name="sample_count" value=")[^"]*(")', r'\g<1>$spp\g<2>', text)
    text = text.replace('<scene version="3.0.0">', '<scene version="3.0.0"><default name="spp" value="64"/>', 1)
    mi.Thread.thread().file_resolver().prepend(os.path.dirname(os.path.abspath(a.scene)))
    t0 = time.perf_counter()
    scene = mi.load_string(text, spp=64)
    load_s = time.perf_counter() - t0
    print(json.dumps(dict(ready=True, version=mi.__version__, variant=a.variant, threads=dr.thread_count(),
                          load_s=load_s)), flush=True)
    for line in sys.stdin:
        req = json.loads(line)
        spp, seed = req['spp'], req['seed']
        passes, left = [], spp
        while left > 0:
            passes.append(min(left, 256))
            left -= passes[-1]
        import numpy as np
        c0, t0 = cpu_s(), time.perf_counter()
        acc = None
        for i, n in enumerate(passes):
            img = mi.render(scene, spp=n, seed=seed * 1000 + i)
            arr = np.array(img, dtype=np.float64)
            dr.sync_thread()
            acc = arr * n if acc is None else acc + arr * n
        wall, cpu = time.perf_counter() - t0, cpu_s() - c0
        out = (acc / spp).astype(np.float32)[..., :3]
        mi.Bitmap(out).write(req['out'])
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(json.dumps(dict(render_s=wall, cpu_s=cpu, maxrss_kib=rss, passes=passes)), flush=True)


if __name__ == '__main__':
    main()
