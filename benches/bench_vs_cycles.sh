#!/usr/bin/env bash
# Benchmark epbr's light sampling against Blender Cycles on scenes/daylit-room, and the light
# hierarchy against the former power-based selection on every bundled scene, in one run.
# Sets up .venv-blender (benches/setup_blender.sh: PyPI bpy 5.2 on CPython 3.13), builds epbr
# in release mode, then runs benches/bench_vs_cycles.py with the given arguments (defaults:
# 256x144, 256 spp, references of 4096 spp, max depth 8, 2 threads). See benches/README.md.
#   benches/bench_vs_cycles.sh [--spp 256] [--ref-spp 4096] [--no-scenes] ...
# Env: NO_BUILD=1 skips cargo build; NO_SETUP=1 skips the venv check.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
[[ "${NO_SETUP:-0}" == 1 ]] || benches/setup_blender.sh
[[ "${NO_BUILD:-0}" == 1 ]] || cargo build --release --quiet
exec "$ROOT/.venv-blender/bin/python" "$ROOT/benches/bench_vs_cycles.py" "$@"
