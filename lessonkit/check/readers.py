"""Reading a track from any supported file, then cleaning and validating it.

:func:`read_track` dispatches on the path and ``fmt``: a ROS bag (:mod:`.bags`: ROS 1 ``.bag``, ROS 2
``.db3``/``.mcap`` or a bag directory) or a text file (:mod:`.files`: TUM, CSV, KITTI, EuRoC; ``auto``
tells them apart by their first lines). Every exception a reader raises on bad bytes is turned here into
a :class:`CheckError` naming the file. :func:`clean` removes (and counts) rows with NaN, duplicate
stamps or inside ``--skip-first``, and marks uninitialised covariances; :func:`check_covariances`
rejects a covariance that is not symmetric or not positive definite, naming the line (text files) or
the message index as stored (bags).

CSV format (one header line, comma separated, ``#`` lines ignored; column names are case-insensitive)::

    t, x, y[, z][, qx, qy, qz, qw | yaw][, cov_<a>_<b> ...][, nu_0 ... nu_<m-1>, S_<i>_<j> ...]

* ``t`` (alias ``time``, ``timestamp``): seconds. ``x y z``: metres (``z`` missing means 0).
* orientation: a unit quaternion ``qx qy qz qw``, or a planar heading ``yaw`` in radians, or nothing.
* covariance: ``cov_<a>_<b>`` with ``a, b`` in ``x y z roll pitch yaw`` (either order, e.g.
  ``cov_x_x``, ``cov_x_y``, ``cov_yaw_yaw``): the pose covariance in ROS order, rotational part about
  the world axes (rad^2). A dimension whose ``cov_<a>_<a>`` is absent carries no covariance; an absent
  off-diagonal entry is 0.
* innovations (optional, for NIS): ``nu_0 ... nu_<m-1>`` and the upper triangle ``S_<i>_<j>`` (i <= j)
  of the innovation covariance. A row whose ``nu`` is ``nan`` had no update (empty fields are not accepted).

Uninitialised covariances (bags and CSV alike): a message whose covariance is all zeros, or one
dimension of it whose variance is 0 or >= 1e5 (the ROS convention for "unknown"), is left out of the
consistency test of every block that uses that dimension, and counted; a dimension that is unknown in
every message carries no covariance at all.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .track import DIMS, CheckError

__all__ = ["CheckError", "read_track", "clean", "check_covariances", "covariance_validity", "is_bag",
           "first_not_positive_definite", "FORMATS", "UNKNOWN_VARIANCE"]

UNKNOWN_VARIANCE = 1e5
FORMATS = ("auto", "tum", "csv", "kitti", "euroc")
UNINITIALISED = "uninitialised covariance"


def is_bag(path):
    """True for a ROS 1 ``.bag``, a ROS 2 ``.mcap``/``.db3`` file or a ROS 2 bag directory."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").exists()
    return p.suffix in (".bag", ".mcap", ".db3")


def read_track(path, topic=None, *, progress=False, frame=None, fmt="auto"):
    """Read one track from a text file (``fmt`` auto, tum, csv, kitti, euroc) or (with ``topic``) a ROS bag
    (``frame``: the child frame to take from a ``tf2_msgs/TFMessage`` topic)."""
    from . import bags, files

    p = Path(path)
    if not p.exists():
        raise CheckError(f"{path}: no such file or directory")
    if is_bag(p):
        if not topic:
            topics = bags.bag_topics(p)
            raise CheckError(f"{path} is a bag: name the topic to read (--est/--truth); topics present: "
                             + bags.list_topics(topics))
        return bags.read_bag_track(p, topic, progress=progress, frame=frame)
    if topic:
        raise CheckError(f"{path}: a topic ({topic}) was given but the file is not a bag")
    if fmt not in FORMATS:
        raise CheckError(f"--format: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    if p.is_dir():
        raise CheckError(f"{path}: a directory that is not a ROS 2 bag (no metadata.yaml)")
    try:
        kind = files.sniff_format(p) if fmt == "auto" else fmt
        reader = {"tum": files.read_tum_track, "csv": files.read_csv_track, "kitti": files.read_kitti_track,
                  "euroc": files.read_euroc_track}[kind]
        return reader(p)
    except CheckError:
        raise
    except Exception as exc:  # noqa: BLE001 - the edge: whatever a parser raised, named with the file
        raise CheckError(f"{path}: cannot read as {fmt if fmt != 'auto' else 'a trajectory file'} "
                         f"({type(exc).__name__}: {str(exc)[:200]})") from None


# ------------------------------------------------------------------------------------------------
# cleaning and validation
# ------------------------------------------------------------------------------------------------
def covariance_validity(track):
    """``(N, 6)`` bool: the variance of dimension d in message i is usable (finite, > 0, < 1e5), or None."""
    if track.cov is None:
        return None
    diag = np.diagonal(track.cov, axis1=1, axis2=2)
    with np.errstate(invalid="ignore"):
        return np.isfinite(diag) & (diag > 0) & (diag < UNKNOWN_VARIANCE)


def clean(track, name, *, skip_first=0.0):
    """Drop and count rows that cannot be used; returns a new Track with ``exclusions`` filled in.

    Counted exclusions: ``nan`` (a non-finite time, position, orientation or used covariance entry),
    ``duplicate stamp`` (a stamp equal to an earlier one: the later row is dropped), ``skip-first`` (rows
    within ``skip_first`` seconds of the first stamp). Messages with an uninitialised covariance (see
    the module doc) stay for accuracy and are counted under ``uninitialised covariance``; the
    dimensions unknown in every message are marked uncovered. Stamps that go backwards are an error
    (the log is not in time order: sort it or fix the recorder), as is a track left with fewer than 2
    rows, or a quaternion that is not unit length (tolerance 1e-3; quaternions are then renormalised).
    """
    tr = track
    if len(tr) == 0:
        raise CheckError(f"{name} ({tr.source}): holds no poses")
    excl = dict(tr.exclusions)
    if tr.cov is not None:
        valid = covariance_validity(tr)
        covered = (tr.covered if tr.covered is not None else np.ones(6, bool)) & valid.any(axis=0)
        if not covered.any():
            tr = tr.take(np.arange(len(tr)))
            tr.cov, tr.covered = None, None
            if tr.kind != "csv":
                tr.meta["covariance"] = "all zeros or unknown (>= 1e5) in every message: not given"
        else:
            tr = tr.take(np.arange(len(tr)))
            tr.covered = covered
    ok = np.isfinite(tr.t) & np.all(np.isfinite(tr.p), axis=1)
    if tr.q is not None:
        ok &= np.all(np.isfinite(tr.q), axis=1)
    if tr.has_cov:
        idx = np.flatnonzero(tr.covered)
        C = tr.cov[:, idx[:, None], idx]
        bad_entry = ~np.isfinite(C.reshape(len(C), -1)).all(axis=1)
        ok &= ~bad_entry
    n_nan = int(np.count_nonzero(~ok))
    if n_nan:
        excl["nan"] = n_nan
        tr = tr.take(ok)
    if len(tr) and np.any(np.diff(tr.t) < 0):
        i = int(np.flatnonzero(np.diff(tr.t) < 0)[0]) + 1
        raise CheckError(f"{name} ({tr.source}): stamps go backwards at {tr.at(i)} (t = {tr.t[i]:.9f} s after "
                         f"{tr.t[i - 1]:.9f} s at {tr.at(i - 1)}); sort the log by time first")
    dup = np.concatenate([[False], np.diff(tr.t) == 0])
    if dup.any():
        excl["duplicate stamp"] = int(dup.sum())
        tr = tr.take(~dup)
    if skip_first and len(tr):
        early = tr.t < tr.t[0] + float(skip_first)
        if early.all():
            raise CheckError(f"--skip-first {skip_first:g}: {name} ({tr.source}) covers only "
                             f"{tr.t[-1] - tr.t[0]:.3f} s; nothing is left")
        if early.any():
            excl["skip-first"] = int(early.sum())
            tr = tr.take(~early)
    if len(tr) < 2:
        raise CheckError(f"{name} ({tr.source}): fewer than 2 usable poses after removing NaN/duplicate rows")
    if tr.q is not None:
        norms = np.linalg.norm(tr.q, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > 1e-3)
        if bad.size:
            i = int(bad[0])
            raise CheckError(f"{name} ({tr.source}): quaternion at {tr.at(i)} (t = {tr.t[i]:.9f} s) has norm "
                             f"{norms[i]:.6g}, expected 1")
        tr.q = tr.q / norms[:, None]
    if tr.has_cov:
        valid = covariance_validity(tr)[:, tr.covered]
        n_uninit = int(np.count_nonzero(~valid.all(axis=1)))
        if n_uninit:
            excl[UNINITIALISED] = n_uninit
    tr.exclusions = excl
    return tr


def first_not_positive_definite(C):
    """``None`` when every matrix of the stack ``C`` (k, n, n) is positive definite, else
    ``(i, smallest eigenvalue)`` of the first one that is not (batched Cholesky, then eigenvalues)."""
    if len(C) == 0:
        return None
    try:
        np.linalg.cholesky(C)
        return None
    except np.linalg.LinAlgError:
        w = np.linalg.eigvalsh(C)[:, 0]
        bad = np.flatnonzero(~(w > 0))
        i = int(bad[0]) if bad.size else int(np.argmin(w))
        return i, float(w[i])


def check_covariances(track, name):
    """Raise CheckError naming the first message whose used covariance is not symmetric or not positive
    definite (its line or stored message index, and its time); the same for innovation covariances S.
    Only the dimensions initialised in a message are tested (see the module doc)."""
    if track.S is not None:
        has = np.all(np.isfinite(track.nu), axis=1) & np.all(np.isfinite(track.S), axis=(1, 2))
        rows = np.flatnonzero(has)
        bad = first_not_positive_definite(track.S[rows])
        if bad is not None:
            i = int(rows[bad[0]])
            raise CheckError(f"{name} ({track.source}): innovation covariance S at {track.at(i)} (t = {track.t[i]:.9f} s) "
                             f"is not positive definite; smallest eigenvalue {bad[1]:.3g}")
    if not track.has_cov:
        return
    idx = np.flatnonzero(track.covered)
    C = track.cov[:, idx[:, None], idx]
    iu, ju = np.triu_indices(idx.size, 1)
    up, lo = C[:, iu, ju], C[:, ju, iu]          # the pairs P_ab, P_ba (a < b)
    asym = np.abs(up - lo)
    bad = np.any(asym > 1e-12 + 1e-9 * np.maximum(np.abs(up), np.abs(lo)), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise CheckError(f"{name} ({track.source}): covariance at {track.at(i)} (t = {track.t[i]:.9f} s) is not "
                         f"symmetric (max |P - P^T| = {asym[i].max():.3g})")
    valid = covariance_validity(track)[:, idx]
    patterns, which = np.unique(valid, axis=0, return_inverse=True)
    worst = None
    for k, pat in enumerate(patterns):          # one batch per set of initialised dimensions
        if not pat.any():
            continue
        rows = np.flatnonzero(which.ravel() == k)
        sub = np.flatnonzero(pat)
        got = first_not_positive_definite(C[rows][:, sub[:, None], sub])
        if got is not None and (worst is None or rows[got[0]] < worst[0]):
            worst = (int(rows[got[0]]), got[1], sub)
    if worst is not None:
        i, w, sub = worst
        dims = " ".join(DIMS[idx[j]] for j in sub)
        raise CheckError(f"{name} ({track.source}): covariance at {track.at(i)} (t = {track.t[i]:.9f} s) is not "
                         f"positive definite over ({dims}); smallest eigenvalue {w:.3g}")


def __getattr__(name):
    """The readers of :mod:`.files` and :mod:`.bags`, importable from here too."""
    from . import bags, files

    for mod in (files, bags):
        if name in mod.__all__:
            return getattr(mod, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
