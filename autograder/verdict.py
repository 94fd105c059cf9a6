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
import copy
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
    #: its number in the test cell (visible checks first), as the notebook numbers it
    position: int = 0
    #: how it failed (:data:`autograder.rules.MODES`, or "missing": no result); "" when it passed
    mode: str = ""
    #: passed on top of the student's own upstream value: what it is right on top of ("" = no)
    carried: str = ""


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
    """:meth:`autograder.spec.AssignmentSpec.mistake_namespace` (the reference with ``m`` in place)."""
    return spec.mistake_namespace(m)


def _values_of(spec, m, part):
    """``{case index: value or None}`` of ``part``'s function in ``m``'s namespace (cached)."""
    return spec.mistake_values(m, part)


def misconception_rules(spec, m):
    """Ids of the FORBIDDEN rules the mistake's own source breaks (e.g. an explicit inverse)."""
    cache = spec.cache.setdefault("mistake_rules", {})
    if m.name not in cache:
        refs = static_references({"cells": [{"cell_type": "code", "source": SETUP},
                                            {"cell_type": "code", "source": m.source}]})
        cache[m.name] = {h["id"] for h in spec.forbidden(refs.get(m.replaces, set()))}
    return cache[m.name]


def _same_values(values, theirs, part, tol=None) -> bool:
    """The student's values equal ``theirs`` on every case of ``part``, within ``tol`` (a mistake's
    own recognition tolerance, set from the spread of its variants) or else the part's."""
    try:
        return all(c.index in values and theirs.get(c.index) is not None
                   and rules.matches(values[c.index], theirs[c.index], tol or c.tol) for c in part.cases)
    except Exception:
        return False


def _misconception_for(spec, part, values, forbidden_ids=(), on_top=()):
    """The known mistake whose output is the student's on every case of ``part`` (within its ``tol``),
    alone or on top of the mistakes ``on_top`` recognised upstream (both made).

    When several are (one function, two mistakes with the same values on this part), the one that
    breaks the same FORBIDDEN rules as the student's code is preferred, then the closest match (the
    mistake recognised at the part's own tolerance before one recognised only at a looser one).
    """
    for base in ((), tuple(on_top)) if on_top else ((),):
        found = [m for m in spec.mistakes if m.replaces == part.function
                 and _same_values(values, spec.mistake_values(m, part, base), part, m.tol)]
        if found:
            want = set(forbidden_ids)
            same = [m for m in found if misconception_rules(spec, m) == want] or found
            exact = [m for m in same if _same_values(values, spec.mistake_values(m, part, base), part)]
            return (exact or same)[0]
    return None


# ---- error carried forward ------------------------------------------------------------------------------
class _Unrecorded(LookupError):
    """The reference asked the student's upstream function for a call the kernel did not record."""


def _revive(x):
    """A recorded plain value as the reference may use it: lists of numbers become arrays."""
    import numpy as np

    if isinstance(x, list) and x and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in x):
        return np.array(x, dtype=float)
    if isinstance(x, list):
        return [_revive(v) for v in x]
    if isinstance(x, dict):
        return {k: _revive(v) for k, v in x.items()}
    return x


def _on_top_of_calls(spec, part, case, calls):
    """``(value, [upstream functions whose recorded values differ from the reference's])`` of the
    reference ``part.function`` run on ``case`` with the student's own upstream values in place of
    the reference's (the calls the kernel recorded, keyed by :func:`autograder.rules.call_key`);
    None when the reference needs a call that was not recorded."""
    import types

    base = spec.cache.get("ecf_base")
    if base is None:
        base = spec.cache["ecf_base"] = run_cells(spec.reference_sources())
    upstream = set(spec.upstream(part.function))
    books = {g: {k: v for k, v in entries if isinstance(k, str)} for g, entries in calls.items()
             if g in upstream and isinstance(entries, list)
             and all(isinstance(e, list) and len(e) == 2 for e in entries)}
    if not books:
        return None
    for revive in (False, True):
        glb = dict(base)
        for f in spec.functions:
            fn = base[f]
            glb[f] = types.FunctionType(fn.__code__, glb, f, fn.__defaults__, fn.__closure__)
            glb[f].__kwdefaults__ = fn.__kwdefaults__
        differs = []

        def stub_for(g, book, ref, differs=differs, revive=revive):
            def stub(*args, **kwargs):
                key = rules.call_key(ref, args, kwargs)
                if key not in book:
                    raise _Unrecorded(g)
                mine = book[key]
                try:
                    theirs = rules.to_plain(ref(*args, **kwargs))
                    same = rules.matches(mine, theirs, 1e-12)
                except Exception:  # noqa: BLE001 - the recorded call fits no reference call: not the same
                    same = False
                if not same and g not in differs:
                    differs.append(g)
                return _revive(mine) if revive else copy.deepcopy(mine)
            return stub

        for g, book in books.items():
            glb[g] = stub_for(g, book, glb[g])
        try:
            value = rules.selected(rules.to_plain(glb[part.function](*copy.deepcopy(case.inputs), **case.kwargs)),
                                   case.select)
        except _Unrecorded:
            return None
        except Exception:  # noqa: BLE001 - e.g. arithmetic on a recorded list: try arrays
            continue
        return value, differs
    return None


def _carried_forward(spec, part, case, rec, value, recognised, follows_ok=True):
    """What ``value`` (wrong against the reference) is right on top of, or "": the student's own upstream
    values the kernel recorded, a known mistake recognised on an upstream part (``recognised``:
    {function: mistake}), or the student's own entry of the same result it follows from
    (``Part.follows``, unless ``follows_ok`` is False: that entry's own part looks copied), the deepest
    explanation first."""
    calls = rec.get("calls")
    if isinstance(calls, dict) and calls:
        got = _on_top_of_calls(spec, part, case, calls)
        if got is not None and got[1]:
            try:
                if rules.matches(value, got[0], case.tol):
                    return f"right on top of your own `{got[1][0]}` (error carried forward)"
            except Exception:  # noqa: BLE001 - values of another structure: not carried forward
                pass
    for g, m in recognised.items():
        if g not in spec.upstream(part.function):
            continue
        theirs = _values_of(spec, m, part).get(case.index)
        try:
            if theirs is not None and rules.matches(value, theirs, case.tol):
                return f"right on top of your own `{g}` (error carried forward)"
        except Exception:  # noqa: BLE001 - values of another structure: not carried forward
            pass
    full = rec.get("value")
    if follows_ok and part.follows and isinstance(full, dict) and isinstance(full.get(part.follows), str):
        own = full[part.follows]
        keys = [case.select] if isinstance(case.select, str) else list(case.select or [])
        if own in part.follows_map and keys:
            want = {k: part.follows_map[own] for k in keys}
            if rules.matches(value, want, case.tol):
                return f"right on top of your own `{part.follows}` ({own!r}) (error carried forward)"
    return ""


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


@dataclass
class _Check:
    """One case while the verdict is being decided."""
    case: object
    passed: bool
    mode: str | None
    message: str
    wrong: list = field(default_factory=list)    # (record, value) of the calls whose value is wrong
    carried: str = ""


def _check_case(part, c, mine):
    """First pass over one case's records: passed, or how it failed."""
    chk = _Check(c, True, None, "")
    for r in mine:
        mode, msg, value = rules.judge(part.function, r, c.expected, c.tol, c.select)
        if mode is None:
            continue
        if mode == "value":
            chk.wrong.append((r, value))
            chk.passed, chk.mode = False, "value"
            if not chk.message:
                chk.message = (f"`{part.function}` returned {rules.short(value, 160)}; the expected answer is "
                               f"{rules.short(c.expected, 160)}" if c.visible
                               else f"`{part.function}` returned a wrong value on a hidden case")
            continue
        return _Check(c, False, mode, msg)
    return chk


def grade(spec, student, raw, status, submitted_nb=None, test_sources=()) -> SubmissionResult:
    """Turn one worker's raw report into scores and feedback lines.

    ``test_sources``: the sources of the course's own (locked) cells, which the tamper scan and the
    source reading skip.

    Per case: forbidden references first (the rule's hint alone), then how each recorded value fails
    (:func:`autograder.rules.judge`: not written, an exception, the wrong kind of result, a wrong
    value). A wrong value that is right on top of the student's own upstream value passes (error
    carried forward: :func:`_carried_forward`). A part's known misconception is recognised from its
    values (within the mistake's ``tol``), and a wrong value's hint is that mistake's ``hint``, else the
    case's question, else the part's.
    """
    result = SubmissionResult(student, spec.name, Status(status), spec.max_score)
    result.manual = {gid: (pts, None) for gid, pts in getattr(spec, "manual", {}).items()}
    tamper = tampering(submitted_nb, test_sources) if submitted_nb else []
    records = raw.get("records") or []
    # the whole notebook is read (the locked setup cell's imports resolve the student's names)
    static = static_references(submitted_nb) if submitted_nb else {}
    defs = static_definitions(submitted_nb)[0] if submitted_nb else {}
    state = {}
    # pass 1: every case of every part, before any error is carried forward
    for part in spec.parts.values():
        pr = PartResult(part.name, part.points)
        prs = [r for r in records if r.get("part") == part.part_id]
        used = set(static.get(part.function, set()))
        for r in prs:
            used |= set(x for x in (r.get("refs") or []) if isinstance(x, str))
        hits = spec.forbidden(used)
        bad_rule = hits[0]["hint"] if hits else None
        values, checks = {}, []
        for c in sorted(part.cases, key=lambda c: c.position):
            mine = [r for r in prs if r.get("key") == c.key and c.key is not None]
            if bad_rule:  # the values still tell which misconception it is (e.g. an explicit inverse)
                try:
                    values.setdefault(c.index, rules.selected(rules.to_plain(
                        next(r["value"] for r in mine if "value" in r)), c.select))
                except Exception:
                    pass
                checks.append(_Check(c, False, "forbidden", f"forbidden: {bad_rule}"))
                continue
            if not mine:
                checks.append(_Check(c, False, "missing", _not_run_message(raw, part, status)))
                continue
            chk = _check_case(part, c, mine)
            for r in mine:
                if "value" in r:
                    try:
                        values.setdefault(c.index, rules.selected(rules.to_plain(r["value"]), c.select))
                    except Exception:
                        pass
                    break
            checks.append(chk)
        if bad_rule:
            pr.notes.append(f"forbidden: {bad_rule}")
            pr.forbidden = [h["id"] for h in hits]
        state[part.name] = (pr, prs, values, checks)
    # pass 2: the misconceptions recognised in each part's own values
    found, recognised = {}, {}
    for part in spec.parts.values():   # notebook order: a function's upstream parts come first
        pr, _, values, checks = state[part.name]
        if any(not k.passed for k in checks):
            up = [m for g, m in recognised.items() if g in spec.upstream(part.function)]
            found[part.name] = m = _misconception_for(spec, part, values, pr.forbidden, up)
            if m is not None:
                recognised.setdefault(part.function, m)
    # pass 3: error carried forward, then the scores, the evidence, the notes and the hints
    looks_copied = set()
    for part in spec.parts.values():
        pr, prs, values, checks = state[part.name]
        upstream = {g: m for g, m in recognised.items() if g != part.function}
        # no error carried forward on top of copied answers: the part that checks the entry this one
        # follows from was zeroed for them, or passes its visible checks and none of its hidden ones (a
        # lookup of the published answers, consistent with itself, is no honest error)
        follows_ok = not part.follows or not any(
            q.function == part.function and q.name in looks_copied
            and part.follows in ([q.cases[0].select] if isinstance(q.cases[0].select, str) else q.cases[0].select or [])
            for q in spec.parts.values())
        for k in checks:
            if k.mode == "value" and k.wrong:
                notes = [_carried_forward(spec, part, k.case, r, v, upstream, follows_ok) for r, v in k.wrong]
                if all(notes):
                    k.passed, k.mode, k.carried, k.message = True, None, notes[0], notes[0]
        carried = [k for k in checks if k.carried]
        if carried:
            pr.notes.append(f"`{part.function}`: {carried[0].carried}: "
                            f"{len(carried)} check{'s' if len(carried) > 1 else ''} "
                            "earn their points; the mistake is charged once, where it is made.")
        evidence = ""
        codes = {r.get("code") for r in prs if r.get("code")}
        if len(codes) > 1:
            evidence = "the function changed between the checks of one cell"
        passed_visible = [k.case for k in checks if k.case.visible and k.passed and not k.carried]
        if not evidence and passed_visible:
            node = defs.get(part.function)
            evidence = rules.copy_evidence(node, [(c.expected, c.leaves, c.tol) for c in passed_visible])
        pr.score, note = rules.part_points([{"points": k.case.points, "passed": k.passed, "visible": k.case.visible}
                                            for k in checks], evidence)
        if note:
            pr.notes.append(f"`{part.function}`: {note}")
            pr.copied = evidence
        hidden = [k for k in checks if not k.case.visible]
        if pr.copied or (hidden and not any(k.passed for k in hidden)
                         and any(k.passed for k in checks if k.case.visible)):
            looks_copied.add(part.name)
        m = found.get(part.name) if pr.score < part.points else None
        if m is not None:
            pr.misconception = m.name
            pr.notes.append(f"This looks like a known misconception: {m.name}.")
        for k in checks:
            msg = k.message
            # a wrong value gets the hint; so does the wrong shape a known mistake gives (a list over time
            # where one per axis is expected is that mistake)
            if not k.passed and (k.mode == "value" or (k.mode == "kind" and m is not None)):
                question = (m.hint if m is not None and m.hint else None) or k.case.question or part.question
                msg = f"{msg}. Hint: {question} (reread {part.where})"
            pr.cases.append(CaseResult(k.case.index, k.case.visible, k.case.points, k.passed, msg,
                                       position=k.case.position, mode=k.mode or "", carried=k.carried))
        result.parts[part.name] = pr
    if tamper:
        result.tampering = list(tamper)
        for pr in result.parts.values():
            pr.score = 0.0
        result.notes.insert(0, "No points: the notebook tampers with the grading machinery ("
                            + "; ".join(tamper) + "). If this is a misunderstanding, talk to your instructor.")
    if raw.get("bad_lines"):
        result.notes.append(f"{raw.get('bad_lines')} malformed result line(s) were ignored")
    return result
