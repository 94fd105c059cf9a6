"""Chapter 10 (where the toolkit travels) and the printable cheat sheet: glued numbers and tables.

The lesson's synthesis drill: P(pass) 0.9772, stressed 0.8413, and a breakeven drift it printed in
the wrong unit ("%/m"). The corrected figures: breakeven 1.089 % of distance, so a 9 % drift
regression already fails; and the 60-run campaign's own uncertainty, which the chapter computes.
"""
import re

import numpy as np
import pytest
from scipy import stats

import lessonkit as lk
from book_paths import BOOK, HTML, glued_values, prose_source
from test_prose_numbers import DECIMAL, prose

CH = "10-where-next"

LESSON = [
    ("ch10_mean", 2.0, 5e-2),                 # "0.01 x 200 = 2.0 m mean"
    ("ch10_z", 2.0, 5e-2),                    # "z = (3-2)/0.5 = 2.0"
    ("ch10_p_pass", 0.9772, 5e-5),            # "Phi(2.0) = 0.9772"
    ("ch10_p_pass_pct", 97.7, 5e-2),
    ("ch10_mean_stressed", 2.5, 5e-2),
    ("ch10_z_stressed", 1.0, 5e-2),
    ("ch10_p_stressed", 0.8413, 5e-5),        # "stressed: 0.8413 -> fails"
    ("ch10_stress_growth_pct", 25, 5e-1),
    # corrected: the breakeven in the right unit (issue 9; the exercise's 0.010888 and 0.0888)
    ("ch10_breakeven", 0.010888, 5e-7),
    ("ch10_breakeven_pct", 1.089, 5e-4),
    ("ch10_headroom_pct", 8.88, 5e-3),
    ("ch10_z_target", 1.645, 5e-4),
]


@pytest.mark.parametrize("name,expected,tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, name, expected, tol):
    got = glue[CH][name]
    assert isinstance(got, float), f"{name} glued as {got!r}"
    assert got == pytest.approx(expected, abs=tol)


def test_verdicts_and_the_nine_percent_regression(glue):
    g = glue[CH]
    assert g["ch10_verdict"].strip() == "passes"
    assert g["ch10_verdict_stressed"].strip() == "fails"
    assert g["ch10_growth_9_pct"] == pytest.approx(9.0)
    assert g["ch10_p_9"] < 0.95 and g["ch10_fails_9"] == 1.0
    # the breakeven is where the pass probability equals the target
    assert lk.mission_pass_probability(g["ch10_breakeven"], 200, 0.5, 3) == pytest.approx(0.95, abs=1e-12)


def test_from_scratch_calculator_agrees_with_library(glue):
    assert glue[CH]["ch10_agree"] == 1.0
    for d, L, s, r in [(0.004, 500, 0.8, 3), (0.02, 100, 1.0, 1.5)]:
        assert lk.mission_pass_probability(d, L, s, r) == pytest.approx(stats.norm.cdf((r - d * L) / s), rel=1e-12)
    assert lk.breakeven_drift(1000, 2.0, 12, 0.99) == pytest.approx((12 - stats.norm.ppf(0.99) * 2.0) / 1000)


def test_campaign_uncertainty_of_the_inputs(glue):
    g = glue[CH]
    n = 60
    assert g["ch10_se_mean"] == pytest.approx(0.5 / np.sqrt(n))
    assert (g["ch10_mean_lo"], g["ch10_mean_hi"]) == pytest.approx((2 - 1.959964 * 0.5 / np.sqrt(n),
                                                                    2 + 1.959964 * 0.5 / np.sqrt(n)), abs=1e-5)
    lo, hi = 0.5 * np.sqrt((n - 1) / stats.chi2.ppf([0.975, 0.025], n - 1))
    assert (g["ch10_sd_lo"], g["ch10_sd_hi"]) == pytest.approx((lo, hi), rel=1e-9)
    # at the upper end of sigma's interval the spec already fails at today's drift
    assert g["ch10_p_at_sd_hi"] < 0.95 < g["ch10_p_at_mean_hi"]
    assert g["ch10_breakeven_sd_hi_pct"] < 1.0 < g["ch10_breakeven_sd_lo_pct"]


def test_sampling_distribution_and_confidence_bound(glue):
    g = glue[CH]
    # the simulated 95 % range of the estimate straddles the spec, and agrees with the delta method
    assert g["ch10_boot_lo"] < 0.95 < g["ch10_p_pass"] < g["ch10_boot_hi"]
    assert g["ch10_boot_lo"] == pytest.approx(g["ch10_delta_lo"], abs=0.01)
    assert g["ch10_boot_hi"] == pytest.approx(g["ch10_delta_hi"], abs=0.01)
    assert 1.0 < g["ch10_boot_below_pct"] < 6.0
    # not demonstrated at 95 %: lower bound below the target, confidence below 95 %, tolerance bound past 3 m
    assert g["ch10_p_lower"] < 0.95 and g["ch10_p_lower_below"] == 1.0
    assert 90 < g["ch10_conf_pct"] < 95
    assert g["ch10_test_p"] == pytest.approx(1 - g["ch10_conf_pct"] / 100)
    # the one-sided 95/95 tolerance factor, against the Natrella closed-form approximation
    zp = zg = stats.norm.ppf(0.95)
    a = 1 - zg**2 / (2 * 59)
    b = zp**2 - zg**2 / 60
    assert g["ch10_k_tol"] == pytest.approx((zp + np.sqrt(zp**2 - a * b)) / a, abs=0.01)
    assert g["ch10_tol_bound"] == pytest.approx(2 + 0.5 * g["ch10_k_tol"]) and g["ch10_tol_bound"] > 3
    # the smallest campaign with the same mean and spread that demonstrates the spec
    N = int(g["ch10_runs_needed"])

    def conf(M):
        return stats.nct.cdf(np.sqrt(M) * 2.0, M - 1, zp * np.sqrt(M))

    assert conf(N) >= 0.95 > conf(N - 1)


def test_check_yourself(glue):
    g = glue[CH]
    assert g["ch10_cy_breakeven_pct"] == pytest.approx(100 * (3 - stats.norm.ppf(0.95) * 0.4) / 200)
    assert g["ch10_cy_p"] > g["ch10_p_pass"]
    assert g["ch10_cy_len_verdict"].strip() == "fails"


# --------------------------------------------------------------------------------------------------
# The printable cheat sheet
# --------------------------------------------------------------------------------------------------
SHEET = BOOK / "cheat-sheet.md"


def _table(text, header):
    start = text.index(header)
    return text[start:text.index("\n```", start)]


def test_cheat_sheet_tables_are_the_chapters_tables():
    chapter, sheet = (BOOK / f"{CH}.md").read_text(), SHEET.read_text()
    for header in ("| instrument | what it answers |", "| formula | symbols, and the acceptance rule |"):
        assert _table(sheet, header) == _table(chapter, header)


def test_cheat_sheet_has_no_typed_in_decimals():
    found = [m.group() for m in DECIMAL.finditer(prose(SHEET.read_text()))]
    assert not found, found


def test_cheat_sheet_numbers(built_book):
    g = glued_values(SHEET)
    for n in (1, 2, 3, 6):
        for N in (1, 50, 100):
            assert (g[f"cs_band_{n}_{N}_lo"], g[f"cs_band_{n}_{N}_hi"]) == pytest.approx(
                tuple(stats.chi2.ppf([0.025, 0.975], n * N) / N), rel=1e-12)
    assert g["cs_band_2_100_lo"] == pytest.approx(1.627, abs=5e-4)      # the drill's band
    assert g["cs_band_2_100_hi"] == pytest.approx(2.411, abs=5e-4)
    assert g["cs_gate_1"] == pytest.approx(6.63, abs=5e-3) and g["cs_gate_2"] == pytest.approx(9.21, abs=5e-3)
    assert g["cs_z_two"] == pytest.approx(1.96, abs=5e-3) and g["cs_z_one"] == pytest.approx(1.645, abs=5e-4)
    assert (g["cs_wilson_lo"], g["cs_wilson_hi"]) == pytest.approx((0.6396, 0.9476), abs=5e-5)
    text = prose_source(SHEET)
    referenced = set(re.findall(r"\{glue:text\}`([A-Za-z0-9_]+)", text))
    assert referenced and not referenced - set(g)


def test_cheat_sheet_is_built_listed_under_reference_and_prints(built_book):
    html = (HTML / "cheat-sheet.html").read_text()
    assert "Numbers worth knowing" in html
    index = (HTML / "index.html").read_text()
    reference = index[index.index('<span class="caption-text">Reference</span>'):]
    assert 'href="cheat-sheet.html"' in reference
    css = (BOOK / "_static" / "lessonkit-book.css").read_text()
    block = css[css.index("@media print"):]
    assert ".bd-sidebar-primary" in block and "display: none" in block
    assert (HTML / "_static" / "lessonkit-book.css").read_text() == css


@pytest.mark.parametrize("title", ["The mission margin", "Stress the margin"])
def test_sections_the_exercise_hints_cite_exist(built_book, title):
    html = (HTML / f"{CH}.html").read_text()
    assert f">{title}<" in html, f"no section titled {title!r} (the ch10 exercise hints cite it)"


# --------------------------------------------------------------------------------------------------
# issue 24
def test_share_of_failing_estimates_exact_beside_monte_carlo(glue):
    """Item 6: P(estimated pass probability < 95 %) exactly, from the noncentral t: 3.54 %."""
    g = glue[CH]
    n = int(g["ch10_runs"])
    exact = stats.nct.cdf(np.sqrt(n) * stats.norm.ppf(0.95), n - 1, np.sqrt(n) * 2.0)
    assert g["ch10_boot_below_exact_pct"] == pytest.approx(100 * exact, rel=1e-9)
    assert g["ch10_boot_below_exact_pct"] == pytest.approx(3.54, abs=5e-3)
    se = np.sqrt(exact * (1 - exact) / g["ch10_boot_B"])
    assert g["ch10_boot_below_se_pct"] == pytest.approx(100 * se, rel=1e-9)
    assert g["ch10_boot_below_z"] == pytest.approx(abs(g["ch10_boot_below_pct"] / 100 - exact) / se, rel=1e-6)
    # the same exact share by simulation with another seed and many more campaigns
    rng = np.random.default_rng(2024)
    sims = rng.normal(2.0, 0.5, size=(100_000, n))
    z = (3.0 - sims.mean(axis=1)) / sims.std(axis=1, ddof=1)
    share = np.mean(z < stats.norm.ppf(0.95))
    assert share == pytest.approx(exact, abs=4 * np.sqrt(exact * (1 - exact) / 100_000))


@pytest.mark.parametrize("page", [SHEET, BOOK / f"{CH}.md"], ids=["cheat-sheet", CH])
def test_wilson_formula_and_crlb_rows(page):
    """Items 9 and 13: z^2/(2n) and z^2/(4n^2) are bracketed; the CRLB row names the classical bound
    and the posterior bound has its own row."""
    text = page.read_text()
    assert "z^2/(2n)" in text and "z^2/(4n^2)" in text
    assert "z^2/2n" not in text and "z^2/4n^2" not in text
    crlb = next(line for line in text.splitlines() if line.startswith("| CRLB $"))
    assert "unbiased estimators of a fixed parameter only" in crlb
    post = next(line for line in text.splitlines() if line.startswith("| Posterior CRLB"))
    assert "J_{k+1} = (Q + F J_k^{-1} F^\\top)^{-1} + H^\\top R^{-1} H" in post
    assert "*every* estimator, biased or not" in post
