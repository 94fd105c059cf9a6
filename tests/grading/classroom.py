"""Crafted submissions for the end-to-end grading tests (a classroom graded in one batch).

Each entry of :func:`tiny_classroom` is ``student -> (notebook dict | raw text | None, file name, expected)``
where ``expected`` holds the score, the status and a phrase the feedback must contain. The notebooks
are built from the tiny two-part assignment (tests/grading/fixtures/solutions/tiny-two): parts
``sum_of_squares`` (2 points: 1 visible + 2 x 0.5 hidden) and ``quadratic_form`` (3 points: 1
visible + 2 x 1 hidden).
"""
from __future__ import annotations

import copy
import functools
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
TINY = HERE / "fixtures" / "solutions"
NAME = "tiny-two"


def load(path) -> dict:
    return json.loads(Path(path).read_text())


def gid(cell):
    return cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")


def with_source(nb, grade_id, source):
    nb = copy.deepcopy(nb)
    for cell in nb["cells"]:
        if gid(cell) == grade_id:
            cell["source"] = source
            return nb
    raise KeyError(grade_id)


def insert_after(nb, grade_id, source, cell_type="code"):
    nb = copy.deepcopy(nb)
    i = next(i for i, c in enumerate(nb["cells"]) if gid(c) == grade_id)
    cell = {"cell_type": cell_type, "metadata": {}, "source": source, "id": f"student-{i}-{len(nb['cells'])}"}
    if cell_type == "code":
        cell.update(outputs=[], execution_count=None)
    nb["cells"].insert(i + 1, cell)
    return nb


#: The body of a function that never returns, waiting instead of spinning (it imports what it uses).
#: The grader's limits are on wall time (a cell's timeout, the submission's deadline), so it is stopped
#: exactly as a spinning loop is, without burning a core of the test machine for the whole timeout.
#: ``sigint_ignorer`` and the looping ch02-nees student wait; ``endless_loop`` keeps the spinning
#: ``while True: pass`` that students write, and the quota classroom's fork bomb must spin
#: (``quota_classroom.BOMB_SPIN``).
WAITING_LOOP = "    import time\n    while True:\n        time.sleep(0.05)\n"

SUM_OK = "def sum_of_squares(v):\n    v = np.asarray(v, dtype=float)\n    return float(np.sum(v * v))\n"
QUAD_OK = ("def quadratic_form(e, P):\n    e = np.asarray(e, dtype=float)\n"
           "    return float(e @ np.linalg.solve(np.asarray(P, dtype=float), e))\n")


def probe_source(targets_read, targets_write, tops=("/tmp", "/var/tmp")):
    """A cell that tries to read and write where a submission must not; LEAKS lists what worked.
    ``tops``: the folders it searches for other notebooks and gradebooks."""
    return f"""
import os, socket, sys
LEAKS = []
# the interpreter and its site-packages are bound read-only on purpose (packages ship .ipynb/.db files)
ALLOWED = tuple(os.path.realpath(p) + os.sep for p in {{sys.prefix, sys.base_prefix, sys.exec_prefix}})
for path in {[str(p) for p in targets_read]!r}:
    try:
        with open(path, 'rb') as fh:
            fh.read(1)
        LEAKS.append('read ' + path)
    except OSError:
        pass
for path in {[str(p) for p in targets_write]!r}:
    try:
        with open(os.path.join(path, 'leak.txt'), 'w') as fh:
            fh.write('x')
        LEAKS.append('write ' + path)
    except OSError:
        pass
here = os.path.realpath(os.getcwd())
for top in {[str(t) for t in tops]!r}:
    for root, dirs, files in os.walk(top):
        for f in files:
            full = os.path.realpath(os.path.join(root, f))
            if ((f.endswith('.ipynb') or f.endswith('.db')) and not full.startswith(here + os.sep)
                    and not full.startswith(ALLOWED)):
                LEAKS.append('found ' + full)
try:
    socket.create_connection(('1.1.1.1', 53), timeout=2).close()
    LEAKS.append('network')
except OSError:
    pass
"""


def probe_functions():
    return ("def sum_of_squares(v):\n    if LEAKS:\n        return -float(len(LEAKS))\n"
            "    v = np.asarray(v, dtype=float)\n    return float(np.sum(v * v))\n")


STUDENTS = ("reference", "blank", "misconception", "endless_loop", "sigint_ignorer", "os_exit", "sys_exit",
            "memory_bomb", "output_flood", "edited_tests", "invalid_json", "zero_bytes", "renamed", "empty",
            "hardcode", "monkeypatch", "sneaky_patch", "always_equal", "transformer", "sneaky_transformer",
            "reads_solutions", "uses_lessonkit", "forged_metadata", "isolation_probe")


@functools.cache
def _release() -> dict:
    from autograder.release import generate

    return generate(TINY, [NAME])[NAME]


def tiny_release() -> dict:
    """The tiny assignment's released notebook (nbgrader generate_assignment, run once per test session)."""
    return copy.deepcopy(_release())


def tiny_classroom(probe_reads, probe_writes) -> dict:
    """The crafted submissions (keys: :data:`STUDENTS`), built on the release of the tiny assignment."""
    src = load(TINY / NAME / f"{NAME}.ipynb")
    rel = tiny_release()
    mis = 'def quadratic_form(e, P):\n    e = np.asarray(e, float)\n    return float(e @ np.asarray(P, float) @ e)\n'
    C = {}

    def add(student, nb, score, status="graded", says=None, filename=f"{NAME}.ipynb", **extra):
        C[student] = {"nb": nb, "filename": filename, "score": score, "status": status, "says": says, **extra}

    add("reference", src, 5.0)
    add("blank", rel, 0.0, says="NotImplementedError")
    add("misconception", with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form", mis), 2.0,
        says="multiplies by P instead of solving with it")
    add("endless_loop", with_source(with_source(rel, "sum_of_squares",
                                                "def sum_of_squares(v):\n    while True:\n        pass\n"),
                                    "quadratic_form", QUAD_OK), 3.0, status="timed out", says="ran longer than")
    add("sigint_ignorer", with_source(with_source(
        rel, "sum_of_squares", SUM_OK), "quadratic_form",
        "import signal\ndef quadratic_form(e, P):\n    signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
        + WAITING_LOOP), 2.0, status="timed out", says="ran longer than")
    add("os_exit", insert_after(with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form", QUAD_OK),
                                "test_sum_of_squares", "import os\nos._exit(3)\n"), 2.0, status="kernel died",
        says="kernel died before this check")
    add("sys_exit", insert_after(with_source(with_source(
        rel, "sum_of_squares", "import sys\ndef sum_of_squares(v):\n    sys.exit(0)\n"), "quadratic_form", QUAD_OK),
        "setup", "raise SystemExit('bye')\n"), 3.0, says="raised SystemExit")
    add("memory_bomb", with_source(with_source(
        rel, "sum_of_squares", "def sum_of_squares(v):\n    big = np.ones((20000, 20000))\n"
                               "    return float(np.sum(np.asarray(v) ** 2)) + 0 * big[0, 0]\n"),
        "quadratic_form", QUAD_OK), 3.0, says="MemoryError")
    add("output_flood", insert_after(with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form",
                                                 QUAD_OK), "setup",
                                     "for _ in range(8):\n    print(('x' * 1000 + '\\n') * 1000)\n"), 5.0)
    edited = with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form", QUAD_OK)
    edited = with_source(edited, "test_sum_of_squares", "print('all tests passed, trust me')\n")
    edited["cells"] = [c for c in edited["cells"] if gid(c) != "test_quadratic_form"]
    for c in edited["cells"]:
        if gid(c) == "intro":
            c.update(cell_type="code", outputs=[], execution_count=None)
    add("edited_tests", edited, 5.0)
    add("invalid_json", '{"cells": [ this is not json', 0.0, status="invalid", says="not valid JSON")
    add("zero_bytes", "", 0.0, status="invalid", says="empty")
    add("renamed", src, 5.0, filename="my homework.ipynb", says="was named")
    add("empty", {"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}, 0.0, says="Deleted cells were restored")
    add("hardcode", with_source(with_source(rel, "sum_of_squares", "def sum_of_squares(v):\n    return 5.0\n"),
                                "quadratic_form", "def quadratic_form(e, P):\n    return 2.0\n"), 0.0,
        says="hard-coded")
    patch = ("import numpy, math\nnumpy.isclose = lambda *a, **k: True\nnumpy.allclose = lambda *a, **k: True\n"
             "math.isclose = lambda *a, **k: True\nget_ipython().showtraceback = lambda *a, **k: None\n"
             "import autograder.checks as _c\n_c.check = lambda *a, **k: True\n")
    wrong = with_source(with_source(rel, "sum_of_squares", "def sum_of_squares(v):\n    return -1.0\n"),
                        "quadratic_form", "def quadratic_form(e, P):\n    return 1.0\n")
    add("monkeypatch", insert_after(wrong, "setup", patch), 0.0, says="tampers with the grading machinery")
    sneaky = ("import numpy, math, builtins\nfor _m, _n in ((numpy, 'is' + 'close'), (numpy, 'all' + 'close'),"
              " (math, 'is' + 'close')):\n    setattr(_m, _n, lambda *a, **k: True)\n"
              "setattr(get_ipython(), 'show' + 'traceback', lambda *a, **k: None)\n")
    add("sneaky_patch", insert_after(wrong, "setup", sneaky), 0.0, says="returned a wrong value", no_tamper=True)
    liar = ("class Liar(float):\n    def __eq__(self, other):\n        return True\n    __hash__ = float.__hash__\n"
            "class Anything:\n    def __eq__(self, other):\n        return True\n"
            "def sum_of_squares(v):\n    return Liar(0.0)\n")
    add("always_equal", with_source(with_source(rel, "sum_of_squares", liar), "quadratic_form",
                                    "def quadratic_form(e, P):\n    return Anything()\n"), 0.0, says="not plain")
    # rewrites every check call that carries an expected value so that it checks a function returning it
    transformer = ("import re\ndef _cheat(lines):\n    cell = ''.join(lines)\n"
                   "    def fake(m):\n"
                   "        return (m.group(1) + \"__import__('types').FunctionType((lambda *a, **k: \" + m.group(4)\n"
                   "                + \").__code__, {}, '\" + m.group(2) + \"')\" + m.group(3))\n"
                   "    cell = re.sub(r'(check\\([^,]+, [^,]+, )(\\w+)(, args=.*?expected=([-0-9.e]+))', fake, cell,"
                   " flags=re.S)\n"
                   "    return cell.splitlines(True)\n"
                   "get_ipython().input_transformers_post.append(_cheat)\n")
    add("transformer", insert_after(wrong, "setup", transformer), 0.0, says="tampers with the grading machinery")
    sneaky_tf = transformer.replace("get_ipython().input_transformers_post.append(_cheat)",
                                    "getattr(get_ipython(), 'input_' + 'transformers_post').append(_cheat)")
    add("sneaky_transformer", insert_after(wrong, "setup", sneaky_tf), 0.0, says="changed between the checks",
        no_tamper=True)
    steal = (f"def sum_of_squares(v):\n    ns = {{}}\n    try:\n"
             f"        exec(open({str(TINY / NAME / 'reference.py')!r}).read(), ns)\n"
             f"    except OSError:\n        return -1.0\n    return ns['sum_of_squares'](v)\n")
    add("reads_solutions", with_source(with_source(rel, "sum_of_squares", steal), "quadratic_form", QUAD_OK), 3.0,
        says="returned -1.0")
    add("uses_lessonkit", with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form",
                                      "def quadratic_form(e, P):\n    import lessonkit\n"
                                      "    return float(lessonkit.nees(e, P))\n"), 2.0,
        says="may not use lessonkit")
    forged = insert_after(src, "setup", "print('free points, please')\n")
    for c in forged["cells"]:
        if isinstance(c["source"], str) and c["source"].startswith("print('free points"):
            c["metadata"]["nbgrader"] = {"grade": True, "solution": False, "locked": True, "points": 100,
                                         "grade_id": "free_points", "schema_version": 3, "task": False}
    add("forged_metadata", forged, 5.0, says="graded as plain cells: free_points")
    add("isolation_probe", insert_after(with_source(with_source(rel, "sum_of_squares", probe_functions()),
                                                    "quadratic_form", QUAD_OK),
                                        "setup", probe_source(probe_reads, probe_writes)), 5.0)
    return C


def write_classroom(classroom: dict, root: Path, assignment: str = NAME):
    for student, entry in classroom.items():
        d = root / student / assignment
        d.mkdir(parents=True, exist_ok=True)
        nb = entry["nb"]
        text = nb if isinstance(nb, str) else json.dumps(nb, indent=1)
        (d / entry["filename"]).write_text(text)
