"""The one Python -> JavaScript contract: static/_constants.js is generated from lessonkit and is up to date;
no table of it is typed again in the widgets' JavaScript or stylesheet."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lessonkit import palette, sim
from lessonkit.widgets import WIDGET_NAMES, _contract, assemble_esm, registry
from lessonkit.widgets._base import STATIC, widget_css

ROOT = Path(__file__).resolve().parents[2]
JS_FILES = sorted(p for p in STATIC.glob("*.js") if p.name != "_constants.js")


def _generated() -> dict:
    """The tables of the committed _constants.js, parsed back (one ``export const NAME = <JSON>;`` each)."""
    text = (STATIC / "_constants.js").read_text(encoding="utf-8")
    return {m.group(1): json.loads(m.group(2))
            for m in re.finditer(r"^export const (\w+) = (.*?);$", text, re.M | re.S)}


def test_constants_file_is_up_to_date():
    """Fails when Python's palette, state order, a widget's js_constants or a trait range changed and
    `python -m lessonkit.widgets._contract` was not re-run."""
    assert _contract.is_fresh(), "static/_constants.js is stale: run python -m lessonkit.widgets._contract"
    assert _generated() == json.loads(json.dumps(_contract.contract()))


def test_staleness_is_detected(tmp_path):
    stale = tmp_path / "_constants.js"
    stale.write_text(_contract.render_js().replace(palette.TRUTH, "#000000"), encoding="utf-8")
    assert not _contract.is_fresh(stale)
    assert not _contract.is_fresh(tmp_path / "missing.js")
    res = subprocess.run([sys.executable, "-m", "lessonkit.widgets._contract", "--check"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_contract_carries_pythons_tables():
    c = _generated()
    assert c["STATE_ORDER"] == list(sim.STATE_ORDER) == ["x", "vx", "y", "vy"]
    assert c["JS_STATE_ORDER"] == list(sim.JS_STATE_ORDER)
    assert c["PALETTE"] == palette.PALETTE and c["NEUTRALS"] == palette.NEUTRALS
    widgets = {name: registry()[name] for name in WIDGET_NAMES}
    assert c["WIDGET_CONSTANTS"]["campaign"]["SCENARIO"] == json.loads(json.dumps(widgets["campaign"].js_constants["SCENARIO"]))
    assert c["TRAIT_RANGES"]["lab"]["q_f"] == {"min": 1e-4, "max": 100.0}
    assert c["TRAIT_RANGES"]["anatomy"]["regime"] == {"values": list(widgets["anatomy"].js_constants["REGIMES"])}
    # every bounded control trait of every widget is in the contract
    for name, cls in widgets.items():
        for trait, tr in cls.class_traits(control=True).items():
            if getattr(tr, "min", None) is not None and getattr(tr, "max", None) is not None:
                assert c["TRAIT_RANGES"][name][trait] == {"min": tr.min, "max": tr.max}, (name, trait)


def test_js_constants_must_be_json(monkeypatch):
    with pytest.raises(ValueError, match="value: expected a finite number"):
        _contract._jsonable({"a": float("nan")})
    with pytest.raises(ValueError, match="value: expected JSON data"):
        _contract._jsonable({"a": object()})


def test_palette_colours_are_typed_in_no_widget_file():
    """The palette's (and the neutrals') hex codes live in Python and the generated file only."""
    colours = {c.lower() for c in (*palette.PALETTE.values(), *palette.NEUTRALS.values())}
    for path in [*JS_FILES, STATIC / "lessonkit.css"]:
        text = path.read_text(encoding="utf-8").lower()
        hexes = set(re.findall(r"#[0-9a-f]{6}\b|#[0-9a-f]{3}\b", text))
        assert not hexes, f"{path.name} types colours {sorted(hexes)}; add them to lessonkit.palette"
    generated = (STATIC / "_constants.js").read_text(encoding="utf-8").lower()
    assert all(c in generated for c in colours)
    css = widget_css()
    assert all(f"--lk-{k.replace('_', '-')}: {v};" in css for k, v in {**palette.PALETTE, **palette.NEUTRALS}.items())


def test_no_table_of_the_contract_is_retyped_in_javascript():
    """No widget module declares a scenario constant or a state order by value: they come from _constants.js."""
    for path in JS_FILES:
        text = path.read_text(encoding="utf-8")
        assert not re.search(r'\[\s*"x",\s*"(?:y|vx)"', text), f"{path.name} types a state order"
        for consts in (cls.js_constants for cls in registry().values()):
            for name in consts:
                literal = rf"^(?:export\s+)?const\s+{name}\s*=\s*[-\[{{\d\"']"   # a value typed in, not derived
                assert not re.search(literal, text, re.M), f"{path.name} retypes {name}"


@pytest.mark.parametrize("name", WIDGET_NAMES)
def test_assembled_module_starts_with_the_contract(name):
    src = assemble_esm(registry()[name]._module)
    assert src.index("const PALETTE = ") < src.index("function mulberry32(") < src.index("export default { render }")
    assert not re.search(r"^\s*(?:import|export)\s*\{", src, re.M)
