#!/usr/bin/env bash
# Creates the project's Python environment for the benchmark and the image tools:
#   .venv/ (gitignored) with mitsuba, numpy, openimageio (pip wheels; the openimageio wheel
#   also ships the `oiiotool` and `idiff` command-line tools in .venv/bin).
# Installs libllvm19 via apt-get when it is missing: Mitsuba's llvm_* variants need an LLVM
# shared library at run time and the preinstalled LLVM 15 crashes.
# Idempotent: a second run only checks and returns quickly.
#
# Usage: scripts/setup_python.sh            (from anywhere)
# Env:   PYTHON=python3.11 to choose the interpreter; SKIP_APT=1 to skip apt-get.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PYTHON="${PYTHON:-python3}"
PKGS=(mitsuba numpy openimageio)

log() { echo "[setup_python] $*" >&2; }

# --- libllvm19 (Mitsuba llvm variant) -------------------------------------------------
have_llvm19() {
    ldconfig -p 2>/dev/null | grep -q 'libLLVM.so.19' \
        || ls /usr/lib/llvm-19/lib/libLLVM*.so* >/dev/null 2>&1 \
        || ls /usr/lib/x86_64-linux-gnu/libLLVM*19*.so* >/dev/null 2>&1
}
if [[ "${SKIP_APT:-0}" != 1 ]] && ! have_llvm19; then
    if command -v apt-get >/dev/null 2>&1; then
        SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
        log "installing libllvm19 (apt-get)"
        if ! $SUDO apt-get install -y libllvm19 >/dev/null 2>&1; then
            $SUDO apt-get update >/dev/null
            $SUDO apt-get install -y libllvm19
        fi
    else
        log "warning: no apt-get; install LLVM >= 16 yourself and set DRJIT_LIBLLVM_PATH"
    fi
fi

# --- venv ------------------------------------------------------------------------------
if [[ ! -x "$VENV/bin/python" ]]; then
    log "creating $VENV with $($PYTHON --version 2>&1)"
    "$PYTHON" -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c 'import mitsuba, numpy, OpenImageIO' >/dev/null 2>&1; then
    log "pip install ${PKGS[*]}"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet "${PKGS[@]}"
fi

# --- check -----------------------------------------------------------------------------
"$VENV/bin/python" - <<'PY'
import mitsuba, numpy, OpenImageIO
print(f"[setup_python] ok: mitsuba {mitsuba.__version__}, numpy {numpy.__version__}, "
      f"OpenImageIO {OpenImageIO.VERSION_STRING}")
PY
