"""Readers: every format gives back what was written; bad input is an error that says what and where."""
import numpy as np
import pytest

from lessonkit.check.readers import CheckError, bag_topics, check_covariances, clean, read_track
from lessonkit.check.synth import write_bag
from lessonkit.check.track import Track


def _same(a, b, cov=True):
    np.testing.assert_allclose(a.t, b.t, atol=1e-9)
    np.testing.assert_allclose(a.p, b.p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(a.q * b.q, axis=1)), 1.0, atol=1e-12)
    if cov:
        np.testing.assert_allclose(a.cov, b.cov, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name, topic, truth_topic", [
    ("honest.bag", "/odometry/filtered", "/vicon/pose"),            # ROS 1, Odometry + PoseStamped
    ("honest-db3", "/ekf/pose", "/gt"),                             # ROS 2 SQLite3, PoseWithCovarianceStamped + TransformStamped
    ("honest-mcap/honest-mcap.mcap", "/odom", "/truth"),            # MCAP file, Odometry + Odometry
])
def test_bags_round_trip(logdir, logs, name, topic, truth_topic):
    T, E = logs["honest"]
    est = read_track(logdir / name, topic)
    _same(est, E)
    assert est.covered.all()
    truth = read_track(logdir / name, truth_topic)
    _same(truth, T, cov=False)


def test_csv_round_trip_with_innovations(logdir, logs):
    T, E = logs["honest"]
    tr = read_track(logdir / "honest.csv")
    _same(tr, E)
    np.testing.assert_array_equal(np.isnan(tr.nu), np.isnan(E.nu))
    np.testing.assert_allclose(tr.S, E.S, rtol=1e-15)


def test_csv_with_some_covariance_entries_and_a_yaw_column(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("# planar, position covariance only\ntime,x,y,yaw,cov_x_x,cov_y_x,cov_y_y\n"
                 "0.0,1,2,0.5,0.04,0.01,0.09\n0.1,1.1,2,0.5,0.04,0.0,0.09\n")
    tr = read_track(f)
    assert tr.covered.tolist() == [True, True, False, False, False, False]
    assert tr.cov[0, 0, 1] == tr.cov[0, 1, 0] == 0.01
    np.testing.assert_allclose(tr.q[0], [0, 0, np.sin(0.25), np.cos(0.25)])


def test_tum_has_no_covariance(logdir):
    tr = read_track(logdir / "honest-gt.tum")
    assert tr.cov is None and not tr.has_cov and len(tr) == 600


def test_missing_topic_lists_the_topics_present(logdir):
    with pytest.raises(CheckError) as err:
        read_track(logdir / "honest.bag", "/odom")
    msg = str(err.value)
    assert "no topic '/odom'" in msg
    assert "/odometry/filtered [nav_msgs/msg/Odometry]" in msg and "/vicon/pose [geometry_msgs/msg/PoseStamped]" in msg
    assert bag_topics(logdir / "honest-db3") == {"/ekf/pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
                                                 "/gt": "geometry_msgs/msg/TransformStamped"}


def test_a_bag_without_a_topic_asks_for_one(logdir):
    with pytest.raises(CheckError, match="name the topic.*/odom \\[nav_msgs/msg/Odometry\\]"):
        read_track(logdir / "honest-mcap")


def _with_cov(cov, n=5):
    t = np.arange(n) * 0.1
    C = np.tile(np.eye(6) * 0.01, (n, 1, 1))
    C[3] = cov
    return Track(t=t, p=np.zeros((n, 3)), q=np.tile([0, 0, 0, 1.0], (n, 1)), cov=C, covered=np.ones(6, bool), source="x",
                 where="message")


def test_non_symmetric_covariance_names_message_and_time(tmp_path, logs):
    T, E = logs["honest"]
    bad = E.take(np.arange(50))
    bad.cov = bad.cov.copy()
    bad.cov[17, 0, 1] += 0.5
    write_bag(tmp_path / "b", {"/odom": (bad, "odometry")}, "mcap")
    tr = clean(read_track(tmp_path / "b", "/odom"), "estimate")
    with pytest.raises(CheckError, match=r"message 17 \(t = 1001\.700000000 s\) is not symmetric"):
        check_covariances(tr, "estimate")


def test_non_positive_definite_covariance_names_message_and_time():
    C = np.eye(6) * 0.01
    C[0, 1] = C[1, 0] = 0.02     # |rho| > 1
    with pytest.raises(CheckError, match=r"message 3 \(t = 0\.300000000 s\) is not positive definite.*eigenvalue -0\.01"):
        check_covariances(_with_cov(C), "estimate")


def test_nan_and_duplicate_rows_are_counted_exclusions(tmp_path):
    f = tmp_path / "e.csv"
    f.write_text("t,x,y,cov_x_x,cov_y_y\n0,0,0,1,1\n0.1,nan,0,1,1\n0.2,0,0,1,1\n0.2,5,5,1,1\n0.3,0,0,nan,1\n0.4,0,0,1,1\n")
    tr = clean(read_track(f), "estimate")
    assert tr.exclusions == {"nan": 2, "duplicate stamp": 1}
    assert tr.t.tolist() == [0, 0.2, 0.4]
    assert tr.p[1].tolist() == [0, 0, 0]           # the first of the duplicates is kept


def test_stamps_going_backwards_is_an_error(tmp_path):
    f = tmp_path / "e.csv"
    f.write_text("t,x,y\n0,0,0\n0.2,0,0\n0.1,0,0\n")
    with pytest.raises(CheckError, match=r"stamps go backwards at line 4 \(t = 0\.100000000 s"):
        clean(read_track(f), "estimate")


@pytest.mark.parametrize("text, match", [
    ("t,x,y,speed\n0,0,0,1\n", "unknown column 'speed'"),
    ("t,x\n0,0\n", "needs t .*x and y"),
    ("t,x,y,cov_x_y\n0,0,0,1\n", "cov_x_y given without both variances"),
    ("t,x,y,qx,qy\n0,0,0,0,0\n", "all four of qx, qy, qz, qw"),
    ("t,x,y,nu_0,nu_1,S_0_0\n0,0,0,1,1,1\n", "upper triangle S_i_j"),
    ("t,x,y\n0,0\n", "comma-separated numbers|columns in the data"),
    ("t,x,y,cov_x_q\n0,0,0,1\n", "cov_<a>_<b>"),
])
def test_bad_csv_headers_and_rows(tmp_path, text, match):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(CheckError, match=match):
        read_track(f)


def test_non_unit_quaternion_is_an_error(tmp_path):
    f = tmp_path / "q.csv"
    f.write_text("t,x,y,qx,qy,qz,qw\n0,0,0,0,0,0,1\n1,0,0,0,0,0,2\n")
    with pytest.raises(CheckError, match="quaternion at line 3 .* norm 2"):
        clean(read_track(f), "truth")


def test_missing_file_and_a_topic_for_a_plain_file(tmp_path, logdir):
    with pytest.raises(CheckError, match="no such file"):
        read_track(tmp_path / "nope.csv")
    with pytest.raises(CheckError, match="not a bag"):
        read_track(logdir / "honest.csv", "/odom")


@pytest.mark.parametrize("name, topic", [("honest.bag", "/odometry/filtered"), ("honest.bag", "/vicon/pose"),
                                         ("honest-db3", "/ekf/pose"), ("honest-db3", "/gt"),
                                         ("honest-mcap", "/odom")])
def test_vectorised_decoding_equals_rosbags_deserialiser(logdir, name, topic):
    from rosbags.highlevel import AnyReader
    from lessonkit.check import bags as B

    with AnyReader([logdir / name]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        msgtype = conns[0].msgtype
        raws = [bytes(r) for _, _, r in reader.messages(connections=conns)]
        calls = []

        def deser(raw):
            calls.append(1)
            return reader.deserialize(raw, msgtype)

        t, p, q, cov = B._decode_groups(B._groups(raws), len(raws), msgtype, reader.is2, deser)
        assert len(calls) == 2                      # only the two spot checks: the fast path was taken
        for i in (0, 7, len(raws) - 1):
            ref = B._fields(reader.deserialize(raws[i], msgtype), msgtype)
            assert ref[0] == t[i] and list(ref[1]) == p[i].tolist() and list(ref[2]) == q[i].tolist()
            if cov is not None:
                assert ref[3].tolist() == cov[i].tolist()

        # a deserialiser that disagrees with the fixed offsets forces the message-by-message path
        def shifted(raw):
            msg = reader.deserialize(raw, msgtype)
            msg.header.stamp.sec += 1
            return msg

        t2, *_ = B._decode_groups(B._groups(raws), len(raws), msgtype, reader.is2, shifted)
        np.testing.assert_allclose(t2, t + 1.0)


def test_nis_rows_without_update_or_with_nan_s_are_counted(tmp_path):
    from lessonkit.check.analysis import nis_stats
    f = tmp_path / "n.csv"
    rows = ["t,x,y,nu_0,S_0_0"] + [f"{k * 0.1},0,0,{(-1) ** k * 0.9},1" for k in range(40)]
    rows[5] = "0.4,0,0,nan,1"
    rows[9] = "0.8,0,0,0.5,nan"
    f.write_text("\n".join(rows) + "\n")
    tr = clean(read_track(f), "estimate")
    check_covariances(tr, "estimate")
    st = nis_stats(tr)
    assert st["rows_without_update"] == 1 and st["rows_excluded_nan_S"] == 1 and st["samples"] == 38
    assert st["mean"] == pytest.approx(0.81)


def test_fast_parsers_give_exactly_the_floats_numpy_parses(logdir):
    csv = read_track(logdir / "r_large.csv")
    raw = np.loadtxt(logdir / "r_large.csv", delimiter=",", skiprows=1)
    assert np.array_equal(csv.t, raw[:, 0]) and np.array_equal(csv.p, raw[:, 1:4])
    tum = read_track(logdir / "r_large-gt.tum")
    raw = np.loadtxt(logdir / "r_large-gt.tum")
    assert np.array_equal(tum.p, raw[:, 1:4]) and np.array_equal(tum.q, raw[:, 4:8])


@pytest.fixture(scope="module")
def zstd_mcap(tmp_path_factory, logs):
    """An MCAP bag with zstd-compressed chunks (what ``ros2 bag record`` writes by default)."""
    T, E = logs["r_small"]
    d = tmp_path_factory.mktemp("zstd") / "z"
    write_bag(d, {"/odom": (E, "odometry"), "/truth": (T, "pose")}, "mcap", compress=True)
    f = d / "z.mcap"
    assert b"zstd" in f.read_bytes()[:4096]
    return f


@pytest.mark.parametrize("name", ["honest-mcap/honest-mcap.mcap", "r_small-mcap/r_small-mcap.mcap", "zstd"])
def test_mcap_rows_equal_rosbags_payloads_message_for_message(logdir, zstd_mcap, name):
    """The numpy MCAP reader returns, for each topic, exactly the payload bytes (and log-time order)
    rosbags' reader yields, from uncompressed and from zstd-compressed chunks."""
    from rosbags.highlevel import AnyReader

    from lessonkit.check.mcap_raw import read_mcap_rows

    if name == "zstd":
        name = zstd_mcap
    got = read_mcap_rows(logdir / name, ["/odom", "/truth"])
    assert got is not None
    with AnyReader([logdir / name]) as reader:
        for topic in ("/odom", "/truth"):
            conns = [c for c in reader.connections if c.topic == topic]
            ref = [(ts, bytes(raw)) for _, ts, raw in reader.messages(connections=conns)]
            times, groups = got[topic]
            rows = [None] * len(ref)
            for pos, block in groups:
                for k, i in enumerate(pos):
                    rows[i] = block[k].tobytes()
            assert times.tolist() == [ts for ts, _ in ref]
            assert rows == [raw for _, raw in ref]


def test_read_bag_takes_the_mcap_fast_path_and_falls_back_on_what_it_cannot_read(logdir, logs, monkeypatch, tmp_path):
    from lessonkit.check import mcap_raw
    from lessonkit.check import bags as R

    calls = []
    real = mcap_raw.read_mcap_rows
    monkeypatch.setattr(mcap_raw, "read_mcap_rows", lambda *a: calls.append(1) or real(*a))
    fast = R.read_bag_tracks(logdir / "honest-mcap", ["/odom", "/truth"])
    assert calls == [1]
    # not an MCAP file this reader handles (e.g. compressed chunks): None, and rosbags reads it
    monkeypatch.setattr(mcap_raw, "read_mcap_rows", lambda *a: None)
    slow = R.read_bag_tracks(logdir / "honest-mcap", ["/odom", "/truth"])
    for topic in ("/odom", "/truth"):
        np.testing.assert_array_equal(fast[topic].t, slow[topic].t)
        np.testing.assert_array_equal(fast[topic].p, slow[topic].p)
        np.testing.assert_array_equal(fast[topic].cov, slow[topic].cov)
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x06" + (10**9).to_bytes(8, "little"))
    assert real(bad, ["/odom"]) is None


@pytest.mark.parametrize("fmt", ["ros1", "ros2", "mcap"])
def test_truth_from_tf_by_child_frame(tmp_path, logs, fmt):
    """/tf (tf2_msgs/TFMessage, written with rosbags) holding the truth as map -> base_link_gt beside an
    unrelated odom -> base_link: --truth-frame picks the truth's transforms."""
    from lessonkit.check.synth import TF_CHILD

    T, E = logs["honest"]
    name = tmp_path / ("tf.bag" if fmt == "ros1" else "tf")
    write_bag(name, {"/odom": (E, "odometry"), "/tf": (T, "tf")}, fmt)
    truth = read_track(name, "/tf", frame=TF_CHILD)
    _same(truth, T, cov=False)
    assert read_track(name, "/tf", frame="/" + TF_CHILD).t.size == len(T)
    with pytest.raises(CheckError, match=r"no transform with child frame 'gps'.*base_link \(parent odom\), base_link_gt \(parent map\)"):
        read_track(name, "/tf", frame="gps")
    with pytest.raises(CheckError, match="name the child frame.*--truth-frame"):
        read_track(name, "/tf")
    with pytest.raises(CheckError, match="--truth-frame applies to a tf2_msgs/TFMessage topic"):
        read_track(name, "/odom", frame="x")


def _lz4_copy(src, dst):
    """Rewrite an uncompressed MCAP file with lz4-compressed chunks (rosbags writes zstd only). The
    MessageIndex offsets count from the uncompressed records, so they stay valid; the summary's
    ChunkIndex offsets go stale, which this reader does not use."""
    import struct

    import lz4.frame

    data = src.read_bytes()
    out, pos = [data[:8]], 8
    while pos + 9 <= len(data):
        op, length = struct.unpack_from("<BQ", data, pos)
        body = data[pos + 9:pos + 9 + length]
        if op == 0x06:
            start, end, usize, crc = struct.unpack_from("<QQQI", body, 0)
            n, = struct.unpack_from("<I", body, 28)
            assert body[32:32 + n] == b""
            rlen, = struct.unpack_from("<Q", body, 32 + n)
            comp = lz4.frame.compress(body[40 + n:40 + n + rlen])
            body = struct.pack("<QQQI", start, end, usize, crc) + struct.pack("<I", 3) + b"lz4" \
                + struct.pack("<Q", len(comp)) + comp
        out.append(struct.pack("<BQ", op, len(body)) + body)
        pos += 9 + length
        if op == 0x02:
            break
    out.append(data[pos:])
    dst.write_bytes(b"".join(out))


def test_mcap_rows_from_lz4_chunks_equal_the_uncompressed_ones(logdir, tmp_path):
    from lessonkit.check.mcap_raw import read_mcap_rows

    src = logdir / "honest-mcap" / "honest-mcap.mcap"
    _lz4_copy(src, tmp_path / "lz4.mcap")
    assert b"lz4" in (tmp_path / "lz4.mcap").read_bytes()[:4096]
    a = read_mcap_rows(src, ["/odom", "/truth"])
    b = read_mcap_rows(tmp_path / "lz4.mcap", ["/odom", "/truth"])
    assert b is not None
    for topic in ("/odom", "/truth"):
        assert a[topic][0].tolist() == b[topic][0].tolist()
        rows_a = {int(i): r.tobytes() for pos, blk in a[topic][1] for i, r in zip(pos, blk)}
        rows_b = {int(i): r.tobytes() for pos, blk in b[topic][1] for i, r in zip(pos, blk)}
        assert rows_a == rows_b and len(rows_a) == 600
