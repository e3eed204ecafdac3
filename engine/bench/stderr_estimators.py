"""Standard-error estimators for the mean of a correlated series, for offline calibration.

Each function takes a 1-D array and returns (se, dof): the standard error of the mean and the
effective number of degrees of freedom of se^2 (the verdict should use a Student-t quantile with
that many dof). They mirror, or are candidates for, engine/src/stats/block_average.cpp; the
calibration (engine/bench/stderr_calibration.py) judges them on AR(1) series and on a seed
ensemble of real runs. Formulas:
  * Flyvbjerg-Petersen blocking: H. Flyvbjerg and H. G. Petersen, J. Chem. Phys. 91, 461 (1989).
  * Automated blocking: M. Jonsson, Phys. Rev. E 98, 043304 (2018): the first level k whose
    statistic M_k = sum_{j >= k} n_j (gamma_j / s_j^2)^2 (gamma_j the lag-1 autocovariance and
    s_j^2 the variance of level-j blocks) is below the 0.99 quantile of chi^2 with (levels - k) dof.
  * Gamma method: A. D. Sokal's automatic window (smallest W >= c tau_int(W)) and U. Wolff's
    bias correction of the mean-subtraction, C_F -> C_F (1 + (2W+1)/N) (Comput. Phys. Commun.
    156, 143 (2004), eq. 49); Madras-Sokal variance of tau, var(tau)/tau^2 = 2 (2W+1)/N, gives
    dof = N / (2W+1).
  * engine_rule: the rule of block_average.cpp (header comment there), exactly, for offline
    re-evaluation; stderr_calibration.py analyse checks it against the engine's summary JSON.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def levels(x: np.ndarray) -> list[np.ndarray]:
    """Level 0 is x, level l+1 averages neighbouring pairs of level l (a trailing odd one dropped)."""
    out = [np.asarray(x, dtype=float)]
    while out[-1].size >= 4:
        y = out[-1]
        h = y.size // 2
        out.append(0.5 * (y[0:2 * h:2] + y[1:2 * h:2]))
    return out


def naive_se(b: np.ndarray) -> float:
    return float(np.sqrt(np.var(b, ddof=1) / b.size))


def fp_plateau(x, min_blocks=16, window=2):
    """The rule of block_average.cpp before this calibration (first level agreeing with the next
    `window` eligible ones within their own uncertainty; else the largest SE)."""
    lv = [b for b in levels(x) if b.size >= 2]
    se = [naive_se(b) for b in lv]
    dse = [s / math.sqrt(2 * (b.size - 1)) for s, b in zip(se, lv)]
    elig = [l for l, b in enumerate(lv) if b.size >= min_blocks]
    for j in range(len(elig) - 1):
        ok = all(abs(se[elig[k]] - se[elig[j]]) <= dse[elig[k]]
                 for k in range(j + 1, min(len(elig), j + window + 1)))
        if ok:
            return se[elig[j]], lv[elig[j]].size - 1
    if not elig:
        return se[0], lv[0].size - 1
    l = max(elig, key=lambda i: se[i])
    return se[l], lv[l].size - 1


def jonsson(x, min_blocks=2):
    lv = [b for b in levels(x) if b.size >= 2]
    terms, s2s = [], []
    for b in lv:
        d = b - b.mean()
        s2 = float(np.mean(d * d))
        g = float(np.mean(d[:-1] * d[1:])) if b.size > 1 else 0.0
        s2s.append(s2)
        terms.append(b.size * (g / s2) ** 2 if s2 > 0 else 0.0)
    m = np.cumsum(terms[::-1])[::-1]
    nl = len(lv)
    for k in range(nl):
        if lv[k].size < min_blocks:
            break
        if m[k] < stats.chi2.ppf(0.99, nl - k):
            return math.sqrt(s2s[k] / lv[k].size), lv[k].size - 1
    k = max(i for i in range(nl) if lv[i].size >= min_blocks) if lv[0].size >= min_blocks else 0
    return math.sqrt(s2s[k] / lv[k].size), lv[k].size - 1


def autocov(x: np.ndarray) -> np.ndarray:
    """Gamma(t) = 1/(N - t) sum_i d_i d_{i+t}, d = x - mean, by FFT."""
    n = x.size
    d = x - x.mean()
    f = np.fft.rfft(d, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    return acf / (n - np.arange(n))


def gamma_method(x, c=5.0, bias_correct=True):
    x = np.asarray(x, dtype=float)
    n = x.size
    g = autocov(x)
    if g[0] <= 0:
        return 0.0, n - 1
    cf = g[0]
    w_max = n // 2
    w = 0
    for w in range(1, w_max + 1):
        cf += 2.0 * g[w]
        if w >= c * max(cf / (2.0 * g[0]), 0.5):
            break
    if bias_correct:
        cf *= 1.0 + (2 * w + 1) / n
    cf = max(cf, g[0] / n)  # a negative sum is noise; floor at one sample's worth
    return math.sqrt(cf / n), max(n / (2 * w + 1), 1.0)


def tau_int(x, c=5.0):
    """Integrated autocorrelation time in samples, Var(mean) = 2 tau_int var(x) / N."""
    x = np.asarray(x, dtype=float)
    se, _ = gamma_method(x, c)
    return se * se * x.size / (2.0 * np.var(x))


def fixed_blocks(x, n_target=8):
    """Batch means at the first level with fewer than 2 n_target blocks (n_target..2 n_target-1)."""
    for b in levels(x):
        if b.size < 2 * n_target:
            return naive_se(b), b.size - 1
    b = levels(x)[-1]
    return naive_se(b), b.size - 1


def extrapolated(x, min_blocks=4, fit_levels=3):
    """A straight line of SE_l^2 against 1/B_l through the last `fit_levels` levels with
    >= min_blocks blocks, with equal relative weights (n_l - 1) / (2 mean(SE^2)^2): the model
    E[SE_l^2] = SE^2 (1 - tau/B_l - tau/N) (block_average.hpp) has intercept a = SE^2 (1 - tau/N)
    and slope -SE^2 tau. Floored at the SE^2 of the first fitted level; dof that of the last.
    (Unscaled by n_l B_l / N; the 2-level engine rule below is its fit_levels = 2 case with it.)"""
    x = np.asarray(x, float)
    n = x.size
    lv = [b for b in levels(x) if b.size >= min_blocks][-fit_levels:]
    se2 = np.array([naive_se(b) ** 2 for b in lv])
    nb = np.array([b.size for b in lv], float)
    if len(lv) < 2 or se2.max() <= 0:
        return math.sqrt(se2[-1]), nb[-1] - 1
    inv_b = nb / n
    w = (nb - 1) / (2 * np.mean(se2) ** 2)
    A = np.vstack([np.ones_like(inv_b), inv_b]).T
    a, slope = np.linalg.solve(A.T @ (A * w[:, None]), A.T @ (w * se2))
    se_inf2 = se2[0]
    if a > 0:
        tau = max(-slope / a, 0.0)
        se_inf2 = max(se2[0], a / max(1.0 - tau / n, 0.5))
    return math.sqrt(se_inf2), nb[-1] - 1


def engine_rule(x, min_blocks=4):
    """Mirror of block_average.cpp after this calibration (2-level extrapolation in 1/B, B = 2^l):
    returns (se, dof); tau and plateau as in the C++ are in engine_rule_full."""
    r = engine_rule_full(x, min_blocks)
    return r["se"], r["dof"]


def engine_rule_full(x, min_blocks=4):
    x = np.asarray(x, float)
    lv = [b for b in levels(x) if b.size >= 2]
    last = 0
    while last + 1 < len(lv) and lv[last + 1].size >= min_blocks:
        last += 1
    if last == 0 or lv[last].size < min_blocks:
        return {"se": naive_se(lv[0]), "dof": lv[0].size - 1, "tau": 0.0, "plateau": False,
                "block_size": 1, "n_blocks": lv[0].size}
    # Level l uses only n_l 2^l of the N samples (trailing ones dropped): its SE^2 estimates the
    # variance of a mean over n_l 2^l samples, so it is scaled by n_l 2^l / N.
    s_long = naive_se(lv[last]) ** 2 * lv[last].size * 2 ** last / x.size
    s_short = naive_se(lv[last - 1]) ** 2 * lv[last - 1].size * 2 ** (last - 1) / x.size
    b_long = float(2 ** last)
    a = 2 * s_long - s_short
    se2, tau = s_short, 0.0
    if a > 0:
        tau = max(0.0, b_long * (s_long - s_short) / a)
        se2 = max(s_short, a / max(1 - tau / x.size, 0.5))
    return {"se": math.sqrt(se2), "dof": lv[last].size - 1, "tau": tau,
            "plateau": se2 <= 2 * s_short, "block_size": 2 ** last, "n_blocks": lv[last].size}
