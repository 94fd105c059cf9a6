"""The figure function the book added to lessonkit.plots (Chapter 4's RMSE against the bound)."""
import numpy as np
import pytest

from lessonkit import palette
from lessonkit.plots import rmse_vs_bound_figure


def test_draws_rmse_bound_claim_and_gap_in_the_palette():
    t = np.arange(5.0)
    rmse = np.array([4.0, 3.0, 2.5, 2.2, 2.1])
    bound = np.array([3.0, 2.0, 1.8, 1.7, 1.7])
    fig = rmse_vs_bound_figure(t, rmse, bound, claimed_sd=rmse * 0.9, runs=50)
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert np.allclose(lines["filter RMSE over 50 runs"].get_ydata(), rmse)
    assert np.allclose(lines["sqrt(posterior CRLB)"].get_ydata(), bound)
    assert lines["sqrt(posterior CRLB)"].get_color() == palette.TRUTH
    assert lines["filter RMSE over 50 runs"].get_color() == palette.HONEST
    assert "filter's claimed sd, sqrt(trace P)" in lines
    assert ax.get_yscale() == "log" and ax.get_xlabel() == "time [s]" and ax.get_ylabel().endswith("[m]")
    assert ax.get_title() and ax.get_legend() is not None
    assert len(ax.collections) == 1                     # the shaded gap


@pytest.mark.parametrize("kwargs,match", [
    ({"rmse": [1.0, 2.0]}, "rmse: expected shape"),
    ({"bound_sd": [1.0, 0.0, 1.0]}, "bound_sd: expected values > 0"),
    ({"claimed_sd": [1.0, -1.0, 1.0]}, "claimed_sd: expected values > 0"),
    ({"runs": 0}, "runs: expected a positive integer"),
])
def test_rejects_bad_input(kwargs, match):
    args = {"t": [0.0, 1.0, 2.0], "rmse": [2.0, 1.5, 1.2], "bound_sd": [1.0, 1.0, 1.0]}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        rmse_vs_bound_figure(**args)
