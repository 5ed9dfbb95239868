#!/usr/bin/python3
"""Loads an lcagent report page in headless Chromium and checks it: every image decoded, every video
able to play, no script or console error; takes a screenshot.

    usage: scripts/check_html.py PAGE.html [SCREENSHOT.png] [--json]

Exit 0 when the page passed, 1 when it did not (what failed is printed), 2 when no Chromium could be
run (install Debian's: apt-get install chromium; scripts/install-deps.sh has it). The page records
its own state in <body data-check> (scripts/report.py writes that script); this reads it from the DOM
Chromium dumps after the page's virtual time has run. As root Chromium needs --no-sandbox; background
networking is off, and a self-contained page needs no network at all.
"""
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile


def chromium():
    for name in (os.environ.get("CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def run(browser, args, page, timeout=120):
    with tempfile.TemporaryDirectory() as profile:
        cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-extensions", "--no-first-run", "--mute-audio", f"--user-data-dir={profile}",
               "--enable-logging=stderr", "--v=0", "--virtual-time-budget=8000"] + args + ["file://" + os.path.abspath(page)]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def check(page, screenshot=None):
    browser = chromium()
    if browser is None:
        return None, "no Chromium found (apt-get install chromium, or set CHROMIUM)"
    dom = run(browser, ["--dump-dom"], page)
    m = re.search(r'data-check="([^"]*)"', dom.stdout)
    problems = []
    if not m:
        return {"problems": [f"the page never reported its check (exit {dom.returncode}): "
                             f"{dom.stderr.strip()[-400:]}"]}, None
    result = json.loads(html.unescape(m.group(1)))
    # Console messages at error level that Chromium logged (the page's own capture has the rest).
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line and ("ERROR" in line or ":ERROR:" in line)]
    result["console_errors"] = console
    if result["images_loaded"] != result["images"]:
        problems.append(f"{result['images'] - result['images_loaded']} of {result['images']} images did not load")
    if result["videos_loaded"] != result["videos"]:
        problems.append(f"{result['videos'] - result['videos_loaded']} of {result['videos']} videos cannot play")
    if result["errors"]:
        problems.append("script errors: " + "; ".join(result["errors"]))
    if console:
        problems.append("console errors: " + "; ".join(console))
    if screenshot:
        shot = run(browser, [f"--screenshot={os.path.abspath(screenshot)}", "--window-size=1200,2400"], page)
        if not os.path.isfile(screenshot) or os.path.getsize(screenshot) == 0:
            problems.append(f"no screenshot written (exit {shot.returncode})")
        result["screenshot"] = screenshot
    result["problems"] = problems
    return result, None


def main(argv):
    args = [a for a in argv[1:] if a != "--json"]
    if len(args) not in (1, 2) or not args[0].endswith(".html"):
        sys.exit(__doc__.strip())
    if not os.path.isfile(args[0]):
        print(f"check_html: {args[0]}: no such page", file=sys.stderr)
        return 1
    result, missing = check(args[0], args[1] if len(args) == 2 else None)
    if missing:
        print(f"check_html: {missing}", file=sys.stderr)
        return 2
    if "--json" in argv:
        print(json.dumps(result, indent=2))
    if result["problems"]:
        print(f"check_html: {args[0]}: " + "; ".join(result["problems"]), file=sys.stderr)
        return 1
    print(f"check_html: {args[0]}: {result['images']} images and {result['videos']} videos loaded, no errors"
          + (f"; screenshot {result['screenshot']}" if result.get("screenshot") else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
