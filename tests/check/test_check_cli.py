"""The command line: the four example commands of issue 14, outputs, exit statuses and one-line errors."""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lessonkit.check.cli import main
from lessonkit.check.synth import simulated_logs, write_bag, write_csv, write_tum

ROOT = Path(__file__).resolve().parents[2]


def _run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_example_1_ros1_bag_with_truth_topic_and_html_report(logdir, tmp_path, capsys):
    out = tmp_path / "report.html"
    js = tmp_path / "s.json"
    rc, stdout, _ = _run([ "check", str(logdir / "r_small.bag"), "--est", "/odometry/filtered",
                          "--truth", "/vicon/pose", "--out", str(out), "--json", str(js)], capsys)
    assert rc == 0
    s = json.loads(js.read_text())
    assert s["verdicts"]["position"]["verdict"] == "overconfident"
    assert s["alignment"]["mode"] == "none"
    page = out.read_text()
    assert page.count("<svg") >= 4 and 'data-verdict="overconfident"' in page
    # self-contained: no URL that a browser would fetch
    assert not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', page)
    assert "Protocol" in page and "N_eff" in page
    assert "overconfident" in stdout


def test_example_2_csv_against_tum_with_se_and_fail_on(logdir, tmp_path, capsys):
    js = tmp_path / "summary.json"
    argv = ["check", str(logdir / "r_small.csv"), "--truth", str(logdir / "r_small-gt.tum"), "--align", "se",
            "--json", str(js), "--fail-on", "overconfident"]
    rc, _, err = _run(argv, capsys)
    assert rc == 1 and "failing on overconfident" in err
    s = json.loads(js.read_text())
    assert s["fail_on"]["hit"] == ["overconfident"]
    assert s["alignment"]["mode"] == "se" and len(s["alignment"]["R"]) == 3
    assert s["nis"]["verdict"] == "overconfident"          # the CSV logs innovations
    honest = ["check", str(logdir / "honest.csv"), "--truth", str(logdir / "honest-gt.tum"), "--align", "se",
              "--json", str(js), "--fail-on", "overconfident,underconfident"]
    assert _run(honest, capsys)[0] == 0


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    d = tmp_path_factory.mktemp("campaign")
    for honesty in ("honest", "r_large"):
        (d / honesty / "runs").mkdir(parents=True)
        (d / honesty / "truth").mkdir()
        for k in range(12):
            T, E = simulated_logs(honesty, seed=300 + k, steps=300)
            write_csv(d / honesty / "runs" / f"run{k:02d}.csv", E)
            write_tum(d / honesty / "truth" / f"run{k:02d}.tum", T)
    return d


@pytest.mark.parametrize("honesty, verdict", [("honest", "consistent"), ("r_large", "underconfident")])
def test_example_3_campaign_directory_with_truth_dir(campaign, tmp_path, capsys, honesty, verdict):
    js = tmp_path / "c.json"
    out = tmp_path / "c.html"
    rc, _, _ = _run(["check", str(campaign / honesty / "runs"), "--truth-dir", str(campaign / honesty / "truth"),
                     "--json", str(js), "--out", str(out)], capsys)
    assert rc == 0
    s = json.loads(js.read_text())
    assert s["mode"] == "campaign" and len(s["runs"]) == 12
    pos = s["campaign"]["position"]
    assert pos["runs"] == 12 and pos["verdict"] == verdict
    assert pos["band_per_time"][0] < 2 < pos["band_per_time"][1]
    assert "Per-time NEES averaged over runs" in out.read_text()


def test_campaign_with_a_missing_truth_file(campaign, tmp_path, capsys):
    truth = tmp_path / "truth"
    truth.mkdir()
    (truth / "run00.tum").write_text((campaign / "honest" / "truth" / "run00.tum").read_text())
    rc, _, err = _run(["check", str(campaign / "honest" / "runs"), "--truth-dir", str(truth)], capsys)
    assert rc == 2 and "no truth file for run(s) run01" in err


@pytest.mark.parametrize("honesty, verdict", [("honest", "consistent"), ("r_small", "overconfident")])
def test_example_4_mcap_two_estimators_no_truth(tmp_path, capsys, honesty, verdict):
    a = simulated_logs(honesty, seed=4, truth_seed=9)[1]
    b = simulated_logs(honesty, seed=5, truth_seed=9)[1]
    write_bag(tmp_path / "fused", {"/odom": (a, "odometry"), "/amcl_pose": (b, "pose_cov")}, "mcap")
    js = tmp_path / "a.json"
    rc, _, _ = _run(["check", str(tmp_path / "fused" / "fused.mcap"), "--est", "/odom", "--against", "/amcl_pose",
                     "--json", str(js), "--out", str(tmp_path / "a.html")], capsys)
    assert rc == 0
    s = json.loads(js.read_text())
    assert s["mode"] == "against"
    assert s["verdicts"]["difference: position"]["verdict"] == verdict
    assert "independent" in s["difference"]["assumption"]


def test_tum_estimate_reports_accuracy_only_and_says_so(logdir, tmp_path, capsys):
    js = tmp_path / "t.json"
    rc, stdout, _ = _run(["check", str(logdir / "honest-est.tum"), "--truth", str(logdir / "honest-gt.tum"),
                          "--json", str(js), "--fail-on", "not-assessed"], capsys)
    s = json.loads(js.read_text())
    assert rc == 1 and s["verdicts"]["consistency"]["verdict"] == "not assessed"
    assert any("accuracy only" in n for n in s["notes"]) and "accuracy only" in stdout
    assert s["accuracy"]["ate_rmse_m"] > 0


@pytest.mark.parametrize("argv, match", [
    (["--est", "/nope", "--truth", "/vicon/pose"], "no topic '/nope'; topics present: /odometry/filtered"),
    (["--est", "/odometry/filtered", "--truth", "/vicon/pose", "--fail-on", "wrong"], "--fail-on: unknown verdict"),
    (["--est", "/odometry/filtered", "--truth", "/vicon/pose", "--t-offset", "100"], "no estimate stamp lies within"),
    (["--est", "/odometry/filtered", "--truth", "/vicon/pose", "--confidence", "2"], "--confidence"),
])
def test_user_errors_exit_2_with_one_line(logdir, capsys, argv, match):
    rc, _, err = _run(["check", str(logdir / "honest.bag")] + argv, capsys)
    assert rc == 2
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("lessonkit check: error:") and re.search(match, lines[0])
    assert "Traceback" not in err


def test_python_dash_m_lessonkit_runs_and_pyproject_declares_the_script(logdir, tmp_path):
    js = tmp_path / "m.json"
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-m", "lessonkit", "check", str(logdir / "heading_bias-db3"),
                           "--est", "/ekf/pose", "--truth", "/gt", "--json", str(js), "--quiet",
                           "--fail-on", "overconfident"], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 1, proc.stderr
    s = json.loads(js.read_text())
    assert s["verdicts"]["orientation"]["verdict"] == "overconfident"
    assert s["verdicts"]["position"]["verdict"] == "consistent"
    bad = subprocess.run([sys.executable, "-m", "lessonkit", "check", str(tmp_path / "none.bag")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert bad.returncode == 2 and bad.stderr.strip().count("\n") == 0 and "no such file" in bad.stderr
    import tomllib
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert meta["project"]["scripts"]["lessonkit"] == "lessonkit.__main__:main"
    assert "rosbags" in meta["project"]["optional-dependencies"]["check"]


def test_progress_on_long_bags_and_t_offset(logdir, tmp_path, capsys, monkeypatch):
    from lessonkit.check import bags
    monkeypatch.setattr(bags, "PROGRESS_MIN", 100)
    js = tmp_path / "p.json"
    rc, _, err = _run(["check", str(logdir / "honest.bag"), "--est", "/odometry/filtered", "--truth", "/vicon/pose",
                       "--json", str(js)], capsys)
    assert rc == 0 and "reading /odometry/filtered, /vicon/pose: 1200/1200 messages" in err
    # a clock offset between truth and estimate: no pair without --t-offset, every pair with it
    T, E = simulated_logs("honest", seed=1)
    T.t = T.t - 2.55
    write_csv(tmp_path / "e.csv", E)
    write_tum(tmp_path / "g.tum", T)
    assert _run(["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum")], capsys)[0] == 2
    rc, _, _ = _run(["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum"), "--t-offset", "2.55",
                     "--json", str(js)], capsys)
    assert rc == 0 and json.loads(js.read_text())["association"]["pairs"] == 600


def test_truth_from_tf_on_the_command_line(tmp_path, capsys):
    from lessonkit.check.synth import TF_CHILD

    T, E = simulated_logs("r_small", seed=21)
    write_bag(tmp_path / "run.bag", {"/odometry/filtered": (E, "odometry"), "/tf": (T, "tf")}, "ros1")
    js = tmp_path / "tf.json"
    rc, _, _ = _run(["check", str(tmp_path / "run.bag"), "--est", "/odometry/filtered", "--truth", "/tf",
                     "--truth-frame", TF_CHILD, "--json", str(js)], capsys)
    assert rc == 0
    s = json.loads(js.read_text())
    assert s["verdicts"]["position"]["verdict"] == "overconfident" and s["association"]["pairs"] == len(T)
    assert s["truth"]["source"].endswith(f"/tf[{TF_CHILD}]")
    rc, _, err = _run(["check", str(tmp_path / "run.bag"), "--est", "/odometry/filtered", "--truth", "/tf"], capsys)
    assert rc == 2 and "--truth-frame" in err


def test_interpolate_flag(tmp_path, capsys):
    T, E = simulated_logs("honest", seed=8)
    E.t = E.t + 0.04
    write_csv(tmp_path / "e.csv", E)
    write_tum(tmp_path / "g.tum", T)
    js = tmp_path / "i.json"
    rc, _, _ = _run(["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum"), "--interpolate",
                     "--t-max-diff", "0.065", "--json", str(js)], capsys)
    s = json.loads(js.read_text())
    assert rc == 0 and s["association"]["method"].startswith("interpolated") and s["association"]["pairs"] == 599
    assert any("interpolated at each estimate stamp" in p for p in s["protocol"])


def test_nis_from_an_innovations_csv_beside_a_bag(logdir, tmp_path, capsys):
    """ROS messages carry no innovations: a bag gets NIS from --innovations FILE.csv, and says so without one."""
    from lessonkit.check.synth import write_innovations_csv

    js = tmp_path / "n.json"
    rc, _, _ = _run(["check", str(logdir / "r_small.bag"), "--est", "/odometry/filtered", "--truth", "/vicon/pose",
                     "--json", str(js)], capsys)
    s = json.loads(js.read_text())
    assert "NIS" not in s["verdicts"] and any("--innovations" in n for n in s["notes"])
    for honesty, verdict in (("r_small", "overconfident"), ("honest", "consistent")):
        T, E = simulated_logs(honesty, seed=11)
        write_innovations_csv(tmp_path / f"{honesty}-innov.csv", E)
        rc, _, _ = _run(["check", str(logdir / f"{honesty}.bag"), "--est", "/odometry/filtered", "--truth", "/vicon/pose",
                         "--innovations", str(tmp_path / f"{honesty}-innov.csv"), "--json", str(js)], capsys)
        s = json.loads(js.read_text())
        assert rc == 0 and s["verdicts"]["NIS"]["verdict"] == verdict and s["nis"]["dof"] == 2
    rc, _, err = _run(["check", str(logdir / "honest.csv"), "--truth", str(logdir / "honest-gt.tum"),
                       "--innovations", str(tmp_path / "honest-innov.csv")], capsys)
    assert rc == 2 and "already logs innovations" in err
    (tmp_path / "bad.csv").write_text("t,x,nu_0,S_0_0\n0,1,1,1\n")
    rc, _, err = _run(["check", str(logdir / "honest.bag"), "--est", "/odometry/filtered", "--truth", "/vicon/pose",
                       "--innovations", str(tmp_path / "bad.csv")], capsys)
    assert rc == 2 and "holds only t, nu_* and S_*_* columns" in err
