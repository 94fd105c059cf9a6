"""The numbers the book prints, read back from its executed notebooks, against the lesson's figures.

Each glued value was computed on the page by lessonkit (or scipy/numpy) at build time; here it is
compared with the number the source lesson publishes, to the precision the lesson quotes it.
"""
import math

import pytest

# (chapter, glue name, lesson figure, absolute tolerance: half a unit of the lesson's last digit)
LESSON = [
    # Chapter 0: the lie
    ("00-the-lie", "ch0_rmse", 0.50, 5e-3),
    ("00-the-lie", "ch0_corridor_a", 1.5, 5e-2),
    ("00-the-lie", "ch0_corridor_b", 0.15, 5e-3),
    ("00-the-lie", "ch0_mass_3sigma", 99.7, 5e-2),
    ("00-the-lie", "ch0_nse_a", 1.0, 5e-2),
    ("00-the-lie", "ch0_nse_b", 100.0, 5e-1),
    ("00-the-lie", "ch0_p1", 0.317, 5e-4),
    ("00-the-lie", "ch0_cutoff", 3.84, 5e-3),
    # Chapter 1: error metrics, the five-step run
    ("01-error-metrics", "ch1_sum_x", 0.55, 5e-3),
    ("01-error-metrics", "ch1_mean_x", 0.11, 5e-3),
    ("01-error-metrics", "ch1_sum_y", 0.30, 5e-3),
    ("01-error-metrics", "ch1_mean_y", 0.06, 5e-3),
    ("01-error-metrics", "ch1_sum_pos", 0.85, 5e-3),
    ("01-error-metrics", "ch1_mean_pos", 0.17, 5e-3),
    ("01-error-metrics", "ch1_rmse_x", 0.332, 5e-4),
    ("01-error-metrics", "ch1_rmse_y", 0.245, 5e-4),
    ("01-error-metrics", "ch1_rmse_pos", 0.412, 5e-4),
    ("01-error-metrics", "ch1_terminal", 0.1, 5e-3),
    ("01-error-metrics", "ch1_max", 0.583, 5e-4),
    ("01-error-metrics", "ch1_ratio", 4.1, 5e-2),
    # Chapter 1: the ten-run aggregation and its box plot
    ("01-error-metrics", "ch1_runs_sum_good", 2.82, 5e-3),
    ("01-error-metrics", "ch1_runs_mean", 0.692, 5e-4),
    ("01-error-metrics", "ch1_runs_median", 0.315, 5e-4),
    ("01-error-metrics", "ch1_runs_max", 4.10, 5e-3),
    ("01-error-metrics", "ch1_runs_failures", 1, 0),
    ("01-error-metrics", "ch1_q1", 0.300, 5e-4),
    ("01-error-metrics", "ch1_q3", 0.3375, 5e-5),
    ("01-error-metrics", "ch1_iqr", 0.0375, 5e-5),
    ("01-error-metrics", "ch1_fence", 0.3938, 6e-5),
    ("01-error-metrics", "ch1_runs_mean_passing", 0.313, 5e-4),
    ("01-error-metrics", "ch1_runs_median_passing", 0.310, 5e-4),
    ("01-error-metrics", "ch1_ecdf_before_tail", 0.90, 5e-3),
    # Chapter 2: NEES
    ("02-nees", "ch2_lo1", 0.051, 5e-4),
    ("02-nees", "ch2_hi1", 7.38, 5e-3),
    ("02-nees", "ch2_lo50", 1.484, 5e-4),
    ("02-nees", "ch2_hi50", 2.591, 5e-4),
    ("02-nees", "ch2_inv_xx_diag", 11.111, 5e-4),
    ("02-nees", "ch2_inv_yy_diag", 25.0, 5e-4),
    ("02-nees", "ch2_nees_diag", 5.0, 5e-4),
    ("02-nees", "ch2_det", 0.0032, 5e-6),
    ("02-nees", "ch2_inv_xx", 12.5, 5e-4),
    ("02-nees", "ch2_inv_xy", -6.25, 5e-4),
    ("02-nees", "ch2_inv_yy", 28.125, 5e-4),
    ("02-nees", "ch2_pe1", 6.25, 5e-4),
    ("02-nees", "ch2_pe2", -13.125, 5e-4),
    ("02-nees", "ch2_nees_corr", 7.125, 5e-4),
    ("02-nees", "ch2_avg_over", 1, 0),
    # Chapter 3: NIS
    ("03-nis", "ch3_det", 7.0, 5e-4),
    ("03-nis", "ch3_inv11", 0.2857, 5e-5),
    ("03-nis", "ch3_inv12", -0.1429, 5e-5),
    ("03-nis", "ch3_inv22", 0.5714, 5e-5),
    ("03-nis", "ch3_sn1", 0.4571, 5e-5),
    ("03-nis", "ch3_sn2", -0.6286, 5e-5),
    ("03-nis", "ch3_nis", 1.0514, 5e-5),
    ("03-nis", "ch3_lo1", 0.051, 5e-4),
    ("03-nis", "ch3_hi1", 7.378, 5e-4),
    ("03-nis", "ch3_gate2", 9.21, 5e-3),
    ("03-nis", "ch3_right_lo", 1.627, 5e-4),
    ("03-nis", "ch3_right_hi", 2.411, 5e-4),
    ("03-nis", "ch3_nis_true", 1.0, 5e-4),
    ("03-nis", "ch3_nis_f", 16.0, 5e-4),
    ("03-nis", "ch3_gate1", 6.63, 5e-3),
    ("03-nis", "ch3_nis_f_rejected", 1, 0),
    ("03-nis", "ch3_win_example_alarm", 1, 0),
    # Chapter 4: CRLB
    ("04-crlb", "ch4_info_1", 0.25, 5e-4),
    ("04-crlb", "ch4_info", 6.25, 5e-4),
    ("04-crlb", "ch4_crlb", 0.16, 5e-4),
    ("04-crlb", "ch4_crlb_sd", 0.4, 5e-3),
    ("04-crlb", "ch4_var_mean", 0.16, 5e-4),
    ("04-crlb", "ch4_eff_mean", 1.0, 5e-3),
    ("04-crlb", "ch4_var_lazy", 0.4, 5e-3),
    ("04-crlb", "ch4_eff_lazy", 0.4, 5e-3),
    ("04-crlb", "ch4_wasted", 60.0, 5e-1),
    ("04-crlb", "ch4_crlb_half_sigma", 0.04, 5e-4),
    ("04-crlb", "ch4_rx_indep", 0.5, 5e-3),
    ("04-crlb", "ch4_rx_var_indep", 2.0, 5e-3),
    ("04-crlb", "ch4_rx_sd_indep", 1.414, 5e-4),
    ("04-crlb", "ch4_rx_sd1", 2.0, 5e-3),
    ("04-crlb", "ch4_rx_sd_gain_indep", 29.0, 5e-1),
]


@pytest.mark.parametrize("chapter,name,expected,tol", LESSON, ids=[f"{c[:2]}:{n}" for c, n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, chapter, name, expected, tol):
    assert name in glue[chapter], f"{chapter} does not glue {name!r}"
    got = glue[chapter][name]
    assert isinstance(got, float), f"{name} glued as {got!r}, not a number"
    assert got == pytest.approx(expected, abs=tol), f"{chapter}:{name} = {got}, lesson says {expected}"


def test_ch0_ten_sigma_tail_probability(glue):
    """P(|Z| > 10) = 1.5e-23: compare in relative terms, it is far below any absolute tolerance."""
    assert glue["00-the-lie"]["ch0_p10"] == pytest.approx(1.5e-23, rel=0.05)


def test_ch2_campaign_is_overconfident_in_turns_and_within_reason_elsewhere(glue):
    g = glue["02-nees"]
    assert g["ch2_camp_turn_max"] > g["ch2_camp_hi"] * 10          # turns blow far past the band
    assert g["ch2_camp_overall_over"] == 1.0                         # whole-run verdict
    assert g["ch2_camp_leg_under"] == 1.0                            # straight legs: below the band
    # the Monte Carlo check of chi-square(2): mean 2 within sampling error of 100k draws (sd 2/sqrt(N))
    assert abs(g["ch2_mc_mean"] - 2.0) < 5 * 2.0 / math.sqrt(g["ch2_mc_draws"])


def test_ch3_monitor_catches_fault_and_spiral_diverges(glue):
    g = glue["03-nis"]
    assert 0 < g["ch3_mon_latency"] < g["ch3_K"]                      # alarm within one window
    assert g["ch3_mon_after_mean"] > g["ch3_right_hi"]
    assert g["ch3_sp_first_reject"] >= g["ch3_sp_turn_start"]         # fine until the turn
    assert g["ch3_sp_err_B"] > 10 * g["ch3_sp_claim_B"]               # smug: error >> claim
    assert g["ch3_sp_err_A_max"] < g["ch3_sp_err_B"] / 10


def test_ch4_correlated_receivers_and_monte_carlo(glue):
    g = glue["04-crlb"]
    rho, info1 = g["ch4_rho"], g["ch4_rx_info1"]
    # two equal sensors with correlation rho: I = 2 / (sigma^2 (1 + rho))
    assert g["ch4_rx_corr"] == pytest.approx(2 * info1 / (1 + rho), rel=1e-12)
    assert rho == pytest.approx(0.8)
    # 200k data sets: the variance of a variance estimate has relative sd sqrt(2 / M)
    rel = 5 * math.sqrt(2 / g["ch4_mc_sets"])
    assert g["ch4_mc_var_mean"] == pytest.approx(0.16, rel=rel)
    assert g["ch4_mc_var_lazy"] == pytest.approx(0.40, rel=rel)
    # the lesson's "median is about 64 % efficient": exactly 2/pi asymptotically, a little more at n = 25
    assert g["ch4_median_eff_asym"] == pytest.approx(0.637, abs=5e-4)
    assert g["ch4_median_eff_asym"] < g["ch4_median_eff_exact"] < 0.66
    assert g["ch4_mc_eff_median"] == pytest.approx(g["ch4_median_eff_exact"], rel=rel)


def test_ch4_kalman_filter_attains_the_bound_and_ekf_does_not_beat_it(glue):
    g = glue["04-crlb"]
    assert g["ch4_kf_max_rel_diff"] < 1e-9
    assert g["ch4_ekf_ratio_late"] > 1.0
    assert 0 < g["ch4_ekf_eff_late"] < 1.0
