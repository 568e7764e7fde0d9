#!/usr/bin/env python3
"""The papers' window statistics (classifier/paper_features.h) in numpy, as a user would write
them: per-hop sums by reshaping each channel into (hops, samples per hop), windows as two
adjacent hops. bench_features writes the channels as float64 files into DIR and its own
statistics as DIR/emadiag_windows.csv; this prints the peer's best of 20 runs and the largest
relative difference between the two (numpy's pairwise sums round differently).
    python3 numpy_features_peer.py DIR
"""
import sys
import time

import numpy as np

HOP_S, SEGMENT_S, SPRING_CORRELATION = 0.5, 0.002, 0.9


def hop_sums(y, rate):
    n = int(round(HOP_S * rate))
    hops = y[: len(y) // n * n].reshape(-1, n)
    t = np.arange(n) / rate
    return hops, t, n


def mean_and_slope(y, rate):
    hops, t, n = hop_sums(y, rate)
    sy, sty = hops.sum(axis=1), hops @ t
    st, stt = t.sum(), (t * t).sum()
    # two hops: the second's times start one hop later
    W_sy = sy[:-1] + sy[1:]
    W_sty = sty[:-1] + sty[1:] + HOP_S * sy[1:]
    N = 2 * n
    W_st = 2 * st + HOP_S * n
    W_stt = 2 * stt + 2 * HOP_S * st + HOP_S * HOP_S * n
    sxx = W_stt - W_st * W_st / N
    return W_sy / N, (W_sty - W_st * W_sy / N) / sxx


def sd(y, rate):
    hops, _, n = hop_sums(y, rate)
    sy, syy = hops.sum(axis=1), np.einsum("ij,ij->i", hops, hops)
    W_sy, W_syy, N = sy[:-1] + sy[1:], syy[:-1] + syy[1:], 2 * n
    return np.sqrt(np.maximum(0.0, (W_syy - W_sy * W_sy / N) / (N - 1)))


def lpi_and_fi(x, f, rate):
    hops, _, n = hop_sums(x, rate)
    m = int(round(SEGMENT_S * rate))
    seg = hops.reshape(hops.shape[0], -1, m)
    j = np.arange(m) - 0.5 * (m - 1)
    s = (seg @ j) / (m * (m * m - 1) / 12.0) * rate  # sub-segment slopes
    a_abs, a_sq = np.abs(s).sum(axis=1), (s * s).sum(axis=1)
    k = s.shape[1]
    W_abs, W_sq, K = a_abs[:-1] + a_abs[1:], a_sq[:-1] + a_sq[1:], 2 * k
    lpi = np.maximum(0.0, W_sq / K - (W_abs / K) ** 2)
    a = np.abs(f[: hops.size]).reshape(-1, n)
    b = np.abs(hops)
    # per hop: the peak |F| and |x| there, and the sums of the correlation; windows: two hops
    at = a.argmax(axis=1)
    rows = np.arange(a.shape[0])
    peak, d_at = a[rows, at], b[rows, at]
    sa, sb = a.sum(axis=1), b.sum(axis=1)
    saa, sbb, sab = (np.einsum("ij,ij->i", u, v) for u, v in ((a, a), (b, b), (a, b)))
    later = peak[1:] > peak[:-1]  # the first of equal peaks, as a running maximum keeps it
    f_pk = np.where(later, peak[1:], peak[:-1])
    d_pk = np.where(later, d_at[1:], d_at[:-1])
    N = 2 * n
    Sa, Sb, Saa, Sbb, Sab = (v[:-1] + v[1:] for v in (sa, sb, saa, sbb, sab))
    va, vb = Saa - Sa * Sa / N, Sbb - Sb * Sb / N
    corr = np.where((va > 0) & (vb > 0), (Sab - Sa * Sb / N) / np.sqrt(np.abs(va * vb)), 0.0)
    spring = (corr > SPRING_CORRELATION) & (d_pk > 0)
    fi = np.where(spring, f_pk / np.where(d_pk > 0, d_pk, 1) * (Sb / N), np.maximum(0.0, f_pk))
    return lpi, fi


def windows(ch, rates):
    nut_m, nut_s = mean_and_slope(ch["temp_nut"], rates["temp_nut"])
    mot_m, mot_s = mean_and_slope(ch["temp_motor"], rates["temp_motor"])
    sds = [sd(ch[c], rates[c]) for c in ("accel_x", "accel_y", "accel_z")]
    lpi, fi = lpi_and_fi(ch["position"], ch["load"], rates["position"])
    return np.column_stack([nut_m, mot_m, nut_s, mot_s, *sds, lpi, fi])


def main(d):
    rates = {}
    for line in open(f"{d}/rates.txt"):
        name, rate = line.split()
        rates[name] = float(rate)
    ch = {c: np.fromfile(f"{d}/{c}.f64") for c in rates}
    best = np.inf
    for _ in range(20):
        t0 = time.perf_counter()
        w = windows(ch, rates)
        best = min(best, time.perf_counter() - t0)
    ours = np.loadtxt(f"{d}/emadiag_windows.csv", delimiter=",")
    n = min(len(w), len(ours))
    scale = np.maximum(np.abs(ours[:n]).max(axis=0), 1e-300)
    worst = (np.abs(w[:n] - ours[:n]) / scale).max()
    print(f"numpy {np.__version__} per-hop sums, {len(w)} windows: best of 20 {1e3 * best:.2f} ms; "
          f"largest difference from emadiag's statistics {worst:.1e} of each column's scale "
          f"({n} windows compared)")
    return 0 if worst < 1e-8 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
