"""Fixtures of the lab tests: the student lab and the instructor lab, one server each per module
(lab_server.py starts them the way ``make lab`` and ``make instructor-lab`` do)."""
from __future__ import annotations

import pytest
from lab_server import REPO, mirror, start_lab, stop


@pytest.fixture(scope="module")
def student_lab(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("student_lab")
    root = mirror(tmp / "root")
    proc, base, token, log, log_path = start_lab(tmp, instructor=False, root=root)
    try:
        yield {"base": base, "token": token, "root": root, "log": log_path, "pid": proc.pid}
    finally:
        stop(proc)
        log.close()


@pytest.fixture(scope="module")
def instructor_lab(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("instructor_lab")
    proc, base, token, log, log_path = start_lab(tmp, instructor=True, root=REPO)
    try:
        yield {"base": base, "token": token, "root": REPO, "log": log_path, "pid": proc.pid}
    finally:
        stop(proc)
        log.close()
