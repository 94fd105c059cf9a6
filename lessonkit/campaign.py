"""Chapter 5: Monte Carlo campaigns of a linear Kalman filter, batched over runs, with paired seeds.

A campaign fixes the scenario, randomises what nature randomises (process noise, measurement noise,
initial errors), runs M independent trials and keeps the full traces: errors (M, T, n), covariances
(M, T, n, n), NEES (M, T), innovations (M, T, m), S (M, T, m, m), NIS (M, T).

Two records describe it, one name per matrix: a :class:`World` (the truth: the model's ``F``, ``H``,
``Q``, ``R``, the mean start ``x0`` and the covariance ``P0`` of the filter's actual initial error)
and a :class:`Belief` (what the filter assumes: its ``Q``, ``R``, ``P0`` and an optional NIS gate).
A belief left empty is the honest one: it assumes the world's matrices.

Batched: all M runs advance together one time step at a time (numpy over the run axis). The key fact
that makes an ungated linear Kalman filter cheap to evaluate in bulk: its covariance recursion
``P -> S -> K -> P`` never looks at the data, so ``P_k``, ``S_k`` and ``K_k`` are the same for every run.
They are computed once for the whole campaign and broadcast (read-only ``np.broadcast_to`` views, so a
1000-run campaign stores one covariance sequence, not a thousand). With a validation gate (or with
dropouts that differ between runs) a run's covariance depends on which of *its* measurements were
accepted, so each run carries its own ``P`` (M, n, n), updated batched.

Where things live: this module is the campaign driver (the records, the seeded world simulation, the
runs); :mod:`lessonkit.kalman_batch` is the batched filter; :mod:`lessonkit.campaign_stats` holds
:class:`CampaignResult` and the statistics (re-exported here, so ``from lessonkit.campaign import
rmse_band`` keeps working); :mod:`lessonkit._batched` the small batched matrix kernels.

Conventions follow :mod:`lessonkit.sim`: state ``sim.STATE_ORDER``, errors ``truth - estimate``,
update-then-predict steps, row 0 = the initial state.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Optional

import numpy as np

from . import sim
from ._batched import CHUNK, truth_time_major
from ._validate import as_array, check_count, check_covariance, check_model, check_noise, check_probability, psd_factor
from .campaign_stats import (CampaignResult, RmseBand, empirical_covariance, mse_confidence_interval,  # noqa: F401 (re-exported)
                             paired_difference, paired_variance, rmse_band, runs_for_ci_width, variance_ratio)
from .harness import HarnessOptions, StreamedCampaign, paired_filter_campaigns, run_filter_campaign
from .kalman_batch import batch_filter

__all__ = ["run_campaign", "paired_campaigns", "World", "Belief", "run_filter_campaign",
           "paired_filter_campaigns", "StreamedCampaign", "HarnessOptions"]


def _default_x0(n):
    return np.array([0.0, 1.0, 0.0, 1.0]) if n == 4 else np.zeros(n)


def _default_P0(n):
    return np.diag([4.0, 1.0, 4.0, 1.0]) if n == 4 else np.eye(n)


@dataclass(frozen=True, eq=False)
class World:
    """The truth of a campaign: what nature does, whatever the filter believes.

    Parameters
    ----------
    model : object with ``F`` (n, n), ``H`` (m, n), ``Q`` (n, n) and ``R`` (m, m), optional
        The true motion and sensor: ``Q`` the true process noise (PSD), ``R`` the true measurement
        noise (SPD). Default :func:`lessonkit.sim.constant_velocity` (dt 1 s, q 0.1 m^2/s^3, r 1 m^2),
        state ``[x, vx, y, vy]``; another CV world is ``sim.constant_velocity(dt, q, r)``.
    x0 : array_like (n,), optional
        The true starting state of every run (default ``[0, 1, 0, 1]``, zeros if n != 4).
    P0 : array_like (n, n), optional
        Covariance of the filter's actual initial error ``x_true_0 - x_hat_0 ~ N(0, P0)``, SPD (default
        ``diag(4, 1, 4, 1)``: 2 m and 1 m/s; the identity if n != 4). It is a distribution you choose,
        never the filter's own claim: an honest :class:`Belief` claims exactly this ``P0``.
    faults : sequence of dict
        Keyword arguments of :func:`lessonkit.sim.inject_fault` (``kind``, ``start``, ...), applied in
        order to the measurement stream (``R`` defaults to the world's ``R``).
    truth : callable or array_like, optional
        ``truth(rng, runs, steps) -> (runs, steps, n)``, or an array (runs, steps, n) or (steps, n): a
        motion other than the model's own, e.g. ``lambda rng, M, T: sim.maneuvering_truth(T, 1.0, rng,
        runs=M)``. The callable gets the process-noise stream, so pairing still holds. The model's
        ``Q`` is then only the honest belief's default (pass a Belief's ``Q``), and ``x0`` must be left out.

    Attributes ``F``, ``H``, ``Q``, ``R`` (validated float arrays), ``n``, ``m`` and ``dt`` (the CV
    model's time step, else None) are filled in on construction.

    Examples
    --------
    >>> w = World(sim.constant_velocity(dt=0.5, q=1.0, r=4.0))
    >>> w.n, w.m, w.dt, w.R.tolist()
    (4, 2, 0.5, [[4.0, 0.0], [0.0, 4.0]])
    """

    model: Any = None
    x0: Any = None
    P0: Any = None
    faults: tuple = ()
    truth: Any = None
    F: np.ndarray = field(init=False, repr=False)
    H: np.ndarray = field(init=False, repr=False)
    Q: np.ndarray = field(init=False, repr=False)
    R: np.ndarray = field(init=False, repr=False)
    P0_factor: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        model = sim.constant_velocity() if self.model is None else self.model
        F, H, Q, R = check_model(model)
        n, m = F.shape[0], H.shape[0]
        Q = check_noise(Q, "model.Q", n, allow_zero=True)
        R = check_noise(R, "model.R", m, allow_zero=False)
        if self.truth is not None and self.x0 is not None:
            raise ValueError("x0: the starting state comes from truth; leave x0 out")
        x0 = as_array(_default_x0(n) if self.x0 is None else self.x0, "x0", ndim=1, last_dim=n)
        P0, L0 = check_covariance(_default_P0(n) if self.P0 is None else self.P0, "P0", n=n)
        if P0.ndim != 2:
            raise ValueError(f"P0: expected one ({n}, {n}) matrix, got shape {P0.shape}")
        if isinstance(self.faults, dict) or not hasattr(self.faults, "__iter__"):
            raise ValueError(f"faults: expected a sequence of dicts, got {type(self.faults).__name__}")
        faults = tuple(self.faults)
        for i, f in enumerate(faults):
            if not isinstance(f, dict) or "kind" not in f or "start" not in f:
                raise ValueError(f"faults: expected dicts with at least 'kind' and 'start', item {i} is {f!r}")
        if self.truth is not None and not callable(self.truth):
            as_array(self.truth, "truth", min_ndim=2)
        for k, v in (("model", model), ("x0", x0), ("P0", P0), ("faults", faults), ("F", F), ("H", H),
                     ("Q", Q), ("R", R), ("P0_factor", L0)):
            object.__setattr__(self, k, v)

    @property
    def n(self) -> int:
        """State dimension."""
        return self.F.shape[0]

    @property
    def m(self) -> int:
        """Measurement dimension."""
        return self.H.shape[0]

    @property
    def dt(self) -> Optional[float]:
        """The constant-velocity model's time step (s), or None for another model."""
        return self.model.dt if isinstance(self.model, sim.CVModel) else None


@dataclass(frozen=True, eq=False)
class Belief:
    """What the filter assumes. Every field left None is the honest choice: the world's own matrix.

    Parameters
    ----------
    Q : array_like (n, n), optional
        The filter's assumed process noise (PSD); default the world's ``Q``.
    R : array_like (m, m), optional
        The filter's assumed measurement noise (SPD); default the world's ``R``.
    P0 : array_like (n, n), optional
        The filter's initial covariance (SPD); default the world's ``P0`` (the initial error's true
        covariance).
    gate : float in (0, 1), optional
        Reject a measurement when ``NIS > chi2.ppf(gate, m)``.

    For a constant-velocity belief with another intensity or sensor variance, build the matrices
    from the model: ``Belief.from_model(world.model.with_noise(q=0.05, r=0.1))``.

    Examples
    --------
    >>> b = Belief(R=0.1 * np.eye(2))                     # trusts the sensor 10x too much
    >>> b.for_world(World()).Q.round(4)[0].tolist()       # Q left out: the world's
    [0.0333, 0.05, 0.0, 0.0]
    """

    Q: Any = None
    R: Any = None
    P0: Any = None
    gate: Optional[float] = None

    def __post_init__(self):
        for k, allow_zero in (("Q", True), ("R", False), ("P0", False)):
            v = getattr(self, k)
            if v is not None:
                A = as_array(v, k, ndim=2)
                if A.shape[0] != A.shape[1]:
                    raise ValueError(f"{k}: expected a square matrix, got shape {A.shape}")
                A = check_noise(A, k, A.shape[0], allow_zero=allow_zero)
                object.__setattr__(self, k, A)
        if self.gate is not None:
            object.__setattr__(self, "gate", check_probability(self.gate, "gate"))

    @classmethod
    def from_model(cls, model, P0=None, gate=None):
        """The belief that ``model``'s ``Q`` and ``R`` are the truth (e.g. ``cv.with_noise(r=0.1)``)."""
        _, _, Q, R = check_model(model)
        return cls(Q=Q, R=R, P0=P0, gate=gate)

    def for_world(self, world):
        """This belief with every default filled in from ``world`` and every size checked against it."""
        if not isinstance(world, World):
            raise ValueError(f"world: expected a lessonkit.World, got {type(world).__name__}")
        n, m = world.n, world.m
        Q = world.Q if self.Q is None else check_noise(self.Q, "Q", n, allow_zero=True)
        R = world.R if self.R is None else check_noise(self.R, "R", m, allow_zero=False)
        P0 = world.P0 if self.P0 is None else check_noise(self.P0, "P0", n, allow_zero=False)
        return replace(self, Q=Q, R=R, P0=P0)


@dataclass(frozen=True)
class _Draw:
    """One simulated world (time-major): truth (T, n, M), measurements z (T, m, M), x_hat0 (M, n)."""

    world: World
    runs: int
    steps: int
    seed: int
    truth: np.ndarray
    z: np.ndarray
    x_hat0: np.ndarray


def _check_records(world, belief):
    world = World() if world is None else world
    if not isinstance(world, World):
        raise ValueError(f"world: expected a lessonkit.World (or None for the default), got {type(world).__name__}")
    belief = Belief() if belief is None else belief
    if not isinstance(belief, Belief):
        raise ValueError(f"belief: expected a lessonkit.Belief (or None for the honest one), got {type(belief).__name__}")
    return world, belief.for_world(world)


def run_campaign(runs, steps, seed, world=None, belief=None):
    """A seed-controlled Monte Carlo campaign of a linear Kalman filter, batched over runs.

    The world (:class:`World`, default: a 2-D constant-velocity target, state ``[x, vx, y, vy]``, with
    position measurements) is simulated; a linear Kalman filter with the same F and H and the
    :class:`Belief`'s ``Q``, ``R``, ``P0`` (default: the world's, i.e. honest) runs on every draw.

    What is randomised, per run: the filter's initial error ``x_true_0 - x_hat_0 ~ N(0, world.P0)`` (a
    distribution you specify, never the filter's own P0: sampling from it would presume the
    consistency under test), the process noise and the measurement noise.

    Paired seeds: every random draw comes from ``numpy.random.SeedSequence(seed)`` child streams
    (starts, initial errors, process noise, measurement noise, faults) and none depends on the belief,
    so two campaigns with the same seed and world and different beliefs see identical truth and
    measurements: per-seed differences cancel the shared luck (:func:`paired_campaigns` simulates the
    world once for several beliefs).

    Batching: see :func:`~lessonkit.kalman_batch.batch_filter`; without a gate the covariance sequence
    is computed once.

    Parameters
    ----------
    runs : int >= 1
        Number of Monte Carlo runs M.
    steps : int >= 1
        Time steps T per run.
    seed : int >= 0
        Seed of every random draw (paired across beliefs, see above).
    world : World, optional
        The truth (default ``World()``).
    belief : Belief, optional
        The filter's assumptions (default ``Belief()``: honest).

    Returns
    -------
    CampaignResult, with ``config`` holding every setting (``world`` and ``belief`` among them).

    Examples
    --------
    >>> res = run_campaign(runs=200, steps=50, seed=1)
    >>> res.errors.shape, res.P.shape, res.nis.shape, res.shared_covariance
    ((200, 50, 4), (200, 50, 4, 4), (200, 50), True)
    >>> res.verdict("nees"), res.verdict("nis")
    ('consistent', 'consistent')
    >>> run_campaign(200, 50, 1, belief=Belief(R=0.1 * np.eye(2))).verdict("nees")   # trusts the sensor 10x
    'overconfident'
    """
    world, belief = _check_records(world, belief)
    return _filter_draw(_simulate(world, runs, steps, seed), belief)


def paired_campaigns(runs, steps, seed, filters, world=None):
    """Several beliefs on one simulated world (same seed: same truth, noise, initial errors).

    The world is simulated once and every filter runs on it, so the results share their truth and
    measurement arrays and every per-seed difference is a paired one.

    Parameters
    ----------
    runs, steps, seed : as for :func:`run_campaign`.
    filters : mapping
        ``name -> Belief`` (``Belief()`` is the honest filter).
    world : World, optional
        The truth (default ``World()``).

    Returns
    -------
    dict ``name -> CampaignResult``

    Examples
    --------
    >>> out = paired_campaigns(100, 40, seed=3, filters={"honest": Belief(), "trusting": Belief(R=0.1 * np.eye(2))})
    >>> [out[k].verdict() for k in ("honest", "trusting")]
    ['consistent', 'overconfident']
    >>> bool(np.shares_memory(out["honest"].truth, out["trusting"].truth))   # one world, not two
    True
    """
    if not hasattr(filters, "items") or len(filters) == 0:
        raise ValueError("filters: expected a non-empty mapping of name -> Belief")
    beliefs = {}
    for name, b in filters.items():
        if not isinstance(b, Belief):
            raise ValueError(f"filters: expected a lessonkit.Belief for {name!r}, got {type(b).__name__}")
        world, beliefs[name] = _check_records(world, b)
    draw = _simulate(world, runs, steps, seed)
    return {name: _filter_draw(draw, b) for name, b in beliefs.items()}


def _simulate(world, runs, steps, seed):
    """Draw the world: truth (T, n, M), measurements (T, m, M), initial estimates (M, n).

    Five independent child streams of SeedSequence(seed): starts (kept so that the streams of the
    other draws do not move), initial errors, process noise, measurement noise, faults; none depends on
    the filter, which is what makes seeds pair."""
    M = check_count(runs, "runs", minimum=1)
    T = check_count(steps, "steps", minimum=1)
    seed = check_count(seed, "seed", minimum=0)
    n, m = world.n, world.m
    F, H, Qt, Rt = world.F, world.H, world.Q, world.R
    _, s_init, s_proc, s_meas, s_fault = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5))
    truth = world.truth
    if truth is None:
        starts = np.broadcast_to(world.x0, (M, n))
        X = truth_time_major(F, psd_factor(Qt, "model.Q"), T, s_proc, np.ascontiguousarray(starts.T))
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
    if world.faults:
        zr = z.transpose(2, 0, 1)
        for f in world.faults:
            kw = dict(f)
            if kw["kind"] == "noise_scale":
                kw.setdefault("R", Rt)
            if kw["kind"] in ("noise_scale", "dropout"):
                kw.setdefault("rng", s_fault)
            zr = sim.inject_fault(zr, **kw)
        z = np.ascontiguousarray(zr.transpose(1, 2, 0))
    x_hat0 = X[0].T - s_init.standard_normal((M, n)) @ world.P0_factor.T    # truth - est ~ N(0, P0)
    return _Draw(world=world, runs=M, steps=T, seed=seed, truth=X, z=z, x_hat0=x_hat0)


def _filter_draw(draw, belief):
    """Run one (resolved) belief on a simulated world; record every setting in ``config``."""
    w = draw.world
    # run-major views of the time-major buffers: batch_filter turns them back without a copy
    res = batch_filter(draw.z.transpose(2, 0, 1), w.F, w.H, belief.Q, belief.R, draw.x_hat0, belief.P0,
                       gate=belief.gate, truth=draw.truth.transpose(2, 0, 1))
    res.config.update({"runs": draw.runs, "steps": draw.steps, "seed": draw.seed, "world": w, "belief": belief,
                       "Q_true": w.Q, "R_true": w.R, "x0": w.x0, "initial_error_cov": w.P0,
                       "initial_estimates": draw.x_hat0, "faults": list(w.faults)})
    if w.dt is not None:
        res.config["dt"] = w.dt
    return res
