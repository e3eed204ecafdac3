"""The stderr multiplier k of every verdict (experiments/README.md, "The stderr multiplier k").

Kept apart from the check kinds so that every module scoring a value (checks, profile checks,
experiments' checks.py) uses one rule without importing the others.
"""
from __future__ import annotations

from scipy import stats

K_RULE = ("k = z for an exact stderr, else the Student-t quantile at the two-sided probability of "
          "+-z sigma with the stderr's dof (Welch-Satterthwaite when combined)")


def combined_dof(*errors: tuple[float, float | None]) -> float | None:
    """Welch-Satterthwaite dof (sum s_i^2)^2 / sum(s_i^4 / dof_i) of the variance sum s_i^2 of
    (stderr, dof) pairs; dof None means exact (infinite dof). None when every part is exact (or
    the sum is 0): the combined stderr is then exact too. Experiment checks that combine stderrs
    themselves (a fit, an extrapolation) use it to carry one (stderr, dof) pair into k_factor."""
    var = sum(s * s for s, _ in errors)
    denom = sum(s ** 4 / d for s, d in errors if d is not None and d > 0)
    if var <= 0 or denom <= 0:
        return None
    return var * var / denom


def k_factor(z: float, *errors: tuple[float, float | None]) -> float:
    """Multiplier of the (combined) stderr for a verdict at the confidence of +-z sigma.

    `errors` are (stderr, dof) pairs; dof None means exact (infinite dof). The combined variance
    sum s_i^2 has the Welch-Satterthwaite dof of `combined_dof`."""
    nu = combined_dof(*errors)
    if nu is None:
        return z
    return float(stats.t.ppf(stats.norm.cdf(z), nu))
