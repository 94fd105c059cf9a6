"""A small local Sphinx extension for the course book.

``{exercise-link} ch02`` renders a box pointing the reader at the chapter's nbgrader exercise: the
assignment the course manifest (``course.toml``, :mod:`autograder.course`) gives chapter 2, released as
``exercises/<assignment>/<assignment>.ipynb``. The directive's chapter must be the one the manifest
gives this page. When the notebook exists at build time it is also offered as a download from the page
(Sphinx copies it into ``_downloads/``); when it does not exist yet the box says so plainly instead of
linking to nothing. The page depends on the manifest and the notebook, so a new assignment makes
Sphinx re-read the chapter on the next build.

In MyST markdown::

    ```{exercise-link} ch02
    ```

``{eval}`lkb.text("name:.3f")``` and ``{eval}`lkb.md("name")``` (the chapters' computed numbers and
text, see :mod:`lessonkit.book`) are pasted from the values the page glued, exactly as
``{glue:text}`name:.3f``` and ``{glue:md}`name``` would be: the same source that a kernel evaluates in
JupyterLab (jupyterlab-myst) reads from the executed notebook's cache here, so the book keeps
jupyter-cache's incremental execution. Any other ``{eval}`` expression is a build error.
"""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from docutils import nodes
from sphinx import addnodes
from sphinx.util.docutils import SphinxDirective

from autograder import course as _course

_CHAPTER = re.compile(r"^ch\d\d$")
#: the two expressions a chapter's prose may evaluate (lessonkit.book.text / lessonkit.book.md)
_EVAL = re.compile(r'^lkb\.(text|md)\("([A-Za-z0-9_]+(?::[^"]*)?)"\)$')
#: lessonkit.book.BOOK_BUILD_ENV (not imported: the extension must load without lessonkit's deps)
_BOOK_BUILD_ENV = "LESSONKIT_BOOK_BUILD"


class EvalGlued:
    """The book's ``eval`` role: ``lkb.text("key")`` -> myst-nb's ``glue:text`` role on ``key``,
    ``lkb.md("key")`` -> ``glue:md``; anything else is an error naming what is accepted."""

    def __call__(self, name, rawtext, text, lineno, inliner, options=None, content=()):
        from myst_nb.ext.glue.roles import PasteMarkdownRole, PasteTextRole

        m = _EVAL.match(text.strip())
        if not m:
            msg = inliner.reporter.error(
                f'eval: the book evaluates only lkb.text("name:format") and lkb.md("name"), got {text!r}',
                line=lineno)
            return [inliner.problematic(rawtext, rawtext, msg)], [msg]
        kind, key = m.groups()
        role = PasteTextRole() if kind == "text" else PasteMarkdownRole()
        return role(f"glue:{kind}", rawtext, key, lineno, inliner, options or {}, content)


class ExerciseLink(SphinxDirective):
    required_arguments = 1
    has_content = False

    def run(self):
        chapter = self.arguments[0].strip()
        if not _CHAPTER.match(chapter):
            raise self.error(f"exercise-link: expected a chapter id like 'ch02', got {chapter!r}")
        srcdir = Path(self.env.srcdir)
        manifest = srcdir.parent / "course.toml"
        self.env.note_dependency(str(manifest))
        try:
            chap = _course.load(manifest).chapter(int(chapter[2:]))
        except ValueError as exc:
            raise self.error(f"exercise-link: {exc}") from exc
        if chap.page != self.env.docname:
            raise self.error(f"exercise-link: course.toml gives {chapter} the page {chap.page!r}, "
                             f"not {self.env.docname!r}")
        if not chap.assignment:
            raise self.error(f"exercise-link: course.toml gives {chapter} no assignment")
        nb = srcdir.parent / "exercises" / chap.assignment / f"{chap.assignment}.ipynb"
        found = [nb] if nb.is_file() else []

        box = nodes.admonition(classes=["tip", "exercise-link"])
        box += nodes.title(text="Exercise")
        para = nodes.paragraph()
        if found:
            nb = found[0]
            rel_repo = nb.relative_to(srcdir.parent).as_posix()
            self.env.note_dependency(str(nb))
            para += nodes.Text("Practise this chapter in the autograded notebook ")
            para += nodes.literal(text=rel_repo)
            para += nodes.Text(" (open it in JupyterLab with ")
            para += nodes.literal(text="make lab")
            para += nodes.Text(", or ")
            ref = addnodes.download_reference(
                "", "", refdoc=self.env.docname, reftarget="/" + Path("..", rel_repo).as_posix(),
                refexplicit=True, refwarn=True,
            )
            ref += nodes.literal(text="download it", classes=["xref", "download"])
            para += ref
            para += nodes.Text("). Its visible tests use this chapter's worked example; the hidden "
                               "ones use other inputs.")
        else:
            para += nodes.Text("The autograded exercise for this chapter will live in ")
            para += nodes.literal(text=f"exercises/{chap.assignment}/{chap.assignment}.ipynb")
            para += nodes.Text("; it is not part of this build yet.")
        box += para
        return [box]


def offer_notebook_download(app, pagename, templatename, context, doctree):
    """Offer the executed notebook of a MyST-notebook page in the theme's download menu.

    myst-nb writes each executed page to ``<builddir>/jupyter_execute/<page>.ipynb``; we copy it
    next to the page's source in ``_sources/`` and set ``ipynb_source``, which sphinx-book-theme turns
    into a ".ipynb" download button. Runs before the theme's own handler (priority 501).
    """
    if doctree is None:
        return
    executed = Path(app.outdir).parent / "jupyter_execute" / f"{pagename}.ipynb"
    if not executed.is_file():
        return
    dest = Path(app.outdir) / "_sources" / f"{pagename}.ipynb"
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(executed, dest)
    context["ipynb_source"] = f"{pagename}.ipynb"


def accessible_citations(app, pagename, templatename, context, doctree):
    """Give the bibliography's entries a role that their container accepts.

    docutils writes each citation as ``<div role="doc-biblioentry">`` inside ``<div role="list">``:
    a list must own ``listitem`` children (axe-core's ``aria-required-children``, WCAG 1.3.1), and
    ARIA 1.2 deprecates ``doc-biblioentry`` (``aria-deprecated-role``). A list of list items says
    the same thing to a screen reader, so the entries become ``role="listitem"``.
    """
    body = context.get("body")
    if body and 'role="doc-biblioentry"' in body:
        context["body"] = body.replace('role="doc-biblioentry"', 'role="listitem"')


def setup(app):
    app.add_directive("exercise-link", ExerciseLink)
    if "myst_nb" in app.extensions:
        # the chapters' kernels glue their values only in a book build (lessonkit.book.in_book_build);
        # they inherit this process's environment
        os.environ[_BOOK_BUILD_ENV] = "1"
        app.add_role("eval", EvalGlued(), override=True)
    app.connect("html-page-context", offer_notebook_download, priority=400)
    app.connect("html-page-context", accessible_citations)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
