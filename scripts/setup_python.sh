#!/usr/bin/env bash
# Creates or updates the project's Python environment .venv/ (gitignored; it may be a symlink
# to a venv shared by several checkouts) from a committed requirements file:
#   scripts/setup_python.sh test    scripts/requirements-test.txt: numpy, openimageio (its wheel
#                                   also ships `oiiotool` and `idiff` in .venv/bin), scikit-image,
#                                   flip-evaluator, playwright (what the test suite uses;
#                                   scripts/test.sh runs this)
#   scripts/setup_python.sh [bench] scripts/requirements-bench.txt: the above plus mitsuba (the
#                                   benchmarks, benches/bench_vs_mitsuba.sh), and libllvm19 via
#                                   apt-get when missing: Mitsuba's llvm_* variants need an LLVM
#                                   shared library at run time and the preinstalled LLVM 15 crashes.
# Idempotent: pip runs only when the requirements file changed since the last successful
# install into this venv (a stamp in the venv) or an import fails; otherwise it returns at once.
# Packages are only added, never removed (other checkouts may share the venv).
#
# Env: PYTHON=python3.11 to choose the interpreter; SKIP_APT=1 to skip apt-get.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/lib.sh
source "$ROOT/scripts/lib.sh"
PYTHON="${PYTHON:-python3}"
SET="${1:-bench}"
case "$SET" in
    test)  IMPORTS="numpy, OpenImageIO, skimage, flip_evaluator, playwright" ;;
    bench) IMPORTS="numpy, OpenImageIO, skimage, flip_evaluator, playwright, mitsuba" ;;
    *) echo "usage: scripts/setup_python.sh [test|bench]" >&2; exit 2 ;;
esac
REQ="$ROOT/scripts/requirements-$SET.txt"
# A dangling .venv symlink (a shared venv not created yet) points at where the venv goes.
VENV="$ROOT/.venv"
[[ -L "$VENV" ]] && VENV="$(readlink -f "$VENV")"

# --- libllvm19 (Mitsuba llvm variant) -------------------------------------------------
have_llvm19() {
    ldconfig -p 2>/dev/null | grep -q 'libLLVM.so.19' \
        || ls /usr/lib/llvm-19/lib/libLLVM*.so* >/dev/null 2>&1 \
        || ls /usr/lib/x86_64-linux-gnu/libLLVM*19*.so* >/dev/null 2>&1
}
if [[ "$SET" == bench && "${SKIP_APT:-0}" != 1 ]] && ! have_llvm19; then
    with_lock apt apt_install libllvm19 \
        || log "warning: could not install libllvm19; install LLVM >= 16 yourself and set DRJIT_LIBLLVM_PATH"
fi

# --- venv ------------------------------------------------------------------------------
stamp_of() { cat "$ROOT"/scripts/requirements-*.txt "$REQ" | sha256sum | cut -c1-16; }
STAMP="$VENV/.epbr-requirements-$SET"

setup_venv() {
    if [[ ! -x "$VENV/bin/python" ]]; then
        log "creating $VENV with $($PYTHON --version 2>&1)"
        mkdir -p "$VENV"
        "$PYTHON" -m venv "$VENV"
    fi
    if [[ "$(cat "$STAMP" 2>/dev/null)" != "$(stamp_of)" ]] \
        || ! "$VENV/bin/python" -c "import $IMPORTS" >/dev/null 2>&1; then
        log "pip install -r ${REQ#"$ROOT"/} into $VENV"
        "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
        "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQ"
        stamp_of > "$STAMP"
    fi
}
with_lock venv setup_venv

# --- check -----------------------------------------------------------------------------
"$VENV/bin/python" - "$SET" <<'PY'
import sys
from importlib.metadata import version
names = ["numpy", "openimageio", "scikit-image", "flip-evaluator", "playwright"]
if sys.argv[1] == "bench":
    import mitsuba  # noqa: F401  (fails here if the wheel does not load)
    names.append("mitsuba")
print("[setup_python] ok: " + ", ".join(f"{n} {version(n)}" for n in names), file=sys.stderr)
PY
for tool in oiiotool idiff; do
    [[ -x "$VENV/bin/$tool" ]] || { log "error: $VENV/bin/$tool missing (openimageio wheel)"; exit 1; }
done
