"""Grading sources of functions through the REAL evaluator, without kernels.

A "notebook" here is a namespace in this process, :func:`autograder.authoring.run_cells`: the setup
cell, the assignment's reference functions in notebook order, with the replacement sources a student
would have written in place of theirs. ``autograder.checks.evaluate_raw`` produces exactly the records
the sandboxed kernel emits (the cells are registered in ``linecache``, as IPython does, so the
kernel-side reading of the code works), and ``autograder.verdict.grade`` decides, with the same
notebook also given as submitted source for the grader's own reading.

Computed once per test process, as a grading run would compute them once per submission: an
assignment's spec (:func:`spec`, what ``load_spec`` reads), a notebook's verdict (:func:`grade_sources`,
per spec, replacement sources and kind of record; the student's name is only its label) and, within
one notebook's records, each function's reading and each case's digest (:func:`_read_once`).
"""
from __future__ import annotations

import ast
import contextlib
import copy
import json
import math
from pathlib import Path

import numpy as np
from scipy import stats

from autograder import checks
from autograder.authoring import SETUP, run_cells
from autograder.spec import load_spec
from autograder.verdict import Status, grade

SOLUTIONS = Path(__file__).resolve().parents[2] / "solutions"
_SPECS = {}


def spec(name, solutions=SOLUTIONS):
    """``load_spec(solutions, name)``, read once per test process (the specs are course data; a test
    that changes one works on its own ``dataclasses.replace(..., cache={})`` copy)."""
    key = (str(Path(solutions).resolve()), name)
    if key not in _SPECS:
        _SPECS[key] = load_spec(solutions, name)
    return _SPECS[key]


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


_SCALARS = (bool, int, float, str, type(None))


@contextlib.contextmanager
def _read_once(spec):
    """Two readings the kernel repeats at every check, done once here with the same result:

    * ``checks.analyse`` (the module paths a function's code refers to, and its fingerprint), once per
      function for the checks of one notebook run. The kernel reads the function again at every check
      and gets the same answer: between two checks of one run nothing changes the function, its
      source or its globals (:func:`checks.evaluate_raw` reads it before the call and puts the
      student's own upstream functions back after it);
    * ``rules.input_key`` (the digest of a case's inputs), once per case of ``spec``: the inputs are the
      spec's own objects, which no check changes (the function is called on a deep copy of them).

    Each memo holds its object, so that its ``id`` cannot be reused by another one meanwhile."""
    real_analyse, real_key, seen = checks.analyse, checks.input_key, {}
    keys = spec.cache.setdefault("tests.input_keys", {})

    def analyse(func):
        if id(func) not in seen:
            seen[id(func)] = (func, real_analyse(func))
        return seen[id(func)][1]

    def input_key(args, kwargs):
        if not all(isinstance(v, _SCALARS) for v in (kwargs or {}).values()):
            return real_key(args, kwargs)
        k = (id(args), tuple(sorted((kwargs or {}).items())))
        if k not in keys:
            keys[k] = (args, real_key(args, kwargs))
        return keys[k][1]

    checks.analyse, checks.input_key = analyse, input_key
    try:
        yield
    finally:
        checks.analyse, checks.input_key = real_analyse, real_key


def records(spec, ns, upstream=True):
    """The records the kernel emits under the grader (``upstream``: with the calls to the earlier
    graded functions, as the helper cell records them; False: an older kernel's records)."""
    out = []
    with _read_once(spec):
        for part in spec.parts.values():
            for c in part.cases:
                rec = checks.evaluate_raw(part.function, ns.get(part.function), c.inputs, c.kwargs,
                                          spec.upstream(part.function) if upstream else ())
                rec["part"] = part.part_id
                out.append(json.loads(json.dumps(rec)))  # the JSON round trip of the emit file
    return out


def grade_sources(spec, replacements=(), student="s", upstream=True):
    """The verdict on the reference notebook with ``replacements`` in place, graded once per ``spec``
    object (kept in its ``cache``, which a modified copy of a spec does not share) for each
    ``(replacements, upstream)``; every call gets its own copy, labelled ``student``."""
    done = spec.cache.setdefault("tests.grade_sources", {})
    key = (tuple(replacements), bool(upstream))
    if key not in done:
        ns, nb = notebook(spec, replacements)
        done[key] = grade(spec, "s", {"success": True, "records": records(spec, ns, upstream)}, Status.GRADED, nb)
    result = copy.deepcopy(done[key])
    result.student = student
    return result


def messages(result):
    return [c.message for p in result.parts.values() for c in p.cases if not c.passed] + \
        [n for p in result.parts.values() for n in p.notes] + list(result.notes)


__all__ = ["define", "spec", "notebook", "records", "grade_sources", "messages", "np", "stats", "math"]
