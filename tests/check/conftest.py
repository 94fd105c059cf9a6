"""Logs written once per session from lessonkit.sim runs of known honesty, in every format check reads."""
import pytest

from lessonkit.check.synth import HONESTY, simulated_logs, write_bag, write_csv, write_tum


@pytest.fixture(scope="session")
def logs():
    """``{honesty: (truth, estimate)}`` tracks, one seed each."""
    return {h: simulated_logs(h, seed=11) for h in HONESTY}


@pytest.fixture(scope="session")
def logdir(tmp_path_factory, logs):
    """A folder with, per honesty: a ROS 1 bag, a ROS 2 SQLite3 bag, an MCAP file, a CSV and TUM files."""
    d = tmp_path_factory.mktemp("check-logs")
    for h, (T, E) in logs.items():
        write_bag(d / f"{h}.bag", {"/odometry/filtered": (E, "odometry"), "/vicon/pose": (T, "pose")}, "ros1")
        write_bag(d / f"{h}-db3", {"/ekf/pose": (E, "pose_cov"), "/gt": (T, "transform")}, "ros2")
        write_bag(d / f"{h}-mcap", {"/odom": (E, "odometry"), "/truth": (T, "odometry")}, "mcap")
        write_csv(d / f"{h}.csv", E)
        write_tum(d / f"{h}-est.tum", E)
        write_tum(d / f"{h}-gt.tum", T)
    return d
