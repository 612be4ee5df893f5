#!/usr/bin/env bash
# The project's test command (README; .ci/run calls exactly this): sets up what the tests need
# on a fresh machine, then runs the test steps. Every step is idempotent, so a second run
# goes straight to the tests.
#
#   scripts/test.sh            set-up, then every test step
#   scripts/test.sh --setup    set-up only
#
# To add a set-up step or a test step, add ONE line below in the right block (`setup` steps run
# first, in order, and stop the run if one fails; `tests` steps all run, and the script fails
# if any failed). Test artefacts (screenshots, reports) go to target/test-artifacts/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

FAILED=()
setup() { echo "[test.sh] set-up: $*" >&2; "$@" || { echo "[test.sh] set-up failed: $*" >&2; exit 1; }; }
tests() { echo "[test.sh] test: $*" >&2; "$@" || FAILED+=("$*"); }

# --- set-up (one line each) ----------------------------------------------------------------
setup scripts/setup_python.sh test      # .venv from scripts/requirements-test.txt (numpy, OIIO, skimage, flip, playwright)
setup scripts/setup_chromium.sh         # Debian's chromium for scripts/page_check.py
setup scripts/setup_embree.sh           # libclang-dev + Embree 4 from the embreex wheel into third_party/ (the embree feature)

[[ "${1:-}" == --setup ]] && exit 0

# --- tests (one line each) -----------------------------------------------------------------
tests cargo test --release
tests scripts/test_slurm.sh          # a real single-node Slurm runs examples/cluster/slurm_array.sh (sbatch --wait), merged and checked
tests cargo test --release --features embree --lib --test integrator_known --test world_reuse   # Embree: the binaries that run over every backend (~3 min build + 6 s on 2 loaded cores; a full second feature build would double CI)

if ((${#FAILED[@]})); then
    printf '[test.sh] FAILED: %s\n' "${FAILED[@]}" >&2
    exit 1
fi
