"""The appendix "Check your own filter": its numbers come from `lessonkit check` run on bags generated at
build time, its verdicts are the ones the simulated honesty implies, and the report it embeds is served
by the site itself."""
import re

import pytest
from scipy import stats

from book_paths import BOOK, HTML, glued_values, prose_source
from test_prose_numbers import DECIMAL, prose

PAGE = BOOK / "check-your-filter.md"


@pytest.fixture(scope="module")
def g(built_book):
    return glued_values(PAGE)


def test_no_typed_in_decimals_and_every_glue_is_glued(g):
    text = prose_source(PAGE)
    assert not DECIMAL.findall(prose(text))
    referenced = set(re.findall(r"\{glue:(?:text|md|figure|any)\}`([A-Za-z0-9_]+)", text))
    assert referenced and referenced <= set(g), sorted(referenced - set(g))


def test_verdicts_follow_the_simulated_honesty(g):
    assert g["chk_h_pos_verdict"].strip() == "consistent"
    assert g["chk_h_ori_verdict"].strip() == "consistent"
    assert g["chk_o_pos_verdict"].strip() == "overconfident"     # R ten times too small
    assert g["chk_o_ori_verdict"].strip() == "consistent"        # the heading filter is untouched
    # the band for independent samples rejects the honest heading (tau is largest there): the reason for
    # the correction; it is narrower than the corrected band in both blocks
    assert g["chk_h_ori_naive_verdict"].strip() == "overconfident"
    assert not g["chk_h_ori_naive_lo"] <= g["chk_h_ori_mean"] <= g["chk_h_ori_naive_hi"]
    assert g["chk_h_ori_lo"] <= g["chk_h_ori_mean"] <= g["chk_h_ori_hi"]
    m, lo, hi = g["chk_h_pos_mean"], g["chk_h_pos_naive_lo"], g["chk_h_pos_naive_hi"]
    expected = "overconfident" if m > hi else "underconfident" if m < lo else "consistent"
    assert g["chk_h_pos_naive_verdict"].strip() == expected
    for b in ("pos", "ori"):
        assert g[f"chk_h_{b}_naive_hi"] - g[f"chk_h_{b}_naive_lo"] < g[f"chk_h_{b}_hi"] - g[f"chk_h_{b}_lo"]
    assert g["chk_planar"].strip() == "planar" and g["chk_h_pos_dof"] == 2 and g["chk_h_ori_dof"] == 1


def test_numbers_agree_with_each_other_and_with_a_fresh_computation(g):
    from lessonkit.check import analysis as A
    from lessonkit.check.synth import simulated_logs

    for key, honesty in (("h", "honest"), ("o", "r_small")):
        T, E = simulated_logs(honesty, steps=int(g["chk_steps"]), seed=11)
        st = A.analyse_pair(T, E, align_mode="none").summary["consistency"]["position"]
        assert g[f"chk_{key}_pos_mean"] == pytest.approx(st["mean"], rel=1e-9)
        assert g[f"chk_{key}_pos_tau"] == pytest.approx(st["tau"], rel=1e-9)
    assert g["chk_h_pos_lo"] <= g["chk_h_pos_mean"] <= g["chk_h_pos_hi"]
    assert g["chk_o_pos_mean"] > g["chk_o_pos_hi"]
    assert g["chk_h_pos_neff"] == pytest.approx(g["chk_steps"] / g["chk_h_pos_tau"], rel=1e-9)
    assert g["chk_q1_ratio"] == pytest.approx(1 / g["chk_h_pos_tau"], rel=1e-9)
    # the honest filter covers about 95 %; the overconfident one far less
    assert 85 < g["chk_h_pos_cov_pct"] <= 100 and g["chk_o_pos_cov_pct"] < 50
    # accuracy barely moves while the claim collapses
    assert 1 <= g["chk_ate_ratio"] < 1.5 and g["chk_o_pos_ratio"] > 5
    # the corrected band is wider by about sqrt(tau)
    assert g["chk_q2_width_ratio"] == pytest.approx(g["chk_q2_sqrt_tau"], rel=0.15)


def test_false_alarm_rates_on_the_page(g):
    """About 5 % for the corrected band (within its Wilson interval), far more for the naive one."""
    assert g["chk_fa_tests"] == 2 * g["chk_fa_runs"]
    assert g["chk_fa_lo_pct"] <= 5 <= g["chk_fa_hi_pct"]
    assert g["chk_fa_naive_pct"] > 4 * max(g["chk_fa_pct"], 5)
    # the run verdict (Holm across the blocks) keeps an honest log's chance of failing the gate at 5 %,
    # which a gate on any single block's flag does not
    assert g["chk_fa_run_pct"] <= 100 * stats.binom.ppf(0.9995, g["chk_fa_runs"], 0.05) / g["chk_fa_runs"]
    assert g["chk_fa_any_pct"] > g["chk_fa_run_pct"]


def test_the_report_is_served_by_the_site_and_the_screenshot_is_committed(built_book):
    html = (HTML / "check-your-filter.html").read_text()
    assert '<iframe src="check/report-overconfident.html"' in html
    for name, verdict in (("honest", "consistent"), ("overconfident", "overconfident")):
        report = (HTML / "check" / f"report-{name}.html").read_text()
        assert f'data-verdict="{verdict}"' in report and "<svg" in report
        assert not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', report)
    assert (BOOK / "images" / "check-report.png").stat().st_size > 50_000
    assert 'src="_images/check-report.png"' in html


def test_the_embedded_report_renders_in_chromium(browser, site):
    """The iframe loads the report from the same origin and shows its verdict badges; nothing is fetched
    from another origin and the console stays clean."""
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    problems = []
    page.on("request", lambda r: problems.append(r.url) if not r.url.startswith((site, "data:", "blob:", "about:")) else None)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.goto(f"{site}/check-your-filter.html", wait_until="networkidle")
    frame = page.frame_locator("iframe.lk-check-report")
    badges = frame.locator(".badge")
    badges.first.wait_for(timeout=10_000)
    verdicts = [badges.nth(i).get_attribute("data-verdict") for i in range(badges.count())]
    # the run verdict (Holm across the blocks) first, then position, heading, pose
    assert verdicts == ["overconfident", "overconfident", "consistent", "overconfident"]
    assert badges.first.inner_text().lower().startswith("run verdict")
    assert frame.locator("svg").count() >= 4
    assert not problems, problems
    page.close()


def test_times_its_degrees_of_freedom_is_printed_to_its_tenths(g):
    """Issue 24 item 15: 17.01 over 2 DoF is 8.5 times, not "about 9"."""
    ratio = g["chk_o_pos_mean"] / g["chk_o_pos_dof"]
    assert g["chk_o_pos_ratio"] == pytest.approx(ratio, rel=1e-12)
    shown = re.findall(r"\{glue:text\}`chk_o_pos_ratio:([^`]+)`", prose_source(PAGE))
    assert shown == [".1f"]
    assert g["chk_o_pos_mean"] == pytest.approx(17.01, abs=5e-3)
    assert f"{g['chk_o_pos_ratio']:.1f}" == "8.5"


def test_the_comparison_of_two_estimators_matches_a_fresh_analysis(g):
    """The two-estimator table: the candidate (R ten times too small) is as accurate and overconfident."""
    from lessonkit.check import analysis as A
    from lessonkit.check.synth import simulated_logs

    assert g["chk_cmp_n"] == 2
    assert g["chk_cmp_dep_verdict"].strip() == "consistent"
    assert g["chk_cmp_cand_verdict"].strip() == "overconfident"
    for key, honesty in (("dep", "honest"), ("cand", "r_small")):
        T, E = simulated_logs(honesty, steps=int(g["chk_steps"]), seed=11)
        res = A.analyse_pair(T, E, align_mode="none").summary
        assert g[f"chk_cmp_{key}_ate"] == pytest.approx(res["accuracy"]["ate_rmse_m"], rel=1e-9)
        assert g[f"chk_cmp_{key}_rot"] == pytest.approx(res["accuracy"]["ate_rot_rmse_deg"], rel=1e-9)
        assert g[f"chk_cmp_{key}_pos"] == pytest.approx(res["consistency"]["position"]["mean"], rel=1e-9)
    # the same runs as the single-bag section above
    assert g["chk_cmp_dep_pos"] == pytest.approx(g["chk_h_pos_mean"], rel=1e-12)
    assert g["chk_cmp_cand_pos"] == pytest.approx(g["chk_o_pos_mean"], rel=1e-12)
    assert g["chk_cmp_cand_ate"] / g["chk_cmp_dep_ate"] < 1.5


def test_the_ci_gate_exit_codes_on_the_page(g):
    """0 passes only the honest log; the overconfident log, a log with nothing to assess and one half
    paired fail the gate (1); a damaged bag is bad input (2)."""
    assert [g[f"chk_exit_{k}"] for k in ("honest", "over", "tum", "half", "damaged")] == [0, 1, 1, 1, 2]
    text = PAGE.read_text()
    for flag in ("--fail-on", "--min-paired", "--allow-unassessed"):
        assert flag in text
