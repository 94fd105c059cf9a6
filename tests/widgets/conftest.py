"""Fixtures for the widget tests: the widgets in JupyterLab run in the run's one student lab
(tests/lab_server.py), in a scratch folder of its book/; the browser, the static page servers and the
widget pages come from tests/browser.py, the suite's one Chromium."""
from __future__ import annotations

import pytest

from lab_server import lab_setting


@pytest.fixture
def jupyterlab(student_lab):
    """The student lab (``base``, ``token``, ``log``; ``notebooks``: the folder a test writes its notebook
    into; ``tree``: that folder's path in the lab's URLs), with every notebook cell in the DOM for the
    test (the tests address cells by index)."""
    with lab_setting(student_lab, "@jupyterlab/notebook-extension:tracker", {"windowingMode": "none"}):
        yield student_lab
