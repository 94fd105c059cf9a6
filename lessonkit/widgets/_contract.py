"""The one Python -> JavaScript contract of the widgets: ``static/_constants.js`` is generated from here.

Python is the source of every table the front end shares with it: the state order
(:data:`lessonkit.sim.STATE_ORDER` and the JS core's layout :data:`lessonkit.sim.JS_STATE_ORDER`), the
palette (:mod:`lessonkit.palette`), each widget's scenario constants (its class attribute
``js_constants``) and the ranges of its control traits (read off the traits' ``min``/``max`` and
``Enum`` values). Nothing of these is typed in JavaScript; ``lessonkit_core.js`` and the widgets'
modules import them from ``./_constants.js``, and :func:`lessonkit.widgets.assemble_esm` puts the
file first in every assembled module.

Regenerate after changing any of them::

    python -m lessonkit.widgets._contract          # writes lessonkit/widgets/static/_constants.js
    python -m lessonkit.widgets._contract --check  # exit 1 when the committed file is stale

``tests/widgets/test_contract.py`` fails when the committed file differs from :func:`render_js`.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import traitlets as t

OUTPUT = Path(__file__).resolve().parent / "static" / "_constants.js"

_HEADER = """\
// _constants.js - GENERATED from Python by `python -m lessonkit.widgets._contract`; do not edit by hand.
// The tables the widgets share with lessonkit: state order, palette, scenario constants, trait ranges.
// tests/widgets/test_contract.py fails when this file is out of date.
"""


def _trait_range(trait):
    """``{"min": a, "max": b}`` (either may be absent) of a numeric trait, ``{"values": [...]}`` of an Enum."""
    if isinstance(trait, t.Enum):
        return {"values": list(trait.values)}
    if isinstance(trait, (t.Float, t.Int)):
        out = {k: getattr(trait, k) for k in ("min", "max") if getattr(trait, k, None) is not None}
        return out or None
    return None


def trait_ranges(cls) -> dict:
    """``{trait: range}`` of the control traits of a widget class that have a range (see :func:`_trait_range`)."""
    out = {}
    for name, trait in cls.class_traits(control=True).items():
        rng = _trait_range(trait)
        if rng:
            out[name] = rng
    return out


def contract() -> dict:
    """Every table of the contract as JSON-ready values: ``{JS constant name: value}``."""
    from .. import palette, sim
    from . import WIDGET_NAMES, registry

    widgets = [registry()[name] for name in WIDGET_NAMES]
    return {
        "STATE_ORDER": list(sim.STATE_ORDER),
        "JS_STATE_ORDER": list(sim.JS_STATE_ORDER),
        "PALETTE": dict(palette.PALETTE),
        "NEUTRALS": dict(palette.NEUTRALS),
        "WIDGET_CONSTANTS": {cls.widget_name: _jsonable(cls.js_constants) for cls in widgets if cls.js_constants},
        "TRAIT_RANGES": {cls.widget_name: trait_ranges(cls) for cls in widgets if trait_ranges(cls)},
    }


def _jsonable(value):
    """Tuples to lists, dict keys to strings; rejects values JSON cannot carry (NaN, objects)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"value: expected a finite number in a widget constant, got {value!r}")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ValueError(f"value: expected JSON data (dict, list, number, string) in a widget constant, got {type(value).__name__}")


def render_js() -> str:
    """The text of ``static/_constants.js``: one ``export const NAME = <JSON>;`` per table."""
    lines = [_HEADER]
    for name, value in contract().items():
        lines.append(f"export const {name} = {json.dumps(value, indent=2, ensure_ascii=False)};\n")
    return "\n".join(lines)


def is_fresh(path: Path = OUTPUT) -> bool:
    """True when the file at ``path`` is exactly what :func:`render_js` gives now."""
    return path.is_file() and path.read_text(encoding="utf-8") == render_js()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m lessonkit.widgets._contract", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="do not write; exit 1 when the file is out of date")
    args = ap.parse_args(argv)
    if args.check:
        if is_fresh():
            return 0
        print(f"{OUTPUT} is out of date: run python -m lessonkit.widgets._contract", file=sys.stderr)
        return 1
    OUTPUT.write_text(render_js(), encoding="utf-8")
    print(f"wrote {OUTPUT}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
