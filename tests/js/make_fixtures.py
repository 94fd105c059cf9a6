"""Write tests/js/fixtures.json: reference values the Node tests compare the widgets' JS numerics with.

Every number is computed here by a well-kept Python library (scipy, statsmodels, filterpy, numpy) or by
lessonkit, never typed in. Run ``python tests/js/make_fixtures.py`` after changing it; a pytest test
(tests/widgets/test_fixtures.py) regenerates the values and fails if the committed JSON is stale.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter
from scipy import stats
from statsmodels.stats.proportion import proportion_confint

from lessonkit import palette

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "fixtures.json"

CHI2_P = [1e-4, 0.001, 0.01, 0.025, 0.05, 0.1, 0.5, 0.9, 0.95, 0.975, 0.99, 0.999, 0.9999]
CHI2_K = [1, 2, 3, 4, 5, 10, 40, 50, 100, 400, 800, 1600]


def _cv_filter(dt, q, r, x0, P0):
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], float)
    # filterpy orders a 1-D block as [pos, vel]; block_size=2 interleaves, so build per axis and place.
    q1 = Q_continuous_white_noise(dim=2, dt=dt, spectral_density=q)
    Q = np.zeros((4, 4))
    for axis in (0, 1):
        idx = [axis, axis + 2]
        Q[np.ix_(idx, idx)] = q1
    kf.Q = Q
    kf.H = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float)
    kf.R = np.eye(2) * r
    kf.x = np.array(x0, float).reshape(4, 1)
    kf.P = np.array(P0, float)
    return kf


def kalman_fixture():
    """One predict + update step and a 30-step run of filterpy's KalmanFilter on a CV model."""
    rng = np.random.default_rng(20260513)
    dt, q, r = 0.5, 0.3, 0.8
    x0 = [1.0, -2.0, 0.5, 0.25]
    A = rng.normal(size=(4, 4))
    P0 = A @ A.T + 0.5 * np.eye(4)
    kf = _cv_filter(dt, q, r, x0, P0)
    z = [1.7, -1.6]
    kf.predict()
    pred = {"x": kf.x.ravel().tolist(), "P": kf.P.tolist()}
    kf.update(np.array(z))
    step = {
        "dt": dt, "q": q, "r": r, "x0": x0, "P0": P0.tolist(), "z": z,
        "F": kf.F.tolist(), "Q": kf.Q.tolist(), "H": kf.H.tolist(), "R": kf.R.tolist(),
        "predicted": pred,
        "updated": {"x": kf.x.ravel().tolist(), "P": kf.P.tolist(), "y": kf.y.ravel().tolist(),
                    "S": kf.S.tolist(), "nis": float(kf.mahalanobis) ** 2},
    }
    # a short run: measurements of a moving point; NIS per step from filterpy
    kf = _cv_filter(1.0, 0.05, 1.0, [0, 0, 1, 0.5], np.eye(4))
    zs = (np.arange(1, 31)[:, None] * np.array([1.0, 0.5]) + rng.normal(size=(30, 2))).tolist()
    nis, xs = [], []
    for zk in zs:
        kf.predict()
        kf.update(np.array(zk))
        nis.append(float(kf.mahalanobis) ** 2)
        xs.append(kf.x.ravel().tolist())
    run = {"dt": 1.0, "q": 0.05, "r": 1.0, "x0": [0, 0, 1, 0.5], "P0": np.eye(4).tolist(), "z": zs,
           "nis": nis, "x": xs}
    return step, run


def umeyama_svd(src, dst, with_scale):
    """Umeyama (1991) with numpy's SVD: dst ~ s R src + t."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    cov = b.T @ a / len(src)
    U, D, Vt = np.linalg.svd(cov)
    S = np.eye(2)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0:
        S[1, 1] = -1
    R = U @ S @ Vt
    s = float(np.trace(np.diag(D) @ S) / (a**2).sum(1).mean()) if with_scale else 1.0
    t = mu_d - s * R @ mu_s
    return R, t, s


def umeyama_fixture():
    rng = np.random.default_rng(7)
    cases = []
    for with_scale, theta, scale in [(False, 0.7, 1.0), (True, -2.3, 1.8), (True, 3.0, 0.4)]:
        src = rng.normal(size=(25, 2)) * [3.0, 1.0]
        R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        dst = scale * src @ R.T + [2.0, -1.0] + rng.normal(scale=0.05, size=src.shape)
        Rh, th, sh = umeyama_svd(src, dst, with_scale)
        cases.append({"with_scale": with_scale, "src": src.tolist(), "dst": dst.tolist(),
                      "R": Rh.tolist(), "t": th.tolist(), "s": sh})
    return cases


def build():
    chi2 = [{"p": p, "k": k, "x": float(stats.chi2.ppf(p, k))} for k in CHI2_K for p in CHI2_P]
    chi2_cdf = [{"x": x, "k": k, "cdf": float(stats.chi2.cdf(x, k))}
                for k in (1, 2, 4, 100) for x in (0.01, 0.5, 2.0, 7.38, 30.0, 120.0)]
    norm = [{"p": p, "z": float(stats.norm.ppf(p))} for p in (1e-6, 0.001, 0.025, 0.3, 0.5, 0.9, 0.975, 0.999999)]
    bands = [{"k": k, "N": N, "band": [float(v) for v in stats.chi2.ppf([0.025, 0.975], k * N) / N]}
             for k, N in [(1, 1), (1, 50), (2, 1), (2, 50), (4, 400), (2, 400), (4, 20), (2, 20)]]
    wilson = []
    for k, n in [(0, 20), (17, 20), (20, 20), (150, 200), (3, 7), (1, 1000)]:
        lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
        wilson.append({"k": k, "n": n, "interval": [float(lo), float(hi)]})
    rng = np.random.default_rng(3)
    sample = rng.gamma(2.0, size=37).tolist()
    pct = [{"q": q, "value": float(np.percentile(sample, q))} for q in (0, 5, 25, 50, 75, 95, 100)]
    step, run = kalman_fixture()
    return {
        "palette": dict(palette.PALETTE),
        "chi2_ppf": chi2, "chi2_cdf": chi2_cdf, "norm_ppf": norm, "chi2_band": bands,
        "wilson": wilson, "percentile": {"sample": sample, "cases": pct},
        "kalman_step": step, "kalman_run": run, "umeyama": umeyama_fixture(),
    }


def main():
    FIXTURE.write_text(json.dumps(build(), indent=1) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
