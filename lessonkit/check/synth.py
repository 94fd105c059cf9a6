"""Synthetic estimator logs with known honesty, and writers for every format ``lessonkit check`` reads.

:func:`simulated_logs` runs the course's constant-velocity Kalman filter (``lessonkit.sim``) in the plane
with position measurements, plus a scalar heading filter fed by a compass, and returns ``(truth,
estimate)`` tracks. ``honesty`` picks what the filter believes:

* ``'honest'``: the filter's R equals the sensor's;
* ``'r_small'``: R 10x too small (overconfident); ``'r_large'``: R 10x too large (underconfident);
* ``'heading_bias'``: honest, but the reported heading carries a constant bias of 4 heading sigmas.

Writers: :func:`write_csv`, :func:`write_tum` (poses only), :func:`write_innovations_csv` and :func:`write_bag` (ROS 1 ``.bag``, ROS 2
SQLite3 or MCAP through rosbags' writers and typestores).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sim import POSITION_AXES, STATE_ORDER, constant_velocity, run_filter, simulate_measurements, simulate_truth
from .track import DIMS, Track

__all__ = ["simulated_logs", "write_csv", "write_tum", "write_bag", "write_innovations_csv", "HONESTY"]

HONESTY = ("honest", "r_small", "r_large", "heading_bias")
PLANAR_VAR = 1e-6   # variance written for the unused z / roll / pitch dimensions


def _state(**values):
    """A constant-velocity state vector in :data:`lessonkit.sim.STATE_ORDER`, given by name."""
    return np.array([values[name] for name in STATE_ORDER], dtype=float)


def _yaw_quat(yaw):
    return np.column_stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)])


def simulated_logs(honesty="honest", steps=600, dt=0.1, seed=0, t0=1000.0, innovations=True, truth_seed=None):
    """``(truth, estimate)`` Tracks of one simulated planar run (see module doc).

    ``truth_seed`` (default: ``seed``) draws the true trajectory and the heading random walk; ``seed``
    draws the sensors' noise, so two calls with one ``truth_seed`` and two ``seed`` values give two
    estimators of the same truth with independent errors.
    """
    if honesty not in HONESTY:
        raise ValueError(f"honesty: expected one of {HONESTY}, got {honesty!r}")
    rng_truth = np.random.default_rng(seed if truth_seed is None else truth_seed)
    rng = np.random.default_rng([seed, 7])
    model = constant_velocity(dt=dt, q=0.5, r=0.25)
    ix, iy = POSITION_AXES
    x0 = _state(x=0.0, vx=1.5, y=0.0, vy=0.5)
    truth = simulate_truth(model, steps, rng_truth, x0=x0)
    z = simulate_measurements(truth, model.H, model.R, rng)
    r_f = {"r_small": 0.1, "r_large": 10.0}.get(honesty, 1.0) * model.r
    P0 = np.diag(_state(x=0.25, vx=0.1, y=0.25, vy=0.1))
    x_init = x0 + np.sqrt(np.diag(P0)) * rng.standard_normal(4)
    run = run_filter(model, z, x_init, P0, R=r_f * np.eye(2))
    # heading: random walk with a compass (scalar Kalman filter, honest)
    q_h, r_h = (0.02**2) * dt, 0.05**2
    yaw = np.cumsum(np.sqrt(q_h) * rng_truth.standard_normal(steps))
    comp = yaw + np.sqrt(r_h) * rng.standard_normal(steps)
    yh, ph = np.empty(steps), np.empty(steps)
    m_, p_ = comp[0], r_h
    for k in range(steps):
        if k:
            p_ = p_ + q_h
            g = p_ / (p_ + r_h)
            m_ = m_ + g * (comp[k] - m_)
            p_ = (1 - g) * p_
        yh[k], ph[k] = m_, p_
    if honesty == "heading_bias":
        yh = yh + 4.0 * np.sqrt(ph.mean())
    t = t0 + dt * np.arange(steps)
    pt = np.column_stack([truth[:, ix], truth[:, iy], np.zeros(steps)])
    pe = np.column_stack([run.estimates[:, ix], run.estimates[:, iy], np.zeros(steps)])
    cov = np.zeros((steps, 6, 6))
    pos = list(POSITION_AXES)
    cov[:, :2, :2] = run.P[:, pos][:, :, pos]
    cov[:, 2, 2] = cov[:, 3, 3] = cov[:, 4, 4] = PLANAR_VAR
    cov[:, 5, 5] = ph
    T = Track(t=t, p=pt, q=_yaw_quat(yaw), source=f"sim:{honesty}:truth", kind="sim")
    E = Track(t=t.copy(), p=pe, q=_yaw_quat(yh), cov=cov, covered=np.ones(6, dtype=bool),
              source=f"sim:{honesty}", kind="sim")
    if innovations:
        E.nu, E.S = run.innovations.copy(), run.S.copy()
    return T, E


# ------------------------------------------------------------------------------------------------
# files
# ------------------------------------------------------------------------------------------------
def write_tum(path, track):
    """TUM file of the track's poses (no covariance)."""
    q = track.q if track.q is not None else np.tile([0.0, 0.0, 0.0, 1.0], (len(track), 1))
    np.savetxt(path, np.column_stack([track.t, track.p, q]), fmt="%.17g",
               header="timestamp tx ty tz qx qy qz qw")


def write_csv(path, track, *, planar_cov=True, innovations=True):
    """CSV with the documented header: t, x, y, z, qx..qw, the covariance's upper triangle, [nu, S]."""
    cols = ["t", "x", "y", "z"]
    data = [track.t, track.p[:, 0], track.p[:, 1], track.p[:, 2]]
    if track.q is not None:
        cols += ["qx", "qy", "qz", "qw"]
        data += [track.q[:, i] for i in range(4)]
    if track.cov is not None:
        for a in range(6):
            for b in range(a, 6):
                if not (track.covered[a] and track.covered[b]):
                    continue
                cols.append(f"cov_{DIMS[a]}_{DIMS[b]}")
                data.append(track.cov[:, a, b])
    if innovations and track.nu is not None:
        m = track.nu.shape[1]
        cols += [f"nu_{i}" for i in range(m)]
        data += [track.nu[:, i] for i in range(m)]
        for i in range(m):
            for j in range(i, m):
                cols.append(f"S_{i}_{j}")
                data.append(track.S[:, i, j])
    np.savetxt(path, np.column_stack(data), delimiter=",", fmt="%.17g", header=",".join(cols), comments="")


def write_innovations_csv(path, track):
    """CSV of the track's innovations alone (``t, nu_0 .., S_i_j ..``), the ``--innovations`` file."""
    m = track.nu.shape[1]
    cols = ["t"] + [f"nu_{i}" for i in range(m)] + [f"S_{i}_{j}" for i in range(m) for j in range(i, m)]
    data = [track.t] + [track.nu[:, i] for i in range(m)] + [track.S[:, i, j] for i in range(m) for j in range(i, m)]
    np.savetxt(path, np.column_stack(data), delimiter=",", fmt="%.17g", header=",".join(cols), comments="")


def _stamp(typestore, t):
    Time = typestore.types["builtin_interfaces/msg/Time"]
    sec = int(np.floor(t))
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1000000000)


def _message(typestore, kind, track, k, frame="map", child="base_link"):
    if kind == "tf":
        child = TF_CHILD
    ts = typestore.types
    Header = ts["std_msgs/msg/Header"]
    Point, Quat = ts["geometry_msgs/msg/Point"], ts["geometry_msgs/msg/Quaternion"]
    Pose = ts["geometry_msgs/msg/Pose"]
    if "seq" in Header.__dataclass_fields__:  # ROS 1 headers carry a sequence number
        header = Header(seq=k, stamp=_stamp(typestore, track.t[k]), frame_id=frame)
    else:
        header = Header(stamp=_stamp(typestore, track.t[k]), frame_id=frame)
    q = track.q[k] if track.q is not None else (0.0, 0.0, 0.0, 1.0)
    pose = Pose(position=Point(x=float(track.p[k, 0]), y=float(track.p[k, 1]), z=float(track.p[k, 2])),
                orientation=Quat(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))
    cov = (track.cov[k].reshape(36) if track.cov is not None else np.zeros(36)).astype(np.float64)
    if kind == "odometry":
        PWC, TWC, Twist, V3 = (ts["geometry_msgs/msg/PoseWithCovariance"], ts["geometry_msgs/msg/TwistWithCovariance"],
                               ts["geometry_msgs/msg/Twist"], ts["geometry_msgs/msg/Vector3"])
        z3 = V3(x=0.0, y=0.0, z=0.0)
        return ts["nav_msgs/msg/Odometry"](header=header, child_frame_id=child, pose=PWC(pose=pose, covariance=cov),
                                           twist=TWC(twist=Twist(linear=z3, angular=z3), covariance=np.zeros(36)))
    if kind == "pose_cov":
        PWC = ts["geometry_msgs/msg/PoseWithCovariance"]
        return ts["geometry_msgs/msg/PoseWithCovarianceStamped"](header=header, pose=PWC(pose=pose, covariance=cov))
    if kind == "pose":
        return ts["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
    if kind == "tf":   # a /tf message: the truth's transform plus an unrelated one (odom -> base_link)
        V3, Tf, TS = ts["geometry_msgs/msg/Vector3"], ts["geometry_msgs/msg/Transform"], ts["geometry_msgs/msg/TransformStamped"]
        gt = TS(header=header, child_frame_id=child,
                transform=Tf(translation=V3(x=pose.position.x, y=pose.position.y, z=pose.position.z),
                             rotation=pose.orientation))
        if "seq" in Header.__dataclass_fields__:
            oh = Header(seq=k, stamp=header.stamp, frame_id="odom")
        else:
            oh = Header(stamp=header.stamp, frame_id="odom")
        other = TS(header=oh, child_frame_id="base_link", transform=Tf(
            translation=V3(x=0.0, y=0.0, z=0.0), rotation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)))
        return ts["tf2_msgs/msg/TFMessage"](transforms=[other, gt])
    if kind == "transform":
        V3, Tf = ts["geometry_msgs/msg/Vector3"], ts["geometry_msgs/msg/Transform"]
        tf = Tf(translation=V3(x=pose.position.x, y=pose.position.y, z=pose.position.z), rotation=pose.orientation)
        return ts["geometry_msgs/msg/TransformStamped"](header=header, child_frame_id=child, transform=tf)
    raise ValueError(f"kind: expected odometry, pose_cov, pose, transform or tf, got {kind!r}")


_TYPES = {"odometry": "nav_msgs/msg/Odometry", "pose_cov": "geometry_msgs/msg/PoseWithCovarianceStamped",
          "pose": "geometry_msgs/msg/PoseStamped", "transform": "geometry_msgs/msg/TransformStamped",
          "tf": "tf2_msgs/msg/TFMessage"}
TF_CHILD = "base_link_gt"   # child frame of the truth's transform in a written /tf topic


def write_bag(path, topics, fmt="ros2", *, compress=False, frames=None):
    """Write ``topics`` = ``{name: (track, kind)}`` to a bag; ``fmt`` in ``ros1``, ``ros2`` (SQLite3), ``mcap``.

    ``kind`` is ``odometry``, ``pose_cov``, ``pose``, ``transform`` or ``tf`` (a ``tf2_msgs/TFMessage``
    holding the track as ``map -> base_link_gt`` beside an unrelated ``odom -> base_link``). For ``ros2``/``mcap`` the path is
    the bag directory rosbags creates (holding ``metadata.yaml`` and the ``.db3``/``.mcap`` file).
    ``compress``: ROS 2 storage compression (zstd chunks in MCAP, as ``ros2 bag record`` writes by default).
    ``frames``: ``{topic: header.frame_id}`` (default ``map`` for every topic).
    Returns the path of the file or directory to hand to ``lessonkit check``.
    """
    frames = frames or {}
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    if fmt == "ros1":
        from rosbags.rosbag1 import Writer

        store = get_typestore(Stores.ROS1_NOETIC)
        if "tf2_msgs/msg/TFMessage" not in store.types:   # not in rosbags' Noetic store: register it
            from rosbags.typesys import get_types_from_msg

            store.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"))
        with Writer(path) as w:
            conns = {n: w.add_connection(n, _TYPES[k], typestore=store) for n, (_, k) in topics.items()}
            events = _events(topics)
            for _, name, k in events:
                tr, kind = topics[name]
                msg = _message(store, kind, tr, k, frame=frames.get(name, "map"))
                w.write(conns[name], int(round(tr.t[k] * 1e9)), store.serialize_ros1(msg, _TYPES[kind]))
        return path
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = get_typestore(Stores.ROS2_HUMBLE)
    plugin = {"ros2": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[fmt]
    w = Writer(path, version=9, storage_plugin=plugin)
    if compress:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode

        w.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with w:
        conns = {n: w.add_connection(n, _TYPES[k], typestore=store) for n, (_, k) in topics.items()}
        for _, name, k in _events(topics):
            tr, kind = topics[name]
            msg = _message(store, kind, tr, k, frame=frames.get(name, "map"))
            w.write(conns[name], int(round(tr.t[k] * 1e9)), store.serialize_cdr(msg, _TYPES[kind]))
    return path


def _events(topics):
    ev = [(float(tr.t[k]), name, k) for name, (tr, _) in topics.items() for k in range(len(tr))]
    ev.sort()
    return ev
