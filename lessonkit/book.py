"""Helpers the book's chapters share: put computed values into the prose, and embed a widget.

Every number a chapter prints is computed in a code cell and recorded here (``put``, ``put_md``, ...).
The prose shows a recorded value with MyST's ``{eval}`` inline role and one of two expressions:
``{eval}`lkb.text("name:.3f")``` (a number in a format, like myst-nb's ``glue:text`` role) and
``{eval}`lkb.md("name")``` (typeset text, like ``glue:md``); a citation is ``{eval}`lkb.cite("key")```
(sphinxcontrib-bibtex's ``cite`` role in the book, the same author-year text in a kernel). The same
source reads in both places:

* in the book build (``book/build.py``, or any build that loads ``book/_ext/lessonkit_book.py``, which
  sets ``LESSONKIT_BOOK_BUILD=1`` for the kernels it starts) every value is also glued (myst-nb
  ``glue``) and the book's ``eval`` role pastes the glued value, exactly as ``glue:text``/``glue:md``
  would, from the executed (cached) notebook;
* in JupyterLab (Jupytext + jupyterlab-myst) the kernel evaluates the expression itself, so a live
  chapter shows its numbers. Outside a book build nothing is glued: the setup cells print nothing and
  leave no empty outputs behind.

These helpers are the one place that decides how a value is recorded, so every chapter does it the same
way.

>>> from lessonkit import book
>>> book.sci_md(1.52e-23)
'$1.5 \\\\times 10^{-23}$'
>>> book.put("doc_x", 0.123456)
0.123456
>>> book.text("doc_x:.3f")
'0.123'
"""
from __future__ import annotations

import os
import re

__all__ = ["put", "put_sci", "put_md", "put_list", "put_figure", "sci_md", "ordinal", "put_ordinal",
           "widget", "text", "md", "cite", "in_book_build", "BOOK_BUILD_ENV"]

#: set to "1" in the environment of the kernels that execute the chapters for the book
BOOK_BUILD_ENV = "LESSONKIT_BOOK_BUILD"

#: every value put in this kernel, by name (what ``text`` and ``md`` show)
_VALUES: dict[str, object] = {}


class _Put(float):
    """What ``put`` returns: the float itself, which a cell ending in ``put(...)`` does not echo as an
    ``Out[n]`` (in a live chapter the prose shows it; ipykernel sends no result with no data)."""

    __slots__ = ()

    def _ipython_display_(self):
        pass


class _PutText(str):
    """What ``put_md`` (and ``put_list``, ``put_ordinal``) return: the text, not echoed by a cell."""

    __slots__ = ()

    def _ipython_display_(self):
        pass


def in_book_build() -> bool:
    """True when this kernel executes a chapter for the book build (``LESSONKIT_BOOK_BUILD=1``)."""
    return os.environ.get(BOOK_BUILD_ENV) == "1"


def _glue(name, value):
    _VALUES[name] = value
    if in_book_build():
        from myst_nb import glue

        glue(name, value, display=False)


def _md(text):
    from IPython.display import Markdown

    return Markdown(text)


def _split(key: str, what: str) -> tuple[str, str]:
    if not isinstance(key, str) or not key:
        raise ValueError(f"key: expected 'name' or 'name:format' as a str, got {key!r}")
    name, _, fmt = key.partition(":")
    if name not in _VALUES:
        raise LookupError(f"key: nothing was put under {name!r} in this kernel; run the chapter's "
                          f"code cells above this {what} first")
    return name, fmt


def text(key: str) -> str:
    """The value put under ``name`` as the prose shows it: ``text("name:.3f")`` is ``format(value, ".3f")``.

    The same rules as myst-nb's ``glue:text`` role (what the book shows): the format's last character
    decides the type (``f e g %`` ... a float, ``d x`` ... an int, ``s`` or no format: ``str``).
    """
    name, fmt = _split(key, "number")
    value = _VALUES[name]
    if hasattr(value, "data"):            # a Markdown object (put_md, put_sci's _md twin)
        value = value.data
    if not fmt:
        return str(value)
    kind = fmt[-1]
    try:
        if kind in "bcdoxX":
            value = int(value)
        elif kind in "eEfFgGn%":
            value = float(value)
        else:
            value = str(value)
        return format(value, fmt)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"key: {name!r} holds {value!r}, which the format {fmt!r} cannot show") from exc


def md(key: str):
    """The typeset text put under ``name`` (``put_md``, ``put_sci``'s ``name_md``, ...) as Markdown, as
    myst-nb's ``glue:md`` role shows it (a ``name:myst`` suffix is accepted and ignored)."""
    name, _ = _split(key, "text")
    value = _VALUES[name]
    return _md(value.data if hasattr(value, "data") else str(value))


def _author_year(entry) -> str:
    """sphinxcontrib-bibtex's ``author_year`` label of a pybtex entry: "Kay, 1993", "Zhang and
    Scaramuzza, 2018", "Bar-Shalom et al., 2001" (LaTeX accents decoded: "Tichavský")."""
    from pybtex.richtext import Text

    last = [str(Text.from_latex(" ".join(p.last_names))) for p in entry.persons.get("author", [])]
    who = (last[0] if len(last) == 1 else f"{last[0]} and {last[1]}" if len(last) == 2
           else f"{last[0]} et al.")
    return f"{who}, {entry.fields.get('year', '')}"


def cite(keys: str, bib=None):
    """The citation of ``keys`` (``"key"`` or ``"key1,key2"`` of ``references.bib``) as the book shows it,
    e.g. ``[Bar-Shalom et al., 2001]``: what ``{eval}`lkb.cite("key")``` reads in a kernel (plain text,
    which jupyterlab-myst sets inline like a number; the book sets "et al." in italics). The book's
    ``eval`` role makes it sphinxcontrib-bibtex's ``{cite}`` instead, linked to the bibliography.
    ``bib`` is the BibTeX file (default: ``references.bib`` in the working directory, a chapter's
    folder, else the repository's ``book/references.bib``).
    """
    from pathlib import Path

    if not isinstance(keys, str) or not re.fullmatch(r"[A-Za-z0-9_]+(?:,[A-Za-z0-9_]+)*", keys):
        raise ValueError(f"keys: expected 'key' or 'key1,key2' as a str, got {keys!r}")
    if bib is None:
        here = Path("references.bib")
        bib = here if here.is_file() else Path(__file__).resolve().parents[1] / "book" / "references.bib"
    try:
        from pybtex.database import parse_file
    except ImportError as exc:   # pragma: no cover - the course's [book] extra installs it
        raise ImportError("lkb.cite reads references.bib with pybtex: pip install -c constraints.txt -e '.[book]'") from exc
    entries = parse_file(str(bib)).entries
    missing = [k for k in keys.split(",") if k not in entries]
    if missing:
        raise LookupError(f"keys: {missing} not in {bib}")
    return "[" + ", ".join(_author_year(entries[k]) for k in keys.split(",")) + "]"


def put_figure(name: str, fig) -> None:
    """A chapter's figure: glued under ``name`` in the book build, where a ``{figure}`` without an image
    named ``fig-chN-what`` places the key ``chN_fig_what`` (book/_ext/lessonkit_book.py); elsewhere (a
    live chapter in JupyterLab) shown once as the cell's output, where it is computed, with the same
    ``{figure}``'s numbered caption below it."""
    _VALUES[name] = fig
    if in_book_build():
        from myst_nb import glue

        glue(name, fig, display=False)
    else:
        from IPython.display import display

        display(fig)


def put(name: str, value) -> float:
    """Record ``value`` as a plain float under ``name`` (the prose shows it with ``lkb.text``); returns it.

    Raises ``ValueError`` when the value is not a finite real number, so a NaN can never reach the page.
    """
    import math

    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"value: expected a real number for glue {name!r}, got {value!r}") from exc
    if not math.isfinite(v):
        raise ValueError(f"value: expected a finite number for glue {name!r}, got {v}")
    _glue(name, v)
    return _Put(v)


def sci_md(value: float, digits: int = 1) -> str:
    """``value`` in typeset scientific notation, e.g. ``$1.5 \\times 10^{-23}$``."""
    mantissa, exponent = f"{float(value):.{digits}e}".split("e")
    return rf"${mantissa} \times 10^{{{int(exponent)}}}$"


def put_sci(name: str, value, digits: int = 1) -> float:
    """Glue the float under ``name`` and its scientific-notation text under ``name_md``."""
    v = put(name, value)
    _glue(name + "_md", _md(sci_md(v, digits)))
    return v


def put_md(name: str, text: str) -> str:
    """Record a computed piece of text (a verdict, a sentence, a list) as Markdown (shown with ``lkb.md``)."""
    if not isinstance(text, str):
        raise ValueError(f"text: expected a str for glue {name!r}, got {type(text).__name__}")
    _glue(name, _md(text))
    return _PutText(text)


def put_list(name: str, values, fmt: str) -> str:
    """Glue a computed list as comma-separated text, each entry formatted with ``fmt`` (e.g. ``".2f"``)."""
    return put_md(name, ", ".join(format(float(v), fmt) for v in values))


def ordinal(value) -> str:
    """English ordinal of a whole number, e.g. ``ordinal(41) == "41st"``, ``ordinal(12) == "12th"``.

    >>> [ordinal(k) for k in (1, 2, 3, 4, 11, 12, 13, 21, 22, 23, 41, 111, 112)]
    ['1st', '2nd', '3rd', '4th', '11th', '12th', '13th', '21st', '22nd', '23rd', '41st', '111th', '112th']
    """
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"value: expected a whole number >= 0, got {value!r}")
    n = int(value)
    suffix = "th" if n % 100 in (11, 12, 13) else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def put_ordinal(name: str, value) -> str:
    """Glue ``value`` (a real number) rounded to a whole number as an ordinal (``glue:md``), e.g. "41st".

    The rounding is the ``.0f`` format's, so the ordinal always agrees with the number ``:.0f`` prints.
    """
    v = float(value)
    if not v == v or v in (float("inf"), float("-inf")) or v < 0:
        raise ValueError(f"value: expected a finite number >= 0 for glue {name!r}, got {value!r}")
    return put_md(name, ordinal(int(f"{v:.0f}")))


def widget(widget_name: str, **traits):
    """A new instance of the course widget whose ``data-widget`` name is ``widget_name``.

    Raises ``LookupError`` naming the widgets that exist when there is none of that name, so a chapter
    can never silently lose its instrument.
    """
    from . import widgets

    registry = widgets.registry()
    if widget_name in registry:
        return registry[widget_name](**traits)
    raise LookupError(f"widget_name: no widget {widget_name!r}; the widgets are {sorted(registry)}")
