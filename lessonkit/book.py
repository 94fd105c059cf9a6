"""Helpers the book's chapters share: glue computed values into the prose, and embed a widget.

Every number a chapter prints is computed in a code cell and glued (myst-nb ``glue``); the prose refers
to a number with the ``glue:text`` role and a format (for example ``name:.3f``) and to typeset text with
the ``glue:md`` role. These helpers are the one place that decides how a value is glued, so every
chapter does it the same way.

>>> from lessonkit import book
>>> book.sci_md(1.52e-23)
'$1.5 \\\\times 10^{-23}$'
"""
from __future__ import annotations


__all__ = ["put", "put_sci", "put_md", "put_list", "sci_md", "ordinal", "put_ordinal", "widget"]


def _glue(name, value):
    from myst_nb import glue

    glue(name, value, display=False)


def _md(text):
    from IPython.display import Markdown

    return Markdown(text)


def put(name: str, value) -> float:
    """Glue ``value`` as a plain float under ``name`` (the prose shows it with ``glue:text``); returns it.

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
    return v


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
    """Glue a computed piece of text (a verdict, a sentence, a list) as Markdown (shown with ``glue:md``)."""
    if not isinstance(text, str):
        raise ValueError(f"text: expected a str for glue {name!r}, got {type(text).__name__}")
    _glue(name, _md(text))
    return text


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
