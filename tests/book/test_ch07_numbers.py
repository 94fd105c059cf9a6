"""Chapter 7 (honest statistics for small robot trials): the glued numbers against the lesson's figures,
the corrected "how many trials for above 80 %" figure, and the chapter's from-scratch code against the
libraries (statsmodels, scipy, lessonkit).

Tolerances are half a unit of the lesson's last quoted digit.
"""
import math
import re

import numpy as np
import pytest
from scipy import stats

import lessonkit as lk
from book_paths import BOOK

CH = "07-trial-statistics"

LESSON = [
    # the binomial spread: a 75 % robot over 20 trials
    ("ch7_range_lo", 11, 0), ("ch7_range_hi", 18, 0),
    ("ch7_range_lo_rate", 55, 5e-1), ("ch7_range_hi_rate", 90, 5e-1),
    # Wald at 20/20
    ("ch7_wald20_lo", 100, 5e-1), ("ch7_wald20_hi", 100, 5e-1),
    # Wilson by hand for 17/20, z = 1.96 as the lesson does it
    ("ch7_zh", 1.96, 5e-3),
    ("ch7_z2", 3.8416, 5e-5),
    ("ch7_z2n", 0.19208, 5e-6),
    ("ch7_den", 1.19208, 5e-6),
    ("ch7_num", 0.94604, 5e-6),
    ("ch7_centre", 0.7936, 5e-5),
    ("ch7_var_sum", 0.008776, 5e-7),
    ("ch7_root", 0.09368, 5e-6),
    # the lesson prints 0.18362 for 1.96 x 0.09368 = 0.183613; the correct product, to its digits
    ("ch7_hw_top", 0.18361, 5e-6),
    ("ch7_hw", 0.15403, 5e-6),
    ("ch7_lo", 0.6396, 5e-5), ("ch7_hi", 0.9476, 5e-5),
    ("ch7_lo_pct", 64.0, 5e-2), ("ch7_hi_pct", 94.8, 5e-2),
    ("ch7_down_points", 21, 5e-1), ("ch7_up_points", 10, 5e-1),
    # SPL by hand
    ("ch7_spl_t1", 0.8333, 5e-5), ("ch7_spl_t2", 1.0, 5e-5), ("ch7_spl_t3", 0.0, 0),
    ("ch7_spl_t4", 0.25, 5e-5), ("ch7_spl_t5", 0.0, 0),
    ("ch7_spl_sum", 2.0833, 5e-5),
    ("ch7_spl", 0.41667, 5e-6), ("ch7_spl_lk", 0.41667, 5e-6),
    ("ch7_spl_success", 60, 5e-1), ("ch7_spl_pct", 41.7, 5e-2),
    # the corrected slip: an observed 85 % supports "above 80 %" only near n = 246 (260 whole)
    ("ch7_lo_n100_frac", 0.767, 5e-4),
    ("ch7_n_star", 246, 5e-1),
    ("ch7_n_whole", 260, 0),
    # 85 % vs 70 %: trials per robot (the exercise's figure)
    ("ch7_cmp_n", 121, 0),
    # Poisson: 10 interventions in 1000 km, and the exposure for one significant digit at 1 per 100 km
    ("ch7_pois_lo", 0.48, 5e-3), ("ch7_pois_hi", 1.84, 5e-3),
    ("ch7_pois_need_events", 18, 0), ("ch7_pois_need_km", 1800, 0.5),
]


@pytest.mark.parametrize("name,expected,tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, name, expected, tol):
    g = glue[CH]
    assert name in g, f"{CH} does not glue {name!r}"
    assert isinstance(g[name], float), f"{name} glued as {g[name]!r}, not a number"
    assert g[name] == pytest.approx(expected, abs=tol)


def test_the_wilson_steps_add_up(glue):
    g = glue[CH]
    assert g["ch7_centre"] - g["ch7_hw"] == pytest.approx(g["ch7_lo"], abs=1e-12)
    assert g["ch7_centre"] + g["ch7_hw"] == pytest.approx(g["ch7_hi"], abs=1e-12)
    assert g["ch7_num"] / g["ch7_den"] == pytest.approx(g["ch7_centre"], abs=1e-12)
    # rounding z to 1.96 by hand moves the ends by less than the lesson's fourth decimal
    assert 0 < g["ch7_exact_z_diff"] < 5e-5


def test_the_80_percent_claim_needs_about_250_trials(glue):
    g = glue[CH]
    # n* solves lower(n) = 0.80 at p = 0.85; check it independently with statsmodels on both sides
    from statsmodels.stats.proportion import proportion_confint
    assert proportion_confint(85, 100, method="wilson")[0] < 0.80
    assert proportion_confint(221, 260, method="wilson")[0] >= 0.80     # 221/260 = 85 %
    assert proportion_confint(204, 240, method="wilson")[0] < 0.80      # 204/240 = 85 %, not yet
    assert g["ch7_lo_whole"] >= 80 > g["ch7_lo_prev"]
    assert g["ch7_n_prev"] == g["ch7_n_whole"] - g["ch7_step"]
    assert g["ch7_n_star"] > 2 * 100                                    # "roughly 100+" understates it


def test_wald_fails_where_wilson_holds(glue):
    g = glue[CH]
    assert g["ch7_wald1_lo"] < 0 < g["ch7_wilson1_lo"]
    assert g["ch7_wilson20_lo"] < 100
    assert g["ch7_cov_wald_at"] < 70 < 90 < g["ch7_cov_wilson_at"]
    assert g["ch7_cov_wald_mean"] < 92 < 94 < g["ch7_cov_wilson_mean"]
    assert g["ch7_range_mass"] >= 95


def test_hook_and_check_yourself_verdicts(glue):
    g = glue[CH]
    # issue 24 item 14: the 150/200 interval lies wholly inside the 17/20 one, and the page says so
    loA, hiA = lk.wilson_interval(17, 20)
    loB, hiB = lk.wilson_interval(150, 200)
    assert loA < loB < hiB < hiA
    assert g["ch7_hook_verdict"] == "the second lies wholly inside the first"
    assert g["ch7_hook_width_a"] == pytest.approx(100 * (hiA - loA), rel=1e-12)
    assert g["ch7_hook_width_b"] == pytest.approx(100 * (hiB - loB), rel=1e-12)
    assert g["ch7_q2_verdict"] == "not distinguishable" and g["ch7_q2_fisher_p"] > 0.05
    assert g["ch7_q2_fisher_p"] == pytest.approx(stats.fisher_exact([[17, 3], [13, 7]]).pvalue, rel=1e-12)
    assert g["ch7_q1_lo_frac"] == pytest.approx(lk.wilson_interval(20, 20)[0], rel=1e-12)


def test_two_evaluations_of_one_robot_differ_a_lot(glue):
    g = glue[CH]
    assert g["ch7_diff_hi_points"] == pytest.approx(25, abs=0.5)
    # P(|X1 - X2| >= 4) for two Bin(20, 0.75), computed directly
    k = np.arange(21)
    pm = stats.binom.pmf(k, 20, 0.75)
    joint = np.outer(pm, pm)
    far = np.abs(np.subtract.outer(k, k)) >= 4
    assert g["ch7_gap_prob"] == pytest.approx(100 * joint[far].sum(), abs=1e-9)


def test_winners_curse_simulation_agrees_with_exact_and_held_out_is_unbiased(glue):
    g = glue[CH]
    reps = g["ch7_wc_reps"]
    p_one = stats.binom.sf(17, 20, 0.75)
    p_best = 1 - (1 - p_one) ** 5
    for got, exact in ((g["ch7_wc_ge_single"], p_one), (g["ch7_wc_ge_best"], p_best)):
        assert abs(got / 100 - exact) < 5 * math.sqrt(exact * (1 - exact) / reps)
    assert g["ch7_wc_mean_best"] > g["ch7_wc_mean_single"] + 5
    assert g["ch7_wc_mean_single"] == pytest.approx(75, abs=0.5)
    assert g["ch7_paper_batches"] == pytest.approx(1 / p_one, rel=1e-12)
    # choose on one set, report on another
    assert g["ch7_ho_same"] > g["ch7_ho_true_picked"] + 5
    assert abs(g["ch7_ho_heldout"] - g["ch7_ho_true_picked"]) < 1.0
    assert g["ch7_ho_true_picked"] < g["ch7_ho_best_true"]


def test_chapter_numbers_agree_with_statsmodels_and_scipy(glue):
    g = glue[CH]
    from statsmodels.stats.rates import confint_poisson
    lo, hi = confint_poisson(10, 1000, method="exact-c")
    assert g["ch7_pois_lo"] == pytest.approx(100 * lo, rel=1e-9)
    assert g["ch7_pois_hi"] == pytest.approx(100 * hi, rel=1e-9)
    for end in ("lo", "hi"):
        assert g[f"ch7_scratch_{end}"] == pytest.approx(g[f"ch7_statsmodels_{end}"], abs=1e-12)
        assert g[f"ch7_scratch_{end}"] == pytest.approx(g[f"ch7_scipy_{end}"], abs=1e-12)


def _chapter_cell(marker):
    """The source of the chapter's visible code cell that contains `marker`."""
    text = (BOOK / f"{CH}.md").read_text(encoding="utf-8")
    cells = re.findall(r"^```\{code-cell\} ipython3\n(.*?)^```", text, re.S | re.M)
    found = [c for c in cells if marker in c and ":tags:" not in c]
    assert len(found) == 1, f"expected one visible cell with {marker!r}, found {len(found)}"
    return found[0]


def test_from_scratch_wilson_and_spl_agree_with_the_libraries():
    """The chapter's own from-scratch functions, executed here, against statsmodels, scipy and lessonkit."""
    from statsmodels.stats.proportion import proportion_confint
    ns = {}
    src = _chapter_cell("def wilson(")
    exec(compile(src.split("\nprint(")[0], f"{CH}.md", "exec"), ns)   # the definitions, not the prints
    for n in (1, 5, 20, 37, 200):
        for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
            if not 0 <= k <= n:
                continue
            _, _, lo, hi = ns["wilson"](k, n)
            sm_lo, sm_hi = proportion_confint(k, n, alpha=0.05, method="wilson")
            ci = stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
            lk_lo, lk_hi = lk.wilson_interval(k, n)
            assert (lo, hi) == pytest.approx((sm_lo, sm_hi), abs=1e-12)
            assert (lo, hi) == pytest.approx((ci.low, ci.high), abs=1e-12)
            assert (lo, hi) == pytest.approx((lk_lo, lk_hi), abs=1e-12)
    episodes = [(1, 3.0, 7.5), (0, 2.0, 2.0), (1, 6.0, 6.0), (1, 4.0, 5.0)]
    assert ns["spl_by_hand"](episodes)[1] == pytest.approx(lk.spl(episodes), abs=1e-15)


def _pick_probabilities_by_jitter(n, p):
    """P(each checkpoint is picked), ties broken uniformly at random, computed another way: a random
    tie-break is the same as adding independent uniform(0, 1) jitter to every count and taking the
    largest. Y_j = X_j + U_j has the piecewise-linear CDF F_j, so P(j) = integral of f_j prod_{i!=j} F_i,
    integrated numerically (scipy.integrate.quad) over each unit interval."""
    from scipy.integrate import quad

    pmf = [stats.binom.pmf(np.arange(n + 1), n, pj) for pj in p]
    below = [stats.binom.cdf(np.arange(n + 1) - 1, n, pj) for pj in p]
    out = []
    for j in range(len(p)):
        total = 0.0
        for k in range(n + 1):
            def f(y, k=k, j=j):
                val = pmf[j][k]
                for i in range(len(p)):
                    if i != j:
                        val *= below[i][k] + pmf[i][k] * (y - k)
                return val
            total += quad(f, k, k + 1)[0]
        out.append(total)
    return np.array(out)


def test_winners_curse_ties_are_broken_at_random(glue):
    """Issue 24 item 2: with random tie-breaking the best checkpoint is found 36.97 % of the time and the
    chosen one's true rate averages 76.56 % (argmax's first-of-ties rule gives about 29 %)."""
    g = glue[CH]
    true = np.array([0.70, 0.72, 0.75, 0.77, 0.80])
    exact = _pick_probabilities_by_jitter(20, true)
    assert exact.sum() == pytest.approx(1.0, abs=1e-12)
    assert g["ch7_ho_found_best_exact"] == pytest.approx(100 * exact[-1], abs=1e-9)
    assert g["ch7_ho_true_picked_exact"] == pytest.approx(100 * exact @ true, abs=1e-9)
    assert g["ch7_ho_found_best_exact"] == pytest.approx(36.9, abs=0.1)
    assert g["ch7_ho_true_picked_exact"] == pytest.approx(76.6, abs=0.05)
    reps = g["ch7_wc_reps"]
    se = 100 * math.sqrt(exact[-1] * (1 - exact[-1]) / reps)
    assert abs(g["ch7_ho_found_best"] - 100 * exact[-1]) < 4 * se
    assert abs(g["ch7_ho_true_picked"] - 100 * exact @ true) < 0.2
    # what a bare argmax reports instead: biased towards the first (worst) tied checkpoint
    assert g["ch7_ho_found_best_first"] < g["ch7_ho_found_best"] - 5
    assert g["ch7_ho_found_best_first"] == pytest.approx(29, abs=1.5)
