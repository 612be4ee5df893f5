"""Load an epbr dataset (``epbr dataset run`` + ``epbr dataset merge``) into numpy arrays.

    from epbr_dataset import load_view, EpbrDataset
    view = load_view("out/epbr-example/views/000003")
    view["beauty"]          # (H, W, 3) float32, linear HDR radiance
    view["x"]["N"]          # (H, W, 3) float32 camera-space normals; "D" -> (H, W) depth, ...
    view["ids"]["object_id"]  # (H, W) uint32, 0 = nothing
    view["meta"]["camera"]["world_from_camera_row_major"]

    ds = EpbrDataset("out/epbr-example", split="train", groups=["A", "N", "D", "E"])
    len(ds), ds[0]["x"]["A"].shape

``EpbrDataset`` has the interface of a PyTorch map-style dataset (``__len__``, ``__getitem__``,
an optional ``transform``), so ``torch.utils.data.DataLoader(EpbrDataset(...))`` works, but it
needs only numpy and OpenImageIO (PyPI ``openimageio``): it never imports torch.

Channels, units and conventions are in the dataset's ``dataset.json``: an EXR channel
``G.C`` (e.g. ``N.X``) belongs to group ``G``; groups with one channel are returned as (H, W)
arrays, the others as (H, W, k) in the file's channel order (X Y Z or R G B). Half-float
channels (``epbr ... --half``) are returned as float32 too.

Run ``python epbr_dataset.py DIR`` to print what a dataset holds.
"""

import json
import os
import sys

import numpy as np
import OpenImageIO as oiio

# Components in the order a group's channels are stacked.
_ORDER = {"X": 0, "Y": 1, "Z": 2, "R": 0, "G": 1, "B": 2, "A": 3, "I": 0}


def read_exr(path, groups=None):
    """Every channel group of an EXR (or those named in ``groups``) as numpy arrays, ids as
    uint32 and everything else as float32."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError(f"{path}: {oiio.geterror()}")
    try:
        spec = inp.spec()
        names = list(spec.channelnames)
        out = {}
        by_group = {}
        for i, n in enumerate(names):
            g, _, c = n.rpartition(".")
            if not g:  # beauty.exr: R G B
                g, c = "", n
            by_group.setdefault(g, []).append((_ORDER.get(c, 9), c, i))
        for g, chans in by_group.items():
            if groups is not None and g not in groups and g not in ("", "object_id", "material_id"):
                continue
            chans.sort()
            planes = []
            for _, c, i in chans:
                fmt = oiio.UINT32 if c == "I" else "float"
                a = inp.read_image(0, 0, i, i + 1, fmt)
                if a is None:
                    raise IOError(f"{path}: {inp.geterror()}")
                planes.append(a[:, :, 0])
            out[g] = planes[0] if len(planes) == 1 else np.stack(planes, axis=-1)
        return out
    finally:
        inp.close()


def load_view(view_dir, groups=None):
    """One view: beauty, the X buffers (all groups or ``groups``), ids, the exposed LDR image
    and meta.json."""
    with open(os.path.join(view_dir, "meta.json")) as f:
        meta = json.load(f)
    if meta.get("complete") is not True:
        raise ValueError(f"{view_dir}: the view is not complete")
    beauty = read_exr(os.path.join(view_dir, "beauty.exr"))[""]
    x = read_exr(os.path.join(view_dir, "x.exr"), groups)
    ids = {k: x.pop(k) for k in ("object_id", "material_id") if k in x}
    view = {"beauty": beauty, "x": x, "ids": ids, "meta": meta}
    ldr = os.path.join(view_dir, "ldr.png")
    if os.path.exists(ldr):
        view["ldr"] = oiio.ImageBuf(ldr).get_pixels(oiio.UINT8)
    return view


class EpbrDataset:
    """A map-style dataset over the views of a merged epbr dataset (``manifest.jsonl``),
    optionally one split; items are ``load_view`` dicts passed through ``transform``."""

    def __init__(self, root, split=None, groups=None, transform=None):
        self.root = root
        self.groups = groups
        self.transform = transform
        with open(os.path.join(root, "manifest.jsonl")) as f:
            rows = [json.loads(line) for line in f if line.strip()]
        self.views = [r for r in rows if split is None or r["split"] == split]
        with open(os.path.join(root, "dataset.json")) as f:
            self.info = json.load(f)

    def __len__(self):
        return len(self.views)

    def __getitem__(self, i):
        row = self.views[i]
        item = load_view(os.path.join(self.root, row["dir"]), self.groups)
        item["view"] = row["view"]
        item["split"] = row["split"]
        return self.transform(item) if self.transform else item


if __name__ == "__main__":
    ds = EpbrDataset(sys.argv[1])
    print(f"{ds.info['name']}: {len(ds)} views, splits {ds.info['splits']}")
    item = ds[0]
    print("view", item["view"], "beauty", item["beauty"].shape, item["beauty"].dtype)
    for g, a in sorted(item["x"].items()):
        print(f"  x.{g}: {a.shape} {a.dtype}")
    for g, a in item["ids"].items():
        print(f"  {g}: {a.shape} {a.dtype} max {a.max()}")
