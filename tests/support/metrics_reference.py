#!/usr/bin/env python3
"""The reference implementations' numbers for tests/metrics_reference.rs.

Usage: .venv/bin/python tests/support/metrics_reference.py IMAGE.exr REFERENCE.exr X.exr OUTDIR
Writes OUTDIR/reference.json with, per mask (all, background, transparent, specular, diffuse),
the mean of each reference implementation's per-pixel map over the mask:
  SSIM      scikit-image structural_similarity(gaussian_weights=True, sigma=1.5,
            use_sample_covariance=False, data_range=1, full=True) per channel; the channel
            maps averaged; the 5-pixel border dropped (where scikit-image's mean drops it)
  FLIP      flip_evaluator.evaluate(ref, img, "LDR") on the tonemapped (sRGB) pair
  HDR_FLIP  flip_evaluator.evaluate(ref, img, "HDR") on the HDR pair
and also whole-image checks: skimage's own mean SSIM, flip_evaluator's own mean FLIP, the
HDR-FLIP exposure range, the LDR-FLIP mean of the 8-bit-quantised tonemapped pair, and
scripts/compare.py's relMSE and MAE (the project's earlier Python definitions), per mask.
Also writes OUTDIR/image_ldr.exr and OUTDIR/reference_ldr.exr, the tonemapped pair in float,
for `oiiotool --diff` (PSNR). Tonemap: clip to [0, 1], sRGB-encode, as epbr's previews.
"""
import json
import os
import sys

import numpy as np
import OpenImageIO as oiio
import flip_evaluator as flip
from skimage.metrics import structural_similarity

BORDER = 5
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
import compare  # noqa: E402  (scripts/compare.py)


def read(path, names):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise SystemExit(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    data = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    data = np.asarray(data, np.float32).reshape(spec.height, spec.width, spec.nchannels)
    chans = list(spec.channelnames)
    return np.stack([data[..., chans.index(n)] for n in names], -1)


def write(path, arr):
    out = oiio.ImageOutput.create(path)
    spec = oiio.ImageSpec(arr.shape[1], arr.shape[0], arr.shape[2], oiio.FLOAT)
    out.open(path, spec)
    out.write_image(np.ascontiguousarray(arr, np.float32))
    out.close()


def tonemap(x):
    x = np.clip(x.astype(np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def main(image, reference, x_path, outdir):
    img = read(image, "RGB")
    ref = read(reference, "RGB")
    x = read(x_path, ["alpha.A", "T.Y", "M.Y", "R.Y"])
    alpha, t, m, r = (x[..., i] for i in range(4))
    masks = {"all": np.ones(alpha.shape, bool)}
    masks["background"] = alpha <= 0
    masks["transparent"] = ~masks["background"] & (t > 0)
    masks["specular"] = ~masks["background"] & ~masks["transparent"] & ((m > 0.5) | (r < 0.3))
    masks["diffuse"] = ~masks["background"] & ~masks["transparent"] & ~masks["specular"]

    il, rl = tonemap(img), tonemap(ref)
    write(f"{outdir}/image_ldr.exr", il)
    write(f"{outdir}/reference_ldr.exr", rl)

    # SSIM: per-channel maps, averaged; the whole-image mean straight from scikit-image too.
    maps, means = [], []
    for c in range(3):
        mean_c, s = structural_similarity(il[..., c], rl[..., c], gaussian_weights=True, sigma=1.5,
                                          use_sample_covariance=False, data_range=1.0, full=True)
        maps.append(s)
        means.append(mean_c)
    ssim_map = np.mean(maps, axis=0)
    ssim_rgb = structural_similarity(il, rl, gaussian_weights=True, sigma=1.5,
                                     use_sample_covariance=False, data_range=1.0, channel_axis=-1)
    inside = np.zeros(alpha.shape, bool)
    inside[BORDER:-BORDER, BORDER:-BORDER] = True

    f_ldr, f_ldr_mean, _ = flip.evaluate(rl.astype(np.float32), il.astype(np.float32), "LDR",
                                         applyMagma=False)
    f_hdr, f_hdr_mean, p_hdr = flip.evaluate(ref, img, "HDR", applyMagma=False)
    q = lambda a: (np.round(a * 255.0) / 255.0).astype(np.float32)  # noqa: E731
    _, f_ldr8_mean, _ = flip.evaluate(q(rl), q(il), "LDR", applyMagma=False)
    f_ldr, f_hdr = np.squeeze(f_ldr), np.squeeze(f_hdr)

    out = {"masks": {}, "ssim_skimage_mean": float(ssim_rgb),
           "ssim_channel_means": [float(v) for v in means],
           "flip_evaluator_mean": float(f_ldr_mean), "hdr_flip_evaluator_mean": float(f_hdr_mean),
           "flip_8bit_mean": float(f_ldr8_mean),
           "hdr_exposures": {k: p_hdr[k] for k in ("startExposure", "stopExposure", "numExposures")}}
    for name, mk in masks.items():
        k = int(mk.sum())
        ks = mk & inside
        out["masks"][name] = {
            "pixels": k,
            "SSIM": float(ssim_map[ks].mean()) if ks.any() else None,
            "FLIP": float(f_ldr[mk].astype(np.float64).mean()) if k else None,
            "HDR_FLIP": float(f_hdr[mk].astype(np.float64).mean()) if k else None,
        }
        if k:
            cm = compare.metrics(img[mk][None], ref[mk][None])
            out["masks"][name].update(relMSE=cm["relMSE"], MAE=cm["MAE"], RMSE=cm["RMSE"],
                                      PSNR=cm["PSNR_sRGB_dB"])
    with open(f"{outdir}/reference.json", "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    if len(sys.argv) != 5:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
