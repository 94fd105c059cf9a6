"""Chapter 5 (Monte Carlo campaigns): the numbers the page glues, against the lesson's figures (or the
corrected ones), the verdicts it states in words, and its from-scratch harness against lessonkit.

Lesson tolerances are half a unit of the lesson's last quoted digit.
"""
from __future__ import annotations

import ast
import math

import numpy as np
import pytest
from scipy import stats

import lessonkit as lk
from book_paths import BOOK, prose_source

CH = "05-monte-carlo"

# (glue name, lesson figure, tolerance)
LESSON = [
    ("ch5_bench_new", 0.45, 5e-3),
    ("ch5_bench_old", 0.50, 5e-3),
    ("ch5_w_sqrtM", 7.071, 5e-4),
    ("ch5_w_se", 0.01414, 5e-6),
    ("ch5_z", 1.96, 5e-3),
    ("ch5_w_half", 0.02772, 5e-6),
    ("ch5_w_mse_lo", 0.2223, 5e-5),
    ("ch5_w_mse_hi", 0.2777, 5e-5),
    ("ch5_w_rmse", 0.50, 5e-3),
    ("ch5_w_rmse_lo", 0.471, 5e-4),
    ("ch5_w_rmse_hi", 0.527, 5e-4),
    ("ch5_w_runs_half", 200, 0),
    ("ch5_w_runs_half_abs", 200, 0),
    ("ch5_w_runs_quarter", 800, 0),
    ("ch5_w_cost_half", 4, 0),
    ("ch5_w_ratio", 4.0, 5e-2),
    ("ch5_w_sigma", 2, 5e-1),
    ("ch5_p_unpaired", 0.02, 5e-3),
    ("ch5_p_cov_term", 2 * 0.9 * 0.01, 5e-4),
    ("ch5_p_paired", 0.002, 5e-4),
    ("ch5_p_factor", 10, 5e-1),          # "ten times smaller"
]


@pytest.fixture(scope="module")
def g(glue):
    return glue[CH]


@pytest.mark.parametrize("name, figure, tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_lesson_figures(g, name, figure, tol):
    assert g[name] == pytest.approx(figure, abs=tol if tol else 1e-12)


def test_worked_example_is_self_consistent(g):
    # the interval is mse -/+ z s / sqrt(M), and the RMSE interval its square root
    se = g["ch5_w_s"] / math.sqrt(g["ch5_w_runs"])
    assert g["ch5_w_se"] == pytest.approx(se, rel=1e-12)
    assert g["ch5_w_mse_lo"] == pytest.approx(g["ch5_w_mse"] - g["ch5_z"] * se, rel=1e-12)
    assert g["ch5_w_rmse_lo"] ** 2 == pytest.approx(g["ch5_w_mse_lo"], rel=1e-12)
    assert g["ch5_w_rmse_hi"] ** 2 == pytest.approx(g["ch5_w_mse_hi"], rel=1e-12)
    # halving and quartering the interval: 4x and 16x the runs
    assert g["ch5_w_runs_half"] == 4 * g["ch5_w_runs"]
    assert g["ch5_w_runs_quarter"] == 16 * g["ch5_w_runs"]
    assert g["ch5_w_verdict"] == "overconfident"
    # one run's RMSE spread (delta method) is twice the bench gap: the bench comparison was noise
    assert g["ch5_w_single_rmse_sd"] == pytest.approx(0.1, abs=5e-3)
    assert g["ch5_w_sd_over_gap"] == pytest.approx(2, abs=1e-9)


def test_the_s_slip_is_corrected_and_computed(g):
    # Gaussian 2-D errors with equal axes: squared norm ~ scaled chi2(2), coefficient of variation 1
    assert g["ch5_cv_2dof"] == pytest.approx(1.0, abs=1e-12)
    assert g["ch5_s_gauss"] == pytest.approx(g["ch5_w_mse"], rel=1e-12)
    # the lesson's CV of 0.4 is a chi-square with 12.5 dof: an average of about 6 squared errors
    assert g["ch5_w_cv"] == pytest.approx(0.4, abs=1e-12)
    assert g["ch5_w_cv_dof"] == pytest.approx(12.5, abs=1e-9)
    assert round(g["ch5_w_cv_errors"]) == 6
    # the honest campaign's own spread: CV between 1 (equal axes) and sqrt(2), and its sample CV near it
    assert 1 - 1e-9 <= g["ch5_r_cv_theory"] <= math.sqrt(2) + 1e-9
    for cv in (g["ch5_r_cv50"], g["ch5_r_cv"]):
        assert 0.7 < cv < 1.3
    # so a 50-run interval is more than twice as wide (relative) as the hand example's
    assert g["ch5_r_rel50"] > 2 * g["ch5_w_rel"]
    half50 = g["ch5_z"] * g["ch5_r_s50"] / math.sqrt(g["ch5_w_runs"])
    assert g["ch5_r_hi50"] - g["ch5_r_lo50"] == pytest.approx(2 * half50, rel=1e-9)
    assert g["ch5_r_rlo50"] == pytest.approx(math.sqrt(g["ch5_r_lo50"]), rel=1e-12)
    # four times the runs roughly halve the interval (s is itself estimated, so not exactly)
    assert g["ch5_r_runs_ratio"] == 4
    assert 1.5 < g["ch5_r_width_ratio"] < 2.5
    inside = g["ch5_r_lo"] <= g["ch5_r_claimed_mse"] <= g["ch5_r_hi"]
    assert g["ch5_r_claim_inside"] == ("lies inside it" if inside else "lies outside it")
    # the bootstrap interval sits to the right of the normal one (the squared errors are right-skewed)
    assert g["ch5_r_boot_hi"] > g["ch5_r_hi50"]


def test_campaign_verdicts(g):
    lo, hi = lk.chi2_band(4, runs=int(g["ch5_c_runs"]))
    assert (g["ch5_c_band_lo"], g["ch5_c_band_hi"]) == pytest.approx((lo, hi), rel=1e-12)
    assert g["ch5_c_verdict_h"] == "consistent" and lo <= g["ch5_c_nees_h"] <= hi
    assert g["ch5_c_verdict_x"] == "overconfident" and g["ch5_c_nees_x"] > hi
    # accuracy barely changes, honesty does
    assert 0 < g["ch5_c_rmse_pct"] < 5
    assert g["ch5_c_claim_ratio_h"] == pytest.approx(1.0, abs=0.05)
    assert g["ch5_c_claim_ratio_x"] > 1.15
    # one-run comparisons crown the wrong filter on a sizeable share of seeds
    assert 5 < g["ch5_c_wrong_wins"] < 50
    # overlay: about 5 % of honest errors outside the 95 % ellipse, many more for the mis-tuned one
    assert g["ch5_c_out_h"] < 10 and g["ch5_c_out_x"] > 2 * g["ch5_c_out_h"]


def test_axis_diagnosis(g):
    M = int(g["ch5_c_runs"])
    lo, hi = stats.chi2.ppf([0.025, 0.975], M - 1) / (M - 1)
    assert (g["ch5_c_ratio_lo"], g["ch5_c_ratio_hi"]) == pytest.approx((lo, hi), rel=1e-12)
    assert lo <= g["ch5_c_ratio_hx"] <= hi and lo <= g["ch5_c_ratio_hy"] <= hi
    assert g["ch5_c_ratio_h_in"] == "both inside"
    assert g["ch5_c_ratio_xx"] > hi and lo <= g["ch5_c_ratio_xy"] <= hi
    assert g["ch5_c_ratio_x_in"] == "outside the range on x and inside it on y"
    assert g["ch5_c_sigma_xx"] == pytest.approx(math.sqrt(g["ch5_c_ratio_xx"]), rel=1e-12)


def test_pairing_on_the_page(g):
    assert g["ch5_c_rho"] > 0.8
    assert g["ch5_c_reduction"] > 5
    assert g["ch5_c_ci_p_lo"] > 0                                   # the gap is resolved
    assert g["ch5_c_width_ratio"] == pytest.approx(math.sqrt(g["ch5_c_reduction"]), rel=1e-9)
    # check-yourself: rho = 0.8 buys 1 / (1 - rho) = 5
    assert g["ch5_q_gain"] == pytest.approx(5, abs=1e-9)
    assert g["ch5_q_need"] == lk.runs_for_ci_width(g["ch5_q_target"], s=g["ch5_q_s"])


def test_circular_initial_errors(g):
    assert g["ch5_s_verdict_right"] == "overconfident"
    assert g["ch5_s_nees_right"] > g["ch5_s_hi"]
    assert g["ch5_s_verdict_circ"] == "consistent"
    assert g["ch5_s_lo"] <= g["ch5_s_nees_circ"] <= g["ch5_s_hi"]


def test_shared_covariance_and_speed(g):
    assert g["ch5_f_shared"] == 1.0 and g["ch5_f_shared_md"] == "shared"
    assert g["ch5_f_gated_shared"] == 0.0 and g["ch5_f_gated_md"] == "per-run"
    assert g["ch5_f_nees_diff"] < 1e-9                      # the batched filter matches filterpy
    assert g["ch5_f_speedup"] > 1
    assert g["ch5_scratch_diff"] < 1e-12                    # the page's own harness matches lessonkit


# --------------------------------------------------------------------------------------------------
# the chapter's from-scratch code, run here against lessonkit on other inputs
# --------------------------------------------------------------------------------------------------
def _chapter_functions(marker):
    """Execute the imports and function definitions of the chapter's code cell containing `marker`."""
    import jupytext

    nb = jupytext.read(str(BOOK / f"{CH}.md"))
    cells = [c for c in nb.cells if c.cell_type == "code" and marker in c.source]
    assert len(cells) == 1, f"expected one code cell with {marker!r}"
    tree = ast.parse(cells[0].source)
    keep = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom, ast.FunctionDef))]
    ns: dict = {}
    exec(compile(ast.Module(body=keep, type_ignores=[]), f"{CH}.md", "exec"), ns)
    return ns


def test_from_scratch_harness_agrees_with_lessonkit():
    ns = _chapter_functions("def campaign_report")
    rng = np.random.default_rng(7)
    for M, T, k in ((30, 12, 2), (5, 3, 3)):
        E = rng.normal(size=(M, T, k)) * [1.0, 0.5, 2.0][:k]
        band, rmse, C = ns["campaign_report"](E, step=T // 2)
        lib = lk.rmse_band(E)
        np.testing.assert_allclose(band, lib.bands, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(rmse, lib.rmse, rtol=1e-12)
        np.testing.assert_allclose(C, lk.empirical_covariance(E[:, T // 2]), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(C, np.cov(E[:, T // 2], rowvar=False), rtol=1e-12, atol=1e-14)
    sq = rng.chisquare(2, size=40) * 0.3
    (lo, hi), (rlo, rhi) = ns["mse_rmse_ci"](sq)
    lib = lk.mse_confidence_interval(sq)
    assert (lo, hi) == pytest.approx(lib["mse_ci"], rel=1e-12)
    assert (rlo, rhi) == pytest.approx(lib["rmse_ci"], rel=1e-12)
    # and the 90 % interval too
    (lo90, hi90), _ = ns["mse_rmse_ci"](sq, confidence=0.90)
    assert (lo90, hi90) == pytest.approx(lk.mse_confidence_interval(sq, 0.90)["mse_ci"], rel=1e-12)


def test_campaign_your_own_filter_section(glue):
    """The harness section: filterpy's EKF and UKF on the same draws, verdicts computed, and the harness
    held to the batched filter. (Every figure's image is checked book-wide in test_glued_figures.py.)"""
    g = glue[CH]
    assert g["ch5_h_runs"] == 200 and g["ch5_h_same"] == 1.0
    lo, hi = lk.chi2_band(4, runs=200)
    assert (g["ch5_h_lo"], g["ch5_h_hi"]) == pytest.approx((lo, hi))
    for key in ("ekf", "ukf"):
        assert g[f"ch5_h_{key}_verdict"] == lk.consistency_verdict(g[f"ch5_h_{key}_nees"], dof=4, runs=200)
        assert g[f"ch5_h_{key}_nis_verdict"] == lk.consistency_verdict(g[f"ch5_h_{key}_nis"], dof=2, runs=200)
    assert g["ch5_h_ekf_early"] > g["ch5_h_ekf_nees"]          # the nonlinear start is where they differ
    assert g["ch5_h_kf_diff"] < 1e-9


def test_gaussian_spread_makes_the_bench_comparison_worse(g):
    # with s = MSE (CV 1) the 50-run half-width is z * 0.25 / sqrt(50) and one run scatters by 0.25 m
    assert g["ch5_w_half_gauss"] == pytest.approx(g["ch5_z"] * 0.25 / math.sqrt(50), rel=1e-12)
    assert g["ch5_w_half_gauss"] > 2 * g["ch5_w_half"]
    assert g["ch5_w_single_gauss"] == pytest.approx(0.25, abs=1e-12)
    # check-yourself 1: the runs grow with the square of the shrink factor
    assert g["ch5_q_shrink"] ** 2 * g["ch5_q_M0"] == pytest.approx(g["ch5_q_need"], rel=2e-3)


# --------------------------------------------------------------------------------------------------
# issue 24: the time average's own band (item 5) and the timing the ratio uses (item 12)
def _tau_from_runs(per_run):
    k = per_run.shape[1]
    return float(np.clip(k * per_run.mean(axis=1).var(ddof=1) / per_run.var(ddof=1), 1.0, k))


def test_time_average_has_its_own_band(g):
    from lessonkit import sim
    from lessonkit.check.stats import integrated_autocorrelation_time

    out = lk.campaign.paired_campaigns(runs=200, steps=60, seed=5, filters={
        "honest": lk.Belief(), "x-trusting": lk.Belief(R=np.diag([0.25, 1.0]) * sim.constant_velocity().R)})
    steps = int(g["ch5_c_tsteps"])
    assert steps == 60 - 10
    for tag, res in (("h", out["honest"]), ("x", out["x-trusting"])):
        tau = g[f"ch5_c_tau_{tag}"]
        assert tau == pytest.approx(_tau_from_runs(res.nees[:, 10:]), rel=1e-9)
        # the batch-means estimate across runs against lessonkit check's per-run estimator
        per_run_iat = np.mean([integrated_autocorrelation_time(r) for r in res.nees[:, 10:]])
        assert 1.0 < tau < 2.0 * per_run_iat and per_run_iat < 2.0 * tau
        lo, hi = lk.time_average_band(4, 200, steps, tau)
        assert (g[f"ch5_c_tband_lo_{tag}"], g[f"ch5_c_tband_hi_{tag}"]) == pytest.approx((lo, hi), rel=1e-12)
        # far narrower than one step's 200-run band, and inside it
        assert g["ch5_c_band_lo"] < lo < 4 < hi < g["ch5_c_band_hi"]
        assert (hi - lo) < 0.4 * (g["ch5_c_band_hi"] - g["ch5_c_band_lo"])
    assert g["ch5_c_tverdict_h"] == "consistent"
    assert g["ch5_c_tband_lo_h"] <= g["ch5_c_nees_h"] <= g["ch5_c_tband_hi_h"]
    assert g["ch5_c_tverdict_x"] == "overconfident" and g["ch5_c_nees_x"] > g["ch5_c_tband_hi_x"]


def _shown(name):
    """The format the chapter shows glue `name` with (one format per name on the page)."""
    import re
    fmts = set(re.findall(r"\{glue:text\}`" + name + r":([^`]+)`", prose_source(BOOK / f"{CH}.md")))
    assert len(fmts) == 1, (name, fmts)
    return fmts.pop()


def test_the_speedup_is_the_ratio_of_the_times_shown(g):
    batch = float(format(g["ch5_f_batch_ms"], _shown("ch5_f_batch_ms")))
    loop = float(format(g["ch5_f_loop_ms"], _shown("ch5_f_loop_ms")))
    speedup = float(format(g["ch5_f_speedup"], _shown("ch5_f_speedup")))
    assert batch > 0
    # the times as printed give the printed ratio to within its last digit
    assert abs(loop / batch - speedup) <= 0.5 + 0.01 * speedup, (loop, batch, speedup)
