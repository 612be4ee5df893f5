#!/usr/bin/env python3
"""Benchmark epbr against Mitsuba 3 (llvm_ad_rgb) on the Cornell box, in one run.

Usage (from the repository root; benches/bench_vs_mitsuba.sh sets up the venv and builds):
  .venv/bin/python benches/bench_vs_mitsuba.py [--spp 64] [--reps 3] [--threads 2]
        [--max-depth 8] [--res 512] [--no-epbr | --no-mitsuba] [--no-equal-time]
        [--wait-quiet SECONDS] [--json PATH]

Both renderers render the same scene (epbr: scenes/cornell-box; Mitsuba: benches/cbox/
cbox_anchor.xml, the scene its 4096-spp reference refs/cornell-box/cbox_ref.exr was made
from) at equal resolution, spp, max depth and thread count. Runs alternate in an ABBA order
(epbr, Mitsuba, Mitsuba, epbr, ...) after a warm-up of each (Mitsuba's first call JIT-compiles
its kernels; epbr's warms the page cache). A sample is one camera path:
Msamples/s = width * height * spp / seconds / 1e6.

Timings:
  epbr     render   the render time epbr reports in DIR/meta.json (no scene load, no output)
           process  wall time of the whole `epbr render` process (start-up, load, BVH, render,
                    writing EXR/PNG/JSON)
           CPU      user+system CPU seconds of the process (resource.getrusage RUSAGE_CHILDREN)
  Mitsuba  render   wall time of mi.render() plus the sync that evaluates it (scene loaded once)
           CPU      user+system CPU seconds of this Python process during that call
  other_cpu_s       CPU seconds spent by OTHER processes on the machine during the run
                    (from /proc/stat minus our own): > a few % of wall * cores = a busy machine

Image quality of each run against refs/cornell-box/cbox_ref.exr: relMSE = mean over pixels and
channels of (x - r)^2 / (r^2 + 0.01), and the per-channel means relative to the reference's.
Equal-time: Mitsuba is rendered once more with the spp it manages in epbr's median render
time, and the two relMSEs are compared; 'efficiency' = 1 / (relMSE * seconds) is reported too
(independent of spp as long as the error falls like 1/spp).

Prints a Markdown table and writes a JSON (default benches/results/bench_vs_mitsuba_<date>.json;
benches/results/latest.json is a copy). Images go to out/bench_vs_mitsuba/.
"""
import argparse
import datetime
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
import compare  # noqa: E402  (scripts/compare.py: EXR reading and the metrics)

MITSUBA_SCENE = os.path.join(ROOT, 'benches', 'cbox', 'cbox_anchor.xml')
REF = os.path.join(ROOT, 'refs', 'cornell-box', 'cbox_ref.exr')
MAX_PASS_SPP = 256  # Mitsuba's llvm wavefront holds every sample at once: split larger renders


# ----------------------------------------------------------------------------- machine
def own_cpu_s():
    """CPU seconds of this process plus its waited-for children."""
    s = resource.getrusage(resource.RUSAGE_SELF)
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def machine_busy_s():
    """Busy CPU seconds of the whole machine since boot (all cores), from /proc/stat."""
    try:
        with open('/proc/stat') as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return float('nan')
    # user nice system idle iowait irq softirq steal ...
    busy = v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)
    return busy / os.sysconf('SC_CLK_TCK')


class Meter:
    """Wall time, own CPU and other processes' CPU over a with-block."""

    def __enter__(self):
        self.load1 = os.getloadavg()[0]
        self.c0, self.b0, self.t0 = own_cpu_s(), machine_busy_s(), time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        self.cpu = own_cpu_s() - self.c0
        self.other = max(0.0, machine_busy_s() - self.b0 - self.cpu)
        return False


def cpu_model():
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def git_commit():
    try:
        return subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def wait_quiet(limit, max_wait):
    """Wait (up to max_wait s) until the 1-minute load average is below limit."""
    t0 = time.time()
    while os.getloadavg()[0] > limit and time.time() - t0 < max_wait:
        print(f"  waiting for a quiet machine: load {os.getloadavg()[0]:.2f} > {limit}", flush=True)
        time.sleep(15)
    return os.getloadavg()[0]


# ----------------------------------------------------------------------------- epbr
def flatten(d, prefix=''):
    out = {}
    if isinstance(d, dict):
        for k, v in d.items():
            out.update(flatten(v, f'{prefix}{k}.'))
    else:
        out[prefix[:-1]] = d
    return out


def meta_render_seconds(meta):
    """The render time from epbr's meta.json (the key names are matched loosely)."""
    flat = flatten(meta)
    preferred = ['render_seconds', 'seconds_render', 'render_time_s', 'render_s', 'seconds',
                 'elapsed_seconds', 'wall_seconds', 'time_s']
    for want in preferred:
        for k, v in flat.items():
            if k.split('.')[-1] == want and isinstance(v, (int, float)) and v > 0:
                return float(v), k
    return None, None


def meta_samples_per_second(meta):
    flat = flatten(meta)
    for k, v in flat.items():
        leaf = k.split('.')[-1].lower()
        if ('samples_per_s' in leaf or leaf in ('sps', 'samples_per_sec')) and isinstance(v, (int, float)):
            scale = 1e6 if leaf.startswith('msamples') or leaf.startswith('mega') else 1.0
            return float(v) * scale, k
    return None, None


def run_epbr(a, spp, seed, outdir):
    if os.path.isdir(outdir):
        shutil.rmtree(outdir)
    cmd = [a.epbr, 'render', a.scene, '--spp', str(spp), '--max-depth', str(a.max_depth),
           '--width', str(a.res), '--height', str(a.res), '--seed', str(seed),
           '--threads', str(a.threads), '--out', outdir] + ([] if a.with_x else ['--no-x']) + a.epbr_arg
    with Meter() as m:
        p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"epbr failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-3000:]}")
    meta = {}
    meta_path = os.path.join(outdir, 'meta.json')
    if os.path.exists(meta_path):
        with open(meta_path) as f:
            meta = json.load(f)
    render_s, key = meta_render_seconds(meta)
    sps, sps_key = meta_samples_per_second(meta)
    img, _ = compare.read_image(os.path.join(outdir, 'beauty.exr'), ['R', 'G', 'B'])
    return dict(renderer='epbr', spp=spp, seed=seed, process_wall_s=m.wall, cpu_s=m.cpu,
                render_s=render_s, render_s_key=key, meta_samples_per_s=sps, meta_sps_key=sps_key,
                other_cpu_s=m.other, load1_before=m.load1, cmd=' '.join(cmd)), img, meta


# ----------------------------------------------------------------------------- Mitsuba
class Mitsuba:
    def __init__(self, a):
        import mitsuba as mi
        import drjit as dr
        self.mi, self.dr = mi, dr
        dr.set_thread_count(a.threads)
        mi.set_variant(a.variant)
        t0 = time.perf_counter()
        self.scene = mi.load_file(MITSUBA_SCENE, res=a.res, max_depth=a.max_depth, spp=min(a.spp, MAX_PASS_SPP))
        self.load_s = time.perf_counter() - t0
        self.version = mi.__version__
        self.variant = a.variant
        self.threads = dr.thread_count()

    def render(self, spp, seed):
        """Render spp samples (in passes of <= MAX_PASS_SPP, distinct seeds) -> (row, image)."""
        mi, dr = self.mi, self.dr
        passes = []
        left = spp
        while left > 0:
            passes.append(min(left, MAX_PASS_SPP))
            left -= passes[-1]
        acc = None
        with Meter() as m:
            for i, n in enumerate(passes):
                img = mi.render(self.scene, spp=n, seed=seed * 1000 + i)
                arr = np.array(img, dtype=np.float64)  # forces evaluation
                dr.sync_thread()
                acc = arr * n if acc is None else acc + arr * n
        img = (acc / spp).astype(np.float32)[..., :3]
        return dict(renderer='mitsuba', spp=spp, seed=seed, render_s=m.wall, cpu_s=m.cpu,
                    other_cpu_s=m.other, load1_before=m.load1, passes=passes), img

    def write_exr(self, path, img):
        self.mi.Bitmap(img).write(path)


# ----------------------------------------------------------------------------- summary
def msps(res, spp, s):
    return res * res * spp / s / 1e6 if s else None


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt(x, nd=3):
    if x is None:
        return '-'
    if isinstance(x, float):
        return f'{x:.{nd}f}' if abs(x) >= 10 ** (-nd) or x == 0 else f'{x:.{nd}g}'
    return str(x)


def summarize(rows, res):
    out = {}
    for r in rows:
        r['quality'] = {k: r['metrics'][k] for k in ('relMSE', 'mean_ratio', 'PSNR_sRGB_dB')}
    for name in ('epbr', 'mitsuba'):
        rs = [r for r in rows if r['renderer'] == name and not r.get('equal_time')]
        if not rs:
            continue
        spp = rs[0]['spp']
        s = dict(runs=len(rs), spp=spp)
        s['render_s_median'] = median([r['render_s'] for r in rs])
        s['Msamples_per_s'] = msps(res, spp, s['render_s_median'])
        s['cpu_s_median'] = median([r['cpu_s'] for r in rs])
        s['Msamples_per_cpu_s'] = msps(res, spp, s['cpu_s_median'])
        if name == 'epbr':
            s['process_wall_s_median'] = median([r['process_wall_s'] for r in rs])
            s['Msamples_per_s_process'] = msps(res, spp, s['process_wall_s_median'])
        s['relMSE_median'] = median([r['metrics']['relMSE'] for r in rs])
        s['mean_ratio_median'] = [median([r['metrics']['mean_ratio'][c] for r in rs]) for c in range(3)]
        s['efficiency_median'] = median([1.0 / (r['metrics']['relMSE'] * r['render_s'])
                                         for r in rs if r['render_s'] and r['metrics']['relMSE'] > 0])
        s['other_cpu_s_total'] = sum(r['other_cpu_s'] for r in rs)
        s['wall_s_total'] = sum((r.get('process_wall_s') or r['render_s'] or 0) for r in rs)
        out[name] = s
    if 'epbr' in out and 'mitsuba' in out:
        e, m = out['epbr'], out['mitsuba']
        out['ratio_epbr_over_mitsuba'] = {
            'Msamples_per_s': e['Msamples_per_s'] / m['Msamples_per_s'] if e['Msamples_per_s'] else None,
            'Msamples_per_s_process': e['Msamples_per_s_process'] / m['Msamples_per_s']
            if e.get('Msamples_per_s_process') else None,
            'Msamples_per_cpu_s': e['Msamples_per_cpu_s'] / m['Msamples_per_cpu_s'],
            'relMSE_equal_spp': e['relMSE_median'] / m['relMSE_median'],
            'efficiency': e['efficiency_median'] / m['efficiency_median']
            if e['efficiency_median'] and m['efficiency_median'] else None,
        }
    return out


def print_table(summary, eq, res):
    rows = []
    for name, label in (('epbr', 'epbr'), ('mitsuba', 'Mitsuba 3 llvm_ad_rgb')):
        s = summary.get(name)
        if not s:
            continue
        mr = ' / '.join(f'{x:.4f}' for x in s['mean_ratio_median'])
        rows.append(f"| {label} | {s['spp']} | {s['runs']} | {fmt(s['render_s_median'])} | "
                    f"{fmt(s.get('process_wall_s_median'))} | {fmt(s['Msamples_per_s'])} | "
                    f"{fmt(s.get('Msamples_per_s_process'))} | {fmt(s['Msamples_per_cpu_s'])} | "
                    f"{s['relMSE_median']:.5f} | {mr} | {fmt(s['efficiency_median'], 1)} | "
                    f"{fmt(s['other_cpu_s_total'], 1)} |")
    print(f"\nCornell box {res}x{res}, medians over the runs (render = renderer's own render time; "
          "process = whole epbr process)")
    print('| renderer | spp | runs | render [s] | process [s] | Msamples/s (render) | Msamples/s (process) '
          '| Msamples/CPU-s | relMSE | mean R/G/B vs ref | efficiency 1/(relMSE*s) | other procs CPU [s] |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|')
    for r in rows:
        print(r)
    q = summary.get('ratio_epbr_over_mitsuba')
    if q:
        print(f"\nepbr / Mitsuba: Msamples/s {fmt(q['Msamples_per_s'])} (render), "
              f"{fmt(q['Msamples_per_s_process'])} (whole process); per CPU-second {fmt(q['Msamples_per_cpu_s'])}; "
              f"relMSE at equal spp {fmt(q['relMSE_equal_spp'])}; efficiency {fmt(q['efficiency'])}")
    if eq:
        print(f"equal time ({eq['seconds']:.2f} s = epbr's median render time): epbr {eq['epbr_spp']} spp "
              f"relMSE {eq['epbr_relMSE']:.5f}  vs  Mitsuba {eq['mitsuba_spp']} spp in {eq['mitsuba_render_s']:.2f} s "
              f"relMSE {eq['mitsuba_relMSE']:.5f}  (ratio epbr/Mitsuba {eq['relMSE_ratio']:.3f})")


# ----------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--spp', type=int, default=64)
    ap.add_argument('--reps', type=int, default=3)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--max-depth', type=int, default=8)
    ap.add_argument('--res', type=int, default=512)
    ap.add_argument('--variant', default='llvm_ad_rgb')
    ap.add_argument('--epbr', default=os.path.join(ROOT, 'target', 'release', 'epbr'))
    ap.add_argument('--scene', default='scenes/cornell-box')
    ap.add_argument('--epbr-arg', action='append', default=[], help='extra argument for epbr render (repeatable)')
    ap.add_argument('--with-x', action='store_true',
                    help='let epbr also compute and write its intrinsic buffers (x.exr); default --no-x, '
                         'since Mitsuba renders the image only')
    ap.add_argument('--ref', default=REF)
    ap.add_argument('--work', default=os.path.join(ROOT, 'out', 'bench_vs_mitsuba'))
    ap.add_argument('--json', default=None)
    ap.add_argument('--no-epbr', action='store_true')
    ap.add_argument('--no-mitsuba', action='store_true')
    ap.add_argument('--no-equal-time', action='store_true')
    ap.add_argument('--warmup-spp', type=int, default=None, help='epbr warm-up spp (default min(spp, 4))')
    ap.add_argument('--equal-time-max-spp', type=int, default=2048)
    ap.add_argument('--wait-quiet', type=float, default=0.0,
                    help='wait up to this many seconds for the 1-min load average to drop below --quiet-load')
    ap.add_argument('--quiet-load', type=float, default=0.7)
    a = ap.parse_args()

    do_epbr, do_mi = not a.no_epbr, not a.no_mitsuba
    if do_epbr and not os.path.exists(a.epbr):
        sys.exit(f"no epbr binary at {a.epbr}: run `cargo build --release` (or pass --no-epbr)")
    os.makedirs(a.work, exist_ok=True)
    ref, _ = compare.read_image(a.ref, ['R', 'G', 'B'])
    if ref.shape[:2] != (a.res, a.res):
        print(f"warning: reference is {ref.shape[1]}x{ref.shape[0]}, rendering {a.res}x{a.res}: "
              "no image comparison", file=sys.stderr)
        ref = None

    info = dict(date=datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
                host=platform.node(), cpu=cpu_model(), cores=os.cpu_count(), git_commit=git_commit(),
                python=platform.python_version(), res=a.res, spp=a.spp, max_depth=a.max_depth,
                threads=a.threads, reps=a.reps, epbr_intrinsic_buffers=a.with_x, reference=os.path.relpath(a.ref, ROOT),
                epbr_scene=a.scene if do_epbr else None, mitsuba_scene=os.path.relpath(MITSUBA_SCENE, ROOT))
    if a.wait_quiet > 0:
        wait_quiet(a.quiet_load, a.wait_quiet)
    info['loadavg_start'] = [round(x, 2) for x in os.getloadavg()]
    print(f"load average at start: {info['loadavg_start']}", flush=True)
    if info['loadavg_start'][0] > 1.0:
        print("WARNING: the machine is busy (load > 1): timings will be low and noisy", flush=True)

    mit = None
    if do_mi:
        mit = Mitsuba(a)
        info.update(mitsuba_version=mit.version, mitsuba_variant=mit.variant, mitsuba_threads=mit.threads,
                    mitsuba_scene_load_s=round(mit.load_s, 3))
        r, _ = mit.render(a.spp, seed=999)
        info['mitsuba_warmup_s'] = round(r['render_s'], 3)
        print(f"Mitsuba {mit.version} {mit.variant} warm-up (includes JIT): {r['render_s']:.2f} s", flush=True)
    if do_epbr:
        r, _, meta = run_epbr(a, a.warmup_spp or min(a.spp, 4), 999, os.path.join(a.work, 'epbr_warmup'))
        info['epbr_version'] = next((v for k, v in flatten(meta).items()
                                     if k.split('.')[-1] in ('version', 'renderer_version')), None)
        info['epbr_settings'] = meta.get('settings')
        info['epbr_meta_keys'] = {'render_seconds': r['render_s_key'], 'samples_per_s': r['meta_sps_key']}
        print(f"epbr warm-up: {r['process_wall_s']:.2f} s (meta render time key: {r['render_s_key']})", flush=True)

    rows = []
    last = {}
    pooled = {}

    def do(name, rep):
        seed = rep + 1
        if name == 'epbr':
            row, img, _ = run_epbr(a, a.spp, seed, os.path.join(a.work, f'epbr_{rep}'))
            if row['render_s'] is None:
                row['render_s'] = row['process_wall_s']
                row['render_s_key'] = 'process wall (no render time in meta.json)'
        else:
            row, img = mit.render(a.spp, seed)
        row['rep'] = rep
        row['metrics'] = compare.metrics(img, ref, ['R', 'G', 'B']) if ref is not None else None
        last[name] = img
        acc, n = pooled.get(name, (0.0, 0))
        pooled[name] = (acc + img.astype(np.float64), n + 1)
        rows.append(row)
        mq = row['metrics']
        print(f"  rep {rep} {name:7s}: render {row['render_s']:.3f} s"
              + (f", process {row['process_wall_s']:.3f} s" if 'process_wall_s' in row else '')
              + f", CPU {row['cpu_s']:.2f} s, other procs {row['other_cpu_s']:.2f} CPU-s, "
              f"{msps(a.res, a.spp, row['render_s']):.3f} Msamples/s"
              + (f", relMSE {mq['relMSE']:.5f}, means/ref " + '/'.join(f'{x:.4f}' for x in mq['mean_ratio'])
                 if mq else ''), flush=True)

    order = [n for n, on in (('epbr', do_epbr), ('mitsuba', do_mi)) if on]
    for rep in range(a.reps):
        for name in (order if rep % 2 == 0 else order[::-1]):
            do(name, rep)

    for name, img in last.items():
        path = os.path.join(a.work, f'{name}_{a.spp}spp.exr')
        if name == 'mitsuba':
            mit.write_exr(path, img)
        if ref is not None:
            compare.error_png(img, ref, os.path.join(a.work, f'{name}_{a.spp}spp_err.png'))
            compare.signed_png(img, ref, os.path.join(a.work, f'{name}_{a.spp}spp_signed.png'))

    if ref is None:
        for r in rows:
            r['metrics'] = {'relMSE': float('nan'), 'mean_ratio': [float('nan')] * 3, 'PSNR_sRGB_dB': float('nan')}
    summary = summarize(rows, a.res)

    # pooled over all runs (independent seeds): a tighter estimate of each channel mean
    for name, (acc, n) in pooled.items():
        if name in summary and ref is not None:
            summary[name]['mean_ratio_all_runs_pooled'] = [
                float(x) for x in (acc / n).mean(axis=(0, 1)) / ref.astype(np.float64).mean(axis=(0, 1))]

    eq = None
    if do_epbr and do_mi and not a.no_equal_time and ref is not None:
        te, tm = summary['epbr']['render_s_median'], summary['mitsuba']['render_s_median']
        m_spp = max(1, min(a.equal_time_max_spp, round(a.spp * te / tm)))
        if m_spp == a.spp:
            m_relmse, m_s = summary['mitsuba']['relMSE_median'], tm
        else:
            row, img = mit.render(m_spp, seed=777)
            row['equal_time'] = True
            row['metrics'] = compare.metrics(img, ref, ['R', 'G', 'B'])
            rows.append(row)
            m_relmse, m_s = row['metrics']['relMSE'], row['render_s']
        eq = dict(seconds=te, epbr_spp=a.spp, epbr_relMSE=summary['epbr']['relMSE_median'],
                  mitsuba_spp=m_spp, mitsuba_render_s=m_s, mitsuba_relMSE=m_relmse,
                  relMSE_ratio=summary['epbr']['relMSE_median'] / m_relmse)

    info['loadavg_end'] = [round(x, 2) for x in os.getloadavg()]
    for r in rows:
        if r.get('metrics'):
            r['metrics'] = {k: r['metrics'][k] for k in ('relMSE', 'relMSE_per_channel', 'MRE', 'MAE', 'RMSE',
                                                           'PSNR_sRGB_dB', 'mean_img', 'mean_ratio',
                                                           'nonfinite_values')}
        r.pop('quality', None)
    result = dict(info=info, summary=summary, equal_time=eq, runs=rows)
    print_table(summary, eq, a.res)
    print(f"load average at end: {info['loadavg_end']}")

    path = a.json or os.path.join(ROOT, 'benches', 'results',
                                  f"bench_vs_mitsuba_{datetime.date.today().isoformat()}_{a.spp}spp.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as f:
        json.dump(result, f, indent=1)
    if a.json is None:
        shutil.copyfile(path, os.path.join(os.path.dirname(path), 'latest.json'))
    print(f"wrote {os.path.relpath(path, ROOT)}; images and error maps in {os.path.relpath(a.work, ROOT)}/")


if __name__ == '__main__':
    main()
