"""lessonkit: the numerical core of *Evaluating State Estimators*.

Every public function is importable from the package root (``from lessonkit import nees``). Submodules
are imported lazily on first use, so ``import lessonkit`` stays cheap for the widgets and the grader.

Chapters: metrics (1), consistency (2-3), information (4), campaign + kalman_batch + campaign_stats (5),
trajectory (6), trials (7),
margins (8, 10); sim holds the models and truth generators; plots the book's figures; book the
chapters' glue helpers; widgets the interactive instruments.

The public API is declared once, by each chapter module's ``__all__``: the root exports the union of
:data:`API_MODULES`' ``__all__`` lists, read from their source without importing them (so the import
stays lazy), and type checkers and IDEs see the same names through the ``TYPE_CHECKING`` imports below.
"""
from __future__ import annotations

import importlib
import re
import os
TYPE_CHECKING = False  # the typing-free idiom that type checkers read as typing.TYPE_CHECKING

__version__ = "0.1.0"

#: the modules whose public names (their ``__all__``) are importable from the package root
API_MODULES = ("metrics", "consistency", "information", "campaign", "kalman_batch", "campaign_stats",
               "trajectory", "trials", "margins")
_SUBMODULES = set(API_MODULES) | {"sim", "plots", "palette", "widgets", "book"}

if TYPE_CHECKING:  # pragma: no cover - for IDEs and type checkers only; at run time names load lazily
    from .campaign import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .campaign_stats import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .kalman_batch import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .consistency import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .information import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .margins import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .metrics import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .trajectory import *  # noqa: F403 - the root re-exports each API module for type checkers
    from .trials import *  # noqa: F403 - the root re-exports each API module for type checkers


_ALL = re.compile(r"^__all__\s*=\s*(\[[^\]]*\])", re.M)


def _declared_all(module: str) -> list:
    """The literal ``__all__`` list of ``lessonkit/<module>.py``, read from its source (not imported)."""
    with open(os.path.join(os.path.dirname(__file__), f"{module}.py"), encoding="utf-8") as fh:
        m = _ALL.search(fh.read())
    if m is None:
        raise ImportError(f"lessonkit.{module} declares no literal __all__ = [...] list")
    return re.findall(r"[\"'](\w+)[\"']", m.group(1))


_WHERE = {}
for _mod in API_MODULES:
    for _name in _declared_all(_mod):
        if _name in _WHERE:
            raise ImportError(f"lessonkit: {_name!r} is public in both {_WHERE[_name]} and {_mod}")
        _WHERE[_name] = _mod

__all__ = sorted(_WHERE) + sorted(_SUBMODULES)


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'lessonkit' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
