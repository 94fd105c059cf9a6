"""The report's figures are plain SVG drawn without matplotlib (the engineer's ``[check]`` install lacks it)."""
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lessonkit import palette
from lessonkit.check import svg as S

# the -c prelude: any import of matplotlib fails, as in an install without it
BLOCK = """import sys
class _NoMatplotlib:
    def find_spec(self, name, path=None, target=None):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError("matplotlib is blocked in this test")
sys.meta_path.insert(0, _NoMatplotlib())
for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
    del sys.modules[name]
"""


def _check_without_matplotlib(argv, cwd):
    code = BLOCK + (f"from lessonkit.check.cli import main\nrc = main({argv!r})\n"
                    "assert not any(m.startswith('matplotlib') for m in sys.modules), 'matplotlib was imported'\n"
                    "sys.exit(rc)\n")
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=600)


def _svgs(page):
    """``{h2 heading: [parsed svg, ...]}`` of the report."""
    out = {}
    for heading, body in re.findall(r"<h2>(.*?)</h2>(.*?)(?=<h2>|</body>)", page, flags=re.S):
        out[heading] = [ET.fromstring(s) for s in re.findall(r"<svg\b.*?</svg>", body, flags=re.S)]
    return out


NS = "{http://www.w3.org/2000/svg}"


def _series(svg):
    return [e.get("data-series") for e in svg.iter() if e.get("class", "").startswith("series")]


def _texts(svg):
    return [t.text for t in svg.iter(NS + "text")]


def test_bag_report_draws_every_figure_as_svg_without_matplotlib(logdir, tmp_path):
    out = tmp_path / "report.html"
    r = _check_without_matplotlib(["check", str(logdir / "r_small.bag"), "--est", "/odometry/filtered",
                                   "--truth", "/vicon/pose", "--out", str(out)], tmp_path)
    assert r.returncode == 0, r.stderr
    page = out.read_text()
    assert "matplotlib" not in page and "<script" not in page
    assert not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', page)
    figs = _svgs(page)
    for svg in (s for v in figs.values() for s in v):
        assert svg.get("viewBox", "").startswith("0 0 ") and svg.get("width") == "100%"
        assert float(svg.get("font-size")) >= 10 * S.WIDTH / 350   # >= 10 px when the figure is 350 px wide
    (traj,) = figs["Trajectory"]
    assert _series(traj) == ["truth", "estimate (aligned)"]
    assert "x (m)" in _texts(traj) and "y (m)" in _texts(traj)
    colours = [e.get("stroke") for e in traj.iter() if e.get("class") == "series"]
    assert colours == [palette.TRUTH, palette.OVERCONFIDENT]
    (err,) = figs["Error per axis with the claimed ±3σ envelope"]
    # planar data: x, y and yaw, each with its error curve and its claimed band
    assert [s for s in _series(err)] == ["error x", "error y", "error yaw"]
    bands = {e.get("data-series") for e in err.iter(NS + "polygon") if e.get("class") == "band"}
    assert bands == {"±3σ x", "±3σ y", "±3σ yaw"}
    assert {"x (m)", "y (m)", "yaw (deg)", "time since start (s)", "claimed ±3σ"} <= set(_texts(err))
    (lanes,) = figs["NEES lanes with their bands"]
    blocks = ["position", "orientation", "pose"]
    assert _series(lanes) == [f"{b} {k}" for b in blocks for k in ("per sample", "15-sample mean")]
    assert len([e for e in lanes.iter(NS + "rect") if e.get("class") == "band"]) == 3
    assert {"position", "NEES (2 DoF)", "NEES (1 DoF)", "NEES (3 DoF)", "expected mean = DoF"} <= set(_texts(lanes))
    # the per-sample dots: one mark per NEES sample (600 poses)
    dots = [e for e in lanes.iter(NS + "path") if "dots" in e.get("class", "")]
    assert [e.get("d").count("h0") for e in dots] == [600, 600, 600]
    (cov,) = figs["95 % ellipsoid coverage"]
    bars = [e for e in cov.iter(NS + "rect") if e.get("class") == "series bar"]
    assert [b.get("data-series") for b in bars] == [f"coverage {b}" for b in blocks]
    # bar colours follow the verdicts: position and pose overconfident, the heading consistent
    assert [b.get("fill") for b in bars] == [palette.OVERCONFIDENT, palette.HONEST, palette.OVERCONFIDENT]
    # clip paths are unique in the page (several figures share one document)
    ids = re.findall(r'<clipPath id="([^"]+)"', page)
    assert len(ids) == len(set(ids)) >= 8


def test_csv_report_draws_the_nis_lane_without_matplotlib(logdir, tmp_path):
    out = tmp_path / "nis.html"
    r = _check_without_matplotlib(["check", str(logdir / "r_small.csv"), "--truth", str(logdir / "r_small-gt.tum"),
                                   "--align", "se", "--out", str(out)], tmp_path)
    assert r.returncode == 0, r.stderr
    (nis,) = _svgs(out.read_text())["NIS lane"]
    assert _series(nis)[0] == "NIS per sample" and _series(nis)[1].startswith("NIS ") and len(_series(nis)) == 2
    assert any(t.startswith("NIS (") for t in _texts(nis))


def test_campaign_figure_draws_one_line_per_block(tmp_path):
    from lessonkit.check.report import fig_campaign

    rng = np.random.default_rng(0)
    camp = {b: {"_per_time": dof + 0.3 * rng.standard_normal(50), "band_per_time": (dof - 0.5, dof + 0.6),
                "runs": 12, "dof": dof, "verdict": "consistent"} for b, dof in (("position", 2), ("pose", 3))}
    svg = ET.fromstring(fig_campaign(camp, 0.1))
    assert _series(svg) == ["position average over runs", "pose average over runs"]
    assert {"time since run start (s)", "χ²(12·2)/12 95 % band", "NEES (3 DoF)"} <= set(_texts(svg))
    # the last point is drawn at t = 49 * dt, the right end of the x axis
    d = next(e.get("d") for e in svg.iter(NS + "path") if e.get("data-series") == "pose average over runs")
    xs = [float(p.split(",")[0]) for p in re.findall(r"[-\d.]+,[-\d.]+", d)]
    assert len(xs) == 50 and xs == sorted(xs) and xs[-1] == pytest.approx(S.WIDTH - 14, abs=0.1)


def test_ticks_are_round_and_cover_the_range():
    assert S.nice_ticks(0, 59.9, 6) == [0, 10, 20, 30, 40, 50]
    assert S.nice_ticks(-1.2, 1.2, 5) == [-1, -0.5, 0, 0.5, 1]
    assert S.nice_ticks(-1.2, 1.2, 3) == [-1, 0, 1]
    assert S.nice_ticks(0.1, 0.7, 6) == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    assert S.log_ticks(0.05, 80) == [0.1, 1, 10]
    assert S.log_ticks(0.5, 30) == [0.5, 1, 2, 5, 10, 20]


def test_gaps_split_a_line_and_a_band():
    p = S.Panel("e (m)")
    x = np.arange(10.0)
    y = np.where(x == 4, np.nan, x)
    p.band(x, -y, y, name="b")
    p.line(x, y, "#000000", name="l")
    svg = ET.fromstring(S.figure([p], title="gaps", xlabel="t (s)"))
    assert len([e for e in svg.iter(NS + "polygon")]) == 2
    d = next(e.get("d") for e in svg.iter(NS + "path") if e.get("data-series") == "l")
    assert d.count("M") == 2
