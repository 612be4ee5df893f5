#!/usr/bin/env bash
# The speed table (epbr vs Mitsuba 3 on the Cornell box, the glass box and a large interior):
# sets up .venv (scripts/setup_python.sh), builds epbr and the scene generator, generates the
# large interior into out/speed_table/scenes/ (deterministic, about 16 MB), then runs
# benches/speed_table.py with the given arguments. See benches/README.md.
#   benches/speed_table.sh [--reps 3] [--ref-spp 1024] [--scenes cornell-box,large-interior]
# Env: NO_BUILD=1 skips cargo build; NO_SETUP=1 skips the venv check.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
[[ "${NO_SETUP:-0}" == 1 ]] || scripts/setup_python.sh bench
if [[ "${NO_BUILD:-0}" != 1 ]]; then
    cargo build --release --quiet
    cargo build --release --quiet --example make_scenes
fi
target/release/examples/make_scenes large-interior --out out/speed_table/scenes >/dev/null
exec "$ROOT/.venv/bin/python" "$ROOT/benches/speed_table.py" "$@"
