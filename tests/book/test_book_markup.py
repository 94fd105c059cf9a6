"""The markup the chapters share with JupyterLab, as the book builds it (book/_ext/lessonkit_book.py).

A one-page Sphinx build with myst-nb and the book's extension (no kernel: the page is an .ipynb whose
code cell already holds a glued figure), so each rule is seen to hold and to fail: a ``figure`` without
an image pastes the figure glued under its name's key and its ``:number:`` must be the book's; an
``exercise-link`` admonition must link the page's notebook; ``lkb.cite`` is the bibliography's cite.
"""
from __future__ import annotations

import base64
import io
import json
import re

import pytest

from book_paths import BOOK, CITE_EVAL, CHAPTERS, COMPUTED_FIGURE, book_citations, figure_key

PNG = base64.b64encode(bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360000002000100e221bc330000000049454e44ae426082")).decode()
BIB = ("@book{kay1993,\n  author = {Kay, Steven M.},\n  title = {Estimation},\n  publisher = {Prentice Hall},\n"
       "  year = {1993}\n}\n")


def _notebook(markdown: list[str]) -> dict:
    glued = {"output_type": "display_data", "metadata": {"scrapbook": {
        "name": "ch1_fig_demo", "mime_prefix": "application/papermill.record/"}},
        "data": {"application/papermill.record/image/png": PNG,
                 "application/papermill.record/text/plain": "<Figure>"}}
    cells = [{"cell_type": "markdown", "metadata": {}, "source": "# One\n"},
             {"cell_type": "code", "metadata": {}, "execution_count": 1, "source": "glue()", "outputs": [glued]}]
    cells += [{"cell_type": "markdown", "metadata": {}, "source": m} for m in markdown]
    for i, cell in enumerate(cells):
        cell["id"] = f"cell-{i}"
    return {"cells": cells, "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
            "language": "python"}}, "nbformat": 4, "nbformat_minor": 5}


def _build(tmp_path, markdown: list[str]):
    """Build a repository copy whose page ``01-error-metrics`` holds ``markdown``; (html, warnings)."""
    pytest.importorskip("myst_nb")
    from sphinx.application import Sphinx

    root = tmp_path / "repo"
    (root / "book").mkdir(parents=True)
    (root / "course.toml").write_text((BOOK.parent / "course.toml").read_text())
    nb = root / "exercises" / "ch01-error-metrics" / "ch01-error-metrics.ipynb"
    nb.parent.mkdir(parents=True)
    nb.write_text("{}")
    # lessonkit_book loads from book/_ext, which tests/book/conftest.py puts on the path
    (root / "book" / "conf.py").write_text(
        "extensions = ['myst_nb', 'sphinxcontrib.bibtex', 'lessonkit_book']\n"
        "nb_execution_mode = 'off'\nnumfig = True\nnumfig_format = {'figure': 'Figure %s'}\nbibtex_bibfiles = ['references.bib']\n"
        "bibtex_reference_style = 'author_year'\nmyst_enable_extensions = ['colon_fence']\n")
    (root / "book" / "references.bib").write_text(BIB)
    (root / "book" / "index.md").write_text("# Index\n\n```{toctree}\n01-error-metrics\nbib\n```\n")
    (root / "book" / "bib.md").write_text("# Bibliography\n\n```{bibliography}\n```\n")
    (root / "book" / "01-error-metrics.ipynb").write_text(json.dumps(_notebook(markdown)))
    app = Sphinx(str(root / "book"), str(root / "book"), str(tmp_path / "html"), str(tmp_path / "doctrees"),
                 "html", status=None, warning=(warnings := io.StringIO()), freshenv=True)
    app.build()
    return (tmp_path / "html" / "01-error-metrics.html").read_text(), warnings.getvalue()


FIGURE = "```{{figure}}\n:name: fig-ch1-demo\n:number: {n}\n\nThe demo, as {{numref}}`fig-ch1-demo` says.\n```\n"
BOX = (":::{{admonition}} Exercise\n:class: tip exercise-link\n\n"
       "Practise it in [`the notebook`](../exercises/{a}/{a}.ipynb).\n:::\n")


def test_a_computed_figure_pastes_its_glued_image_with_its_number(tmp_path):
    html, warnings = _build(tmp_path, [FIGURE.format(n=1), BOX.format(a="ch01-error-metrics"),
                                       'A citation {eval}`lkb.cite("kay1993")`.\n',
                                       ":::{admonition} A plain one\n:class: note\n\nJust text.\n:::\n"])
    problems = [line for line in warnings.splitlines() if ("WARNING" in line or "ERROR" in line)
                and "is already registered" not in line]   # (an earlier Sphinx app in this process)
    assert problems == [], warnings
    figure = re.search(r'<figure[^>]*id="fig-ch1-demo".*?</figure>', html, re.S).group()
    assert "<img" in figure and "Figure 1" in figure and "The demo, as" in figure
    assert re.search(r'href="#fig-ch1-demo"><span class="std std-numref">Figure 1</span>', html)
    # the exercise box is the book's, with the download; a plain admonition stays one
    box = re.search(r'<div class="tip exercise-link admonition">.*?</div>', html, re.S).group()
    assert 'class="reference download internal"' in box
    box = re.sub(r"<[^>]+>", "", box)
    assert "exercises/ch01-error-metrics/ch01-error-metrics.ipynb" in box and "download it" in box
    assert "Practise it in" not in html and "Just text." in html
    # the citation is sphinxcontrib-bibtex's, and reads as lessonkit.book.cite writes it for a kernel
    from lessonkit import book

    kernel = book.cite("kay1993", bib=tmp_path / "repo" / "book" / "references.bib")
    cited = re.search(r'<span class="bibtex-citation"[^>]*>(.*?)</span>', html, re.S).group(1)
    assert re.sub(r"<[^>]+>", "", cited) == kernel == "[Kay, 1993]"


def test_a_figure_number_the_book_does_not_give_fails_the_build(tmp_path):
    _, warnings = _build(tmp_path, [FIGURE.format(n=3)])
    assert "fig-ch1-demo: :number: 3 is not its number in the book (1)" in warnings


def test_an_exercise_box_must_link_its_chapters_notebook(tmp_path):
    _, warnings = _build(tmp_path, [BOX.format(a="ch02-nees")])
    assert "must link its notebook" in warnings and "ch01-error-metrics.ipynb" in warnings


@pytest.mark.parametrize("chapter", CHAPTERS, ids=lambda p: p.stem)
def test_each_computed_figure_is_named_for_the_figure_its_page_puts(chapter):
    text = chapter.read_text()
    assert "{glue:figure}" not in text and "{cite}" not in text, "use the markup JupyterLab renders too"
    put = re.findall(r"""\bput_figure\(\s*["']([^"']+)["']""", text)
    assert [figure_key(name) for name, _ in COMPUTED_FIGURE.findall(text)] == put
    assert all(k for keys in CITE_EVAL.findall(text) for k in keys.split(","))


@pytest.mark.parametrize("chapter", CHAPTERS, ids=lambda p: p.stem)
def test_a_kernel_cites_as_the_book_does(built_book, chapter):
    """What ``lkb.cite`` gives a live chapter is the citation text the built page shows, cite by cite."""
    from lessonkit import book

    kernel = [book.cite(keys, bib=BOOK / "references.bib") for keys in CITE_EVAL.findall(chapter.read_text())]
    assert kernel == book_citations(chapter.stem)
