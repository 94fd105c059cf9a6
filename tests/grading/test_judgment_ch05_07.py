"""Issue 22 for ch05-ch07: judgment carries the grade, written answers agree with the book, hints ask,
near-misses are recognised, and the book's own method earns full marks.

Points per assignment (autograded judgment / autograded formula / written), before and after issue 22:

| assignment        | before                | after                 |
|-------------------|-----------------------|-----------------------|
| ch05-campaigns    | 0 / 18.5 / 1 (19.5)   | 6 / 11.5 / 2 (19.5)   |
| ch06-trajectories | 0 / 15.5 / 1 (16.5)   | 6 / 7.25 / 2 (15.25)  |
| ch07-trials       | 0 / 8.5 / 0 (8.5)     | 4 / 4.5 / 1 (9.5)     |

``test_points_table_is_what_the_specs_say`` keeps the "after" column honest.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import library as L
from autograder import rules
from autograder.spec import data_namespace, load_spec

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
MINE = ("ch05-campaigns", "ch06-trajectories", "ch07-trials")

#: (judgment, formula, written) points after issue 22, as the docstring's table states them
AFTER = {"ch05-campaigns": (6.0, 11.5, 2.0), "ch06-trajectories": (6.0, 7.25, 2.0), "ch07-trials": (4.0, 4.5, 1.0)}


@pytest.fixture(scope="module", params=MINE)
def spec(request):
    return load_spec(REPO / "solutions", request.param)


def _spec(name):
    return load_spec(REPO / "solutions", name)


# ---- items 1 and 2: the share of judgment and of written answers ----------------------------------------
def test_judgment_is_a_third_of_the_autograded_points_and_written_a_tenth_of_all(spec):
    judgment = sum(p.points for p in spec.parts.values() if p.kind == "judgment")
    assert judgment >= spec.auto_max_score / 3 - 1e-9, (spec.name, judgment, spec.auto_max_score)
    written = sum(spec.manual.values())
    assert written >= 0.1 * spec.max_score - 1e-9, (spec.name, written, spec.max_score)


def test_points_table_is_what_the_specs_say(spec):
    judgment = sum(p.points for p in spec.parts.values() if p.kind == "judgment")
    formula = sum(p.points for p in spec.parts.values() if p.kind == "formula")
    assert (judgment, formula, sum(spec.manual.values())) == pytest.approx(AFTER[spec.name])


def test_judgment_parts_hide_other_data_and_a_lookup_of_the_visible_answers_fails(spec):
    for part in (p for p in spec.parts.values() if p.kind == "judgment"):
        visible = [c for c in part.cases if c.visible]
        hidden = [c for c in part.cases if not c.visible]
        assert visible and len(hidden) >= len(visible), part.name
        assert not {c.key for c in hidden} & {c.key for c in visible}, part.name
        # a function that returns the visible answers, whatever the input (or the one nearest by
        # position), cannot pass every hidden check
        for answer in [c.expected for c in visible]:
            assert any(not rules.matches(answer, c.expected, c.tol) for c in hidden), (part.name, answer)
        # and every hidden check has a mistake or a wrong answer to tell apart from: the answers vary
        assert len({repr(c.expected) for c in hidden}) >= 2, part.name


def test_visible_judgment_checks_read_the_data_cell_and_hidden_ones_build_their_own(spec):
    """Visible checks use the data the notebook shows; hidden ones call the data cell's simulator with other
    seeds and settings in their own arguments, never the shown data."""
    names = set(data_namespace(spec.data))
    shown = {n for n in names if n.isupper()}
    helpers = {n for n in names if callable(data_namespace(spec.data)[n])}
    for part in (p for p in spec.parts.values() if p.kind == "judgment"):
        for c in part.cases:
            used = set(re.findall(r"[A-Za-z_]\w*", c.args)) & names
            if c.visible:
                assert used & shown, (part.name, c.args)
            else:
                assert used and used <= helpers, (part.name, c.args)


def test_judgment_parts_have_a_mistake_with_its_own_hint(spec):
    for part in (p for p in spec.parts.values() if p.kind == "judgment"):
        own = [m for m in spec.mistakes if m.replaces == part.function and part.name in m.loses]
        assert own and all(m.hint and m.hint.rstrip().endswith("?") for m in own), part.name


def test_judgment_docstrings_do_not_print_the_rule(spec):
    """The released notebook keeps the docstring: for a judgment part it states the task, not the rule."""
    for part in (p for p in spec.parts.values() if p.kind == "judgment"):
        doc = spec.reference[part.function].__doc__ or ""
        for word in ("autocorrelation", "whiten", "lag", "Fisher", "overlap", "align=", "delta ="):
            assert word not in doc, (part.name, word)


# ---- item 4: hints that ask ---------------------------------------------------------------------------
QUOTED = ("anchored at the first pose, and nothing else", "divided by M", "M x dof", "N*dof",
          "divided by what")


def test_the_quoted_answer_giving_hints_are_gone(spec):
    texts = [p.question for p in spec.parts.values()] + [c.question or "" for p in spec.parts.values()
                                                          for c in p.cases] + [m.hint or "" for m in spec.mistakes]
    for q in QUOTED:
        assert not any(q in t for t in texts), q
    for t in filter(None, texts):
        assert t.rstrip().endswith("?")
        # a hint names the idea, never the operation: no formula written out
        assert not re.search(r"sqrt\(|1/sqrt|\bVar\(|= Var|[A-Za-z)\]] ?[*/] ?\d", t), t


# ---- items 5 and 6 (ch05): the covariance, both readings; the ratio of standard deviations -----------
def _book_ratios(errors, P):
    """Chapter 5's empirical covariance, as its 'From scratch' cell computes it: at each step the mean over
    runs is removed and the outer products summed over 1/(M - 1); averaged over steps, over P's diagonal."""
    M, T, k = errors.shape
    C = np.zeros((T, k, k))
    for t in range(T):
        d = errors[:, t, :] - errors[:, t, :].mean(axis=0)
        for i in range(M):
            C[t] += np.outer(d[i], d[i])
        C[t] /= M - 1
    return list(np.diagonal(C, axis1=1, axis2=2).mean(axis=0) / np.diagonal(P, axis1=1, axis2=2).mean(axis=0))


BOOK_RATIOS = '''
def campaign_variance_ratios(errors, P):
    M, T, k = errors.shape
    C = np.zeros((T, k, k))
    for t in range(T):
        d = errors[:, t, :] - errors[:, t, :].mean(axis=0)
        for i in range(M):
            C[t] += np.outer(d[i], d[i])
        C[t] /= M - 1
    return list(np.diagonal(C, axis1=1, axis2=2).mean(axis=0) / np.diagonal(P, axis1=1, axis2=2).mean(axis=0))
'''


def test_the_books_mean_removed_covariance_earns_campaign_variance_ratios():
    spec = _spec("ch05-campaigns")
    part = spec.parts["campaign_variance_ratios"]
    first = part.cases[0]
    assert _book_ratios(*first.inputs)[0] == pytest.approx(3.93403, abs=1e-5)   # the figure
    assert first.expected[0] == pytest.approx(3.93494, abs=1e-5)
    r = L.grade_sources(spec, [BOOK_RATIOS])
    assert r.parts["campaign_variance_ratios"].score == pytest.approx(part.points)
    # both readings are stated where the student reads them
    doc = spec.reference["campaign_variance_ratios"].__doc__
    md = " ".join((REPO / "solutions/ch05-campaigns/ch05-campaigns.md").read_text().split())
    for text in (" ".join(doc.split()), md):
        assert "1/(M - 1)" in text and "mean of the squared errors" in text


SD_VARIANTS = {
    "mean square, 1/(M T)": lambda e, P: np.sqrt(np.mean(e**2, axis=(0, 1))) / np.sqrt(_pdiag(P)),
    "mean removed per step, 1/(M - 1)": lambda e, P: np.sqrt(np.var(e, axis=0, ddof=1).mean(0)) / np.sqrt(_pdiag(P)),
    "mean removed per step, 1/M": lambda e, P: np.sqrt(np.var(e, axis=0).mean(0)) / np.sqrt(_pdiag(P)),
    "per-step standard deviations averaged": lambda e, P: np.std(e, axis=0, ddof=1).mean(0) / np.sqrt(_pdiag(P)),
    "pooled over runs and steps, 1/(M T - 1)": lambda e, P: np.std(e.reshape(-1, e.shape[-1]), axis=0, ddof=1)
    / np.sqrt(_pdiag(P)),
}


def _pdiag(P):
    return np.diagonal(np.asarray(P, float), axis1=1, axis2=2).mean(axis=0)


def _rel(v, e):
    return max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(v, e))


def test_a_ratio_of_standard_deviations_is_recognised_in_every_normalisation():
    spec = _spec("ch05-campaigns")
    part = spec.parts["campaign_variance_ratios"]
    (mistake,) = [m for m in spec.mistakes if m.name.startswith("ratio of standard deviations")]
    assert mistake.tol and mistake.hint
    ns, _ = L.notebook(spec, [mistake.source])
    for c in part.cases:
        theirs = [float(v) for v in ns["campaign_variance_ratios"](*c.inputs)]
        for label, variant in SD_VARIANTS.items():
            v = [float(x) for x in variant(*c.inputs)]
            assert _rel(v, theirs) <= mistake.tol / 3, (label, c.index, _rel(v, theirs), mistake.tol)
            assert rules.matches(v, theirs, mistake.tol), (label, c.index)
            assert not rules.matches(v, c.expected, part.tol), (label, c.index)   # and it is still wrong
    # the tolerance is the variants' own spread (three times it, rounded up), not a blanket
    spread = max(_rel([float(x) for x in f(*c.inputs)], [float(v) for v in ns["campaign_variance_ratios"](*c.inputs)])
                 for c in part.cases for f in SD_VARIANTS.values())
    assert 3 * spread <= mistake.tol <= 4 * spread


def test_the_written_question_rubric_and_chapter_agree_on_the_retune():
    md = (REPO / "solutions/ch05-campaigns/ch05-campaigns.md").read_text()
    assert "improvement is real" not in md
    rubric = _rubric("ch05-campaigns", "real_improvement")
    question = _question("ch05-campaigns", "real_improvement")
    assert "independent" in question and "overlap" in question
    import lessonkit as lk
    z = stats.norm.ppf(0.975)
    se = 0.10 / math.sqrt(50)
    old, new = (0.25 - z * se, 0.25 + z * se), (0.45**2 - z * se, 0.45**2 + z * se)
    diff, se_d = 0.25 - 0.45**2, math.sqrt(2) * se
    lo, hi = diff - z * se_d, diff + z * se_d
    assert lo > 0   # the difference is established: the rubric must say so, and not reward "overlap"
    quoted = [f"[{old[0]:.4f}, {old[1]:.4f}]", f"[{math.sqrt(old[0]):.2f}, {math.sqrt(old[1]):.2f}]",
              f"[{new[0]:.4f}, {new[1]:.4f}]", f"[{math.sqrt(new[0]):.2f}, {math.sqrt(new[1]):.2f}]",
              f"{diff:.4f}", f"{se_d:.4f}", f"[{lo:.4f}, {hi:.4f}]",
              # Chapter 5's own figures: pairing at rho = 0.9, and the cost of halving an interval
              f"{lk.paired_variance(0.01, 0.01, 0.0) / lk.paired_variance(0.01, 0.01, 0.9):.0f} times at rho = 0.9",
              f"{lk.runs_for_ci_width(current_runs=50, shrink=2) / 50:.0f} times the runs"]
    for q in quoted:
        assert q in rubric, q
    assert "established" in rubric and "overlap is not the test" in rubric


def test_the_mystery_rubric_quotes_mystery_as_numbers():
    spec = _spec("ch05-campaigns")
    e, P, nu, S = data_namespace(spec.data)["MYSTERY"]["A"]
    half = e.shape[1] // 2
    w = nu[..., 0] / np.sqrt(S[None, :, 0, 0])
    late = w[:, half:]
    nis = np.mean(late**2)
    lag1 = np.sum(late[:, 1:] * late[:, :-1]) / np.sum(late**2)
    nees = np.einsum("mti,mti->mt", e, np.linalg.solve(P[None], e[..., None])[..., 0])[:, half:].mean()
    rubric = _rubric("ch05-campaigns", "mystery_evidence")
    for q in (f"NIS is {nis:.2f}", f"NEES averages {nees:.1f}", f"+{lag1:.2f}"):
        assert q in rubric, q
    assert spec.parts["mystery_filter"].cases[0].expected == {"parameter": "Q", "direction": "too_small"}


# ---- the written answers' text -------------------------------------------------------------------------
def _written(assignment, name):
    text = (REPO / "solutions" / assignment / f"{assignment}.md").read_text()
    start = text.index(f"<!-- written: {name} ")
    end = min([i for i in (text.find("<!-- part:", start + 1), text.find("<!-- written:", start + 1)) if i > 0]
              or [len(text)])
    block = text[start:end]
    q, r = block.split("<!-- rubric -->")
    return " ".join(q.split("-->", 1)[1].split()), " ".join(r.split())


def _rubric(assignment, name):
    return _written(assignment, name)[1]


def _question(assignment, name):
    return _written(assignment, name)[0]


# ---- ch06: the rubrics' numbers are the logs' and the chapter's ---------------------------------------
def test_the_leg_ranking_rubric_quotes_the_logs_numbers():
    spec = _spec("ch06-trajectories")
    gt, a, b = data_namespace(spec.data)["LOGS"]["P1"]
    ref = spec.reference
    leg_a, leg_b = ref["rpe_over_distance"](gt, a, 5.0), ref["rpe_over_distance"](gt, b, 5.0)
    rubric = _rubric("ch06-trajectories", "leg_ranking")
    quoted = [f"A's RPE is {ref['rpe'](gt, a):.3f} m against B's {ref['rpe'](gt, b):.3f} m",
              f"{leg_a['delta']} frames of 0.5 m",
              f"A's RPE is {leg_a['rpe']:.3f} m and B's {leg_b['rpe']:.3f} m",
              f"A {ref['ate'](gt, a, align='first'):.3f} m", f"B {ref['ate'](gt, b, align='first'):.3f} m",
              f"about {math.degrees(0.05):.1f} degrees"]
    for q in quoted:
        assert q in rubric, q
    # the part's own answer agrees with the rubric's ranking, and the per-frame one is the other
    leg = next(c for c in spec.parts["trajectory_task"].cases if c.visible and c.kwargs.get("distance") == 5.0)
    assert leg.expected["better"] == "b" and ref["rpe"](gt, a) < ref["rpe"](gt, b)


def test_the_alignment_rubric_agrees_with_chapter_6():
    import lessonkit as lk
    GT = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], float)
    Z = np.array([[0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])
    D = np.array([[0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])
    question, rubric = _written("ch06-trajectories", "alignment_choice")
    assert f"D's ATE as {lk.ate(GT, D, 'se'):.3f} m and Z's as {lk.ate(GT, Z, 'se'):.3f} m" in question
    assert f"{lk.ate(GT, D, None):.3f} m anchored at the first pose, {lk.ate(GT, D, 'se'):.3f} m after SE" in rubric
    assert f"{lk.rpe(GT, D):.1f} m" in rubric


# ---- ch07: the rubric's numbers are the door task's and the chapter's ----------------------------------
def test_the_door_rubric_quotes_the_trials_numbers():
    import lessonkit as lk
    spec = _spec("ch07-trials")
    a, b = data_namespace(spec.data)["TRIALS"]["door"]
    n, ka, kb = len(a), int(a.sum()), int(b.sum())
    assert (ka, kb, n) == (17, 13, 20)
    (la, ha), (lb, hb) = lk.wilson_interval(ka, n), lk.wilson_interval(kb, n)
    need = lk.two_proportion_sample_size(ka / n, kb / n)
    p = stats.fisher_exact([[ka, n - ka], [kb, n - kb]]).pvalue
    question, rubric = _written("ch07-trials", "door_claim")
    assert f"{ka} of {n}" in question and f"{kb} of {n}" in question
    quoted = [f"[{100 * la:.1f} %, {100 * ha:.1f} %] for A", f"[{100 * lb:.1f} %, {100 * hb:.1f} %] for B",
              f"p = {p:.2f}", f"{need} trials per policy, {need - n} more each",
              f"would take {lk.two_proportion_sample_size(0.85, 0.70)} per policy"]
    for q in quoted:
        assert q in rubric, q
    door = next(c for c in spec.parts["trial_comparison"].cases if c.args == "*TRIALS['door']")
    assert door.expected == {"verdict": "not_established", "more_trials": need - n}


def test_overlapping_intervals_with_an_established_difference_is_a_visible_check():
    """The chapter: overlap is a conservative check. A visible check has overlapping Wilson intervals and
    a difference that the direct test establishes, so reading overlap as "no difference" shows."""
    import lessonkit as lk
    spec = _spec("ch07-trials")
    data = data_namespace(spec.data)["TRIALS"]
    found = False
    for c in spec.parts["trial_comparison"].cases:
        if not c.visible:
            continue
        a, b = c.inputs
        (la, ha), (lb, hb) = lk.wilson_interval(int(a.sum()), len(a)), lk.wilson_interval(int(b.sum()), len(b))
        found |= min(ha, hb) > max(la, lb) and c.expected["verdict"] != "not_established"
    assert found and set(data) == {"grasp", "door", "shelf"}
