"""The engineer's install (issue 21): the `lessonkit` wheel holds `lessonkit` alone, its base requirements
are numpy and scipy, and the [check] extra adds rosbags without anything of the course or the grader."""
import email
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = {"ipython", "matplotlib", "pandas", "anywidget", "ipywidgets", "nbgrader", "jupyter-book", "statsmodels",
         "jupyterlab", "filterpy"}


def _name(req):
    return re.split(r"[\s\[<>=!~;(]", req, maxsplit=1)[0].lower().replace("_", "-")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    src = tmp_path_factory.mktemp("src")
    for item in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / item, src / item)
    shutil.copytree(ROOT / "lessonkit", src / "lessonkit", ignore=shutil.ignore_patterns("__pycache__"))
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", str(src),
                           "-w", str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (whl,) = out.glob("lessonkit-*.whl")
    return whl


def test_the_wheel_holds_lessonkit_alone(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
    top = {n.split("/", 1)[0] for n in names if not n.split("/", 1)[0].endswith(".dist-info")}
    assert top == {"lessonkit"}, top
    assert not any(n.startswith("autograder") for n in names)
    assert any(n.startswith("lessonkit/widgets/static/") for n in names)      # the widgets' ES modules ship


def test_requirements_base_numpy_scipy_and_a_lean_check_extra(wheel):
    with zipfile.ZipFile(wheel) as z:
        meta_name = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        meta = email.message_from_bytes(z.read(meta_name))
    import lessonkit

    assert meta["Name"] == "lessonkit" and meta["Version"] == lessonkit.__version__
    reqs = meta.get_all("Requires-Dist")
    base = {_name(r) for r in reqs if "extra ==" not in r}
    assert base == {"numpy", "scipy"}
    check = {_name(r) for r in reqs if re.search(r"extra\s*==\s*['\"]check['\"]", r)}
    assert "rosbags" in check and not check & HEAVY, check
    extras = set(meta.get_all("Provides-Extra"))
    assert {"check", "course", "cluster", "book", "grader", "dev"} <= extras


def test_the_grader_is_its_own_distribution_and_every_dependency_is_pinned():
    grader = tomllib.loads((ROOT / "autograder" / "pyproject.toml").read_text())
    assert grader["project"]["name"] != "lessonkit" and grader["tool"]["setuptools"]["packages"] == ["autograder"]
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert meta["tool"]["setuptools"]["packages"]["find"]["include"] == ["lessonkit*"]
    pins = {_name(line) for line in (ROOT / "constraints.txt").read_text().splitlines() if "==" in line}
    declared = set(meta["project"]["dependencies"]) | {r for rs in meta["project"]["optional-dependencies"].values()
                                                         for r in rs}
    missing = {_name(r) for r in declared} - pins
    assert not missing, missing
    make = (ROOT / "Makefile").read_text()
    assert "-e '.[course,check,cluster,book,grader,dev]' -e ./autograder" in make and "-c constraints.txt" in make
