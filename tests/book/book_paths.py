"""Paths of the book and a reader for the values its pages glue (shared by the book tests)."""
from __future__ import annotations

import re
from pathlib import Path

from autograder import course

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "book"
HTML = BOOK / "_build" / "html"
EXECUTED = BOOK / "_build" / "jupyter_execute"
#: the chapter pages, in reading order, from the course manifest (course.toml)
CHAPTERS = [BOOK / f"{c.page}.md" for c in course.load().chapters if c.page]
#: every chapter is written (each is a MyST notebook); the name stays for the tests that import it
WRITTEN = CHAPTERS


def executed_notebook(chapter: Path):
    """The executed notebook of a chapter, from the build's jupyter-cache (matched on its current code).

    (myst-nb strips glue outputs from the copies in ``jupyter_execute/``; the cache keeps them.)
    """
    import jupytext
    from jupyter_cache import get_cache

    cache = get_cache(str(BOOK / "_build" / ".jupyter_cache"))
    record = cache.match_cache_notebook(jupytext.read(str(chapter)))   # KeyError if stale/missing
    return cache.get_cache_bundle(record.pk).nb


def glued_values(chapter: Path) -> dict:
    """Every value a page glued, read from its executed notebook (outputs with ``scrapbook`` metadata).

    Numbers come back as floats (they are glued as plain floats); anything else as its text/markdown
    (or text/plain) representation.
    """
    out = {}
    for cell in executed_notebook(chapter).cells:
        for o in cell.get("outputs", []):
            meta = o.get("metadata", {}).get("scrapbook")
            if not meta:
                continue
            prefix = meta.get("mime_prefix", "")          # e.g. application/papermill.record/
            data = {k[len(prefix):] if k.startswith(prefix) else k: v for k, v in o.get("data", {}).items()}
            text = data.get("text/plain")
            try:
                out[meta["name"]] = float(text)
            except (TypeError, ValueError):
                out[meta["name"]] = data.get("text/markdown", text)
    return out


#: the prose's computed values: {eval}`lkb.text("name:fmt")` and {eval}`lkb.md("name")` (lessonkit.book)
EVAL_ROLE = re.compile(r'\{eval\}`lkb\.(text|md)\("([^"]+)"\)`')


def prose_source(chapter: Path) -> str:
    """A chapter's source with each ``{eval}`lkb.text("k")``` written as the glue role the book's ``eval``
    role resolves it to (``{glue:text}`k```; ``lkb.md`` -> ``{glue:md}``), so the checks of what the
    prose references read one syntax. (book/_ext/lessonkit_book.py: the book pastes the glued value.)"""
    return EVAL_ROLE.sub(lambda m: f"{{glue:{m.group(1)}}}`{m.group(2)}`", chapter.read_text())


#: a chapter's computed figure: a ``figure`` without an image argument, its name and its book number
#: (book/_ext/lessonkit_book.py pastes the glued figure; jupyterlab-myst shows the caption, numbered)
COMPUTED_FIGURE = re.compile(r"^```\{figure\}[ \t]*\n:name: (\S+)\n:number: (\d+)\n", re.M)
#: a citation: {eval}`lkb.cite("key1,key2")` (sphinxcontrib-bibtex's cite in the book)
CITE_EVAL = re.compile(r'\{eval\}`lkb\.cite\("([^"]+)"\)`')


def figure_key(name: str) -> str:
    """The glue key the computed figure ``name`` pastes (book/_ext/lessonkit_book.py's rule)."""
    import importlib.util
    import sys

    mod = sys.modules.get("lessonkit_book")
    if mod is None:
        spec = importlib.util.spec_from_file_location("lessonkit_book", BOOK / "_ext" / "lessonkit_book.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        sys.modules["lessonkit_book"] = mod
    return mod.figure_key(name)


def book_citations(page: str) -> list[str]:
    """A page's citations as the built book shows them ("[Bar-Shalom et al., 2001]"), in order."""
    html = (HTML / f"{page}.html").read_text()
    spans = re.findall(r'<span class="bibtex-citation"[^>]*>(.*?)</span>', html, re.S)
    return [re.sub(r"\s+", " ", re.sub(r"<[^>]+>", "", s)).strip() for s in spans]
