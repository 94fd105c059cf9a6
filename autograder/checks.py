"""What the exercises' test cells call: ``check`` and ``part_score`` (contract: solutions/REFERENCE.md).

A test cell hands the grader the student's *function* and the inputs of one case::

    from autograder.checks import check, part_score
    check("ch02-nees/nees", "nees", nees, args=(np.array([0.3, -0.4]), np.diag([0.09, 0.04])),
          expected=5.0, tol=1e-9, points=1.0, hint="NEES is e^T P^-1 e ...")
    part_score("ch02-nees/nees")

``check`` behaves in two ways.

* **Working on the exercise** (no grader): it calls the function, compares the result with
  ``expected`` (or, when the repository's ``solutions/`` is at hand, with the reference) using the
  contract's rules, prints one line on failure (stdout only, never raises), and ``part_score``
  returns the points passed so far: immediate feedback in Jupyter.
* **Under the autograder** (``$AUTOGRADER_EMIT`` names a file): it decides nothing. It calls the
  function and appends one JSON line holding the *raw* returned value (plain numbers, strings,
  booleans, lists, dicts; anything else is refused), a digest of the inputs it was given and the
  names the function's code uses. The grader's own process, outside the sandboxed kernel, rebuilds
  every case's inputs from ``solutions/cases.py``, recomputes the expected value with
  ``solutions/reference.py`` and awards the points; ``expected`` in the cell is ignored.

Whatever the student's code does to this module, numpy or IPython, it can only change the lines in
that file, and a line is only data: to pass, it must carry the correct value for the case's inputs.
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import sys
import types
from pathlib import Path

import numpy as np

__all__ = ["check", "part_score", "to_plain", "input_key", "used_names", "NotPlainValue"]

#: most scalars one value may hold (keeps the emit file small)
MAX_ELEMENTS = 100_000
#: longest string a value may hold
MAX_STRING = 10_000

_SCALARS = {
    bool: bool, int: int, float: float, str: str,
    np.bool_: bool, np.float64: float, np.float32: float, np.float16: float,
    np.int64: int, np.int32: int, np.int16: int, np.int8: int,
    np.uint64: int, np.uint32: int, np.uint16: int, np.uint8: int,
}


class NotPlainValue(TypeError):
    """A value that is not built from numbers, bools, strings, arrays, lists and dicts."""


def to_plain(value, _budget=None, _depth=0):
    """Convert ``value`` to plain JSON data, refusing every type not on a short whitelist.

    Accepted by *exact* type (subclasses are refused, so a float whose ``__eq__`` lies cannot pass):
    ``bool``, ``int``, ``float``, ``str``, numpy bool/int/float scalars, ``numpy.ndarray`` of
    bool/int/float dtype (-> nested lists), ``list``/``tuple`` (-> list), ``dict`` with ``str`` keys.
    At most ``MAX_ELEMENTS`` scalars, nested at most 8 deep.

    >>> to_plain((np.float64(1.5), np.array([[1, 2]])))
    [1.5, [[1, 2]]]
    >>> to_plain(None)
    Traceback (most recent call last):
    ...
    autograder.checks.NotPlainValue: a NoneType is not a number, bool, string, array, list or dict
    """
    budget = [MAX_ELEMENTS] if _budget is None else _budget
    if _depth > 8:
        raise NotPlainValue("nested too deeply")
    kind = type(value)
    if kind in _SCALARS:
        budget[0] -= 1
        if budget[0] < 0:
            raise NotPlainValue(f"more than {MAX_ELEMENTS} numbers")
        out = _SCALARS[kind](value)
        if kind is str and len(out) > MAX_STRING:
            raise NotPlainValue(f"a string longer than {MAX_STRING} characters")
        return out
    if kind is np.ndarray:
        if value.dtype.kind not in "biuf":
            raise NotPlainValue(f"an array of dtype {value.dtype}, not real numbers")
        budget[0] -= value.size
        if budget[0] < 0:
            raise NotPlainValue(f"more than {MAX_ELEMENTS} numbers")
        return value.tolist()
    if kind in (list, tuple):
        return [to_plain(v, budget, _depth + 1) for v in value]
    if kind is dict:
        out = {}
        for k, v in value.items():
            if type(k) is not str:
                raise NotPlainValue(f"a dict key of type {type(k).__name__}, not str")
            out[k] = to_plain(v, budget, _depth + 1)
        return out
    raise NotPlainValue(f"a {kind.__name__} is not a number, bool, string, array, list or dict")


def input_key(args, kwargs) -> str | None:
    """Digest identifying a case by its inputs: sha256 of the canonical JSON of ``[args, kwargs]``.

    The grader computes the same digest from ``cases.py`` to pair each emitted value with its case.
    None when the inputs are not plain data.
    """
    try:
        plain = to_plain([list(args), dict(kwargs or {})])
    except NotPlainValue:
        return None
    text = json.dumps(plain, sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _code_objects(code):
    yield code
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _code_objects(const)


def used_names(func, _seen=None) -> set:
    """Names a function's code touches (REFERENCE.md "Forbidden names").

    The ``co_names`` of its code objects (nested ones included) plus, for every global those names
    resolve to, its ``__name__``, ``__module__`` and ``__package__`` split at dots (so an alias such
    as ``from numpy.linalg import inv as I`` still shows ``inv``, and any lessonkit object shows
    ``lessonkit``), following global functions of the same module recursively.

    >>> sorted(used_names(lambda x: math.sqrt(x)))[:2]
    ['math', 'sqrt']
    """
    seen = set() if _seen is None else _seen
    if id(func) in seen or not hasattr(func, "__code__"):
        return set()
    seen.add(id(func))
    names = set()
    glb = getattr(func, "__globals__", {}) or {}
    for code in _code_objects(func.__code__):
        for n in code.co_names:
            names.add(n)
            obj = glb.get(n)
            if obj is None:
                continue
            for attr in ("__name__", "__module__", "__package__"):
                v = getattr(obj, attr, None)
                if isinstance(v, str):
                    names.update(v.split("."))
            if isinstance(obj, types.FunctionType) and obj.__module__ == func.__module__:
                names |= used_names(obj, seen)
    for cell in getattr(func, "__closure__", None) or ():
        try:
            obj = cell.cell_contents
        except ValueError:
            continue
        if isinstance(obj, types.FunctionType):
            names |= used_names(obj, seen)
    return names


def _emit(path, record):
    line = json.dumps(record, allow_nan=True) + "\n"
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600)
    try:
        os.write(fd, line.encode())
    finally:
        os.close(fd)


def _short(text, n=200):
    text = str(text).splitlines()[0] if str(text) else ""
    return text[:n]


def evaluate_raw(name, func, args=(), kwargs=None):
    """Call the student's function on one case; return the raw record (no verdict).

    ``{"name", "key", "fn", "used", "value"}`` or with ``"error"`` instead of ``"value"`` when the
    function is missing, raised (SystemExit included) or returned something not plain.
    """
    kwargs = dict(kwargs or {})
    rec = {"name": str(name), "key": input_key(args, kwargs)}
    if not callable(func):
        rec["error"] = f"{name} is not a function (got a {type(func).__name__})"
        return rec
    rec["fn"] = str(getattr(func, "__name__", ""))[:100]
    try:
        rec["used"] = sorted(used_names(func))[:500]
    except Exception:  # an exotic callable: the grader also scans the notebook's source
        rec["used"] = []
    try:
        value = func(*args, **kwargs)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - SystemExit from a student function fails the case
        msg = _short(exc)
        rec["error"] = f"raised {type(exc).__name__}" + (f": {msg}" if msg else "")
        return rec
    try:
        rec["value"] = to_plain(value)
    except NotPlainValue as exc:
        rec["error"] = f"returned something that is not plain numbers: {exc}"
    return rec


# ---- local mode (a student working on the exercise) -------------------------------------------------
_RESULTS: list = []


@functools.lru_cache(maxsize=4)
def _local_rules():
    """The repository's solutions/cases.py and reference.py when they are at hand (instructors)."""
    root = Path(os.environ.get("AUTOGRADER_SOLUTIONS", Path(__file__).resolve().parents[1] / "solutions"))
    if not (root / "cases.py").is_file() or not (root / "reference.py").is_file():
        return None, None
    from autograder.spec import load_module
    try:
        return load_module(root / "cases.py", "local_cases"), load_module(root / "reference.py", "local_ref")
    except Exception:
        return None, None


def _matches(value, expected, tol):
    """The contract's comparison (REFERENCE.md), for local mode when solutions/cases.py is absent."""
    if isinstance(expected, bool):
        return isinstance(value, bool) and value == expected
    if isinstance(expected, str):
        return isinstance(value, str) and value == expected
    if isinstance(expected, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            return False
        if isinstance(expected, int) and value != int(value):
            return False
        return math.isclose(value, expected, rel_tol=tol, abs_tol=tol)
    if isinstance(expected, list):
        return (isinstance(value, list) and len(value) == len(expected)
                and all(_matches(v, e, tol) for v, e in zip(value, expected)))
    if isinstance(expected, dict):
        return isinstance(value, dict) and all(k in value and _matches(value[k], e, tol) for k, e in expected.items())
    return False


def _select(value, select):
    if select is None:
        return value
    keys = [select] if isinstance(select, str) else list(select)
    if not isinstance(value, dict):
        raise NotPlainValue("expected a dict result")
    return {k: value[k] for k in keys if k in value}


def _local_verdict(part_id, name, rec, expected, tol, select, hint):
    if "error" in rec:
        return False, f"{name}: {rec['error']}"
    if rec.get("fn") != name:
        return False, f"expected a function named {name!r}"
    cases, reference = _local_rules()
    if cases is not None:
        table = getattr(cases, "FORBIDDEN", {}) or {}
        for key in ("*", name):
            rule = table.get(key)
            if rule and set(rec.get("used") or ()) & set(rule["names"]):
                return False, rule["hint"]
    try:
        value = _select(rec["value"], select)
        if expected is not None:
            wanted = _select(to_plain(expected), select)
        elif reference is not None and name in getattr(reference, "REFERENCE", {}):
            wanted = _select(to_plain(reference.REFERENCE[name](*rec["_args"], **rec["_kwargs"])), select)
        else:
            return None, "not checked here (the grader checks it)"
        rec["_wanted"] = wanted
        ok = _matches(value, wanted, tol)
    except NotPlainValue as exc:
        return False, f"{name} returned {exc}"
    return ok, ("" if ok else f"{name} returned {rec['value']!r}")


def check(part_id, name, func, args=(), kwargs=None, *, expected=None, tol=1e-6, points=1.0, select=None,
          hint=""):
    """Evaluate one case of part ``part_id``: ``func(*args, **kwargs)`` against the reference.

    Parameters
    ----------
    part_id : str
        ``"<assignment>/<part>"``, e.g. ``"ch02-nees/nees"``.
    name : str
        Contract name of the student's function (``"nees"``).
    func : callable
        The object the student bound to that name.
    args, kwargs
        The case's inputs.
    expected : optional
        The lesson's published figure (visible checks only); used in local mode only.
    tol : float
        Numbers match when ``math.isclose(v, e, rel_tol=tol, abs_tol=tol)``.
    points : float
        Points of this check (local ``part_score``; the grader takes them from ``cases.py``).
    select : None, str or list of str
        Compare only these entries of a dict result.
    hint : str
        The likely misconception and the section to reread; printed on failure.

    Returns
    -------
    bool or None: local verdict (None when it cannot be decided here, and always under the grader).
    Never raises and never writes to stderr.
    """
    kwargs = dict(kwargs or {})
    emit = os.environ.get("AUTOGRADER_EMIT")
    rec = evaluate_raw(name, func, args, kwargs)
    rec["part"] = str(part_id)
    if emit:
        try:
            _emit(emit, rec)
        except OSError as exc:
            print(f"could not record the check: {exc}", file=sys.stdout)
        return None
    rec["_args"], rec["_kwargs"] = args, kwargs
    ok, msg = _local_verdict(part_id, name, rec, expected, tol, select, hint)
    _RESULTS.append({"part": str(part_id), "points": float(points), "ok": ok, "visible": expected is not None,
                     "value": json.dumps(rec.get("value"), sort_keys=True),
                     "wanted": json.dumps(rec.get("_wanted"), sort_keys=True)})
    if ok is False:
        print(f"FAILED {part_id}: {msg}; {hint}")
    return ok


def part_score(part_id) -> float:
    """Points of the checks of ``part_id`` passed so far in this kernel (local mode; 0.0 under the grader).

    It is a test cell's last expression, so nbgrader would see partial credit; the authoritative score
    is the grader's own, decided outside the kernel.
    """
    if os.environ.get("AUTOGRADER_EMIT"):
        return 0.0
    mine = [r for r in _RESULTS if r["part"] == str(part_id)]
    score = float(sum(r["points"] for r in mine if r["ok"]))
    hidden = [r for r in mine if not r["visible"]]
    # the grader's two part rules (autograder.verdict): visible-only passes, one constant answer
    if score and hidden and not any(r["ok"] for r in hidden):
        return 0.0
    if (score < sum(r["points"] for r in mine) and len({r["wanted"] for r in mine}) > 1
            and len({r["value"] for r in mine}) == 1 and all(r["value"] != "null" for r in mine)):
        return 0.0
    return score
