"""A real headless browser for the tests of the HTML pages: Debian's Chromium.

``load(page)`` opens a copy of the page with a recorder of every error (uncaught
exceptions, rejected promises, ``console.error``), lets the page's plot render, hovers
the cells asked for through plotly's own hover (the code a mouse drives), and returns
what the page reported: its errors, its plot's traces and the hover labels' text.
``screenshot(page, png)`` renders it to a PNG. Without Chromium the tests skip, except
under CI (``CI`` set), where ``.ci/run`` installs it and its absence is a failure.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--virtual-time-budget=60000"]

RECORDER = """<script>window.__errors = [];
window.addEventListener("error", e => window.__errors.push(String(e.message)));
window.addEventListener("unhandledrejection", e => window.__errors.push("unhandled rejection: " + String(e.reason)));
const __consoleError = console.error; console.error = function () { window.__errors.push(Array.from(arguments).join(" ")); };
</script>"""

PROBE = """<script>
function __report(extra) {
  const gd = document.getElementById("pardesign-map");
  const report = Object.assign({errors: window.__errors, traces: gd && gd.data ? gd.data.map(t => t.type) : null,
                                heatmap_images: document.querySelectorAll(".hm image").length,
                                sliders: gd && gd.layout && gd.layout.sliders ? gd.layout.sliders.map(s => s.steps.length) : []}, extra);
  document.body.setAttribute("data-report", JSON.stringify(report));
}
window.addEventListener("load", function () {
  const gd = document.getElementById("pardesign-map");
  const asked = %s, hovers = [];
  // plotly throttles hover events (one per 50 ms): one cell at a time, its label read once drawn
  function next(k) {
    if (k === asked.length) {
      // then: the page's own commands, as its controls run them (a slider step is a Plotly.update)
      Promise.resolve().then(() => (%s)(gd)).then(then => __report({hovers: hovers, then: then}),
                                                 e => { window.__errors.push("then: " + e); __report({hovers: hovers}); });
      return;
    }
    const [curve, point] = asked[k];
    try {
      // a mouse over the cell's centre: its x and y values on the trace's axes
      const trace = gd._fullData[curve];
      Plotly.Fx.hover(gd, {xval: trace.x[point[1]], yval: trace.y[point[0]]}, (trace.xaxis || "x") + (trace.yaxis || "y"));
    } catch (e) { window.__errors.push("hover: " + e); }
    setTimeout(function () {
      const layer = document.querySelector(".hoverlayer");
      // a label's lines are its tspans of class "line"
      const lines = layer ? Array.from(layer.querySelectorAll("text")).map(t => {
        const parts = t.querySelectorAll("tspan.line");
        return parts.length ? Array.from(parts).map(p => p.textContent).join("\\n") : t.textContent; }) : [];
      hovers.push(lines.join("\\n"));
      Plotly.Fx.unhover(gd);
      setTimeout(function () { next(k + 1); }, 60);
    }, 60);
  }
  setTimeout(function () { next(0); }, 300);
});
</script>"""


def chromium() -> str:
    """The browser's path; skips the test (fails it under CI) when there is none."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI"):
            pytest.fail("Chromium is not installed: .ci/run installs Debian's chromium for the HTML tests")
        pytest.skip("no Chromium on this machine (apt-get install chromium)")
    return found


def _run(args: list[str]) -> str:
    with tempfile.TemporaryDirectory() as profile:
        res = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr[-2000:]
    return res.stdout


def load(page: Path, hovers: list[tuple[int, list[int]]] = (), then: str = "gd => null") -> dict:
    """What ``page`` reports after loading in Chromium, hovering each ``(trace, point)`` and
    running ``then`` (a JavaScript function of the plot's div; its result, awaited, is the
    report's ``then``)."""
    text = page.read_text()
    probed = page.with_name(f".probe-{page.name}")
    probed.write_text(text.replace("<head>", "<head>" + RECORDER, 1).replace("</body>", PROBE % (json.dumps([list(h) for h in hovers]), then) + "</body>", 1))
    try:
        dom = _run(["--dump-dom", probed.resolve().as_uri()])
    finally:
        probed.unlink(missing_ok=True)
    m = re.search(r'data-report="([^"]*)"', dom)
    assert m, "the page never reported: its scripts did not run to the end"
    return json.loads(html.unescape(m.group(1)))


def screenshot(page: Path, png: Path, size: tuple[int, int] = (1100, 700)) -> Path:
    _run([f"--screenshot={png}", f"--window-size={size[0]},{size[1]}", page.resolve().as_uri()])
    return png
