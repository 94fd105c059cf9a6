"""Verdicts, decided in the grader's process from data: what the kernel emitted vs. the reference.

For every case of ``cases.py`` the grader looks for the values the kernel emitted for that part with
the same input digest. A case passes when there is at least one such value and *every* one of them
matches the reference value (``cases.normalize`` / ``selected`` / ``matches``), the function has the
contract name, and neither the kernel's report nor the grader's own reading of the submitted source
shows a forbidden name (``cases.FORBIDDEN``). A part scores the points of its passing cases, except

* a part whose visible checks pass but whose hidden checks all fail scores 0: passing only the
  lesson's published examples is what copying the published answers looks like, in any disguise;
* a function returning one and the same value for inputs whose answers differ is a hard-coded
  answer and scores 0 for that part;
* a notebook whose own code targets the grading machinery (see :data:`TAMPER_PATTERNS`) scores 0.
"""
from __future__ import annotations

import ast
import json
import math
from dataclasses import dataclass, field

import numpy as np

STATUSES = ("graded", "kernel died", "timed out", "invalid")


@dataclass
class CaseResult:
    index: int
    visible: bool
    points: float
    passed: bool
    message: str = ""


@dataclass
class PartResult:
    name: str
    points: float
    score: float = 0.0
    cases: list = field(default_factory=list)
    notes: list = field(default_factory=list)


@dataclass
class SubmissionResult:
    student: str
    assignment: str
    status: str
    max_score: float
    parts: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def score(self) -> float:
        return round(float(sum(p.score for p in self.parts.values())), 6)

    def to_json(self):
        return {"student": self.student, "assignment": self.assignment, "status": self.status,
                "score": self.score, "max_score": self.max_score, "notes": self.notes,
                "parts": {k: {"score": p.score, "points": p.points, "notes": p.notes,
                              "cases": [c.__dict__ for c in p.cases]} for k, p in self.parts.items()}}


# ---- the grader's own reading of the submitted source ------------------------------------------------
def static_names(notebook: dict) -> dict:
    """``{function name: names its code uses}`` from the submitted notebook's code, read with ``ast``.

    Follows module-level aliases (``import lessonkit as lk``, ``from numpy.linalg import inv as I``),
    string constants that mention lessonkit, and module-level helper functions, recursively. The last
    definition of a name wins (as when the notebook runs top to bottom).
    """
    defs, aliases = {}, {}
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        src = cell.get("source", "")
        src = "".join(src) if isinstance(src, list) else str(src)
        src = "\n".join(line for line in src.splitlines() if not line.lstrip().startswith(("%", "!")))
        try:
            tree = ast.parse(src)
        except (SyntaxError, ValueError):
            continue
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                defs[node.name] = node
            elif isinstance(node, ast.Import):
                for a in node.names:
                    aliases[a.asname or a.name.split(".")[0]] = set(a.name.split("."))
            elif isinstance(node, ast.ImportFrom):
                for a in node.names:
                    aliases[a.asname or a.name] = set((node.module or "").split(".")) | {a.name}

    def direct(fn):
        names = set()
        for node in ast.walk(fn):
            if isinstance(node, ast.Name):
                names.add(node.id)
            elif isinstance(node, ast.Attribute):
                names.add(node.attr)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] + ([node.module] if getattr(node, "module", None) else [])
                for m in mods:
                    names.update(m.split("."))
            elif isinstance(node, ast.Constant) and isinstance(node.value, str) and "lessonkit" in node.value:
                names.add("lessonkit")
        return names

    out = {}
    for name in defs:
        seen, stack, names = set(), [name], set()
        while stack:
            n = stack.pop()
            if n in seen:
                continue
            seen.add(n)
            d = direct(defs[n])
            names |= d
            for m in d:
                names |= aliases.get(m, set())
                if m in defs and m not in seen:
                    stack.append(m)
        out[name] = names
    return out


#: code that has no business in an exercise: it targets the grading machinery (a heuristic: it can be
#: obfuscated, but then it can still only change emitted values, which must be correct to score)
TAMPER_PATTERNS = [
    (r"input_transformers|ast_transformers|input_transformer_manager", "rewrites later cells (IPython transformers)"),
    (r"events\s*\.\s*register", "hooks IPython's cell events"),
    (r"\bsys\s*\.\s*(settrace|setprofile)\b", "installs a tracer"),
    (r"AUTOGRADER_EMIT|records\.jsonl", "touches the grader's result file"),
    (r"\bchecks\s*\.\s*\w+\s*=(?!=)|\bcheck\s*=(?!=)|\bpart_score\s*=(?!=)", "replaces the grader's check functions"),
    (r"\b(np|numpy|math|testing)\s*\.\s*(isclose|allclose|array_equal|assert_\w+)\s*=(?!=)",
     "monkeypatches a comparison function"),
    (r"\bshowtraceback\s*=(?!=)|\bbuiltins\s*\.\s*\w+\s*=(?!=)|__builtins__\s*\[",
     "monkeypatches IPython or builtins"),
]


def tampering(notebook: dict, test_sources=()) -> list:
    """Descriptions of the grading-tampering patterns found in the submission's own code cells.

    Cells whose source equals one of ``test_sources`` (the course's test cells) are skipped.
    """
    import re

    found = []
    skip = set(test_sources)
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        src = cell.get("source", "")
        src = "".join(src) if isinstance(src, list) else str(src)
        if src in skip:
            continue
        for pattern, what in TAMPER_PATTERNS:
            if re.search(pattern, src) and what not in found:
                found.append(what)
    return found


# ---- misconceptions, evaluated in the grader's process ---------------------------------------------
def misconception_values(spec):
    """``{(misconception name, part, case index): plain value or None}`` for the replaced function."""
    import scipy.stats as stats

    cache = getattr(spec, "_mis_cache", None)
    if cache is not None:
        return cache
    cache = {}
    for m in spec.misconceptions:
        ns = {"np": np, "stats": stats, "math": math}
        ns.update({k: v for k, v in spec.reference.items()})
        try:
            exec(compile(m["source"], f"<misconception {m['name']}>", "exec"), ns)  # course data, trusted
            fn = ns[m["replaces"]]
        except Exception:
            continue
        for part in spec.parts.values():
            if part.function != m["replaces"]:
                continue
            for c in part.cases:
                try:
                    v = spec.cases_mod.selected(spec.cases_mod.normalize(fn(*c.args, **c.kwargs)), c.select)
                except Exception:
                    v = None
                cache[(m["name"], part.name, c.index)] = v
    spec._mis_cache = cache
    return cache


def _misconception_for(spec, part, values):
    """Name of the misconception whose output equals the student's on every case of ``part``."""
    table = misconception_values(spec)
    for m in spec.misconceptions:
        if m["replaces"] != part.function:
            continue
        ok = True
        for c in part.cases:
            mv = table.get((m["name"], part.name, c.index))
            if mv is None or c.index not in values:
                ok = False
                break
            try:
                ok = spec.cases_mod.matches(values[c.index], mv, c.tol)
            except Exception:
                ok = False
            if not ok:
                break
        if ok:
            return m
    return None


# ---- the verdict ------------------------------------------------------------------------------------
def _not_run_message(raw, part, status):
    if status == "kernel died":
        return "not run: the kernel died before this check"
    if status == "timed out" and raw.get("whole_timeout"):
        return "not run: the submission ran out of time"
    errs = (raw.get("cell_errors") or {}).get(part.grade_id)
    if errs:
        ename = errs[-1][0]
        if ename == "CellTimeoutError" or ename == "KeyboardInterrupt":
            return "not run: the test cell ran out of time (an endless loop?)"
        return f"not run: the test cell stopped with {ename} (is `{part.function}` defined and named so?)"
    return f"not run: no result was recorded (is `{part.function}` defined and named so?)"


def grade(spec, student, raw, status, submitted_nb=None, test_sources=()) -> SubmissionResult:
    """Turn one worker's raw report into scores and feedback lines."""
    result = SubmissionResult(student, spec.name, status, spec.max_score)
    tamper = tampering(submitted_nb, test_sources) if submitted_nb else []
    records = raw.get("records") or []
    static = static_names(submitted_nb) if submitted_nb else {}
    cm = spec.cases_mod
    for part in spec.parts.values():
        pr = PartResult(part.name, part.points)
        rules = spec.forbidden_rules(part.function)
        bad_rule = None
        prs = [r for r in records if r.get("part") == part.part_id]
        used = set(static.get(part.function, set()))
        for r in prs:
            used |= set(x for x in (r.get("used") or []) if isinstance(x, str))
        for names, hint in rules:
            if used & names:
                bad_rule = hint
                break
        values = {}
        for c in part.cases:
            mine = [r for r in prs if r.get("key") == c.key and c.key is not None]
            if bad_rule:
                pr.cases.append(CaseResult(c.index, c.visible, c.points, False, f"forbidden: {bad_rule}"))
                continue
            if not mine:
                pr.cases.append(CaseResult(c.index, c.visible, c.points, False, _not_run_message(raw, part, status)))
                continue
            ok, msg = True, ""
            for r in mine:
                if "error" in r:
                    err = r["error"]
                    ok, msg = False, (err if err.startswith(part.function) else f"`{part.function}` {err}")
                    break
                if r.get("fn") != part.function:
                    ok, msg = False, f"expected a function named `{part.function}`, got `{r.get('fn')}`"
                    break
                try:
                    value = cm.selected(cm.normalize(r["value"]), c.select)
                    good = bool(cm.matches(value, c.expected, c.tol))
                except Exception as exc:  # not plain data / wrong structure
                    good, value = False, None
                    msg = f"`{part.function}` returned the wrong kind of result ({type(exc).__name__})"
                values.setdefault(c.index, value)
                if not good:
                    ok = False
                    if not msg:
                        shown = json.dumps(r["value"])[:160]
                        msg = (f"`{part.function}` returned {shown}" if c.visible
                               else f"`{part.function}` returned a wrong value on a hidden case")
                    break
            if not ok:
                msg = f"{msg}. Hint: {c.hint}" if c.hint else msg
            pr.cases.append(CaseResult(c.index, c.visible, c.points, ok, msg))
        pr.score = float(sum(cr.points for cr in pr.cases if cr.passed))
        if bad_rule:
            pr.notes.append(f"forbidden: {bad_rule}")
        # a constant answer for inputs whose answers differ is a hard-coded answer: no points
        distinct_expected = {json.dumps(c.expected, sort_keys=True) for c in part.cases}
        returned = [values.get(c.index) for c in part.cases]
        if (pr.score < part.points and len(distinct_expected) > 1 and all(v is not None for v in returned)
                and len({json.dumps(v, sort_keys=True) for v in returned}) == 1):
            pr.score = 0.0
            pr.notes.append(f"`{part.function}` returned the same value for every input: a hard-coded answer "
                            "earns no points; compute it from the arguments")
        hidden = [cr for cr in pr.cases if not cr.visible]
        if pr.score > 0 and hidden and not any(cr.passed for cr in hidden):
            pr.score = 0.0
            pr.notes.append(f"`{part.function}` passes only the visible examples and none of the hidden checks, "
                            "so no points: the published answers are not enough, the function has to compute them")
        if pr.score < part.points:
            m = _misconception_for(spec, part, values)
            if m is not None:
                pr.notes.append(f"This looks like a known misconception: {m['name']}.")
        pr.score = round(pr.score, 6)
        result.parts[part.name] = pr
    if tamper:
        for pr in result.parts.values():
            pr.score = 0.0
        result.notes.insert(0, "No points: the notebook tampers with the grading machinery ("
                            + "; ".join(tamper) + "). If this is a misunderstanding, talk to your instructor.")
    if raw.get("bad_lines"):
        result.notes.append(f"{raw['bad_lines']} malformed result line(s) were ignored")
    return result
