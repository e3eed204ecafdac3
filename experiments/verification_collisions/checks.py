"""Scored and report-only rows of the Chung & Ooi benchmarks 3-6 (README.md says why each one is
scored or not). Every quantity comes from a point's initial scene and its `final_particles`."""
from __future__ import annotations

import importlib.util
import pathlib

_spec = importlib.util.spec_from_file_location(
    "verification_collisions_derived", pathlib.Path(__file__).with_name("derived.py"))
D = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(D)

RESTITUTION_TOL = 0.005
RESTITUTION_ORIGIN = ("0.5 %: the task's restitution acceptance; the engine reaches it with dt = t_c/400 "
                      "(strongly damped contacts need t_c/200 or finer at every contact phase, "
                      "tests/cpp/test_simulation.cpp)")
SLIDING_TOL = 0.01
SLIDING_ORIGIN = ("1 %: the task's acceptance for the rigid-body sliding closed forms; the engine's "
                  "contacts are compliant, which moves the result off the rigid limit only near the "
                  "threshold (tests/cpp/test_chung_ooi.cpp, measured)")
L1_TOL = 0.10
L1_ORIGIN = ("Kratos' rule: relative L1 < 10 % against the digitized curve (REFERENCES.md sec. 4); the "
             "digitization error is a few % (reference_data/chung_ooi_2011/metadata.toml)")
L1_FULL_ONLY = "needs every digitized abscissa: full profile only"

# Categories (experiments/README.md "Categories and verdicts"). The closed forms and digitized
# curves are Chung & Ooi's benchmark. The normal restitution of the oblique tests is not: tests 4
# and 6 bisect the input restitution with the engine until a head-on rebound gives the benchmark's
# e, so scoring e_n against that e echoes the calibration; test 5 is elastic (e = 1), so its e_n = 1
# is the energy conservation of an undamped contact.
BENCHMARK = "benchmark"
RESTITUTION_CATEGORY = {
    "t4": ("calibration", "the input restitution 0.97992 was bisected with the engine until a head-on "
                          "rebound gave the benchmark's e = 0.98 (experiment.toml): an echo of that input"),
    "t5": ("invariant", "e = 1, no damping: e_n = 1 is the energy conservation of an elastic contact"),
    "t6": ("calibration", "the input restitution 0.436348 was bisected with the engine until a head-on "
                          "rebound gave the benchmark's e = 0.5 (experiment.toml): an echo of that input"),
}
TEST3_REASON = ("Chung & Ooi's test 3 is this comparison; the input e sets the damping through the "
                "law's closed form (not fitted with the engine), so the rebound tests the contact law "
                "and the integrator")


def _by_group(ctx, group):
    return [r for r in ctx.records if r.point.group == group and r.ok]


def _rel_row(ctx, check, value, reference, tol, origin, source, at, scored=True, note="",
             category=BENCHMARK, category_reason=""):
    dev = abs(value - reference) / abs(reference)
    return ctx.make_row(check, value=value, reference=reference, reference_source=source,
                        category=category, category_reason=category_reason,
                        tolerance=tol, tolerance_origin=origin, deviation=dev,
                        passed=(dev <= tol) if scored else None, at=at, kind="closed_form",
                        group=check.split(" @ ")[0], note=note)


def _l1_row(ctx, check, sim_rows, key, qty, ref_rows, source, scored, note="", interpolate=False):
    """Relative L1 of the engine's `qty` against digitized (x, y) rows."""
    if ctx.profile != "full":
        return ctx.make_row(check, skipped=True, passed=None, tolerance_origin=L1_ORIGIN, category=BENCHMARK,
                            kind="curve_l1", note=L1_FULL_ONLY)
    sim, ref, missing = [], [], []
    ordered = sorted(sim_rows, key=lambda v: v[key])
    for x, y in ref_rows:
        if interpolate:
            val = _interp(ordered, key, qty, x)
        else:
            row = D.at_abscissa(sim_rows, key, x)
            val = None if row is None else row[qty]
        if val is None:
            missing.append(x)
            continue
        sim.append(val)
        ref.append(y)
    if missing or not ref:
        return ctx.make_row(check, passed=False if scored else None, tolerance_origin=L1_ORIGIN,
                            category=BENCHMARK,
                            kind="curve_l1", note=f"no engine point at the digitized abscissa(e) {missing}")
    l1 = D.relative_l1(sim, ref)
    return ctx.make_row(check, value=l1, reference=0.0, reference_source=source, tolerance=L1_TOL,
                        category=BENCHMARK,
                        tolerance_origin=L1_ORIGIN + ("" if scored else " | report only: recorded, not scored"),
                        deviation=l1, passed=(l1 < L1_TOL) if scored else None, kind="curve_l1",
                        note=f"{len(ref)} digitized points" + (f"; {note}" if note else ""))


def _interp(ordered, key, qty, x):
    for a, b in zip(ordered, ordered[1:]):
        if a[key] <= x <= b[key]:
            w = (x - a[key]) / (b[key] - a[key])
            return a[qty] + w * (b[qty] - a[qty])
    return None


def _normal_restitution(ctx, group, vals, key, at_fmt):
    """The oblique tests' closed forms assume the benchmark's e: score the measured one."""
    e = D.BENCHMARK_E[group]
    cat, why = RESTITUTION_CATEGORY[group]
    return [_rel_row(ctx, f"test {group[1]} normal restitution @ {at_fmt.format(d[key])}", d["e_n"], e,
                     RESTITUTION_TOL, RESTITUTION_ORIGIN, f"{D.SOURCE} test {group[1]}: e = {e:g} (PROVENANCE.md)",
                     at_fmt.format(d[key]), category=cat, category_reason=why) for d in vals]


def _test3(ctx):
    rows = []
    for group, law in (("t3_linear", "linear"), ("t3_walton_braun", "Walton-Braun")):
        for r in _by_group(ctx, group):
            d = D.test3(r)
            rows.append(_rel_row(ctx, f"test 3 restitution, {law} @ e={d['e_in']:g}", d["e_out"], d["e_in"],
                                 RESTITUTION_TOL, RESTITUTION_ORIGIN,
                                 f"{D.SOURCE} test 3: the measured restitution equals the input e", f"e={d['e_in']:g}",
                                 category_reason=TEST3_REASON))
    return rows


def _test4(ctx):
    recs = _by_group(ctx, "t4")
    if not recs:
        return []
    mu, e = recs[0].point.get("contact.friction"), D.BENCHMARK_E["t4"]
    th_c = D.t4_threshold_deg(mu, e)
    vals = [D.test4(r) for r in recs]
    rows = _normal_restitution(ctx, "t4", vals, "theta_deg", "theta={:.2f}")
    src = f"{D.SOURCE} test 4, REFERENCES.md sec. 4: sliding for theta > {th_c:.2f} deg"
    for d in vals:
        if d["theta_deg"] <= th_c:
            continue
        at = f"theta={d['theta_deg']:.2f}"
        rows.append(_rel_row(ctx, f"test 4 sliding e_t = 1 - mu(1+e)/tan(theta) @ {at}", d["e_t"],
                             D.t4_e_t(d["theta_deg"], mu, e), SLIDING_TOL, SLIDING_ORIGIN, src, at))
        rows.append(_rel_row(ctx, f"test 4 sliding omega' = -5 mu(1+e) v cos(theta)/(2R) @ {at}", d["omega"],
                             D.t4_omega(d["theta_deg"], mu, e, d["speed"], d["radius"]), SLIDING_TOL,
                             SLIDING_ORIGIN, src, at))
    files = {"e_t": "test4_tangential_restitution_vs_incident_angle",
             "omega": "test4_angular_velocity_vs_incident_angle",
             "rebound_deg": "test4_rebound_angle_vs_incident_angle"}
    for qty, stem in files.items():
        ref = D.load_blocks(stem + "_al_oxide_ref.dat")[""]
        src_f = f"reference_data/chung_ooi_2011/{stem}_al_oxide_ref.dat (paper's Al-oxide DEM curve)"
        rows.append(_l1_row(ctx, f"test 4 {qty} vs digitized Al-oxide curve, whole curve", vals, "theta_deg",
                            qty, ref, src_f, scored=True))
        below = [(x, y) for x, y in ref if x < th_c]
        rows.append(_l1_row(ctx, f"test 4 {qty} vs digitized Al-oxide curve, below threshold", vals,
                            "theta_deg", qty, below, src_f, scored=(qty != "rebound_deg"),
                            note="" if qty != "rebound_deg" else
                            "not scored: the rebound angle crosses zero there (-7.5..+3.8 deg), so the "
                            "relative L1 is dominated by the digitization error of a -30..90 deg plot"))
        blocks = D.load_blocks(stem + ".dat")
        lo, hi = min(v["theta_deg"] for v in vals), max(v["theta_deg"] for v in vals)  # no extrapolation
        for label in list(blocks)[1:]:  # block 0 is the Al-oxide curve above
            why = ("Al-alloy material parameters are not in the Kratos inputs (PROVENANCE.md)" if "lloy" in label
                   else "a physical experiment, not the Hertz-Mindlin model")
            rows.append(_l1_row(ctx, f"test 4 {qty} vs digitized '{label}' curve", vals, "theta_deg", qty,
                                [(x, y) for x, y in blocks[label] if lo <= x <= hi],
                                f"reference_data/chung_ooi_2011/{stem}.dat block '{label}'", scored=False,
                                interpolate=True, note=f"not scored: {why}; engine interpolated linearly"))
    return rows


def _test5(ctx):
    recs = _by_group(ctx, "t5")
    vals = [D.test5(r) for r in recs]
    rows = _normal_restitution(ctx, "t5", vals, "psi", "psi={:.3f}")
    src = f"{D.SOURCE} test 5, REFERENCES.md sec. 4: sliding for psi > 7: psi' = psi - 7, Omega' = -5"
    for d in vals:
        if d["psi"] <= 7.0:
            continue
        at = f"psi={d['psi']:.3f}"
        rows.append(_rel_row(ctx, f"test 5 sliding psi' = psi - 7 @ {at}", d["psi_out"], D.t5_psi_out(d["psi"]),
                             SLIDING_TOL, SLIDING_ORIGIN, src, at))
        rows.append(_rel_row(ctx, f"test 5 sliding Omega' = -5 @ {at}", d["omega_out"], D.T5_OMEGA_OUT,
                             SLIDING_TOL, SLIDING_ORIGIN, src, at))
    no_microslip = ("not scored: below psi = 7 the paper's curve belongs to a tangential model with "
                    "micro-slip; our Mindlin spring is stiff up to the Coulomb limit (tests/cpp/test_chung_ooi.cpp)")
    for qty, stem in (("psi_out", "test5_normalized_recoil_angle_vs_normalized_incident_angle"),
                      ("omega_out", "test5_normalized_angular_velocity_vs_normalized_incident_angle")):
        ref = D.load_blocks(stem + ".dat")["Steel"]
        src_f = f"reference_data/chung_ooi_2011/{stem}.dat block 'Steel'"
        rows.append(_l1_row(ctx, f"test 5 {qty} vs digitized steel curve, sliding (psi > 7)", vals, "psi", qty,
                            [(x, y) for x, y in ref if x > 7.0], src_f, scored=True))
        rows.append(_l1_row(ctx, f"test 5 {qty} vs digitized steel curve, psi < 7", vals, "psi", qty,
                            [(x, y) for x, y in ref if x < 7.0], src_f, scored=False, note=no_microslip))
    return rows


# Test 6: the contact slides to the end only for x <= 0.55 (the elastic tangential displacement,
# released at the end of the contact, makes it stick when the remaining slip (1 - x) V_ct is
# small; tests/cpp/test_chung_ooi.cpp measured 3 % at x = 0.75, 11 % at 0.9). The digitized curve
# has three points there: x = 0.176, 0.352, 0.551 (all below T6_DIGITIZED_SLIDING).
T6_SLIDES_TO_THE_END = 0.55
T6_DIGITIZED_SLIDING = 0.56


def _test6(ctx):
    recs = _by_group(ctx, "t6")
    vals = [D.test6(r) for r in recs]
    rows = _normal_restitution(ctx, "t6", vals, "x", "x={:.3f}")
    src = f"{D.SOURCE} test 6, REFERENCES.md sec. 4: sliding for x < 1: beta = x - 1"
    for d in vals:
        if d["x"] >= 1.0:
            continue
        at = f"x={d['x']:.3f}"
        scored = d["x"] <= T6_SLIDES_TO_THE_END + 1e-9
        rows.append(_rel_row(ctx, f"test 6 sliding beta = x - 1 @ {at}", d["beta"], D.t6_beta(d["x"]), SLIDING_TOL,
                             SLIDING_ORIGIN, src, at, scored=scored,
                             note="" if scored else "not scored: 0.55 < x < 1, the compliant contact sticks "
                             "before it ends, the rigid-body form does not apply there"))
    stem = "test6_beta_vs_3p5mu1pe_vcn_over_vst"
    ref = D.load_blocks(stem + ".dat")["Al. alloy"]
    src_f = f"reference_data/chung_ooi_2011/{stem}.dat block 'Al. alloy'"
    rows.append(_l1_row(ctx, "test 6 beta vs digitized Al-alloy curve, sliding to the end (x < 0.56)", vals, "x",
                        "beta", [(x, y) for x, y in ref if x < T6_DIGITIZED_SLIDING], src_f, scored=True))
    rows.append(_l1_row(ctx, "test 6 beta vs digitized Al-alloy curve, x > 1", vals, "x", "beta",
                        [(x, y) for x, y in ref if x > 1.0], src_f, scored=False,
                        note="not scored: above the threshold the paper's curve belongs to a tangential "
                        "model with micro-slip, ours has none (tests/cpp/test_chung_ooi.cpp)"))
    return rows


def extra_checks(ctx):
    return _test3(ctx) + _test4(ctx) + _test5(ctx) + _test6(ctx)
