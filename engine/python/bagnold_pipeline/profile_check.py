"""The `profile` check kind: a measured depth profile against a reference curve (experiments/README.md).

One row per point. The difference d_i = measured - reference (divided by |reference| if
`relative`) is taken at the comparison coordinates y_i (the reference's own, the measured bins,
or a stated list, within `range`), and reduced by a norm:

    L1  = sum w_i |d_i|        L2 = sqrt(sum w_i d_i^2)        max = max |d_i|

with trapezoid weights w_i over the y_i normalised to sum to 1, so L1 and L2 are averages over the
range in the quantity's units (or as fractions, when relative) and do not grow with the number of
coordinates. The check passes when norm <= tolerance + k * stderr.

The stderr propagates the per-bin stderrs to first order, bins independent: sqrt(sum (g_i s_i)^2)
with g_i = dN/dd_i (L1: w_i; L2: w_i d_i / N; max: 1 at the largest |d_i|) and s_i^2 the squared
measured stderr (linearly interpolated between bins: exact for fully correlated neighbours, an
upper bound otherwise) plus the reference's. Its dof is the Welch-Satterthwaite dof of those terms
(each bin's measured dof; a reference stderr counts as exact). Coarse-grained bins closer than the
kernel width are correlated, which this underestimates: the row's note says so when the
comparison coordinates are spaced more finely than the profile's kernel_width.
"""
from __future__ import annotations

import math

import numpy as np

from .records import MissingOutput
from .refcurves import CurveError, ReferenceCurve, load
from .stats import K_RULE, combined_dof


def trapezoid_weights(y: np.ndarray) -> np.ndarray:
    """Weights of the trapezoid rule on y, normalised to sum 1 (1 for a single coordinate)."""
    if len(y) == 1:
        return np.ones(1)
    w = np.zeros(len(y))
    dy = np.diff(y)
    w[:-1] += dy / 2
    w[1:] += dy / 2
    return w / w.sum()


def norm_and_gradient(d: np.ndarray, w: np.ndarray, norm: str) -> tuple[float, np.ndarray]:
    """The norm of d and its gradient dN/dd_i (the sensitivities the stderr propagates through).
    At N = 0 the L2 gradient is undefined; sqrt(w_i) is used, so the stderr is the weighted rms
    of the per-bin stderrs, the scale of the noise floor the norm can reach."""
    a = np.abs(d)
    if norm == "L1":
        return float(np.sum(w * a)), w.copy()
    if norm == "L2":
        n = float(math.sqrt(np.sum(w * d * d)))
        return n, (w * a / n if n > 0 else np.sqrt(w))
    g = np.zeros(len(d))
    g[int(np.argmax(a))] = 1.0
    return float(a.max()), g


def _interp_dof(coords: np.ndarray, x: np.ndarray, dof: np.ndarray | None) -> list[float | None]:
    """The smaller dof of the two bins around each coordinate (None: exact)."""
    if dof is None:
        return [None] * len(coords)
    j = np.clip(np.searchsorted(x, coords), 1, len(x) - 1)
    return [float(min(dof[i - 1], dof[i])) if min(dof[i - 1], dof[i]) > 0 else None for i in j]


def comparison_coords(c: dict, prof, curve: ReferenceCurve) -> np.ndarray:
    at = c.get("at", "measured" if curve.x is None else "reference")
    coords = {"reference": curve.x, "measured": prof.x}.get(at) if isinstance(at, str) else np.asarray(at, float)
    lo, hi = c.get("range", [-math.inf, math.inf])
    return np.sort(coords[(coords >= lo) & (coords <= hi)])


_NORM_TEXT = {
    "L1": ("sum w_i |d_i|", "w_i"),
    "L2": ("sqrt(sum w_i d_i^2)", "w_i |d_i| / N"),
    "max": ("max |d_i|", "1 at the largest |d_i|, else 0"),
}


def rule_text(c: dict, tol: float, z: float) -> str:
    lo, hi = c.get("range", ["-inf", "inf"])
    at = c.get("at", "the reference's coordinates (the measured bins for a formula)")
    norm, grad = _NORM_TEXT[c["norm"]]
    d = "(measured - reference)/|reference|" if c.get("relative") else "measured - reference"
    return (f"N = {c['norm']} = {norm}, d_i = {d} at {at} within [{lo}, {hi}], w_i trapezoid weights "
            f"summing to 1; passes when N <= {tol:g} + k*stderr; stderr = sqrt(sum (g_i s_i)^2), "
            f"g_i = {grad}, s_i the per-bin measured stderr (interpolated linearly) and the "
            f"reference's in quadrature, bins independent (first order); z = {z:g}; {K_RULE}")


def profile(cx, recs) -> list[dict]:
    c = cx.c
    rule = rule_text(c, cx.tol, cx.z)
    try:
        curve = load(c["reference_curve"], cx.exp)
    except CurveError as exc:
        return [cx.failed("", f"reference curve: {exc}")]
    rows = []
    for r in recs:
        if not r.ok:
            rows.append(cx.failed(r.id, "point did not run"))
            continue
        try:
            prof = r.profile(c["quantity"])
            rows.append(_score(cx, r, prof, curve, rule))
        except (MissingOutput, CurveError) as exc:  # no out.h5, no profile, no reference there
            rows.append(cx.failed(r.id, str(exc)))
    if not rows:
        rows.append(cx.failed("", "no points selected"))
    return rows


def _score(cx, r, prof, curve: ReferenceCurve, rule: str) -> dict:
    c = cx.c
    y = comparison_coords(c, prof, curve)
    if len(y) == 0:
        raise CurveError(f"no comparison coordinate within range {c.get('range')}")
    outside = y[(y < prof.x[0]) | (y > prof.x[-1])]
    if len(outside):
        raise CurveError(f"{prof.source}: coordinate(s) {outside[:3].tolist()} outside the measured "
                         f"{prof.coordinate} range [{prof.x[0]:g}, {prof.x[-1]:g}] (no extrapolation)")
    m = np.interp(y, prof.x, prof.value)
    sm = np.interp(y, prof.x, prof.stderr) if prof.stderr is not None else np.zeros(len(y))
    dm = _interp_dof(y, prof.x, prof.dof)
    ref, sr = curve.at(r.point, y)
    sr = np.zeros(len(y)) if sr is None else sr
    d = m - ref
    if c.get("relative"):
        if np.any(ref == 0):
            raise CurveError(f"relative norm: the reference is 0 at {prof.coordinate} = "
                             f"{y[ref == 0][:3].tolist()}; restrict the range or use an absolute norm")
        d, sm, sr = d / np.abs(ref), sm / np.abs(ref), sr / np.abs(ref)
    bad = ~(np.isfinite(d) & np.isfinite(sm) & np.isfinite(sr))
    if np.any(bad):  # e.g. an empty bin above the free surface: restrict the range
        raise CurveError(f"{prof.source}: non-finite measured or reference value or stderr at "
                         f"{prof.coordinate} = {y[bad][:3].tolist()}")
    w = trapezoid_weights(y)
    value, g = norm_and_gradient(d, w, c["norm"])
    parts = [(abs(gi) * si, di) for gi, si, di in zip(g, sm, dm)] + [(abs(gi) * si, None) for gi, si in zip(g, sr)]
    stderr = float(math.sqrt(sum(s * s for s, _ in parts)))
    k = cx.k(*parts)
    ok = value <= cx.tol + k * stderr
    j = int(np.argmax(np.abs(d)))
    note = (f"{c['norm']} over {len(y)} {prof.coordinate} in [{y[0]:g}, {y[-1]:g}] "
            f"(units {prof.units}{', relative' if c.get('relative') else ''}); largest |difference| "
            f"{abs(d[j]):.3g} at {prof.coordinate} = {y[j]:g}; k = {k:.2f}")
    if prof.stderr is None:
        note += "; the profile has no per-bin stderr (treated as exact)"
    if len(y) > 1 and np.min(np.diff(y)) < prof.kernel_width:
        note += (f"; comparison spacing {np.min(np.diff(y)):.3g} < kernel width {prof.kernel_width:g}: "
                 "neighbouring bins are correlated, the stderr is underestimated")
    return cx.row(r.id, rule, value=value, stderr=stderr, dof=combined_dof(*parts),
                  reference=0.0, reference_source=f"{curve.source}; measured: {prof.source}",
                  passed=cx.verdict(ok), note=note)
