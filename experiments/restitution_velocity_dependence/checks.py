"""Checks the generic kinds cannot express: power-law exponents of p_xy(gammadot) and the shift of
the minimum of S(nu) between two laws.

Exponent: with rho_p = d = 1, p_xy = S gammadot^2, so ln p_xy = ln S + 2 ln gammadot and the
fitted exponent n = 2 + d ln S / d ln gammadot. Weighted least squares of ln p_xy on ln gammadot,
weights 1/(stderr_S/S)^2; stderr of n from the fit covariance, inflated by sqrt(chi2/dof) when the
scatter exceeds the error bars (never deflated).

Degrees of freedom of stderr_n^2 (for the shared Student-t factor k_factor of
bagnold_pipeline.checks, at the confidence of z = 2): n = sum_i c_i y_i is linear in the points, so
the covariance stderr_n^2 = sum_i c_i^2 sy_i^2 has the Welch-Satterthwaite dof nu_w of its terms
(c_i sy_i, dof_i of point i's stderr). When chi2 inflates it, stderr_n^2 = cov * chi2/(m - 2) no
longer depends on the scale of the sy (cov ~ sy^2, chi2 ~ 1/sy^2; they only weight the points):
it is the residual-variance estimate of an ordinary regression, with m - 2 dof (the textbook
t_{m-2} of a fitted slope). m - 2 = 2 for the four rates of the full profile, so an inflated
exponent stderr gets k = t^-1(Phi(2), 2) = 4.53: four points cannot say more about a curved
ln p_xy(ln gammadot). (4 in the quick profile: 3 seeds x 2 rates.)

Minimum: vertex of the parabola in (nu, ln S) through the lowest point and its two neighbours,
its stderr from 400 resamplings of the three S values within their stderrs: the same estimator
as the generic minimum_location kind, so the two rows of the scorecard agree.
"""
import math

import numpy as np

from bagnold_pipeline.checks import K_RULE, combined_dof, k_factor, n_seeds

RATE = "box.shear_rate"
NU = "particles.solids_fraction"
Z = 2.0


def _group(ctx, name):
    return [r for r in ctx.records if r.ok and r.point.group == name]


def exponent(recs):
    """(n, stderr_n, points used, dof of stderr_n^2, inflated?) of p_xy ~ gammadot^n; None if
    fewer than 2 rates."""
    pts = []
    for r in recs:
        s, ds = r.value("S")
        g = float(r.point.get(RATE))
        rho = float(r.point.get("particles.density"))
        d = float(r.point.get("particles.diameter"))
        pts.append((math.log(g), math.log(s * rho * d * d * g * g), ds / s, r.dof("S") or 0.0))
    if len(pts) < 2:
        return None
    x, y, sy, dofs = (np.array(c) for c in zip(*pts))
    w = 1.0 / np.maximum(sy, 1e-12) ** 2
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    beta = cov @ (A.T @ (w * y))
    dof = len(x) - 2
    chi2 = float(np.sum(w * (y - A @ beta) ** 2))
    inflated = dof > 0 and chi2 > dof
    infl = math.sqrt(chi2 / dof) if inflated else 1.0
    c = (cov @ A.T * w)[1]  # n = c . y
    nu = combined_dof(*((abs(ci) * si, di if di > 0 else None) for ci, si, di in zip(c, sy, dofs)))
    if inflated:
        nu = float(dof)
    return float(beta[1]), math.sqrt(cov[1, 1]) * infl, len(x), nu, inflated


def vertex(recs, draws=400, seed=12345):
    """The generic minimum_location estimator (bagnold_pipeline/checks.py `_vertex`), repeated here
    because it is private: the vertex is clipped to the bracket of the three points (the minimum of
    the sampled curve lies there by construction) and a resampled parabola that opens downwards
    counts as its lowest point. Returns (vertex, stderr, dof): dof is the Welch-Satterthwaite dof
    of the three S stderrs, as the generic kind's k for the vertex."""
    pts = sorted((float(r.point.get(NU)), *r.value("S"), r.dof("S")) for r in recs)
    nu = np.array([p[0] for p in pts])
    s = np.array([p[1] for p in pts])
    ds = np.array([p[2] for p in pts])
    dofs = [p[3] for p in pts]
    i = int(np.argmin(s))
    if i == 0 or i == len(s) - 1:
        return None
    x, y, e = nu[i - 1:i + 2], s[i - 1:i + 2], ds[i - 1:i + 2]

    def vert(yy):
        a, b, _ = np.polyfit(x, np.log(yy), 2)
        return float(np.clip(-b / (2 * a), x[0], x[-1])) if a > 0 else float(x[np.argmin(yy)])

    rng = np.random.default_rng(seed)
    samples = [vert(np.maximum(y + rng.standard_normal(3) * e, 1e-300)) for _ in range(draws)]
    return vert(y), float(np.std(samples)), combined_dof(*zip(e, dofs[i - 1:i + 2]))


def _fit_note(fit, k=None):
    n, sn, m, nu, inflated = fit
    return (f"stderr_n {'inflated by sqrt(chi2/dof)' if inflated else 'from the fit covariance'}, "
            f"dof {nu:.1f}" if nu else "exact stderrs") + (f", k = {k:.2f}" if k is not None else "")


# Categories (experiments/README.md): the exponent at fixed material stiffness K1 is not 2 by
# construction (k* = K1/(rho_p d^3 gammadot^2) falls 100-fold over the sweep), so it scores the
# paper's statement; that the exponent approaches 2 as K1 grows is a limit the model must reach.
BAGNOLD_CAT = {"category": "paper_claim",
               "category_reason": ("a fixed material: k* falls from 1e6 to 1e4 over the rates, so n = 2 "
                                   "is not by construction; the paper's 'Bagnold's shear-rate dependence "
                                   "is ... valid for ... a constant coefficient of restitution'")}
RIGID_CAT = {"category": "invariant",
             "category_reason": ("a limit the model must reach (rigid spheres are the k* -> infinity "
                                 "limit), not a statement of the paper")}


def extra_checks(ctx):
    rows = []
    fits = {g: exponent(_group(ctx, g)) for g in ("const_stiff", "const_soft", "var_stiff")}

    def row(name, at="", **kw):
        return ctx.make_row(f"{name} @ {at}" if at else name, group=name, at=at, kind="checks.py", **kw)

    def missing(name, origin, needs, **kw):
        return row(name, tolerance_origin=origin, passed=False if ctx.profile == "full" else None, **kw,
                   skipped=ctx.profile != "full",
                   note=(f"needs {needs}" if ctx.profile == "full" else
                         f"not evaluated in profile {ctx.profile!r} (needs {needs}; runs in full)"))

    # 1. constant e, stiff: Bagnold exponent 2.
    name = "Bagnold: p_xy ~ gammadot^2 with constant e (K1 = 1e6)"
    origin = ("Bagnold scaling holds exactly for rigid spheres with constant e (dimensional analysis, "
              "REFERENCES.md 2); margin 0: only k stderr of the fitted exponent (confidence of z = 2, "
              "dof of the fit: docstring of experiments/restitution_velocity_dependence/checks.py)")
    f = fits["const_stiff"]
    if f:
        n, sn, m, nu, _ = f
        k = k_factor(Z, (sn, nu))
        rows.append(row(name, value=n, stderr=sn, reference=2.0, reference_stderr=0.0, dof=nu,
                        n_seeds=n_seeds(_group(ctx, "const_stiff")), **BAGNOLD_CAT,
                        reference_source="Bagnold 1954; Walton 1988 text", tolerance=0.0,
                        tolerance_origin=origin + f" | rule: |n - 2| <= k stderr_n, z = {Z:g}; {K_RULE}",
                        deviation=n - 2.0, passed=bool(abs(n - 2.0) <= k * sn),
                        claim="Walton 1988: 'Bagnold's shear-rate dependence is only strictly valid for ... particles that collide with a constant coefficient of restitution'",
                        note=f"weighted fit of ln p_xy on ln gammadot over {m} points; {_fit_note(f, k)}"))
    else:
        rows.append(row(name, tolerance_origin=origin, passed=False, note="needs >= 2 shear rates",
                        **BAGNOLD_CAT))

    # 2. the exponent tends to 2 as the particles become rigid.
    name = "rigid limit: |n - 2| smaller at K1 = 1e6 than at K1 = 1e4 (constant e)"
    origin = ("rigid-sphere results are the k* -> infinity limit (REFERENCES.md 3); the softer material "
              "must deviate from 2 significantly more: margin 0, k combined stderr (confidence of z = 2, "
              "Welch-Satterthwaite over the two fits' dof)")
    fs, fh = fits["const_soft"], fits["const_stiff"]
    if fs and fh:
        a, b = abs(fs[0] - 2.0), abs(fh[0] - 2.0)
        comb = math.hypot(fs[1], fh[1])
        k = k_factor(Z, (fs[1], fs[3]), (fh[1], fh[3]))
        rows.append(row(name, value=b, stderr=fh[1], reference=a, reference_stderr=fs[1], dof=fh[3],
                        n_seeds=n_seeds(_group(ctx, "const_stiff")), **RIGID_CAT,
                        reference_source="simulation: group const_soft (K1 = 1e4, k* = 1e4 ... 1e2)",
                        tolerance=0.0, tolerance_origin=origin + f" | rule: |n_soft-2| - |n_stiff-2| > k*combined stderr, z = {Z:g}; {K_RULE}",
                        passed=bool(a - b > k * comb),
                        note=(f"n(K1=1e6) = {fh[0]:.4f} +- {fh[1]:.4f} ({_fit_note(fh)}); n(K1=1e4) = "
                              f"{fs[0]:.4f} +- {fs[1]:.4f} ({_fit_note(fs)}); k = {k:.2f}")))
    else:
        rows.append(missing(name, origin, "groups const_soft and const_stiff", **RIGID_CAT))

    # 3. velocity-dependent e: exponent below 2, and below the constant-e exponent.
    name = "e(v): exponent of p_xy(gammadot) below 2"
    origin = (f"qualitative claim; margin 0 | rule: 2 - n > k stderr_n, z = {Z:g} (dof of the fit: docstring of "
              f"experiments/restitution_velocity_dependence/checks.py); {K_RULE}")
    fv = fits["var_stiff"]
    if fv:
        k = k_factor(Z, (fv[1], fv[3]))
        rows.append(row(name, value=fv[0], stderr=fv[1], reference=2.0, reference_stderr=0.0, dof=fv[3],
                        n_seeds=n_seeds(_group(ctx, "var_stiff")), category="paper_claim",
                        reference_source="Bagnold exponent 2", tolerance=0.0,
                        tolerance_origin=origin, deviation=fv[0] - 2.0,
                        passed=bool(2.0 - fv[0] > k * fv[1]),
                        claim="Walton 1988: 'this changing coefficient of restitution causes the stresses ... to increase with the strain rate at a power somewhat less than the square'",
                        note=f"weighted fit over {fv[2]} points, same K1 = 1e6 as the constant-e group; {_fit_note(fv, k)}"))
        if fh:
            k2 = k_factor(Z, (fv[1], fv[3]), (fh[1], fh[3]))
            rows.append(row("e(v): exponent below the constant-e exponent (same K1)", value=fv[0],
                            stderr=fv[1], reference=fh[0], reference_stderr=fh[1], dof=fv[3],
                            n_seeds=n_seeds(_group(ctx, "var_stiff")), category="paper_claim",
                            reference_source="simulation: group const_stiff", tolerance=0.0,
                            tolerance_origin=("qualitative claim; margin 0 (the difference removes any common "
                                              f"finite-stiffness effect) | rule: n_const - n_var > k*combined stderr, "
                                              f"z = {Z:g}; {K_RULE}"),
                            passed=bool(fh[0] - fv[0] > k2 * math.hypot(fv[1], fh[1])),
                            note=(f"difference {(fh[0] - fv[0]) / math.hypot(fv[1], fh[1]):.1f} combined "
                                  f"stderr (k = {k2:.2f})")))
    else:
        rows.append(row(name, tolerance_origin=origin, passed=False, note="needs >= 2 shear rates",
                        category="paper_claim"))

    # 4. the minimum of S(nu) moves to lower nu with e(v).
    name = "e(v) moves the minimum of S(nu) to lower nu"
    origin = ("qualitative claim ('moves noticeably toward lower solids loadings'); margin 0: "
              "nu_min(const) - nu_min(e(v)) > k combined stderr of the two vertices (confidence of z = 2; "
              f"each vertex carries the Welch-Satterthwaite dof of its three S values) | rule: {K_RULE}")
    rc, rv = _group(ctx, "nu_const"), _group(ctx, "nu_var")
    if len(rc) >= 3 and len(rv) >= 3:
        vc, vv = vertex(rc), vertex(rv)
        if vc is None or vv is None:
            rows.append(row(name, tolerance_origin=origin, passed=False, category="paper_claim",
                            note=f"the lowest S lies at an end of the nu range: const {vc}, e(v) {vv}"))
        else:
            comb = math.hypot(vc[1], vv[1])
            k = k_factor(Z, (vc[1], vc[2]), (vv[1], vv[2]))
            rows.append(row(name, value=vv[0], stderr=vv[1], reference=vc[0], reference_stderr=vc[1],
                            dof=vv[2], n_seeds=n_seeds(rv), category="paper_claim",
                            reference_source="simulation: group nu_const (constant e = 0.8)", tolerance=0.0,
                            tolerance_origin=origin, deviation=vv[0] - vc[0],
                            passed=bool(vc[0] - vv[0] > k * comb),
                            claim="Walton 1988: 'the location of the minimum in the characteristic U shaped stress-vs-packing curves moves noticeably toward lower solids loadings if the coefficient-of-restitution decreases with increasing impact velocity'",
                            note=(f"vertex of the parabola in (nu, ln S) through the lowest three points; "
                                  f"difference {(vc[0] - vv[0]) / comb if comb > 0 else math.inf:.1f} "
                                  f"combined stderr (k = {k:.2f})")))
    else:
        rows.append(missing(name, origin, "groups nu_const and nu_var", category="paper_claim"))
    return rows
