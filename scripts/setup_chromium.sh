#!/usr/bin/env bash
# Installs Debian's `chromium` (and a font) with apt-get when /usr/bin/chromium is missing: the
# page tests (scripts/page_check.py) drive it headless. Browser downloads of their own (e.g.
# `playwright install`) cannot work on the project's machines, so the page tool uses this one.
# Idempotent. Env: SKIP_APT=1 to only check.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/lib.sh
source "$ROOT/scripts/lib.sh"
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
if [[ ! -x "$CHROMIUM" ]]; then
    if [[ "${SKIP_APT:-0}" == 1 ]]; then
        log "error: $CHROMIUM missing (SKIP_APT=1); apt-get install chromium"; exit 1
    fi
    with_lock apt apt_install chromium fonts-liberation
fi
log "ok: $("$CHROMIUM" --version 2>/dev/null | head -1)"
