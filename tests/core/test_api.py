"""The public API is a contract: every name promised in issue #2 is importable from the package root,
is documented with an example, and the documented examples run."""
import doctest
import importlib
import inspect

import pytest

import lessonkit

CONTRACT = """
error_signal rmse_per_axis rmse error_over_time terminal_error wrap_angle aggregate_runs
five_number_summary ecdf nees nis chi2_band bounds_sheet validation_gate consistency_verdict NISMonitor
innovation_autocorrelation innovation_mean_test crlb_gaussian_mean efficiency fused_information
run_campaign rmse_band empirical_covariance mse_confidence_interval runs_for_ci_width paired_difference
umeyama ate rpe drift_rate read_tum write_tum wilson_interval wald_interval binomial_range spl
poisson_rate_interval winners_curse two_proportion_sample_size fusion_step_1d mission_pass_probability
breakeven_drift
""".split()

MODULES = ["metrics", "consistency", "information", "sim.state", "sim.models", "sim.truth", "sim.faults",
           "sim.runs", "sim.scenarios", "campaign", "kalman_batch", "campaign_stats", "harness", "trajectory",
           "trials", "margins"]


@pytest.mark.parametrize("name", CONTRACT)
def test_contract_name_importable_and_documented(name):
    obj = getattr(lessonkit, name)
    assert callable(obj), name
    doc = inspect.getdoc(obj) or ""
    assert ">>>" in doc, f"{name}: docstring needs a tiny example"
    assert len(doc) > 120, f"{name}: docstring should state formula, shapes and units"


def test_from_import_and_dir():
    ns = {}
    exec("from lessonkit import nees, run_campaign, ate, wilson_interval", ns)
    assert ns["nees"]([0.3, -0.4], [[0.09, 0.0], [0.0, 0.04]]) == pytest.approx(5.0)
    assert set(CONTRACT) <= set(dir(lessonkit))
    with pytest.raises(AttributeError):
        lessonkit.no_such_function  # noqa: B018 - the access is the test: it must raise


def test_root_api_is_exactly_the_modules_declared_all():
    """One declaration: each chapter module's __all__; the root exports their union, nothing else."""
    declared = {}
    for module in lessonkit.API_MODULES:
        mod = importlib.import_module(f"lessonkit.{module}")
        for name in mod.__all__:
            assert name not in declared, f"{name} public in two modules"
            declared[name] = mod
    public = set(lessonkit.__all__) - {"sim", "plots", "palette", "widgets", "book", *lessonkit.API_MODULES}
    assert public == set(declared)
    for name, mod in declared.items():
        assert getattr(lessonkit, name) is getattr(mod, name), name
    assert set(CONTRACT) <= public
    # the names the old hand-kept table had lost
    for name in ("paired_campaigns", "batch_filter", "RmseBand", "poses_from_tum", "ATEDetails", "RPEDetails",
                 "nees_2x2_adjugate", "range_bearing_information", "median_variance_gaussian",
                 "poisson_exposure_needed"):
        assert name in public, name


def test_import_lessonkit_stays_lazy():
    """The root import reads the modules' __all__ from source: it must not import numpy or scipy."""
    import subprocess
    import sys

    code = "import sys, lessonkit; print(sorted(m for m in ('numpy', 'scipy', 'matplotlib', 'typing') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_run_campaign_in_its_module():
    from lessonkit.campaign import run_campaign

    assert run_campaign is lessonkit.run_campaign


@pytest.mark.parametrize("module", MODULES)
def test_module_doctests(module):
    mod = importlib.import_module(f"lessonkit.{module}")
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"lessonkit.{module} has no doctest examples"
    assert result.failed == 0


def test_sim_package_keeps_every_public_name():
    """lessonkit.sim is a package split by subject; lessonkit.sim.X still works for every public X."""
    from lessonkit import sim

    for name in sim.__all__:
        obj = getattr(sim, name)
        home = getattr(obj, "__module__", None)
        assert home is None or home.startswith("lessonkit.sim"), (name, home)
    assert {"constant_velocity", "inject_fault", "run_filter", "cv_scenario", "STATE_ORDER"} <= set(sim.__all__)


def test_no_lessonkit_module_over_650_lines():
    import pathlib

    root = pathlib.Path(lessonkit.__file__).parent
    # lessonkit/check/ is split on its own owner's branch (issue 21 item 6, check side)
    long = {str(p.relative_to(root)): n for p in root.rglob("*.py") if "check" not in p.relative_to(root).parts
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 650}
    assert not long, long


def test_the_three_campaign_calls_take_at_most_eight_parameters():
    from lessonkit import run_campaign, run_filter_campaign

    for fn in (run_campaign, run_filter_campaign):
        assert len(inspect.signature(fn).parameters) <= 8, fn.__name__
    assert list(inspect.signature(run_filter_campaign).parameters)[:7] == [
        "make_filter", "scenario", "runs", "seed", "jobs", "client", "stream"]
    assert list(inspect.signature(run_campaign).parameters)[:3] == ["runs", "steps", "seed"]
