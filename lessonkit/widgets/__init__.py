"""Interactive widgets of the course (anywidget), each also runnable on a static page without a kernel.

>>> from lessonkit.widgets import TheLie, NeesProber, Lab
>>> TheLie()          # Chapter 0: same RMSE, different claims        # doctest: +SKIP
>>> NeesProber()      # Chapter 2: probe a claimed covariance with NEES  # doctest: +SKIP
>>> Lab()             # Chapter 8: the consistency lab                  # doctest: +SKIP

Displayed in JupyterLab they are live widgets (traitlets synced both ways); in a myst-nb page that
prefers ``text/html`` they run from a module script with an in-page model (see ``_base``). The book's
Sphinx config needs::

    nb_mime_priority_overrides: [[html, text/html, 0], [html, application/vnd.jupyter.widget-view+json, null]]
    nb_ipywidgets_js: {}

Each widget's ``text/html`` also carries a ``<noscript>`` PNG fallback with alt text and a caption.
Controls are traits (e.g. ``TheLie(sigma_b=0.3)``, ``Lab().apply_preset("q_near_zero")``); outputs are
written back by the front end (``TheLie.contain_b``, ``NeesProber.verdict``, ``Lab.regime``,
``Lab.nees`` / ``Lab.nis`` as numpy arrays).
"""
from ._base import LessonWidget, WIDGET_NAMES, assemble_esm, static_page
from .lab import PRESETS as LAB_PRESETS, Lab
from .nees_prober import NeesProber
from .the_lie import TheLie

__all__ = ["LessonWidget", "TheLie", "NeesProber", "Lab", "LAB_PRESETS", "WIDGET_NAMES", "assemble_esm", "static_page"]
