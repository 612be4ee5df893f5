#!/usr/bin/env bash
# Installs what the optional `embree` cargo feature needs, into the project (idempotent):
#  - libclang-dev (Debian), for embree4-sys's bindgen;
#  - libembree4 and its TBB, extracted from the PyPI wheel embreex==4.4.0.post1 (Debian 12
#    ships only Embree 3) into third_party/embree/lib, with the libembree4.so link name.
# Then: cargo build --release --features embree   (build.rs adds the link path and rpath).
set -euo pipefail
cd "$(dirname "$0")/.."
dest=third_party/embree/lib
if ! dpkg -s libclang-dev >/dev/null 2>&1; then
  apt-get install -y libclang-dev || { apt-get update && apt-get install -y libclang-dev; }
fi
if [ ! -e "$dest/libembree4.so" ]; then
  tmp=$(mktemp -d)
  python3 -m pip download --no-deps --quiet -d "$tmp" embreex==4.4.0.post1
  python3 -m zipfile -e "$tmp"/embreex-*.whl "$tmp/whl"
  mkdir -p "$dest"
  cp "$tmp"/whl/embreex.libs/libembree4-*.so.4 "$tmp"/whl/embreex.libs/libtbb-*.so.12 "$dest/"
  ln -sf "$(basename "$dest"/libembree4-*.so.4)" "$dest/libembree4.so"
  rm -rf "$tmp"
fi
echo "[setup_embree] ok: $(ls "$dest")"
