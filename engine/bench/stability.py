#!/usr/bin/python3
"""Stable time step per contact law, and the long-run drift of a steady sheared run.

    stability.py --out DIR [--quick] [--jobs N]      (or: run(out_dir, quick, jobs) from Python)

Writes DIR/stability.json and DIR/stability_energy_drift.{png,svg}. Drives the built `bagnold`
CLI ($BAGNOLD_BUILD/bin/bagnold, default build/). Full mode: ~4 minutes on 2 cores; --quick:
seconds (used by tests/python/test_stability.py).

1. Energy drift against dt/t_c. Elastic smooth spheres (e = 1, no friction) in a periodic box
   without shear (boundary = "periodic": no energy input, so the total energy is conserved by the
   physics and every change is the integrator's), N = 128 (quick 64) at nu = 0.3, d = rho_p = 1,
   initial rms speed 1. One run per normal law and time step:
     linear        k = 1e5                          t_c = pi sqrt(m_eff / k)
     walton_braun  K1 = K2 = 1e5 (restitution 1)    same t_c (elastic: loading = unloading)
     hertz         E = 7e6, Poisson 0.3             t_c of Hertz at the scene's speed 1
   (stiffnesses chosen for similar t_c ~ 5e-3 and overlaps ~ 0.5 % d). dt = t_c / steps_per_collision
   over a ladder reaching beyond the engine's safe limit t_c/5, with `run.allow_unsafe_dt = true`
   (the scene key that exists for this study only). Each run lasts 2000 t_c (quick 300 t_c).
   The energy: the elastic energy stored in contacts is not in the output, so the total energy is
   read from the samples (every half t_c) at which no two particles touch
   (contacts_per_particle == 0): there it is exactly the kinetic energy `ke_translational`
   (smooth spheres do not rotate). rel_drift = (mean over the contact-free samples of the last
   10 % of the run (at least the last 3) - that of the first 10 % (at least 3)) / the first; a
   run with fewer than 6 contact-free samples counts as unstable; rel_drift_per_time = rel_drift / the
   time between the two, also given per t_c.
   Rule: a time step is stable if the run completes (no health-check stop, exit 0) and
   |rel_drift| < 1e-3 over the run; the largest stable dt/t_c of a law is the largest ladder value
   at which it and every smaller one are stable. The margin is that over the default 1/50.
2. Long-run drift (full mode only): a steady sheared cell (e = 0.8, nu = 0.3, N = 125, linear,
   k* = 1e4, dt = t_c/50) run for 3250 strain units (1.01e7 steps, ~70 s with the 2026-12-13
   engine; sampled every 100 steps to keep the file small); the means of S, P and T* over the
   first and second half of the steady part (after strain 20) must agree within 3 combined
   standard errors. Errors: the engine's blocking rule (block_average.hpp: extrapolated from the
   last level with >= 4 blocks, dof = n_blocks - 1), through its exact Python mirror
   engine/bench/stderr_estimators.py; with 3-6 dof per half "3 combined standard errors" means k
   combined, k the Student-t factor at the confidence of 3 sigma with the Welch-Satterthwaite dof
   of the two halves (bagnold_pipeline.checks.k_factor), as the scorecard's verdicts.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
for _p in (str(Path(__file__).resolve().parent), str(ROOT / "engine" / "python")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import stderr_estimators  # noqa: E402  (engine/bench: the Python mirror of the engine's rule)
from bagnold_pipeline.checks import k_factor  # noqa: E402

DRIFT_Z = 3.0                             # long-run halves agree at the confidence of +-3 sigma
DEFAULT_DT_OVER_TC = 1.0 / 50.0           # run.steps_per_collision default (scene.hpp)
DRIFT_LIMIT = 1e-3                        # |relative energy drift| over one run
LAWS = {
    "linear": 'normal = "linear"\nstiffness = 1.0e5',
    "walton_braun": 'normal = "walton_braun"\nstiffness = 1.0e5',
    "hertz": 'normal = "hertz"\nyoungs_modulus = 7.0e6\npoisson_ratio = 0.3',
}
LADDER = [100, 50, 20, 10, 7, 5, 4, 3, 2.5, 2, 1.6, 1.3]   # steps per collision
QUICK_LADDER = [50, 5, 2, 1.3]


def bagnold_exe() -> Path:
    return Path(os.environ.get("BAGNOLD_BUILD", ROOT / "build")) / "bin" / "bagnold"


def elastic_scene(law: str, n: int, spc: float, run_tc: float, tc: float, seed: int = 7) -> str:
    every = max(1, round(spc / 2))  # a sample every half contact time
    return f"""[scene]
name = "stability {law} t_c/{spc:g}"
seed = {seed}
[particles]
count = {n}
diameter = 1.0
density = 1.0
solids_fraction = 0.3
velocity_fluctuation = 1.0
[box]
boundary = "periodic"
[contact]
{LAWS[law]}
restitution = 1.0
[run]
time = {run_tc * tc!r}
steps_per_collision = {spc!r}
allow_unsafe_dt = true
[measure]
every = {every}
"""


def run_cli(workdir: Path, scene: str, out_h5: bool = True) -> tuple[int, dict | None, str, float]:
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "scene.toml").write_text(scene)
    cmd = [str(bagnold_exe()), "run", "scene.toml", "--summary", "summary.json", "--threads", "1", "--quiet"]
    if out_h5:
        cmd += ["--out", "out.h5"]
    t0 = time.monotonic()
    r = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    wall = time.monotonic() - t0
    summary = None
    if (workdir / "summary.json").exists():
        summary = json.loads((workdir / "summary.json").read_text())
    if r.returncode not in (0, 3):  # 3: stopped by the health check, which is a result here
        raise RuntimeError(f"bagnold run failed (exit {r.returncode}) in {workdir}: {r.stderr.strip()[-1500:]}")
    return r.returncode, summary, r.stderr, wall


def contact_time(work: Path, law: str, n: int) -> float:
    """The t_c the engine uses for this scene (from a run of a few steps)."""
    rc, s, err, _ = run_cli(work / f"probe_{law}", elastic_scene(law, n, 50, 0.1, 1.0), out_h5=False)
    if rc != 0 or s is None:
        raise RuntimeError(f"probe run for {law} failed: {err}")
    return float(s["contact_time"])


def energy_drift(h5_path: Path) -> dict:
    """Relative change of the total energy between the first and the last tenth of the run, from
    the samples taken while no two particles touch (there the kinetic energy is the total)."""
    import h5py

    with h5py.File(h5_path, "r") as f:
        t = f["timeseries/time"][:]
        ke = f["timeseries/ke_translational"][:]
        free = f["timeseries/contacts_per_particle"][:] == 0.0
    out = {"n_samples": int(len(ke)), "n_contact_free": int(np.count_nonzero(free))}
    if not np.all(np.isfinite(ke)):
        return out | {"rel_drift": math.nan, "rel_drift_per_time": math.nan}
    idx = np.flatnonzero(free)
    if len(idx) < 6:
        return out | {"rel_drift": math.nan, "rel_drift_per_time": math.nan,
                      "note": "fewer than 6 contact-free samples: energy not measurable"}
    # the first / last tenth of the run, widened to at least 3 contact-free samples each
    span = t[-1] - t[0]
    first = idx[(t[idx] <= t[0] + 0.1 * span) | (np.arange(len(idx)) < 3)]
    last = idx[(t[idx] >= t[-1] - 0.1 * span) | (np.arange(len(idx)) >= len(idx) - 3)]
    e0, e1 = float(np.mean(ke[first])), float(np.mean(ke[last]))
    rel = (e1 - e0) / e0
    return out | {"rel_drift": rel, "rel_drift_per_time": rel / float(np.mean(t[last]) - np.mean(t[first]))}


def ladder_point(work: Path, law: str, n: int, spc: float, run_tc: float, tc: float) -> dict:
    d = work / f"{law}_{spc:g}"
    rc, s, err, wall = run_cli(d, elastic_scene(law, n, spc, run_tc, tc))
    row = {"law": law, "dt_over_tc": 1.0 / spc, "steps_per_collision": spc, "n_particles": n,
           "contact_time": tc, "run_time_over_tc": run_tc, "exit_code": rc, "wall_s": round(wall, 3)}
    if rc == 3:
        row.update(failure_kind=s.get("failure_kind") if s else None, failure=(s or {}).get("failure", err.strip()),
                   rel_drift=math.nan, rel_drift_per_time=math.nan, stable=False)
        return row
    drift = energy_drift(d / "out.h5")
    z = float(s["steady"]["contacts_per_particle"]["mean"])
    row.update(drift, rel_drift_per_tc=drift["rel_drift_per_time"] * tc,
               coordination=z, collisions_per_particle=z * run_tc,  # each contact lasts ~ t_c
               rel_drift_per_collision=drift["rel_drift"] / (z * run_tc) if z > 0 else math.nan,
               largest_overlap_ratio=s["health"]["largest_overlap_ratio"],
               stable=bool(abs(drift["rel_drift"]) < DRIFT_LIMIT))  # NaN: not stable
    return row


def largest_stable(rows: list[dict]) -> float | None:
    best = None
    for r in sorted(rows, key=lambda r: r["dt_over_tc"]):
        if not r["stable"]:
            break
        best = r["dt_over_tc"]
    return best


# ---------------------------------------------------------------------------------------------
# Long-run drift of a steady sheared run


def block_average(x) -> dict:
    """Mean, standard error and its dof of a correlated series by the engine's rule (module
    docstring, item 2). 16 samples at least: fewer leave no blocking level beyond the 4-block
    one, and the SE would be the naive one, blind to the correlation."""
    x = np.asarray(x, dtype=float)
    if len(x) < 16:
        raise ValueError(f"block_average needs at least 16 samples, got {len(x)}")
    r = stderr_estimators.engine_rule_full(x)
    return {"mean": float(np.mean(x)), "stderr": float(r["se"]), "dof": float(r["dof"]),
            "n_blocks": int(r["n_blocks"]), "plateau": bool(r["plateau"])}


def long_run(work: Path, strain: float = 3250.0, transient: float = 20.0) -> dict:
    scene = f"""[scene]
name = "stability long run"
seed = 11
[particles]
count = 125
diameter = 1.0
density = 1.0
solids_fraction = 0.3
[box]
boundary = "lees_edwards"
shear_rate = 1.0
[contact]
normal = "linear"
restitution = 0.8
k_star = 1.0e4
[run]
strain = {strain!r}
[measure]
every = 100
transient_strain = {transient!r}
"""
    import h5py

    d = work / "long_run"
    rc, s, err, wall = run_cli(d, scene)
    out = {"strain": strain, "transient_strain": transient, "n_particles": 125, "nu": 0.3, "e": 0.8,
           "k_star": 1.0e4, "exit_code": rc, "steps": (s or {}).get("steps"), "wall_s": round(wall, 2),
           "rule": ("|mean(second half) - mean(first half)| < k sqrt(se1^2 + se2^2), k the Student-t factor "
                    "at the confidence of 3 sigma (Welch-Satterthwaite dof of the halves); errors by the "
                    "engine's blocking rule")}
    if rc != 0:
        out.update(ok=False, failure=(s or {}).get("failure", err))
        return out
    with h5py.File(d / "out.h5", "r") as f:
        ts = {k: f[f"timeseries/{k}"][:] for k in ("strain", "p_xy", "p_xx", "p_yy", "p_zz", "T_xx", "T_yy", "T_zz")}
    keep = ts["strain"] >= transient
    series = {"S": -ts["p_xy"][keep], "P": (ts["p_xx"] + ts["p_yy"] + ts["p_zz"])[keep] / 3.0,
              "T_star": (ts["T_xx"] + ts["T_yy"] + ts["T_zz"])[keep] / 3.0}
    out["quantities"] = {}
    ok = True
    for name, x in series.items():
        h = len(x) // 2
        a, b = block_average(x[:h]), block_average(x[h:2 * h])
        z = (b["mean"] - a["mean"]) / math.hypot(a["stderr"], b["stderr"])
        k = k_factor(DRIFT_Z, (a["stderr"], a["dof"]), (b["stderr"], b["dof"]))
        out["quantities"][name] = {"first_half": a, "second_half": b, "z": z, "k": k, "ok": bool(abs(z) < k)}
        ok &= abs(z) < k
    out["ok"] = bool(ok)
    return out


# ---------------------------------------------------------------------------------------------


def plot(rows: list[dict], stable: dict, out_dir: Path) -> list[Path]:
    sys.path.insert(0, str(ROOT / "engine" / "python"))
    from bagnold_pipeline.plotting import plt, save_figure

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    names = {"walton_braun": "walton_braun, K2 = K1 (= linear)"}
    for k, (law, marker) in enumerate(zip(LAWS, "osD")):
        rs = sorted((r for r in rows if r["law"] == law), key=lambda r: r["dt_over_tc"])
        ok = [r for r in rs if math.isfinite(r.get("rel_drift", math.nan))]
        name = names.get(law, law)
        line, = ax.plot([r["dt_over_tc"] for r in ok], [max(abs(r["rel_drift"]), 1e-9) for r in ok],
                        marker=marker, ms=7 - 2 * k, label=f"{name} (stable to {stable[law]:.3g})" if stable[law] else name)
        stopped = [r for r in rs if r["exit_code"] == 3]
        if stopped:  # stopped runs have no drift: drawn as x at an arbitrary height, one per law
            ax.plot([r["dt_over_tc"] for r in stopped], [3.0 ** k] * len(stopped), marker="x", ls="none",
                    color=line.get_color(), ms=9)
    ax.axhline(DRIFT_LIMIT, color="k", ls="--", lw=0.8, label=f"stability rule |drift| < {DRIFT_LIMIT:g}")
    ax.axvline(DEFAULT_DT_OVER_TC, color="grey", ls=":", lw=1.0, label="default dt = t_c/50")
    ax.axvline(0.2, color="grey", ls="-.", lw=0.8, label="engine's safe limit t_c/5")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("dt / t_c")
    ax.set_ylabel(f"|relative energy drift| over the run ({rows[0]['run_time_over_tc']:g} t_c)")
    ax.set_title("Elastic smooth spheres, periodic box, nu = 0.3 (x: stopped by the health check)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out_dir, "stability_energy_drift")


def run(out_dir: Path, quick: bool = False, jobs: int = 2, work: Path | None = None) -> dict:
    """Run the study and write out_dir/stability.json and the figure; returns the JSON document."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n, run_tc, ladder = (64, 300.0, QUICK_LADDER) if quick else (128, 2000.0, LADDER)
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="bagnold_stability_") as tmp:
        work = Path(work) if work else Path(tmp)
        tcs = {law: contact_time(work, law, n) for law in LAWS}
        with cf.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            long_fut = None if quick else pool.submit(long_run, work)
            futs = [pool.submit(ladder_point, work, law, n, spc, run_tc, tcs[law]) for law in LAWS for spc in ladder]
            rows = [f.result() for f in futs]
            long = long_fut.result() if long_fut else None
    stable = {law: largest_stable([r for r in rows if r["law"] == law]) for law in LAWS}
    margins = {law: (v / DEFAULT_DT_OVER_TC if v else None) for law, v in stable.items()}
    doc = {
        "stable_dt_over_tc": stable,
        "default_dt_over_tc": DEFAULT_DT_OVER_TC,
        "margin": min((m for m in margins.values() if m), default=None),
        "margin_by_law": margins,
        "rule": (f"stable: the run completes (no health-check stop) and |relative kinetic-energy drift| < "
                 f"{DRIFT_LIMIT:g} over {run_tc:g} t_c; largest stable = largest ladder dt/t_c with every "
                 f"smaller one stable; margin = largest stable / default"),
        "setup": {"n_particles": n, "solids_fraction": 0.3, "restitution": 1.0, "boundary": "periodic (no shear)",
                  "initial_rms_speed": 1.0, "laws": LAWS, "contact_time": tcs, "run_time_over_tc": run_tc,
                  "ladder_steps_per_collision": ladder, "quick": quick,
                  "note_hertz": "t_c of Hertz is taken at the scene's rms speed 1; faster collisions are "
                                "shorter (t_c ~ v^-1/5), so their own dt/t_c is larger"},
        "rows": rows,
        "long_run": long,
        "wall_s": round(time.monotonic() - t0, 1),
    }
    (out_dir / "stability.json").write_text(json.dumps(doc, indent=2, allow_nan=True) + "\n")
    plot(rows, stable, out_dir)
    return doc


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "performance")
    ap.add_argument("--quick", action="store_true", help="a few seconds: 64 particles, 4 time steps, no long run")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once (1 thread each)")
    ap.add_argument("--work", type=Path, default=None, help="keep the run directories here")
    args = ap.parse_args(argv)
    doc = run(args.out, args.quick, args.jobs, args.work)
    print(json.dumps({k: doc[k] for k in ("stable_dt_over_tc", "default_dt_over_tc", "margin", "wall_s")}))
    for r in doc["rows"]:
        print(f"{r['law']:13s} dt/t_c = {r['dt_over_tc']:.4f}  exit {r['exit_code']}  "
              f"drift {r.get('rel_drift', float('nan')):+.2e}  stable {r['stable']}  {r['wall_s']:.1f} s")
    if doc["long_run"]:
        print("long run:", json.dumps({k: v.get("z") for k, v in doc["long_run"].get("quantities", {}).items()}),
              "ok" if doc["long_run"]["ok"] else "DRIFT")
    return 0


if __name__ == "__main__":
    sys.exit(main())
