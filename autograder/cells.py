"""The code cells the exercise notebooks are made of: the locked helper cell and the test cells.

The helper cell carries the source of :mod:`autograder.rules` and :mod:`autograder.checks` (one
rulebook, copied verbatim at build time, zlib-compressed and base64-encoded so the cell is eight lines;
``tests/grading`` checks the copies are current) and the hints table (compressed the same way, so
that a student meets a hint after a failed check, not before trying).
It defines only ``check`` and ``part_score`` in the notebook; everything else lives in a private
module object, so a student's helper named ``matches`` cannot break the checks.
"""
from __future__ import annotations

import base64
import inspect
import json
import zlib

from autograder import checks, rules

HELPER_ID = "course_checks"
_IMPORT = "from autograder.rules import ("


def kernel_source() -> str:
    """rules.py followed by checks.py without its import of rules (one module's worth of code)."""
    src = inspect.getsource(checks)
    start = src.index(_IMPORT)
    end = src.index(")", start) + 1
    return inspect.getsource(rules) + "\n\n# ---- autograder/checks.py ----\n" + src[:start] + src[end:]


def _pack(text: str) -> str:
    return base64.b64encode(zlib.compress(text.encode(), 9)).decode()


def encode_hints(hints: dict) -> str:
    """The hints table as compressed, base64-encoded JSON (:func:`autograder.checks.set_hints`)."""
    return _pack(json.dumps(hints, sort_keys=True))


def helper_cell(hints: dict) -> str:
    """Source of the locked helper cell: the rulebook and checks as a private module (compressed, so
    the cell is a few lines even when a student expands it), plus the hints."""
    return (
        "# Course checks: defines check() and part_score() for the test cells below. Locked, generated from\n"
        "# the course's autograder/rules.py and checks.py (compressed here); needs only numpy. Run it first.\n"
        "import base64 as _b64, types as _types, zlib as _zlib\n"
        "_course = _types.ModuleType('course_checks')\n"
        f"exec(compile(_zlib.decompress(_b64.b64decode('{_pack(kernel_source())}')).decode(), "
        "'course_checks.py', 'exec'), _course.__dict__)\n"
        f"_course.set_hints('{encode_hints(hints)}')\n"
        "check = _course.check\n"
        "part_score = _course.part_score\n"
    )


def check_call(part, case, *, with_expected: bool) -> str:
    """One ``check(...)`` line of a test cell (no hint: hints live in the helper cell)."""
    head = f'check("{part.part_id}", "{part.function}", {part.function}, args=({case.args},)'
    kw = []
    if case.kwargs:
        kw.append(f"kwargs={case.kwargs!r}")
    if with_expected:
        kw.append(f"expected={case.published!r}")
    kw.append(f"tol={case.tol!r}")
    kw.append(f"points={case.points!r}")
    if case.select is not None:
        kw.append(f"select={case.select!r}")
    return head + ",\n      " + ", ".join(kw) + ")"


def test_cell(part) -> str:
    """Source of a part's test cell (a loaded :class:`autograder.authoring.Part`): visible checks (the
    lesson's examples), then the hidden ones between nbgrader's markers (no expected values there: only
    the grader knows them)."""
    n_visible = sum(c.visible for c in part.cases)
    lines = [f"# Part '{part.name}' ({part.points:g} points): {n_visible} visible check(s); the grader adds hidden ones."]
    lines += [check_call(part, c, with_expected=True) for c in part.cases if c.visible]
    lines.append("### BEGIN HIDDEN TESTS")
    lines += [check_call(part, c, with_expected=False) for c in part.cases if not c.visible]
    lines.append("### END HIDDEN TESTS")
    lines.append(f'part_score("{part.part_id}")')
    return "\n".join(lines)
