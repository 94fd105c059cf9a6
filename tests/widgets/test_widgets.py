"""Python side of the widgets: traits and validation, the assembled ES module, the text/html bundle,
the static fallbacks, and the Node fixtures' freshness (the Python -> JS contract: test_contract.py)."""
from __future__ import annotations

import json
import re
import struct
from pathlib import Path

import numpy as np
import pytest
import traitlets

from lessonkit import sim
from lessonkit.widgets import LAB_PRESETS, WIDGET_NAMES, Lab, LessonWidget, NeesProber, TheLie, assemble_esm, registry, static_page
from lessonkit.widgets._base import STATIC, widget_css
from stale_fixtures import assert_fixture_is_fresh

ROOT = Path(__file__).resolve().parents[2]
WIDGETS = [registry()[name] for name in WIDGET_NAMES]
CONTRACT = ["the_lie", "anatomy", "distribution", "nees_prober", "nis_monitor", "crlb_race", "campaign",
            "trajectory_xray", "honest_meter", "lab"]
VIEW_MIME = "application/vnd.jupyter.widget-view+json"


def test_public_names_and_widget_names():
    assert [w.widget_name for w in WIDGETS] == list(WIDGET_NAMES)
    assert {"the_lie", "nees_prober", "lab"} <= set(WIDGET_NAMES)
    # every widget is one of the contract's names, listed in the course's order
    assert [n for n in CONTRACT if n in WIDGET_NAMES] == list(WIDGET_NAMES)
    assert all(issubclass(w, LessonWidget) for w in WIDGETS)
    import lessonkit.widgets as pkg
    assert all(getattr(pkg, w.__name__) is w for w in WIDGETS)


def test_each_widget_is_one_python_module_and_one_es_module():
    """Adding a widget = adding <name>.py and static/<name>.js: no other file names it."""
    pkg = ROOT / "lessonkit" / "widgets"
    for cls in WIDGETS:
        assert cls.__module__ == f"lessonkit.widgets.{cls.widget_name}"
        assert cls._module == f"{cls.widget_name}.js" and (pkg / "static" / cls._module).is_file()
        assert "_render_fallback" in cls.__dict__
    modules = {p.stem for p in pkg.glob("*.py") if not p.stem.startswith("_")}
    assert modules == set(WIDGET_NAMES)


def test_registration_rejects_a_widget_without_fallback_or_with_a_taken_name():
    with pytest.raises(TypeError, match="_render_fallback"):
        type("NoFallback", (LessonWidget,), {"widget_name": "no_fallback", "_module": "the_lie.js",
                                             "probe": ("x", ["1"])})
    with pytest.raises(TypeError, match="probe"):
        type("NoProbe", (LessonWidget,), {"widget_name": "no_probe", "_module": "the_lie.js",
                                          "_render_fallback": classmethod(lambda cls, c: b"")})
    with pytest.raises(TypeError, match="already used"):
        type("Twin", (LessonWidget,), {"widget_name": "the_lie", "_module": "the_lie.js", "probe": ("x", ["1"]),
                                       "_render_fallback": classmethod(lambda cls, c: b"")})
    assert registry()["the_lie"] is TheLie


def test_state_order_converts_at_one_boundary():
    """sim.STATE_ORDER is the state order of both languages (tests/widgets/test_contract.py); the JS core's
    layout is sim.JS_STATE_ORDER and sim.to_js_order / from_js_order convert between them."""
    assert sim.STATE_ORDER == ("x", "vx", "y", "vy")
    assert [sim.STATE_ORDER[i] for i in sim.POSITION_AXES] == ["x", "y"]
    x = np.arange(4.0)
    np.testing.assert_array_equal(sim.from_js_order(sim.to_js_order(x)), x)
    np.testing.assert_array_equal(sim.to_js_order(x), [x[sim.STATE_ORDER.index(n)] for n in sim.JS_STATE_ORDER])
    P = np.arange(16.0).reshape(4, 4)
    np.testing.assert_array_equal(sim.to_js_order(P, axis=(-2, -1))[1, 1], P[2, 2])
    with pytest.raises(ValueError, match="a: expected length 4"):
        sim.to_js_order(np.zeros(3))


@pytest.mark.parametrize("cls", WIDGETS)
def test_mimebundle_has_live_view_and_static_html(cls):
    w = cls()
    data, _meta = w._repr_mimebundle_()
    assert data[VIEW_MIME]["model_id"] == w.model_id
    page = data["text/html"]
    assert f'data-lessonkit-static="{w.widget_name}"' in page
    assert '<script type="module">' in page and "URL.createObjectURL" in page
    assert "<noscript>" in page and 'alt="' in page and "<figcaption>" in page
    # no foreign requests: no require.js, no CDN, no absolute URL other than the SVG namespace
    assert "require" not in re.sub(r"required|requirement", "", page)
    urls = set(re.findall(r"https?://[^\s\\\"'<>)]+", page))
    assert urls <= {"http://www.w3.org/2000/svg"}, urls
    # nothing can close the script early: every "<" inside the JSON payloads is escaped
    script = page[page.index('<script type="module">') + 22: page.rindex("</script>")]
    assert "</script" not in script and "<!--" not in script


@pytest.mark.parametrize("cls", WIDGETS)
def test_static_state_is_json_and_public(cls):
    state = cls().static_state()
    json.dumps(state, allow_nan=False)
    assert not any(k.startswith("_") for k in state)
    controls = cls().control_values()
    assert set(state["defaults"]) == set(controls) and controls
    for k in controls:
        assert k in state


@pytest.mark.parametrize("cls", WIDGETS)
def test_assembled_module_is_one_module_with_a_default_export(cls):
    src = assemble_esm(cls._module)
    assert "export default { render }" in src
    assert not re.search(r"^\s*import\s", src, re.M), "the core import must be stripped"
    assert not re.search(r"^export\s+(function|const|let|class)\s+(mulberry32|chi2Quantile|cholesky)\b", src, re.M)
    # every helper the widget imports is defined exactly once in the core
    own = (STATIC / cls._module).read_text()
    names = re.search(r"import\s*\{([^}]*)\}", own).group(1)
    for name in (n.strip() for n in names.split(",") if n.strip()):
        assert len(re.findall(rf"^(?:function|const|let|class)\s+{name}\b", src, re.M)) == 1, name


def test_assemble_rejects_a_module_without_the_core_import(tmp_path, monkeypatch):
    from lessonkit.widgets import _base

    for name in ("lessonkit_core.js", "_constants.js"):
        (tmp_path / name).write_text((STATIC / name).read_text())
    (tmp_path / "bad.js").write_text("export default { render() {} };\n")
    monkeypatch.setattr(_base, "STATIC", tmp_path)
    with pytest.raises(ValueError, match="module_file"):
        _base.assemble_esm.__wrapped__("bad.js")


def test_the_lie_traits_and_validation():
    w = TheLie()
    assert (w.sigma_a, w.sigma_b, w.sigma_true, w.show_ellipses) == (0.5, 0.05, 0.5, False)
    w.sigma_b = 0.4
    assert w.sigma_b == 0.4
    with pytest.raises(traitlets.TraitError):
        w.sigma_b = 0.0  # below the slider's minimum
    with pytest.raises(traitlets.TraitError):
        w.sigma_b = "wide"
    assert w.defaults == {"sigma_b": 0.05, "show_ellipses": False}


def test_nees_prober_traits_and_numpy_property():
    w = NeesProber()
    assert w.claimed_p0 == [[0.09, 0.02], [0.02, 0.04]]
    assert w.rho == pytest.approx(1 / 3)
    with pytest.raises(traitlets.TraitError):
        w.p_scale = 100.0
    w.nees_values = [1.0, 2.5]
    assert isinstance(w.nees, np.ndarray) and w.nees.tolist() == [1.0, 2.5]


def test_lab_presets_match_the_seed_experiments():
    P = {k: v["dials"] for k, v in LAB_PRESETS.items()}
    assert P["honest"]["r_f"] == P["honest"]["r_true"] and P["honest"]["q_f"] == P["honest"]["q_true"]
    assert P["overconfident_r"]["r_f"] < P["overconfident_r"]["r_true"]       # Exp. 1
    assert P["underconfident_r"]["r_f"] > P["underconfident_r"]["r_true"]     # Exp. 2
    assert P["q_near_zero"]["q_f"] <= P["q_near_zero"]["q_true"] / 100        # Exp. 3
    both = P["both_scaled"]                                                   # Exp. 4: same factor
    assert both["r_f"] / both["r_true"] == pytest.approx(both["q_f"] / both["q_true"]) and both["r_f"] > both["r_true"]
    # the Node tests use the same dial values (tests/js/widgets.test.mjs)
    js = (ROOT / "tests/js/widgets.test.mjs").read_text()
    for name in P:
        assert name in js


def test_lab_apply_preset_and_validation():
    lab = Lab()
    lab.apply_preset("q_near_zero")
    assert lab.preset == "q_near_zero" and lab.q_f == LAB_PRESETS["q_near_zero"]["dials"]["q_f"]
    with pytest.raises(ValueError, match="name"):
        lab.apply_preset("nonsense")
    with pytest.raises(traitlets.TraitError):
        lab.preset = "nonsense"
    with pytest.raises(traitlets.TraitError):
        lab.r_f = -1.0
    assert lab.nees_series == [] and lab.nees.shape == (lab.steps,)   # ready before any render
    assert lab.nis.dtype == float and lab.nis.shape == (lab.steps,)


@pytest.mark.parametrize("cls", WIDGETS)
def test_fallback_is_a_png_with_alt_text(cls):
    png = cls._render_fallback(cls().fallback_controls())   # what fallback_html hands it
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert width >= 500 and height >= 250
    assert len(cls.alt) > 40 and len(cls.caption) > 40 and "\n" not in cls.caption


def test_css_is_scoped_under_the_root_class():
    css = re.sub(r"/\*.*?\*/", "", widget_css(), flags=re.S)
    for selector_group in re.findall(r"([^{}]+)\{", css):
        for sel in selector_group.split(","):
            assert sel.strip().startswith(".lessonkit-widget"), sel


def test_static_page_contains_every_widget():
    page = static_page([cls() for cls in WIDGETS])
    assert page.startswith("<!doctype html>")
    for name in WIDGET_NAMES:
        assert f'data-lessonkit-static="{name}"' in page


def test_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh('make_fixtures.py', 'fixtures.json')


@pytest.mark.parametrize("cls", WIDGETS)
def test_assembled_module_parses_as_an_es_module(cls, tmp_path):
    node = pytest.importorskip("shutil").which("node")
    if not node:
        pytest.skip("node is not installed")
    import subprocess

    path = tmp_path / f"{cls.widget_name}.mjs"
    path.write_text(assemble_esm(cls._module))
    res = subprocess.run([node, "--check", str(path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_fallback_figure_is_rendered_once_per_setting():
    from lessonkit.widgets._base import _cached_png

    TheLie(sigma_b=0.07).fallback_html()
    before = _cached_png.cache_info()
    TheLie(sigma_b=0.07).fallback_html()  # a new instance (anywidget gives it a new class) hits the cache
    after = _cached_png.cache_info()
    assert after.hits == before.hits + 1 and after.misses == before.misses


def test_nees_prober_fallback_draws_the_widgets_own_number_of_runs():
    """Chapter 9's drill embeds a 100-run prober: its no-JavaScript figure must show 100 runs, not 50."""
    assert NeesProber(runs=100).fallback_controls()["runs"] == 100
    assert NeesProber(runs=100).fallback_html() != NeesProber(runs=50).fallback_html()


def test_lab_readme_snippet_gives_the_browsers_numbers_without_a_render():
    """`lab = Lab(); lab; lab.apply_preset("overconfident_r"); lab.nees, lab.nis` in one cell: the cell ends
    before the browser renders, so the values come from lab.browser_run, which must equal lab.js's
    (what the front end writes to nees_series / nis_series)."""
    import shutil
    import subprocess

    lab = Lab()
    lab.apply_preset("overconfident_r")
    nees, nis = lab.nees, lab.nis
    assert nees.shape == nis.shape == (lab.steps,)
    assert nees.mean() > 4 and nis.mean() > 2          # overconfident: above the honest means (4 and 2 dof)
    node = shutil.which("node")
    if not node:
        pytest.skip("node is not installed")
    script = (
        f'import {{ labNoise, labTruth, labFilter }} from "{(STATIC / "lab.js").as_uri()}";\n'
        "const p = JSON.parse(process.argv[1]);\n"
        "const noise = labNoise(p.seed, p.steps);\n"
        "const { truth, meas } = labTruth(noise, p);\n"
        "const run = labFilter(noise, truth, meas, p);\n"
        "console.log(JSON.stringify({ nees: Array.from(run.nees), nis: Array.from(run.nis) }));\n"
    )
    params = {k: getattr(lab, k) for k in ("r_true", "q_true", "r_f", "q_f", "steps", "dt", "seed")}
    out = subprocess.run([node, "--input-type=module", "-e", script, json.dumps(params)],
                         capture_output=True, text=True, check=True).stdout
    js = json.loads(out)
    np.testing.assert_allclose(nees, js["nees"], rtol=1e-10)
    np.testing.assert_allclose(nis, js["nis"], rtol=1e-10)
    lab.r_f = 4.0                                       # a dial moved from Python recomputes at once
    assert not np.allclose(lab.nees, nees)
