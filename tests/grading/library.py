"""Grading sources of functions through the REAL evaluator, without kernels.

A "notebook" here is a namespace in this process, :func:`autograder.authoring.run_cells`: the setup
cell, the assignment's reference functions in notebook order, with the replacement sources a student
would have written in place of theirs. ``autograder.checks.evaluate_raw`` produces exactly the records
the sandboxed kernel emits (the cells are registered in ``linecache``, as IPython does, so the
kernel-side reading of the code works), and ``autograder.verdict.grade`` decides, with the same
notebook also given as submitted source for the grader's own reading.
"""
from __future__ import annotations

import ast
import json
import math

import numpy as np
from scipy import stats

from autograder import checks
from autograder.authoring import SETUP, run_cells
from autograder.verdict import Status, grade


def define(ns, src):
    """Run ``src`` in ``ns`` as one more notebook cell (its source is inspectable afterwards)."""
    run_cells([src], ns)


def notebook(spec, replacements=()):
    """``(namespace, notebook dict)``: the reference solution with ``replacements`` (sources) in place.

    A replacement redefines its function where the student's solution cell is, so later functions
    that call it see it (as in a notebook run top to bottom)."""
    sources = spec.reference_sources()
    for rep in replacements:
        name = _defined(rep)
        idx = next(i for i, s in enumerate(sources) if _defined(s) == name)
        sources[idx] = rep
    ns = run_cells(sources)
    nb = {"cells": [{"cell_type": "code", "source": src} for src in [SETUP] + sources]}
    return ns, nb


def _defined(src):
    return next(n.name for n in ast.parse(src).body if isinstance(n, ast.FunctionDef))


def records(spec, ns, upstream=True):
    """The records the kernel emits under the grader (``upstream``: with the calls to the earlier
    graded functions, as the helper cell records them; False: an older kernel's records)."""
    out = []
    for part in spec.parts.values():
        for c in part.cases:
            rec = checks.evaluate_raw(part.function, ns.get(part.function), c.inputs, c.kwargs,
                                      spec.upstream(part.function) if upstream else ())
            rec["part"] = part.part_id
            out.append(json.loads(json.dumps(rec)))  # the JSON round trip of the emit file
    return out


def grade_sources(spec, replacements=(), student="s", upstream=True):
    ns, nb = notebook(spec, replacements)
    return grade(spec, student, {"success": True, "records": records(spec, ns, upstream)}, Status.GRADED, nb)


def messages(result):
    return [c.message for p in result.parts.values() for c in p.cases if not c.passed] + \
        [n for p in result.parts.values() for n in p.notes] + list(result.notes)


__all__ = ["define", "notebook", "records", "grade_sources", "messages", "np", "stats", "math"]
