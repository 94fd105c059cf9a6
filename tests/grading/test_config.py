"""The nbgrader settings the grader applies (autograder/config.py)."""
from __future__ import annotations

import pytest
from traitlets.config import Config

from autograder import config


@pytest.mark.parametrize("timeout", [5, 30])
def test_late_output_of_a_finished_cell_is_waited_for_as_long_as_the_cell_limit(timeout):
    """nbgrader waits only 4 s (and then records a timeout) for the output that follows a cell's reply:
    on a loaded machine a correct submission came back `timed out` with every check passed."""
    c = config.apply(Config(), timeout=timeout)
    assert c.Execute.timeout == timeout and c.Execute.interrupt_on_timeout
    assert c.Execute.iopub_timeout == timeout
