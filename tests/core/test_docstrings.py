"""Docstrings render as numpydoc: one parameter per entry, and the API reference page builds from them."""
import importlib
import inspect
import re

import pytest

import lessonkit

MODULES = list(lessonkit.API_MODULES) + ["sim", "plots", "book"]
SECTION = re.compile(r"Parameters\n-+\n(.*?)(?=\n\n[A-Z][A-Za-z ]+\n-+\n|\Z)", re.S)
SECOND_ENTRY = re.compile(r"\S(?:\s{2,}|;\s*)[A-Za-z_][\w, ]* : ")


def _documented(module):
    mod = importlib.import_module(f"lessonkit.{module}")
    for name in getattr(mod, "__all__", []):
        obj = getattr(mod, name)
        yield name, obj
        if inspect.isclass(obj):
            for attr, value in vars(obj).items():
                if not attr.startswith("_") and callable(value) and value.__doc__:
                    yield f"{name}.{attr}", value


@pytest.mark.parametrize("module", MODULES)
def test_one_parameter_per_entry(module):
    crowded = []
    for name, obj in _documented(module):
        sec = SECTION.search(inspect.getdoc(obj) or "")
        if sec is None:
            continue
        crowded += [f"{name}: {line.strip()[:80]}" for line in sec.group(1).split("\n")
                    if not line.startswith(" ") and SECOND_ENTRY.search(line)]
    assert crowded == [], "several parameters on one docstring line (numpydoc needs one per entry):\n" + "\n".join(crowded)


@pytest.mark.parametrize("module", MODULES)
def test_examples_stand_in_their_own_section(module):
    """A doctest after a Parameters/Returns section needs an Examples header, or numpydoc folds it into
    that section (the API page would show the examples as return values)."""
    folded = []
    for name, obj in _documented(module):
        doc = inspect.getdoc(obj) or ""
        if ">>>" not in doc:
            continue
        before = doc[:doc.index(">>>")]
        headers = re.findall(r"^([A-Z][A-Za-z ]+)\n-{3,}$", before, re.M)
        if headers and headers[-1] not in ("Examples", "Example"):
            folded.append(f"{name} (examples follow '{headers[-1]}')")
    assert folded == [], "\n".join(folded)


def test_the_rule_catches_a_crowded_line():
    assert SECOND_ENTRY.search("runs : int >= 1.  steps : int >= 1.")
    assert SECOND_ENTRY.search("x0 : (n,) mean;  P0 : (n, n) prior")
    assert not SECOND_ENTRY.search("q_filter, r_filter : float, optional")


def test_api_page_covers_every_api_module():
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "book" / "api.md").read_text(encoding="utf-8")
    for module in MODULES:
        assert f".. automodule:: lessonkit.{module}\n   :members:" in page, module
