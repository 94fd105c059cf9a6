"""Chapter 6 (trajectory metrics): the numbers the page glues, against the lesson's worked example
(anchored at the first pose), the corrected figures for full alignment, the verdicts the page states in
words, and its from-scratch ATE / RPE / Umeyama against lessonkit and evo.

Lesson tolerances are half a unit of the lesson's last quoted digit.
"""
from __future__ import annotations

import ast
import math

import numpy as np
import pytest

import lessonkit as lk
from book_paths import BOOK

CH = "06-ate-rpe"

# (glue name, lesson figure, tolerance)
LESSON = [
    ("ch6_z_sqsum", 0.16, 5e-3),
    ("ch6_z_msq", 0.032, 5e-4),
    ("ch6_z_ate", 0.179, 5e-4),
    ("ch6_z_step_sqsum", 0.52, 5e-3),
    ("ch6_z_step_msq", 0.13, 5e-3),
    ("ch6_z_rpe", 0.361, 5e-4),
    ("ch6_z_ratio", 2.0, 5e-2),          # "RPE (0.361) is double ATE (0.179)"
    ("ch6_d_sqsum", 0.30, 5e-3),
    ("ch6_d_msq", 0.06, 5e-3),
    ("ch6_d_ate", 0.245, 5e-4),
    ("ch6_d_rpe", 0.1, 5e-2),
    ("ch6_d_step_y", 0.1, 5e-2),
    ("ch6_d_ratio", 2.4, 5e-2),          # "ATE (0.245) is 2.4x its RPE (0.1)"
    ("ch6_d_end", 0.4, 5e-2),
    ("ch6_length", 4, 0),
    ("ch6_d_drift", 10, 5e-1),
    ("ch6_d_ex_rate", 1, 5e-1),          # 0.4 m over 40 m = 1 %
    # the corrected figures (issue 9): full SE(2) Umeyama alignment
    ("ch6_d_ate_se", 0.007, 5e-4),
    ("ch6_z_ate_se", 0.170, 5e-4),
    # the same numbers through evo
    ("ch6_evo_z_origin", 0.179, 5e-4),
    ("ch6_evo_d_origin", 0.245, 5e-4),
    ("ch6_evo_z_rpe", 0.361, 5e-4),
    ("ch6_evo_d_rpe", 0.1, 5e-2),
    ("ch6_evo_z_se", 0.170, 5e-4),
    ("ch6_evo_d_se", 0.007, 5e-4),
]


@pytest.fixture(scope="module")
def g(glue):
    return glue[CH]


@pytest.mark.parametrize("name, figure, tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_lesson_figures(g, name, figure, tol):
    assert g[name] == pytest.approx(figure, abs=tol if tol else 1e-12)


def test_worked_example_lists_and_verdicts(g):
    assert g["ch6_z_err"] == "0.0, 0.2, 0.2, 0.2, 0.2"
    assert g["ch6_z_step_err"] == "+0.2, -0.4, +0.4, -0.4"
    assert g["ch6_z_step_sq"] == "0.04, 0.16, 0.16, 0.16"
    assert g["ch6_d_sq"] == "0.00, 0.01, 0.04, 0.09, 0.16"
    assert g["ch6_z_ate"] == pytest.approx(math.sqrt(g["ch6_z_msq"]), rel=1e-12)
    assert g["ch6_z_rpe"] == pytest.approx(math.sqrt(g["ch6_z_step_msq"]), rel=1e-12)
    # the cross: ATE crowns Z, RPE crowns D (anchored)
    assert g["ch6_anchored_ate_winner"] == "Z" and g["ch6_z_ate"] < g["ch6_d_ate"]
    assert g["ch6_rpe_winner"] == "D" and g["ch6_d_rpe"] < g["ch6_z_rpe"]


def test_full_alignment_flips_the_ranking(g):
    # D is a straight line at the wrong heading: SE alignment rotates it by -atan(0.1) onto the truth
    assert g["ch6_d_rot_se"] == pytest.approx(-math.degrees(math.atan(0.1)), abs=1e-9)
    assert g["ch6_d_heading_deg"] == pytest.approx(-g["ch6_d_rot_se"], abs=1e-9)
    assert g["ch6_d_step_len"] == pytest.approx(math.sqrt(1.01), rel=1e-12)
    k = np.arange(5.0)
    residual = math.sqrt(np.mean(((k - 2) * (math.sqrt(1.01) - 1)) ** 2))
    assert g["ch6_d_ate_se"] == pytest.approx(residual, rel=1e-9)
    assert g["ch6_d_ate_se_drop"] > 95
    assert g["ch6_z_ate_se"] < g["ch6_z_ate"] and g["ch6_z_ate_se_drop"] < 10
    assert g["ch6_se_ate_winner"] == "D" and g["ch6_se_ranking_flipped"] == 1.0
    # with scale D is an exact similarity image of the truth
    assert g["ch6_d_ate_sim"] < 1e-12
    assert g["ch6_d_scale_sim"] == pytest.approx(1 / math.sqrt(1.01), rel=1e-9)
    assert g["ch6_z_ate_sim"] <= g["ch6_z_ate_se"] <= g["ch6_z_ate"]
    # the RPE step: over two frames Z's RPE falls (only its first pair errs) and D's doubles
    assert g["ch6_z_rpe2"] == pytest.approx(math.sqrt(0.2**2 / 3), rel=1e-9)
    assert g["ch6_d_rpe2"] == pytest.approx(0.2, abs=1e-12)
    assert g["ch6_z_rpe2"] < g["ch6_d_rpe2"]


def test_reflection_fix(g):
    assert g["ch6_ref_det"] == pytest.approx(-1.0, abs=1e-9)
    assert g["ch6_ref_ate_nofix"] < 1e-9                  # the mirror image fits perfectly ...
    assert g["ch6_ref_det_fix"] == pytest.approx(1.0, abs=1e-9)
    assert g["ch6_ref_ate_fix"] > 0.5                     # ... a proper rotation cannot


def test_two_robot_hook(g):
    assert g["ch6_h_length"] == pytest.approx(100.0, rel=1e-12)
    assert g["ch6_h_r1_end_gap"] == pytest.approx(0.0, abs=1e-12)
    assert g["ch6_h_r2_end_gap"] == pytest.approx(2.0, abs=1e-6)
    assert g["ch6_h_r2_drift"] == pytest.approx(2.0, abs=1e-6)       # 2 m over 100 m
    assert g["ch6_h_r1_drift"] == pytest.approx(0.0, abs=1e-9)
    assert g["ch6_h_r1_ate"] < g["ch6_h_r2_ate"] and g["ch6_h_ate_winner"] == "Robot 1"
    assert g["ch6_h_r2_rpe"] < g["ch6_h_r1_rpe"] and g["ch6_h_rpe_winner"] == "Robot 2"
    # the heading bias accumulates to the yaw error of the last step
    assert g["ch6_h_yaw_end_deg"] == pytest.approx(g["ch6_h_eps_deg"] * (g["ch6_h_poses"] - 1), rel=1e-9)


def test_kitti_style_segment_drift(g):
    r1 = [g[f"ch6_seg_r1_{L}"] for L in (5, 10, 20, 40)]
    r2 = [g[f"ch6_seg_r2_{L}"] for L in (5, 10, 20, 40)]
    assert all(a > b for a, b in zip(r1, r1[1:]))          # bounded error: falls with length ...
    assert r1[0] / r1[-1] == pytest.approx(8, rel=0.1)     # ... as 1/L
    assert all(a < b for a, b in zip(r2, r2[1:]))          # heading error: grows with length
    assert r1[0] > r2[0] and r1[-1] < r2[-1]               # so the ranking flips
    first = next(L for L, a, b in zip((5, 10, 20, 40), r1, r2) if b > a)
    assert g["ch6_seg_cross"] == first


def test_check_yourself(g):
    assert g["ch6_q_ate_sim"] < 1e-9                       # Sim forgives a pure scale error
    assert g["ch6_q_ate_se"] > 1.0                         # SE does not
    assert g["ch6_q_rpe"] == pytest.approx(0.2 * 0.5, rel=1e-9)   # every 0.5 m step 20 % too long
    assert g["ch6_q_rpe_pct"] == pytest.approx(20, abs=1e-9)
    assert g["ch6_q3_drift"] == pytest.approx(1.0, abs=1e-9)
    assert g["ch6_q3_ate_se_sci"] < 1e-3 < g["ch6_q3_ate"]


def test_page_code_agrees_with_lessonkit_and_evo(g):
    assert g["ch6_scratch_diff"] < 1e-12
    assert g["ch6_evo_diff"] < 1e-9
    assert g["ch6_evo_hook_diff"] < 1e-9


# --------------------------------------------------------------------------------------------------
# the chapter's from-scratch code, run here against lessonkit and evo on other inputs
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


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", range(4))
def test_from_scratch_trajectory_code_agrees_with_lessonkit(d, seed):
    ns = _chapter_functions("def umeyama")
    rng = np.random.default_rng(seed)
    gt = np.cumsum(rng.normal(size=(25, d)), axis=0)
    est = gt + np.cumsum(rng.normal(scale=0.05, size=gt.shape), axis=0) + rng.normal(scale=0.1, size=gt.shape)
    est = 1.3 * est @ np.linalg.qr(rng.normal(size=(d, d)))[0].T + 2.0
    assert ns["ate_anchored"](gt, est) == pytest.approx(lk.ate(gt, est, None), rel=1e-12)
    assert ns["ate_aligned"](gt, est) == pytest.approx(lk.ate(gt, est, "se"), rel=1e-9)
    assert ns["ate_aligned"](gt, est, True) == pytest.approx(lk.ate(gt, est, "sim"), rel=1e-9)
    for delta in (1, 3):
        assert ns["rpe_points"](gt, est, delta) == pytest.approx(lk.rpe(gt, est, delta), rel=1e-12)
    assert ns["drift_percent"](gt, est) == pytest.approx(lk.drift_rate(gt, est), rel=1e-12)
    R, t, s = ns["umeyama"](gt, est, True)
    R_lib, t_lib, s_lib = lk.umeyama(gt, est, with_scale=True)
    np.testing.assert_allclose(R, R_lib, atol=1e-9)
    np.testing.assert_allclose(t, t_lib, atol=1e-9)
    assert s == pytest.approx(s_lib, rel=1e-9)


def test_from_scratch_umeyama_never_returns_a_mirror():
    ns = _chapter_functions("def umeyama")
    gt = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2]], float)
    R, _, _ = ns["umeyama"](gt, gt * [1.0, -1.0])
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    assert ns["ate_aligned"](gt, gt * [1.0, -1.0]) == pytest.approx(lk.ate(gt, gt * [1.0, -1.0], "se"), rel=1e-12)


def test_from_scratch_umeyama_matches_evo():
    geometry = pytest.importorskip("evo.core.geometry")
    ns = _chapter_functions("def umeyama")
    rng = np.random.default_rng(11)
    gt = np.cumsum(rng.normal(size=(30, 3)), axis=0)
    est = 0.7 * (gt + rng.normal(scale=0.2, size=gt.shape)) @ np.linalg.qr(rng.normal(size=(3, 3)))[0].T
    for with_scale in (False, True):
        R, t, s = ns["umeyama"](gt, est, with_scale)
        r_evo, t_evo, s_evo = geometry.umeyama_alignment(est.T, gt.T, with_scale)
        np.testing.assert_allclose(R, r_evo, atol=1e-9)
        np.testing.assert_allclose(t, t_evo, atol=1e-9)
        assert s == pytest.approx(s_evo, rel=1e-9)


def test_every_figure_is_rendered(built_book):
    """Each glued figure carries an image (a figure that fails to draw is glued as text only)."""
    from book_paths import executed_notebook

    figures = {}
    for cell in executed_notebook(BOOK / f"{CH}.md").cells:
        for o in cell.get("outputs", []):
            meta = o.get("metadata", {}).get("scrapbook")
            if meta and meta["name"].startswith("ch6_fig_"):
                figures[meta["name"]] = [k for k in o.get("data", {}) if "image/" in k]
    assert set(figures) == {"ch6_fig_hook", "ch6_fig_align"}
    assert all(figures.values()), f"figures without an image: {[k for k, v in figures.items() if not v]}"


def test_reflection_determinant_is_typeset_with_a_minus_sign(g):
    assert g["ch6_ref_det_md"] == "−1"


def test_constant_heading_error_grows_linearly_accumulating_one_quadratically(g):
    """Issue 24 item 3: D's constant 5.71 deg heading error adds exactly 0.1 m per metre (linear);
    Robot 2's turn bias kappa gives kappa L^2 / 2 over a segment, a rate kappa L / 2 (the table's)."""
    assert g["ch6_d_heading_deg"] == pytest.approx(math.degrees(math.atan(0.1)), rel=1e-12)
    assert g["ch6_d_step_y"] == pytest.approx(0.1, abs=1e-12)
    kappa = math.radians(g["ch6_kappa_deg_m"])
    assert g["ch6_kappa_deg_m"] == pytest.approx(g["ch6_h_eps_deg"] / g["ch6_h_ds"], rel=1e-12)
    assert g["ch6_kappa_deg_m"] == pytest.approx(0.064, abs=5e-4)
    for L, lesson in ((5, 0.28), (10, 0.56)):
        assert g[f"ch6_kappa_rate_{L}"] == pytest.approx(100 * kappa * L / 2, rel=1e-12)
        assert g[f"ch6_kappa_rate_{L}"] == pytest.approx(lesson, abs=5e-3)
        # the quadratic-growth estimate is what the KITTI-style table measures on short segments
        assert g[f"ch6_kappa_rate_{L}"] == pytest.approx(g[f"ch6_seg_r2_{L}"], rel=0.1)
    # a constant heading error's drift rate does not depend on the segment length: D's own RPE
    # over 1 and 2 steps grows in proportion
    assert g["ch6_d_rpe2"] == pytest.approx(2 * g["ch6_d_rpe"], rel=1e-9)
