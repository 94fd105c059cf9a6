"""Shared check for the per-widget Node fixtures: regenerate with the generator script, compare with the JSON."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def assert_fixture_is_fresh(generator: str, fixture: str) -> None:
    """``tests/js/<generator>``'s ``build()`` must reproduce ``tests/js/<fixture>`` (floats to 1e-12 relative)."""
    spec = importlib.util.spec_from_file_location(Path(generator).stem, ROOT / "tests/js" / generator)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    fresh = json.loads(json.dumps(mod.build()))
    committed = json.loads((ROOT / "tests/js" / fixture).read_text())

    def same(a, b, path):
        if isinstance(a, dict):
            assert isinstance(b, dict) and a.keys() == b.keys(), path
            for k in a:
                same(a[k], b[k], f"{path}.{k}")
        elif isinstance(a, list):
            assert isinstance(b, list) and len(a) == len(b), path
            for i, (x, y) in enumerate(zip(a, b)):
                same(x, y, f"{path}[{i}]")
        elif isinstance(a, float):
            assert a == pytest.approx(b, rel=1e-12, abs=1e-300), path
        else:
            assert a == b, path

    same(fresh, committed, fixture)
