#!/usr/bin/env python3
"""The speed table: epbr against Mitsuba 3 (llvm_ad_rgb) on the Cornell box, the thin-glass
Cornell box and a large interior (about 284k triangles, sun and sky through glass, textures),
in one run. benches/speed_table.sh sets up the venv, builds epbr and the scene generator, then
runs this with its arguments.

  .venv/bin/python benches/speed_table.py [--reps 3] [--threads 2] [--ref-spp 1024]
        [--scenes cornell-box,cornell-box-glass,large-interior] [--epbr-arg=--integrator ...]

Per scene: epbr renders with its X buffers on, as a child process (its CPU time and peak
resident memory are the whole process's: start-up, load, BVH, render, EXR/PNG/JSON output);
Mitsuba renders in a worker process (benches/mitsuba_worker.py, one per scene, so its peak
memory is this scene's), timed around its render call as in benches/bench_vs_mitsuba.py.
One warm-up each, then --reps runs of each in ABBA order with a new seed per run.

Image error: relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 0.01). The Cornell
box has one reference for both (Mitsuba, 4096 spp, refs/cornell-box/cbox_ref.exr; the two
renderers compute the same physics there). The other scenes go to Mitsuba through
`epbr export mitsuba`, whose material mapping is approximate (docs/mitsuba.md): the two
renderers converge to slightly different images, so each is measured against its own
reference rendered here once at --ref-spp (cached in out/speed_table/refs/): the numbers
compare noise per time, not accuracy. Equal time: Mitsuba renders once more with the spp that
fits in epbr's median CPU time; efficiency = 1 / (relMSE x CPU-s).

Prints one Markdown table and writes benches/results/speed_table_<date>.json, or
speed_table_<date>_<HHMM>.json when that exists (+ speed_table_latest.json)."""
import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
sys.path.insert(0, os.path.join(ROOT, 'benches'))
import compare  # noqa: E402
import bench_vs_mitsuba as bvm  # noqa: E402  (machine helpers)

WORK = os.path.join(ROOT, 'out', 'speed_table')

# name: (epbr scene, Mitsuba XML or None = export, width, height, spp, max depth, common reference)
SCENES = {
    'cornell-box': ('scenes/cornell-box', 'benches/cbox/cbox_anchor.xml', 512, 512, 64, 8,
                    'refs/cornell-box/cbox_ref.exr'),
    'cornell-box-glass': ('scenes/cornell-box-glass', None, 512, 512, 64, 8, None),
    'large-interior': (os.path.join('out', 'speed_table', 'scenes', 'large-interior'), None, 320, 180, 64, 12,
                       None),
}


def run_epbr(a, scene, w, h, spp, depth, seed, out):
    cmd = [a.epbr, 'render', scene, '--spp', str(spp), '--max-depth', str(depth), '--width', str(w),
           '--height', str(h), '--seed', str(seed), '--threads', str(a.threads), '--out', out, '-q'] + a.epbr_arg
    with bvm.Meter() as m:
        p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        err = p.stderr.read()
        _, status, ru = os.wait4(p.pid, 0)
    if status != 0:
        raise RuntimeError(f"epbr failed: {' '.join(cmd)}\n{err.decode()[-2000:]}")
    with open(os.path.join(out, 'meta.json')) as f:
        meta = json.load(f)
    img, _ = compare.read_image(os.path.join(out, 'beauty.exr'), ['R', 'G', 'B'])
    return dict(renderer='epbr', spp=spp, seed=seed, wall_s=m.wall, cpu_s=ru.ru_utime + ru.ru_stime,
                render_s=meta.get('seconds_render'), maxrss_kib=ru.ru_maxrss, other_cpu_s=m.other,
                triangles=meta.get('scene', {}).get('triangles'), cmd=' '.join(cmd)), img


class Worker:
    def __init__(self, a, xml, w, h, depth):
        cmd = [sys.executable, os.path.join(ROOT, 'benches', 'mitsuba_worker.py'), xml, '--width', str(w),
               '--height', str(h), '--max-depth', str(depth), '--threads', str(a.threads), '--variant', a.variant]
        self.p = subprocess.Popen(cmd, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.info = json.loads(self.p.stdout.readline())

    def render(self, spp, seed, out):
        with bvm.Meter() as m:
            self.p.stdin.write(json.dumps(dict(spp=spp, seed=seed, out=out)) + '\n')
            self.p.stdin.flush()
            r = json.loads(self.p.stdout.readline())
        img, _ = compare.read_image(out, ['R', 'G', 'B'])
        return dict(renderer='mitsuba', spp=spp, seed=seed, wall_s=r['render_s'], cpu_s=r['cpu_s'],
                    render_s=r['render_s'], maxrss_kib=r['maxrss_kib'], other_cpu_s=m.other), img

    def close(self):
        self.p.stdin.close()
        self.p.wait()


# Scenes whose relMSE drops the worst fraction of pixels: in the sunlit interior a few
# caustic fireflies (paths from the sun through the windows' glass found by BSDF sampling)
# carry errors of 1e5 to 1e8 and decide the plain mean alone, in both renderers and even in
# their 512-spp references, so the plain relMSE there measures luck, not noise.
TRIM = {'large-interior': 0.001}


def relmse(img, ref, trim=0.0):
    if not trim:
        return compare.metrics(img, ref, ['R', 'G', 'B'])['relMSE']
    img, ref = np.nan_to_num(np.asarray(img, np.float64)), np.asarray(ref, np.float64)
    err = np.sort(((img - ref) ** 2 / (ref ** 2 + compare.EPS)).mean(axis=2).ravel())
    return float(err[:len(err) - int(len(err) * trim)].mean())


def reference(a, name, renderer, make):
    """The cached own reference of a renderer for a scene (rendered by `make(path)` once)."""
    path = os.path.join(WORK, 'refs', f'{name}_{renderer}_{a.ref_spp}spp.exr')
    if not os.path.exists(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        print(f"  rendering the {renderer} reference of {name} ({a.ref_spp} spp) ...", flush=True)
        make(path)
    img, _ = compare.read_image(path, ['R', 'G', 'B'])
    return img, os.path.relpath(path, ROOT)


def bench_scene(a, name):
    scene, xml, w, h, spp, depth, common = SCENES[name]
    work = os.path.join(WORK, name)
    os.makedirs(work, exist_ok=True)
    if xml is None:
        xml_dir = os.path.join(WORK, 'mitsuba', name)
        subprocess.run([a.epbr, 'export', 'mitsuba', scene, xml_dir], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL)
        xml = os.path.join(xml_dir, 'scene.xml')
    mit = Worker(a, os.path.join(ROOT, xml), w, h, depth)
    print(f"{name}: {w}x{h}, {spp} spp, max depth {depth}; Mitsuba {mit.info['version']} "
          f"{mit.info['variant']} loaded in {mit.info['load_s']:.2f} s", flush=True)
    if common:
        ref_e = ref_m = compare.read_image(os.path.join(ROOT, common), ['R', 'G', 'B'])[0]
        refs = {'epbr': common, 'mitsuba': common}
    else:
        ref_e, pe = reference(a, name, 'epbr', lambda p: os.replace(
            os.path.join(run_ref_epbr(a, scene, w, h, depth), 'beauty.exr'), p))
        ref_m, pm = reference(a, name, 'mitsuba', lambda p: mit.render(a.ref_spp, 4242, p))
        refs = {'epbr': pe, 'mitsuba': pm}
    # Warm-ups (Mitsuba JIT-compiles its kernels on the first call; epbr warms the page cache).
    mit.render(spp, 999, os.path.join(work, 'mitsuba_warmup.exr'))
    run_epbr(a, scene, w, h, min(spp, 4), depth, 999, os.path.join(work, 'epbr_warmup'))
    rows = []
    for rep in range(a.reps):
        for who in (('epbr', 'mitsuba') if rep % 2 == 0 else ('mitsuba', 'epbr')):
            seed = rep + 1
            if who == 'epbr':
                row, img = run_epbr(a, scene, w, h, spp, depth, seed, os.path.join(work, f'epbr_{rep}'))
                row['relMSE'] = relmse(img, ref_e, TRIM.get(name, 0.0))
            else:
                row, img = mit.render(spp, seed, os.path.join(work, f'mitsuba_{rep}.exr'))
                row['relMSE'] = relmse(img, ref_m, TRIM.get(name, 0.0))
            rows.append(row)
            print(f"  rep {rep} {who:7s}: wall {row['wall_s']:.2f} s, CPU {row['cpu_s']:.2f} s, "
                  f"peak {row['maxrss_kib'] / 1024:.0f} MiB, relMSE {row['relMSE']:.5f}, "
                  f"other procs {row['other_cpu_s']:.1f} CPU-s", flush=True)
    med = lambda who, k: statistics.median(r[k] for r in rows if r['renderer'] == who)  # noqa: E731
    tris = next(r['triangles'] for r in rows if r['renderer'] == 'epbr')
    s = {}
    for who in ('epbr', 'mitsuba'):
        s[who] = dict(spp=spp, wall_s=med(who, 'wall_s'), cpu_s=med(who, 'cpu_s'), relMSE=med(who, 'relMSE'),
                      peak_mib=max(r['maxrss_kib'] for r in rows if r['renderer'] == who) / 1024)
        n = w * h * spp / 1e6
        s[who].update(Msamples_per_s=n / s[who]['wall_s'], Msamples_per_cpu_s=n / s[who]['cpu_s'],
                      efficiency=1 / (s[who]['relMSE'] * s[who]['cpu_s']),
                      peak_mib_per_mtri=s[who]['peak_mib'] / (tris / 1e6), reference=refs[who])
    # Equal time: Mitsuba with the spp that fit in epbr's CPU time.
    m_spp = max(1, min(a.equal_time_max_spp, round(spp * s['epbr']['cpu_s'] / s['mitsuba']['cpu_s'])))
    row, img = mit.render(m_spp, 777, os.path.join(work, 'mitsuba_equal_time.exr'))
    s['equal_time'] = dict(cpu_s=s['epbr']['cpu_s'], epbr_spp=spp, epbr_relMSE=s['epbr']['relMSE'],
                           mitsuba_spp=m_spp, mitsuba_cpu_s=row['cpu_s'], mitsuba_relMSE=relmse(img, ref_m, TRIM.get(name, 0.0)))
    mit.close()
    e, m = s['epbr'], s['mitsuba']
    s['ratio'] = dict(Msamples_per_s=e['Msamples_per_s'] / m['Msamples_per_s'],
                      Msamples_per_cpu_s=e['Msamples_per_cpu_s'] / m['Msamples_per_cpu_s'],
                      relMSE_equal_spp=e['relMSE'] / m['relMSE'],
                      relMSE_equal_time=e['relMSE'] / s['equal_time']['mitsuba_relMSE'],
                      efficiency=e['efficiency'] / m['efficiency'], peak_memory=e['peak_mib'] / m['peak_mib'])
    return dict(scene=name, width=w, height=h, spp=spp, max_depth=depth, triangles=tris,
                relMSE_trim=TRIM.get(name, 0.0), summary=s, runs=rows)


def run_ref_epbr(a, scene, w, h, depth):
    out = os.path.join(WORK, 'refs', 'epbr_tmp')
    run_epbr(a, scene, w, h, a.ref_spp, depth, 4242, out)
    return out


def table(results):
    lines = ['| scene (triangles) | renderer | Msamples/s | Msamples/CPU-s | relMSE at equal spp | '
             'relMSE at equal time | efficiency 1/(relMSE·CPU-s) | peak memory [MiB] | MiB per Mtri |',
             '|---|---|---|---|---|---|---|---|---|']
    f = lambda x, nd=3: f'{x:.{nd}f}' if abs(x) >= 10 ** (-nd) else f'{x:.{nd}g}'  # noqa: E731
    for r in results:
        s, eq = r['summary'], r['summary']['equal_time']
        label = f"{r['scene']} ({r['triangles']:,})" + (
            ' ¹' if r.get('relMSE_trim') else '')
        for who, name in (('epbr', 'epbr'), ('mitsuba', 'Mitsuba llvm_ad_rgb')):
            x = s[who]
            et = (f"{f(eq['epbr_relMSE'], 5)} ({eq['epbr_spp']} spp)" if who == 'epbr'
                  else f"{f(eq['mitsuba_relMSE'], 5)} ({eq['mitsuba_spp']} spp)")
            per = f"{x['peak_mib_per_mtri']:.0f}" if r['triangles'] >= 10000 else '—'
            lines.append(f"| {label} | {name} | {f(x['Msamples_per_s'])} | {f(x['Msamples_per_cpu_s'])} | "
                         f"{f(x['relMSE'], 5)} | {et} | {f(x['efficiency'], 1)} | {x['peak_mib']:.0f} | "
                         f"{per} |")
            label = ''
        q = s['ratio']
        lines.append(f"| | **epbr / Mitsuba** | **{q['Msamples_per_s']:.2f}×** | **{q['Msamples_per_cpu_s']:.2f}×** | "
                     f"{q['relMSE_equal_spp']:.2f}× | {q['relMSE_equal_time']:.2f}× | **{q['efficiency']:.2f}×** | "
                     f"{q['peak_memory']:.2f}× | |")
    if any(r.get('relMSE_trim') for r in results):
        lines += ['', '¹ relMSE without the worst 0.1 % of pixels (caustic fireflies decide the plain mean '
                  'there; benches/README.md).']
    return '\n'.join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--reps', type=int, default=3)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--ref-spp', type=int, default=1024)
    ap.add_argument('--scenes', default=','.join(SCENES))
    ap.add_argument('--variant', default='llvm_ad_rgb')
    ap.add_argument('--epbr', default=os.path.join(ROOT, 'target', 'release', 'epbr'))
    ap.add_argument('--epbr-arg', action='append', default=[], help='extra argument for epbr render')
    ap.add_argument('--equal-time-max-spp', type=int, default=4096)
    ap.add_argument('--json', default=None)
    a = ap.parse_args()
    info = dict(date=datetime.datetime.now().astimezone().isoformat(timespec='seconds'), host=platform.node(),
                cpu=bvm.cpu_model(), cores=os.cpu_count(), git_commit=bvm.git_commit(), threads=a.threads,
                reps=a.reps, ref_spp=a.ref_spp, epbr_args=a.epbr_arg, variant=a.variant,
                loadavg_start=[round(x, 2) for x in os.getloadavg()])
    print(f"load average at start: {info['loadavg_start']}", flush=True)
    results = [bench_scene(a, n) for n in a.scenes.split(',')]
    info['loadavg_end'] = [round(x, 2) for x in os.getloadavg()]
    print()
    print(table(results))
    print(f"\n{info['date']}, {info['cpu']}, {a.threads} threads, load average {info['loadavg_start']} at the "
          f"start and {info['loadavg_end']} at the end; medians of {a.reps} runs; other processes used "
          f"{sum(r2['other_cpu_s'] for r in results for r2 in r['runs']):.0f} CPU-s during the runs")
    path = a.json
    if path is None:
        # One file per run: a second run on the same day adds the time instead of overwriting
        # the first (which may be committed).
        now = datetime.datetime.now()
        path = os.path.join(ROOT, 'benches', 'results', f"speed_table_{now.date().isoformat()}.json")
        if os.path.exists(path):
            path = path[:-len('.json')] + now.strftime('_%H%M.json')
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as f:
        json.dump(dict(info=info, table=table(results), results=results), f, indent=1)
    if a.json is None:
        import shutil
        shutil.copyfile(path, os.path.join(os.path.dirname(path), 'speed_table_latest.json'))
    print(f"wrote {os.path.relpath(path, ROOT)}")


if __name__ == '__main__':
    main()
