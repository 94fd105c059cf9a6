"""A chapter read as a live notebook (issue 25 item 4): JupyterLab on 127.0.0.1 with Jupytext and
jupyterlab-myst opens ``book/08-lab.md`` as a notebook, runs it, and the prose shows the numbers the book
shows (``{eval}`lkb.text(...)``` evaluated by the kernel), readable cross-references instead of role
text, collapsed setup cells and no empty glue outputs; each figure's caption numbered as in the book
(``{numref}`` too), the citations as the book writes them, an exercise box whose link opens the
exercise notebook, and no "Unknown Directive" or not-found warning anywhere.

The server is the run's one student lab (tests/lab_server.py); the browser is tests/browser.py's Chromium. Set
``LESSONKIT_SHOT_DIR`` to keep a screenshot of the rendered chapter.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path

import pytest

from lab_server import lab_setting, stop_kernels
from book_paths import BOOK, CHAPTERS, CITE_EVAL, COMPUTED_FIGURE, EVAL_ROLE, HTML, book_citations

import notebook_source  # book/_ext/notebook_source.py, the chapters' converter (tests/book/conftest.py puts book/_ext on the path)

CHAPTER = "08-lab"
#: (glue name, format) of numbers whose sentence the test reads in the rendered prose
SHOWN = [("ch8_dt", ".1f"), ("ch8_nees_step_lo", ".3f"), ("ch8_camp_nees_hi", ".3f")]


def _book_figure_numbers(page: str) -> dict[str, str]:
    """{figure id: "Figure N"} as the built book numbers the page's figures."""
    html = (HTML / f"{page}.html").read_text()
    return dict(re.findall(r'<figure[^>]*id="([^"]+)"[^>]*>.*?<span class="caption-number">(Figure \d+) </span>',
                           html, re.S))


@pytest.fixture
def lab_with_book(student_lab):
    """The run's one student lab (tests/lab_server.py, as ``make lab`` starts it): it serves a copy of
    book/, opens .md files as Jupytext notebooks, has no news prompt, and its kernels are not a book build."""
    pytest.importorskip("jupytext")
    if not (Path(sys.prefix) / "share" / "jupyter" / "labextensions" / "jupyterlab-myst").is_dir():
        pytest.fail("jupyterlab-myst is not installed in this environment (pip install -c constraints.txt -e '.[book]')")
    with lab_setting(student_lab, "@jupyterlab/notebook-extension:tracker", {"windowingMode": "none"}):
        yield student_lab      # every cell of the chapter in the DOM, for the prose the test reads


def test_source_uses_only_the_roles_both_renderers_evaluate():
    """What JupyterLab cannot evaluate (a glue role) is gone from the chapter's prose; what it can is there."""
    text = (BOOK / f"{CHAPTER}.md").read_text()
    assert not re.search(r"\{glue:(text|md)\}", text)
    assert len(EVAL_ROLE.findall(text)) > 100


@pytest.mark.parametrize("chapter", CHAPTERS + [BOOK / "cheat-sheet.md", BOOK / "check-your-filter.md"],
                         ids=lambda p: p.stem)
def test_the_books_hidden_cells_are_collapsed_in_jupyterlab(chapter):
    """Every cell the book removes (or shows without its code) opens collapsed: Jupytext reads its
    ``jupyter.source_hidden``; and jupyterlab-myst's evaluated results never reach the source on save."""
    import jupytext

    nb = jupytext.read(str(chapter))
    hidden = [c for c in nb.cells if c.cell_type == "code"
              and {"remove-cell", "remove-input"} & set(c.metadata.get("tags", []))]
    assert hidden
    assert all(c.metadata.get("jupyter", {}).get("source_hidden") is True for c in hidden), chapter.name
    assert "-user_expressions" in nb.metadata["jupytext"]["cell_metadata_filter"]
    assert notebook_source.convert(chapter.read_text()) == chapter.read_text(), \
        f"run python book/_ext/notebook_source.py {chapter.relative_to(BOOK.parent)}"


@pytest.mark.timeout(900)
def test_chapter_runs_in_jupyterlab_and_shows_the_books_numbers(lab_with_book, browser, glue):
    book_values = glue[CHAPTER]
    expected = {name: format(book_values[name], fmt) for name, fmt in SHOWN}
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(f"{lab_with_book['base']}/lab/workspaces/chapter/tree/book/{CHAPTER}.md"   # its own workspace
                  f"?token={lab_with_book['token']}&reset")
        # opened by URL, the chapter is a notebook (not the text editor) and its prose is MyST-rendered
        page.wait_for_selector(".jp-NotebookPanel .jp-MarkdownCell", timeout=120_000)
        assert page.locator(".jp-FileEditor").count() == 0
        page.wait_for_function(   # its kernel has started
            """() => { const nb = window.jupyterapp && window.jupyterapp.shell.currentWidget;
                       const k = nb && nb.sessionContext && nb.sessionContext.session
                                 && nb.sessionContext.session.kernel;
                       return k && k.status === 'idle'; }""", timeout=180_000, polling=500)
        # the book's hidden cells are collapsed: their source is not on the screen
        first_code = page.locator(".jp-NotebookPanel .jp-CodeCell").first
        assert first_code.locator(".jp-InputPlaceholder").count() == 1
        assert not first_code.locator(".jp-InputArea-editor").is_visible()
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        # the chapter has run when every code cell has an execution count, and its prose is evaluated
        # when no expression is left as its placeholder (jupyterlab-myst shows `lkb.text(...)` as code
        # until the kernel's reply; the replies queue behind the code cells, hidden ones included)
        page.wait_for_function(
            """() => { const nb = window.jupyterapp.shell.currentWidget;
                       if (!nb || !nb.content) return false;
                       const code = nb.content.widgets.filter(c => c.model.type === 'code');
                       return code.length > 0 && code.every(c => c.model.executionCount !== null)
                         && ![...document.querySelectorAll('.jp-NotebookPanel .jp-MarkdownCell code')]
                              .some(e => e.textContent.startsWith('lkb.')); }""",
            timeout=600_000, polling=1000)
        cells = page.locator(".jp-NotebookPanel .jp-MarkdownCell")
        prose = "\n".join(cells.all_inner_texts())
        assert f"advanced every {expected['ch8_dt']} s" in prose
        assert f"single-step band [{expected['ch8_nees_step_lo']}," in prose
        assert expected["ch8_camp_nees_hi"] in prose
        # no role text left: numbers evaluated, links and terms rendered
        for raw in ("{eval}", "{glue:", "lkb.text(", "lkb.md(", "{doc}", "{term}", "{cite}"):
            assert raw not in prose, f"{raw!r} is shown in the rendered prose"
        assert "Chapter 3" in prose and "Consistency" in prose
        # glue/put emit nothing outside a book build: the setup cell has no (empty) outputs
        assert first_code.locator(".jp-OutputArea-child").count() == 0
        assert page.locator("text=Show more outputs").count() == 0
        # nothing jupyterlab-myst cannot render: no unknown directive or role, no unresolved reference
        for raw in ("Unknown Directive", "Unknown Role"):
            assert raw not in prose, f"{raw!r} is shown in the rendered prose"
        assert page.locator(".jp-NotebookPanel .jp-MarkdownCell [title$='Not Found']").all_inner_texts() == []
        # each computed figure: its caption, numbered as in the book and with its numbers evaluated (the
        # picture is the output of the code cell above: no broken image in the caption's figure)
        source = (BOOK / f"{CHAPTER}.md").read_text()
        figures, numbers = COMPUTED_FIGURE.findall(source), _book_figure_numbers(CHAPTER)
        assert figures and page.locator(".jp-NotebookPanel .jp-OutputArea-output img, "
                                        ".jp-NotebookPanel .jp-OutputArea-output svg").count() >= len(figures)
        for name, number in figures:
            assert numbers[name] == f"Figure {number}", (name, numbers[name], number)
            fig = page.locator(f".jp-NotebookPanel .jp-MarkdownCell figure[id='{name}']")
            caption = fig.locator("figcaption").inner_text().replace("\xa0", " ")
            assert caption.startswith(f"Figure {number}:"), caption
            assert fig.locator("img").count() == 0
        caption = page.locator(f".jp-NotebookPanel figure[id='{figures[0][0]}'] figcaption").inner_text()
        assert f"over {format(book_values['ch8_runs'], '.0f')} runs" in caption, caption
        numrefs = re.findall(r"\{numref\}`([^`]+)`", source)
        assert numrefs and all(numbers[ref].replace(" ", "\xa0") in prose or numbers[ref] in prose for ref in numrefs)
        # the citations read as the book's (which links them to its bibliography)
        cited = book_citations(CHAPTER)
        assert cited and len(cited) == len(CITE_EVAL.findall(source))
        for text in cited:
            assert text in prose.replace("\xa0", " "), text
        # the exercise box, with a link to the chapter's exercise notebook
        box = page.locator(".jp-NotebookPanel .jp-MarkdownCell aside", has_text="Exercise").last
        link = box.locator("a[href*='exercises/ch08-lab/ch08-lab.ipynb']")
        assert link.count() == 1
        shots = os.environ.get("LESSONKIT_SHOT_DIR")
        if shots:
            page.locator(".jp-NotebookPanel .jp-MarkdownCell", has_text="advanced every").first.scroll_into_view_if_needed()
            page.screenshot(path=str(Path(shots) / f"booknb-{CHAPTER}-jupyterlab.png"))
            for what, target in (("figure", page.locator(f".jp-NotebookPanel figure[id='{figures[-1][0]}']")),
                                 ("citation", page.locator(".jp-NotebookPanel .jp-MarkdownCell",
                                                           has_text=cited[0]).first),
                                 ("exercise", box)):
                target.scroll_into_view_if_needed()
                page.evaluate("""y => { const el = document.querySelector('.jp-NotebookPanel .jp-WindowedPanel-outer');
                                     if (el) el.scrollBy(0, y); }""", -250)
                page.screenshot(path=str(Path(shots) / f"jlab-{CHAPTER}-{what}.png"))
        # ... which opens the notebook in JupyterLab (the student lab serves exercises/ next to book/)
        link.click()
        page.wait_for_function(
            """() => { const w = window.jupyterapp.shell.currentWidget;
                       return w && w.context && w.context.path === 'exercises/ch08-lab/ch08-lab.ipynb'; }""",
            timeout=60_000, polling=500)
        assert errors == [], errors
    finally:
        page.close()
        stop_kernels(lab_with_book)   # the chapter's and the exercise's: the lab is shared
