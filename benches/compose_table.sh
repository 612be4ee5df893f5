#!/usr/bin/env bash
# The README's compositor table (like the ePBR paper's Table 2): the error of the screen-space
# composition against the traced beauty, per bundled scene and per mask, with the reflections
# marched in the composed image (`--ssr-source composed`, the default: all a network pipeline
# has), marched in the traced beauty (`--ssr-source beauty`) and taken from the traced
# mirror radiance (`--oracle`), the composition time, and `--mode exact` as the error floor.
#
#   benches/compose_table.sh [--spp N] [--scale K] [--threads T] [--scenes "a b c"]
#
# Each scene is rendered once (`--x-extra mirror`, at 1/K of its own resolution, default
# K = 2, and N spp, default 64) into target/compose-table/SCENE/ (reused when its meta.json
# says the same settings), composed in the three ways and measured with `epbr compare`
# (relMSE on HDR values; PSNR, SSIM, LDR-FLIP on the tonemapped pair; masks from the render's
# X). Writes benches/results/compose_table_latest.json (every number, the settings, date and
# load averages) and prints the Markdown table.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
spp=64 scale=2 threads=2
scenes="cornell-box cornell-box-glass kitchen living-room material-spheres daylit-room"
while [ $# -gt 0 ]; do
  case "$1" in
    --spp) spp=$2; shift 2 ;;
    --scale) scale=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --scenes) scenes=$2; shift 2 ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "compose_table.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
cd "$root"
cargo build --release --quiet
epbr="$root/target/release/epbr"
work="$root/target/compose-table"
mkdir -p "$work" benches/results
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date -u +%Y-%m-%dT%H:%M:%SZ)

# The resolution of a scene's first camera divided by `scale`: scene.toml's width/height, or
# for a folder holding one glTF, 640 pixels wide at its first camera's aspect ratio.
size_of() {
  python3 - "$1" "$scale" <<'PY'
import glob, json, re, sys
d, k = sys.argv[1], int(sys.argv[2])
try:
    t = open(f"{d}/scene.toml").read()
    w = int(re.search(r"^\s*width\s*=\s*(\d+)", t, re.M).group(1))
    h = int(re.search(r"^\s*height\s*=\s*(\d+)", t, re.M).group(1))
except OSError:
    g = json.load(open(glob.glob(f"{d}/*.gltf")[0]))
    a = g["cameras"][0]["perspective"].get("aspectRatio", 16 / 9)
    w, h = 640, round(640 / a)
print(w // k, h // k)
PY
}

for s in $scenes; do
  if [ ! -f "scenes/$s/scene.toml" ] && ! ls scenes/"$s"/*.gltf > /dev/null 2>&1; then
    echo "($s: not bundled, skipped)" >&2; continue
  fi
  read -r w h < <(size_of "scenes/$s")
  dir="$work/$s"
  tag="$w x $h, $spp spp, mirror"
  if [ "$(cat "$dir/settings.txt" 2>/dev/null)" != "$tag" ] || [ ! -f "$dir/meta.json" ]; then
    echo "rendering $s at ${w}x${h}, $spp spp (--x-extra mirror)" >&2
    rm -rf "$dir"
    /usr/bin/time -f "%e %U %S" -o "$work/$s.render-time" \
      "$epbr" render "scenes/$s" --width "$w" --height "$h" --spp "$spp" --threads "$threads" \
      --x-extra mirror --out "$dir" --quiet
    echo "$tag" > "$dir/settings.txt"
  fi
  for v in composed beauty oracle exact; do
    mode=screen-space
    case $v in
      exact) args=(); mode=exact ;;
      composed) args=() ;;
      beauty) args=(--ssr-source beauty) ;;
      oracle) args=(--oracle) ;;
    esac
    "$epbr" compose "$dir" --mode "$mode" ${args[@]+"${args[@]}"} --threads "$threads" \
      --out "$dir/table-$v.exr" > /dev/null
    "$epbr" compare "$dir/table-$v.exr" "$dir/beauty.exr" --x "$dir" --report "$dir/report-$v" \
      --quiet > /dev/null
  done
  echo "composed and compared $s" >&2
done

load_after=$(cut -d' ' -f1-3 /proc/loadavg)
python3 - "$work" "$scenes" "$spp" "$scale" "$threads" "$start" "$load_before" "$load_after" <<'EOF'
import json, os, sys, math
work, scenes, spp, scale, threads, start, lb, la = sys.argv[1:]
variants = [("composed", "--ssr-source composed"), ("beauty", "--ssr-source beauty"),
            ("oracle", "--oracle")]
masks = ["all", "diffuse", "specular", "transparent", "background"]
metrics = ["relMSE", "PSNR", "SSIM", "FLIP"]
out = {"date": start, "spp": int(spp), "scale": int(scale), "threads": int(threads),
       "load_average_before": lb, "load_average_after": la,
       "command": f"benches/compose_table.sh --spp {spp} --scale {scale} --threads {threads}",
       "scenes": []}
for s in scenes.split():
    d = os.path.join(work, s)
    if not os.path.isfile(os.path.join(d, "meta.json")):
        continue
    meta = json.load(open(os.path.join(d, "meta.json")))
    row = {"scene": s, "variants": {}}
    try:
        e, u, sy = open(os.path.join(work, s + ".render-time")).read().split()
        row["render_wall_s"], row["render_cpu_s"] = float(e), float(u) + float(sy)
    except (OSError, ValueError):
        pass
    for v, _ in variants + [("exact", "--mode exact")]:
        m = json.load(open(os.path.join(d, f"report-{v}", "metrics.json")))
        c = json.load(open(os.path.join(d, f"table-{v}.json")))
        o = c["outcome"]
        row["width"], row["height"] = o["width"], o["height"]
        row["variants"][v] = {"compose_s": o["seconds_compose"], "read_s": o["seconds_read"],
                              "reflections": o["reflections"], "masks": m["masks"]}
    out["scenes"].append(row)
json.dump(out, open(os.path.join(os.path.dirname(os.path.dirname(work)),
                                 "benches/results/compose_table_latest.json"), "w"), indent=1)

def fmt(k, x):
    if x is None:
        return "∞" if k == "PSNR" else "–"
    if k == "relMSE":
        return f"{x:.2g}" if x < 0.01 else f"{x:.3f}"
    if k == "PSNR":
        return f"{x:.1f}"
    return f"{x:.3f}"

print(f"Screen-space composition against the traced beauty ({start}, {spp} spp at half the "
      f"scenes' resolution, {threads} threads, load average {lb} before, {la} after; "
      f"`benches/compose_table.sh`). Per mask: relMSE (HDR) / PSNR dB / SSIM / LDR-ꟻLIP; "
      f"reflections marched in the composed image, in the traced beauty, or the traced Lm "
      f"(oracle).\n")
hdr = "| scene | mask | pixels | " + " | ".join(
    f"{v}: {k}" for v, _ in variants for k in metrics) + " |"
print(hdr)
print("|" + "---|" * (3 + len(variants) * len(metrics)))
for row in out["scenes"]:
    first = row["variants"]["composed"]["masks"]
    for mk in masks:
        px = first[mk]["pixels"]
        if px == 0:
            continue
        cells = []
        for v, _ in variants:
            mm = row["variants"][v]["masks"][mk]
            cells += [fmt(k, mm.get(k)) for k in metrics]
        name = f"{row['scene']} {row['width']}×{row['height']}" if mk == "all" else ""
        print(f"| {name} | {mk} | {px} | " + " | ".join(cells) + " |")
print("\nComposition time (`epbr compose`'s own `seconds_compose`, ms; reading and writing "
      "not included), where the reflections came from (share of the pixels with a specular "
      "weight), and the error floor: `--mode exact` against the same beauty (whole image; "
      "its error is the average-of-products bias at silhouettes and in textures):\n")
print("| scene | pixels | composed [ms] | beauty [ms] | oracle [ms] | specular pixels: marched hit / sky / fallback / filled | exact: relMSE / PSNR |")
print("|---|---|---|---|---|---|---|")
for row in out["scenes"]:
    t = [row["variants"][v]["compose_s"] * 1e3 for v, _ in variants]
    r = row["variants"]["composed"]["reflections"]
    ex = row["variants"]["exact"]["masks"]["all"]
    n = max(r["pixels"], 1)
    pct = lambda k: f"{100 * r[k] / n:.0f} %"
    print(f"| {row['scene']} | {row['width'] * row['height']} | " +
          " | ".join(f"{x:.0f}" for x in t) +
          f" | {pct('hits')} / {pct('sky')} / {pct('fallback')} / {pct('filled')} | "
          f"{fmt('relMSE', ex['relMSE'])} / {fmt('PSNR', ex['PSNR'])} |")
EOF
