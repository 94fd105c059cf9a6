"""Interactive widgets of the course (anywidget), each also runnable on a static page without a kernel.

>>> from lessonkit.widgets import TheLie, Anatomy, Distribution, NeesProber, Lab
>>> TheLie()          # Chapter 0: same RMSE, different claims        # doctest: +SKIP
>>> Anatomy()         # Chapter 1: what RMSE, MAE, terminal error keep  # doctest: +SKIP
>>> Distribution()    # Chapter 1: ten runs, one failure; mean vs median # doctest: +SKIP
>>> NeesProber()      # Chapter 2: probe a claimed covariance with NEES  # doctest: +SKIP
>>> Lab()             # Chapter 8: the consistency lab                  # doctest: +SKIP

Displayed in JupyterLab they are live widgets (traitlets synced both ways); in a myst-nb page that
prefers ``text/html`` they run from a module script with an in-page model (see ``_base``). The book's
Sphinx config needs::

    nb_mime_priority_overrides: [[html, text/html, 0], [html, application/vnd.jupyter.widget-view+json, null]]
    nb_ipywidgets_js: {}

Each widget's ``text/html`` also carries a ``<noscript>`` PNG fallback with alt text and a caption.
Controls are traits (e.g. ``TheLie(sigma_b=0.3)``, ``Lab().apply_preset("q_near_zero")``); outputs are
written back by the front end (``TheLie.contain_b``, ``Anatomy.time_outside``, ``Distribution.mean``,
``NeesProber.verdict``, ``Lab.regime``, ``Lab.nees`` / ``Lab.nis`` as numpy arrays).

Every module of this package is imported here, and every widget class it defines is registered and
exported by its class name: adding a widget is adding ``<name>.py`` and ``static/<name>.js``.
``WIDGET_NAMES`` lists the ``data-widget`` names in the course's chapter order.
"""
import importlib as _importlib
import pkgutil as _pkgutil

from ._base import LessonWidget, assemble_esm, registry, static_page

for _info in _pkgutil.iter_modules(__path__):
    if not _info.name.startswith("_"):
        _importlib.import_module(f"{__name__}.{_info.name}")

from .lab import PRESETS as LAB_PRESETS  # noqa: E402  (the lab's named presets)

#: the course order of the ten instruments (chapter by chapter); only those defined are listed
_COURSE_ORDER = ("the_lie", "anatomy", "distribution", "nees_prober", "nis_monitor", "crlb_race",
                 "campaign", "trajectory_xray", "honest_meter", "lab")
WIDGET_NAMES = tuple(sorted(registry(), key=lambda n: (_COURSE_ORDER.index(n) if n in _COURSE_ORDER
                                                       else len(_COURSE_ORDER), n)))
globals().update({cls.__name__: cls for cls in registry().values()})

__all__ = (["LessonWidget", "LAB_PRESETS", "WIDGET_NAMES", "assemble_esm", "registry", "static_page"]
           + [registry()[n].__name__ for n in WIDGET_NAMES])
