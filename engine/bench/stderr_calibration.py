#!/usr/bin/env python3
"""Calibration of the steady-state standard errors (reports/statistics/STDERR_CALIBRATION.md).

  stderr_calibration.py run [--scene base|dense] [--seeds 48] [--dir DIR]
      one `bagnold run` per seed (scene.seed = 1..seeds, --threads 1, one process at a time),
      keeping the HDF5 time series in DIR/<scene>/seed_NNN.h5 (default DIR build/stderr_calibration);
      seeds already on disk are skipped, so the ensemble can be grown.
  stderr_calibration.py analyse [--scene base] [--dir DIR]
      samples per run, integrated autocorrelation times, and for every estimator the ratio
      sd(seed means) / rms(stated SE) with its 95 % chi-squared interval, for S, P, T*, N1/p;
      also the engine's own stated SE (summary JSON of each run) when present.
  stderr_calibration.py synthetic [--replicas 2000]
      AR(1) series at the lengths and correlation times of the runs: coverage of +-1 and +-2 SE
      (z and Student-t with the estimator's dof) and rms SE / true SE.

Scenes: `base` is the [base.*] scene of experiments/bagnold_scaling with its profile `full`
(N = 125, nu = 0.3, e = 0.8, strain 30, transient 10) and k* = 1e5 (the value its unit-scaling
groups use); `dense` is the fig2_shear_sweep base scene at nu = 0.5 (velocity fluctuation 1.1, as
in its sweep) with its profile `full` (strain 100, transient 20).
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np
from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bagnold_pipeline import tomlemit  # noqa: E402
from bagnold_pipeline.sweep import set_key  # noqa: E402

import stderr_estimators as est  # noqa: E402

QUANTITIES = ("S", "P", "T_star", "N1_over_p")
P2 = 2 * stats.norm.cdf(2.0) - 1   # two-sided probability of +-2 sigma, 0.9545
P2T = 0.5 + P2 / 2                  # the Student-t quantile of the same two-sided probability


def scene(name: str) -> tuple[dict, float]:
    """(scene dict, transient strain)."""
    if name == "base":
        exp = tomllib.loads((ROOT / "experiments/bagnold_scaling/experiment.toml").read_text())
        extra = {"contact.k_star": 1.0e5}
    elif name == "dense":
        exp = tomllib.loads((ROOT / "experiments/fig2_shear_sweep/experiment.toml").read_text())
        extra = {"particles.solids_fraction": 0.5, "particles.velocity_fluctuation": 1.1}
    else:
        raise SystemExit(f"--scene {name!r}: allowed are 'base' and 'dense'")
    s = exp["base"]
    for k, v in {**exp["profile"]["full"]["set"], **extra}.items():
        set_key(s, k, v, "stderr_calibration")
    return s, float(s["measure"]["transient_strain"])


def run(args) -> None:
    exe = ROOT / "build" / "bin" / "bagnold"
    s, _ = scene(args.scene)
    out = Path(args.dir) / args.scene
    out.mkdir(parents=True, exist_ok=True)
    (out / "scene.toml").write_text(tomlemit.dumps(s))
    for seed in range(1, args.seeds + 1):
        h5 = out / f"seed_{seed:03d}.h5"
        if h5.exists():
            continue
        cmd = [str(exe), "run", str(out / "scene.toml"), "--out", str(h5), "--summary",
               str(out / f"seed_{seed:03d}.json"), "--threads", "1", "--quiet",
               "--set", f"scene.seed={seed}"]
        subprocess.run(cmd, check=True)
        print(f"seed {seed} done", flush=True)


def load(path: Path, transient: float) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        ts = f["/timeseries"]
        cols = {k: np.asarray(ts[k]) for k in ts} if isinstance(ts, h5py.Group) else None
        if cols is None:
            names = [c.decode() if isinstance(c, bytes) else c for c in ts.attrs["columns"]]
            data = np.asarray(ts)
            cols = {n: data[:, i] for i, n in enumerate(names)}
    keep = cols["strain"] >= transient
    c = {k: v[keep] for k, v in cols.items()}
    p = (c["p_xx"] + c["p_yy"] + c["p_zz"]) / 3.0
    return {"strain": c["strain"], "S": -c["p_xy"], "P": p,
            "T_star": (c["T_xx"] + c["T_yy"] + c["T_zz"]) / 3.0,
            "N1_num": c["p_xx"] - c["p_yy"]}


def series(d: dict, q: str) -> tuple[float, np.ndarray, float]:
    """(mean, series to block-average, scale): N1/p is the ratio of means with the linearised
    series a - R b, whose SE is divided by |<b>| (as steady_state.cpp does)."""
    if q != "N1_over_p":
        return float(d[q].mean()), d[q], 1.0
    r = d["N1_num"].mean() / d["P"].mean()
    return float(r), d["N1_num"] - r * d["P"], 1.0 / abs(float(d["P"].mean()))


def ratio_ci(means: np.ndarray, ses: np.ndarray) -> tuple[float, float, float]:
    """sd(means)/rms(se) and its 95 % interval from chi^2 with (n - 1) dof (the spread of the
    seed sd dominates; rms(se) over many seeds is much better determined)."""
    n = means.size
    r = float(np.std(means, ddof=1) / np.sqrt(np.mean(ses ** 2)))
    lo = r * math.sqrt(stats.chi2.ppf(0.025, n - 1) / (n - 1))
    hi = r * math.sqrt(stats.chi2.ppf(0.975, n - 1) / (n - 1))
    return r, lo, hi


# The candidates judged in reports/statistics/STDERR_CALIBRATION.md; "engine rule" mirrors
# block_average.cpp as calibrated (the engine's own summary JSON is compared with it in `analyse`).
ESTIMATORS = {
    "former rule: FP plateau, min_blocks 16": lambda x: est.fp_plateau(x, 16),
    "FP plateau, min_blocks 4": lambda x: est.fp_plateau(x, 4),
    "Jonsson automated blocking": lambda x: est.jonsson(x, 2),
    "Gamma method (Sokal window c=5, Wolff bias corr.)": lambda x: est.gamma_method(x, 5.0),
    "batch means, 8-15 blocks": lambda x: est.fixed_blocks(x, 8),
    "batch means, 4-7 blocks": lambda x: est.fixed_blocks(x, 4),
    "1/B line through last 3 levels >= 4 blocks": lambda x: est.extrapolated(x, 4, 3),
    "engine rule: 1/B extrapolation, last 2 levels, >= 4 blocks": lambda x: est.engine_rule(x, 4),
}


def analyse(args) -> None:
    _, transient = scene(args.scene)
    d = Path(args.dir) / args.scene
    files = sorted(d.glob("seed_*.h5"))
    if len(files) < 3:
        raise SystemExit(f"{d}: {len(files)} runs; `run` first")
    runs = [load(f, transient) for f in files]
    n_samp = runs[0]["S"].size
    dstrain = float(np.median(np.diff(runs[0]["strain"])))
    print(f"## {args.scene}: {len(runs)} seeds, {n_samp} samples kept per run, "
          f"sample interval {dstrain:.4g} strain\n")
    print("| quantity | tau_int (samples) | tau_int (strain) | N / (2 tau_int) |")
    print("|---|---|---|---|")
    for q in QUANTITIES:
        taus = [est.tau_int(series(r, q)[1]) for r in runs]
        t = float(np.median(taus))
        print(f"| {q} | {t:.1f} | {t * dstrain:.3f} | {n_samp / (2 * t):.0f} |")
    print("\nsd of seed means / rms stated SE (95 % CI from chi^2, "
          f"{len(runs) - 1} dof); mean dof of the SE\n")
    print("| estimator | " + " | ".join(QUANTITIES) + " |")
    print("|---|" + "---|" * len(QUANTITIES))
    for name, f in ESTIMATORS.items():
        cells = []
        for q in QUANTITIES:
            means, ses, dofs = [], [], []
            for r in runs:
                m, x, scale = series(r, q)
                se, dof = f(x)
                means.append(m)
                ses.append(se * scale)
                dofs.append(dof)
            means, ses, dofs = np.array(means), np.array(ses), np.array(dofs)
            rr, lo, hi = ratio_ci(means, ses)
            # Spread of SE^2 over seeds: for a chi^2_nu / nu estimate, nu = 2 E[SE^2]^2 / var(SE^2).
            nu = 2 * np.mean(ses ** 2) ** 2 / np.var(ses ** 2, ddof=1)
            # Coverage against the ensemble mean (its own sd is sd / sqrt(seeds)).
            dev = np.abs(means - means.mean()) * math.sqrt(means.size / (means.size - 1))
            cov = np.mean(dev < stats.t.ppf(P2T, dofs) * ses)
            cells.append(f"{rr:.2f} [{lo:.2f}, {hi:.2f}]; dof {np.mean(dofs):.0f} (spread: {nu:.0f}); "
                         f"t-cover {cov:.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    js = sorted(d.glob("seed_*.json"))
    if len(js) == len(files):
        cells = []
        for q in QUANTITIES:
            v = [json.loads(p.read_text())["steady"][q] if "steady" in json.loads(p.read_text())
                 else json.loads(p.read_text())[q] for p in js]
            rr, lo, hi = ratio_ci(np.array([x["mean"] for x in v]), np.array([x["stderr"] for x in v]))
            dof = np.mean([x.get("dof", float("nan")) for x in v])
            cells.append(f"{rr:.2f} [{lo:.2f}, {hi:.2f}], dof {dof:.0f}")
        print("| engine summary JSON (the build that ran) | " + " | ".join(cells) + " |")


def ar1(phi: float, n: int, reps: int, rng) -> np.ndarray:
    x = np.empty((reps, n))
    x[:, 0] = rng.standard_normal(reps)
    a = math.sqrt(1 - phi * phi)
    e = rng.standard_normal((reps, n))
    for i in range(1, n):
        x[:, i] = phi * x[:, i - 1] + a * e[:, i]
    return x


def ar1_true_se(phi: float, n: int) -> float:
    """Exact sd of the mean of n unit-variance AR(1) samples."""
    k = np.arange(1, n)
    return math.sqrt((1 + 2 * np.sum((1 - k / n) * phi ** k)) / n)


def synthetic(args) -> None:
    rng = np.random.default_rng(20261214)
    # (N, tau_int in samples): the lengths and correlation times measured in `analyse`, and the
    # long-series check.
    cases = [(9812, 1.0), (9812, 50.0), (9812, 400.0), (9812, 1000.0), (65536, 20.0)]
    if args.quick:
        cases = cases[:4]
    print("| estimator | N | tau_int | N/(2 tau) | cover 1 SE (z) | cover 2 SE (z) | "
          "cover 2 SE (t, dof) | rms SE / true SE | mean dof (from spread) |")
    print("|---|---|---|---|---|---|---|---|---|")
    p2 = 2 * stats.norm.cdf(2.0) - 1
    for n, tau in cases:
        phi = (2 * tau - 1) / (2 * tau + 1)  # tau_int = (1 + phi) / (2 (1 - phi))
        reps = args.replicas if n <= 10000 else max(200, args.replicas // 4)
        xs = ar1(phi, n, reps, rng)
        true = ar1_true_se(phi, n)
        for name, f in ESTIMATORS.items():
            if args.only not in name:
                continue
            res = [f(x) for x in xs]
            se = np.array([r[0] for r in res])
            dof = np.array([r[1] for r in res])
            m = np.abs(xs.mean(axis=1))
            tq = stats.t.ppf(P2T, dof)
            c1 = np.mean(m < se)
            c2 = np.mean(m < 2 * se)
            c2t = np.mean(m < tq * se)
            print(f"| {name} | {n} | {tau:g} | {n / (2 * tau):.0f} | {c1:.3f} | {c2:.3f} | "
                  f"{c2t:.3f} | {np.sqrt(np.mean(se ** 2)) / true:.2f} | {np.mean(dof):.1f} "
                  f"({2 * np.mean(se ** 2) ** 2 / np.var(se ** 2, ddof=1):.1f}) |")
    print(f"\nnominal: 1 SE 0.683, 2 SE {p2:.3f}; binomial sd of a coverage near 0.95 over "
          f"{args.replicas} replicas: {math.sqrt(0.05 * 0.95 / args.replicas):.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for c in ("run", "analyse"):
        p = sub.add_parser(c)
        p.add_argument("--scene", default="base")
        p.add_argument("--dir", default=str(ROOT / "build" / "stderr_calibration"))
        if c == "run":
            p.add_argument("--seeds", type=int, default=48)
    p = sub.add_parser("synthetic")
    p.add_argument("--replicas", type=int, default=2000)
    p.add_argument("--quick", action="store_true", help="only the N = 9812 cases")
    p.add_argument("--only", default="", help="only estimators whose name contains this")
    a = ap.parse_args()
    {"run": run, "analyse": analyse, "synthetic": synthetic}[a.cmd](a)


if __name__ == "__main__":
    main()
