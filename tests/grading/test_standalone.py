"""A downloaded exercise works in any Jupyter: a released notebook, run in a fresh virtual environment
that has only numpy, scipy and ipykernel (no repository, no ``autograder``, no ``lessonkit``), runs
every visible check and prints its messages, for a correct and for a wrong solution.

The environment is made once (``python -m venv`` + ``pip install -c constraints.txt numpy scipy
ipykernel``) and cached in ``$ESE_STANDALONE_VENV`` or the temporary directory, keyed by the
constraints file; nbclient drives its kernel from outside.
"""
import copy
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from autograder.spec import load_spec

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

PROBE = ("import importlib.util\n"
         "print('autograder importable:', importlib.util.find_spec('autograder') is not None)\n"
         "print('lessonkit importable:', importlib.util.find_spec('lessonkit') is not None)\n")


@pytest.fixture(scope="session")
def bare_python():
    key = hashlib.sha1((REPO / "constraints.txt").read_bytes()).hexdigest()[:10]
    venv = Path(os.environ.get("ESE_STANDALONE_VENV") or Path(tempfile.gettempdir()) / f"ese-standalone-venv-{key}")
    py = venv / "bin" / "python"
    ok = py.is_file() and subprocess.run([str(py), "-c", "import numpy, scipy, ipykernel"],
                                         capture_output=True).returncode == 0
    if not ok:
        subprocess.run([sys.executable, "-m", "venv", "--clear", str(venv)], check=True)
        proc = subprocess.run([str(py), "-m", "pip", "install", "-q", "-c", str(REPO / "constraints.txt"),
                               "numpy", "scipy", "ipykernel"], capture_output=True, text=True, timeout=1200)
        if proc.returncode != 0:
            pytest.fail(f"could not build the bare environment:\n{proc.stderr[-2000:]}")
    return py


def _kernelspec(tmp_path, py):
    d = tmp_path / "jupyter" / "kernels" / "bare"
    d.mkdir(parents=True)
    (d / "kernel.json").write_text(json.dumps({
        "argv": [str(py), "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "bare numpy + scipy", "language": "python"}))
    return tmp_path / "jupyter"


def _fill(nb, sources):
    nb = copy.deepcopy(nb)
    for cell in nb["cells"]:
        gid = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")
        if gid in sources:
            cell["source"] = sources[gid]
    return nb


def _run(nb_dict, tmp_path, py):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.reads(json.dumps(nb_dict), as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell(PROBE))
    work = tmp_path / "work"
    work.mkdir(parents=True, exist_ok=True)
    env_keep = {k: os.environ.get(k) for k in ("JUPYTER_PATH", "PYTHONPATH", "AUTOGRADER_REFERENCE", "AUTOGRADER_EMIT")}
    os.environ["JUPYTER_PATH"] = str(_kernelspec(tmp_path, py))
    for k in ("PYTHONPATH", "AUTOGRADER_REFERENCE", "AUTOGRADER_EMIT"):
        os.environ.pop(k, None)
    try:
        NotebookClient(nb, timeout=120, kernel_name="bare", allow_errors=True,
                       resources={"metadata": {"path": str(work)}}).execute()
    finally:
        for k, v in env_keep.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return nb


def _text(cell):
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


@pytest.mark.timeout(1800)
@pytest.mark.parametrize("assignment", ["ch02-nees", "ch07-trials"])
def test_released_notebook_runs_with_only_numpy_scipy_and_a_kernel(bare_python, tmp_path, assignment):
    released = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text())
    assert "autograder" not in json.dumps([c["source"] for c in released["cells"]
                                           if c["metadata"].get("nbgrader", {}).get("grade")])
    spec = load_spec(REPO / "solutions", assignment)
    right = dict(zip(spec.functions, spec.reference_sources()))
    mistake = spec.mistakes[-1 if assignment == "ch07-trials" else 2]
    wrong = dict(right, **{mistake.replaces: mistake.source})
    for label, sources in (("right", right), ("wrong", wrong)):
        nb = _run(_fill(released, sources), tmp_path / label, bare_python)
        assert "autograder importable: False" in _text(nb.cells[0]) and "lessonkit importable: False" in _text(nb.cells[0])
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
                  if o.output_type == "error" or o.get("name") == "stderr"]
        assert errors == [], errors
        for cell in nb.cells:
            meta = cell.get("metadata", {}).get("nbgrader", {})
            if not meta.get("grade") or cell.cell_type != "code":
                continue
            part = spec.parts[meta["grade_id"][len("test_"):]]
            text = _text(cell)
            n_vis = sum(c.visible for c in part.cases)
            result = [o for o in cell.outputs if o.output_type == "execute_result"]
            lost = label == "wrong" and part.name in mistake.loses
            line = f"{part.name}: visible {n_vis if not lost else ''}"
            assert line in text and f"/{n_vis} · {part.points:g} points at grading (hidden checks run then)" in text, \
                (part.name, text)
            if not lost:
                assert f"{part.name}: visible {n_vis}/{n_vis} · " in text and "FAILED" not in text
                assert result == [], (part.name, result)   # nothing that reads like a partial score
            else:
                assert "FAILED" in text and f"(reread {part.where})" in text, (part.name, text)
                score = float(result[0]["data"]["text/plain"])
                assert score < sum(c.points for c in part.cases if c.visible), (part.name, score)


def test_the_course_checks_cell_is_short_and_collapsed():
    """The helper cell is a few lines (the rulebook compressed), hidden in JupyterLab (which keeps
    ``jupyter.source_hidden`` across a save unless the student expands the cell), and locked."""
    for assignment in ("ch02-nees", "ch07-trials"):
        released = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text())
        cell = next(c for c in released["cells"] if c["metadata"].get("nbgrader", {}).get("grade_id") == "course_checks")
        assert len("".join(cell["source"]).splitlines()) <= 10
        assert cell["metadata"]["jupyter"] == {"source_hidden": True}
        assert cell["metadata"]["nbgrader"]["locked"] and cell["metadata"]["editable"] is False
