#!/usr/bin/env bash
# Installs Blender as a Python module (PyPI `bpy` 5.2, which needs CPython 3.13) into its own
# venv, .venv-blender beside this repository's root, for benches/bench_vs_cycles.sh.
# Idempotent: does nothing when the venv already imports bpy.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv-blender"
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import bpy" 2>/dev/null; then
  exit 0
fi
py=""
# A pyenv shim may exist without the version behind it: try each candidate for real.
cands=(python3.13)
if command -v pyenv >/dev/null 2>&1; then
  for v in $(pyenv versions --bare | grep -E '^3\.13' || true); do
    cands=("$(pyenv root)/versions/$v/bin/python3.13" "${cands[@]}")
  done
fi
for c in "${cands[@]}"; do
  if "$c" -c 'import sys; assert sys.version_info[:2] == (3, 13)' >/dev/null 2>&1; then
    py=$c; break
  fi
done
if [ -z "$py" ]; then
  echo "setup_blender.sh: bpy 5.2 needs CPython 3.13; install it (e.g. 'pyenv install 3.13') and run again" >&2
  exit 1
fi
"$py" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "bpy==5.2.*" numpy OpenEXR
"$venv/bin/python" -c "import bpy; print('bpy', bpy.app.version_string)"
