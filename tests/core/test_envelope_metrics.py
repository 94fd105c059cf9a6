"""Chapter 1's anatomy readouts that had no reference yet: MAE of the error norm and the time spent
outside a safety envelope. The lesson's five-step run first, then properties, then bad inputs."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import lessonkit
from lessonkit.metrics import error_over_time, mae, rmse, terminal_error, time_outside_envelope

EX = np.array([0.3, -0.4, 0.5, 0.2, -0.1])
EY = np.array([0.1, 0.2, -0.3, 0.4, 0.0])
TRUTH = np.zeros((5, 2))
EST = -np.column_stack([EX, EY])  # truth - est = [ex, ey]


def test_five_step_mae_is_the_mean_of_the_error_curve():
    norms = np.hypot(EX, EY)                                  # [0.316, 0.447, 0.583, 0.447, 0.1]
    assert mae(TRUTH, EST) == pytest.approx(norms.sum() / 5)
    # MAE sits between the terminal error and the RMSE here: the terminal-only story is the most flattering
    assert terminal_error(TRUTH, EST) < mae(TRUTH, EST) < rmse(TRUTH, EST)


def test_five_step_time_outside_half_a_metre_is_the_excursion_at_step_three():
    # only step index 2 (|e| = sqrt(0.34) = 0.583 m) is above 0.5 m: one step of five
    assert time_outside_envelope(TRUTH, EST, 0.5) == pytest.approx(1 / 5)
    assert time_outside_envelope(TRUTH, EST, 0.583) == pytest.approx(1 / 5)
    assert time_outside_envelope(TRUTH, EST, 0.6) == 0.0
    assert time_outside_envelope(TRUTH, EST, 0.05) == 1.0


def test_envelope_is_strict_and_may_vary_per_step():
    norms = error_over_time(TRUTH, EST)
    # an error exactly on the envelope is inside it
    assert time_outside_envelope(TRUTH, EST, norms) == 0.0
    env = np.array([1.0, 1.0, 0.1, 0.1, 0.1])
    assert time_outside_envelope(TRUTH, EST, env) == pytest.approx(2 / 5)  # steps 2 (0.583) and 3 (0.447)


def test_batched_runs_give_one_value_per_run():
    truth = np.zeros((3, 5, 2))
    est = np.stack([EST, 2 * EST, 0 * EST])
    np.testing.assert_allclose(mae(truth, est), [mae(TRUTH, EST), 2 * mae(TRUTH, EST), 0.0])
    np.testing.assert_allclose(time_outside_envelope(truth, est, 0.5), [0.2, 0.8, 0.0])


@settings(max_examples=60, deadline=None)
@given(hnp.arrays(float, st.tuples(st.integers(1, 30), st.integers(1, 3)),
                  elements=st.floats(-50, 50, allow_nan=False, width=64)),
       st.floats(0.01, 60))
def test_properties_jensen_and_monotone_envelope(err, envelope):
    truth = np.zeros_like(err)
    assert mae(truth, -err) <= rmse(truth, -err) + 1e-12          # mean <= root mean square
    f = time_outside_envelope(truth, -err, envelope)
    assert 0.0 <= f <= 1.0
    assert time_outside_envelope(truth, -err, 2 * envelope) <= f   # a wider envelope is left less often
    norms = np.linalg.norm(err, axis=-1)
    assert f == pytest.approx(np.count_nonzero(norms > envelope) / norms.size)


def test_public_from_the_package_root():
    assert lessonkit.mae is mae and lessonkit.time_outside_envelope is time_outside_envelope


@pytest.mark.parametrize("call, name", [
    (lambda: mae(np.zeros(3), np.zeros(3)), "truth"),
    (lambda: mae(np.zeros((3, 2)), np.zeros((4, 2))), "est"),
    (lambda: time_outside_envelope(TRUTH, EST, 0.0), "envelope"),
    (lambda: time_outside_envelope(TRUTH, EST, -1.0), "envelope"),
    (lambda: time_outside_envelope(TRUTH, EST, np.nan), "envelope"),
    (lambda: time_outside_envelope(TRUTH, EST, "1 m"), "envelope"),
    (lambda: time_outside_envelope(TRUTH, EST, [1.0, 2.0]), "envelope"),
    (lambda: time_outside_envelope(TRUTH, EST, [1.0, 1.0, 0.0, 1.0, 1.0]), "envelope"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(name + ":"), str(info.value)
