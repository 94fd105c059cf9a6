"""Verdicts, decided in the grader's process from data: what the kernel emitted vs. the reference.

For every case of the assignment's ``cases.py`` the grader looks for the values the kernel emitted for
that part with the same input digest. A case passes when there is at least one such value and *every* one of them
matches the reference value (:func:`autograder.rules.matches`), the function has the contract name,
and neither the kernel's report nor the grader's own reading of the submitted source shows a
reference the rulebook forbids (:data:`autograder.rules.FORBIDDEN`). A part scores the points of its
passing cases (:func:`autograder.rules.part_points`): a wrong method keeps what it earned, and only
evidence of copied answers (the published values written in the function's source, a lookup on the
visible inputs, a function that changed between the checks of one cell) zeroes a part whose only
passes are visible checks. A notebook whose own code targets the grading machinery (see
:data:`TAMPER_PATTERNS`) scores 0.
"""
from __future__ import annotations

import ast
import json
from dataclasses import dataclass, field

from autograder import rules
from autograder.authoring import SETUP, run_cells
from autograder.records import Status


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
    #: machine-readable (the class report counts them): the known misconception whose values the
    #: student's function reproduced (its name in the assignment's ``mistakes.py``), the FORBIDDEN rule
    #: ids it broke
    misconception: str | None = None
    forbidden: list = field(default_factory=list)
    copied: str = ""          # evidence of copied answers that zeroed the part ("" = none)


@dataclass
class SubmissionResult:
    student: str
    assignment: str
    status: Status
    max_score: float
    parts: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    #: manually graded answers: grade_id -> (points, score entered in the gradebook or None = pending)
    manual: dict = field(default_factory=dict)
    seconds: float | None = None     # wall clock of this submission's grading run (None: not run)
    tampering: list = field(default_factory=list)   # what the tamper scan found (every part then scores 0)

    @property
    def score(self) -> float:
        entered = sum(s for _, s in self.manual.values() if s is not None)
        return round(float(sum(p.score for p in self.parts.values()) + entered), 6)

    @property
    def pending(self) -> float:
        """Points of the written answers nobody has graded yet."""
        return round(float(sum(pts for pts, s in self.manual.values() if s is None)), 6)

    def to_json(self):
        return {"student": self.student, "assignment": self.assignment, "status": str(self.status),
                "score": self.score, "max_score": self.max_score, "pending": self.pending,
                "manual": {k: {"points": v[0], "score": v[1]} for k, v in self.manual.items()},
                "notes": self.notes, "seconds": self.seconds, "tampering": list(self.tampering),
                "parts": {k: {"score": p.score, "points": p.points, "notes": p.notes,
                              "misconception": p.misconception, "forbidden": list(p.forbidden),
                              "copied": p.copied,
                              "cases": [c.__dict__ for c in p.cases]} for k, p in self.parts.items()}}


# ---- the grader's own reading of the submitted source ------------------------------------------------
def _code_cells(notebook, skip=()):
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        src = cell.get("source", "")
        src = "".join(src) if isinstance(src, list) else str(src)
        if src in skip:
            continue
        yield "\n".join(line for line in src.splitlines() if not line.lstrip().startswith(("%", "!")))


def static_definitions(notebook: dict, skip=()):
    """``(defs, resolve)``: the notebook's top-level functions (the last definition of a name wins, as
    when it runs top to bottom) and a resolver of global names through its module-level imports and
    ``name = module.attr`` assignments (the same resolver shape the kernel uses at run time)."""
    defs, aliases = {}, {}
    for src in _code_cells(notebook, skip):
        try:
            tree = ast.parse(src)
        except (SyntaxError, ValueError):
            continue
        aliases.update(rules.import_aliases(tree.body))
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                defs[node.name] = node
                aliases.pop(node.name, None)
            elif isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
                chain = rules._chain(node.value)
                if chain and chain[0] in aliases:
                    aliases[node.targets[0].id] = ".".join([aliases[chain[0]]] + chain[1:])

    def resolve(name):
        if name in defs:
            return ("helper", name)
        if name in aliases:
            return ("path", aliases[name])
        return None

    return defs, resolve


def static_references(notebook: dict, skip=()) -> dict:
    """``{function name: module paths its code (and its helpers') refers to}``, read with ``ast``."""
    defs, resolve = static_definitions(notebook, skip)
    out = {}
    for name in defs:
        seen, stack, paths = set(), [name], set()
        while stack:
            n = stack.pop()
            if n in seen or n not in defs:
                continue
            seen.add(n)
            p, helpers = rules.references(defs[n], resolve)
            paths |= p
            stack += list(helpers)
        out[name] = paths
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
def mistake_namespace(spec, m):
    """The namespace of a notebook holding the reference solution with mistake ``m`` in place of the
    function it replaces (:func:`autograder.authoring.run_cells`: the setup cell, the reference
    functions in notebook order, then ``m``'s source), built once per mistake. Later functions that call
    the replaced one see the mistake, as in a notebook run top to bottom."""
    spaces = spec.cache.setdefault("mistake_ns", {})
    if m.name not in spaces:
        spaces[m.name] = run_cells(spec.reference_sources() + [m.source])  # course data: fails loudly
    return spaces[m.name]


def _values_of(spec, m, part):
    """``{case index: value or None}`` of ``part``'s function in ``m``'s namespace (cached)."""
    table = spec.cache.setdefault("mistake_values", {})
    key = (m.name, part.name)
    if key not in table:
        table[key] = _case_values(mistake_namespace(spec, m)[part.function], part)
    return table[key]


def _case_values(fn, part) -> dict:
    """``{case index: plain, selected value or None (it raised)}`` of ``fn`` on ``part``'s cases."""
    out = {}
    for c in part.cases:
        try:
            out[c.index] = rules.selected(rules.to_plain(fn(*c.inputs, **c.kwargs)), c.select)
        except Exception:
            out[c.index] = None
    return out


def misconception_rules(spec, m):
    """Ids of the FORBIDDEN rules the mistake's own source breaks (e.g. an explicit inverse)."""
    cache = spec.cache.setdefault("mistake_rules", {})
    if m.name not in cache:
        refs = static_references({"cells": [{"cell_type": "code", "source": SETUP},
                                            {"cell_type": "code", "source": m.source}]})
        cache[m.name] = {h["id"] for h in spec.forbidden(refs.get(m.replaces, set()))}
    return cache[m.name]


def _same_values(values, theirs, part) -> bool:
    """The student's values equal ``theirs`` on every case of ``part`` (within the part's tolerance)."""
    try:
        return all(c.index in values and theirs.get(c.index) is not None
                   and rules.matches(values[c.index], theirs[c.index], c.tol) for c in part.cases)
    except Exception:
        return False


def _misconception_for(spec, part, values, forbidden_ids=()):
    """The known mistake whose output equals the student's on every case of ``part``.

    When several do (one function, two mistakes with the same values on this part), the one that
    breaks the same FORBIDDEN rules as the student's code is preferred.
    """
    found = [m for m in spec.mistakes if m.replaces == part.function
             and _same_values(values, _values_of(spec, m, part), part)]
    if not found:
        return None
    want = set(forbidden_ids)
    same = [m for m in found if misconception_rules(spec, m) == want]
    return (same or found)[0]


def _attribute_upstream(spec, parts, values_by_part):
    """Put a part's loss down to a mistake already named on the part whose function it calls.

    A mistake's ``loses`` lists the later parts that lose with it (their function calls the wrong one).
    When the student's values on such a part are exactly what the reference would return on top of
    that mistake, one mistake upstream explains them, even where they also coincide with a look-alike
    mistake of the part's own (a boolean part easily does): the student is told where to look, not that
    they made a second mistake. Values that match only the part's own mistake (both made) keep it.
    """
    by_name = {m.name: m for m in spec.mistakes}
    for pname, pr in parts.items():
        part = spec.parts[pname]
        values = values_by_part.get(pname, {})
        if pr.score >= pr.points or pr.forbidden or pr.copied or not values:
            continue
        for qname, qr in parts.items():
            m = by_name.get(qr.misconception) if qname != pname else None
            if (m is None or m.replaces != spec.parts[qname].function            # named on its home part
                    or m.replaces == part.function or pname not in m.loses):
                continue
            if not _same_values(values, _values_of(spec, m, part), part):
                continue
            if pr.misconception != m.name:
                pr.misconception = m.name
                pr.notes = [n for n in pr.notes if not n.startswith("This looks like a known misconception")]
                pr.notes.append(f"This follows from the mistake found in part '{qname}': {m.name}.")
            break


# ---- the verdict ------------------------------------------------------------------------------------
def _not_run_message(raw, part, status):
    if status == Status.KERNEL_DIED:
        return "not run: the kernel died before this check"
    if status == Status.TIMED_OUT and raw.get("whole_timeout"):
        return "not run: the submission ran out of time"
    errs = (raw.get("cell_errors") or {}).get(part.grade_id)
    if errs:
        ename = errs[-1][0]
        if ename == "CellTimeoutError" or ename == "KeyboardInterrupt":
            return "not run: the test cell ran out of time (an endless loop?)"
        return f"not run: the test cell stopped with {ename} (is `{part.function}` defined and named so?)"
    return f"not run: no result was recorded (is `{part.function}` defined and named so?)"


def grade(spec, student, raw, status, submitted_nb=None, test_sources=()) -> SubmissionResult:
    """Turn one worker's raw report into scores and feedback lines.

    ``test_sources``: the sources of the course's own (locked) cells, which the tamper scan and the
    source reading skip.
    """
    result = SubmissionResult(student, spec.name, Status(status), spec.max_score)
    result.manual = {gid: (pts, None) for gid, pts in getattr(spec, "manual", {}).items()}
    tamper = tampering(submitted_nb, test_sources) if submitted_nb else []
    records = raw.get("records") or []
    # the whole notebook is read (the locked setup cell's imports resolve the student's names)
    static = static_references(submitted_nb) if submitted_nb else {}
    defs = static_definitions(submitted_nb)[0] if submitted_nb else {}
    values_by_part = {}
    for part in spec.parts.values():
        pr = PartResult(part.name, part.points)
        prs = [r for r in records if r.get("part") == part.part_id]
        used = set(static.get(part.function, set()))
        for r in prs:
            used |= set(x for x in (r.get("refs") or []) if isinstance(x, str))
        hits = spec.forbidden(used)
        bad_rule = hits[0]["hint"] if hits else None
        values = {}
        for c in part.cases:
            mine = [r for r in prs if r.get("key") == c.key and c.key is not None]
            if bad_rule:  # the values still tell which misconception it is (e.g. an explicit inverse)
                try:
                    values.setdefault(c.index, rules.selected(rules.to_plain(
                        next(r["value"] for r in mine if "value" in r)), c.select))
                except Exception:
                    pass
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
                    value = rules.selected(rules.to_plain(r["value"]), c.select)
                    good = bool(rules.matches(value, c.expected, c.tol))
                except Exception as exc:  # not plain data / wrong structure
                    good, value = False, None
                    msg = f"`{part.function}` returned the wrong kind of result ({type(exc).__name__})"
                values.setdefault(c.index, value)
                if not good:
                    ok = False
                    if not msg:
                        shown = json.dumps(r["value"])[:160]
                        msg = (f"`{part.function}` returned {shown}; the expected answer is "
                               f"{json.dumps(c.expected)[:160]}" if c.visible
                               else f"`{part.function}` returned a wrong value on a hidden case")
                    break
            if not ok:
                msg = f"{msg}. Hint: {c.hint}" if c.hint else msg
            pr.cases.append(CaseResult(c.index, c.visible, c.points, ok, msg))
        if bad_rule:
            pr.notes.append(f"forbidden: {bad_rule}")
            pr.forbidden = [h["id"] for h in hits]
        # evidence of copied answers: only then does a part that passes just its visible checks score 0
        evidence = ""
        codes = {r.get("code") for r in prs if r.get("code")}
        if len(codes) > 1:
            evidence = "the function changed between the checks of one cell"
        passed_visible = [c for c, cr in zip(part.cases, pr.cases) if c.visible and cr.passed]
        if not evidence and passed_visible:
            node = defs.get(part.function)
            evidence = rules.copy_evidence(node, [(c.expected, c.leaves, c.tol) for c in passed_visible])
        pr.score, note = rules.part_points([{"points": cr.points, "passed": cr.passed, "visible": cr.visible}
                                            for cr in pr.cases], evidence)
        if note:
            pr.notes.append(f"`{part.function}`: {note}")
            pr.copied = evidence
        if pr.score < part.points:
            m = _misconception_for(spec, part, values, pr.forbidden)
            if m is not None:
                pr.misconception = m.name
                pr.notes.append(f"This looks like a known misconception: {m.name}.")
        result.parts[part.name] = pr
        values_by_part[part.name] = values
    _attribute_upstream(spec, result.parts, values_by_part)
    if tamper:
        result.tampering = list(tamper)
        for pr in result.parts.values():
            pr.score = 0.0
        result.notes.insert(0, "No points: the notebook tampers with the grading machinery ("
                            + "; ".join(tamper) + "). If this is a misunderstanding, talk to your instructor.")
    if raw.get("bad_lines"):
        result.notes.append(f"{raw.get('bad_lines')} malformed result line(s) were ignored")
    return result
