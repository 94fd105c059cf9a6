"""``python -m autograder new chNN-slug``: scaffold a working example assignment.

Writes ``solutions/chNN-slug/`` with everything an assignment has (solutions/README.md explains each
file): the prose with one graded part and one written question with its rubric, the reference
implementation of one small graded function, two visible checks and one hidden one, an honest mistake
with its hint, legitimate alternatives; records the assignment in ``course.toml`` and builds its source
notebook. ``python -m autograder release`` then writes ``exercises/chNN-slug/chNN-slug.ipynb``; the
source notebook grades full marks, the released one 0. Replace the example with yours, part by part.
"""
from __future__ import annotations

from pathlib import Path

from autograder import build, course
from autograder.spec import SOLUTIONS, load_spec

PROSE = """# Chapter {n} exercise: {title}

An example assignment written by `python -m autograder new`: one graded part and one written question.
Replace them with yours (solutions/README.md walks through each change, one folder at a time).

<!-- part: weighted_mean -->
## The weighted mean

Several sensors measure one quantity; each reading `values[i]` comes with a weight `weights[i] > 0`
(for example the inverse of its variance). Write `weighted_mean(values, weights)`, which returns
$\\sum_i w_i x_i / \\sum_i w_i$ as a float. The visible checks use readings `[1, 2, 6]` with weights
`[1, 1, 2]`, whose weighted mean is 3.75 where the plain mean is 3.

<!-- written: weights_choice points=1 -->
Which weights make the weighted mean the best linear unbiased estimate of the quantity, and why?

<!-- rubric -->
**Model answer.** The inverse variances, $w_i = 1 / \\sigma_i^2$: the weighted mean is then the
minimum-variance unbiased linear combination of independent readings.

**Rubric** (1 point): 0.5 for inverse-variance weights, 0.5 for the reason (minimum variance, or
more weight to the more precise reading); no point for "equal weights".
"""

REFERENCE = '''"""Reference implementation of {name}'s graded functions (numpy and scipy only, never lessonkit).

The builder copies each function into the source notebook as its solution (the body between
``### BEGIN SOLUTION`` and ``### END SOLUTION`` is what the release removes), so the docstrings are
written for students. ``FUNCTIONS`` lists them in notebook order.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def weighted_mean(values, weights):
    """Weighted mean of readings: sum_i w_i x_i / sum_i w_i.

    values, weights : 1-D arrays of the same length, weights > 0. Returns a float (the unit of values).

    >>> weighted_mean([1.0, 2.0, 6.0], [1.0, 1.0, 2.0])
    3.75
    """
    x = np.asarray(values, dtype=float)
    w = np.asarray(weights, dtype=float)
    return float(np.sum(w * x) / np.sum(w))


FUNCTIONS = [weighted_mean]
'''

CASES = '''"""The checks of {name}: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives; visible cases carry the figure
the notebook publishes, hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part

PARTS = [
    Part("weighted_mean", "weighted_mean", tol=1e-9,
         question="Does each reading count as much as its weight says, and do you divide by the sum of the weights?",
         where="the introduction of this notebook"),
]

CASES = [
    Case("weighted_mean", "[1.0, 2.0, 6.0], [1.0, 1.0, 2.0]", 1.0, visible=True, published=3.75),
    Case("weighted_mean", "[10.0, 20.0], [3.0, 1.0]", 0.5, visible=True, published=12.5),
    Case("weighted_mean", "np.array([0.5, -1.0, 2.0, 4.0]), np.array([0.1, 0.2, 0.3, 0.4])", 1.0),
]
'''

MISTAKES = '''"""Honest mistakes of {name}: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts])``: the function is named after the contract function it replaces, and the
parts in ``loses`` must lose points (tested through the real evaluator).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("plain mean, weights ignored", loses=["weighted_mean"])
def weighted_mean(values, weights):
    return float(np.mean(values))
'''

ALTERNATIVES = '''"""Legitimate solutions of {name}: correct implementations that differ from ``reference.py``
(each must earn full marks, with the tolerance's margin)."""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import legit


@legit("numpy's average with weights (a numpy scalar)")
def weighted_mean(values, weights):
    return np.average(values, weights=weights)


@legit("a plain Python loop")
def weighted_mean(values, weights):
    total = sum(w * x for x, w in zip(values, weights))
    return total / sum(weights)
'''


def scaffold(name: str, solutions_dir=None, manifest=None) -> Path:
    """Write the example assignment ``name`` (``chNN-slug``), record it in the manifest and build its
    source notebook. Returns the assignment's folder. Refuses to overwrite an existing one."""
    root = Path(solutions_dir or SOLUTIONS)
    folder = root / name
    if folder.exists():
        raise ValueError(f"name: {folder} already exists")
    chapter = course.add_assignment(name, manifest)   # validates the name first
    title = name.split("-", 1)[1].replace("-", " ").capitalize()
    folder.mkdir(parents=True)
    files = {f"{name}.md": PROSE.format(n=chapter.number, title=title), "reference.py": REFERENCE,
             "cases.py": CASES, "mistakes.py": MISTAKES, "alternatives.py": ALTERNATIVES}
    for file, text in files.items():
        (folder / file).write_text(text if file.endswith(".md") else text.replace("{name}", name))
    build.write(name, root)
    load_spec(root, name)   # it loads: parts, cases, mistakes, alternatives
    return folder
