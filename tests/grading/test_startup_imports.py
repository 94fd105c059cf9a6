"""The grader's own processes do not load jsonschema's IRI format checker (``rfc3987_syntax``).

That package compiles about 40 Earley grammars on import, 2.5-3 s of CPU in every process that imports
nbformat: each grading worker and each ``python -m autograder`` command
(``autograder.config.without_iri_format_checker``; benchmarks/worker_start.py measures the start-up).
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from autograder import config

CHECK = """
import sys
from autograder import config
config.without_iri_format_checker()
import jsonschema, nbformat
assert sys.modules["rfc3987_syntax"] is None, sys.modules["rfc3987_syntax"]
checkers = jsonschema.FormatChecker().checkers
nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
nbformat.validate(nb)                              # notebooks are still validated against their schema
bad = nbformat.v4.new_notebook()
bad["cells"] = [{"cell_type": "code"}]             # no source, no outputs: not a valid notebook
try:
    nbformat.validate(bad)
except nbformat.ValidationError:
    pass
else:
    raise AssertionError("an invalid notebook passed")
print(sorted(f for f in ("iri", "iri-reference", "uri", "uri-reference", "email", "date-time") if f in checkers))
"""


def test_only_the_iri_formats_go_and_notebooks_are_still_validated():
    """In a fresh interpreter (this one may have imported jsonschema already): what the grader's
    processes lose is the two ``iri`` formats; nbformat's validation, and the other formats, stay."""
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split("\n")[0] == "['date-time', 'email', 'uri', 'uri-reference']"


def test_it_changes_nothing_once_the_checker_is_loaded(monkeypatch):
    sentinel = object()
    monkeypatch.setitem(sys.modules, "rfc3987_syntax", sentinel)
    config.without_iri_format_checker()
    assert sys.modules["rfc3987_syntax"] is sentinel


def _imports(args):
    """The modules a ``python -X importtime`` run of ``args`` imported or tried to (its stdin closed at
    once); a refused import is listed too, so what is checked is that the parsers' module never ran."""
    out = subprocess.run([sys.executable, "-X", "importtime", *args], stdin=subprocess.DEVNULL,
                         capture_output=True, text=True, timeout=120, check=False)
    names = {line.split("|")[-1].strip() for line in out.stderr.splitlines() if line.startswith("import time:")}
    return out, names


@pytest.mark.grading
def test_a_grading_worker_starts_without_it():
    out, names = _imports(["-m", "autograder.worker"])
    assert out.stdout.startswith("READY"), (out.stdout, out.stderr[-2000:])
    assert {"nbgrader.apps", "nbformat", "jsonschema._format"} <= names   # what it imports at start
    assert "rfc3987_syntax.syntax_helpers" not in names   # the module that builds the parsers


def test_the_command_line_turns_it_off_first(tmp_path, monkeypatch):
    """``python -m autograder``'s main calls it before any subcommand runs (here ``grade`` on a folder
    with no submission, which stops with its error)."""
    import autograder.__main__ as cli

    calls = []
    monkeypatch.setattr(config, "without_iri_format_checker", lambda: calls.append("off"))
    (tmp_path / "subs").mkdir()
    rc = cli.main(["grade", str(tmp_path / "subs"), "--assignment", "ch02-nees", "--out",
                   str(tmp_path / "grades.csv"), "--no-sandbox"])
    assert (rc, calls) == (2, ["off"])
