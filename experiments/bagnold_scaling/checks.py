"""Rigid limit at fixed material stiffness: the relative change of S (and P) between gammadot = 1
and 3 must be significantly larger for the soft material (k = 3e3: k* = 3e3 -> 333) than for the
stiff one (k = 1e5: k* = 1e5 -> 1.1e4), i.e. the results approach the Bagnold collapse as k*
grows.

Verdicts use the shared Student-t factor of bagnold_pipeline.checks (k_factor: z = 2, dof of each
run's stderr from the engine summary, Welch-Satterthwaite over the four runs of the comparison).
"""
import math

from bagnold_pipeline.checks import K_RULE, combined_dof, k_factor

Z = 2.0

RATE = "box.shear_rate"
CATEGORY = "invariant"
CATEGORY_REASON = ("a limit the model must reach (rigid spheres are the k* -> infinity limit), not a "
                   "statement of the paper")
ORIGIN = ("rigid-sphere results are the k* -> infinity limit (REFERENCES.md 3): the departure from "
          "the collapse must shrink as the material stiffens; margin 0, k combined stderr at the "
          "confidence of z = 2 (relative changes; errors of the two runs of a material added in "
          "quadrature; dof: Welch-Satterthwaite over the four runs)")


def _change(recs, q):
    """(a/b - 1, its stderr, its (stderr, dof) parts) for gammadot = 3 (a) against 1 (b)."""
    by = {float(r.point.get(RATE)): r for r in recs}
    if set(by) != {1.0, 3.0}:
        return None
    (a, sa), (b, sb) = by[3.0].value(q), by[1.0].value(q)
    rel = a / b - 1.0
    parts = [(abs(a / b) * sa / abs(a), by[3.0].dof(q)), (abs(a / b) * sb / abs(b), by[1.0].dof(q))]
    return rel, math.hypot(*(s for s, _ in parts)), parts


def extra_checks(ctx):
    soft = [r for r in ctx.records if r.ok and r.point.group == "material_soft"]
    stiff = [r for r in ctx.records if r.ok and r.point.group == "material_stiff"]
    rows = []
    for q in ("S", "P"):
        name = f"rigid limit: {q} changes less with gammadot for the stiffer material"
        cs, ch = _change(soft, q), _change(stiff, q)
        if cs is None or ch is None:
            full = ctx.profile == "full"
            rows.append(ctx.make_row(name, group=name, kind="checks.py", tolerance_origin=ORIGIN,
                                     category=CATEGORY, category_reason=CATEGORY_REASON,
                                     passed=False if full else None, skipped=not full,
                                     note=("needs gammadot = 1 and 3 for k = 3e3 and 1e5" if full else
                                           f"not evaluated in profile {ctx.profile!r} (runs in full)")))
            continue
        comb = math.hypot(cs[1], ch[1])
        k = k_factor(Z, *cs[2], *ch[2])
        rows.append(ctx.make_row(
            name, group=name, kind="checks.py", value=abs(ch[0]), stderr=ch[1], reference=abs(cs[0]),
            category=CATEGORY, category_reason=CATEGORY_REASON, dof=combined_dof(*ch[2]),
            reference_stderr=cs[1], reference_source="simulation: group material_soft (k = 3e3)",
            tolerance=0.0, tolerance_origin=ORIGIN + f" | rule: |change_soft| - |change_stiff| > k*combined stderr, z = {Z:g}; {K_RULE}",
            passed=bool(abs(cs[0]) - abs(ch[0]) > k * comb),
            claim="Walton 1988: the stiffness of the particles is one of the parameters whose effect on the stresses was examined",
            note=f"{q}(3)/{q}(1) - 1: k = 1e5 {ch[0]:+.2%} +- {ch[1]:.2%}; k = 3e3 {cs[0]:+.2%} +- {cs[1]:.2%}; "
                  f"difference {(abs(cs[0]) - abs(ch[0])) / comb:.1f} combined stderr (k = {k:.2f})"))
    return rows
