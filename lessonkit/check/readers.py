"""Readers: TUM files, CSV files with a documented header, ROS 1 bags and ROS 2 bags (SQLite3, MCAP).

Every reader returns a :class:`~lessonkit.check.track.Track`; :func:`clean` then removes (and counts)
rows with NaN, duplicate or out-of-order stamps, and :func:`check_covariances` rejects a covariance that
is not symmetric or not positive definite, naming the message index and its time.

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

ROS messages read: ``nav_msgs/Odometry`` and ``geometry_msgs/PoseWithCovarianceStamped`` (pose and 6x6
covariance), ``geometry_msgs/PoseStamped`` and ``geometry_msgs/TransformStamped`` (pose only), stamped
by ``header.stamp``, and ``tf2_msgs/TFMessage`` (``/tf``) as truth: the transforms whose
``child_frame_id`` is the frame named by ``frame`` (``--truth-frame``; a leading ``/`` is ignored), each
stamped by its own header. A covariance whose 36 entries are all zero is treated as "not given", and so is a
dimension whose variance is >= 1e5 in every message (the ROS convention for "unknown").
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from .track import DIMS, Track

__all__ = ["CheckError", "read_track", "read_tum_track", "read_csv_track", "read_bag_track", "bag_topics",
           "clean", "check_covariances", "is_bag"]

POSE_COV_TYPES = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseWithCovarianceStamped")
TF_TYPE = "tf2_msgs/msg/TFMessage"
POSE_TYPES = POSE_COV_TYPES + ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/TransformStamped", TF_TYPE)
UNKNOWN_VARIANCE = 1e5
PROGRESS_MIN = 20000    # messages: a bag at least this long shows a progress line on stderr


class CheckError(ValueError):
    """A user error (bad file, missing topic, bad data): the CLI prints its one-line message and exits 2."""


# ------------------------------------------------------------------------------------------------
# dispatch
# ------------------------------------------------------------------------------------------------
def is_bag(path):
    """True for a ROS 1 ``.bag``, a ROS 2 ``.mcap``/``.db3`` file or a ROS 2 bag directory."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").exists()
    return p.suffix in (".bag", ".mcap", ".db3")


def read_track(path, topic=None, *, progress=False, frame=None):
    """Read one track from a TUM file, a CSV file, or (with ``topic``) a ROS bag (``frame``: the child
    frame to take from a ``tf2_msgs/TFMessage`` topic)."""
    p = Path(path)
    if not p.exists():
        raise CheckError(f"{path}: no such file or directory")
    if is_bag(p):
        if not topic:
            topics = bag_topics(p)
            raise CheckError(f"{path} is a bag: name the topic to read (--est/--truth); topics present: "
                             + _list_topics(topics))
        return read_bag_track(p, topic, progress=progress, frame=frame)
    if topic:
        raise CheckError(f"{path}: a topic ({topic}) was given but the file is not a bag")
    with open(p, encoding="utf-8") as fh:
        first = ""
        for line in fh:
            if line.strip() and not line.startswith("#"):
                first = line
                break
    if "," in first and any(c.isalpha() for c in first):
        return read_csv_track(p)
    return read_tum_track(p)


# ------------------------------------------------------------------------------------------------
# TUM
# ------------------------------------------------------------------------------------------------
def read_tum_track(path):
    """A TUM file (``timestamp tx ty tz qx qy qz qw``): poses only, no covariance."""
    try:
        raw = _fast_table(path, None, 8)
        if raw is None:
            raw = np.loadtxt(path, comments="#", ndmin=2, dtype=float)
    except ValueError as exc:
        raise CheckError(f"{path}: not a TUM trajectory (timestamp tx ty tz qx qy qz qw per line): {exc}") from None
    if raw.size == 0:
        raise CheckError(f"{path}: holds no poses")
    if raw.shape[1] != 8:
        raise CheckError(f"{path}: expected 8 columns (timestamp tx ty tz qx qy qz qw), got {raw.shape[1]}")
    return Track(t=raw[:, 0].copy(), p=raw[:, 1:4].copy(), q=raw[:, 4:8].copy(), source=str(path), kind="tum")


# ------------------------------------------------------------------------------------------------
# CSV
# ------------------------------------------------------------------------------------------------
_TIME_NAMES = ("t", "time", "timestamp", "stamp")


def _fast_table(path, skip, ncols):
    """Parse a numeric table with numpy's C text parser; None when the text is not a clean
    rows x ncols table (then the caller uses np.loadtxt, which names the offending line).
    ``skip`` lines are dropped first (the CSV header); ``skip=None`` means whitespace-separated (TUM)."""
    import warnings

    try:   # pandas' C parser, when installed, is about 4x faster; strict: an empty field is an error
        import pandas as pd

        df = pd.read_csv(path, comment="#", header=None, skiprows=skip or 0, dtype=float, engine="c",
                         sep="," if skip is not None else r"\s+", keep_default_na=False,
                         na_values=["nan", "NaN", "NAN"], skip_blank_lines=True)
        if df.shape[1] == ncols:
            return df.to_numpy(dtype=float)
    except ImportError:
        pass
    except Exception:  # noqa: BLE001 - any parser complaint: fall through to the stricter paths
        pass
    with open(path, "rb") as fh:
        data = fh.read()
    pos = 0
    for _ in range(skip or 0):
        pos = data.find(b"\n", pos) + 1
        if pos == 0:
            return np.empty((0, ncols))
    body = data[pos:]
    if b"#" in body:   # comments between the rows: drop them line by line
        body = b"\n".join(ln for ln in body.split(b"\n") if not ln.lstrip().startswith(b"#"))
    if not body.strip():
        return np.empty((0, ncols))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            vals = np.fromstring(body.replace(b",", b" ").decode("ascii", "replace"), dtype=float, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    rows = sum(1 for ln in body.split(b"\n") if ln.strip()) if skip is None else None
    if skip is not None:   # CSV: ncols - 1 commas per row, no empty field
        if vals.size % ncols or body.count(b",") != (vals.size // ncols) * (ncols - 1) or b",," in body \
                or b",\n" in body or body.rstrip().endswith(b","):
            return None
    elif vals.size != rows * ncols or any(len(ln.split()) != ncols for ln in body.split(b"\n") if ln.strip()):
        return None
    return vals.reshape(-1, ncols)


def read_csv_track(path, *, innovations_only=False):
    """A CSV file with the header documented in this module.

    ``innovations_only``: a CSV of innovations alone (``t, nu_0 .., S_i_j ..``, no pose columns), the
    ``--innovations`` file that carries NIS beside a bag (ROS has no standard message for innovations).
    """
    with open(path, encoding="utf-8") as fh:
        header = None
        skip = 0
        for line in fh:
            skip += 1
            if line.strip() and not line.lstrip().startswith("#"):
                header = [c.strip().lower() for c in line.strip().split(",")]
                break
    if header is None:
        raise CheckError(f"{path}: empty CSV (no header line)")
    col = {name: i for i, name in enumerate(header)}
    if len(col) != len(header):
        raise CheckError(f"{path}: duplicate column names in the header")
    tname = next((n for n in _TIME_NAMES if n in col), None)
    if innovations_only:
        if tname is None or not any(n.startswith("nu_") for n in col):
            raise CheckError(f"{path}: an innovations CSV needs t (or time/timestamp), nu_0 .. and S_i_j columns; "
                             f"got {', '.join(header)}")
        extra = [n for n in col if n != tname and not n.startswith(("nu_", "s_"))]
        if extra:
            raise CheckError(f"{path}: an innovations CSV holds only t, nu_* and S_*_* columns; got {', '.join(extra)}")
    elif tname is None or "x" not in col or "y" not in col:
        raise CheckError(f"{path}: the CSV header needs t (or time/timestamp), x and y; got {', '.join(header)}")
    known = set(_TIME_NAMES) | {"x", "y", "z", "qx", "qy", "qz", "qw", "yaw"}
    cov_cols = {}
    nu_cols, s_cols = {}, {}
    for name, i in col.items():
        if name.startswith("cov_"):
            parts = name[4:].split("_")
            if len(parts) != 2 or parts[0] not in DIMS or parts[1] not in DIMS:
                raise CheckError(f"{path}: column {name!r}: expected cov_<a>_<b> with a, b in {' '.join(DIMS)}")
            a, b = DIMS.index(parts[0]), DIMS.index(parts[1])
            key = (min(a, b), max(a, b))
            if key in cov_cols:
                raise CheckError(f"{path}: column {name!r} repeats covariance entry {DIMS[key[0]]}/{DIMS[key[1]]}")
            cov_cols[key] = i
        elif name.startswith("nu_") and name[3:].isdigit():
            nu_cols[int(name[3:])] = i
        elif name.startswith("s_") and len(name.split("_")) == 3:
            _, a, b = name.split("_")
            if not (a.isdigit() and b.isdigit()):
                raise CheckError(f"{path}: column {name!r}: expected S_<i>_<j> with integer indices")
            s_cols[(min(int(a), int(b)), max(int(a), int(b)))] = i
        elif name not in known:
            raise CheckError(f"{path}: unknown column {name!r} (the CSV columns are listed by `lessonkit check --help`)")
    try:
        raw = _fast_table(path, skip, len(header))
        if raw is None:
            raw = np.loadtxt(path, delimiter=",", comments="#", skiprows=skip, ndmin=2, dtype=float)
    except ValueError as exc:
        raise CheckError(f"{path}: a data row is not {len(header)} comma-separated numbers: {exc}") from None
    if raw.size == 0:
        raise CheckError(f"{path}: holds no rows after the header")
    if raw.shape[1] != len(header):
        raise CheckError(f"{path}: {raw.shape[1]} columns in the data but {len(header)} in the header")
    N = raw.shape[0]
    t = raw[:, col[tname]].copy()
    p = np.zeros((N, 3))
    if not innovations_only:
        p[:, 0], p[:, 1] = raw[:, col["x"]], raw[:, col["y"]]
    if "z" in col:
        p[:, 2] = raw[:, col["z"]]
    q = None
    if all(k in col for k in ("qx", "qy", "qz", "qw")):
        q = raw[:, [col["qx"], col["qy"], col["qz"], col["qw"]]].copy()
    elif "yaw" in col:
        half = raw[:, col["yaw"]] / 2.0
        q = np.column_stack([np.zeros(N), np.zeros(N), np.sin(half), np.cos(half)])
    elif any(k in col for k in ("qx", "qy", "qz", "qw")):
        raise CheckError(f"{path}: an orientation needs all four of qx, qy, qz, qw (or a yaw column)")
    cov = covered = None
    if cov_cols:
        covered = np.zeros(6, dtype=bool)
        for (a, b) in cov_cols:
            if a == b:
                covered[a] = True
        for (a, b) in cov_cols:
            if a != b and not (covered[a] and covered[b]):
                raise CheckError(f"{path}: cov_{DIMS[a]}_{DIMS[b]} given without both variances "
                                 f"cov_{DIMS[a]}_{DIMS[a]} and cov_{DIMS[b]}_{DIMS[b]}")
        if q is None and covered[3:].any():
            raise CheckError(f"{path}: orientation covariance given but no orientation (qx..qw or yaw)")
        cov = np.zeros((N, 6, 6))
        for (a, b), i in cov_cols.items():
            cov[:, a, b] = cov[:, b, a] = raw[:, i]
    nu = S = None
    if nu_cols:
        m = len(nu_cols)
        if sorted(nu_cols) != list(range(m)):
            raise CheckError(f"{path}: innovation columns must be nu_0 ... nu_{m - 1}")
        need = {(i, j) for i in range(m) for j in range(i, m)}
        if set(s_cols) != need:
            raise CheckError(f"{path}: innovations nu_0..nu_{m - 1} need the upper triangle S_i_j (i <= j) of "
                             f"their covariance; missing {sorted(need - set(s_cols))}")
        nu = raw[:, [nu_cols[i] for i in range(m)]].copy()
        S = np.zeros((N, m, m))
        for (i, j), c in s_cols.items():
            S[:, i, j] = S[:, j, i] = raw[:, c]
    elif s_cols:
        raise CheckError(f"{path}: S_i_j columns given without innovations nu_0 ...")
    if innovations_only:
        return Track(t=t, p=p, nu=nu, S=S, source=str(path), kind="innovations csv")
    return Track(t=t, p=p, q=q, cov=cov, covered=covered, nu=nu, S=S, source=str(path), kind="csv")


# ------------------------------------------------------------------------------------------------
# ROS bags through rosbags
# ------------------------------------------------------------------------------------------------
def _reader(path):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    try:
        reader = AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # rosbags raises several error types for unreadable bags
        raise CheckError(f"{path}: cannot open as a ROS bag: {exc}") from None
    return reader


def _list_topics(topics):
    if not topics:
        return "(none)"
    return ", ".join(f"{name} [{typ}]" for name, typ in sorted(topics.items()))


def bag_topics(path):
    """``{topic: msgtype}`` of a bag."""
    reader = _reader(path)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def read_bag_track(path, topic, *, progress=False, frame=None):
    """Read ``topic`` of a ROS 1 / ROS 2 (SQLite3 or MCAP) bag into a Track."""
    return read_bag_tracks(path, [topic], progress=progress, frames={topic: frame} if frame else None)[topic]


def read_bag_tracks(path, topics, *, progress=False, frames=None):
    """Read several topics of one bag in a single pass: ``{topic: Track}``.

    ``frames`` maps a ``tf2_msgs/TFMessage`` topic to the child frame to extract from it.
    """
    frames = frames or {}
    reader = _reader(path)
    out = {}
    try:
        present = {c.topic: c.msgtype for c in reader.connections}
        for topic in topics:
            if topic not in present:
                raise CheckError(f"{path}: no topic {topic!r}; topics present: " + _list_topics(present))
            if present[topic] not in POSE_TYPES:
                raise CheckError(f"{path}: topic {topic} has type {present[topic]}; expected one of "
                                 f"{', '.join(POSE_TYPES)}")
            if present[topic] == TF_TYPE and not frames.get(topic):
                raise CheckError(f"{path}: topic {topic} is a tf2_msgs/TFMessage: name the child frame that carries "
                                 "the truth with --truth-frame FRAME")
            if frames.get(topic) and present[topic] != TF_TYPE:
                raise CheckError(f"{path}: --truth-frame applies to a tf2_msgs/TFMessage topic; {topic} is a "
                                 f"{present[topic]}")
        conns = [c for c in reader.connections if c.topic in topics]
        total = sum(c.msgcount for c in conns)
        show = progress and total >= PROGRESS_MIN
        step = max(total // 20, 1)
        fast = _mcap_fast(path, topics, conns) if not any(present[t] == TF_TYPE for t in topics) else None
        raws = {topic: [] for topic in topics}
        if fast is None:
            for k, (conn, _, raw) in enumerate(reader.messages(connections=conns), 1):
                raws[conn.topic].append(bytes(raw))
                if show and k % step == 0:
                    print(f"\r  reading {', '.join(topics)}: {k}/{total} messages", end="", file=sys.stderr, flush=True)
        if show:
            print(f"\r  reading {', '.join(topics)}: {total}/{total} messages", file=sys.stderr, flush=True)
        for topic in topics:
            msgtype = present[topic]
            if msgtype == TF_TYPE:
                out[topic] = _tf_track(path, topic, frames[topic], raws[topic],
                                       lambda raw, m=msgtype: reader.deserialize(raw, m))
                continue
            n, groups = fast[topic] if fast is not None else (len(raws[topic]), _groups(raws[topic]))
            t, p, q, cov = _decode_groups(groups, n, msgtype, reader.is2,
                                          lambda raw, m=msgtype: reader.deserialize(raw, m))
            out[topic] = _bag_track(path, topic, msgtype, t, p, q, cov)
    finally:
        reader.close()
    return out


def _tf_track(path, topic, frame, raws, deserialize):
    """The transforms of ``frame`` (child_frame_id) in a /tf topic, as a pose-only Track."""
    want = frame.lstrip("/")
    t, p, q, seen = [], [], [], {}
    for raw in raws:
        for tf in deserialize(raw).transforms:
            child = tf.child_frame_id.lstrip("/")
            if child != want:
                seen.setdefault(child, tf.header.frame_id)
                continue
            st, tr, ro = tf.header.stamp, tf.transform.translation, tf.transform.rotation
            t.append(st.sec + st.nanosec * 1e-9)
            p.append((tr.x, tr.y, tr.z))
            q.append((ro.x, ro.y, ro.z, ro.w))
    if not t:
        listed = ", ".join(f"{c} (parent {par})" for c, par in sorted(seen.items())) or "(none)"
        raise CheckError(f"{path}: no transform with child frame {frame!r} on {topic}; child frames present: {listed}")
    return Track(t=np.asarray(t, float), p=np.asarray(p, float), q=np.asarray(q, float),
                 source=f"{path}:{topic}[{want}]", kind="TFMessage")


def _mcap_files(path):
    p = Path(path)
    if p.is_file():
        return [p] if p.suffix == ".mcap" else []
    files = sorted(p.glob("*.mcap"))
    return files if files and not list(p.glob("*.db3")) else []


def _mcap_fast(path, topics, conns):
    """Payload rows of ``topics`` straight from the MCAP file (:mod:`.mcap_raw`): ``{topic: (n, groups)}``,
    or None when the bag is not a single MCAP file, uses a feature that reader does not handle, or the
    message counts differ from rosbags'."""
    from .mcap_raw import read_mcap_rows

    files = _mcap_files(path)
    if len(files) != 1:
        return None
    got = read_mcap_rows(files[0], topics)
    if got is None:
        return None
    want = {}
    for c in conns:
        want[c.topic] = want.get(c.topic, 0) + c.msgcount
    if any(got[t][0].size != want.get(t, 0) for t in topics):
        return None
    return {t: (got[t][0].size, got[t][1]) for t in topics}


def _bag_track(path, topic, msgtype, t, p, q, cov):
    has_cov = msgtype in POSE_COV_TYPES
    k = len(t)
    t, p, q = t[:k], p[:k], q[:k]
    track = Track(t=t, p=p, q=q, source=f"{path}:{topic}", kind=msgtype.split("/")[-1])
    if has_cov:
        C = cov.reshape(k, 6, 6)
        if np.any(C != 0):
            diag = np.diagonal(C, axis1=1, axis2=2)
            covered = ~np.all((diag == 0) | (diag >= UNKNOWN_VARIANCE), axis=0)
            track.cov, track.covered = C, covered
    return track


def _fields(msg, msgtype):
    """(t, position (3,), quaternion xyzw (4,), covariance (36,) or None) of one deserialised message."""
    st = msg.header.stamp
    if msgtype == "geometry_msgs/msg/TransformStamped":
        pos, ori, cov = msg.transform.translation, msg.transform.rotation, None
    elif msgtype == "geometry_msgs/msg/PoseStamped":
        pos, ori, cov = msg.pose.position, msg.pose.orientation, None
    else:
        pos, ori, cov = msg.pose.pose.position, msg.pose.pose.orientation, np.asarray(msg.pose.covariance, float)
    return st.sec + st.nanosec * 1e-9, (pos.x, pos.y, pos.z), (ori.x, ori.y, ori.z, ori.w), cov


# strings after the header's frame_id, and doubles read after them, per message type
_LAYOUT = {"nav_msgs/msg/Odometry": (1, 43), "geometry_msgs/msg/PoseWithCovarianceStamped": (0, 43),
           "geometry_msgs/msg/PoseStamped": (0, 7), "geometry_msgs/msg/TransformStamped": (1, 7)}


def _groups(raws):
    """Raw messages grouped by length: ``[(indices (m,), rows uint8 (m, L)), ...]``."""
    n = len(raws)
    lengths = np.fromiter((len(r) for r in raws), dtype=np.int64, count=n)
    out = []
    for L in np.unique(lengths):
        idx = np.flatnonzero(lengths == L)
        out.append((idx, np.frombuffer(b"".join(raws[i] for i in idx), dtype=np.uint8).reshape(len(idx), int(L))))
    return out


def _decode(raws, msgtype, ros2, deserialize):
    """Decode a list of raw messages (see :func:`_decode_groups`)."""
    return _decode_groups(_groups(raws), len(raws), msgtype, ros2, deserialize)


def _decode_groups(groups, n, msgtype, ros2, deserialize):
    """Decode raw messages into arrays, vectorised when the layout allows, checked against rosbags.

    Both ROS 1 and ROS 2 (CDR, little endian) put the stamp's seconds at byte 4, nanoseconds at 8 and
    the frame_id length at 12. ``groups`` holds the messages of one length each, as rows of bytes; each
    group is read with numpy at fixed offsets, and its first and last messages are compared with
    rosbags' deserialiser. Any mismatch or unexpected layout falls back to deserialising every message
    of that group.
    """
    has_cov = msgtype in POSE_COV_TYPES
    t, p, q = np.empty(n), np.empty((n, 3)), np.empty((n, 4))
    cov = np.empty((n, 36)) if has_cov else None
    extra, ndbl = _LAYOUT[msgtype]
    for idx, buf in groups:
        L = buf.shape[1]
        ok = (not ros2 or (L >= 2 and buf[0, 0] == 0 and buf[0, 1] == 1))
        off = _offsets(buf, extra, ros2) if ok else None
        if off is not None and off + 8 * ndbl <= L:
            sec = buf[:, 4:8].copy().view("<i4" if ros2 else "<u4")[:, 0].astype(float)
            nsec = buf[:, 8:12].copy().view("<u4")[:, 0].astype(float)
            dbl = buf[:, off:off + 8 * ndbl].copy().view("<f8")
            tt, pp, qq = sec + nsec * 1e-9, dbl[:, :3], dbl[:, 3:7]
            for j in (0, len(idx) - 1):
                ref = _fields(deserialize(bytes(buf[j])), msgtype)
                ok &= bool(ref[0] == tt[j] and np.array_equal(ref[1], pp[j]) and np.array_equal(ref[2], qq[j])
                           and (ref[3] is None or np.array_equal(ref[3], dbl[j, 7:43])))
        else:
            ok = False
        if ok:
            t[idx], p[idx], q[idx] = tt, pp, qq
            if has_cov:
                cov[idx] = dbl[:, 7:43]
            continue
        for j, i in enumerate(idx):
            t[i], p[i], q[i], c = _fields(deserialize(bytes(buf[j])), msgtype)
            if has_cov:
                cov[i] = c
    return t, p, q, cov


def _offsets(buf, extra, ros2):
    """Byte offset of the first double after the header (and ``extra`` strings), or None when the
    string lengths differ within the group."""
    pos = 12
    for _ in range(1 + extra):
        if ros2:
            pos += (-(pos - 4)) % 4
        if pos + 4 > buf.shape[1]:
            return None
        lens = buf[:, pos:pos + 4].copy().view("<u4")[:, 0]
        if np.any(lens != lens[0]):
            return None
        pos += 4 + int(lens[0])
    if ros2:
        pos += (-(pos - 4)) % 8
    return pos


# ------------------------------------------------------------------------------------------------
# cleaning and validation
# ------------------------------------------------------------------------------------------------
def clean(track, name):
    """Drop and count rows that cannot be used; returns a new Track with ``exclusions`` filled in.

    Counted exclusions: ``nan`` (a non-finite time, position, orientation or used covariance entry),
    ``duplicate stamp`` (a stamp equal to an earlier one: the later row is dropped). Stamps that go
    backwards are an error (the log is not in time order: sort it or fix the recorder), as is a track
    left with fewer than 2 rows, or a quaternion that is not unit length (tolerance 1e-3; quaternions
    are then renormalised).
    """
    tr = track
    if len(tr) == 0:
        raise CheckError(f"{name} ({tr.source}): holds no poses")
    ok = np.isfinite(tr.t) & np.all(np.isfinite(tr.p), axis=1)
    if tr.q is not None:
        ok &= np.all(np.isfinite(tr.q), axis=1)
    if tr.has_cov:
        idx = np.flatnonzero(tr.covered)
        C = tr.cov if idx.size == 6 else tr.cov[:, idx[:, None], idx]
        ok &= np.isfinite(C.reshape(len(C), -1).sum(axis=1))   # a NaN or inf anywhere makes the sum non-finite
    excl = dict(tr.exclusions)
    n_nan = int(np.count_nonzero(~ok))
    if n_nan:
        excl["nan"] = n_nan
        tr = tr.take(ok)
    if len(tr) and np.any(np.diff(tr.t) < 0):
        i = int(np.flatnonzero(np.diff(tr.t) < 0)[0]) + 1
        raise CheckError(f"{name} ({tr.source}): stamps go backwards at row {i} (t = {tr.t[i]:.9f} s after "
                         f"{tr.t[i - 1]:.9f} s); sort the log by time first")
    dup = np.concatenate([[False], np.diff(tr.t) == 0])
    if dup.any():
        excl["duplicate stamp"] = int(dup.sum())
        tr = tr.take(~dup)
    if len(tr) < 2:
        raise CheckError(f"{name} ({tr.source}): fewer than 2 usable poses after removing NaN/duplicate rows")
    if tr.q is not None:
        norms = np.linalg.norm(tr.q, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > 1e-3)
        if bad.size:
            i = int(bad[0])
            raise CheckError(f"{name} ({tr.source}): quaternion at row {i} (t = {tr.t[i]:.9f} s) has norm "
                             f"{norms[i]:.6g}, expected 1")
        tr.q = tr.q / norms[:, None]
    tr.exclusions = excl
    return tr


def check_covariances(track, name):
    """Raise CheckError naming the first message whose used covariance block is not symmetric or not
    positive definite (message index in the cleaned track and its time)."""
    _check_innovation_covariances(track, name)
    if not track.has_cov:
        return
    idx = np.flatnonzero(track.covered)
    C = track.cov if idx.size == 6 else track.cov[:, idx[:, None], idx]
    iu, ju = np.triu_indices(idx.size, 1)
    up, lo = C[:, iu, ju], C[:, ju, iu]          # the pairs P_ab, P_ba (a < b)
    asym = np.abs(up - lo)
    bad = np.any(asym > 1e-12 + 1e-9 * np.maximum(np.abs(up), np.abs(lo)), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise CheckError(f"{name} ({track.source}): covariance of message {i} (t = {track.t[i]:.9f} s) is not "
                         f"symmetric (max |P - P^T| = {asym[i].max():.3g})")
    # batched Cholesky: numpy raises for the whole batch, so find the offender with eigenvalues
    try:
        np.linalg.cholesky(C)
    except np.linalg.LinAlgError:
        w = np.linalg.eigvalsh(C)[:, 0]
        i = int(np.flatnonzero(w <= 0)[0]) if np.any(w <= 0) else int(np.argmin(w))
        dims = " ".join(DIMS[j] for j in idx)
        raise CheckError(f"{name} ({track.source}): covariance of message {i} (t = {track.t[i]:.9f} s) is not "
                         f"positive definite over ({dims}); smallest eigenvalue {w[i]:.3g}") from None
def _check_innovation_covariances(track, name):
    """Raise CheckError naming the first row whose innovation covariance S is not positive definite."""
    if track.S is None:
        return
    has = np.all(np.isfinite(track.nu), axis=1) & np.all(np.isfinite(track.S), axis=(1, 2))
    Sv = track.S[has]
    try:
        np.linalg.cholesky(Sv)
    except np.linalg.LinAlgError:
        w = np.linalg.eigvalsh(Sv)[:, 0]
        i = int(np.flatnonzero(has)[int(np.argmin(w))])
        raise CheckError(f"{name} ({track.source}): innovation covariance S of row {i} (t = {track.t[i]:.9f} s) "
                         f"is not positive definite; smallest eigenvalue {w.min():.3g}") from None


def _source_name(path):
    return os.fspath(path)
