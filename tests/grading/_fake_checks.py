"""A minimal stand-in for ``autograder.checks`` used ONLY by tests/grading when the real one is absent.

It implements the contract of solutions/REFERENCE.md in the student's process (the real grader decides
outside the kernel; this fake exists so the source notebooks and cases can be tested on their own):

* ``check(part_id, name, func, args=(), kwargs=None, *, expected=None, tol=1e-6, points=1.0,
  select=None, hint="")`` evaluates ``func(*args, **kwargs)``, converts the result to plain data,
  compares it with the reference value (solutions/reference.py) and, when given, with the visible
  ``expected``; records the outcome; prints a line on failure (stdout, never stderr).
* ``part_score(part_id)`` returns the points of the passed checks of that part (a float: nbgrader's
  partial credit).
* ``evaluate(...)`` is the pure function behind ``check`` (used directly by the tests).
"""
from __future__ import annotations

import json
import os
import sys
import types
from pathlib import Path

_SOLUTIONS = Path(os.environ.get("LESSON_SOLUTIONS_DIR", Path(__file__).resolve().parents[2] / "solutions"))
if str(_SOLUTIONS) not in sys.path:
    sys.path.insert(0, str(_SOLUTIONS))

import cases  # noqa: E402  (solutions/cases.py)
import reference  # noqa: E402  (solutions/reference.py)

RESULTS: list[dict] = []


def _code_objects(code):
    yield code
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _code_objects(const)


def used_names(func, _seen=None):
    """Names a function's code touches, following globals that are functions of the same module.

    Returns a set with the code's ``co_names`` plus, for every referenced global, its ``__name__``
    and ``__module__`` (so ``from numpy.linalg import inv as I`` still reveals ``inv``, and an alias
    of a lessonkit object reveals ``lessonkit``).
    """
    seen = _seen if _seen is not None else set()
    if id(func) in seen or not hasattr(func, "__code__"):
        return set()
    seen.add(id(func))
    names = set()
    g = getattr(func, "__globals__", {})
    for code in _code_objects(func.__code__):
        for n in code.co_names:
            names.add(n)
            obj = g.get(n)
            if obj is None:
                continue
            for attr in ("__name__", "__module__", "__package__"):
                v = getattr(obj, attr, None)
                if isinstance(v, str):
                    names.update(v.split("."))
            if isinstance(obj, types.FunctionType) and obj.__module__ == func.__module__:
                names |= used_names(obj, seen)
    return names


def forbidden_hint(name, func):
    """The hint of the first FORBIDDEN rule the function breaks, or None."""
    names = used_names(func)
    for key in ("*", name):
        rule = cases.FORBIDDEN.get(key)
        if rule and names & set(rule["names"]):
            return rule["hint"]
    return None


def evaluate(part_id, name, func, args=(), kwargs=None, *, expected=None, tol=1e-6, points=1.0, select=None,
             hint=""):
    """Outcome dict {part_id, name, points, passed, message} of one check (no printing, no recording)."""
    out = {"part_id": part_id, "name": name, "points": float(points), "passed": False, "message": ""}
    if not callable(func) or getattr(func, "__name__", None) != name:
        out["message"] = f"{part_id}: expected a function named {name!r}; {hint}"
        return out
    bad = forbidden_hint(name, func)
    if bad:
        out["message"] = f"{part_id}: {bad}"
        return out
    kwargs = dict(kwargs or {})
    ref = cases.selected(cases.normalize(reference.REFERENCE[name](*args, **kwargs)), select)
    try:
        value = cases.selected(cases.normalize(func(*args, **kwargs)), select)
    except cases.NotPlainData as exc:
        out["message"] = f"{part_id}: {name} returned something that is not plain numbers ({exc}); {hint}"
        return out
    except Exception as exc:  # the student's code raised
        out["message"] = f"{part_id}: {name}{args!r} raised {type(exc).__name__}: {exc}; {hint}"
        return out
    ok = cases.matches(value, ref, tol)
    if expected is not None:
        ok = ok and cases.matches(value, cases.selected(cases.normalize(expected), select), tol)
    out["passed"] = bool(ok)
    if not ok:
        out["message"] = f"{part_id}: {name} returned {value!r}; {hint}"
    return out


def check(part_id, name, func, args=(), kwargs=None, *, expected=None, tol=1e-6, points=1.0, select=None, hint=""):
    out = evaluate(part_id, name, func, args, kwargs, expected=expected, tol=tol, points=points, select=select,
                   hint=hint)
    RESULTS.append(out)
    log = os.environ.get("LESSON_CHECK_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(json.dumps(out) + "\n")
    if not out["passed"]:
        print("FAILED", out["message"])
    return out["passed"]


def part_score(part_id):
    return float(sum(r["points"] for r in RESULTS if r["part_id"] == part_id and r["passed"]))
