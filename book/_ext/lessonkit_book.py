"""A small local Sphinx extension for the course book.

The chapters are read in two renderers: this book (Sphinx, myst-nb) and JupyterLab (Jupytext +
jupyterlab-myst, which knows only mystmd's own directives and roles). Their markup is therefore the
subset both understand, and this extension gives it the book's meaning:

**A chapter's computed figure** is a ``figure`` without an image argument, named ``fig-chN-what``::

    ```{figure}
    :name: fig-ch2-campaign
    :number: 5

    Caption, with {eval}`lkb.text("ch2_camp_runs:.0f")` computed numbers.
    ```

Here it pastes the figure glued under ``chN_fig_what`` (``lessonkit.book.put_figure``), exactly as
myst-nb's ``glue:figure`` directive would; in JupyterLab the picture is the output of the code cell
above and the directive renders its caption as "Figure 5". ``:number:`` is the figure's number in the
book (Sphinx numbers figures across the whole book, jupyterlab-myst within one notebook, and it
accepts ``number``/``enumerator`` to say so); the build fails when it is not the number Sphinx gives
the figure, so the two never disagree and ``{numref}`` reads the same in both. A ``figure`` with an
image argument is Sphinx's own.

**The exercise box** is an admonition of class ``exercise-link`` whose body links the chapter's
released notebook (a link JupyterLab opens)::

    :::{admonition} Exercise
    :class: tip exercise-link

    Practise this chapter in the autograded notebook
    [`exercises/ch02-nees/ch02-nees.ipynb`](../exercises/ch02-nees/ch02-nees.ipynb).
    :::

Here it becomes the book's box for the chapter the course manifest (``course.toml``,
:mod:`autograder.course`) gives this page: its assignment, released as
``exercises/<assignment>/<assignment>.ipynb``, which the body must link. When the notebook exists at
build time it is also offered as a download from the page (Sphinx copies it into ``_downloads/``);
when it does not exist yet the box says so plainly instead of linking to nothing. The page depends on
the manifest and the notebook, so a new assignment makes Sphinx re-read the chapter on the next build.
The older ``{exercise-link} ch02`` directive (which JupyterLab cannot render) builds the same box.

``{eval}`lkb.text("name:.3f")``` and ``{eval}`lkb.md("name")``` (the chapters' computed numbers and
text, see :mod:`lessonkit.book`) are pasted from the values the page glued, exactly as
``{glue:text}`name:.3f``` and ``{glue:md}`name``` would be: the same source that a kernel evaluates in
JupyterLab (jupyterlab-myst) reads from the executed notebook's cache here, so the book keeps
jupyter-cache's incremental execution. ``{eval}`lkb.cite("key1,key2")``` is sphinxcontrib-bibtex's
``{cite}`key1,key2``` here (the citation linked to the bibliography) and the same author-year text in
a kernel (``lessonkit.book.cite`` reads ``references.bib``). Any other ``{eval}`` expression is a
build error.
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
#: the expressions a chapter's prose may evaluate (lessonkit.book.text / md / cite)
_EVAL = re.compile(r'^lkb\.(text|md)\("([A-Za-z0-9_]+(?::[^"]*)?)"\)$|^lkb\.(cite)\("([A-Za-z0-9_]+(?:,[A-Za-z0-9_]+)*)"\)$')
#: a computed figure's name, ``fig-ch2-campaign``, and the glue key it pastes, ``ch2_fig_campaign``
_FIGURE_NAME = re.compile(r"^fig-(ch\d+)-([a-z0-9]+(?:-[a-z0-9]+)*)$")
#: lessonkit.book.BOOK_BUILD_ENV (not imported: the extension must load without lessonkit's deps)
_BOOK_BUILD_ENV = "LESSONKIT_BOOK_BUILD"


def figure_key(name: str) -> str:
    """The glue key a computed figure named ``name`` pastes: ``fig-ch2-campaign`` -> ``ch2_fig_campaign``.

    Raises ``ValueError`` when ``name`` is not of the form ``fig-chN-what``.
    """
    m = _FIGURE_NAME.match(name or "")
    if not m:
        raise ValueError(f"name: expected a computed figure's name like 'fig-ch2-campaign', got {name!r}")
    return f"{m.group(1)}_fig_{m.group(2).replace('-', '_')}"


class EvalGlued:
    """The book's ``eval`` role: ``lkb.text("key")`` -> myst-nb's ``glue:text`` role on ``key``,
    ``lkb.md("key")`` -> ``glue:md``, ``lkb.cite("k1,k2")`` -> sphinxcontrib-bibtex's ``cite``; anything
    else is an error naming what is accepted."""

    def __call__(self, name, rawtext, text, lineno, inliner, options=None, content=()):
        from docutils.parsers.rst import roles
        from myst_nb.ext.glue.roles import PasteMarkdownRole, PasteTextRole

        m = _EVAL.match(text.strip())
        if not m:
            msg = inliner.reporter.error(
                'eval: the book evaluates only lkb.text("name:format"), lkb.md("name") and '
                f'lkb.cite("key,key"), got {text!r}', line=lineno)
            return [inliner.problematic(rawtext, rawtext, msg)], [msg]
        kind, key = (m.group(1), m.group(2)) if m.group(1) else (m.group(3), m.group(4))
        if kind == "cite":
            cite, messages = roles.role("cite", inliner.language, lineno, inliner.reporter)
            if cite is None:
                msg = inliner.reporter.error("eval: lkb.cite needs sphinxcontrib.bibtex's cite role", line=lineno)
                return [inliner.problematic(rawtext, rawtext, msg)], [*messages, msg]
            return cite("cite", f":cite:`{key}`", key, lineno, inliner, options or {}, content)
        role = PasteTextRole() if kind == "text" else PasteMarkdownRole()
        return role(f"glue:{kind}", rawtext, key, lineno, inliner, options or {}, content)


def exercise_box(directive: SphinxDirective, chapter: str) -> nodes.admonition:
    """The "Exercise" box of chapter ``chapter`` (``ch02``) on the directive's page (see the module)."""
    if not _CHAPTER.match(chapter):
        raise directive.error(f"exercise-link: expected a chapter id like 'ch02', got {chapter!r}")
    env = directive.env
    srcdir = Path(env.srcdir)
    manifest = srcdir.parent / "course.toml"
    env.note_dependency(str(manifest))
    try:
        chap = _course.load(manifest).chapter(int(chapter[2:]))
    except ValueError as exc:
        raise directive.error(f"exercise-link: {exc}") from exc
    if chap.page != env.docname:
        raise directive.error(f"exercise-link: course.toml gives {chapter} the page {chap.page!r}, "
                              f"not {env.docname!r}")
    if not chap.assignment:
        raise directive.error(f"exercise-link: course.toml gives {chapter} no assignment")
    nb = srcdir.parent / "exercises" / chap.assignment / f"{chap.assignment}.ipynb"

    box = nodes.admonition(classes=["tip", "exercise-link"])
    box += nodes.title(text="Exercise")
    para = nodes.paragraph()
    if nb.is_file():
        rel_repo = nb.relative_to(srcdir.parent).as_posix()
        env.note_dependency(str(nb))
        para += nodes.Text("Practise this chapter in the autograded notebook ")
        para += nodes.literal(text=rel_repo)
        para += nodes.Text(" (open it in JupyterLab with ")
        para += nodes.literal(text="make lab")
        para += nodes.Text(", or ")
        ref = addnodes.download_reference(
            "", "", refdoc=env.docname, reftarget="/" + Path("..", rel_repo).as_posix(),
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
    return box


class ExerciseLink(SphinxDirective):
    """``{exercise-link} ch02``: the exercise box of chapter 2 (the admonition form reads in JupyterLab too)."""

    required_arguments = 1
    has_content = False

    def run(self):
        return [exercise_box(self, self.arguments[0].strip())]


def _admonition_directive():
    from docutils.parsers.rst.directives.admonitions import Admonition

    class BookAdmonition(Admonition, SphinxDirective):
        """docutils' ``admonition``; of class ``exercise-link``, the page's exercise box (see the module):
        titled "Exercise", its body linking the notebook of the assignment course.toml gives this page."""

        def run(self):
            if "exercise-link" not in self.options.get("class", []):
                return super().run()
            if self.arguments[0].strip() != "Exercise":
                raise self.error(f"exercise-link: the box's title is 'Exercise', got {self.arguments[0]!r}")
            manifest = Path(self.env.srcdir).parent / "course.toml"
            try:
                chap = next((c for c in _course.load(manifest).chapters if c.page == self.env.docname), None)
            except ValueError as exc:
                raise self.error(f"exercise-link: {exc}") from exc
            if chap is None:
                self.env.note_dependency(str(manifest))
                raise self.error(f"exercise-link: course.toml gives no chapter the page {self.env.docname!r}")
            box = exercise_box(self, chap.tag)
            link = f"](../exercises/{chap.assignment}/{chap.assignment}.ipynb)"
            if link not in "\n".join(self.content):
                raise self.error(f"exercise-link: the box on {self.env.docname!r} must link its notebook "
                                 f"as a markdown link ending in {link!r} (JupyterLab opens it)")
            return [box]

    return BookAdmonition


def _figure_directive():
    from docutils.parsers.rst import directives
    from myst_nb.ext.glue.directives import PasteFigureDirective
    from sphinx.directives.patches import Figure

    class BookFigure(PasteFigureDirective):
        """``figure``: with an image argument, Sphinx's own; without one, the computed figure of its name
        (``fig-ch2-campaign`` pastes the glue key ``ch2_fig_campaign`` as ``glue:figure`` does), whose
        ``:number:`` must be its number in the book (checked once Sphinx has numbered the figures)."""

        required_arguments = 0
        optional_arguments = 1
        option_spec = {**Figure.option_spec, **PasteFigureDirective.option_spec,
                       "number": directives.positive_int}

        def run(self):
            if self.arguments:
                if "number" in self.options:
                    raise self.error("figure: :number: is for a computed figure (no image argument)")
                return Figure(self.name, self.arguments, self.options, self.content, self.lineno,
                              self.content_offset, self.block_text, self.state, self.state_machine).run()
            try:
                key = figure_key(self.options.get("name", ""))
            except ValueError as exc:
                raise self.error(f"figure: a figure without an image is a computed figure; {exc}") from exc
            if "number" not in self.options:
                raise self.error(f"figure: {self.options['name']!r} needs :number: (its number in the book, "
                                 "which JupyterLab shows)")
            number = self.options.pop("number")
            self.arguments = [key]
            result = super().run()
            for node in result:
                if isinstance(node, nodes.figure):
                    node["lessonkit_number"] = number
            return result

    return BookFigure


def check_figure_numbers(app, doctree, docname):
    """A computed figure's ``:number:`` (what JupyterLab shows) is the number the book gives it."""
    from sphinx.util import logging

    numbers = app.env.toc_fignumbers.get(docname, {}).get("figure", {})
    for fig in doctree.findall(nodes.figure):
        if "lessonkit_number" not in fig:
            continue
        said = fig["lessonkit_number"]
        del fig["lessonkit_number"]
        book = numbers.get(fig["ids"][0]) if fig["ids"] else None
        if book != (said,):
            logging.getLogger(__name__).warning(
                f"figure {fig['ids'][0] if fig['ids'] else '?'}: :number: {said} is not its number in the "
                f"book ({'.'.join(map(str, book)) if book else 'none'}); JupyterLab would show another "
                "number", location=fig)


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
    app.add_directive("admonition", _admonition_directive(), override=True)
    if "myst_nb" in app.extensions:
        app.add_directive("figure", _figure_directive(), override=True)
        app.connect("doctree-resolved", check_figure_numbers)
        # the chapters' kernels glue their values only in a book build (lessonkit.book.in_book_build);
        # they inherit this process's environment
        os.environ[_BOOK_BUILD_ENV] = "1"
        app.add_role("eval", EvalGlued(), override=True)
    app.connect("html-page-context", offer_notebook_download, priority=400)
    app.connect("html-page-context", accessible_citations)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
