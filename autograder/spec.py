"""What the grader knows about an assignment, read from the solutions directory, never from the kernel.

The contract is solutions/REFERENCE.md. A solutions directory holds ``<name>/<name>.ipynb`` (nbgrader
source notebooks) and

``reference.py``      ``REFERENCE[function] -> callable`` (numpy/scipy reference implementations);
``cases.py``          ``CASES[assignment]``: one dict per check (part, function, args as source, kwargs,
                      points, tol, visible, select, hint), ``parts``, ``materialize`` (the comparison
                      and forbidden-name rules are :mod:`autograder.rules`, the same for every course);
``misconceptions.py`` ``MISCONCEPTIONS[assignment]``: wrong-but-plausible function sources (optional).

:func:`load_spec` imports these in the grader's own process and precomputes, for every case, its
inputs' digest (to pair it with what the kernel emitted) and its expected value.
"""
from __future__ import annotations

import hashlib
import json
import importlib.util
import sys
from dataclasses import dataclass, field
from pathlib import Path

from autograder import rules
from autograder.rules import input_key


@dataclass
class Case:
    index: int            # position among the part's checks, in notebook order
    part: str
    function: str
    args: tuple
    kwargs: dict
    points: float
    tol: float
    visible: bool
    select: object
    hint: str
    key: str | None       # digest of the inputs (autograder.rules.input_key)
    expected: object      # plain data, from the reference (after select)
    leaves: list = field(default_factory=list)   # the inputs' numbers (evidence of a lookup on them)


@dataclass
class Part:
    name: str             # e.g. "nees"
    part_id: str          # "<assignment>/<part>"
    grade_id: str         # nbgrader grade id of the test cell: "test_<part>"
    function: str
    points: float
    cases: list = field(default_factory=list)


@dataclass
class AssignmentSpec:
    name: str
    notebook: Path
    solutions_dir: Path
    parts: dict           # part name -> Part, in notebook order
    cases_mod: object
    reference: dict
    misconceptions: list
    manual: dict = field(default_factory=dict)   # grade_id -> points of the manually graded answers

    @property
    def auto_max_score(self) -> float:
        """Points of the autograded parts only."""
        return float(sum(p.points for p in self.parts.values()))

    @property
    def max_score(self) -> float:
        """Points of the autograded parts plus the manually graded answers."""
        return float(sum(p.points for p in self.parts.values()) + sum(self.manual.values()))

    @staticmethod
    def forbidden(paths):
        """The rulebook's FORBIDDEN rules that the referenced module ``paths`` break (the same for every
        function of every assignment)."""
        return rules.rule_hits(paths)

    def digest(self) -> str:
        """Fingerprint of the cases (tests compare it across processes)."""
        h = hashlib.sha256()
        for p in self.parts.values():
            for c in p.cases:
                h.update(f"{p.part_id}|{c.key}|{c.points}|{c.tol}".encode())
        return h.hexdigest()


def load_module(path: Path, tag: str):
    """Import the Python file ``path`` as a fresh module named ``_autograder_<tag>_<hash>``."""
    path = Path(path)
    name = f"_autograder_{tag}_{hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:10]}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def assignments(solutions_dir) -> list:
    """Names of the assignments in ``solutions_dir`` (folders holding a notebook of the same name)."""
    root = Path(solutions_dir)
    return sorted(p.name for p in root.iterdir() if p.is_dir() and (p / f"{p.name}.ipynb").is_file())


def load_spec(solutions_dir, assignment: str) -> AssignmentSpec:
    """Read ``assignment``'s parts, cases (with expected values), rules and misconceptions."""
    root = Path(solutions_dir).resolve()
    notebook = root / assignment / f"{assignment}.ipynb"
    if not notebook.is_file():
        raise ValueError(f"assignment: no source notebook {notebook}")
    cases_mod = load_module(root / "cases.py", "cases")
    ref_mod = load_module(root / "reference.py", "reference")
    reference = dict(ref_mod.REFERENCE)
    if assignment not in cases_mod.CASES:
        raise ValueError(f"assignment: {assignment!r} has no CASES entry in {root / 'cases.py'}")
    parts = {}
    for pname, function, points in cases_mod.parts(assignment):
        parts[pname] = Part(pname, f"{assignment}/{pname}", f"test_{pname}", function, float(points))
    for c in cases_mod.CASES[assignment]:
        part = parts[c["part"]]
        args, kwargs = cases_mod.materialize(c)
        ref = reference[c["function"]](*args, **kwargs)
        expected = rules.selected(rules.to_plain(ref), c.get("select"))
        part.cases.append(Case(
            index=len(part.cases), part=c["part"], function=c["function"], args=args, kwargs=kwargs,
            points=float(c["points"]), tol=float(c["tol"]), visible=bool(c["visible"]),
            select=c.get("select"), hint=c.get("hint", ""), key=input_key(args, kwargs), expected=expected,
            leaves=rules.numeric_leaves(rules.to_plain([list(args), kwargs], allow_none=True))))
    mis = []
    mis_path = root / "misconceptions.py"
    if mis_path.is_file():
        mis = list(getattr(load_module(mis_path, "misconceptions"), "MISCONCEPTIONS", {}).get(assignment, []))
    manual = {}
    for cell in json.loads(notebook.read_text()).get("cells", []):
        meta = cell.get("metadata", {}).get("nbgrader", {})
        if meta.get("grade") and meta.get("solution"):
            manual[meta["grade_id"]] = float(meta.get("points", 0))
    return AssignmentSpec(assignment, notebook, root, parts, cases_mod, reference, mis, manual)
