"""Headless Chromium (Debian's `chromium`, installed by scripts/setup) for the tests of the HTML
pages: render a page, let a check script inspect it after the load event, read the check's
JSON back from the dumped DOM; take a screenshot. No Python package beyond the standard
library: only the browser's --dump-dom and --screenshot."""

import json
import os
import re
import subprocess
import tempfile

import pytest

CHROMIUM = os.environ.get("MARTHS_CHROMIUM", "/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]


def require():
    """The browser's path; a missing browser fails under CI (CI set) and skips elsewhere."""
    if os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    why = f"{CHROMIUM} not found: run scripts/setup (apt-get install chromium) or set MARTHS_CHROMIUM"
    if os.environ.get("CI"):
        pytest.fail(why)
    pytest.skip(why)


def _run(args, work):
    cmd = [require(), *FLAGS, f"--user-data-dir={os.path.join(work, 'profile')}", *args]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def inspect(page, check_js, tmp_path):
    """Open a copy of `page` with `check_js` (a JS expression giving a JSON-serialisable value,
    evaluated after the load event) appended; returns that value."""
    work = tempfile.mkdtemp(dir=tmp_path)
    copy = os.path.join(work, "page.html")
    html = open(page, encoding="utf-8").read()
    probe = ("<script>window.addEventListener('load', function () { var pre = document.createElement('pre');"
             " pre.id = 'render-check'; pre.textContent = JSON.stringify((function () { return " + check_js +
             "; })()); document.body.appendChild(pre); });</script>")
    assert "</body>" in html, "the page has no </body>"
    with open(copy, "w", encoding="utf-8") as f:
        f.write(html.replace("</body>", probe + "</body>"))
    dom = _run(["--virtual-time-budget=5000", "--dump-dom", "file://" + copy], work)
    m = re.search(r'<pre id="render-check">(.*?)</pre>', dom, re.S)
    assert m, "the check script did not run: " + dom[-2000:]
    text = m.group(1).replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", '"').replace("&amp;", "&")
    return json.loads(text)


def screenshot(page, out_png, tmp_path, size=(1280, 2200)):
    """Screenshot of `page` at `size` (width, height) into `out_png`."""
    work = tempfile.mkdtemp(dir=tmp_path)
    _run([f"--screenshot={out_png}", f"--window-size={size[0]},{size[1]}", "file://" + os.path.abspath(page)], work)
    assert os.path.getsize(out_png) > 0
    return out_png


IMAGES = ("Array.prototype.map.call(document.images, function (i) {"
          " return [i.complete, i.naturalWidth, i.naturalHeight, i.src.slice(0, 22)]; })")
