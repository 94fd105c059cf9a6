"""The one data structure every reader returns and every analysis step consumes: a timed track.

A :class:`Track` holds N time-stamped poses of one source (an estimator or the ground truth):

* ``t`` (N,) seconds, strictly increasing after :func:`lessonkit.check.readers.clean`;
* ``p`` (N, 3) positions, metres;
* ``q`` (N, 4) unit quaternions in ``qx qy qz qw`` order (TUM/ROS/scipy order), or None;
* ``cov`` (N, 6, 6) pose covariance in ROS order ``x y z roll pitch yaw``, or None. The rotational
  block is the covariance of a small rotation vector about the fixed (world / ``header.frame_id``)
  axes, which is what ``nav_msgs/Odometry`` and ``PoseWithCovarianceStamped`` document;
* ``covered`` (6,) bool, which of the six dimensions carry a covariance (a CSV may give only some);
* ``nu`` (N, m) and ``S`` (N, m, m): logged innovations and their predicted covariance (NaN rows where
  no update happened), or None;
* ``index`` (N,) int: where each row came from, the file's line number (1-based, ``where = "line"``) or
  the message's index in the bag's topic as stored (0-based, ``where = "message"``), so an error names
  the row a person can find;
* ``meta``: what was read (file, topic, message type, ``frame_id``s, messages read), for the summary.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["Track", "DIMS", "CheckError"]


class CheckError(ValueError):
    """A user error (bad file, missing topic, bad data): the CLI prints its one-line message and exits 2."""

#: names of the six pose dimensions, in ROS covariance order
DIMS = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass
class Track:
    """Time-stamped poses of one source, with optional covariance and innovations (see module doc)."""

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray | None = None
    cov: np.ndarray | None = None
    covered: np.ndarray | None = None
    nu: np.ndarray | None = None
    S: np.ndarray | None = None
    source: str = ""
    kind: str = ""
    exclusions: dict = field(default_factory=dict)
    index: np.ndarray | None = None
    where: str = "row"
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.index is None:
            self.index = np.arange(len(self.t))

    def at(self, i):
        """``'line 25'`` / ``'message 17'``: where row ``i`` of this track was read, for error messages."""
        return f"{self.where} {int(self.index[i])}"

    def __len__(self):
        return int(self.t.shape[0])

    def take(self, idx):
        """A new Track with the rows ``idx`` (an index array or boolean mask)."""
        def sel(a):
            return None if a is None else a[idx]

        return replace(self, t=self.t[idx], p=self.p[idx], q=sel(self.q), cov=sel(self.cov),
                       nu=sel(self.nu), S=sel(self.S), index=self.index[idx], exclusions=dict(self.exclusions),
                       meta=dict(self.meta))

    @property
    def has_cov(self):
        return self.cov is not None and self.covered is not None and bool(np.any(self.covered))
