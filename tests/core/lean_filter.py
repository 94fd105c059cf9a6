"""A filter and a scenario written with numpy only, at module level so the standard pickle can ship them
(used by test_harness's numpy-and-scipy-only install test)."""
import numpy as np

DT, Q, R = 1.0, 0.1, 1.0
F = np.array([[1.0, DT], [0.0, 1.0]])
Qm = Q * np.array([[DT**3 / 3, DT**2 / 2], [DT**2 / 2, DT]])
H = np.array([[1.0, 0.0]])


class LeanFilter:
    """A 1-D constant-velocity Kalman filter with x, P, y, S, predict() and update(z)."""

    def __init__(self):
        self.x = np.zeros(2)
        self.P = np.diag([4.0, 1.0])

    def predict(self):
        self.x = F @ self.x
        self.P = F @ self.P @ F.T + Qm

    def update(self, z):
        self.y = z - H @ self.x
        self.S = H @ self.P @ H.T + R
        K = np.linalg.solve(self.S, H @ self.P).T
        self.x = self.x + K @ self.y
        IKH = np.eye(2) - K @ H
        self.P = IKH @ self.P @ IKH.T + R * K @ K.T


def lean_scenario(rng, steps=20):
    x = rng.multivariate_normal(np.zeros(2), np.diag([4.0, 1.0]))
    truth, z = np.empty((steps, 2)), np.empty((steps, 1))
    L = np.linalg.cholesky(Qm)
    for k in range(steps):
        truth[k] = x
        z[k] = H @ x + np.sqrt(R) * rng.standard_normal(1)
        x = F @ x + L @ rng.standard_normal(2)
    return truth, z
