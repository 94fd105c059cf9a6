"""Widget responsiveness: median input-to-redraw time per widget on the static page, against 16 ms.

For each widget the heaviest control is moved 50 times in headless chromium (Debian ``chromium``,
page served on 127.0.0.1). One sample = ``performance.now()`` before setting the input's value and
dispatching its ``input`` event, to after the synchronous redraw and a forced layout
(``getBoundingClientRect``); for the lab also its own compute / draw split (``data-compute-ms``,
``data-draw-ms`` on the root). Also, in Node, the lab's flat Kalman loop against the generic
``kfPredict``/``kfUpdate`` loop on the same 400-step track (side-by-side ratio).

Run: ``.venv/bin/python benchmarks/widgets.py`` (or ``make bench``).
"""
from __future__ import annotations

import functools
import http.server
import importlib.util
import json
import shutil
import socketserver
import statistics
import subprocess
import tempfile
import threading
from pathlib import Path

from lessonkit.widgets import WIDGET_NAMES, registry, static_page

ROOT = Path(__file__).resolve().parents[1]

BUDGET_MS = 16.0      # median input-to-redraw
P90_BUDGET_MS = 33.0  # 90th percentile
MOVES = 50
# the Chromium path and flags are the test suite's (tests/browser.py), loaded by file path
_spec = importlib.util.spec_from_file_location("lessonkit_test_browser", ROOT / "tests" / "browser.py")
_browser = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_browser)
# widget -> (label of its heaviest control, slider values in the slider's own units): each widget's probe
CASES = {name: (registry()[name].probe[0], list(registry()[name].probe[1])[:MOVES]) for name in WIDGET_NAMES}
# the state each widget is benchmarked in (its heaviest drawing), where it differs from the defaults
STATE = {"the_lie": {"show_ellipses": True}}
MEASURE = """([name, label, values]) => {
  const root = document.querySelector(`.lessonkit-widget[data-widget=${name}]`);
  const lab = [...root.querySelectorAll('label')].find((l) => l.textContent === label);
  const input = document.getElementById(lab.htmlFor);
  const times = [];
  for (const v of values) {
    const t0 = performance.now();
    input.value = v;
    input.dispatchEvent(new Event('input', { bubbles: true }));
    root.getBoundingClientRect();
    times.push([performance.now() - t0, +(root.dataset.computeMs ?? NaN), +(root.dataset.drawMs ?? NaN)]);
  }
  return times;
}"""
NODE_FILTER = """
import * as lab from %s;
const noise = lab.labNoise(11, 400);
const p = { steps: 400, dt: 0.1, window: 20, hide_truth: false, r_true: 1, q_true: 1, r_f: 0.4, q_f: 1 };
const { truth, meas } = lab.labTruth(noise, p);
const time = (f) => {
  for (let i = 0; i < 20; i++) f();
  const t = [];
  for (let i = 0; i < 50; i++) { const t0 = performance.now(); f(); t.push(performance.now() - t0); }
  t.sort((a, b) => a - b);
  return t[25];
};
console.log(JSON.stringify({ fast: time(() => lab.labFilter(noise, truth, meas, p)),
                             generic: time(() => lab.labFilterReference(noise, truth, meas, p)) }));
"""


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def browser_times():
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as site:
        Path(site, "index.html").write_text(static_page([registry()[n](**STATE.get(n, {})) for n in WIDGET_NAMES]))
        srv = socketserver.TCPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=site))
        threading.Thread(target=srv.serve_forever, daemon=True).start()
        try:
            with sync_playwright() as p:
                browser = _browser.launch(p)
                page = browser.new_page(viewport={"width": 1000, "height": 900})
                page.goto(f"http://127.0.0.1:{srv.server_address[1]}/index.html")
                for name in WIDGET_NAMES:
                    page.wait_for_selector(f".lessonkit-widget[data-widget={name}] svg")
                out = {name: page.evaluate(MEASURE, [name, label, values]) for name, (label, values) in CASES.items()}
                browser.close()
        finally:
            srv.shutdown()
            srv.server_close()
    return out


def node_filter_times():
    if not shutil.which("node"):
        return None
    url = json.dumps((ROOT / "lessonkit/widgets/static/lab.js").as_uri())
    res = subprocess.run(["node", "--input-type=module", "-e", NODE_FILTER % url], capture_output=True, text=True, check=True)
    return json.loads(res.stdout)


def main():
    times = browser_times()
    print(f"input-to-redraw on the static page, {MOVES} moves of the heaviest control (chromium, headless)")
    print(f"budgets: median < {BUDGET_MS:g} ms, p90 < {P90_BUDGET_MS:g} ms")
    print(f"{'widget':<16} {'control':<28} {'median ms':>9} {'p90 ms':>8} {'median/16':>9} {'p90/33':>7} {'within':>6}")
    for name, (label, _) in CASES.items():
        t = sorted(x[0] for x in times[name])
        med, p90 = statistics.median(t), t[int(0.9 * (len(t) - 1))]
        ok = "yes" if med < BUDGET_MS and p90 < P90_BUDGET_MS else "NO"
        print(f"{name:<16} {label:<28} {med:9.2f} {p90:8.2f} {med / BUDGET_MS:9.2f} {p90 / P90_BUDGET_MS:7.2f} {ok:>6}")
    lab = times["lab"]
    comp, draw = statistics.median(x[1] for x in lab), statistics.median(x[2] for x in lab)
    total = statistics.median(x[0] for x in lab)
    print(f"\nlab breakdown (median ms): compute {comp:.2f} | build SVG + innerHTML {draw:.2f} | "
          f"rest (write-back, layout) {max(total - comp - draw, 0):.2f} | compute/total {comp / total:.2f}")
    nf = node_filter_times()
    if nf:
        print("\nlab filter, 400 steps (node, median of 50)")
        print(f"{'flat loop ms':>12} {'generic kfPredict/kfUpdate ms':>30} {'generic/flat':>12}")
        print(f"{nf['fast']:12.3f} {nf['generic']:30.3f} {nf['generic'] / nf['fast']:12.1f}")


if __name__ == "__main__":
    main()
