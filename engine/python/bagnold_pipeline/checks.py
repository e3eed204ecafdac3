"""The generic check kinds (documented in experiments/README.md).

Every comparison accounts for the statistical error: a measured value carries the block-averaged
stderr from the engine, and differences are tested against k combined stderrs. k is z (default 2)
for an exactly known stderr; the engine's stderr has few effective degrees of freedom (summary key
"dof", 3-6 for our runs: engine/include/bagnold/stats/block_average.hpp), so k is the Student-t
quantile with that many dof at the same two-sided probability as +-z sigma (Welch-Satterthwaite
dof for a combined stderr). Summaries without "dof" keep k = z.
Each kind returns scorecard rows; a check never silently evaluates nothing.
"""
from __future__ import annotations

import math
from collections import defaultdict
from typing import Any, Callable

import numpy as np

from . import profile_check
from .config import Experiment
from .engine import TheoryError
from .records import MissingQuantity, Record, finite
from .stats import K_RULE, combined_dof, k_factor  # noqa: F401 (experiments import them from here)
from .sweep import matches, same

TheoryFn = Callable[[dict, str, float, float], float]  # (spec, quantity, e, nu) -> value

def verdict_of(passed: bool | None, skipped: bool = False) -> str:
    """The verdict a row gets from `passed` unless it states its own: pass, fail, report
    (recorded, never scored) or skipped (not evaluated in this profile)."""
    if skipped:
        return "skipped"
    return {True: "pass", False: "fail", None: "report"}[passed]


def make_row(exp: str, check: str, *, value=None, stderr=None, reference=None, reference_stderr=None,
             reference_source="", tolerance=None, tolerance_origin="", passed=None, note="",
             deviation=None, kind="", group=None, at="", skipped=False, claim="", category=None,
             category_reason="", verdict=None, n_seeds=1, dof=None) -> dict[str, Any]:
    """One scorecard line. `group` is the check's declared name (a check gives one line per point
    or pair, `check` = "<group> @ <at>"); `skipped` marks a check not evaluated in this profile.

    `category` says what the line tests (config.CATEGORIES; the runner refuses a checks.py row
    without one), `verdict` defaults to the one `passed` implies (verdict_of), `n_seeds` is the
    number of independent replicas (seeds) behind the value (1: a single run), `dof` the
    effective degrees of freedom of the value's stderr (None: exact, or not known)."""
    return {"experiment": exp, "check": check, "group": group or check, "at": at, "kind": kind,
            "skipped": skipped, "claim": claim, "category": category,
            "category_reason": category_reason,
            "verdict": verdict or verdict_of(passed, skipped), "value": value, "stderr": stderr,
            "dof": None if dof is None else float(dof), "n_seeds": n_seeds,
            "reference": reference, "reference_stderr": reference_stderr,
            "reference_source": reference_source, "tolerance": tolerance,
            "tolerance_origin": tolerance_origin, "deviation": deviation, "passed": passed,
            "note": note}


def n_seeds(recs: list[Record]) -> int:
    """Independent replicas behind a value computed from `recs`: the smallest number of points that
    differ only in `scene.seed` (1 for a single run, or for points that differ in anything else)."""
    groups: dict[tuple, int] = defaultdict(int)
    for i, r in enumerate(recs):
        flat = getattr(r.point, "flat", None)
        key = (i,) if flat is None else tuple(sorted((k, repr(v)) for k, v in flat.items() if k != "scene.seed"))
        groups[key] += 1
    return min(groups.values()) if groups else 1


class _Ctx:
    def __init__(self, exp: Experiment, check: dict, theory: TheoryFn):
        self.exp, self.c, self.theory = exp, check, theory
        self.report_only = bool(check.get("report_only", False))
        self.z = check["z"]
        self.tol = check["tolerance"]

    def k(self, *errors: tuple[float, float | None]) -> float:
        return k_factor(self.z, *errors)

    def verdict(self, ok: bool) -> bool | None:
        return None if self.report_only else bool(ok)

    def row(self, suffix: str, rule: str, **kw) -> dict[str, Any]:
        c = self.c
        origin = f"{c['tolerance_origin']} | rule: {rule}"
        if self.report_only:
            origin += " | report only: recorded, not scored"
        src = kw.pop("reference_source", "")
        if c.get("source"):
            src = f"{src}; claim: {c['source']}" if src else f"claim: {c['source']}"
        name = c["name"] + (f" @ {suffix}" if suffix else "")
        return make_row(self.exp.name, name, kind=c["kind"], tolerance=self.tol, group=c["name"], at=suffix,
                        claim=c.get("source", ""), category=c.get("category"),
                        category_reason=c.get("category_reason", ""),
                        tolerance_origin=origin, reference_source=src, **kw)

    def failed(self, suffix: str, note: str) -> dict[str, Any]:
        return self.row(suffix, "n/a", passed=self.verdict(False), note=note)

    def theory_source(self, spec: dict) -> str:
        ref = self.exp.references.get(spec["model"], {})
        g0 = f", g0 = {spec['g0']}" if spec.get("g0") else ""
        cite = f": {ref['citation']}" if ref else ""
        return f"bagnold theory {spec['model']}{g0}{cite}"

    def theory_value(self, spec: dict, quantity: str, rec: Record) -> float:
        # the scene keys of the model's (e, nu) are declared by the experiment (config.THEORY_INPUTS)
        e_key, nu_key = self.exp.theory_inputs["e"], self.exp.theory_inputs["nu"]
        e, nu = rec.point.get(e_key), rec.point.get(nu_key)
        if not finite(e, nu):
            raise TheoryError(f"point {rec.id} has no numeric {e_key} / {nu_key}")
        return self.theory(spec, quantity, float(e), float(nu))


def _partition(recs: list[Record], vary: str, ignore: list[str]) -> dict[tuple, list[Record]]:
    """Group points that differ only in `vary` (and in the keys the check says to ignore, and in
    keys zipped with `vary` in the point's sweep group, which vary with it by construction)."""
    parts: dict[tuple, list[Record]] = defaultdict(list)
    for r in recs:
        skip = {vary, *ignore, *(r.point.zipped if vary in r.point.zipped else ())}
        key = tuple(sorted((k, repr(v)) for k, v in r.point.flat.items() if k not in skip))
        parts[key].append(r)
    return parts


def _num(v) -> float:
    return float(v)


# --- kinds ------------------------------------------------------------------------------------

def theory_deviation(cx: _Ctx, recs: list[Record]) -> list[dict]:
    spec, q = cx.c["theory"], cx.c["quantity"]
    rule = f"|value - reference| <= {cx.tol:g}*|reference| + k*stderr, z = {cx.z:g}; {K_RULE}"
    rows = []
    for r in recs:
        if not r.ok:
            rows.append(cx.failed(r.id, "point did not run"))
            continue
        try:
            v, s = r.value(q)
            ref = cx.theory_value(spec, q, r)
        except (MissingQuantity, TheoryError) as exc:
            rows.append(cx.failed(r.id, str(exc)))
            continue
        if not finite(v, s, ref) or ref == 0:
            rows.append(cx.failed(r.id, f"non-finite value {v}, stderr {s} or reference {ref}"))
            continue
        dev = (v - ref) / ref
        dof = r.dof(q)
        k = cx.k((s, dof))
        ok = abs(v - ref) <= cx.tol * abs(ref) + k * s
        note = f"deviation {dev:+.1%} (stderr {s / abs(ref):.1%}; k = {k:.2f}" + (
            f", dof {dof:.0f})" if dof else ")")
        if not r.plateau(q):
            # plateau = false: the extrapolated SE^2 is > 2x that of the 8-15-block level
            # (stats/block_average.hpp), a weak hint that the run is short for its correlation time
            note += "; stderr extrapolation > 2x the blocked variance (no plateau)"
        rows.append(cx.row(r.id, rule, value=v, stderr=s, reference=ref, deviation=dev, dof=dof,
                           n_seeds=n_seeds([r]), reference_source=cx.theory_source(spec),
                           passed=cx.verdict(ok), note=note))
    return rows


def minimum_location(cx: _Ctx, recs: list[Record]) -> list[dict]:
    c, q, xk = cx.c, cx.c["quantity"], cx.c["x"]
    lo, hi = (float(b) for b in c["range"])
    rule = (f"minimum interior to the sampled {xk} values, both ends above it by > k combined "
            f"stderr, and the refined location in [{lo:g}, {hi:g}] +- k*stderr, z = {cx.z:g}; {K_RULE}")
    rows = []
    for part in _partition(recs, xk, c.get("ignore", [])).values():
        part.sort(key=lambda r: _num(r.point.get(xk)))
        label = ",".join(sorted({r.point.group for r in part}))
        bad = [r.id for r in part if not r.ok]
        if bad:
            rows.append(cx.failed(label, f"points did not run: {bad}"))
            continue
        if len(part) < 3:
            rows.append(cx.failed(label, f"a minimum needs >= 3 points along {xk}, got {len(part)}"))
            continue
        try:
            vals = [r.value(q) for r in part]
        except MissingQuantity as exc:
            rows.append(cx.failed(label, str(exc)))
            continue
        x = np.array([_num(r.point.get(xk)) for r in part])
        y = np.array([v for v, _ in vals])
        s = np.array([e for _, e in vals])
        d = [r.dof(q) for r in part]
        if not (np.all(np.isfinite(y)) and np.all(y > 0) and np.all(np.isfinite(s))):
            rows.append(cx.failed(label, f"non-finite or non-positive {q}: {y.tolist()}"))
            continue
        i = int(np.argmin(y))
        interior = 0 < i < len(x) - 1
        margin_lo = (y[0] - y[i]) / math.hypot(s[0], s[i]) if s[0] + s[i] > 0 else math.inf
        margin_hi = (y[-1] - y[i]) / math.hypot(s[-1], s[i]) if s[-1] + s[i] > 0 else math.inf
        if interior:
            xm, xs = _vertex(x[i - 1:i + 2], y[i - 1:i + 2], s[i - 1:i + 2])
        else:
            xm, xs = float(x[i]), 0.0
        k_lo, k_hi = cx.k((s[0], d[0]), (s[i], d[i])), cx.k((s[-1], d[-1]), (s[i], d[i]))
        # the vertex is resampled from the three points around the minimum: their combined dof
        k_x = cx.k(*zip(s[i - 1:i + 2], d[i - 1:i + 2])) if interior else cx.z
        ok = (interior and margin_lo > k_lo and margin_hi > k_hi
              and lo - k_x * xs <= xm <= hi + k_x * xs)
        note = (f"lowest sampled {q} at {xk}={x[i]:g}; ends above it by {margin_lo:.1f} and "
                f"{margin_hi:.1f} combined stderr (k = {k_lo:.2f}, {k_hi:.2f})"
                + ("" if interior else "; minimum at an end"))
        rows.append(cx.row(label, rule, value=xm, stderr=xs, reference=[lo, hi],
                           dof=combined_dof(*zip(s[i - 1:i + 2], d[i - 1:i + 2])) if interior else None,
                           n_seeds=n_seeds(part),
                           reference_source="range stated by the claim", passed=cx.verdict(ok),
                           note=note))
    if not rows:
        rows.append(cx.failed("", "no points selected"))
    return rows


def _vertex(x: np.ndarray, y: np.ndarray, s: np.ndarray, draws: int = 400) -> tuple[float, float]:
    """Vertex of the parabola through three points in (x, ln y), and its spread when the y values
    are resampled within their stderr (fixed seed: the same inputs give the same scorecard)."""
    def vert(yy):
        a, b, _ = np.polyfit(x, np.log(yy), 2)
        return float(np.clip(-b / (2 * a), x[0], x[-1])) if a > 0 else float(x[np.argmin(yy)])
    xm = vert(y)
    rng = np.random.default_rng(12345)
    samples = [vert(np.maximum(y + rng.standard_normal(3) * s, 1e-300)) for _ in range(draws)]
    return xm, float(np.std(samples))


def _ordered(cx: _Ctx, a, sa, b, sb, sign: float, da=None, db=None) -> bool:
    return sign * (a - b) > cx.tol * abs(b) + cx.k((sa, da), (sb, db)) * math.hypot(sa, sb)


def monotonic(cx: _Ctx, recs: list[Record]) -> list[dict]:
    c, q, over = cx.c, cx.c["quantity"], cx.c["over"]
    sign = 1.0 if c["direction"] == "increasing" else -1.0
    spec = c.get("theory")
    what = f"|{q}/{spec['model']} - 1|" if spec else q
    rule = (f"{what} {c['direction']} in {over}: sign*(value - reference) > {cx.tol:g}*|reference| "
            f"+ k*combined stderr (value at the higher {over}, reference at the lower), z = {cx.z:g}; "
            f"{K_RULE}")

    def measure(r: Record) -> tuple[float, float, float | None]:
        v, s = r.value(q)
        if spec:
            ref = cx.theory_value(spec, q, r)
            return abs(v / ref - 1.0), s / abs(ref), r.dof(q)
        return v, s, r.dof(q)

    rows = []
    bad = [r.id for r in recs if not r.ok]
    for b in bad:
        rows.append(cx.failed(b, "point did not run"))
    good = [r for r in recs if r.ok]
    src = "simulation (lower " + over + ")" + (f"; deviation from {cx.theory_source(spec)}" if spec else "")
    if c.get("aggregate", "none") == "mean":
        parts = _partition(good, over, c.get("ignore", []))
        levels: dict[float, dict[tuple, Record]] = defaultdict(dict)
        for key, part in parts.items():
            for r in part:
                levels[_num(r.point.get(over))][key] = r
        common = set.intersection(*(set(d) for d in levels.values())) if levels else set()
        xs = sorted(levels)
        if len(xs) < 2 or not common:
            rows.append(cx.failed("", f"needs >= 2 values of {over} with matching points, got {xs}"))
            return rows
        try:
            agg = {}
            for x in xs:
                ms = [measure(levels[x][k]) for k in sorted(common)]  # fixed order: same sums, same bits
                se = math.sqrt(sum(e * e for _, e, _ in ms)) / len(ms)
                # dof of the mean's stderr: Welch-Satterthwaite over the points (None if exact)
                dof = combined_dof(*((e, dd) for _, e, dd in ms))
                agg[x] = (float(np.mean([m for m, _, _ in ms])), se, dof)
        except (MissingQuantity, TheoryError) as exc:
            rows.append(cx.failed("", str(exc)))
            return rows
        for x0, x1 in zip(xs, xs[1:]):
            (b, sb, db), (a, sa, da) = agg[x0], agg[x1]
            rows.append(cx.row(f"{over}={x1:g} vs {x0:g} (mean over {len(common)} points)", rule,
                               value=a, stderr=sa, reference=b, reference_stderr=sb, dof=da,
                               n_seeds=n_seeds([levels[x1][k] for k in common]),
                               reference_source=src,
                               passed=cx.verdict(_ordered(cx, a, sa, b, sb, sign, da, db))))
        return rows
    for part in _partition(good, over, c.get("ignore", [])).values():
        part.sort(key=lambda r: _num(r.point.get(over)))
        for r0, r1 in zip(part, part[1:]):
            try:
                (b, sb, db), (a, sa, da) = measure(r0), measure(r1)
            except (MissingQuantity, TheoryError) as exc:
                rows.append(cx.failed(r1.id, str(exc)))
                continue
            rows.append(cx.row(f"{r1.id} vs {over}={_num(r0.point.get(over)):g}", rule, value=a,
                               stderr=sa, reference=b, reference_stderr=sb, dof=da, n_seeds=n_seeds([r1]),
                               reference_source=f"{src}: {r0.id}",
                               passed=cx.verdict(_ordered(cx, a, sa, b, sb, sign, da, db))))
    if not rows:
        rows.append(cx.failed("", f"no two selected points differ only in {over}"))
    return rows


def greater_than(cx: _Ctx, recs: list[Record]) -> list[dict]:
    c = cx.c
    ga, le = c["greater"], c["lesser"]
    rule = (f"{ga} - {le} > {cx.tol:g}*|{le}| + k*combined stderr "
            f"(stderrs combined in quadrature, as if independent), z = {cx.z:g}; {K_RULE}")
    rows = []
    for r in recs:
        if not r.ok:
            rows.append(cx.failed(r.id, "point did not run"))
            continue
        try:
            (a, sa), (b, sb) = r.value(ga), r.value(le)
        except MissingQuantity as exc:
            rows.append(cx.failed(r.id, str(exc)))
            continue
        rows.append(cx.row(r.id, rule, value=a, stderr=sa, reference=b, reference_stderr=sb,
                           dof=r.dof(ga), n_seeds=n_seeds([r]),
                           reference_source=f"simulation: {le} at the same point",
                           passed=cx.verdict(_ordered(cx, a, sa, b, sb, 1.0, r.dof(ga), r.dof(le))),
                           note=f"{ga}/{le} = {a / b:.3g}" if b else ""))
    return rows


def agreement(cx: _Ctx, recs: list[Record]) -> list[dict]:
    c, q, vary = cx.c, cx.c["quantity"], cx.c["vary"]
    rule = f"|value - reference| <= {cx.tol:g}*|reference| + k*combined stderr, z = {cx.z:g}; {K_RULE}"
    rows = []
    for part in _partition(recs, vary, c.get("ignore", [])).values():
        tests = [r for r in part if same(r.point.get(vary), c["value"])]
        refs = [r for r in part if same(r.point.get(vary), c["reference_value"])]
        for t in tests:
            if len(refs) != 1:
                rows.append(cx.failed(t.id, f"expected exactly one reference point with {vary} = "
                                      f"{c['reference_value']!r} and otherwise the same scene, found "
                                      f"{[r.id for r in refs]}"))
                continue
            ref = refs[0]
            if not (t.ok and ref.ok):
                rows.append(cx.failed(t.id, f"point did not run: {[x.id for x in (t, ref) if not x.ok]}"))
                continue
            try:
                (a, sa), (b, sb) = t.value(q), ref.value(q)
            except MissingQuantity as exc:
                rows.append(cx.failed(t.id, str(exc)))
                continue
            k = cx.k((sa, t.dof(q)), (sb, ref.dof(q)))
            ok = abs(a - b) <= cx.tol * abs(b) + k * math.hypot(sa, sb)
            dev = (a - b) / b if b else None
            rows.append(cx.row(t.id, rule, value=a, stderr=sa, reference=b, reference_stderr=sb,
                               dof=t.dof(q), n_seeds=n_seeds([t]),
                               reference_source=f"simulation: {ref.id}", deviation=dev,
                               passed=cx.verdict(ok),
                               note=(f"difference {dev:+.1%}, {abs(a - b) / math.hypot(sa, sb):.1f} "
                                     f"combined stderr (k = {k:.2f})" if dev is not None and sa + sb > 0
                                     else "")))
    if not rows:
        rows.append(cx.failed("", f"no point with {vary} = {c['value']!r} selected"))
    return rows


KINDS = {"theory_deviation": theory_deviation, "minimum_location": minimum_location,
         "monotonic": monotonic, "greater_than": greater_than, "agreement": agreement,
         "profile": profile_check.profile}


def evaluate(exp: Experiment, profile: str, records: list[Record], theory: TheoryFn) -> list[dict]:
    rows: list[dict] = []
    for c in exp.checks:
        cx = _Ctx(exp, c, theory)
        if c.get("profiles") and profile not in c["profiles"]:
            rows.append(cx.row("", "n/a", passed=None, skipped=True,
                               note=f"not evaluated in profile {profile!r} (runs in {c['profiles']})"))
            continue
        sel = [r for r in records if matches(r.point, c["where"], c.get("groups"))]
        if not sel:
            rows.append(cx.failed("", f"no sweep point of profile {profile!r} matches this check's "
                                  f"where/groups"))
            continue
        axis = c.get("x") or c.get("over") or c.get("vary")
        bad = [r.id for r in sel if axis and not finite(r.point.get(axis))]
        if bad:
            rows.append(cx.failed("", f"{axis!r} is not a number in the scene of {bad[:3]}"
                                  f"{' ...' if len(bad) > 3 else ''}"))
            continue
        rows.extend(KINDS[c["kind"]](cx, sel))
    return rows
