"""Chapter 9 (interview drills): the glued numbers against the lesson's figures and the corrected ones.

The lesson's drill says the gates of a filter whose P is inflated 5x are "about sqrt(5) wider". Gates
are sized from S = H P^- H^T + R, so the chapter computes when that holds; these tests recompute the
steady-state covariances independently (scipy's Riccati and Lyapunov solvers) and compare.
"""
import numpy as np
import pytest
from scipy import linalg, stats

import lessonkit as lk

CH = "09-interview-drills"

# (glue name, lesson figure, tolerance: half a unit of the lesson's last digit)
LESSON = [
    ("ch9_drill_lo", 1.6273, 5e-5),          # bounds_sheet(2)[100] prints [1.6273, 2.4106]
    ("ch9_drill_hi", 2.4106, 5e-5),
    ("ch9_drill_inflation", 5.0, 5e-2),      # "5.0 variance inflation"
    ("ch9_drill_sqrt_inflation", 2.24, 5e-3),
    ("ch9_sheet_1_lo", 0.051, 5e-4),          # "single-sample 95% band is [0.051, 7.38]"
    ("ch9_sheet_1_hi", 7.38, 5e-3),
    ("ch9_q2_lo1", 0.051, 5e-4),
    ("ch9_q2_hi1", 7.38, 5e-3),
    ("ch9_q2_lo50", 1.48, 5e-3),              # "for 50 runs, [1.48, 2.59]"
    ("ch9_q2_hi50", 2.59, 5e-3),
    ("ch9_sheet_50_lo", 1.48, 5e-3),
    ("ch9_sheet_50_hi", 2.59, 5e-3),
    ("ch9_q7_lo1", 0.64, 5e-3),               # "roughly [64%, 95%] and [48%, 85%]"
    ("ch9_q7_hi1", 0.95, 5e-3),
    ("ch9_q7_lo2", 0.48, 5e-3),
    ("ch9_q7_hi2", 0.85, 5e-3),
    ("ch9_q7_gap_pts", 15, 5e-1),             # "the 15-point headline gap"
]


@pytest.mark.parametrize("name,expected,tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, name, expected, tol):
    got = glue[CH][name]
    assert isinstance(got, float), f"{name} glued as {got!r}"
    assert got == pytest.approx(expected, abs=tol)


def test_drill_verdict_and_how_far_below(glue):
    g = glue[CH]
    assert g["ch9_drill_verdict"].strip() == "underconfident" and g["ch9_drill_under"] == 1.0
    assert g["ch9_drill_avg"] < g["ch9_drill_lo"]
    # an honest 2-state filter's 100-run average is chi2(200)/100
    assert g["ch9_drill_p_honest"] == pytest.approx(stats.chi2.cdf(40.0, 200), rel=1e-9)
    assert g["ch9_drill_p_honest"] < 1e-30


def _cv1d(q=0.1, dt=1.0):
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    H = np.array([[1.0, 0.0]])
    return F, Q, H


def _steady_state(Q_f, R_f, Q_t, R_t, F, H):
    """Claimed and actual steady-state predicted covariances of a filter tuned with (Q_f, R_f)."""
    Pm_c = linalg.solve_discrete_are(F.T, H.T, Q_f, R_f)          # the filter's predicted P^-
    K = Pm_c @ H.T @ np.linalg.inv(H @ Pm_c @ H.T + R_f)
    A = F @ (np.eye(2) - K @ H)                                   # actual predicted-error recursion
    Pm_a = linalg.solve_discrete_lyapunov(A, F @ K @ R_t @ K.T @ F.T + Q_t)
    P_c = (np.eye(2) - K @ H) @ Pm_c
    I_KH = np.eye(2) - K @ H
    P_a = I_KH @ Pm_a @ I_KH.T + K @ R_t @ K.T
    return Pm_c, Pm_a, P_c, P_a


def test_single_update_gate_factor_is_not_sqrt5(glue):
    g = glue[CH]
    F, Q, H = _cv1d()
    R = np.array([[1.0]])
    Pm, _, _, _ = _steady_state(Q, R, Q, R, F, H)
    hph = float((H @ Pm @ H.T)[0, 0])
    assert g["ch9_gate_hph"] == pytest.approx(hph, rel=1e-6)
    expected = np.sqrt((5 * hph + 1.0) / (hph + 1.0))
    assert g["ch9_gate_g_single"] == pytest.approx(expected, rel=1e-6)
    assert g["ch9_gate_g_single"] < np.sqrt(5) - 0.4           # well short of sqrt(5)
    assert g["ch9_gate_area_single"] == pytest.approx(expected**2, rel=1e-9)
    assert g["ch9_gate_g_r_small"] == pytest.approx(np.sqrt(5.01 / 1.01), rel=1e-9)


def test_campaign_scaled_filter_is_the_drill_and_gate_is_sqrt5(glue):
    g = glue[CH]
    assert g["ch9_camp_same_errors"] == 1.0
    # same errors, P and S scaled by 5: NEES and NIS exactly a fifth of the honest filter's
    assert g["ch9_camp_scaled_nees"] == pytest.approx(g["ch9_camp_honest_nees"] / 5, rel=1e-9)
    assert g["ch9_camp_scaled_nis"] == pytest.approx(g["ch9_camp_honest_nis"] / 5, rel=1e-9)
    assert g["ch9_camp_scaled_rmse"] == pytest.approx(g["ch9_camp_honest_rmse"], rel=1e-9)
    assert g["ch9_camp_scaled_nees"] == pytest.approx(0.4, abs=0.02)      # the drill's 0.4
    assert g["ch9_camp_scaled_g_nis"] == pytest.approx(np.sqrt(5), rel=0.02)
    assert g["ch9_camp_honest_verdict"].strip() == "consistent"
    assert g["ch9_camp_scaled_verdict"].strip() == "underconfident"


def test_campaign_r_only_filter_gate_read_from_nis_not_nees(glue):
    g = glue[CH]
    F, Q, H = _cv1d()
    R_t, R_f = np.array([[1.0]]), np.array([[10.0]])
    Pm_c, Pm_a, P_c, P_a = _steady_state(Q, R_f, Q, R_t, F, H)
    nees = np.trace(np.linalg.solve(P_c, P_a))
    gate = np.sqrt(float((H @ Pm_c @ H.T + R_f)[0, 0]) / float((H @ Pm_a @ H.T + R_t)[0, 0]))
    # Monte Carlo (100 runs x 150 steps) against the exact steady state
    assert g["ch9_camp_r_only_nees"] == pytest.approx(nees, rel=0.05)
    assert g["ch9_camp_r_only_g_nis"] == pytest.approx(gate, rel=0.03)
    assert g["ch9_camp_r_only_g_nis"] > g["ch9_camp_r_only_g_nees"] + 0.5
    assert g["ch9_camp_r_only_rmse"] > g["ch9_camp_honest_rmse"]          # a wrong ratio costs accuracy
    assert g["ch9_camp_r_only_verdict"].strip() == "underconfident"


def test_bounds_sheet_by_hand_agrees_with_library(glue):
    assert glue[CH]["ch9_sheet_agree"] == 1.0
    for N, (lo, hi) in lk.bounds_sheet(3, (1, 7, 40)).items():
        assert (lo, hi) == pytest.approx(tuple(stats.chi2.ppf([0.025, 0.975], 3 * N) / N), rel=1e-12)


def test_question_follow_ups(glue):
    g = glue[CH]
    assert g["ch9_q2_quiet_verdict"].strip() == "consistent"
    assert g["ch9_q2_man_verdict"].strip() == "overconfident"
    assert (g["ch9_q3_lo"], g["ch9_q3_hi"]) == pytest.approx(tuple(stats.chi2.ppf([0.025, 0.975], 40) / 20))
    # a better IMU: the position bound improves by about 2^-1/4, nowhere near a half
    assert g["ch9_q4_ratio"] == pytest.approx(2 ** -0.25, rel=0.01)
    assert g["ch9_q4_sd_new"] < g["ch9_q4_sd_old"]
    assert 10 < g["ch9_q4_gain_pct"] < 20
    # the gust family: just above the 25-run band of a 3-DOF NEES
    assert g["ch9_q5_verdict"].strip() == "overconfident"
    assert g["ch9_q5_hi"] < g["ch9_q5_avg"] < g["ch9_q5_hi"] + 0.2
    assert g["ch9_q5_p"] == pytest.approx(stats.chi2.sf(4.1 * 25, 75), rel=1e-9)
    # 17/20 against 14/20: the intervals overlap and neither test is anywhere near significance
    assert g["ch9_q7_overlap"] == 1.0
    pbar = 31 / 40
    z = (17 / 20 - 14 / 20) / np.sqrt(pbar * (1 - pbar) * (2 / 20))
    assert g["ch9_q7_z_p"] == pytest.approx(2 * stats.norm.sf(z), rel=1e-9)
    assert g["ch9_q7_fisher_p"] == pytest.approx(stats.fisher_exact([[17, 3], [14, 6]]).pvalue, rel=1e-12)
    assert g["ch9_q7_z_p"] > 0.2 and g["ch9_q7_fisher_p"] > 0.2
    assert g["ch9_q7_n_per_arm"] == 121
    # shiny objects: the variance factor that turns 95 % coverage into 60 %, and what fixing it globally costs
    q95 = stats.chi2.ppf(0.95, 3)
    assert stats.chi2.cdf(q95 / g["ch9_q9_c"], 3) == pytest.approx(0.60, abs=1e-9)
    assert g["ch9_q9_majority_cov"] > 99.9
    assert g["ch9_q10_ratio"] == pytest.approx(4.0)


def test_check_yourself(glue):
    g = glue[CH]
    assert g["ch9_cy_verdict"].strip() == "overconfident"
    assert g["ch9_cy_avg"] > g["ch9_cy_hi"]
    assert g["ch9_cy_gate"] == pytest.approx(2.0)


def test_drill_page_embeds_the_nees_prober_set_up_as_the_drill(built_book):
    html = (built_book / f"{CH}.html").read_text()
    assert html.count('data-lessonkit-static="nees_prober"') == 1   # the root gets data-widget in the browser
    # the widget's state is the drill's: the claim inflated 5x over 100 runs
    assert '"p_scale": 5.0' in html and '"runs": 100' in html


@pytest.mark.parametrize("title", ["Is this improvement real?", "The 60-second drill", "The bounds sheet"])
def test_sections_the_exercise_hints_cite_exist(built_book, title):
    import re
    html = (built_book / f"{CH}.html").read_text()
    # a question's heading carries its number ("Q7. Is this improvement real?"); the hint cites its title
    assert re.search(rf">(Q\d+\. )?{re.escape(title)}<", html), \
        f"no section titled {title!r} (the ch09 exercise hints cite it)"


# --------------------------------------------------------------------------------------------------
# issue 24
from book_paths import BOOK  # noqa: E402 - issue 24's tests keep their import with them

TEXT = (BOOK / f"{CH}.md").read_text(encoding="utf-8")


def test_campaign_time_averages_have_their_own_band(glue):
    """Item 5: the table's NEES time averages judged against one step's band and against their own."""
    g = glue[CH]
    runs, steps, start = int(g["ch9_camp_runs"]), int(g["ch9_camp_steps"]), int(g["ch9_camp_start"])
    lo1, hi1 = lk.chi2_band(2, runs=runs)
    assert (g["ch9_camp_band_lo"], g["ch9_camp_band_hi"]) == pytest.approx((lo1, hi1), rel=1e-12)
    for name in ("honest", "scaled", "r_only"):
        tau = g[f"ch9_camp_{name}_tau"]
        assert 1.0 <= tau <= steps - start
        lo, hi = lk.time_average_band(2, runs, steps - start, tau)
        assert (g[f"ch9_camp_{name}_tlo"], g[f"ch9_camp_{name}_thi"]) == pytest.approx((lo, hi), rel=1e-12)
        assert lo1 < lo < hi < hi1
        nees = g[f"ch9_camp_{name}_nees"]
        want = "overconfident" if nees > hi else "underconfident" if nees < lo else "consistent"
        assert g[f"ch9_camp_{name}_tverdict"] == want
    assert g["ch9_camp_honest_tverdict"] == "consistent"
    assert g["ch9_camp_scaled_tverdict"] == "underconfident"


def test_crlb_red_flag_and_q4_name_the_posterior_bound():
    """Item 1: only the classical bound is restricted to unbiased estimators; the posterior bound that
    Q4 computes limits every estimator."""
    flag = TEXT[TEXT.index('"a better algorithm will beat the Cramér–Rao bound"'):]
    flag = flag[:flag.index("\n- ") if "\n- " in flag[:800] else 800]
    assert "no unbiased estimator can" not in flag
    assert "posterior" in flag and "*every*" in flag
    q4 = TEXT[TEXT.index("### Q4."):TEXT.index("**Follow-up:**", TEXT.index("### Q4."))]
    assert "the bound is for unbiased estimators" not in q4
    assert "posterior (Bayesian)" in q4 and "every estimator" in q4


def test_q3_gives_both_signs_of_innovation_correlation():
    """Item 7: correlated innovations say the Q/R balance is off, either way."""
    q3 = TEXT[TEXT.index("### Q3."):TEXT.index("**Follow-up:**", TEXT.index("### Q3."))]
    assert "typically $Q$ too" not in q3
    assert "positive lag-1 correlation when $Q$ is too small" in q3
    assert "negative when $Q$ is too large" in q3


def test_questions_are_numbered_q1_to_q10():
    """Item 11: every question heading carries its number, and the numbers run 1 to 10."""
    import re
    heads = re.findall(r"^### (.*)$", TEXT, re.M)
    numbered = sorted(int(m.group(1)) for h in heads if (m := re.match(r"Q(\d+)\. ", h)))
    assert numbered == list(range(1, 11)), heads
    assert not [h for h in heads if not re.match(r"Q\d+\. ", h) and "improvement" in h]
