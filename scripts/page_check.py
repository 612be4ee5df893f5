#!/usr/bin/env python3
"""Page test: load an HTML file in headless Chromium, check it, and keep a screenshot.

Usage (from anywhere, after scripts/setup_python.sh test and scripts/setup_chromium.sh, which
scripts/test.sh runs):
  .venv/bin/python scripts/page_check.py PAGE.html [--screenshot OUT.png] [--width 1400]
        [--height 900] [--viewport-only] [--min-images N] [--timeout 30] [--json]

Checks, each a failure with its reason when violated:
  * the page loads (file:// URL) within --timeout seconds;
  * no console message of type "error" and no uncaught exception;
  * no request fails (a missing image, script or style);
  * the page fetches nothing from the network: every http(s) request is blocked and reported,
    so a "self-contained" page is one that passes;
  * every <img> has decoded (complete, naturalWidth > 0, img.decode() resolves);
  * at least --min-images <img> elements (default 0).
A screenshot of the whole page (--viewport-only: the window) is written to --screenshot
(default: target/test-artifacts/page_check/<page file stem>.png under the repository root)
whether the checks pass or not, so a failure can be looked at.

Output: one line per failure on stderr, then "page_check: ok|FAIL <page> (<n> images, ...)"; with
--json, a JSON object {"page", "ok", "failures", "images", "screenshot", "console"} on stdout.
Exit status: 0 all checks passed, 1 a check failed, 2 bad usage or the browser did not start.

Browser: Debian's Chromium (/usr/bin/chromium, or $CHROMIUM), driven by Python playwright through
executable_path (playwright's own browser downloads cannot work on the project's machines), with
the flags it needs as root in a container: headless, no sandbox, no GPU, no background network
and a fresh profile. Used by the tests of `epbr compare`'s report (tests/support: page_check),
of `epbr compose`'s report and of the dataset contact sheets.
"""
import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
]

# Waits for every <img> to decode; returns one record per image.
IMAGES_JS = """
async () => {
  const out = [];
  for (const img of Array.from(document.images)) {
    let err = null;
    try { await img.decode(); } catch (e) { err = String(e); }
    out.push({src: img.currentSrc ? img.currentSrc.slice(0, 120) : '(no src)',
              alt: img.alt || '', complete: img.complete,
              w: img.naturalWidth, h: img.naturalHeight, err});
  }
  return out;
}
"""


def chromium_path():
    exe = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        return None, f"Chromium not found at {exe}: run scripts/test.sh (or scripts/setup_chromium.sh)"
    return exe, None


def check(page_path, screenshot, width, height, full_page, min_images, timeout):
    """Load the page and run the checks. Returns a result dict (see the module docstring)."""
    from playwright.sync_api import sync_playwright

    failures, console = [], []
    exe, err = chromium_path()
    if err:
        raise RuntimeError(err)
    url = page_path.resolve().as_uri()
    with sync_playwright() as pw, tempfile.TemporaryDirectory(prefix="page_check-") as profile:
        ctx = pw.chromium.launch_persistent_context(
            profile, executable_path=exe, headless=True, args=CHROMIUM_FLAGS,
            viewport={"width": width, "height": height}, timeout=timeout * 1000)
        try:
            page = ctx.pages[0] if ctx.pages else ctx.new_page()

            def on_console(msg):
                console.append({"type": msg.type, "text": msg.text})
                if msg.type == "error":
                    failures.append(f"console error: {msg.text}")

            page.on("console", on_console)
            page.on("pageerror", lambda e: failures.append(f"uncaught exception: {e}"))
            page.on("requestfailed", lambda r: failures.append(
                f"request failed: {r.url[:160]} ({r.failure})"))

            def block_network(route):
                failures.append(f"network request blocked (page is not self-contained): "
                                f"{route.request.url[:160]}")
                route.abort()

            page.route("http://**/*", block_network)
            page.route("https://**/*", block_network)
            try:
                page.goto(url, wait_until="load", timeout=timeout * 1000)
            except Exception as e:  # a timeout or a navigation error
                failures.append(f"page did not load: {e}")
            images = []
            try:
                images = page.evaluate(IMAGES_JS)
            except Exception as e:
                failures.append(f"cannot inspect images: {e}")
            for im in images:
                if not im["complete"] or im["w"] <= 0 or im["err"]:
                    failures.append(f"image not decoded: {im['alt'] or im['src']} "
                                    f"(naturalWidth {im['w']}{', ' + im['err'] if im['err'] else ''})")
            if len(images) < min_images:
                failures.append(f"{len(images)} images, expected at least {min_images}")
            screenshot.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(screenshot), full_page=full_page, timeout=timeout * 1000)
        finally:
            ctx.close()
    return {"page": str(page_path), "ok": not failures, "failures": failures,
            "images": images, "screenshot": str(screenshot), "console": console}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("page", type=Path, help="the HTML file to load")
    ap.add_argument("--screenshot", type=Path, help="PNG to write (default: "
                    "target/test-artifacts/page_check/<stem>.png)")
    ap.add_argument("--width", type=int, default=1400, help="window width in CSS pixels")
    ap.add_argument("--height", type=int, default=900, help="window height in CSS pixels")
    ap.add_argument("--viewport-only", action="store_true", help="screenshot the window only")
    ap.add_argument("--min-images", type=int, default=0, help="fail with fewer <img> elements")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds for launch, load, shot")
    ap.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    a = ap.parse_args(argv)

    if not a.page.is_file():
        print(f"page_check: {a.page}: no such file", file=sys.stderr)
        return 2
    shot = a.screenshot or ROOT / "target/test-artifacts/page_check" / (a.page.stem + ".png")
    try:
        r = check(a.page, shot, a.width, a.height, not a.viewport_only, a.min_images, a.timeout)
    except Exception as e:  # the browser did not start, playwright missing, ...
        print(f"page_check: cannot run Chromium: {e}", file=sys.stderr)
        return 2
    for f in r["failures"]:
        print(f"page_check: {f}", file=sys.stderr)
    print(f"page_check: {'ok' if r['ok'] else 'FAIL'} {a.page} ({len(r['images'])} images, "
          f"{len(r['failures'])} failures; screenshot {shot})", file=sys.stderr)
    if a.json:
        print(json.dumps(r, indent=1))
    return 0 if r["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
