"""The grading rulebook: what a value is, when it matches, what a graded function may not use, and
how a part's checks add up. One module, used by every side:

* the student's kernel: every exercise notebook carries this file's source in its locked helper cell
  (generated, see :mod:`autograder.cells`), so the checks run with only numpy in any Jupyter;
* the grader's own process (:mod:`autograder.verdict`), which decides every verdict outside the kernel;
* the solutions' loader (:mod:`autograder.spec`) and the tests.

Standard library + numpy only, and no import of the rest of ``autograder`` (it must run on its own).
"""
import ast
import hashlib
import inspect
import json
import math

import numpy as np

#: most scalars one value may hold (keeps the emit file small)
MAX_ELEMENTS = 100_000
#: longest string a value may hold
MAX_STRING = 10_000
#: deepest nesting of lists / dicts
MAX_DEPTH = 8


class NotPlainValue(TypeError):
    """A value that is not built from numbers, bools, strings, arrays, sequences and dicts."""


def numeric_leaves(x):
    """Every number (not bool) in a plain value, depth first: what the copy-evidence rule compares."""
    if isinstance(x, bool):
        return []
    if isinstance(x, (int, float)):
        return [float(x)]
    if isinstance(x, list):
        return [v for e in x for v in numeric_leaves(e)]
    if isinstance(x, dict):
        return [v for e in x.values() for v in numeric_leaves(e)]
    return []


def to_plain(value, _budget=None, _depth=0, allow_none=False):
    """Convert a result to plain JSON data, refusing anything that could fake equality.

    Accepted: ``bool``, ``int``, ``float``, ``str`` (exact types, so a float subclass whose ``__eq__``
    lies is refused), numpy bool / integer / floating / ``str_`` scalars, real ``ndarray`` (0-d ones
    become scalars), ``list`` and ``tuple`` including namedtuples (-> list), ``dict`` (OrderedDict,
    defaultdict too) with ``str`` or integer keys (-> str keys, so ``{1: x}`` and ``{"1": x}`` are the
    same result). Containers are read item by item, never compared, so their methods cannot lie. Complex numbers,
    None, sets and other objects raise :class:`NotPlainValue`.

    >>> to_plain((np.float64(1.5), np.array([[1, 2]]), {10: np.str_("ok")}))
    [1.5, [[1, 2]], {'10': 'ok'}]
    """
    budget = [MAX_ELEMENTS] if _budget is None else _budget
    if value is None and allow_none:  # inputs only (``align=None``); a result of None is refused
        return None
    if _depth > MAX_DEPTH:
        raise NotPlainValue("nested too deeply")
    kind = type(value)
    if kind in (bool, np.bool_):
        return _count(budget, bool(value))
    if kind is int or (isinstance(value, np.integer) and kind.__module__ == "numpy"):
        return _count(budget, int(value))
    if kind is float or (isinstance(value, np.floating) and kind.__module__ == "numpy"):
        return _count(budget, float(value))
    if kind is str or kind is np.str_:
        if len(value) > MAX_STRING:
            raise NotPlainValue(f"a string longer than {MAX_STRING} characters")
        return _count(budget, str(value))
    if kind is np.ndarray:
        if value.dtype.kind not in "biuf":
            raise NotPlainValue(f"an array of dtype {value.dtype}, not real numbers")
        budget[0] -= value.size
        if budget[0] < 0:
            raise NotPlainValue(f"more than {MAX_ELEMENTS} numbers")
        return value.tolist()
    if isinstance(value, (list, tuple)):  # subclasses too (namedtuples): only the items are read
        items = tuple.__iter__(value) if isinstance(value, tuple) else list.__iter__(value)
        return [to_plain(v, budget, _depth + 1, allow_none) for v in items]
    if isinstance(value, dict):  # OrderedDict, defaultdict: only the items are read
        out = {}
        for k, v in dict.items(value):
            if type(k) is str or type(k) is np.str_:
                key = str(k)
            elif type(k) is int or (isinstance(k, np.integer) and type(k).__module__ == "numpy"):
                key = str(int(k))
            else:
                raise NotPlainValue(f"a dict key of type {type(k).__name__}, not str or int")
            out[key] = to_plain(v, budget, _depth + 1, allow_none)
        return out
    raise NotPlainValue(f"a {kind.__name__} is not a number, bool, string, array, list or dict")


def _count(budget, v):
    budget[0] -= 1
    if budget[0] < 0:
        raise NotPlainValue(f"more than {MAX_ELEMENTS} numbers")
    return v


def input_key(args, kwargs):
    """Digest identifying a case by its inputs: sha256 of the canonical JSON of ``[args, kwargs]``.

    The grader computes the same digest from the cases to pair each emitted value with its case.
    None when the inputs are not plain data.
    """
    try:
        plain = to_plain([list(args), dict(kwargs or {})], allow_none=True)
    except NotPlainValue:
        return None
    text = json.dumps(plain, sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def matches(value, expected, tol):
    """True when plain ``value`` matches plain ``expected`` (both from :func:`to_plain`).

    bool: equal bools (a number is not a bool); str: equal strings; number: finite and
    ``math.isclose(v, e, rel_tol=tol, abs_tol=tol)`` (an int expected also needs an integer value);
    list: same length, elementwise; dict: every key of ``expected`` present and matching (extra keys
    are ignored).
    """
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
                and all(matches(v, e, tol) for v, e in zip(value, expected)))
    if isinstance(expected, dict):
        return isinstance(value, dict) and all(k in value and matches(value[k], e, tol) for k, e in expected.items())
    raise NotPlainValue(f"unsupported expected value {expected!r}")


def selected(value, select):
    """A case's ``select`` applied to a plain result: None -> all; key -> {key: v}; keys -> sub-dict."""
    if select is None:
        return value
    keys = [select] if isinstance(select, str) else list(select)
    if not isinstance(value, dict):
        raise NotPlainValue("expected a dict result")
    return {k: value[k] for k in keys if k in value}


def call_key(fn, args, kwargs):
    """Digest of one call of ``fn`` by its arguments' names (defaults filled in), so that
    ``f(1, 2)`` and ``f(1, b=2)`` are the same call: how the kernel records the student's upstream
    values and how the grader looks them up (error carried forward). None when not plain data."""
    try:
        bound = inspect.signature(fn).bind(*args, **dict(kwargs or {}))
        bound.apply_defaults()
        return input_key((), dict(bound.arguments))
    except (TypeError, ValueError):
        return input_key(args, kwargs)


# ---- failure modes: what went wrong with one check, in the same words in the kernel and the grader ----
#: how a check fails. Only a wrong ``value`` gets a hint about the method (a misconception's question);
#: a ``forbidden`` reference gets that rule's hint alone, ``todo`` (NotImplementedError) is told to
#: write the function, ``error`` what it raised, ``kind`` (wrong type or shape) what was expected,
#: ``name`` that the function is missing or misnamed.
MODES = ("forbidden", "todo", "error", "name", "kind", "value")


def describe(x) -> str:
    """A plain value's kind in a few words (what a wrong-kind message says the student returned)."""
    if isinstance(x, bool):
        return f"a bool ({x})"
    if isinstance(x, (int, float)):
        return f"a single number ({x:g})"
    if isinstance(x, str):
        return f"a string ({x[:30]!r})"
    if isinstance(x, list):
        if len(x) == 1 and isinstance(x[0], (int, float)) and not isinstance(x[0], bool):
            return "a list of 1 number (a shape-(1,) array?)"
        return f"a list or tuple of {len(x)} entr{'y' if len(x) == 1 else 'ies'}"
    if isinstance(x, dict):
        return "a dict with the keys " + ", ".join(sorted(x)) if x else "an empty dict"
    return f"a {type(x).__name__}"


def _expected_kind(e) -> str:
    if isinstance(e, bool):
        return "a bool (True or False)"
    if isinstance(e, int):
        return "a single whole number (an int)"
    if isinstance(e, float):
        return "a single number (a float)"
    if isinstance(e, str):
        return "a string (a word of the docstring's vocabulary)"
    if isinstance(e, list):
        return f"a tuple or list of {len(e)} entr{'y' if len(e) == 1 else 'ies'}"
    if isinstance(e, dict):
        return "a dict with the keys " + ", ".join(sorted(e))
    return "a plain value"


def kind_error(value, expected, where="") -> str:
    """Why plain ``value`` is not even the kind of thing ``expected`` is (a float where a list of two
    is expected, a shape-(1,) array where a float is, a list where a dict is, a missing key), or ""
    when only its values can differ."""
    at = f" for {where}" if where else ""
    if isinstance(expected, bool):
        ok = isinstance(value, bool)
    elif isinstance(expected, (int, float)):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif isinstance(expected, str):
        ok = isinstance(value, str)
    elif isinstance(expected, list):
        if not isinstance(value, list):
            return f"expected {_expected_kind(expected)}{at}, got {describe(value)}"
        if len(value) != len(expected):
            return f"expected {len(expected)} entr{'y' if len(expected) == 1 else 'ies'}{at}, got {len(value)}"
        for i, (v, e) in enumerate(zip(value, expected)):
            bad = kind_error(v, e, f"entry {i + 1}" + (f" of {where}" if where else ""))
            if bad:
                return bad
        return ""
    elif isinstance(expected, dict):
        if not isinstance(value, dict):
            return f"expected {_expected_kind(expected)}{at}, got {describe(value)}"
        missing = [k for k in expected if k not in value]
        if missing:
            return f"the result has no key {', '.join(repr(k) for k in missing)}{at}"
        for k, e in expected.items():
            bad = kind_error(value[k], e, repr(k))
            if bad:
                return bad
        return ""
    else:
        return ""
    return "" if ok else f"expected {_expected_kind(expected)}{at}, got {describe(value)}"


def judge(name, rec, expected, tol, select=None):
    """``(mode, message, value)`` of one recorded call of ``name`` (:data:`MODES`; mode None: it
    matches the plain, selected ``expected``). ``value`` is the selected plain value (None when there
    is none); a ``value`` failure's message is left to the caller (the kernel shows both values, the
    grader only for visible checks)."""
    if "error" in rec:
        err = str(rec["error"])
        if "NotImplementedError" in err:
            return ("todo", f"`{name}` is not written yet (it raises NotImplementedError): write its body "
                            "in place of `raise NotImplementedError()`", None)
        if err.startswith("returned something that is not plain"):
            return "kind", f"`{name}` {err}", None
        if not err.startswith("raised"):
            return "name", err.replace(f"{name} is", f"`{name}` is", 1), None
        return "error", f"`{name}` {err} (call it on a visible example to see the traceback)", None
    if rec.get("fn") != name:
        return "name", f"expected a function named `{name}`, got `{rec.get('fn')}`", None
    value = rec.get("value")
    if select is not None and not isinstance(value, dict):
        want = _expected_kind(expected) if isinstance(expected, dict) else "a dict"
        return "kind", f"`{name}` returned the wrong kind of result: expected {want}, got {describe(value)}", None
    try:
        value = selected(value, select)
        bad = kind_error(value, expected)
        ok = not bad and matches(value, expected, tol)
    except Exception as exc:  # noqa: BLE001 - a malformed record
        return "kind", f"`{name}` returned the wrong kind of result ({type(exc).__name__})", None
    if bad:
        return "kind", f"`{name}` returned the wrong kind of result: {bad}", value
    return (None, "", value) if ok else ("value", "", value)


def short(value, n=120) -> str:
    """A plain value as Python writes it, cut to ``n`` characters (what a visible check's message shows)."""
    text = repr(value)
    return text if len(text) <= n else text[:n - 3] + "..."


# ---- what a graded function may not use ---------------------------------------------------------------
#: The same rules in every assignment. A rule matches a *reference* to a module path (an attribute
#: chain such as ``np.linalg.inv`` or a name imported from a module), never a variable's name.
FORBIDDEN = [
    {"id": "lessonkit", "prefix": ["lessonkit"], "suffix": [],
     "hint": "graded functions may not use lessonkit: the exercise is to build what the library does "
             "(numpy and scipy are fine)"},
    {"id": "inverse", "prefix": [], "suffix": ["linalg.inv", "linalg.pinv"],
     "hint": "no explicit inverse (np.linalg.inv / scipy.linalg.inv / pinv): solve the linear system "
             "instead (np.linalg.solve or a Cholesky factor) - reread Chapter 2, 'The statistic'"},
    {"id": "library-interval", "prefix": [], "suffix": ["proportion_confint", "binomtest"],
     "hint": "build the Wilson interval from its formula; statsmodels' proportion_confint and scipy's "
             "binomtest are for checking it, not for the answer - reread Chapter 7, 'The Wilson interval'"},
]


def rule_hits(paths):
    """The FORBIDDEN rules that any of the dotted ``paths`` breaks (in table order)."""
    hits = []
    for rule in FORBIDDEN:
        for p in paths:
            if any(p == q or p.startswith(q + ".") for q in rule["prefix"]) or any(
                    p == q or p.endswith("." + q) for q in rule["suffix"]):
                hits.append(rule)
                break
    return hits


def _chain(node):
    """``a.b.c`` of an Attribute/Name chain as ``["a", "b", "c"]``, or None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return parts[::-1]
    return None


def _locals(fn):
    """Names bound inside the function (arguments, assignments, loop targets, nested defs)."""
    out = set()
    a = fn.args
    for arg in a.posonlyargs + a.args + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x]:
        out.add(arg.arg)
    for node in ast.walk(fn):
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            out.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node is not fn:
            out.add(node.name)
        elif isinstance(node, ast.arg):
            out.add(node.arg)
    return out


def import_aliases(nodes):
    """``{name: dotted path}`` bound by the import statements among ``nodes``."""
    out = {}
    for node in nodes:
        if isinstance(node, ast.Import):
            for a in node.names:
                out[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            mod = ("." * node.level) + (node.module or "")
            for a in node.names:
                out[a.asname or a.name] = f"{mod}.{a.name}" if mod else a.name
    return out


def references(fn, resolve):
    """Dotted module paths that function ``fn`` (an ``ast.FunctionDef``) refers to, and the names of
    the global helper functions it calls.

    ``resolve(name)`` maps a global name to ``("path", dotted)`` (a module or a module's object),
    ``("helper", name)`` (a function of the notebook itself, to be read too) or None. Imports inside
    the function count as references; ``__import__("m")`` / ``importlib.import_module("m")`` too.
    Local variables never resolve, whatever their name (``inv = np.linalg.solve(P, e)`` is fine).
    """
    local = _locals(fn)
    inner = import_aliases([n for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom))])
    paths, helpers = set(inner.values()), set()
    for node in ast.walk(fn):
        if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                and isinstance(node.args[0].value, str):
            c = _chain(node.func)
            if c and c[-1] in ("__import__", "import_module"):
                paths.add(node.args[0].value)
        if not isinstance(node, (ast.Attribute, ast.Name)):
            continue
        c = _chain(node)
        if c is None:
            continue
        root = c[0]
        if root in inner:
            base = inner[root]
        elif root in local:
            continue
        else:
            r = resolve(root)
            if r is None:
                continue
            if r[0] == "helper":
                helpers.add(r[1])
                continue
            base = r[1]
        paths.add(".".join([base] + c[1:]))
    return paths, helpers


def function_node(source, name=None):
    """The first (or the named) top-level ``def`` of ``source``, or None."""
    try:
        tree = ast.parse(source)
    except (SyntaxError, ValueError):
        return None
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and (name is None or node.name == name):
            return node
    return None


# ---- evidence of copied answers ----------------------------------------------------------------------
#: small numbers that appear in honest code all the time; never evidence on their own
_COMMON = {0.0, 1.0, 2.0, 3.0, 4.0, 0.5, 10.0, 100.0, -1.0, 0.25, 0.95, 0.05, 0.975, 0.99, 0.01}


def _literals(fn):
    out = []
    for node in ast.walk(fn):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            out += [float(node.value), -float(node.value)]
    return out


def copy_evidence(fn, visible):
    """Why ``fn`` (an ``ast.FunctionDef``) looks like a table of the published answers, or "".

    ``visible`` is ``[(expected plain value, [plain input leaves], tol)]`` of the visible checks it
    passed. Evidence is (a) every numeric published answer it passed, other than everyday constants,
    written in its source as a literal, or (b) its source comparing an argument with a visible
    input's value (``if average == 0.4``). A wrong formula is never evidence.
    """
    if fn is None or not visible:
        return ""
    body = [n for n in getattr(fn, "body", []) if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
    const = body[0].value.value if len(body) == 1 and isinstance(body[0], ast.Return) \
        and isinstance(body[0].value, ast.Constant) else None
    if isinstance(const, (int, float)) and not isinstance(const, bool) and any(
            isinstance(exp, (int, float)) and not isinstance(exp, bool) and const == exp for exp, _, _ in visible):
        return f"it returns the published answer {const!r} whatever its arguments"
    lits = _literals(fn)
    answers = [v for exp, _, tol in visible for v in numeric_leaves(exp)]
    telling = [v for v in answers if v not in _COMMON]
    tols = max(t for _, _, t in visible)
    if telling and all(any(math.isclose(v, lit, rel_tol=max(tols, 1e-9), abs_tol=1e-12) for lit in lits)
                       for v in telling):
        shown = ", ".join(f"{v:g}" for v in telling[:4])
        return f"its source holds the published answer(s) {shown} as literals"
    inputs = {v for _, leaves, _ in visible for v in leaves if v not in _COMMON}
    for node in ast.walk(fn):
        if isinstance(node, ast.Compare) and any(isinstance(op, (ast.Eq, ast.NotEq, ast.In, ast.NotIn))
                                                 for op in node.ops):
            for side in [node.left] + list(node.comparators):
                for sub in ast.walk(side):
                    if isinstance(sub, ast.Constant) and isinstance(sub.value, (int, float)) \
                            and not isinstance(sub.value, bool) and float(sub.value) in inputs:
                        return f"its source tests whether an argument equals the lesson's input {sub.value!r}"
    return ""


# ---- how the checks of a part add up -------------------------------------------------------------------
def part_points(checks, evidence=""):
    """Score of one part from its checks ``[{"points", "passed", "visible"}]``; returns ``(score, note)``.

    The points of the passed checks, except that a part whose only passes are visible checks scores 0
    when there is ``evidence`` of copied answers (:func:`copy_evidence`) or of a function that changed
    between the checks of one cell. Without evidence, a wrong method keeps what it earned.
    """
    score = float(sum(c["points"] for c in checks if c["passed"]))
    hidden = [c for c in checks if not c["visible"]]
    visible_pass = any(c["passed"] for c in checks if c["visible"])
    if evidence and visible_pass and hidden and not any(c["passed"] for c in hidden):
        return 0.0, f"hard-coded answers earn no points: {evidence}; compute the result from the arguments"
    return round(score, 6), ""
