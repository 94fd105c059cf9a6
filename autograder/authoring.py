"""What an assignment's author writes in ``solutions/<assignment>/``: the records and the decorators.

``cases.py`` declares its parts and its checks::

    PARTS = [Part("nees", "nees", tol=1e-9, question="Does your NEES use P's off-diagonal terms?",
                  where=chapter(2, "The statistic"))]
    CASES = [Case("nees", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True, published=5.0),
             Case("nees", "np.array([1.0, 0.5, -0.2]), np.eye(3)", 1.0)]
    DATA = "PER_RUN_RMSE = {...}\\n"        # optional: the source of a locked data cell

``mistakes.py`` holds honest mistakes and ``alternatives.py`` legitimate solutions, as real functions
named after the contract function they replace::

    @wrong("explicit inverse", loses=["nees"])
    def nees(e, P): ...

    @legit("Cholesky solve")
    def nees(e, P): ...

The decorators register a :class:`Mistake` / :class:`Alternative` in the module's ``MISTAKES`` /
``ALTERNATIVES`` list (the function's source, decorator removed, is what a student would write in that
solution cell). The functions run in the notebook's namespace, :data:`SETUP` (the locked setup cell)
followed by the assignment's earlier functions: :func:`run_cells` is that namespace, for the grader,
the builder and the tests alike.
"""
from __future__ import annotations

import inspect
import itertools
import linecache
import math
import re
import textwrap
from dataclasses import dataclass, field

#: the notebook's locked setup cell: every graded function, mistake and alternative runs after it
SETUP = "import math\n\nimport numpy as np\nfrom scipy import stats"

#: what a part asks of the student (:class:`Part` ``kind``)
PART_KINDS = ("formula", "judgment")

_WHERE = re.compile(r"^Chapter \d+, '[^']+'$")


def chapter(n: int, title: str) -> str:
    """The book section a hint sends the student to: ``Chapter n, 'title'`` (tests check it exists)."""
    if not isinstance(n, int) or n < 0:
        raise ValueError(f"chapter: n must be a chapter number (int >= 0), got {n!r}")
    if not title or "'" in title:
        raise ValueError(f"chapter: title must be a section heading without quotes, got {title!r}")
    return f"Chapter {n}, '{title}'"


def _positive(name, value, what):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not value > 0 or not math.isfinite(value):
        raise ValueError(f"{what}: {name} must be a positive number, got {value!r}")


@dataclass(frozen=True)
class Part:
    """One graded part: the function it tests, its tolerance and the hint after a failed check.

    ``tol``: numbers match when ``math.isclose(v, e, rel_tol=tol, abs_tol=tol)``, set from the spread
    of the legitimate alternatives (every one deviates by at most a third of it: tested).
    ``question`` (ends with "?") and ``where`` (the section to reread) make the hint.
    ``kind``: ``"formula"`` (the part builds an instrument from a formula the chapter gives) or
    ``"judgment"`` (the student decides from data the notebook does not interpret for them: a mystery
    filter's campaign, a log whose metric they choose, a report whose red flags they find; its hidden
    checks use other data). Issue 22 asks that a third of every assignment's autograded points be
    judgment (tested).
    ``follows`` / ``follows_map`` (error carried forward inside one function): the part checks one
    entry of a dict result (its cases ``select`` it) that follows from another entry of the same result,
    ``follows`` (e.g. ``"diagnosis"``); ``follows_map`` maps each value of that entry to the value this
    part's entry must then have. A student whose own ``follows`` entry is wrong earns this part's
    points when its entry is right for the value they gave (the map must agree with the reference on
    every case: the loader checks it).
    The loader (:func:`autograder.spec.load_assignment`) fills ``assignment`` and ``cases``.
    """
    name: str
    function: str
    tol: float
    question: str
    where: str
    kind: str = "formula"
    follows: str | None = None
    follows_map: dict | None = None
    assignment: str = ""
    cases: tuple = ()

    def __post_init__(self):
        if self.kind not in PART_KINDS:
            raise ValueError(f"Part {self.name!r}: kind must be one of {PART_KINDS}, got {self.kind!r}")
        for key in ("name", "function"):
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(getattr(self, key))):
                raise ValueError(f"Part: {key} must be a Python identifier, got {getattr(self, key)!r}")
        _positive("tol", self.tol, f"Part {self.name!r}")
        if not str(self.question).rstrip().endswith("?"):
            raise ValueError(f"Part {self.name!r}: question must be a question (end with '?'), got {self.question!r}")
        if not self.where:
            raise ValueError(f"Part {self.name!r}: where must name the section to reread")
        if (self.follows is None) != (self.follows_map is None):
            raise ValueError(f"Part {self.name!r}: follows and follows_map go together")
        if self.follows is not None and (not isinstance(self.follows, str) or not isinstance(self.follows_map, dict)
                                         or not self.follows_map):
            raise ValueError(f"Part {self.name!r}: follows must be a key and follows_map a non-empty dict, "
                             f"got {self.follows!r}, {self.follows_map!r}")

    @property
    def part_id(self) -> str:
        return f"{self.assignment}/{self.name}"

    @property
    def grade_id(self) -> str:
        """nbgrader grade id of the part's test cell."""
        return f"test_{self.name}"

    @property
    def points(self) -> float:
        return float(sum(c.points for c in self.cases))

    @property
    def hint(self) -> str:
        return f"{self.question} (reread {self.where})"


@dataclass(frozen=True)
class Case:
    """One check of a part.

    ``args``: Python source of the positional arguments, evaluated with ``np`` and the assignment's
    ``DATA`` names in scope (so the grader rebuilds the inputs itself); ``kwargs``: plain literals.
    Visible checks (the lesson's worked example first) carry the ``published`` figure the notebook
    shows; hidden ones do not. ``select``: None, a key or a list of keys (compare those entries of a
    dict result). ``question``: asked when *this* check fails, instead of the part's.

    The loader fills the rest from the part and the reference: ``index`` (among the part's checks),
    ``position`` (its number in the test cell: the visible checks first, then the hidden ones, as the
    notebook and the feedback number them), ``function``, ``tol``, ``hint``, ``inputs`` (the evaluated args), ``key`` (their digest),
    ``expected`` (the reference's plain, selected value) and ``leaves`` (the inputs' numbers).
    """
    part: str
    args: str
    points: float
    kwargs: dict = field(default_factory=dict)
    visible: bool = False
    published: object = None
    select: object = None
    question: str | None = None
    # filled by the loader
    index: int = -1
    position: int = 0
    function: str = ""
    tol: float = 0.0
    hint: str = ""
    inputs: tuple = ()
    key: str | None = None
    expected: object = None
    leaves: tuple = ()

    def __post_init__(self):
        if not isinstance(self.args, str):
            raise ValueError(f"Case {self.part!r}: args must be Python source (a str), got {type(self.args).__name__}")
        _positive("points", self.points, f"Case {self.part!r}")
        if not isinstance(self.kwargs, dict):
            raise ValueError(f"Case {self.part!r}: kwargs must be a dict of literals, got {self.kwargs!r}")
        if self.visible and self.published is None:
            raise ValueError(f"Case {self.part!r} ({self.args[:40]}): a visible check needs its published figure")
        if not self.visible and self.published is not None:
            raise ValueError(f"Case {self.part!r} ({self.args[:40]}): a hidden check publishes nothing")
        if self.select is not None and not isinstance(self.select, (str, list, tuple)):
            raise ValueError(f"Case {self.part!r}: select must be None, a key or a list of keys, got {self.select!r}")
        if self.question is not None and not self.question.rstrip().endswith("?"):
            raise ValueError(f"Case {self.part!r}: question must end with '?', got {self.question!r}")


@dataclass(frozen=True)
class Mistake:
    """An honest mistake: ``source`` redefines ``replaces`` as a student plausibly would, and the
    graded parts in ``loses`` lose points.

    ``hint``: the question asked when a student's values are recognised as this mistake (a hint chosen
    by the failure mode: it names the idea to revisit, never the operation or the number; ends with
    "?"); None: the part's (or the case's) question. ``tol``: how close a student's values must be to
    the mistake's to be recognised as it, set from the spread of the mistake's own variants (a ratio of
    standard deviations computed with 1/M or 1/(M-1)); None: the part's tolerance.
    """
    name: str
    replaces: str
    source: str
    loses: tuple
    hint: str | None = None
    tol: float | None = None

    def __post_init__(self):
        _check_source(self, f"<mistake {self.name}>")
        if self.hint is not None and not str(self.hint).rstrip().endswith("?"):
            raise ValueError(f"Mistake {self.name!r}: hint must be a question (end with '?'), got {self.hint!r}")
        if self.tol is not None:
            _positive("tol", self.tol, f"Mistake {self.name!r}")
        if isinstance(self.loses, str) or not self.loses or not all(isinstance(p, str) for p in self.loses):
            raise ValueError(f"Mistake {self.name!r}: loses must list the part names it loses, got {self.loses!r}")
        object.__setattr__(self, "loses", tuple(self.loses))


@dataclass(frozen=True)
class Alternative:
    """A legitimate solution: ``source`` redefines ``replaces`` another correct way (full marks)."""
    name: str
    replaces: str
    source: str

    def __post_init__(self):
        _check_source(self, f"<alternative {self.name}>")


def _check_source(record, label):
    if not record.name:
        raise ValueError(f"{type(record).__name__}: name must say what it is")
    if not re.search(rf"^def {re.escape(record.replaces)}\(", record.source, re.M):
        raise ValueError(f"{label}: source must define {record.replaces}()")
    compile(record.source, label, "exec")  # a broken one fails at import


def source_of(fn) -> str:
    """The function's source without its decorator lines."""
    lines = textwrap.dedent(inspect.getsource(fn)).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(("def ", "async def ")))
    return "\n".join(lines[start:]) + "\n"


def wrong(name, loses, *, hint=None, tol=None):
    """Register the decorated function as the :class:`Mistake` ``name`` in its module's ``MISTAKES``
    (``hint``, ``tol``: see :class:`Mistake`)."""
    def register(fn):
        fn.__globals__.setdefault("MISTAKES", []).append(
            Mistake(name, fn.__name__, source_of(fn), tuple(loses), hint=hint, tol=tol))
        return fn
    return register


#: imports a student would put at the top of the cell, added when an alternative's source uses them
_IMPORTS = {"scipy.": "import scipy.linalg\nimport scipy.optimize\nimport scipy.spatial\n",
            "collections.": "import collections\n", "statistics.": "import statistics\n"}


def legit(note=""):
    """Register the decorated function as an :class:`Alternative` in its module's ``ALTERNATIVES``."""
    def register(fn):
        src = source_of(fn)
        src = "".join(imp for key, imp in _IMPORTS.items() if key in src) + src
        fn.__globals__.setdefault("ALTERNATIVES", []).append(
            Alternative(f"{fn.__name__}: {note}" if note else fn.__name__, fn.__name__, src))
        return fn
    return register


# ---- the notebook's namespace ----------------------------------------------------------------------
_cells = itertools.count()


def run_cells(sources, ns=None) -> dict:
    """Run :data:`SETUP` and then ``sources`` (cell sources) in one namespace, as a notebook run top to
    bottom does, and return it; given an existing namespace ``ns``, run ``sources`` in it as more cells.
    Each source is registered in ``linecache`` (as IPython does for cells), so ``inspect.getsource``
    reads the functions back. Course code: an error propagates."""
    if ns is None:
        ns, sources = {"__name__": "__main__"}, [SETUP, *sources]
    for src in sources:
        name = f"<cell-{next(_cells)}>"
        linecache.cache[name] = (len(src), None, src.splitlines(True), name)
        exec(compile(src, name, "exec"), ns)
    return ns


# ---- array literals for the checks' sources -------------------------------------------------------
def rounded_array(values, digits=4) -> str:
    """Source of a 1-D numpy array literal with ``digits`` significant digits (readable in a test cell)."""
    return "np.array([" + ", ".join(f"{float(v):.{digits}g}" for v in values) + "])"


def exact_array(values) -> str:
    """Exact source of a 1-D array of floats (repr round-trips every value)."""
    return "np.array([" + ", ".join(repr(float(v)) for v in values) + "])"
