"""Grading sources of functions through the REAL evaluator, without kernels.

A "notebook" here is a namespace in this process: the setup imports, the assignment's reference
functions in notebook order (read with ``inspect.getsource``), then the replacement sources a student
would have written. ``autograder.checks.evaluate_raw`` produces exactly the records the sandboxed
kernel emits (function sources registered in ``linecache``, as IPython does for cells, so the
kernel-side reading of the code works), and ``autograder.verdict.grade`` decides, with the same
notebook also given as submitted source for the grader's own reading.
"""
from __future__ import annotations

import inspect
import itertools
import json
import linecache
import math
import textwrap

import numpy as np
from scipy import stats

from autograder import checks
from autograder.verdict import grade

SETUP = "import math\n\nimport numpy as np\nfrom scipy import stats\n"
_counter = itertools.count()


def define(ns, src):
    """Run ``src`` in ``ns`` as a notebook cell (its source is inspectable afterwards)."""
    name = f"<cell-{next(_counter)}>"
    linecache.cache[name] = (len(src), None, src.splitlines(True), name)
    exec(compile(src, name, "exec"), ns)


def reference_sources(spec):
    ref_mod = inspect.getmodule(next(iter(spec.reference.values())))
    return [textwrap.dedent(inspect.getsource(fn)) for fn in ref_mod.FUNCTIONS[spec.name]]


def notebook(spec, replacements=()):
    """``(namespace, notebook dict)``: the reference solution with ``replacements`` (sources) after it.

    A replacement redefines its function where the student's solution cell is, so later functions
    that call it see it (as in a notebook run top to bottom)."""
    sources = reference_sources(spec)
    for rep in replacements:
        name = _defined(rep)
        idx = next(i for i, s in enumerate(sources) if _defined(s) == name)
        sources[idx] = rep
    ns = {"__name__": "__main__"}
    cells = [SETUP] + sources
    for src in cells:
        define(ns, src)
    nb = {"cells": [{"cell_type": "code", "source": src} for src in cells]}
    return ns, nb


def _defined(src):
    import ast

    return next(n.name for n in ast.parse(src).body if isinstance(n, ast.FunctionDef))


def records(spec, ns):
    out = []
    for part in spec.parts.values():
        for c in part.cases:
            rec = checks.evaluate_raw(part.function, ns.get(part.function), c.args, c.kwargs)
            rec["part"] = part.part_id
            out.append(json.loads(json.dumps(rec)))  # the JSON round trip of the emit file
    return out


def grade_sources(spec, replacements=(), student="s"):
    ns, nb = notebook(spec, replacements)
    return grade(spec, student, {"success": True, "records": records(spec, ns)}, "graded", nb)


def messages(result):
    return [c.message for p in result.parts.values() for c in p.cases if not c.passed] + \
        [n for p in result.parts.values() for n in p.notes] + list(result.notes)


__all__ = ["define", "notebook", "records", "grade_sources", "messages", "np", "stats", "math"]
