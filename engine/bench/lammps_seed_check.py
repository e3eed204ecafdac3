#!/usr/bin/env python3
"""Is a Bagnold - LAMMPS difference in the side-by-side a fluctuation or a real difference?

Reruns one side-by-side scene of run_bench.py (same mapping, same LAMMPS input) from several
initial states (Bagnold packings with other seeds) and, for one seed, at half the time step, and
writes per run S, P, T* with their stderrs from both engines, the per-seed z of the difference
and the mean difference over the seeds with its standard error (runs are independent).

    /usr/bin/python3 engine/bench/lammps_seed_check.py --nu 0.5 --mu 0.5 --seeds 2024 7 11 \
        --out reports/performance/lammps_seed_check.json
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_bench as rb  # noqa: E402


def one(work: Path, nu: float, mu: float, seed: int, spc: float, strain: float, transient: float) -> dict:
    p = rb.scene_params(nu, mu, steps_per_collision=spc)
    toml = rb.bagnold_toml(p, strain, transient, seed=seed)
    b = rb.bagnold_obs(rb.run_bagnold(work / "bagnold", toml, 1))
    x, v, box, off = rb.bagnold_initial_state(work / "initial", toml)
    steps = math.ceil(strain / (p["shear_rate"] * p["dt"]) - 1e-9)
    lo = rb.lammps_observables(rb.run_lammps(work / "lammps", p, x, v, box, off, steps, 1)["samples"], p, transient)
    row = {"seed": seed, "dt_over_tc": 1.0 / spc}
    for q in ("S", "P", "T"):
        row[q] = {"bagnold": b[q]["mean"], "bagnold_err": b[q]["stderr"], "lammps": lo[q]["mean"],
                  "lammps_err": lo[q]["stderr"]}
        comb = math.hypot(b[q]["stderr"], lo[q]["stderr"])
        row[q]["z"] = (b[q]["mean"] - lo[q]["mean"]) / comb if comb > 0 else None
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nu", type=float, default=0.5)
    ap.add_argument("--mu", type=float, default=0.5)
    ap.add_argument("--seeds", type=int, nargs="+", default=[2024, 7, 11])
    ap.add_argument("--strain", type=float, default=10.0)
    ap.add_argument("--transient", type=float, default=1.5)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bagnold_seed_check_") as tmp:
        runs = [(s, 50.0) for s in args.seeds] + [(args.seeds[0], 100.0)]
        for k, (seed, spc) in enumerate(runs):
            rows.append(one(Path(tmp) / str(k), args.nu, args.mu, seed, spc, args.strain, args.transient))
            r = rows[-1]
            print(f"seed {seed} dt = t_c/{spc:g}: " + ", ".join(
                f"{q} {r[q]['bagnold']:.4f}+-{r[q]['bagnold_err']:.4f} vs {r[q]['lammps']:.4f}+-{r[q]['lammps_err']:.4f}"
                f" (z {r[q]['z']:+.2f})" for q in ("S", "P", "T")), flush=True)
    mean = {}
    base = [r for r in rows if r["dt_over_tc"] == 1.0 / 50.0]
    for q in ("S", "P", "T"):
        d = [r[q]["bagnold"] - r[q]["lammps"] for r in base]
        se = math.sqrt(sum(r[q]["bagnold_err"] ** 2 + r[q]["lammps_err"] ** 2 for r in base)) / len(base)
        mean[q] = {"difference": sum(d) / len(d), "stderr": se, "z": sum(d) / len(d) / se if se > 0 else None}
        print(f"mean over {len(base)} seeds at t_c/50: {q} difference {mean[q]['difference']:+.4f} +- {se:.4f} "
              f"(z {mean[q]['z']:+.2f})")
    args.out.write_text(json.dumps({"scene": rb.scene_params(args.nu, args.mu)["name"], "strain": args.strain,
                                    "transient_strain": args.transient, "runs": rows,
                                    "mean_difference_over_seeds": mean}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
