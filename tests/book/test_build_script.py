"""book/build.py's own decisions, on a build folder of the test's own (no Sphinx run)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import nbformat
import pytest

BUILD_PY = Path(__file__).resolve().parents[2] / "book" / "build.py"


@pytest.fixture
def build(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("book_build_script", BUILD_PY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "BUILD", tmp_path / "_build")
    return module


def test_a_fresh_folder_needs_no_forced_re_execution(build):
    assert not build.cache_lost()      # nothing built yet: Sphinx executes every page anyway


def test_a_deleted_or_emptied_execution_cache_re_executes_every_page(build, tmp_path):
    """Sphinx would see no changed page and keep the old HTML, with nothing in the cache for the book's
    tests to read; so the build passes --all."""
    from jupyter_cache import get_cache

    (build.BUILD / ".doctrees").mkdir(parents=True)
    assert build.cache_lost()                              # the cache folder is gone
    cache = get_cache(str(build.BUILD / ".jupyter_cache"))
    assert build.cached_pages() == 0 and build.cache_lost()  # there, but empty
    nb_path = tmp_path / "page.ipynb"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1", execution_count=1)])
    nbformat.write(nb, nb_path)
    cache.cache_notebook_file(nb_path, check_validity=False)
    assert build.cached_pages() == 1 and not build.cache_lost()
