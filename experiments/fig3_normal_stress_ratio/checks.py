"""Fig. 3 dilute limit: (p_xx - p_yy)/p extrapolated to nu -> 0 against 5(1-e)/(3-e).

The lowest simulated packings (nu = 0.02 and 0.05) are not nu = 0: the contact stress, nearly
isotropic, is already 5-15 % of p there and dilutes the ratio. Rather than widen a tolerance to
cover that, the two lowest points of each e are extrapolated linearly to nu = 0,
    r0 = (nu2 r1 - nu1 r2) / (nu2 - nu1),  stderr0 = sqrt((nu2 s1)^2 + (nu1 s2)^2) / (nu2 - nu1),
(the two runs are independent, so their errors add in quadrature) and r0 is compared with the
limit. What the linear extrapolation leaves out (curvature of r(nu) between 0 and 0.05) is
recorded: the note gives r0 and the nu = 0.02 value, whose difference is the whole linear
correction; the tolerance covers the Grad (13-moment) closure behind the limit, not the
extrapolation.

Verdicts use the shared Student-t factor of bagnold_pipeline.checks (k_factor at the confidence of
z = 2): the dof of stderr0 is the Welch-Satterthwaite dof of its two terms (nu2 s1, nu1 s2), each
with its run's dof from the engine summary; the anisotropy rows use the ratio's own dof.
"""
import math

from bagnold_pipeline.checks import K_RULE, combined_dof, k_factor

NU = "particles.solids_fraction"
E = "contact.restitution"
Q = "N1_over_p"
TOL = 0.05
Z = 2.0
TOL_ORIGIN = ("5 % for the Grad 13-moment closure behind 5(1-e)/(3-e) (REFERENCES.md 1.5: derived, not "
              "checked against DSMC or Santos, Garzo & Dufty 2004), plus k stderr of the extrapolated "
              "value (k: Student-t at the confidence of z = 2, Welch-Satterthwaite dof of the two runs); the finite nu of the points is removed by linear extrapolation of the two lowest "
              "nu to nu = 0, not by the tolerance")
# The dilute limit is a theory (the Grad closure, REFERENCES.md 1.5), not a statement of the paper;
# the anisotropy is the paper's statement.
DILUTE_CATEGORY = "theory"
DILUTE_REASON = ("the reference is the dilute-gas limit 5(1-e)/(3-e) of the Grad 13-moment closure "
                 "(REFERENCES.md 1.5), not a number of the paper")
CLAIM = ("Walton 1988 Fig. 3: 'Large first normal stress differences at low solids fractions are a direct "
         "result of localized energy loss during collisions'")


def extra_checks(ctx):
    return dilute_checks(ctx) + anisotropy_checks(ctx)


def dilute_checks(ctx):
    name = "dilute limit: N1/p extrapolated to nu -> 0 vs 5(1-e)/(3-e)"
    by_e = {}
    for r in ctx.records:
        if r.ok:
            by_e.setdefault(float(r.point.get(E)), []).append(r)
    rows = []
    if ctx.profile != "full":
        return [ctx.make_row(name, group=name, kind="dilute_extrapolation", skipped=True, passed=None,
                             category=DILUTE_CATEGORY, category_reason=DILUTE_REASON,
                             tolerance_origin=TOL_ORIGIN,
                             note=f"not evaluated in profile {ctx.profile!r} (needs nu = 0.02 and 0.05; runs in full)")]
    for e in sorted(by_e):
        recs = sorted(by_e[e], key=lambda r: float(r.point.get(NU)))
        low = [r for r in recs if float(r.point.get(NU)) <= 0.05 + 1e-9]
        at = f"e={e:g}"
        if len(low) < 2:
            rows.append(ctx.make_row(f"{name} @ {at}", group=name, at=at, kind="dilute_extrapolation",
                                     passed=False, tolerance_origin=TOL_ORIGIN,
                                     category=DILUTE_CATEGORY, category_reason=DILUTE_REASON,
                                     note=f"needs two points at nu <= 0.05, found {[r.id for r in low]}"))
            continue
        (r1, r2) = low[:2]
        n1, n2 = float(r1.point.get(NU)), float(r2.point.get(NU))
        (v1, s1), (v2, s2) = r1.value(Q), r2.value(Q)
        v0 = (n2 * v1 - n1 * v2) / (n2 - n1)
        parts = [(n2 * s1 / (n2 - n1), r1.dof(Q)), (n1 * s2 / (n2 - n1), r2.dof(Q))]
        s0 = math.hypot(*(s for s, _ in parts))
        k = k_factor(Z, *parts)
        ref = ctx.theory({"model": "dilute"}, Q, e, 0.0)
        ok = abs(v0 - ref) <= TOL * abs(ref) + k * s0
        rows.append(ctx.make_row(
            f"{name} @ {at}", group=name, at=at, kind="dilute_extrapolation", claim=CLAIM,
            category=DILUTE_CATEGORY, category_reason=DILUTE_REASON, dof=combined_dof(*parts),
            value=v0, stderr=s0, reference=ref, reference_stderr=0.0,
            reference_source="bagnold theory dilute: 5(1-e)/(3-e), REFERENCES.md 1.5",
            tolerance=TOL, tolerance_origin=TOL_ORIGIN + f" | rule: |r0 - ref| <= 0.05*ref + k*stderr0, z = {Z:g}; {K_RULE}",
            deviation=(v0 - ref) / ref, passed=bool(ok),
            note=(f"linear extrapolation from nu = {n1:g} ({v1:.4f} +- {s1:.4f}) and nu = {n2:g} "
                  f"({v2:.4f} +- {s2:.4f}); slope {(v2 - v1) / (n2 - n1):.3f} per unit nu; "
                  f"the nu = {n1:g} point alone deviates {(v1 - ref) / ref:+.1%}; k = {k:.2f}")))
    if not rows:
        rows.append(ctx.make_row(name, group=name, kind="dilute_extrapolation", passed=False,
                                 category=DILUTE_CATEGORY, category_reason=DILUTE_REASON,
                                 tolerance_origin=TOL_ORIGIN, note="no point ran"))
    return rows


def anisotropy_checks(ctx):
    """T_xx/T_yy > 1 at nu <= 0.3, tested on the ratio with its own block-averaged stderr: T_xx and
    T_yy follow the same fluctuating temperature, so combining their stderrs in quadrature (as the
    generic greater_than does) overstates the error of their difference."""
    name = "velocity anisotropy: T_xx/T_yy > 1 (nu <= 0.3)"
    origin = ("qualitative claim; margin 0: T_xx/T_yy - 1 > k stderr of the ratio (the ratio's own "
              "block-averaged stderr, which accounts for the correlation of T_xx and T_yy; k at the "
              f"confidence of z = {Z:g} with the ratio's dof) | rule: {K_RULE}")
    rows = []
    for r in sorted((r for r in ctx.records if r.ok and float(r.point.get(NU)) <= 0.3 + 1e-9),
                    key=lambda r: (r.point.get(E), r.point.get(NU))):
        v, s = r.value("Txx_over_Tyy")
        k = k_factor(Z, (s, r.dof("Txx_over_Tyy")))
        rows.append(ctx.make_row(f"{name} @ {r.id}", group=name, at=r.id, kind="checks.py", value=v, stderr=s,
                                 category="paper_claim", dof=r.dof("Txx_over_Tyy"),
                                 reference=1.0, reference_source="isotropy (equipartition)", tolerance=0.0,
                                 tolerance_origin=origin, passed=bool(v - 1.0 > k * s),
                                 note=f"{(v - 1.0) / s:.1f} stderr above 1 (k = {k:.2f})" if s > 0 else "",
                                 claim="Walton 1988: 'this localized energy loss results in anisotropic velocity and pressure distributions with much higher values in the direction of the shearing'"))
    return rows
