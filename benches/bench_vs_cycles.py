#!/usr/bin/env python3
"""Benchmark epbr's light sampling against Blender Cycles on the daylit room, in one run,
and epbr's light hierarchy against its former power-based selection on every bundled scene.

Usage (from the repository root; benches/bench_vs_cycles.sh sets up .venv-blender and builds):
  .venv-blender/bin/python benches/bench_vs_cycles.py [--spp 256] [--ref-spp 4096]
        [--width 256 --height 144] [--max-depth 8] [--threads 2] [--scenes-spp 64]
        [--scenes-ref-spp 1024] [--seeds 4] [--also LABEL=EPBR] [--reuse-references]
        [--no-scenes] [--no-cycles] [--json PATH]

Part 1, epbr against Cycles on scenes/daylit-room (one glTF, read by both: Cycles through
Blender's own importer, see benches/cycles_render.py for the matched settings):
  * a long reference of each renderer (--ref-spp, other seeds), each image compared with its
    own renderer's reference (the renderers differ slightly in what they compute: Cycles'
    spot-light blend is not glTF's falloff), and the two references' means compared;
  * each renderer at --spp (epbr with the light hierarchy, and with `--light-sampler power`
    for the former rule); then Cycles again at the spp that fits in epbr's CPU time (equal
    time);
  * relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 0.01); CPU seconds of the
    render (epbr: its whole process; Cycles: the render call, without Blender's start-up and
    the import); efficiency = 1 / (relMSE * CPU s), and its ratio epbr / Cycles;
  * where the error is: the share of the squared error in the image's worst 1 % of pixels,
    and in the pixels the sun lights directly (reference brighter than 4x the median).
Part 2, before/after on every folder of scenes/: equal-spp relMSE of the default rule
(`tree`) and of the former rule (`power`), and of any other epbr binary given with --also
(its default rule, e.g. an earlier commit's), against a `tree` reference of --scenes-ref-spp.
Each is rendered with --seeds seeds; the table gives the median over the seeds of relMSE,
of relMSE without the worst 0.1 % of pixels, and of CPU seconds. (A single firefly can hold
99.9 % of one image's relMSE, so one seed's ratio is noise; the median is not.)

--reuse-references keeps the references already in out/bench_vs_cycles/ when their spp and
size match (a reference's expectation does not depend on the light-selection rule).

Writes benches/results/bench_vs_cycles_<date>.json (and prints Markdown tables). Images go
to out/bench_vs_cycles/.
"""
import argparse
import datetime
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, 'out', 'bench_vs_cycles')
SCENE = os.path.join(ROOT, 'scenes', 'daylit-room')
GLTF = os.path.join(SCENE, 'daylit-room.gltf')
# Small renders of each bundled scene for part 2 (its own aspect ratio), max depth: the
# scene's own, except the daylit room (no scene file) at the benchmark's.
SCENE_SIZES = {'cornell-box': (128, 128), 'cornell-box-glass': (128, 128),
               'material-spheres': (128, 128)}
DEFAULT_SIZE = (192, 108)


def read_exr(path):
    import OpenEXR
    import Imath
    f = OpenEXR.InputFile(path)
    dw = f.header()['dataWindow']
    w, h = dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1
    chans = list(f.header()['channels'])
    names = []
    for c in 'RGB':
        match = [n for n in chans if n == c or n.endswith('.' + c)]
        if not match:
            raise RuntimeError(f'{path}: no channel {c} in {chans}')
        names.append(sorted(match, key=len)[0])
    px = Imath.PixelType(Imath.PixelType.FLOAT)
    return np.stack([np.frombuffer(f.channel(n, px), dtype=np.float32).reshape(h, w)
                     for n in names], -1).astype(np.float64)


def rel_mse_map(x, r):
    return ((x - r) ** 2 / (r * r + 0.01)).mean(-1)


def rel_mse(x, r):
    return float(rel_mse_map(x, r).mean())


def error_sources(x, r):
    """Shares of the squared relative error: worst 1 % of pixels; directly sunlit pixels."""
    e = rel_mse_map(x, r).ravel()
    k = max(1, e.size // 100)
    top = float(np.sort(e)[-k:].sum() / e.sum())
    lum = r.mean(-1).ravel()
    bright = lum > 4.0 * np.median(lum)
    return dict(top1pct_share=top, bright_share=float(e[bright].sum() / e.sum()),
                bright_pixels=float(bright.mean()))


def children_cpu():
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return c.ru_utime + c.ru_stime


def run_epbr(a, scene, out, spp, seed, extra=(), size=None, binary=None):
    if os.path.isdir(out):
        shutil.rmtree(out)
    w, h = size or (a.width, a.height)
    cmd = [binary or a.epbr, 'render', scene, '--spp', str(spp), '--width', str(w), '--height', str(h),
           '--seed', str(seed), '--threads', str(a.threads), '--no-x', '-q', '--out', out,
           *extra]
    c0, t0, l0 = children_cpu(), time.perf_counter(), os.getloadavg()[0]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, children_cpu() - c0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{p.stderr[-2000:]}")
    with open(os.path.join(out, 'meta.json')) as f:
        meta = json.load(f)
    img = read_exr(os.path.join(out, 'beauty.exr'))
    row = dict(renderer='epbr', spp=spp, seed=seed, cpu_s=cpu, wall_s=wall,
               render_s=meta.get('seconds_render'), load1=l0, cmd=' '.join(cmd))
    return row, img


def reuse_epbr(a, out, spp, size):
    """The epbr render already in `out` if --reuse-references and it matches."""
    meta = os.path.join(out, 'meta.json')
    if not (a.reuse_references and os.path.exists(meta)):
        return None
    with open(meta) as f:
        m = json.load(f)
    if m.get('spp_done') != spp or (m['camera']['width'], m['camera']['height']) != tuple(size):
        return None
    print(f'  reusing {os.path.relpath(out, ROOT)} ({spp} spp)', flush=True)
    return dict(renderer='epbr', spp=spp, reused=True,
                render_s=m.get('seconds_render')), read_exr(os.path.join(out, 'beauty.exr'))


def reuse_cycles(a, out):
    """The Cycles render already at `out` if --reuse-references and it matches."""
    js = out + '.json'
    if not (a.reuse_references and os.path.exists(js)):
        return None
    with open(js) as f:
        info = json.load(f)
    if (info['spp'], info['width'], info['height'], info['max_bounces']) != \
            (a.ref_spp, a.width, a.height, a.max_depth - 2):
        return None
    print(f'  reusing {os.path.relpath(out, ROOT)}.exr ({a.ref_spp} spp)', flush=True)
    return dict(renderer='cycles', spp=a.ref_spp, reused=True, cpu_s=info['cpu_s'],
                blender=info['blender']), read_exr(out + '.exr')


def trimmed(x, r, drop=0.001):
    """relMSE without the worst `drop` of the pixels."""
    e = np.sort(rel_mse_map(x, r).ravel())
    return float(e[:len(e) - max(1, int(len(e) * drop))].mean())


def run_cycles(a, out, spp, seed):
    exr = out + '.exr'
    js = out + '.json'
    cmd = [sys.executable, os.path.join(ROOT, 'benches', 'cycles_render.py'), GLTF, exr,
           '--spp', str(spp), '--width', str(a.width), '--height', str(a.height),
           '--max-depth', str(a.max_depth), '--threads', str(a.threads), '--seed', str(seed),
           '--json', js]
    l0 = os.getloadavg()[0]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    with open(js) as f:
        info = json.load(f)
    row = dict(renderer='cycles', spp=spp, seed=seed, cpu_s=info['cpu_s'], wall_s=info['render_s'],
               load1=l0, blender=info['blender'], max_bounces=info['max_bounces'])
    return row, read_exr(exr)


def fmt(x, d=4):
    return f'{x:.{d}g}' if isinstance(x, float) else str(x)


def part_cycles(a, res):
    os.makedirs(OUT, exist_ok=True)
    depth = ['--max-depth', str(a.max_depth)]
    print(f'references: epbr and Cycles at {a.ref_spp} spp ...', flush=True)
    ref_e_row, ref_e = reuse_epbr(a, os.path.join(OUT, 'epbr_ref'), a.ref_spp,
                                  (a.width, a.height)) or \
        run_epbr(a, SCENE, os.path.join(OUT, 'epbr_ref'), a.ref_spp, 1000, depth)
    ref_c_row, ref_c = reuse_cycles(a, os.path.join(OUT, 'cycles_ref')) or \
        run_cycles(a, os.path.join(OUT, 'cycles_ref'), a.ref_spp, 1000)
    means_e, means_c = ref_e.reshape(-1, 3).mean(0), ref_c.reshape(-1, 3).mean(0)
    res['references'] = dict(epbr=ref_e_row, cycles=ref_c_row, epbr_mean=means_e.tolist(),
                             cycles_mean=means_c.tolist(),
                             mean_ratio_epbr_over_cycles=(means_e / means_c).tolist(),
                             relmse_between=rel_mse(ref_e, ref_c))
    rows = []
    for label, extra in [('epbr (light hierarchy)', []), ('epbr (power, before)', ['--light-sampler', 'power'])]:
        row, img = run_epbr(a, SCENE, os.path.join(OUT, 'epbr_' + extra[-1] if extra else 'epbr_tree'),
                            a.spp, 1, depth + extra)
        row.update(label=label, relmse=rel_mse(img, ref_e), **error_sources(img, ref_e))
        rows.append(row)
        print(f"  {label}: relMSE {row['relmse']:.5f} in {row['cpu_s']:.1f} CPU-s", flush=True)
    row, img = run_cycles(a, os.path.join(OUT, 'cycles'), a.spp, 1)
    row.update(label='Cycles', relmse=rel_mse(img, ref_c), **error_sources(img, ref_c))
    rows.append(row)
    print(f"  Cycles: relMSE {row['relmse']:.5f} in {row['cpu_s']:.1f} CPU-s", flush=True)
    # Equal CPU time: Cycles at the spp that fits in epbr's CPU time (linear in spp).
    e, c = rows[0], rows[2]
    spp_eq = max(1, round(a.spp * e['cpu_s'] / c['cpu_s']))
    row, img = run_cycles(a, os.path.join(OUT, 'cycles_equal_time'), spp_eq, 2)
    row.update(label='Cycles (equal CPU time)', relmse=rel_mse(img, ref_c),
               **error_sources(img, ref_c))
    rows.append(row)
    for r in rows:
        r['efficiency'] = 1.0 / (r['relmse'] * r['cpu_s'])
    res['runs'] = rows
    res['efficiency_ratio_epbr_over_cycles'] = rows[0]['efficiency'] / rows[2]['efficiency']
    res['efficiency_ratio_power_over_cycles'] = rows[1]['efficiency'] / rows[2]['efficiency']
    print('\n| | spp | CPU s | relMSE | efficiency 1/(relMSE·CPU s) | worst 1 % of pixels | sunlit pixels |')
    print('|---|---|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['label']} | {r['spp']} | {r['cpu_s']:.1f} | {r['relmse']:.5f} | "
              f"{r['efficiency']:.3g} | {100 * r['top1pct_share']:.0f} % | "
              f"{100 * r['bright_share']:.0f} % ({100 * r['bright_pixels']:.0f} % of pixels) |")
    print(f"\nefficiency epbr / Cycles: {res['efficiency_ratio_epbr_over_cycles']:.3f} "
          f"(before: {res['efficiency_ratio_power_over_cycles']:.3f}); reference means epbr / "
          f"Cycles: {', '.join(f'{m:.4f}' for m in res['references']['mean_ratio_epbr_over_cycles'])}")


def part_scenes(a, res):
    rows = []
    scenes = sorted(d for d in os.listdir(os.path.join(ROOT, 'scenes'))
                    if os.path.isdir(os.path.join(ROOT, 'scenes', d)))
    # (label, binary, extra arguments): the default rule, the former rule, --also binaries.
    rules = [('tree', a.epbr, []), ('power', a.epbr, ['--light-sampler', 'power'])]
    rules += [(lab, path, []) for lab, path in (x.split('=', 1) for x in a.also)]
    seeds = list(range(1, a.seeds + 1))
    for s in scenes:
        path = os.path.join(ROOT, 'scenes', s)
        size = SCENE_SIZES.get(s, DEFAULT_SIZE)
        extra = ['--max-depth', str(a.max_depth)] if s == 'daylit-room' else []
        out = os.path.join(OUT, 'scenes', s)
        print(f'{s}: reference at {a.scenes_ref_spp} spp ...', flush=True)
        ref_row, ref = reuse_epbr(a, out + '_ref', a.scenes_ref_spp, size) or \
            run_epbr(a, path, out + '_ref', a.scenes_ref_spp, 1000, extra, size)
        row = dict(scene=s, width=size[0], height=size[1], spp=a.scenes_spp,
                   ref_spp=a.scenes_ref_spp, ref_cpu_s=ref_row.get('cpu_s'), seeds=seeds)
        for ls, binary, rx in rules:
            per = []
            for seed in seeds:
                r, img = run_epbr(a, path, f'{out}_{ls}_{seed}', a.scenes_spp, seed,
                                  extra + rx, size, binary)
                per.append(dict(seed=seed, relmse=rel_mse(img, ref), trimmed=trimmed(img, ref),
                                cpu_s=r['cpu_s'], load1=r['load1'], **error_sources(img, ref)))
            row[ls] = per
            for k in ('relmse', 'trimmed', 'cpu_s', 'top1pct_share'):
                row[f'{k}_{ls}'] = float(np.median([p[k] for p in per]))
            each = ', '.join(f"{p['relmse']:.4g}" for p in per)
            print(f"  {ls}: median relMSE {row[f'relmse_{ls}']:.5f}, without the worst 0.1 % "
                  f"{row[f'trimmed_{ls}']:.5f}, CPU {row[f'cpu_s_{ls}']:.2f} s; per seed {each}",
                  flush=True)
        row['relmse_ratio_power_over_tree'] = row['relmse_power'] / row['relmse_tree']
        rows.append(row)
    res['scenes'] = rows
    labels = [r[0] for r in rules]
    print(f'\n| scene | size | median relMSE at {a.scenes_spp} spp over {len(seeds)} seeds: '
          + ' / '.join(labels) + ' | power / tree | without the worst 0.1 %: '
          + ' / '.join(labels) + ' | CPU s: ' + ' / '.join(labels) + ' |')
    print('|---|---|---|---|---|---|')
    for r in rows:
        med = ' / '.join(f"{r['relmse_' + l]:.4g}" for l in labels)
        trim = ' / '.join(f"{r['trimmed_' + l]:.4g}" for l in labels)
        cpu = ' / '.join(f"{r['cpu_s_' + l]:.2f}" for l in labels)
        print(f"| {r['scene']} | {r['width']}x{r['height']} | {med} | "
              f"{r['relmse_ratio_power_over_tree']:.2f}x | {trim} | {cpu} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--spp', type=int, default=256)
    ap.add_argument('--ref-spp', type=int, default=4096)
    ap.add_argument('--width', type=int, default=256)
    ap.add_argument('--height', type=int, default=144)
    ap.add_argument('--max-depth', type=int, default=8)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--scenes-spp', type=int, default=64)
    ap.add_argument('--scenes-ref-spp', type=int, default=1024)
    ap.add_argument('--seeds', type=int, default=4, help='seeds per rule and scene (part 2)')
    ap.add_argument('--also', action='append', default=[], metavar='LABEL=EPBR',
                    help='another epbr binary to compare in part 2 (its default rule)')
    ap.add_argument('--reuse-references', action='store_true')
    ap.add_argument('--no-scenes', action='store_true')
    ap.add_argument('--no-cycles', action='store_true')
    ap.add_argument('--epbr', default=os.path.join(ROOT, 'target', 'release', 'epbr'))
    ap.add_argument('--json')
    a = ap.parse_args()
    with open('/proc/cpuinfo') as f:
        cpu = next((l.split(':', 1)[1].strip() for l in f if l.startswith('model name')),
                   platform.processor())
    commit = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    res = dict(date=datetime.datetime.now().isoformat(timespec='seconds'), machine=dict(
        cpu=cpu, cores=os.cpu_count(), load_at_start=os.getloadavg()), commit=commit,
        settings=vars(a))
    t0 = time.time()
    if not a.no_cycles:
        part_cycles(a, res)
    if not a.no_scenes:
        part_scenes(a, res)
    res['load_at_end'] = os.getloadavg()
    res['seconds'] = time.time() - t0
    path = a.json or os.path.join(ROOT, 'benches', 'results',
                                  f"bench_vs_cycles_{datetime.date.today().isoformat()}.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as f:
        json.dump(res, f, indent=1)
    print(f'\nload average {res["machine"]["load_at_start"]} at the start, {res["load_at_end"]} '
          f'at the end; {res["seconds"]:.0f} s; written {os.path.relpath(path, ROOT)}')


if __name__ == '__main__':
    main()
