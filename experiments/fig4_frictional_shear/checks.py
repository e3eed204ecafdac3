"""Fig. 4 checks the generic kinds cannot express:

- measured stresses (Savage & Sayed 1984, Campbell 1986) from reference_data/ when supplied
  (refdata.py); until then one unscored row per data set says "reference data not available";
- the rotational temperature T_rot* of every frictional point (reported), and that smooth spheres
  do not spin up (T_rot* = 0) while frictional ones do;
- the stress asymmetry p_xy - p_yx: friction makes it non-zero at every instant, but in a steady
  homogeneous state its mean must vanish, because the antisymmetric part of the contact stress is
  minus the total torque on the particles per volume, whose time average is d<I w>/dt = 0. Scored:
  mean consistent with 0 (2 stderr); reported: its rms over the steady part of the run (from the
  time series in the point's out.h5), which shows the asymmetry friction brings.

"2 stderr" means k stderr with the shared Student-t factor of bagnold_pipeline.checks (k_factor at
the confidence of z = 2, with the dof the engine summary gives each stderr).
"""
import importlib.util
import math
import pathlib

import numpy as np

from bagnold_pipeline.checks import K_RULE, k_factor
from bagnold_pipeline.records import MissingOutput

Z = 2.0

_spec = importlib.util.spec_from_file_location("fig4_refdata", pathlib.Path(__file__).with_name("refdata.py"))
refdata = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(refdata)

NU = "particles.solids_fraction"
MU = "contact.friction"

# The measured stresses test the paper's statement that the simulated stresses 'agree with
# laboratory measurements where such data are available' (abstract; Fig. 4). The rotation and
# asymmetry rows hold by construction of the contact mechanics (invariants).
MEASURED_CATEGORY = "paper_claim"
MEASURED_REASON = ("the abstract's 'stresses calculated ... agree with laboratory measurements where "
                   "such data are available' and Fig. 4's comparison with these measurements")


def asymmetry_rms(ctx, rec):
    """rms of (p_xy - p_yx) over the steady part, over |mean p_xy|; None if the series is not there."""
    try:
        import h5py
    except ImportError:
        return None
    try:
        path = rec.output_path()
    except MissingOutput:
        return None
    with h5py.File(path, "r") as h:
        ts = h["timeseries"]
        strain = ts["strain"][:]
        keep = strain >= float(rec.point.get("measure.transient_strain") or 0.0)
        a = ts["p_xy"][:][keep] - ts["p_yx"][:][keep]
        pxy = ts["p_xy"][:][keep]
    if not len(a):
        return None
    return float(np.sqrt(np.mean(a * a)) / abs(np.mean(pxy)))


def _interp_log(x, xs, ys, ss, ds):
    """log-linear interpolation of a simulated curve (and its stderr, relatively, added linearly:
    conservative) at x; returns (y, stderr, dof), dof the smaller of the two points' (None if both
    are exact): the linear sum is not a variance sum, so no Welch-Satterthwaite, the noisier end
    bounds it."""
    for (x0, y0, s0, d0), (x1, y1, s1, d1) in zip(zip(xs, ys, ss, ds), list(zip(xs, ys, ss, ds))[1:]):
        if x0 <= x <= x1:
            t = (x - x0) / (x1 - x0)
            y = math.exp((1 - t) * math.log(y0) + t * math.log(y1))
            dofs = [d for d in (d0, d1) if d]
            return y, y * ((1 - t) * s0 / y0 + t * s1 / y1), (min(dofs) if dofs else None)
    return None


def _measured(ctx):
    rows = []
    mus = sorted({float(r.point.get(MU)) for r in ctx.records if r.ok})
    for name, paper in refdata.DATASETS.items():
        check = f"measured S: {paper}"
        try:
            doc = refdata.load(ctx.experiment.directory, name)
        except (ValueError, OSError, KeyError) as exc:
            rows.append(ctx.make_row(check, group=check, kind="reference_data", passed=False,
                                     category=MEASURED_CATEGORY, category_reason=MEASURED_REASON,
                                     tolerance_origin="reference_data/README.md metadata", note=str(exc)))
            continue
        if not doc["available"]:
            rows.append(ctx.make_row(check, group=check, kind="reference_data", passed=None,
                                     category=MEASURED_CATEGORY, category_reason=MEASURED_REASON,
                                     tolerance_origin="no tolerance: nothing to compare with",
                                     reference_source=paper, note=doc["why"]))
            continue
        for s in doc["series"]:
            mu = float(s["friction"]) if s["friction"] is not None else (mus[-1] if mus else None)
            recs = sorted((r for r in ctx.records if r.ok and mu is not None and abs(float(r.point.get(MU)) - mu) < 1e-9),
                          key=lambda r: float(r.point.get(NU)))
            xs = [float(r.point.get(NU)) for r in recs]
            ys = [r.value("S")[0] for r in recs]
            ss = [r.value("S")[1] for r in recs]
            ds = [r.dof("S") for r in recs]
            for nu, ref in zip(s["nu"], s["S"]):
                at = f"{s['file']} nu={nu:g}"
                sim = _interp_log(nu, xs, ys, ss, ds)
                if sim is None:
                    rows.append(ctx.make_row(f"{check} @ {at}", group=check, at=at, kind="reference_data",
                                             category=MEASURED_CATEGORY, category_reason=MEASURED_REASON,
                                             passed=None, tolerance_origin="outside the simulated nu range",
                                             reference=ref, note="not scored: nu outside the simulated range"))
                    continue
                v, sv, dv = sim
                k = k_factor(Z, (sv, dv))
                ok = abs(v - ref) <= s["tolerance"] * abs(ref) + k * sv
                rows.append(ctx.make_row(
                    f"{check} @ {at}", group=check, at=at, kind="reference_data", value=v, stderr=sv,
                    category=MEASURED_CATEGORY, category_reason=MEASURED_REASON, dof=dv,
                    reference=ref, reference_source=f"{paper}: {s['source']}", tolerance=s["tolerance"],
                    tolerance_origin=f"metadata.toml of reference_data/{name} (uncertainty: {s['uncertainty']}) + k stderr, z = {Z:g}; {K_RULE}",
                    deviation=(v - ref) / ref, passed=bool(ok), note=f"simulation mu = {mu:g}, interpolated in nu; k = {k:.2f}"))
    return rows


def extra_checks(ctx):
    rows = _measured(ctx)
    for r in sorted((r for r in ctx.records if r.ok), key=lambda r: (r.point.get(MU), r.point.get(NU))):
        mu = float(r.point.get(MU))
        tr, str_ = r.value("T_rot_star")
        k_rot = k_factor(Z, (str_, r.dof("T_rot_star")))
        t, _ = r.value("T_star")
        if mu > 0:
            name = "rotational temperature T_rot* (frictional spheres)"
            rows.append(ctx.make_row(f"{name} @ {r.id}", group=name, at=r.id, kind="checks.py",
                                     category="invariant", dof=r.dof("T_rot_star"),
                                     category_reason="by construction: a tangential contact force exerts a torque",
                                     value=tr, stderr=str_, passed=bool(tr > k_rot * str_ and tr > 0.0),
                                     tolerance_origin=("friction couples rotation to translation: T_rot* must be "
                                                       f"significantly > 0 | rule: T_rot* > k stderr, z = {Z:g}; {K_RULE}"),
                                     claim="Walton 1988 Fig. 4: 'inelastic frictional spheres (i.e., including particle rotations)'",
                                     note=f"T_rot*/T* = {tr / t:.3f} (translational T* = {t:.4g}); k = {k_rot:.2f}"))
        else:
            name = "smooth spheres do not rotate (T_rot* = 0)"
            rows.append(ctx.make_row(f"{name} @ {r.id}", group=name, at=r.id, kind="checks.py",
                                     category="invariant", dof=r.dof("T_rot_star"),
                                     value=tr, stderr=str_, reference=0.0, passed=bool(abs(tr) <= 1e-12),
                                     tolerance_origin="no tangential force, no torque: exactly 0 (1e-12 for rounding)"))
        a, sa = r.value("S_asymmetry")
        s, _ = r.value("S")
        rms = asymmetry_rms(ctx, r)
        name = "mean stress asymmetry vanishes in steady state"
        tol_abs = 1e-12 * abs(s)
        k = k_factor(Z, (sa, r.dof("S_asymmetry")))
        rows.append(ctx.make_row(
            f"{name} @ {r.id}", group=name, at=r.id, kind="checks.py", value=a, stderr=sa, reference=0.0,
            category="invariant", dof=r.dof("S_asymmetry"),
            reference_source="angular-momentum balance: <p_xy - p_yx> = -<total torque>/V = 0 in steady state",
            passed=bool(abs(a) <= k * sa + tol_abs),
            tolerance_origin=("exact balance; 1e-12 S for rounding when mu = 0 | rule: |mean| <= k stderr "
                              f"+ 1e-12 S, z = {Z:g}; {K_RULE}"),
            note=(f"(p_xy - p_yx)/p_xy: mean {a / s:+.4f} ({abs(a) / sa if sa > 0 else 0:.1f} stderr, "
                  f"k = {k:.2f}), rms over the steady run "
                  + (f"{rms:.3f}" if rms is not None else "n/a (no time series)"))))
        if mu > 0 and rms is not None:
            name = "friction brings instantaneous stress asymmetry"
            rows.append(ctx.make_row(f"{name} @ {r.id}", group=name, at=r.id, kind="checks.py", value=rms,
                                     category="invariant",
                                     category_reason=("the paper's 'if tangential friction forces are acting, "
                                                      "then non-symmetric terms exist' holds by construction "
                                                      "of the stress sum; report only"),
                                     passed=None, tolerance_origin="reported: rms(p_xy - p_yx)/|<p_xy>| over the steady part",
                                     note="report only"))
    return rows
