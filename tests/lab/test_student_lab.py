"""The student lab (``make lab``) in Chromium, against the instructor's (``make instructor-lab``).

A student's lab opens on the start page with the exercises in its file browser; nothing of the grader
(solutions/, autograder/, tests/, ...) is listed or served; nbgrader's instructor tools and
JupyterLab's news prompt are absent (the instructor lab has them: the same probes find them there);
a released exercise and a chapter open as notebooks; nbgrader's Validate button in the student lab
says what nbgrader's own validator says about the same notebook.

Screenshots go to the test's tmp_path (and to $LAB_SHOTS when it is set: the closing note's).
"""
from __future__ import annotations

import contextlib
import copy
import json
import os
import re
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from autograder.course import load
from autograder.spec import load_spec

from lab_server import REPO, http_status, stop_kernels

pytestmark = pytest.mark.browser

GRADER_FILES = ("solutions", "autograder", "tests", "lab", "lessonkit", "benchmarks", "Makefile",
                "course.toml", "README.md")
NEWS = "notified about official Jupyter news"


def shot(page, tmp_path, name, locator=None):
    """Screenshot the page (or ``locator``) into tmp_path, and into $LAB_SHOTS when set."""
    paths = [tmp_path / f"{name}.png"] + ([Path(os.environ["LAB_SHOTS"]) / f"{name}.png"]
                                          if os.environ.get("LAB_SHOTS") else [])
    for path in paths:
        (locator or page).screenshot(path=str(path))


@contextlib.contextmanager
def lab_page(browser, lab, url, tmp_path, name, ready=".jp-LabShell"):
    """A fresh browser context on ``lab`` at ``url`` (relative to the server), waited for ``ready``.
    Yields the page; page errors and requests to other origins are collected and asserted empty."""
    context = browser.new_context(viewport={"width": 1280, "height": 860})
    page = context.new_page()
    errors, foreign, refused = [], [], []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: r.url.startswith(("http:", "https:")) and not r.url.startswith(lab["base"])
            and foreign.append(r.url))
    page.on("response", lambda r: r.status == 404 and "/api/contents/" in r.url and refused.append(r.url))
    page.lab_refused = refused
    sep = "&" if "?" in url else "?"
    try:
        page.goto(f"{lab['base']}{url}{sep}token={lab['token']}")
        page.wait_for_selector(ready, timeout=90_000)
        yield page
        assert errors == [], errors
        assert foreign == [], foreign
    except Exception:
        page.screenshot(path=str(tmp_path / f"{name}_failure.png"))
        raise
    finally:
        context.close()
        stop_kernels(lab)   # the lab is shared: a notebook's kernel must not outlive its test


def listing(page):
    """The names in the file browser's listing, once it shows some."""
    items = page.locator(".jp-DirListing-content .jp-DirListing-itemText")
    items.first.wait_for(timeout=30_000)
    return sorted(items.all_inner_texts())


def wait_for_news_prompt(page, ms=8_000):
    """The news prompt's text if it shows within ``ms`` (it appears a moment after start-up), else ""."""
    toast = page.locator(".Toastify__toast", has_text=NEWS)
    try:
        toast.first.wait_for(timeout=ms)
    except Exception:  # noqa: BLE001 - a timeout: no prompt
        return ""
    return toast.first.inner_text()


# ---------------------------------------------------------------- the start page (first: the default workspace)
def test_the_student_lab_opens_on_the_start_page(student_lab, browser, tmp_path):
    with lab_page(browser, student_lab, "/lab", tmp_path, "start", ready=".jp-MarkdownCell h1") as page:
        view = page.locator(".jp-NotebookPanel .jp-Notebook")
        assert view.locator("h1").first.inner_text().startswith("Start here")
        assert page.locator(".lm-DockPanel .lm-TabBar-tab.lm-mod-current").inner_text().strip() == "START.ipynb"
        # every assignment, in course order, with its notebook and its chapter's page on the site
        course = load()
        rows = view.locator("table tr:has(td)")   # the body's rows (jupyterlab-myst puts the header in tbody)
        assert rows.count() == len(course.assignments())
        for i, assignment in enumerate(course.assignments()):
            chapter = course.assignment_chapter(assignment)
            row = rows.nth(i)
            # (a rendered link is resolved against the file, e.g. /files/exercises/...; a click opens it)
            href = row.locator("a", has_text=assignment).get_attribute("href")
            assert f"{assignment}/{assignment}.ipynb" in href, href
            assert row.locator("a").nth(1).get_attribute("href").endswith(f"/{chapter.page}.html")
        text = view.inner_text()
        for needed in ("visible checks", "hidden checks run at grading", "Validate", "YOUR CODE HERE"):
            assert needed in text, needed
        # the file browser is in exercises/, with the ten exercises and the start page (the workspace's
        # folder is restored a moment after the start page shows: give it that moment)
        crumbs = page.locator(".jp-FileBrowser .jp-BreadCrumbs")
        try:
            page.wait_for_function("(el) => el.textContent.replace(/\\s/g, '').includes('exercises')",
                                   arg=crumbs.element_handle(), timeout=30_000)
        except Exception:  # noqa: BLE001 - the assertion below reports what the breadcrumbs show
            pass
        assert crumbs.inner_text().replace(" ", "").strip("/") == "exercises"
        assert listing(page) == sorted(course.assignments() + ["START.ipynb"])
        shot(page, tmp_path, "lab-start-page")


# ---------------------------------------------------------------- out of view
def test_the_file_browser_shows_only_the_exercises_and_the_book(student_lab, browser, tmp_path):
    assert (student_lab["root"] / "solutions" / "ch02-nees").is_dir()   # there to be hidden
    with lab_page(browser, student_lab, "/lab/workspaces/browse/tree/exercises", tmp_path, "browse") as page:
        # the URL's tree/exercises is applied after start-up: let it land, then go to the top
        page.wait_for_function("() => { const b = document.querySelector('.jp-FileBrowser .jp-BreadCrumbs');"
                               " return b && b.textContent.replace(/\\s/g, '').includes('exercises')"
                               " && [...document.querySelectorAll('.jp-DirListing-content .jp-DirListing-itemText')]"
                               ".some((e) => e.textContent.trim() === 'START.ipynb'); }", timeout=60_000)
        page.wait_for_timeout(1000)
        page.locator(".jp-BreadCrumbs-home").click()
        page.wait_for_function("() => document.querySelector('.jp-FileBrowser .jp-BreadCrumbs')"
                               ".textContent.replace(/\\s/g, '') === '/'", timeout=30_000)
        # the listing is fetched after the breadcrumbs change: wait until it is the top's
        page.wait_for_function("() => [...document.querySelectorAll('.jp-DirListing-content .jp-DirListing-itemText')]"
                               ".some((e) => e.textContent.trim() === 'book')", timeout=30_000)
        assert listing(page) == ["book", "exercises"]
        shot(page, tmp_path, "lab-file-browser")


def test_the_contents_api_and_urls_refuse_the_grader_files(student_lab, browser, tmp_path):
    base, token, root = student_lab["base"], student_lab["token"], student_lab["root"]

    def status(path):
        return http_status(f"{base}{urllib.parse.quote(path)}?token={token}")

    assert status("/api/contents/exercises/START.ipynb") == 200    # the same requests do reach the exercises
    assert status("/files/exercises/START.ipynb") == 200
    top = [p.name for p in root.iterdir() if p.name not in ("exercises", "book")]
    assert set(GRADER_FILES) <= set(top)
    for name in top:
        assert status(f"/api/contents/{name}") == 404, name
    for path in ("solutions/ch02-nees/ch02-nees.ipynb", "solutions/ch02-nees/reference.py",
                 "autograder/rules.py", "exercises/../solutions/ch02-nees/cases.py", "book/../solutions"):
        assert status(f"/api/contents/{path}") == 404, path
        assert status(f"/files/{path}") == 404, path
        assert status(f"/api/contents/{path}/checkpoints") == 404, path
    with urllib.request.urlopen(f"{base}/api/contents/?token={token}", timeout=30) as r:
        assert {c["name"] for c in json.load(r)["content"]} == {"book", "exercises"}
    assert status("/api/terminals") == 404                          # no shell to read them with either
    # nbgrader's Validate service takes its own path: it refuses the same ones
    request = urllib.request.Request(f"{base}/assignments/validate?path=solutions/ch02-nees/ch02-nees.ipynb",
                                     method="POST", data=b"", headers={"Authorization": f"token {token}"})
    assert http_status(request) == 404
    # a /lab/tree/ URL into solutions/ opens nothing: the lab's own request for it is refused
    url = "/lab/workspaces/sneak/tree/solutions/ch02-nees/ch02-nees.ipynb"
    with lab_page(browser, student_lab, url, tmp_path, "sneak") as page:
        page.wait_for_timeout(4_000)
        assert page.locator(".jp-Notebook").count() == 0
        assert any("solutions/ch02-nees/ch02-nees.ipynb" in u for u in page.lab_refused), page.lab_refused


# ---------------------------------------------------------------- instructor tools and the news prompt
def _instructor_ui(page):
    """What of nbgrader's instructor UI the page shows: its menu, and the Create Assignment panel."""
    menus = [m.strip() for m in page.locator(".lm-MenuBar-itemLabel").all_inner_texts()]
    panels = page.locator(".lm-TabBar-tab", has_text="Create Assignment").count()
    return {"Nbgrader menu": "Nbgrader" in menus, "Create Assignment panel": panels > 0}


def test_no_instructor_tools_and_no_news_prompt_for_students(student_lab, browser, tmp_path):
    with lab_page(browser, student_lab, "/lab/workspaces/tools", tmp_path, "tools") as page:
        page.locator(".lm-MenuBar-itemLabel", has_text="Help").wait_for(timeout=30_000)
        assert wait_for_news_prompt(page) == ""
        assert _instructor_ui(page) == {"Nbgrader menu": False, "Create Assignment panel": False}
    base, token = student_lab["base"], student_lab["token"]
    assert http_status(f"{base}/formgrader?token={token}") == 404
    assert http_status(f"{base}/assignments?token={token}") == 404   # the assignment list's service
    assert http_status(f"{base}/courses?token={token}") == 404       # the course list ("Error fetching courses!")


def test_the_instructor_lab_keeps_them(instructor_lab, browser, tmp_path):
    with lab_page(browser, instructor_lab, "/lab/workspaces/tools", tmp_path, "instructor") as page:
        page.locator(".lm-MenuBar-itemLabel", has_text="Nbgrader").wait_for(timeout=30_000)
        assert NEWS in wait_for_news_prompt(page, ms=20_000)
        assert _instructor_ui(page) == {"Nbgrader menu": True, "Create Assignment panel": True}
        page.locator(".lm-MenuBar-itemLabel", has_text="Nbgrader").click()
        items = page.locator(".lm-Menu-itemLabel").all_inner_texts()
        assert {"Formgrader", "Assignment List", "Course List"} <= {i.strip() for i in items}, items
        assert "solutions" in listing(page)
        shot(page, tmp_path, "instructor-lab")
    assert http_status(f"{instructor_lab['base']}/formgrader?token={instructor_lab['token']}") == 200


# ---------------------------------------------------------------- exercises and chapters open as notebooks
def test_a_released_exercise_opens_from_the_start_page(student_lab, browser, tmp_path):
    url = "/lab/workspaces/exercise/tree/exercises/START.ipynb"
    with lab_page(browser, student_lab, url, tmp_path, "exercise", ready=".jp-MarkdownCell h1") as page:
        page.locator(".jp-MarkdownCell a", has_text="ch02-nees").first.click()
        # the start page is a notebook too: wait until the clicked one is the current tab
        page.wait_for_function("() => { const t = document.querySelector('.lm-DockPanel .lm-TabBar-tab.lm-mod-current');"
                               " return t && t.textContent.trim() === 'ch02-nees.ipynb'; }", timeout=60_000)
        notebook = page.locator(".jp-NotebookPanel:visible .jp-Notebook")
        notebook.locator(".jp-Cell").first.wait_for(timeout=60_000)
        tab = page.locator(".lm-DockPanel .lm-TabBar-tab.lm-mod-current")
        assert tab.inner_text().strip() == "ch02-nees.ipynb"
        # jupyterlab-myst renders the markdown cells after they are in the page: wait for the title, then
        # it is the first markdown cell with any text
        notebook.locator(".jp-MarkdownCell", has_text="Assignment 2").first.wait_for(timeout=30_000)
        assert "Assignment 2" in notebook.locator(".jp-MarkdownCell").filter(has_text=re.compile(r"\S")).first.inner_text()
        page.locator(".jp-NotebookPanel:visible .validate-button").wait_for(timeout=30_000)
        shot(page, tmp_path, "lab-released-notebook")


def test_a_chapter_opens_as_a_jupytext_notebook(student_lab, browser, tmp_path):
    url = "/lab/workspaces/chapter/tree/book/02-nees.md"
    with lab_page(browser, student_lab, url, tmp_path, "chapter", ready=".jp-LabShell") as page:
        page.wait_for_function("() => document.querySelectorAll('.jp-NotebookPanel .jp-CodeCell').length > 3",
                               timeout=60_000)
        assert page.locator(".jp-FileEditor").count() == 0     # not the text editor
        tab = page.locator(".lm-DockPanel .lm-TabBar-tab.lm-mod-current")
        assert tab.inner_text().strip() == "02-nees.md"
        # Jupytext's notebook of the chapter: its title cell and the code cells of the MyST source
        page.locator(".jp-NotebookPanel .jp-MarkdownCell", has_text="Chapter 2").first.wait_for(timeout=30_000)
        assert "Chapter 2" in page.locator(".jp-NotebookPanel .jp-MarkdownCell").filter(
            has_text=re.compile(r"\S")).first.inner_text()
        shot(page, tmp_path, "lab-chapter")


# ---------------------------------------------------------------- Validate
def _completed(assignment, written=True):
    """The released notebook with every solution cell replaced by the reference solution and, when
    ``written``, each written answer given some text (a student who has done everything)."""
    released = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text())
    spec = load_spec(REPO / "solutions", assignment)
    sources = dict(zip(spec.functions, spec.reference_sources()))
    nb = copy.deepcopy(released)
    for cell in nb["cells"]:
        meta = cell.get("metadata", {}).get("nbgrader", {})
        if meta.get("grade_id") in sources:
            cell["source"] = sources[meta["grade_id"]]
        elif written and meta.get("solution") and cell["cell_type"] == "markdown":
            cell["source"] = "Not yet: the campaign's NEES says the claimed covariance is off, by the factor I found."
    return nb


def _validator_says(path):
    """nbgrader's own validator on ``path`` (what `nbgrader validate` prints): True for success."""
    from nbgrader.validator import Validator

    out = Validator().validate(str(path))
    return not any(out.get(k) for k in ("failed", "changed", "passed")), out


@pytest.mark.parametrize("which", ["completed", "code-only", "blank"])
def test_validate_in_the_student_lab_says_what_nbgrader_says(student_lab, browser, tmp_path, which):
    """Validate in the lab agrees with nbgrader's validator: success for a completed notebook; for correct
    code with the written answer left empty, only that answer ("You did not provide a response."); the
    blank release fails."""
    assignment = "ch02-nees"
    folder = student_lab["root"] / "exercises" / f"validate-{which}"
    folder.mkdir()
    nb = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text()) if which == "blank" \
        else _completed(assignment, written=which == "completed")
    (folder / f"{assignment}.ipynb").write_text(json.dumps(nb))
    expected_success, details = _validator_says(folder / f"{assignment}.ipynb")
    assert expected_success == (which == "completed"), details
    url = f"/lab/workspaces/validate-{which}/tree/exercises/validate-{which}/{assignment}.ipynb"
    with lab_page(browser, student_lab, url, tmp_path, f"validate-{which}") as page:
        page.locator(".jp-NotebookPanel .jp-Notebook .jp-Cell").first.wait_for(timeout=60_000)
        page.locator(".jp-NotebookPanel .validate-button").click()
        # the button saves, then POSTs to nbgrader's validate service, then shows the result in a dialog
        dialog = page.locator(".jp-Dialog")
        dialog.wait_for(timeout=240_000)
        text = dialog.inner_text()
        succeeded = "Success! Your notebook passes all the tests." in text
        assert succeeded == expected_success, (text[:2000], details)
        if not succeeded:
            assert "failed" in text.lower(), text[:2000]
        if which == "code-only":     # the one cell listed is the empty written answer
            assert "You did not provide a response." in text and "Traceback" not in text, text[:2000]
        shot(page, tmp_path, f"lab-validate-{which}")
