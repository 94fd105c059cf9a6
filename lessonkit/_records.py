"""The base of lessonkit's small result records (internal)."""
from __future__ import annotations

import dataclasses


class Record:
    """A frozen dataclass result, read by attribute (``out.mse``).

    Item access (``out["mse"]``), ``keys()`` and ``dict(out)`` are kept so that code written when these
    results were dicts keeps running; new code reads attributes."""

    def keys(self):
        return [f.name for f in dataclasses.fields(self)]

    def __getitem__(self, key):
        if isinstance(key, str) and key in self.keys():
            return getattr(self, key)
        raise KeyError(key)

    def __contains__(self, key):
        return key in self.keys()

    def get(self, key, default=None):
        return getattr(self, key) if key in self.keys() else default
