"""Monte Carlo campaigns for *any* filter: local processes or a Dask cluster, in memory or streamed.

:func:`run_filter_campaign` runs a filter you build (filterpy's ``KalmanFilter``,
``ExtendedKalmanFilter``, ``UnscentedKalmanFilter``, or any object with ``predict()``, ``update(z)``,
``x`` and ``P``) over ``runs`` independent draws of a scenario, and returns the same
:class:`~lessonkit.campaign_stats.CampaignResult` as :func:`lessonkit.run_campaign`, so every statistic,
figure and verdict of Chapter 5 works on it. It is imported from :mod:`lessonkit.campaign` (and the
package root); this module holds the machinery.

How a run goes (the course's convention, as :func:`lessonkit.sim.run_filter`): the fresh filter's
``(x, P)`` is its prior for the state at the first measurement; at every step it updates with ``z_k``
(a NaN row is a missing measurement: no update), the posterior is recorded, then it predicts.

Seeds: run ``r`` draws all its randomness from ``numpy.random.default_rng(SeedSequence(seed).spawn(runs)[r])``,
whatever the chunking, the number of workers or the order chunks finish in, so the same seed gives the
same numbers everywhere, and :func:`paired_filter_campaigns` runs every filter on each run's one draw
(common random numbers, Chapter 5's paired seeds).
"""
from __future__ import annotations

import math
import pickle
import sys
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from ._stream import HIST_EDGES, StreamedCampaign, add_sums, chunk_sums, streamed_result  # noqa: F401 (HIST_EDGES re-exported)
from ._validate import as_array, check_count, check_probability


# --------------------------------------------------------------------------------------------------
# filter adapters
# --------------------------------------------------------------------------------------------------
class _Adapter:
    """Uniform ``update(z)``, ``predict()``, ``x`` (n,), ``P`` (n, n), ``innovation()`` over filter kinds."""

    def __init__(self, f, update_kwargs):
        for attr in ("predict", "update"):
            if not callable(getattr(f, attr, None)):
                raise ValueError(f"make_filter: the filter must have a {attr}() method, got {type(f).__name__}")
        for attr in ("x", "P"):
            if getattr(f, attr, None) is None:
                raise ValueError(f"make_filter: the filter must expose its state {attr!r}, got {type(f).__name__}")
        self.f = f
        self.kwargs = update_kwargs
        # filterpy's EKF keeps x as a column and forms y = z - Hx(x) as given: give it columns, or a
        # (2,) residual would broadcast against the (4, 1) state into a (4, 4) "state"
        self.column = type(f).__name__ == "ExtendedKalmanFilter"
        # filterpy's UKF updates from the sigma points its last predict() left; a fresh filter has none
        # yet, so draw them from its prior (x, P), as predict() would have
        if type(f).__name__ == "UnscentedKalmanFilter" and hasattr(f, "points_fn"):
            f.sigmas_f = f.points_fn.sigma_points(f.x, f.P)
        if self.column and not update_kwargs:
            raise ValueError("update_kwargs: filterpy's ExtendedKalmanFilter.update needs HJacobian and Hx; "
                             "pass update_kwargs={'HJacobian': ..., 'Hx': ...}")

    def update(self, z):
        kw = dict(self.kwargs(z) if callable(self.kwargs) else (self.kwargs or {}))
        if self.column:
            hx = kw.get("Hx")
            if hx is not None:
                kw["Hx"] = lambda x, *a, _h=hx: np.reshape(_h(x, *a), (-1, 1))
            z = np.reshape(z, (-1, 1))
        self.f.update(z, **kw)

    def predict(self):
        self.f.predict()

    def state(self):
        return np.asarray(self.f.x, dtype=float).reshape(-1), np.asarray(self.f.P, dtype=float)

    def innovation(self):
        y, S = getattr(self.f, "y", None), getattr(self.f, "S", None)
        if y is None or S is None:
            return None, None
        return np.asarray(y, dtype=float).reshape(-1), np.atleast_2d(np.asarray(S, dtype=float))


# --------------------------------------------------------------------------------------------------
# one chunk of runs (what a worker executes)
# --------------------------------------------------------------------------------------------------
def _one_run(make_filter, truth, z, update_kwargs, run):
    """One run of a fresh filter; ValueError naming the run and the step if its state breaks down."""
    T, n = truth.shape
    m = z.shape[1]
    ad = _Adapter(make_filter(), update_kwargs)
    est = np.empty((T, n))
    P = np.empty((T, n, n))
    inn = np.full((T, m), np.nan)
    S = np.full((T, m, m), np.nan)
    have_inn = True
    for k in range(T):
        present = bool(np.all(np.isfinite(z[k])))
        if present:
            try:
                ad.update(z[k].copy())
            except np.linalg.LinAlgError as exc:
                raise ValueError(f"make_filter: run {run}, step {k}: the filter's update failed ({exc})") from None
            y, Sk = ad.innovation()
            if y is None:
                have_inn = False
            elif y.shape != (m,) or Sk.shape != (m, m):
                raise ValueError(f"make_filter: the filter's innovation y {y.shape} / S {Sk.shape} do not match "
                                 f"the measurement size m = {m}")
            else:
                _check_pd(Sk, "S", run, k, finite_what="innovation covariance S")
                if not np.all(np.isfinite(y)):
                    raise ValueError(f"make_filter: run {run}, step {k}: the filter's innovation y turned "
                                     f"non-finite ({y.tolist()})")
                inn[k], S[k] = y, Sk
        x, Pk = ad.state()
        if x.shape != (n,) or Pk.shape != (n, n):
            raise ValueError(f"make_filter: the filter's x {x.shape} / P {Pk.shape} do not match the scenario's "
                             f"state size n = {n}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"make_filter: run {run}, step {k}: the filter's state x turned non-finite ({x.tolist()})")
        _check_pd(Pk, "P", run, k, finite_what="covariance P")
        est[k], P[k] = x, Pk
        ad.predict()
    return est, P, (inn, S) if have_inn else (None, None)


_TINY = np.finfo(float).tiny


def _check_pd(A, name, run, step, finite_what):
    """ValueError naming run and step unless ``A`` is finite, symmetric and positive definite."""
    if not np.isfinite(A).all():
        raise ValueError(f"make_filter: run {run}, step {step}: the filter's {finite_what} turned non-finite")
    size = np.abs(A)
    scale = max(float(size.max()), _TINY)
    # np.allclose(A, A.T, rtol=1e-6, atol=1e-9 * scale) for a finite A, without its per-call overhead
    # (this runs twice per step of every run)
    if not (np.abs(A - A.T) <= 1e-9 * scale + 1e-6 * size.T).all():
        raise ValueError(f"make_filter: run {run}, step {step}: the filter's {finite_what} is not symmetric")
    try:
        np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        w = float(np.linalg.eigvalsh(0.5 * (A + A.T))[0])
        raise ValueError(f"make_filter: run {run}, step {step}: the filter's {finite_what} is not positive "
                         f"definite (smallest eigenvalue {w:.3g})") from None


def _quad(v, M):
    """v^T M^-1 v over leading axes (Cholesky); NaN where v has NaN (missing measurements)."""
    ok = np.all(np.isfinite(v), axis=-1)
    out = np.full(v.shape[:-1], np.nan)
    if np.any(ok):
        L = np.linalg.cholesky(M[ok])
        w = np.linalg.solve(L, v[ok][..., None])[..., 0]
        out[ok] = np.sum(w * w, axis=-1)
    return out


def _dumps(obj):
    """Serialise the filters and scenario for worker processes: cloudpickle when installed (lambdas,
    local functions), else the standard library's pickle (module-level functions and classes only)."""
    try:
        import cloudpickle
    except ImportError:
        try:
            return pickle.dumps(obj)
        except (pickle.PicklingError, AttributeError, TypeError) as exc:
            raise ValueError(f"make_filter/scenario: cannot be serialised for the worker processes with the standard "
                             f"pickle ({exc}); define them at module level, or install cloudpickle, which ships "
                             f"lambdas and local functions: pip install 'lessonkit[cluster]'") from None
    try:
        return cloudpickle.dumps(obj)
    except Exception as exc:  # noqa: BLE001 - report what could not be shipped to the workers
        raise ValueError(f"make_filter/scenario: cannot be serialised for the workers ({exc})") from None


def _loads(payload):
    """The ``(filters, scenario, update_kwargs)`` of a chunk: as given in this process, or unpickled."""
    if isinstance(payload, tuple):
        return payload
    return pickle.loads(payload)   # a cloudpickle payload loads with pickle when cloudpickle is importable


def _draw(scenario, child):
    rng = np.random.default_rng(child)
    out = scenario(rng)
    if not (isinstance(out, tuple) and len(out) == 2):
        raise ValueError("scenario: expected scenario(rng) to return (truth, measurements)")
    truth = as_array(out[0], "scenario truth", ndim=2)
    z = as_array(out[1], "scenario measurements", ndim=2, finite=False)
    if z.shape[0] != truth.shape[0]:
        raise ValueError(f"scenario: truth has {truth.shape[0]} steps but measurements {z.shape[0]}")
    if np.any(np.isinf(z)):
        raise ValueError("scenario measurements: expected finite values or NaN (missing), found inf")
    return truth, z


def _chunk(payload, seed, start, stop, stream, confidence):
    """Run every filter of ``payload`` on runs ``start..stop-1``; arrays or streamed sums.

    Run r is seeded by ``SeedSequence(seed, spawn_key=(r,))``, which is exactly child r of
    ``SeedSequence(seed).spawn(runs)``: built here, in the worker, so no list of a million seeds is held
    or shipped anywhere."""
    filters, scenario, update_kwargs = _loads(payload)
    runs = []
    for r in range(start, stop):
        child = np.random.SeedSequence(seed, spawn_key=(r,))
        truth, z = _draw(scenario, child)
        per_filter = {name: _one_run(mk, truth, z, update_kwargs.get(name), r) for name, mk in filters.items()}
        runs.append((truth, z, per_filter))
    out = {}
    for name in filters:
        truth = np.stack([r[0] for r in runs])
        z = np.stack([r[1] for r in runs])
        est = np.stack([r[2][name][0] for r in runs])
        P = np.stack([r[2][name][1] for r in runs])
        has_inn = all(r[2][name][2][0] is not None for r in runs)
        inn = np.stack([r[2][name][2][0] for r in runs]) if has_inn else None
        S = np.stack([r[2][name][2][1] for r in runs]) if has_inn else None
        err = truth - est
        nees = _quad(err, P)
        nis = _quad(inn, S) if has_inn else None
        arrays = dict(truth=truth, measurements=z, estimates=est, errors=err, P=P, nees=nees,
                      innovations=inn, S=S, nis=nis)
        out[name] = chunk_sums(arrays, confidence) if stream else arrays
    return out


def _concat(parts, name, config):
    from .campaign_stats import CampaignResult

    def cat(key):
        if any(p[name][key] is None for p in parts):
            return None
        return np.concatenate([p[name][key] for p in parts], axis=0)

    nis = cat("nis")
    return CampaignResult(truth=cat("truth"), estimates=cat("estimates"), measurements=cat("measurements"),
                          errors=cat("errors"), P=cat("P"), nees=cat("nees"), innovations=cat("innovations"),
                          S=cat("S"), nis=nis, accepted=None if nis is None else np.isfinite(nis),
                          shared_covariance=False, config=dict(config))


# --------------------------------------------------------------------------------------------------
# running the chunks: in this process, local processes, or Dask
# --------------------------------------------------------------------------------------------------
def _connect(client):
    if isinstance(client, str):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - dask is in the dev/cluster extras
            raise ValueError("client: a scheduler address needs dask.distributed (pip install 'dask[distributed]')") from None
        try:
            return Client(client, timeout="5s"), True
        except (OSError, TimeoutError) as exc:
            raise ConnectionError(f"client: cannot reach a Dask scheduler at {client!r} ({exc}); start one with "
                                  f"'dask scheduler' and pass its address, e.g. 'tcp://host:8786'") from None
    if not (hasattr(client, "submit") and hasattr(client, "gather")):
        raise ValueError(f"client: expected a distributed.Client or a scheduler address string, got {type(client).__name__}")
    return client, False


def _progress(total, enabled):
    progress_asked = enabled is True
    if enabled is None:
        enabled = total > 1 and sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress_asked:
            raise ImportError("progress: the progress bar needs tqdm (pip install tqdm, or 'lessonkit[course]')") from None
        return None

    return tqdm(total=total, unit="chunk", desc="campaign", leave=False)


class _InOrder:
    """Hands chunk results to ``fold(result)`` in chunk order, whatever order they arrive in (so streamed
    sums are the same bits on any number of workers); holds only those that arrived early."""

    def __init__(self, fold, bar):
        self.fold, self.bar, self.next, self.early = fold, bar, 0, {}

    def put(self, i, result):
        self.early[i] = result
        while self.next in self.early:
            self.fold(self.early.pop(self.next))
            self.next += 1
        if self.bar is not None:
            self.bar.update(1)


def _execute(payload, seed, chunks, stream, confidence, jobs, client, progress, fold):
    """Run the chunks (``(start, stop)`` run ranges) and fold their results in chunk order.

    At most a few chunks per worker are in flight at once, so memory does not grow with the number of
    runs (the streamed mode's promise) and a lost worker costs only its chunks."""
    bar = _progress(len(chunks), progress)
    order = _InOrder(fold, bar)
    try:
        if client is not None:
            from distributed import as_completed

            cl, own = _connect(client)
            try:
                data = cl.scatter(payload, broadcast=True)
                window = 4 * max(1, len(cl.scheduler_info().get("workers", {})))
                todo = iter(enumerate(chunks))
                keys, live = {}, as_completed()

                def submit_task():
                    item = next(todo, None)
                    if item is not None:
                        i, (a, b) = item
                        fut = cl.submit(_chunk, data, seed, a, b, stream, confidence, pure=False)
                        keys[fut.key] = i
                        live.add(fut)

                for _ in range(window):
                    submit_task()
                for fut in live:                                 # Dask reruns a chunk whose worker died
                    order.put(keys.pop(fut.key), fut.result())
                    submit_task()
            finally:
                if own:
                    cl.close()
        elif jobs == 1:
            for i, (a, b) in enumerate(chunks):
                order.put(i, _chunk(payload, seed, a, b, stream, confidence))
        else:
            import concurrent.futures as cf
            import multiprocessing as mp

            ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
            with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
                todo = iter(enumerate(chunks))
                running = {}

                def submit():
                    item = next(todo, None)
                    if item is not None:
                        i, (a, b) = item
                        running[pool.submit(_chunk, payload, seed, a, b, stream, confidence)] = i

                for _ in range(4 * jobs):
                    submit()
                while running:
                    done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
                    for fut in done:
                        order.put(running.pop(fut), fut.result())
                        submit()
    finally:
        if bar is not None:
            bar.close()


@dataclass(frozen=True)
class HarnessOptions:
    """How :func:`run_filter_campaign` (and :func:`paired_filter_campaigns`) runs and summarises.

    Parameters
    ----------
    update_kwargs : dict or callable, optional
        Extra keyword arguments of each ``update`` call, or ``update_kwargs(z) -> dict``: the hook for
        an EKF's ``HJacobian`` and ``Hx`` (e.g. ``scenario.ekf_hooks()``). For
        :func:`paired_filter_campaigns`: a mapping ``filter name -> that``.
    chunk_size : int >= 1, optional
        Runs per task (default from ``runs`` only, so results do not depend on ``jobs``).
    progress : bool or None
        Show a progress bar over chunks (None: when stderr is a terminal and tqdm is installed).
    confidence : float in (0, 1)
        Coverage level of the streamed summaries.
    rmse_axes : sequence of int, optional
        State components of the streamed ``rmse`` (default: all).

    Examples
    --------
    >>> HarnessOptions(chunk_size=10, progress=False).chunk_size
    10
    """

    update_kwargs: Any = None
    chunk_size: Optional[int] = None
    progress: Optional[bool] = None
    confidence: float = 0.95
    rmse_axes: Optional[tuple] = None

    def __post_init__(self):
        u = self.update_kwargs
        if u is not None and not callable(u) and not hasattr(u, "items"):
            raise ValueError(f"update_kwargs: expected a dict, a callable update_kwargs(z) -> dict or None, "
                             f"got {type(u).__name__}")
        if self.chunk_size is not None:
            object.__setattr__(self, "chunk_size", check_count(self.chunk_size, "chunk_size", minimum=1))
        if self.progress is not None and not isinstance(self.progress, bool):
            raise ValueError(f"progress: expected True, False or None, got {self.progress!r}")
        object.__setattr__(self, "confidence", check_probability(self.confidence, "confidence"))
        if self.rmse_axes is not None:
            try:
                axes = tuple(int(a) for a in self.rmse_axes)
            except (TypeError, ValueError):
                raise ValueError(f"rmse_axes: expected a sequence of state indices, got {self.rmse_axes!r}") from None
            if not axes or any(a < 0 for a in axes):
                raise ValueError(f"rmse_axes: expected non-negative state indices, got {axes}")
            object.__setattr__(self, "rmse_axes", axes)


def _options(options):
    if options is None:
        return HarnessOptions()
    if not isinstance(options, HarnessOptions):
        raise ValueError(f"options: expected a lessonkit.HarnessOptions, got {type(options).__name__}")
    return options


def _campaign(filters, scenario, runs, seed, jobs, client, stream, update_kwargs, opts):
    runs = check_count(runs, "runs", minimum=1)
    seed = check_count(seed, "seed", minimum=0)
    if not callable(scenario):
        raise ValueError(f"scenario: expected a callable scenario(rng) -> (truth, measurements), got {type(scenario).__name__}")
    for name, mk in filters.items():
        if not callable(mk):
            raise ValueError(f"make_filter: expected a callable returning a fresh filter for {name!r}, "
                             f"got {type(mk).__name__}")
    jobs = check_count(jobs, "jobs", minimum=1)
    if client is not None and jobs != 1:
        raise ValueError("jobs: pass either jobs (local processes) or client (a Dask cluster), not both")
    if not isinstance(stream, bool):
        raise ValueError(f"stream: expected True or False, got {stream!r}")
    confidence, rmse_axes, progress = opts.confidence, opts.rmse_axes, opts.progress
    chunk_size = opts.chunk_size
    if chunk_size is None:
        chunk_size = max(1, min(256, math.ceil(runs / 64)))      # a function of runs only: same sums everywhere
    chunks = [(a, min(runs, a + chunk_size)) for a in range(0, runs, chunk_size)]
    local = (filters, scenario, update_kwargs)
    payload = local if (jobs == 1 and client is None) else _dumps(local)
    # one run in this process first: a broken filter or scenario fails fast, with its own error
    probe = _chunk(local, seed, 0, 1, False, confidence)
    n = next(iter(probe.values()))["truth"].shape[-1]
    if rmse_axes is not None and any(a >= n for a in rmse_axes):
        raise ValueError(f"rmse_axes: expected indices in [0, {n}), got {rmse_axes}")
    config = {"runs": runs, "seed": seed, "chunk_size": chunk_size, "harness": True}
    if stream:
        acc = {name: None for name in filters}

        def fold(result):                                       # in chunk order: deterministic sums
            for name in filters:
                acc[name] = add_sums(acc[name], result[name])

        _execute(payload, seed, chunks, stream, confidence, jobs, client, progress, fold)
        return {name: streamed_result(acc[name], runs, n, confidence, rmse_axes, config) for name in filters}
    results = []
    _execute(payload, seed, chunks, stream, confidence, jobs, client, progress, results.append)
    return {name: _concat(results, name, config) for name in filters}


def run_filter_campaign(make_filter, scenario, runs, seed, *, jobs=1, client=None, stream=False, options=None):
    """Monte Carlo campaign of any filter over ``runs`` seeded draws of ``scenario``.

    Parameters
    ----------
    make_filter : callable
        ``make_filter()`` returns a fresh filter whose ``x`` and ``P`` are its prior for the first step:
        a filterpy ``KalmanFilter``, ``ExtendedKalmanFilter`` (give ``options.update_kwargs``) or
        ``UnscentedKalmanFilter``, or any object with ``predict()``, ``update(z)``, ``x`` (n,) or
        (n, 1) and ``P`` (n, n). Innovations ``y`` and their covariance ``S`` are read after each update
        where the filter exposes them (filterpy does), which gives NIS.
    scenario : callable
        ``scenario(rng)`` returns ``(truth, measurements)`` of shapes (T, n) and (T, m) for one run,
        drawing all its randomness from the ``numpy.random.Generator`` it is given (NaN rows in
        ``measurements`` are missing). :func:`lessonkit.sim.cv_scenario` and
        :func:`lessonkit.sim.range_bearing_scenario` are ready-made.
    runs : int >= 1
        Number of runs M.
    seed : int >= 0
        Campaign seed; run r uses child r of ``numpy.random.SeedSequence(seed)``.
    jobs : int >= 1
        Local worker processes (1: run in this process). Filters and scenarios are shipped with
        cloudpickle when it is installed (``pip install 'lessonkit[cluster]'``), else with the standard
        pickle, which ships only module-level functions and classes.
    client : distributed.Client or str, optional
        A Dask client, or a scheduler address such as ``"tcp://scheduler:8786"``: the chunks run on
        the cluster (a chunk lost with its worker is recomputed by Dask; needs ``lessonkit[cluster]``).
    stream : bool
        False: a :class:`~lessonkit.campaign_stats.CampaignResult` with every per-run array. True: a
        :class:`StreamedCampaign` of per-time-step sums combined across chunks, in memory that does
        not grow with ``runs``.
    options : HarnessOptions, optional
        ``update_kwargs`` (an EKF's hooks), ``chunk_size``, ``progress``, ``confidence``, ``rmse_axes``.

    Returns
    -------
    CampaignResult or StreamedCampaign
        ``config`` records runs, seed and chunk size. Two filters on identical draws:
        :func:`paired_filter_campaigns`.

    Raises
    ------
    ValueError
        When a filter's ``x``, ``P`` or innovation turns non-finite, or its ``P`` (or ``S``) stops being
        symmetric positive definite: the message names the run and the step (0-based). A campaign
        stops there rather than averaging NaN NEES values into a verdict.

    Examples
    --------
    >>> from lessonkit import sim
    >>> scen = sim.cv_scenario(steps=30, dt=1.0, q=0.1, r=1.0)
    >>> res = run_filter_campaign(scen.make_kalman_filter, scen, runs=100, seed=1)
    >>> res.nees.shape, res.verdict("nees"), res.verdict("nis")
    ((100, 30), 'consistent', 'consistent')
    """
    opts = _options(options)
    out = _campaign({"a": make_filter}, scenario, runs, seed, jobs, client, stream, {"a": opts.update_kwargs}, opts)
    return out["a"]


def paired_filter_campaigns(filters, scenario, runs, seed, *, jobs=1, client=None, stream=False, options=None):
    """Several filters on the same draws (common random numbers): ``{name: result}``.

    Parameters
    ----------
    filters : mapping
        ``name -> make_filter`` (see :func:`run_filter_campaign`).
    scenario : callable
        ``scenario(rng) -> (truth, measurements)``, drawn once per run and given to every filter.
    runs, seed, jobs, client, stream : as for :func:`run_filter_campaign`.
    options : HarnessOptions, optional
        As for :func:`run_filter_campaign`, with ``update_kwargs`` a mapping ``name -> update_kwargs``
        for the filters that need them (an EKF).

    Returns
    -------
    dict
        ``name -> CampaignResult`` (or ``StreamedCampaign``), sharing identical truth and measurements.

    Examples
    --------
    >>> from lessonkit import sim
    >>> scen = sim.cv_scenario(steps=30, dt=1.0, q=0.1, r=1.0)
    >>> out = paired_filter_campaigns({"honest": scen.make_kalman_filter,
    ...                                "trusting": lambda: scen.make_kalman_filter(r=0.1)}, scen, 100, seed=3)
    >>> [out[k].verdict("nees") for k in ("honest", "trusting")]
    ['consistent', 'overconfident']
    """
    if not hasattr(filters, "items") or not filters:
        raise ValueError("filters: expected a non-empty mapping of name -> make_filter")
    opts = _options(options)
    kw = opts.update_kwargs or {}
    if not hasattr(kw, "items"):
        raise ValueError("update_kwargs: for paired_filter_campaigns, expected a mapping name -> update_kwargs")
    unknown = set(kw) - set(filters)
    if unknown:
        raise ValueError(f"update_kwargs: names {sorted(unknown)} are not among the filters {sorted(filters)}")
    return _campaign(dict(filters), scenario, runs, seed, jobs, client, stream, dict(kw), opts)
