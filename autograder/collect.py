"""Steps 1 and 2 of grading: collect the submissions (a folder or an LMS zip) and check each notebook.

1. **Collect**: nbgrader's layout ``SUBMISSIONS/<student>/<assignment>/<assignment>.ipynb`` or an LMS
   zip whose file names follow nbgrader's ZipCollect convention (``--zip-regexp``).
2. **Validate** each notebook in the grader's process (size, JSON, nbformat); a broken one is
   ``invalid``. Deleted nbgrader cells are put back from the release, forged grade cells become plain.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

MAX_NOTEBOOK_BYTES = 20 * 1024 ** 2
#: nbgrader's documented ZipCollect example, widened to file names with dashes and dots
ZIP_REGEXP = r".*_(?P<student_id>\w+)_attempt_(?P<timestamp>[0-9\-]+)_(?P<file_id>[\w\-.]+)"
#: Canvas "Download Submissions": ``<sortable name>[_late]_<user id>_<submission id>_<file name>``
CANVAS_ZIP_REGEXP = r"(?P<name>[^_/]+)(?:_late|_LATE)?_(?P<student_id>\d+)_(?P<submission_id>\d+)_(?P<file_id>[^/]+)"
#: Moodle "Download all submissions": ``<Full name>_<participant id>_assignsubmission_file_[/]<file name>``
MOODLE_ZIP_REGEXP = (r"(?:.*/)?(?P<name>[^/]+?)_(?P<student_id>\d+)_assignsubmission_file_/?"
                     r"(?P<file_id>[^/]+)")
#: tried in this order when ``--zip-regexp`` is left at its default
KNOWN_ZIP_REGEXPS = {"nbgrader": ZIP_REGEXP, "canvas": CANVAS_ZIP_REGEXP, "moodle": MOODLE_ZIP_REGEXP}
_SAFE_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.@\-]{0,99}$")


@dataclass
class Submission:
    student: str
    path: Path | None
    problem: str | None = None   # set: the submission is invalid, and this says why
    note: str | None = None      # set: graded, with this remark (e.g. renamed notebook)
    lms: dict | None = None      # from an LMS zip: the file name's groups (name, student_id, ...) and "lms"


def collect_dir(root: Path, assignment: str) -> list:
    subs = []
    for sdir in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        student = sdir.name
        if not _SAFE_ID.match(student):
            print(f"autograder: skipping folder {student!r}: not a usable student id "
                  "(letters, digits, _ . @ - only)", file=sys.stderr)
            continue
        adir = sdir / assignment
        expected = adir / f"{assignment}.ipynb"
        if expected.is_file():
            subs.append(Submission(student, expected))
            continue
        others = sorted(adir.glob("*.ipynb")) if adir.is_dir() else []
        others = [o for o in others if not o.name.startswith(".")]
        if len(others) == 1:
            subs.append(Submission(student, others[0],
                                   note=f"your notebook was named {others[0].name!r}; it was graded as "
                                        f"{assignment}.ipynb (please keep the name next time)"))
        elif others:
            subs.append(Submission(student, None, problem=f"several notebooks and none named {assignment}.ipynb: "
                                   + ", ".join(o.name for o in others)))
        else:
            subs.append(Submission(student, None, problem=f"no notebook found in {student}/{assignment}/"))
    return subs


def match_zip_name(filename: str, regexp: str = ZIP_REGEXP):
    """``(lms, groups)`` for a file name in an LMS zip, or None.

    ``regexp`` is tried on the base name, then on the whole path (Moodle puts the id in a folder
    name); left at the default, the Canvas and Moodle patterns are tried too, and ``lms`` says which
    matched ("custom" for a user's own pattern)."""
    base = os.path.basename(filename)
    patterns = KNOWN_ZIP_REGEXPS.items() if regexp == ZIP_REGEXP else [("custom", regexp)]
    for lms, pattern in patterns:
        for name in (base, filename):
            m = re.fullmatch(pattern, name) or (re.match(pattern, name) if lms in ("nbgrader", "custom") else None)
            if m and m.groupdict().get("student_id") and _SAFE_ID.match(m.group("student_id")):
                return lms, m.groupdict()
    return None


def collect_zip(zpath: Path, assignment: str, dest: Path, regexp: str = ZIP_REGEXP) -> list:
    """Extract the notebooks of an LMS zip (latest attempt per student) into ``dest``."""
    latest = {}
    with zipfile.ZipFile(zpath) as zf:
        for info in zf.infolist():
            base = os.path.basename(info.filename)
            if info.is_dir() or not base.endswith(".ipynb"):
                continue
            found = match_zip_name(info.filename, regexp)
            if found is None:
                print(f"autograder: skipping {info.filename!r} in the zip: its name does not match "
                      f"--zip-regexp {regexp!r}" + (" (nor Canvas's or Moodle's names)" if regexp == ZIP_REGEXP else ""),
                      file=sys.stderr)
                continue
            gd = dict(found[1], lms=found[0])
            key = gd["student_id"]
            stamp = gd.get("timestamp") or ""
            if key not in latest or stamp > latest[key][0]:
                latest[key] = (stamp, info, gd.get("file_id") or base, gd)
        subs = []
        for student in sorted(latest):
            stamp, info, file_id, gd = latest[student]
            if info.file_size > MAX_NOTEBOOK_BYTES:
                subs.append(Submission(student, None, problem="notebook larger than 20 MB", lms=gd))
                continue
            out = dest / student / assignment / f"{assignment}.ipynb"
            out.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, open(out, "wb") as dst:
                shutil.copyfileobj(src, dst, length=1 << 20)
            stem = file_id[:-6] if file_id.endswith(".ipynb") else file_id
            note = None if stem == assignment else (f"your notebook was named {file_id!r}; it was graded as "
                                                    f"{assignment}.ipynb")
            subs.append(Submission(student, out, note=note, lms=gd))
    return subs


def validate(sub: Submission, dest: Path, release_nb: dict | None = None) -> dict | None:
    """Check one notebook; on success write a clean copy to ``dest`` and return the notebook dict.

    With ``release_nb``, deleted nbgrader cells are restored first (:func:`restore_missing_cells`).
    """
    import nbformat

    if sub.problem:
        return None
    try:
        size = sub.path.stat().st_size
        if size > MAX_NOTEBOOK_BYTES:
            sub.problem = f"the notebook is larger than {MAX_NOTEBOOK_BYTES // 2**20} MB"
            return None
        text = sub.path.read_text(encoding="utf-8")
        if not text.strip():
            sub.problem = "the notebook file is empty (0 bytes of JSON)"
            return None
        json.loads(text)
    except UnicodeDecodeError:
        sub.problem = "the notebook is not UTF-8 text"
        return None
    except ValueError as exc:
        sub.problem = f"the notebook is not valid JSON ({str(exc)[:80]})"
        return None
    try:
        nb = nbformat.reads(text, as_version=4)
        nbformat.validate(nb)
    except Exception as exc:  # nbformat raises several kinds
        sub.problem = f"the file is not a valid Jupyter notebook ({type(exc).__name__})"
        return None
    submitted = json.loads(nbformat.writes(nb))
    if release_nb is not None:
        repaired, restored, dropped = restore_missing_cells(submitted, release_nb)
        notes = [sub.note] if sub.note else []
        if restored:
            notes.append("Deleted cells were restored before grading: " + ", ".join(restored) + ".")
        if dropped:
            notes.append("Cells with grading metadata the assignment does not have were graded as plain "
                         "cells: " + ", ".join(dropped) + ".")
        if restored or dropped:
            sub.note = " ".join(notes)
            nb = nbformat.from_dict(repaired)
    dest.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, dest)
    return submitted


def _gid(cell):
    return (cell.get("metadata", {}).get("nbgrader") or {}).get("grade_id")


def restore_missing_cells(nb: dict, release_nb: dict):
    """Put back every nbgrader cell of the release that the submission deleted.

    Returns ``(notebook, restored grade ids, grade ids of forged cells made plain)``.

    A deleted solution cell comes back as the release's stub, a deleted test or locked cell as the
    release's (nbgrader then overwrites test and locked cells with the source, hidden tests included).
    Each comes back after the nearest earlier release cell still present. (nbgrader's own
    ``add_missing_cells`` fails with a KeyError when neighbouring cells are missing too.) Cells with
    nbgrader metadata the release does not know (forged grade cells) lose that metadata.
    """
    known = {_gid(c) for c in release_nb.get("cells", []) if _gid(c)}
    cells, dropped = [], []
    for c in nb.get("cells", []):
        meta = c.get("metadata", {})
        nbg = meta.get("nbgrader")
        if nbg is not None and (not isinstance(nbg, dict) or _gid(c) not in known):
            # an nbgrader cell the course does not have (forged or pasted): it becomes a plain cell
            dropped.append(str(nbg.get("grade_id") if isinstance(nbg, dict) else "?"))
            c = dict(c, metadata={k: v for k, v in meta.items() if k != "nbgrader"})
        cells.append(c)
    present = {_gid(c) for c in cells if _gid(c)}
    restored = []
    anchor = -1  # index in ``cells`` after which the next restored cell goes
    for rcell in release_nb.get("cells", []):
        g = _gid(rcell)
        if g is None:
            continue
        if g in present:
            anchor = next(i for i, c in enumerate(cells) if _gid(c) == g)
            continue
        cells.insert(anchor + 1, json.loads(json.dumps(rcell)))
        anchor += 1
        restored.append(g)
    nb = dict(nb, cells=cells)
    return nb, restored, dropped
