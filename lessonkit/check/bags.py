"""ROS 1 and ROS 2 bags (SQLite3, MCAP) through rosbags, decoded into numpy without a ROS install.

Messages read: ``nav_msgs/Odometry`` and ``geometry_msgs/PoseWithCovarianceStamped`` (pose and 6x6
covariance), ``geometry_msgs/PoseStamped`` and ``geometry_msgs/TransformStamped`` (pose only), stamped by
``header.stamp``, and ``tf2_msgs/TFMessage`` (``/tf``) as truth: the transforms whose ``child_frame_id`` is
the frame named by ``frame`` (``--truth-frame``; a leading ``/`` is ignored). Each Track says what was
read (topic, type, the ``frame_id``s seen, messages) and keeps each row's message index in the topic as
stored, which error messages name. Any exception rosbags raises on a damaged bag becomes a
:class:`CheckError` naming the file.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .track import CheckError, Track

__all__ = ["bag_topics", "list_topics", "read_bag_track", "read_bag_tracks", "POSE_TYPES", "POSE_COV_TYPES", "TF_TYPE"]

POSE_COV_TYPES = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseWithCovarianceStamped")
TF_TYPE = "tf2_msgs/msg/TFMessage"
POSE_TYPES = POSE_COV_TYPES + ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/TransformStamped", TF_TYPE)
PROGRESS_MIN = 20000    # messages: a bag at least this long shows a progress line on stderr


def _damaged(path, exc):
    detail = " ".join(str(exc).split())[:200] or "no detail"
    return CheckError(f"{path}: cannot read as a ROS bag ({type(exc).__name__}: {detail}); "
                      "the file is damaged or not a bag")


def _reader(path):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    try:
        reader = AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # noqa: BLE001 - rosbags raises many error types for unreadable bags
        raise _damaged(path, exc) from None
    return reader


def list_topics(topics):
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
    try:
        return _read_bag_tracks(path, topics, progress=progress, frames=frames or {})
    except CheckError:
        raise
    except Exception as exc:  # noqa: BLE001 - a damaged bag: whatever rosbags or the decoder raised
        raise _damaged(path, exc) from None


def _read_bag_tracks(path, topics, *, progress, frames):
    reader = _reader(path)
    out = {}
    try:
        present = {c.topic: c.msgtype for c in reader.connections}
        for topic in topics:
            if topic not in present:
                raise CheckError(f"{path}: no topic {topic!r}; topics present: " + list_topics(present))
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
        fast = None
        if not any(present[t] == TF_TYPE for t in topics):
            try:
                fast = _mcap_fast(path, topics, conns)
            except Exception:  # noqa: BLE001 - anything the fast reader did not expect: rosbags reads it
                fast = None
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
            frames_seen = set()
            t, p, q, cov = _decode_groups(groups, n, msgtype, reader.is2,
                                          lambda raw, m=msgtype: reader.deserialize(raw, m), frames_seen)
            out[topic] = _bag_track(path, topic, msgtype, t, p, q, cov, frames_seen)
    finally:
        reader.close()
    return out


def _tf_track(path, topic, frame, raws, deserialize):
    """The transforms of ``frame`` (child_frame_id) in a /tf topic, as a pose-only Track."""
    want = frame.lstrip("/")
    t, p, q, seen, idx, parents = [], [], [], {}, [], set()
    for k, raw in enumerate(raws):
        for tf in deserialize(raw).transforms:
            child = tf.child_frame_id.lstrip("/")
            if child != want:
                seen.setdefault(child, tf.header.frame_id)
                continue
            st, tr, ro = tf.header.stamp, tf.transform.translation, tf.transform.rotation
            idx.append(k)
            parents.add(tf.header.frame_id)
            t.append(st.sec + st.nanosec * 1e-9)
            p.append((tr.x, tr.y, tr.z))
            q.append((ro.x, ro.y, ro.z, ro.w))
    if not t:
        listed = ", ".join(f"{c} (parent {par})" for c, par in sorted(seen.items())) or "(none)"
        raise CheckError(f"{path}: no transform with child frame {frame!r} on {topic}; child frames present: {listed}")
    return Track(t=np.asarray(t, float), p=np.asarray(p, float), q=np.asarray(q, float),
                 source=f"{path}:{topic}[{want}]", kind="TFMessage", index=np.asarray(idx, np.int64), where="message",
                 meta={"file": str(path), "topic": topic, "type": TF_TYPE, "frame_id": sorted(parents),
                       "child_frame_id": want, "messages": len(raws)})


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


def _bag_track(path, topic, msgtype, t, p, q, cov, frames_seen):
    """A Track of one topic; a covariance type carries its 6x6 covariances (which of them are
    uninitialised is decided by :func:`lessonkit.check.readers.clean`, the same rule as for CSV)."""
    track = Track(t=t, p=p, q=q, source=f"{path}:{topic}", kind=msgtype.split("/")[-1], where="message",
                  meta={"file": str(path), "topic": topic, "type": msgtype, "frame_id": sorted(frames_seen),
                        "messages": len(t)})
    if msgtype in POSE_COV_TYPES:
        track.cov, track.covered = cov.reshape(len(t), 6, 6), np.ones(6, dtype=bool)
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


def _decode_groups(groups, n, msgtype, ros2, deserialize, frames_seen=None):
    """Decode raw messages into arrays, vectorised when the layout allows, checked against rosbags.

    Both ROS 1 and ROS 2 (CDR, little endian) put the stamp's seconds at byte 4, nanoseconds at 8 and
    the frame_id length at 12. ``groups`` holds the messages of one length each, as rows of bytes; each
    group is read with numpy at fixed offsets, and its first and last messages are compared with
    rosbags' deserialiser. Any mismatch or unexpected layout falls back to deserialising every message
    of that group. ``frames_seen`` (a set) receives the ``header.frame_id`` strings.
    """
    frames_seen = set() if frames_seen is None else frames_seen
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
            flen = int(buf[0, 12:16].copy().view("<u4")[0])
            for row in np.unique(buf[:, 16:16 + flen], axis=0):
                frames_seen.add(row.tobytes().rstrip(b"\0").decode("utf-8", "replace"))
            t[idx], p[idx], q[idx] = tt, pp, qq
            if has_cov:
                cov[idx] = dbl[:, 7:43]
            continue
        for j, i in enumerate(idx):
            msg = deserialize(bytes(buf[j]))
            frames_seen.add(msg.header.frame_id)
            t[i], p[i], q[i], c = _fields(msg, msgtype)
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
