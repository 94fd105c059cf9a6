"""Chapter 5: Monte Carlo campaigns of a linear Kalman filter, batched over runs, with paired seeds.

A campaign fixes the scenario, randomises what nature randomises (process noise, measurement noise,
initial errors), runs M independent trials and keeps the full traces: errors (M, T, n), covariances
(M, T, n, n), NEES (M, T), innovations (M, T, m), S (M, T, m, m), NIS (M, T).

Batched: all M runs advance together one time step at a time (numpy over the run axis). The key fact
that makes an ungated linear Kalman filter cheap to evaluate in bulk: its covariance recursion
``P -> S -> K -> P`` never looks at the data, so ``P_k``, ``S_k`` and ``K_k`` are the same for every run.
They are computed once for the whole campaign and broadcast (read-only ``np.broadcast_to`` views, so a
1000-run campaign stores one covariance sequence, not a thousand). With a validation gate (or with
dropouts that differ between runs) a run's covariance depends on which of *its* measurements were
accepted, so each run carries its own ``P`` (M, n, n), updated batched.

Where things live: this module is the campaign driver (the scenario and filter settings as frozen
:class:`WorldSpec` / :class:`FilterSpec`, the seeded world simulation, the runs);
:mod:`lessonkit.kalman_batch` is the batched filter; :mod:`lessonkit.campaign_stats` holds
:class:`CampaignResult` and the statistics (re-exported here, so ``from lessonkit.campaign import
rmse_band`` keeps working); :mod:`lessonkit._batched` the small batched matrix kernels.

Conventions follow :mod:`lessonkit.sim`: state ``sim.STATE_ORDER``, errors ``truth - estimate``,
update-then-predict steps, row 0 = the initial state.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import kalman_batch, sim
from ._batched import CHUNK, truth_time_major
from ._validate import (as_array, check_count, check_covariance, check_model, check_noise, check_positive,
                        check_probability, psd_factor)
from .campaign_stats import (CampaignResult, RmseBand, empirical_covariance, mse_confidence_interval,  # noqa: F401
                             paired_difference, paired_variance, rmse_band, runs_for_ci_width, variance_ratio)
from .harness import StreamedCampaign, paired_filter_campaigns, run_filter_campaign
from .kalman_batch import batch_filter  # noqa: F401  (re-exported: lessonkit.campaign.batch_filter)

__all__ = ["run_campaign", "paired_campaigns", "WorldSpec", "FilterSpec", "run_filter_campaign",
           "paired_filter_campaigns", "StreamedCampaign"]


@dataclass(frozen=True)
class WorldSpec:
    """A validated campaign scenario: everything that does not depend on the filter's settings.

    ``runs`` (M), ``steps`` (T), ``seed``; the true model ``F`` (n, n), ``H`` (m, n), ``Q_true``,
    ``R_true``; ``cv`` the constant-velocity model when the scenario is one (else None); the starting
    state ``x0`` (n,) and its spread ``x0_cov``; the filter's initial-error covariance
    ``init_error_cov`` (n, n) with its Cholesky factor ``init_error_factor``; the measurement
    ``faults`` (dicts of :func:`lessonkit.sim.inject_fault` arguments); a custom ``truth`` or None.
    """

    runs: int
    steps: int
    seed: int
    F: np.ndarray
    H: np.ndarray
    Q_true: np.ndarray
    R_true: np.ndarray
    cv: Optional[sim.CVModel]
    x0: np.ndarray
    x0_cov: Any
    init_error_cov: np.ndarray
    init_error_factor: np.ndarray
    faults: tuple
    truth: Any

    @property
    def n(self) -> int:
        """State dimension."""
        return self.F.shape[0]

    @property
    def m(self) -> int:
        """Measurement dimension."""
        return self.H.shape[0]


@dataclass(frozen=True)
class FilterSpec:
    """A validated filter configuration: assumed ``Q`` (n, n) and ``R`` (m, m), prior ``P0``, NIS ``gate``."""

    Q: np.ndarray
    R: np.ndarray
    P0: np.ndarray
    gate: Optional[float]


@dataclass(frozen=True)
class _World:
    """One simulated world (time-major): truth (T, n, M), measurements z (T, m, M), x_hat0 (M, n)."""

    spec: WorldSpec
    truth: np.ndarray
    z: np.ndarray
    x_hat0: np.ndarray


def run_campaign(runs, steps, seed, *, model=None, dt=None, q_true=None, r_true=None, q_filter=None,
                 r_filter=None, Q_true=None, R_true=None, Q_filter=None, R_filter=None, x0=None,
                 x0_cov=None, init_error_cov=None, P0=None, gate=None, faults=None, truth=None):
    """A seed-controlled Monte Carlo campaign of a linear Kalman filter, batched over runs.

    Scenario (the world): a 2-D constant-velocity target (:func:`lessonkit.sim.constant_velocity`,
    state ``[x, vx, y, vy]``) with true process noise ``Q_true`` and position measurements with true
    noise ``R_true``. Filter (the belief): the same F and H with assumed ``Q_filter``, ``R_filter``.
    The defaults are honest: assumed noise = true noise, ``P0`` = the initial-error covariance.

    What is randomised, per run: the starting state (``x0 ~ N(x0, x0_cov)`` if ``x0_cov`` is given),
    the filter's initial error ``x_true_0 - x_hat_0 ~ N(0, init_error_cov)`` (a distribution you
    specify, never the filter's own P0: sampling from P0 would presume the consistency under test), the
    process noise and the measurement noise.

    Paired seeds: every random draw comes from ``numpy.random.SeedSequence(seed)`` child streams
    (starts, initial errors, process noise, measurement noise, faults) and none depends on the filter's
    settings, so two campaigns with the same seed and different ``q_filter/r_filter/Q_filter/R_filter/
    P0/gate`` see identical truth and measurements: per-seed differences cancel the shared luck.

    Batching: see :func:`batch_filter`; without a gate the covariance sequence is computed once.

    Parameters
    ----------
    runs : int >= 1
        Number of Monte Carlo runs M.
    steps : int >= 1
        Time steps T per run.
    seed : int >= 0
        Seed of every random draw (paired across filter settings, see above).
    model : object with F, H, Q, R, optional
        Replaces the constant-velocity scenario (then leave ``dt``, ``q_true``, ``r_true`` out).
    dt : float, optional
        Time step in seconds (default 1.0).
    q_true : float, optional
        True white-acceleration intensity in m^2/s^3 (default 0.1).
    r_true : float, optional
        True measurement noise variance per axis in m^2 (default 1.0).
    q_filter, r_filter : float, optional
        The filter's assumed q and r (constant-velocity scenario only); default: the true values.
    Q_true, R_true, Q_filter, R_filter : array_like, optional
        Full noise matrices, overriding the scalar forms.
    x0 : array_like, shape (n,), optional
        Mean starting state (default ``[0, 1, 0, 1]``).
    x0_cov : array_like, shape (n, n), optional
        Spread of the starting states across runs.
    init_error_cov : array_like, shape (n, n), optional
        Covariance of the filter's initial error, SPD (default ``diag(4, 1, 4, 1)``: 2 m, 1 m/s).
    P0 : array_like, shape (n, n), optional
        The filter's initial covariance, SPD (default ``init_error_cov``).
    gate : float in (0, 1) or None
        Reject a measurement when ``NIS > chi2.ppf(gate, m)``.
    faults : sequence of dict, optional
        Keyword arguments of :func:`lessonkit.sim.inject_fault` (``kind``, ``start``, ...), applied in
        order to the measurement stream (``R`` defaults to ``R_true``).
    truth : callable or array_like, optional
        ``truth(rng, runs, steps) -> (runs, steps, n)``, or an array (runs, steps, n) or (steps, n): a
        scenario other than the CV model's own motion, e.g.
        ``lambda rng, M, T: lessonkit.sim.maneuvering_truth(T, 1.0, rng, runs=M)``. The callable gets
        the process-noise stream, so pairing still holds. ``Q_true``/``q_true`` then only set the
        filter's default assumption (no longer "honest": pass ``q_filter``), and ``x0``/``x0_cov`` must
        be left out. A single (steps, n) trajectory for every run evaluates one maneuver, not the filter.

    Returns
    -------
    CampaignResult, with ``config`` holding every setting.

    Examples
    --------
    >>> res = run_campaign(runs=200, steps=50, seed=1)
    >>> res.errors.shape, res.P.shape, res.nis.shape, res.shared_covariance
    ((200, 50, 4), (200, 50, 4, 4), (200, 50), True)
    >>> res.verdict("nees"), res.verdict("nis")
    ('consistent', 'consistent')
    >>> run_campaign(runs=200, steps=50, seed=1, r_filter=0.1).verdict("nees")   # trusts the sensor 10x
    'overconfident'
    """
    spec = _world_spec(runs, steps, seed, model=model, dt=dt, q_true=q_true, r_true=r_true,
                       Q_true=Q_true, R_true=R_true, x0=x0, x0_cov=x0_cov,
                       init_error_cov=init_error_cov, faults=faults, truth=truth)
    fspec = _filter_spec(spec, q_filter=q_filter, r_filter=r_filter, Q_filter=Q_filter,
                         R_filter=R_filter, P0=P0, gate=gate)
    return _filter_world(_simulate(spec), fspec)


_FILTER_KEYS = ("q_filter", "r_filter", "Q_filter", "R_filter", "P0", "gate")


def paired_campaigns(runs, steps, seed, filters, **world):
    """Several filter configurations on one simulated world (same seed: same truth, noise, initial errors).

    The world is simulated once and every filter runs on it, so the results share their truth and
    measurement arrays and every per-seed difference is a paired one.

    Parameters
    ----------
    runs, steps, seed : as for :func:`run_campaign`.
    filters : mapping
        ``name -> dict`` of filter settings, keys among ``q_filter``, ``r_filter``, ``Q_filter``,
        ``R_filter``, ``P0``, ``gate`` (an empty dict is the honest filter).
    **world
        The scenario keyword arguments of :func:`run_campaign` (``dt``, ``q_true``, ``r_true``,
        ``model``, ``Q_true``, ``R_true``, ``x0``, ``x0_cov``, ``init_error_cov``, ``faults``, ``truth``).

    Returns
    -------
    dict ``name -> CampaignResult``

    Examples
    --------
    >>> out = paired_campaigns(100, 40, seed=3, filters={"honest": {}, "trusting": {"r_filter": 0.1}})
    >>> [out[k].verdict() for k in ("honest", "trusting")]
    ['consistent', 'overconfident']
    >>> bool(np.shares_memory(out["honest"].truth, out["trusting"].truth))   # one world, not two
    True
    """
    if not hasattr(filters, "items") or len(filters) == 0:
        raise ValueError("filters: expected a non-empty mapping of name -> filter settings")
    bad = [k for k in world if k in _FILTER_KEYS]
    if bad:
        raise ValueError(f"{bad[0]}: a filter setting; put it in filters, not in the world arguments")
    spec = _world_spec(runs, steps, seed, **world)
    fspecs = {}
    for name, cfg in filters.items():
        if not hasattr(cfg, "items"):
            raise ValueError(f"filters: expected a dict of settings for {name!r}, got {type(cfg).__name__}")
        unknown = [k for k in cfg if k not in _FILTER_KEYS]
        if unknown:
            raise ValueError(f"filters: unknown setting {unknown[0]!r} for {name!r}; use {_FILTER_KEYS}")
        fspecs[name] = _filter_spec(spec, **cfg)
    wsim = _simulate(spec)
    return {name: _filter_world(wsim, f) for name, f in fspecs.items()}


def _world_spec(runs, steps, seed, *, model=None, dt=None, q_true=None, r_true=None, Q_true=None,
                R_true=None, x0=None, x0_cov=None, init_error_cov=None, faults=None, truth=None):
    """Validate the scenario (everything that does not depend on the filter's settings) into a WorldSpec."""
    M = check_count(runs, "runs", minimum=1)
    T = check_count(steps, "steps", minimum=1)
    seed = check_count(seed, "seed", minimum=0)
    if model is not None:
        for nm, v in (("dt", dt), ("q_true", q_true), ("r_true", r_true)):
            if v is not None:
                raise ValueError(f"{nm}: pass either model or dt/q_true/r_true, not both")
        F, H, Qt, Rt = check_model(model)
        cv = model if isinstance(model, sim.CVModel) else None
    else:
        cv = sim.constant_velocity(sim.DEFAULT_DT if dt is None else dt,
                                   sim.DEFAULT_Q if q_true is None else q_true,
                                   sim.DEFAULT_R if r_true is None else r_true)
        F, H, Qt, Rt = cv.F, cv.H, cv.Q, cv.R
    n, m = F.shape[0], H.shape[0]
    Qt = check_noise(Qt if Q_true is None else Q_true, "Q_true", n, allow_zero=True)
    Rt = check_noise(Rt if R_true is None else R_true, "R_true", m, allow_zero=False)
    if truth is not None:
        for nm, v in (("x0", x0), ("x0_cov", x0_cov)):
            if v is not None:
                raise ValueError(f"{nm}: the starting state comes from truth; leave {nm} out")
    if x0 is None:
        x0 = np.array([0.0, 1.0, 0.0, 1.0]) if n == 4 else np.zeros(n)
    x0 = as_array(x0, "x0", ndim=1, last_dim=n)
    if init_error_cov is None:
        init_error_cov = np.diag([4.0, 1.0, 4.0, 1.0]) if n == 4 else np.eye(n)
    C0, L0 = check_covariance(init_error_cov, "init_error_cov", n=n)
    if x0_cov is not None:
        check_noise(x0_cov, "x0_cov", n, allow_zero=True)
    faults = list(faults or ())
    for i, f in enumerate(faults):
        if not isinstance(f, dict) or "kind" not in f or "start" not in f:
            raise ValueError(f"faults: expected dicts with at least 'kind' and 'start', item {i} is {f!r}")
    return WorldSpec(runs=M, steps=T, seed=seed, F=F, H=H, Q_true=Qt, R_true=Rt, cv=cv, x0=x0,
                     x0_cov=x0_cov, init_error_cov=C0, init_error_factor=L0, faults=tuple(faults), truth=truth)


def _filter_spec(spec, *, q_filter=None, r_filter=None, Q_filter=None, R_filter=None, P0=None,
                 gate=None):
    """Validate one filter configuration against a scenario; defaults are the honest settings."""
    n, m, cv = spec.n, spec.m, spec.cv
    if Q_filter is not None and q_filter is not None:
        raise ValueError("Q_filter: pass either q_filter or Q_filter, not both")
    if R_filter is not None and r_filter is not None:
        raise ValueError("R_filter: pass either r_filter or R_filter, not both")
    if Q_filter is None:
        if q_filter is None:
            Qf = spec.Q_true
        elif cv is None:
            raise ValueError("q_filter: the scalar form needs the constant-velocity scenario; pass Q_filter")
        else:
            Qf = sim.constant_velocity(cv.dt, check_positive(q_filter, "q_filter", allow_zero=True), 1.0).Q
    else:
        Qf = Q_filter
    Qf = check_noise(Qf, "Q_filter", n, allow_zero=True)
    if R_filter is None:
        Rf = spec.R_true if r_filter is None else check_positive(r_filter, "r_filter") * np.eye(m)
    else:
        Rf = R_filter
    Rf = check_noise(Rf, "R_filter", m, allow_zero=False)
    P0 = spec.init_error_cov if P0 is None else check_covariance(P0, "P0", n=n)[0]
    if P0.ndim != 2:
        raise ValueError(f"P0: expected one ({n}, {n}) matrix, got shape {P0.shape}")
    if gate is not None:
        gate = check_probability(gate, "gate")
    return FilterSpec(Q=Qf, R=Rf, P0=P0, gate=gate)


def _simulate(spec):
    """Draw the world: truth (T, n, M), measurements (T, m, M), initial estimates (M, n).

    Five independent child streams of SeedSequence(seed): starts, initial errors, process noise,
    measurement noise, faults; none depends on the filter, which is what makes seeds pair."""
    M, T, n, m = spec.runs, spec.steps, spec.n, spec.m
    F, H, Qt, Rt = spec.F, spec.H, spec.Q_true, spec.R_true
    s_start, s_init, s_proc, s_meas, s_fault = (np.random.default_rng(s)
                                                for s in np.random.SeedSequence(spec.seed).spawn(5))
    truth = spec.truth
    if truth is None:
        starts = np.broadcast_to(spec.x0, (M, n))
        if spec.x0_cov is not None:
            G0 = psd_factor(np.asarray(spec.x0_cov, float), "x0_cov")
            starts = starts + s_start.standard_normal((M, n)) @ G0.T
        X = truth_time_major(F, psd_factor(Qt, "Q_true"), T, s_proc,
                                  np.ascontiguousarray(starts.T))
    else:
        Xr = truth(s_proc, M, T) if callable(truth) else truth
        Xr = as_array(Xr, "truth", min_ndim=2)
        if Xr.shape == (T, n):
            Xr = np.broadcast_to(Xr, (M, T, n))
        if Xr.shape != (M, T, n):
            raise ValueError(f"truth: expected shape ({M}, {T}, {n}) or ({T}, {n}), got {Xr.shape}")
        X = np.ascontiguousarray(Xr.transpose(1, 2, 0))
    Lr = np.linalg.cholesky(Rt)
    # z = H x + Lr e, e ~ N(0, I) drawn in one call; formed in place in the draws' buffer, a block of
    # steps at a time (the noise term goes through a small scratch buffer): the same bits as
    # H @ X + Lr @ e, without two full-size temporaries.
    z = s_meas.standard_normal((T, m, M))
    rows = max(1, min(T, CHUNK // max(M, 1)))
    v = np.empty((rows, m, M))
    for t0 in range(0, T, rows):
        t1 = min(T, t0 + rows)
        vb = np.matmul(Lr, z[t0:t1], out=v[:t1 - t0])
        np.matmul(H, X[t0:t1], out=z[t0:t1])
        z[t0:t1] += vb
    if spec.faults:
        zr = z.transpose(2, 0, 1)
        for f in spec.faults:
            kw = dict(f)
            if kw["kind"] == "noise_scale":
                kw.setdefault("R", Rt)
            if kw["kind"] in ("noise_scale", "dropout"):
                kw.setdefault("rng", s_fault)
            zr = sim.inject_fault(zr, **kw)
        z = np.ascontiguousarray(zr.transpose(1, 2, 0))
    x_hat0 = X[0].T - s_init.standard_normal((M, n)) @ spec.init_error_factor.T    # truth - est ~ N(0, C0)
    return _World(spec=spec, truth=X, z=z, x_hat0=x_hat0)


def _filter_world(world, f):
    """Run one filter configuration on a simulated world; record every setting in ``config``."""
    spec = world.spec
    res = kalman_batch._filter_time_major(world.z, spec.F, spec.H, f.Q, f.R,
                                          np.ascontiguousarray(world.x_hat0.T), f.P0, f.gate, world.truth)
    res.config.update({"runs": spec.runs, "steps": spec.steps, "seed": spec.seed, "Q_true": spec.Q_true,
                       "R_true": spec.R_true, "init_error_cov": spec.init_error_cov, "x0": spec.x0,
                       "x0_cov": spec.x0_cov, "initial_estimates": world.x_hat0,
                       "faults": list(spec.faults)})
    if spec.cv is not None:
        res.config["dt"] = spec.cv.dt
    return res
