"""The course manifest (course.toml) and everything that keeps a list of the chapters agree.

Each test compares one derived list with the manifest, so a chapter added, renamed or given another
widget in one place and not the other fails here, naming the place.
"""
import re
from pathlib import Path

import pytest

from autograder import course
from autograder.spec import assignments

REPO = Path(__file__).resolve().parents[1]
BOOK = REPO / "book"
COURSE = course.load()
PAGES = [c for c in COURSE.chapters if c.page]


def _text(page):
    return (BOOK / f"{page}.md").read_text(encoding="utf-8")


def test_the_manifest_names_every_chapter_page_and_assignment():
    assert [c.number for c in COURSE.chapters] == list(range(11))
    assert sorted(p.name for p in BOOK.glob("[0-9][0-9]-*.md")) == sorted(f"{c.page}.md" for c in PAGES)
    for p in COURSE.pages:
        assert (BOOK / f"{p.page}.md").is_file(), p.page
    names = COURSE.assignments()
    assert names == assignments(REPO / "solutions"), "solutions/ folders and course.toml disagree"
    assert names == sorted(p.name for p in (REPO / "exercises").iterdir() if p.is_dir())
    assert [c.number for c in COURSE.chapters if c.assignment] == list(range(1, 11))
    for c in COURSE.chapters:
        if c.assignment:
            assert c.assignment.startswith(c.tag + "-"), c.assignment


def test_the_table_of_contents_is_the_manifests():
    assert (BOOK / "_toc.yml").read_text() == COURSE.toc_yaml(), "run: python -m autograder.course toc"


@pytest.mark.parametrize("chapter", PAGES, ids=[c.page for c in PAGES])
def test_each_page_shows_its_exercise_widgets_and_glue_as_the_manifest_says(chapter):
    text = _text(chapter.page)
    assert not re.search(r"^```\{exercise-link\}", text, re.M), "write the box as the admonition JupyterLab renders"
    # the exercise box (book/_ext/lessonkit_book.py): an admonition of class exercise-link linking the
    # notebook of the chapter's assignment, which the book turns into its box with the download
    boxes = re.findall(r"^:::\{admonition\} Exercise\n:class: tip exercise-link\n\n(.*?)^:::$", text, re.M | re.S)
    links = [re.findall(r"\]\(\.\./exercises/([^/)]+)/([^/)]+)\.ipynb\)", box) for box in boxes]
    assert links == ([[(chapter.assignment, chapter.assignment)]] if chapter.assignment else []), links
    shown = []
    for name in re.findall(r"""\blkb\.widget\(\s*["'](\w+)["']""", text):
        if name not in shown:
            shown.append(name)
    assert shown == list(chapter.widgets)
    # what the page records for its prose: lkb.put / put_md / put_list / put_figure (or myst-nb's glue)
    glued = re.findall(r"""\b(?:glue|put|put_md|put_list|put_figure)\(\s*["']([^"']+)["']""", text)
    assert glued, f"{chapter.page} glues nothing"
    assert [g for g in glued if not g.startswith(chapter.glue)] == []


def test_the_widget_index_follows_the_chapters():
    widgets = pytest.importorskip("lessonkit.widgets")
    assert list(widgets.WIDGET_NAMES) == COURSE.widget_order()


def test_the_api_page_documents_the_chapters_modules_in_order():
    documented = re.findall(r"^\.\. automodule:: (\S+)", _text("api"), re.M)
    assert documented == COURSE.api_modules()
    for name in documented:
        assert (REPO / Path(*name.split("."))).with_suffix(".py").is_file() or \
            (REPO / Path(*name.split(".")) / "__init__.py").is_file(), name


def test_the_cheat_sheets_chapter_links_are_the_manifests_pages():
    links = re.findall(r"\{doc\}`(?:Ch|Chapter) (\d+) <([^>]+)>`", _text("cheat-sheet"))
    assert links
    for n, page in links:
        assert page == COURSE.chapter(int(n)).page, (n, page)


def test_the_book_tests_take_their_chapters_from_the_manifest():
    import importlib.util
    import sys

    book_paths = sys.modules.get("book_paths")   # the name tests/book imports it under
    if book_paths is None:
        spec = importlib.util.spec_from_file_location("book_paths", REPO / "tests" / "book" / "book_paths.py")
        book_paths = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(book_paths)
        sys.modules["book_paths"] = book_paths
    assert book_paths.CHAPTERS == [BOOK / f"{c.page}.md" for c in PAGES]


def test_adding_an_assignment_records_it(tmp_path):
    manifest = tmp_path / "course.toml"
    manifest.write_text((REPO / "course.toml").read_text())
    chapter = course.add_assignment("ch12-sensor-budget", manifest)
    assert (chapter.number, chapter.page, chapter.assignments) == (12, "", ("ch12-sensor-budget",))
    again = course.load(manifest)
    assert again.assignments() == COURSE.assignments() + ["ch12-sensor-budget"]
    assert again.toc_yaml() == COURSE.toc_yaml()          # no page yet: the book is unchanged
    # a second assignment of a chapter comes after its own (the one its exercise box links)
    assert course.add_assignment("ch06-loop-closure", manifest).assignments == ("ch06-trajectories", "ch06-loop-closure")
    assert course.load(manifest).chapter(6).assignment == "ch06-trajectories"
    assert course.add_assignment("ch00-warm-up", manifest).assignments == ("ch00-warm-up",)
    course.add_assignment("ch11-between", manifest)       # kept in chapter order
    assert [c.number for c in course.load(manifest).chapters] == list(range(13))
    with pytest.raises(ValueError, match="already in"):
        course.add_assignment("ch02-nees", manifest)
    for bad in ("ch2-x", "ch02_x", "Ch02-x", "ch02-"):
        with pytest.raises(ValueError, match="chNN-slug"):
            course.add_assignment(bad, manifest)


def test_the_exercise_box_finds_its_notebook_through_the_manifest(tmp_path):
    """book/_ext/lessonkit_book.py in a one-page Sphinx build: the box links the manifest's assignment,
    and a page the manifest does not give that chapter is an error."""
    pytest.importorskip("sphinx")
    import importlib.util
    import io
    import sys

    from sphinx.application import Sphinx

    if "lessonkit_book" not in sys.modules:   # Sphinx imports extensions by name: the book's, by path
        spec = importlib.util.spec_from_file_location("lessonkit_book", BOOK / "_ext" / "lessonkit_book.py")
        sys.modules["lessonkit_book"] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sys.modules["lessonkit_book"])

    root = tmp_path / "repo"
    (root / "book").mkdir(parents=True)
    (root / "course.toml").write_text((REPO / "course.toml").read_text())
    nb = root / "exercises" / "ch06-trajectories" / "ch06-trajectories.ipynb"
    nb.parent.mkdir(parents=True)
    nb.write_text("{}")
    (root / "book" / "conf.py").write_text("extensions = ['lessonkit_book']\n")
    (root / "book" / "index.rst").write_text("Index\n=====\n\n.. toctree::\n\n   06-ate-rpe\n   other\n")
    (root / "book" / "06-ate-rpe.rst").write_text("Six\n===\n\n.. exercise-link:: ch06\n")
    (root / "book" / "other.rst").write_text("Other\n=====\n\n.. exercise-link:: ch06\n")
    app = Sphinx(str(root / "book"), str(root / "book"), str(tmp_path / "html"), str(tmp_path / "doctrees"),
                 "html", status=None, warning=(warnings := io.StringIO()), freshenv=True)
    app.build()
    html = (tmp_path / "html" / "06-ate-rpe.html").read_text()
    assert "exercises/ch06-trajectories/ch06-trajectories.ipynb" in html and "download" in html
    assert "gives ch06 the page '06-ate-rpe', not 'other'" in warnings.getvalue()
