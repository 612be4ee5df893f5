#!/usr/bin/env bash
# Benchmark epbr against Mitsuba 3 (llvm_ad_rgb) on the Cornell box, in one run.
# Sets up .venv (scripts/setup_python.sh), builds epbr in release mode, then runs
# benches/bench_vs_mitsuba.py with the given arguments (defaults: 64 spp, 3 repetitions,
# 2 threads, max depth 8, 512x512). See benches/README.md.
#   benches/bench_vs_mitsuba.sh [--spp 64] [--reps 3] [--wait-quiet 300] ...
# Env: NO_BUILD=1 skips cargo build; NO_SETUP=1 skips the venv check.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
[[ "${NO_SETUP:-0}" == 1 ]] || scripts/setup_python.sh
build=1
for arg in "$@"; do [[ "$arg" == --no-epbr ]] && build=0; done
if [[ "${NO_BUILD:-0}" != 1 && $build == 1 ]]; then
    cargo build --release --quiet
fi
exec "$ROOT/.venv/bin/python" "$ROOT/benches/bench_vs_mitsuba.py" "$@"
