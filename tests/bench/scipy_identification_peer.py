#!/usr/bin/python3
"""Peer for the identification benchmark: scipy.optimize.least_squares on the same problem and data.

The problem is bench_identification's "mechanics, 10 s" fit: the base EMA model's shaft dynamics
(screw lead, torque constant, inertia, efficiency, viscous friction), one-step-ahead prediction
error from each measured state (RK4, mid-step inputs by cubic interpolation), the same noise
weights (robust second differences; the start model's current-noise term), the same start point
and bounds. Run (Debian 12: python3-scipy under /usr/bin/python3):

    build/tests/bench/bench_identification DIR --skip-60s
    /usr/bin/python3 tests/bench/scipy_identification_peer.py DIR/identification_peer.csv
"""
import sys
import time

import numpy as np
from scipy.optimize import least_squares

P_EPS = 1.0  # kPowerFlowSmoothing [W]
REPEATS = 5


def noise_sigma(y):
    d = np.abs(y[2:] - 2.0 * y[1:-1] + y[:-2])
    k = d.size // 2
    return max(1.4826 * np.partition(d, k)[k] / np.sqrt(6.0), 1e-12)


def rates(p, omega, current, force):
    lead, kt, inertia, eta, b = p
    tau_s = lead / (2.0 * np.pi) * force
    w_star = (1.0 - eta) / (1.0 / eta - eta)
    c = (1.0 - w_star) / w_star
    s = tau_s * omega / P_EPS
    e = np.exp(-np.abs(s))
    w = np.where(s >= 0.0, 1.0 / (1.0 + c * e), e / (e + c))
    tau_screw = tau_s * (w / eta + (1.0 - w) * eta)
    return omega, (kt * current - tau_screw - b * omega) / inertia


def main(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    t, x, w, i, f = data["time_s"], data["position_m"], data["velocity_rad_s"], data["current_A"], data["load_N"]
    h = t[1] - t[0]
    start = np.array([0.00508, 0.6, 2.4e-4, 0.85, 1.2e-3])  # bench_identification's perturbed start
    lower = np.array([0.001, 0.02, 1e-6, 0.2, 0.0])
    upper = np.array([0.025, 10.0, 1e-1, 0.99, 1.0])
    sw, si, sx = noise_sigma(w), noise_sigma(i), noise_sigma(x)
    sigma_w = np.sqrt(2.0 * sw * sw + (h * start[1] * si / start[2]) ** 2)
    sigma_x = np.sqrt(2.0) * sx
    k = np.arange(0, len(t) - 1, 2)  # one-step segments tile the record, as in emadiag
    km, kp = np.maximum(k - 1, 0), np.minimum(k + 2, len(t) - 1)
    i0, i1, f0, f1 = i[k], i[k + 1], f[k], f[k + 1]
    im = (-i[km] + 9.0 * i0 + 9.0 * i1 - i[kp]) / 16.0
    fm = (-f[km] + 9.0 * f0 + 9.0 * f1 - f[kp]) / 16.0

    def residuals(p):
        rpr = p[0] / (2.0 * np.pi)
        th, om = x[k] / rpr, w[k]
        a1, b1 = rates(p, om, i0, f0)
        a2, b2 = rates(p, om + 0.5 * h * b1, im, fm)
        a3, b3 = rates(p, om + 0.5 * h * b2, im, fm)
        a4, b4 = rates(p, om + h * b3, i1, f1)
        th1 = th + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        om1 = om + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
        return np.concatenate([(om1 - w[k + 1]) / sigma_w, (rpr * th1 - x[k + 1]) / sigma_x])

    wall = float("inf")
    for _ in range(REPEATS):  # the best of REPEATS runs, as bench_identification reports
        t0 = time.perf_counter()
        fit = least_squares(residuals, start, bounds=(lower, upper), x_scale=np.abs(start),
                            method="trf", xtol=1e-12, ftol=1e-12, gtol=1e-10)
        wall = min(wall, time.perf_counter() - t0)
    print(f"scipy least_squares (trf, 2-point Jacobian): {fit.message}")
    print(f"  {fit.nfev} residual evaluations, {fit.njev} Jacobians ({len(start)} more each), final cost {fit.cost:.6g}, {wall:.3f} s (best of {REPEATS})")
    for name, v in zip(["screw_lead_m", "torque_constant_Nm_A", "inertia_kg_m2", "efficiency",
                        "viscous_friction_Nm_s_rad"], fit.x):
        print(f"  {name:28s} {v:.7g}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "identification_peer.csv")
