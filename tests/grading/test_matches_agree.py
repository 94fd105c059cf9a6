"""autograder.checks._matches (local mode, in the student's kernel, where solutions/ is not readable) is a
deliberate copy of solutions/cases.matches (the grader's rule). They must give the same verdicts."""
import importlib.util
import math
from pathlib import Path

import pytest

from autograder import checks

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("course_cases", ROOT / "solutions" / "cases.py")
cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cases)

EXPECTED = [1.0, 0, 3, -2.5, True, False, "consistent", [1.0, 2.0], [0.5, [1, 2]],
            {"verdict": "underconfident", "band": [1.627, 2.411], "variance_factor": 5.0}]
VALUES = [1.0, 1.0 + 1e-9, 1.0 + 1e-3, 0, 0.0, 3, 3.0, 3.5, -2.5, True, False, 1, "consistent", "Consistent",
          [1.0, 2.0], [1.0, 2.0, 3.0], [1.0], [0.5, [1, 2]], [0.5, [1, 2.5]], math.nan, math.inf, None,
          {"verdict": "underconfident", "band": [1.627, 2.411], "variance_factor": 5.0, "extra": 1},
          {"verdict": "underconfident", "band": [1.627, 2.411]},
          {"verdict": "overconfident", "band": [1.627, 2.411], "variance_factor": 5.0}]


@pytest.mark.parametrize("expected", EXPECTED, ids=repr)
def test_local_rule_equals_grader_rule(expected):
    for value in VALUES:
        assert checks._matches(value, expected, 1e-6) == cases.matches(value, expected, 1e-6), (value, expected)
