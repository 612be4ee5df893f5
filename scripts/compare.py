#!/usr/bin/env python3
"""Compare two EXR images (an image against a reference) and write a false-colour error map.

Usage:
  .venv/bin/python scripts/compare.py IMAGE.exr REF.exr [--png ERR.png] [--signed-png DIFF.png]
        [--json OUT.json] [--channels R,G,B] [--max-relmse X] [--max-mean-dev 0.005]

Metrics (over all pixels and the compared channels, linear values, float64):
  relMSE   mean of (x - r)^2 / (r^2 + 0.01)          (the project's error measure, issue 4)
  MRE      mean of |x - r| / (|r| + 0.01)
  MAE      mean of |x - r|
  RMSE     sqrt(mean of (x - r)^2)
  PSNR     on sRGB-encoded values clipped to [0, 1], peak 1, in dB
  means    per-channel means of both images, their ratio image/ref and the deviation in %
  flipped  relMSE of the horizontally mirrored image: a diagnostic that catches a camera
           with image-right and world-x the wrong way round (Mitsuba's Cornell box convention)

The error PNG shows the per-pixel relMSE (mean over channels) on a log scale from 1e-5
(dark purple) to 1 (yellow), viridis-like. The optional signed PNG shows the relative
luminance difference (x - r) / (r + 0.01) clipped to +-SCALE: blue = image darker, red =
image brighter, white = equal.

Exit status: 0, or 1 when --max-relmse / --max-mean-dev is given and violated, 2 on bad input.
Reads EXRs with OpenImageIO's Python module (pip `openimageio`, see scripts/setup_python.sh);
falls back to Mitsuba's Bitmap when OpenImageIO is not importable.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

EPS = 0.01  # the relMSE / MRE denominator regulariser


# ----------------------------------------------------------------------------- I/O
def read_image(path, want=None):
    """Return (array HxWxC float32, channel names). `want`: list of channel names to select."""
    try:
        import OpenImageIO as oiio
    except ImportError:  # pragma: no cover - fallback path
        oiio = None
    if oiio is not None:
        inp = oiio.ImageInput.open(path)
        if inp is None:
            raise IOError(f"cannot open {path}: {oiio.geterror()}")
        spec = inp.spec()
        arr = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        inp.close()
        if arr is None:
            raise IOError(f"cannot read {path}: {oiio.geterror()}")
        arr = np.asarray(arr, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
        names = list(spec.channelnames)
    else:
        import mitsuba as mi
        mi.set_variant('scalar_rgb')
        bmp = mi.Bitmap(path)
        names = [f.name for f in bmp.struct_()]
        arr = np.array(bmp, dtype=np.float32)
        if arr.ndim == 2:
            arr = arr[..., None]
    if want:
        idx = []
        for w in want:
            if w not in names:
                raise ValueError(f"{path}: no channel {w!r} (has {names})")
            idx.append(names.index(w))
        return arr[..., idx], list(want)
    return arr, names


def pick_channels(names_a, names_b, requested=None):
    """Channel names to compare: requested, else R,G,B when both have them, else None (= by index)."""
    if requested:
        return requested
    if all(c in names_a for c in 'RGB') and all(c in names_b for c in 'RGB'):
        return ['R', 'G', 'B']
    return None


def write_png(path, rgb8):
    """Write an HxWx3 uint8 array as PNG (OpenImageIO, else Mitsuba Bitmap)."""
    tmp = path + '.tmp.png'
    try:
        import OpenImageIO as oiio
        out = oiio.ImageOutput.create(tmp)
        spec = oiio.ImageSpec(rgb8.shape[1], rgb8.shape[0], rgb8.shape[2], oiio.UINT8)
        if out is None or not out.open(tmp, spec):
            raise IOError(f"cannot write {path}: {oiio.geterror()}")
        out.write_image(np.ascontiguousarray(rgb8))
        out.close()
    except ImportError:  # pragma: no cover
        import mitsuba as mi
        mi.Bitmap(np.ascontiguousarray(rgb8), pixel_format=mi.Bitmap.PixelFormat.RGB).write(tmp)
    os.replace(tmp, path)


# ----------------------------------------------------------------------------- metrics
def srgb_encode(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def relmse_map(img, ref):
    """Per-pixel relMSE, averaged over channels (HxW, float64)."""
    d = img - ref
    return np.mean(d * d / (ref * ref + EPS), axis=-1)


def metrics(img, ref, names=None):
    """All metrics of img against ref (HxWxC arrays of equal shape). Returns a dict."""
    img = np.asarray(img, dtype=np.float64)
    ref = np.asarray(ref, dtype=np.float64)
    if img.shape != ref.shape:
        raise ValueError(f"shape mismatch: image {img.shape} vs reference {ref.shape}")
    finite = np.isfinite(img)
    n_nonfinite = int((~finite).sum())
    if n_nonfinite:
        img = np.where(finite, img, 0.0)
    d = img - ref
    nc = img.shape[-1]
    names = names or [str(i) for i in range(nc)]
    mse_ldr = float(np.mean((srgb_encode(img) - srgb_encode(ref)) ** 2))
    mean_img = img.mean(axis=(0, 1))
    mean_ref = ref.mean(axis=(0, 1))
    ratio = [float(a / b) if b != 0 else float('nan') for a, b in zip(mean_img, mean_ref)]
    flipped = img[:, ::-1, :]
    return {
        'relMSE': float(np.mean(d * d / (ref * ref + EPS))),
        'relMSE_per_channel': {n: float(np.mean(d[..., i] ** 2 / (ref[..., i] ** 2 + EPS)))
                               for i, n in enumerate(names)},
        'MRE': float(np.mean(np.abs(d) / (np.abs(ref) + EPS))),
        'MAE': float(np.mean(np.abs(d))),
        'RMSE': float(np.sqrt(np.mean(d * d))),
        'PSNR_sRGB_dB': float(10.0 * math.log10(1.0 / mse_ldr)) if mse_ldr > 0 else float('inf'),
        'channels': names,
        'mean_img': [float(v) for v in mean_img],
        'mean_ref': [float(v) for v in mean_ref],
        'mean_ratio': ratio,
        'mean_dev_percent': [100.0 * (r - 1.0) for r in ratio],
        'relMSE_if_mirrored': float(np.mean((flipped - ref) ** 2 / (ref * ref + EPS))),
        'nonfinite_values': n_nonfinite,
        'size': [int(img.shape[1]), int(img.shape[0])],
    }


# ----------------------------------------------------------------------------- false colour
# A viridis-like ramp: 9 anchors, linearly interpolated (dark purple -> blue -> green -> yellow).
_RAMP = np.array([
    (68, 1, 84), (71, 44, 122), (59, 81, 139), (44, 113, 142), (33, 144, 141),
    (39, 173, 129), (92, 200, 99), (170, 220, 50), (253, 231, 37)], dtype=np.float64)


def ramp(t):
    """Map t in [0,1] (any shape) to uint8 RGB via the viridis-like ramp."""
    t = np.clip(np.nan_to_num(t, nan=1.0), 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(t.astype(np.int64), len(_RAMP) - 2)
    f = (t - i)[..., None]
    rgb = _RAMP[i] * (1.0 - f) + _RAMP[i + 1] * f
    return np.clip(rgb + 0.5, 0, 255).astype(np.uint8)


def error_png(img, ref, path, lo=-5.0, hi=0.0):
    """False-colour per-pixel relMSE on a log10 scale [lo, hi]."""
    e = relmse_map(np.asarray(img, np.float64), np.asarray(ref, np.float64))
    t = (np.log10(np.maximum(e, 10.0 ** (lo - 1))) - lo) / (hi - lo)
    write_png(path, ramp(t))


def luminance(a):
    a = np.asarray(a, np.float64)
    if a.shape[-1] >= 3:
        return 0.2126 * a[..., 0] + 0.7152 * a[..., 1] + 0.0722 * a[..., 2]
    return a[..., 0]


def signed_png(img, ref, path, scale=0.25):
    """Relative luminance difference on a blue-white-red ramp, clipped to +-scale."""
    yi, yr = luminance(img), luminance(ref)
    s = np.clip((yi - yr) / (np.abs(yr) + EPS) / scale, -1.0, 1.0)
    s = np.nan_to_num(s, nan=0.0)
    pos, neg = np.maximum(s, 0.0), np.maximum(-s, 0.0)
    r = 1.0 - neg
    g = 1.0 - pos - neg
    b = 1.0 - pos
    rgb = np.stack([r, g, b], -1)
    write_png(path, np.clip(rgb * 255.0 + 0.5, 0, 255).astype(np.uint8))


# ----------------------------------------------------------------------------- CLI
def load_pair(image_path, ref_path, channels=None):
    img, ni = read_image(image_path)
    ref, nr = read_image(ref_path)
    chans = pick_channels(ni, nr, channels)
    if chans:
        img, _ = read_image(image_path, chans)
        ref, _ = read_image(ref_path, chans)
    else:
        nc = min(img.shape[-1], ref.shape[-1])
        img, ref = img[..., :nc], ref[..., :nc]
        chans = ni[:nc]
    return img, ref, chans


def format_report(m, image_path='image', ref_path='ref'):
    lines = [f"image {image_path}  vs  reference {ref_path}  ({m['size'][0]}x{m['size'][1]}, "
             f"channels {','.join(m['channels'])})"]
    lines.append(f"  relMSE  {m['relMSE']:.6g}   (per channel: " + ', '.join(
        f"{k} {v:.4g}" for k, v in m['relMSE_per_channel'].items()) + ')')
    lines.append(f"  MRE     {m['MRE']:.6g}")
    lines.append(f"  MAE     {m['MAE']:.6g}")
    lines.append(f"  RMSE    {m['RMSE']:.6g}")
    lines.append(f"  PSNR    {m['PSNR_sRGB_dB']:.3f} dB (sRGB, clipped)")
    for i, c in enumerate(m['channels']):
        lines.append(f"  mean {c:>2}: image {m['mean_img'][i]:.6f}  ref {m['mean_ref'][i]:.6f}  "
                     f"ratio {m['mean_ratio'][i]:.5f}  ({m['mean_dev_percent'][i]:+.3f} %)")
    if m['nonfinite_values']:
        lines.append(f"  WARNING: {m['nonfinite_values']} non-finite values in the image (set to 0)")
    if m['relMSE_if_mirrored'] < 0.5 * m['relMSE']:
        lines.append(f"  WARNING: the mirrored image matches better (relMSE {m['relMSE_if_mirrored']:.4g}):"
                     " image-left/right swapped?")
    return '\n'.join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('image')
    ap.add_argument('ref')
    ap.add_argument('--png', help='false-colour relMSE map (default: IMAGE_err.png next to IMAGE; "" = none)')
    ap.add_argument('--signed-png', help='signed relative luminance difference map')
    ap.add_argument('--signed-scale', type=float, default=0.25)
    ap.add_argument('--json', help='write the metrics as JSON here')
    ap.add_argument('--channels', help='comma-separated channel names, e.g. R,G,B or Y')
    ap.add_argument('--max-relmse', type=float, help='exit 1 if relMSE exceeds this')
    ap.add_argument('--max-mean-dev', type=float,
                    help='exit 1 if a channel mean deviates from the reference by more than this fraction')
    ap.add_argument('--quiet', action='store_true', help='print only the JSON')
    a = ap.parse_args(argv)

    try:
        img, ref, chans = load_pair(a.image, a.ref, a.channels.split(',') if a.channels else None)
        m = metrics(img, ref, chans)
    except (IOError, OSError, ValueError) as e:
        print(f"compare.py: {e}", file=sys.stderr)
        return 2

    png = a.png if a.png is not None else os.path.splitext(a.image)[0] + '_err.png'
    if png:
        error_png(img, ref, png)
        m['error_png'] = png
    if a.signed_png:
        signed_png(img, ref, a.signed_png, a.signed_scale)
        m['signed_png'] = a.signed_png

    if a.quiet:
        print(json.dumps(m, indent=1))
    else:
        print(format_report(m, a.image, a.ref))
        if png:
            print(f"  error map: {png} (log10 relMSE per pixel, -5 dark .. 0 yellow)")
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(m, f, indent=1)

    bad = []
    if a.max_relmse is not None and not m['relMSE'] <= a.max_relmse:
        bad.append(f"relMSE {m['relMSE']:.4g} > {a.max_relmse:.4g}")
    if a.max_mean_dev is not None:
        for c, r in zip(m['channels'], m['mean_ratio']):
            if not abs(r - 1.0) <= a.max_mean_dev:
                bad.append(f"mean {c} off by {100 * (r - 1):+.3f} % (limit {100 * a.max_mean_dev:.3g} %)")
    if bad:
        print('FAIL: ' + '; '.join(bad), file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
