#!/usr/bin/env python3
"""Mitsuba 3 on the Cornell box (benches/cbox/cbox_anchor.xml): single renders and seed statistics.

Usage (from the repository root, after scripts/setup_python.sh):
  .venv/bin/python benches/mitsuba_cbox.py render --spp 64 [--seed 1] [--out out/mitsuba/cbox_64spp.exr]
  .venv/bin/python benches/mitsuba_cbox.py stats  --spp 64 --seeds 8 [--json refs/cornell-box/mitsuba_seed_stats_64spp.json]

render: one image (llvm_ad_rgb, 512x512, max_depth 8, 2 threads by default) and its metrics
        against refs/cornell-box/cbox_ref.exr.
stats:  renders --seeds independent images and reports the mean and standard deviation over
        seeds of the relMSE and of each channel mean relative to the reference: the spread an
        unbiased 64-spp renderer with independent samples shows, which tells how tight a
        statistical regression test on those numbers can be.
"""
import argparse
import datetime
import json
import os
import statistics
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_vs_mitsuba as bvm  # noqa: E402  (Mitsuba wrapper, metrics via scripts/compare.py)

compare = bvm.compare


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('cmd', choices=['render', 'stats'])
    ap.add_argument('--spp', type=int, default=64)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--seeds', type=int, default=8)
    ap.add_argument('--res', type=int, default=512)
    ap.add_argument('--max-depth', type=int, default=8)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--variant', default='llvm_ad_rgb')
    ap.add_argument('--ref', default=bvm.REF)
    ap.add_argument('--out', default=None)
    ap.add_argument('--json', default=None)
    a = ap.parse_args()

    mit = bvm.Mitsuba(a)
    ref, _ = compare.read_image(a.ref, ['R', 'G', 'B'])
    if a.cmd == 'render':
        row, img = mit.render(a.spp, a.seed)
        out = a.out or os.path.join(bvm.ROOT, 'out', 'mitsuba', f'cbox_{a.variant}_{a.spp}spp_seed{a.seed}.exr')
        os.makedirs(os.path.dirname(out), exist_ok=True)
        mit.write_exr(out, img)
        m = compare.metrics(img, ref, ['R', 'G', 'B'])
        print(compare.format_report(m, out, a.ref))
        print(f"  render {row['render_s']:.3f} s, {bvm.msps(a.res, a.spp, row['render_s']):.3f} Msamples/s")
        return

    mit.render(a.spp, seed=999)  # warm-up (JIT)
    rel, ratios, per_ch = [], [], []
    for s in range(1, a.seeds + 1):
        row, img = mit.render(a.spp, s)
        m = compare.metrics(img, ref, ['R', 'G', 'B'])
        rel.append(m['relMSE'])
        ratios.append(m['mean_ratio'])
        per_ch.append([m['relMSE_per_channel'][c] for c in 'RGB'])
        print(f"seed {s}: relMSE {m['relMSE']:.6f}  means/ref " + '/'.join(f'{x:.5f}' for x in m['mean_ratio'])
              + f"  ({row['render_s']:.2f} s)", flush=True)
    ratios = np.array(ratios)
    res = dict(
        what=f"Mitsuba {mit.version} {a.variant}, Cornell box {a.res}x{a.res}, {a.spp} spp, max_depth "
             f"{a.max_depth}: spread over {a.seeds} independent seeds of the error against "
             f"{os.path.relpath(a.ref, bvm.ROOT)} (4096 spp)",
        date=datetime.date.today().isoformat(), spp=a.spp, seeds=a.seeds, res=a.res, max_depth=a.max_depth,
        relMSE_def='mean over pixels and channels of (x - r)^2 / (r^2 + 0.01)',
        relMSE_mean=statistics.mean(rel), relMSE_std=statistics.stdev(rel) if len(rel) > 1 else None,
        relMSE_min=min(rel), relMSE_max=max(rel),
        relMSE_per_channel_mean=[float(x) for x in np.mean(per_ch, axis=0)],
        mean_ratio_mean=[float(x) for x in ratios.mean(axis=0)],
        mean_ratio_std=[float(x) for x in ratios.std(axis=0, ddof=1)] if len(rel) > 1 else None,
        reference_mean_rgb=[float(x) for x in ref.astype(np.float64).mean(axis=(0, 1))],
        runs=[dict(seed=s + 1, relMSE=r, mean_ratio=[float(x) for x in q]) for s, (r, q) in enumerate(zip(rel, ratios))],
    )
    print(json.dumps({k: v for k, v in res.items() if k != 'runs'}, indent=1))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(res, f, indent=1)
        print(f"wrote {a.json}")


if __name__ == '__main__':
    main()
