#!/usr/bin/python3
"""`make bench`: the whole performance report, reports/performance/, in one run (< 30 min here).

Sections, in this order (each prints its time budget and the measured time; the total is
printed at the end and written to the report):
  side_by_side   run_bench.py: Google Benchmark microbenchmarks + the Bagnold/LAMMPS side-by-side
  stability      engine/bench/stability.py --out OUT, if that file exists (its stability.json
                 and figure land next to the rest; its stable_dt_over_tc goes into
                 summary.json; otherwise null with a note)
  rigid_limit    rigid_limit.py: S, P, T*, overlap against k* = 1e3..1e6
  pareto         pareto.py: time against error for the Fig 2 points, reference, front, LAMMPS
  cost_scaling   cost_scaling.py: particle-steps/s against N and nu, 1/2 threads, memory
  kernel_variants kernel_variants.py: smooth vs general kernel at mu = 0; measurements off/on
  profile        profile_run.py: where the time goes (perf)
Outputs: README.md, summary.json, one PNG/SVG per figure with its numbers as CSV/JSON next to it.
`--quick` is a smoke version (tiny N and strains, ~1-2 min) whose numbers mean nothing.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import bench_common as bc
import cost_scaling
import kernel_variants
import pareto
import profile_run
import rigid_limit

ROOT = bc.ROOT
LIMIT_S = 30 * 60
SECTIONS = ("side_by_side", "stability", "rigid_limit", "pareto", "cost_scaling", "kernel_variants", "profile")
# Planned seconds per section in the full mode, measured on this 2-core machine (see README.md).
# First full run (load 4-6): side_by_side 383, rigid_limit 322 (with k* = 1e7, since dropped),
# pareto 618 (a larger grid, since cut), cost_scaling 444 (360 at load 2-3),
# kernel_variants 85 (strain 3, since 2), profile 5; stability.py says ~4 min of its own.
BUDGET_FULL = {"side_by_side": 330, "stability": 240, "rigid_limit": 130, "pareto": 500, "cost_scaling": 330,
               "kernel_variants": 70, "profile": 10}
BUDGET_QUICK = {"side_by_side": 60, "stability": 30, "rigid_limit": 5, "pareto": 20, "cost_scaling": 10,
                "kernel_variants": 5, "profile": 5}
STABILITY = Path(__file__).resolve().parent / "stability.py"


def side_by_side(out: Path, quick: bool) -> dict:
    args = ["--out", str(out), "--readme", "side_by_side.md"]
    # full: strain 10 (transient 1.5) keeps the four scenes' serial runs within the budget (errors
    # ~sqrt(25/8.5) = 1.7x those of run_bench.py's own default strain 30); the 2-thread / 2-rank
    # rows are for speed only and run strain 2.5 (2 LAMMPS ranks run at ~1e6 particle-steps/s here)
    args += ["--quick"] if quick else ["--strain", "10", "--transient", "1.5", "--parallel-strain", "2.5"]
    rc = bc.run_bench.main(args)
    if rc != 0:
        raise RuntimeError(f"run_bench.py exited {rc}")
    return json.loads((out / "lammps_agreement.json").read_text())


def stability(out: Path, quick: bool) -> dict:
    if not STABILITY.exists():
        name = STABILITY.relative_to(ROOT) if STABILITY.is_relative_to(ROOT) else STABILITY
        return {"stable_dt_over_tc": None, "note": f"{name} not present in this tree: "
                "the stable-time-step study was not run"}
    # stability.py writes OUT/stability.json and its figure next to this report's own
    cmd = [sys.executable, str(STABILITY), "--out", str(out)] + (["--quick"] if quick else [])
    r = subprocess.run(cmd, cwd=ROOT, env=dict(os.environ))
    if r.returncode != 0:
        return {"stable_dt_over_tc": None, "note": f"stability.py exited {r.returncode}"}
    f = out / "stability.json"
    js = json.loads(f.read_text()) if f.exists() else {}
    if "stable_dt_over_tc" in js:
        return {"stable_dt_over_tc": js["stable_dt_over_tc"], "default_dt_over_tc": js.get("default_dt_over_tc"),
                "margin": js.get("margin_by_law", js.get("margin")),
                "note": "from stability.json (engine/bench/stability.py)"}
    return {"stable_dt_over_tc": None, "note": "stability.py ran but wrote no stability.json with stable_dt_over_tc"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke version: tiny N and strains (~1-2 min)")
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "performance")
    ap.add_argument("--skip", nargs="*", default=[], choices=SECTIONS, help="sections not to run")
    ap.add_argument("--keep-work", action="store_true", help="keep the run directories in OUT/work")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if not bc.bagnold_exe().exists():
        print(f"report: {bc.bagnold_exe()} not found: `make build` first", file=sys.stderr)
        return 2
    plan = BUDGET_QUICK if args.quick else BUDGET_FULL
    budget = bc.Budget(LIMIT_S)
    load_start = bc.load()
    res, failures = {}, {}
    work = Path(tempfile.mkdtemp(prefix="bagnold_report_"))
    sections = [s for s in SECTIONS if s not in args.skip]
    print(f"report: sections {sections}, planned {sum(plan[s] for s in sections)} s, load {load_start}")

    def attempt(name, fn):
        try:
            with budget.section(name, plan[name]):
                res[name] = fn()
        except Exception as e:  # one broken section must not lose the others; reported and exit 1
            failures[name] = f"{type(e).__name__}: {e}"
            traceback.print_exc()

    runners = {
        "side_by_side": lambda: side_by_side(args.out, args.quick),
        "stability": lambda: stability(args.out, args.quick),
        "rigid_limit": lambda: rigid_limit.run(work, args.quick),
        "pareto": lambda: pareto.run(work, args.quick),
        "cost_scaling": lambda: cost_scaling.run(work, args.quick),
        "kernel_variants": lambda: kernel_variants.run(work, args.quick),
        "profile": lambda: profile_run.run(work, args.quick),
    }
    for name in sections:
        attempt(name, runners[name])
    try:
        with budget.section("analysis and plots", 15):
            summary = analyse(args, res, failures, load_start, budget)
    finally:
        if args.keep_work:
            shutil.copytree(work, args.out / "work", dirs_exist_ok=True)
        shutil.rmtree(work, ignore_errors=True)
    summary["time_budget"] = budget.rows
    summary["total_wall_s"] = budget.elapsed()
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default) + "\n")
    write_readme(args.out / "README.md", summary, budget, args.quick)
    print("\n== time budget ==\n" + budget.table())
    if budget.elapsed() > LIMIT_S and not args.quick:
        print(f"report: WARNING: total {budget.elapsed():.0f} s exceeds the {LIMIT_S} s limit", file=sys.stderr)
    for name, msg in failures.items():
        print(f"report: section {name} FAILED: {msg}", file=sys.stderr)
    print(f"wrote {args.out}/README.md and summary.json")
    return 1 if failures else 0


def _json_default(o):
    if isinstance(o, (set, tuple)):
        return list(o)
    if hasattr(o, "item"):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def analyse(args, res: dict, failures: dict, load_start, budget) -> dict:
    out = args.out
    s = {"quick": args.quick, "machine": {**bc.run_bench.machine(), "load_average_start": load_start,
                                          "load_average_end": bc.load()},
         "failed_sections": failures}
    st = res.get("stability") or {"stable_dt_over_tc": None, "note": "stability section skipped or failed"}
    s["stable_dt_over_tc"] = st["stable_dt_over_tc"]
    s["stable_dt_over_tc_note"] = st["note"]
    s["stable_dt_margin"] = st.get("margin")
    if "side_by_side" in res:
        a = res["side_by_side"]
        s["side_by_side"] = {"agreement": a["agreement"], "strain": a["strain"], "benchmark_figures": a["benchmark_figures"]}
    rigid_rows = res.get("rigid_limit", [])
    if rigid_rows:
        bc.write_csv(out / "rigid_limit.csv", rigid_rows)
        rigid_limit.plot(rigid_rows, out)
        s["rigid_limit"] = {"converged_k_star": rigid_limit.converged_k(rigid_rows),
                            "rule": "smallest k* from which every stiffer run agrees within 1 combined s.e. in S, P and T*",
                            "rows": rigid_rows}
    if "pareto" in res:
        pr = res["pareto"]
        ref = pareto.reference(pr, rigid_rows)
        rows = pareto.errors(pr["rows"] + [r | {"is_default": False} for r in rigid_rows], ref)
        fronts = {}
        for nu in pr["plan"]["nus"]:
            for eng in ("bagnold", "lammps"):
                fr = pareto.front([r for r in rows if r["nu"] == nu and r["engine"] == eng])
                fronts[f"{eng} nu={nu:g}"] = fr
                ids = {id(r) for r in fr}
                for r in rows:
                    if id(r) in ids:
                        r["on_front"] = True
        for r in rows:
            r.setdefault("on_front", False)
        keys = ["engine", "nu", "n", "k_star", "dt_over_tc", "strain", "transient", "avg_strain", "wall_s",
                "rel_error_S", "rel_error_S_unc", "resolved_S", "rel_error_P", "rel_error_P_unc", "resolved_P",
                "S", "S_err", "P", "P_err", "T", "T_err", "is_default", "on_front", "particle_steps_per_s", "source"]
        bc.write_csv(out / "pareto.csv", rows, keys)
        refs = {nu: {q: {k: v for k, v in R.items() if k != "corrections"} | {"corrections": R["corrections"]}
                     for q, R in d.items()} for nu, d in ref.items()}
        (out / "pareto_reference.json").write_text(json.dumps({"reference": refs, "reference_runs": pr["reference_runs"],
                                                               "method": pareto.__doc__}, indent=1, default=_json_default) + "\n")
        s["error_per_second"] = pareto.headline(rows, pr["plan"])
        pareto.plot(rows, ref, pr["plan"], out, s["error_per_second"])
        s["pareto"] = [{k: r.get(k) for k in keys} for r in rows]
        s["pareto_front"] = {k: [{q: r[q] for q in ("wall_s", "rel_error_S", "n", "k_star", "dt_over_tc", "avg_strain")}
                                 for r in v] for k, v in fronts.items()}
        s["pareto_reference"] = {nu: {q: {"value": R["value"], "stderr": R["stderr"], "how": R["how"]}
                                      for q, R in d.items()} for nu, d in ref.items()}
        s["pareto_defaults"] = pr["plan"]["default"] | {"source": str(bc.FIG2_TOML.relative_to(ROOT))}
    if "cost_scaling" in res:
        rows = res["cost_scaling"]
        bc.write_csv(out / "cost_scaling.csv", rows)
        cs = cost_scaling.summarise(rows)
        p = cost_scaling.plan(args.quick)
        (out / "cost_scaling_summary.json").write_text(json.dumps(cs, indent=1, default=_json_default) + "\n")
        cost_scaling.plot(cs, p, out)
        s["cost_scaling"] = cs
        s["threads_2_over_1"] = {str(n): cost_scaling.threads_ratio_at(cs, n, p["n_nu"]) for n in (1000, 10000)}
        s["threads_2_over_1_note"] = (f"median of per-repetition ratios of particle-steps/s, nu = {p['n_nu']:g}, "
                                      "particles.order = layers; null = N not in this mode's scan")
        s["memory_bytes_per_particle"] = cs["memory"]["fit_bytes_per_particle"]
        s["threads_even_split_ceiling"] = (cs["vcpu_probe"] or {}).get("even_split_ceiling")
        s["threads_even_split_ceiling_note"] = (
            "2 x (slower / faster) of the same 1-thread run pinned to CPU 0 and to CPU 1, median over repetitions: "
            "the most a fixed even split of the work can gain on these two vCPUs over a 1-thread run on the faster one "
            "(cost_scaling.py)")
    if "kernel_variants" in res:
        kv = res["kernel_variants"]
        bc.write_csv(out / "kernel_variants.csv", kv["kernel_rows"] + kv["measure_rows"])
        ks = kernel_variants.summarise(kv)
        kernel_variants.plot(kv, out)
        s["smooth_vs_general_speedup"] = ks["smooth_vs_general_speedup"]["median"]
        s["kernel_variants"] = ks
    if "profile" in res:
        s["profile"] = res["profile"]
        (out / "profile.json").write_text(json.dumps(res["profile"], indent=1) + "\n")
    return s


def _f(x, fmt=".3g"):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def write_readme(path: Path, s: dict, budget, quick: bool) -> None:
    m = s["machine"]
    L = [f"# Performance report{' (QUICK smoke run: the numbers mean nothing)' if quick else ''}", "",
         f"Produced by `make bench` (engine/bench/report.py{' --quick' if quick else ''}) on {m['date_utc']}, "
         f"commit {m['commit']}.",
         f"Machine: {m['nproc']} logical CPUs, {m['cpu']}, Linux {m['kernel']}; {m['lammps']}.",
         f"Load average (1, 5, 15 min) at start {tuple(s['machine']['load_average_start'])}, at end "
         f"{tuple(s['machine']['load_average_end'])}; per section in the time budget below. The machine is shared: "
         "every speed is a median over interleaved repetitions and every ratio is taken within one run.", "",
         "Headline numbers are in `summary.json`; every figure has its numbers next to it (CSV/JSON).", ""]
    if s["failed_sections"]:
        L += ["**Failed sections:** " + "; ".join(f"{k}: {v}" for k, v in s["failed_sections"].items()), ""]
    L += ["## Time budget", "", "```", budget.table(), "```", ""]
    if "error_per_second" in s:
        L += ["## Time against error (pareto.png, pareto.csv, pareto_reference.json)", "",
              "Fig 2 points (smooth spheres, e = 0.8, ν = 0.1, 0.3, 0.5), grid over k*, dt/t_c, N and averaging strain "
              "(the rigid-limit ladder included). Error = |X − X_ref| / X_ref with uncertainty "
              "sqrt(se² + se_ref²) / X_ref; open markers: below the reference's s.e. (not resolved). "
              "Star: the fig2_shear_sweep defaults "
              f"(N = {s['pareto_defaults']['n']}, k* = {s['pareto_defaults']['k_star']:g}, dt = t_c/{s['pareto_defaults']['spc']:g}, "
              f"strain {s['pareto_defaults']['strain']:g}, transient {s['pareto_defaults']['transient']:g}). "
              "Wall time = the time loop (set-up excluded) for both engines; one run per point.", "",
              "Reference (method in engine/bench/pareto.py's docstring):", ""]
        for nu, d in s["pareto_reference"].items():
            for q, R in d.items():
                L.append(f"- ν = {nu}, {q}_ref = {R['value']:.5g} ± {R['stderr']:.2g}: {R['how']}")
        L += ["", "Error per second of run time (relative s.e. of S × sqrt(wall s), at the defaults' N, k*, dt; "
              "median over ν; `error_per_second` in summary.json):", ""]
        for eng, h in s["error_per_second"].items():
            L.append(f"- {eng}: {_f(h['rel_error_S_after_1s'] * 100 if math.isfinite(h['rel_error_S_after_1s']) else None)} % after 1 s; "
                     f"{_f(h['wall_s_for_1pct_S'])} s for 1 % (per ν: "
                     + ", ".join(f"{k}: {_f(v * 100 if math.isfinite(v) else None)} %" for k, v in h["per_nu"].items()) + ")")
        L += ["", "Pareto fronts (wall s, rel. error of S):", ""]
        for k, fr in s["pareto_front"].items():
            L.append(f"- {k}: " + ", ".join(f"({r['wall_s']:.2g} s, {r['rel_error_S']:.2g})" for r in fr))
        L.append("")
    if "rigid_limit" in s:
        L += ["## Rigid limit (rigid_limit.png, rigid_limit.csv)", "",
              f"Converged k* ({s['rigid_limit']['rule']}): "
              + ", ".join(f"ν = {k}: {_f(v, 'g')}" for k, v in s["rigid_limit"]["converged_k_star"].items()), "",
              "| ν | k* | S | P | T* | mean overlap/d | max overlap/d |", "|---|---|---|---|---|---|---|"]
        for r in sorted(s["rigid_limit"]["rows"], key=lambda r: (r["nu"], r["k_star"])):
            L.append(f"| {r['nu']:g} | {r['k_star']:g} | {r['S']:.4f} ± {r['S_err']:.4f} | {r['P']:.4f} ± {r['P_err']:.4f} | "
                     f"{r['T']:.4f} ± {r['T_err']:.4f} | {r['overlap']:.2e} | {r['max_overlap']:.2e} |")
        L.append("")
    if "cost_scaling" in s:
        cs = s["cost_scaling"]
        L += ["## Cost growth (cost_scaling.png, cost_scaling.csv, cost_scaling_summary.json)", "",
              f"threads 2/1 (particle-steps/s): N = 1000: {_f(s['threads_2_over_1'].get('1000'))}, N = 10000: "
              f"{_f(s['threads_2_over_1'].get('10000'))} ({s['threads_2_over_1_note']}).",
              f"Ceiling of that ratio on this machine during the run: {_f(s['threads_even_split_ceiling'])} "
              f"({s['threads_even_split_ceiling_note']}; CPU 0 "
              f"{_f((cs['vcpu_probe'] or {}).get('cpu0_particle_steps_per_s'))}, CPU 1 "
              f"{_f((cs['vcpu_probe'] or {}).get('cpu1_particle_steps_per_s'))} particle-steps/s).",
              "The 2-member thread team's fork-join and barrier at each repetition (bench_engine BM_Team*; they follow the "
              "cache line round trip between the vCPUs, which on this host changes over minutes): "
              + (", ".join(f"{a:.2f} / {b:.2f}" for a, b in zip(cs["sync_probe"]["fork_join_us"], cs["sync_probe"]["barrier_us"]))
                 + " us" if cs.get("sync_probe") else "not measured (no bench_engine)") + ".", "",
              "Per phase (`bagnold run --timing`), 1-thread time over 2-thread time, and the phase's share of the "
              "1-thread loop:", "",
              "| N | ν | integrate | neighbour build | neighbour prune | forces | checks and samples |",
              "|---|---|---|---|---|---|---|"]
        for r in sorted(cs["phase_1_over_2_threads"], key=lambda r: (r["nu"], r["n"])):
            share = r.get("share_1_thread", {})
            L.append(f"| {r['n']} | {r['nu']:g} | " + " | ".join(
                f"{_f(r.get(k), '.2f')} ({_f(share.get(k), '.0%')})"
                for k in ("integrate", "neighbour_build", "neighbour_prune", "forces", "checks_and_samples")) + " |")
        L += ["",
              f"Memory: {_f(s['memory_bytes_per_particle'])} bytes per particle (slope of max RSS against N); baseline "
              f"RSS {cs['memory']['baseline_rss_kb'] / 1024:.1f} MiB at N = {cs['memory']['baseline_n']}.", "",
              "| N | ν | threads | particle-steps/s | max RSS MiB | start-up s | reps |", "|---|---|---|---|---|---|---|"]
        for r in sorted(cs["medians"], key=lambda r: (r["nu"], r["n"], r["threads"])):
            L.append(f"| {r['n']} | {r['nu']:g} | {r['threads']} | {r['particle_steps_per_s']:.3g} | "
                     f"{r['max_rss_kb'] / 1024:.1f} | {r['startup_s']:.1f} | {r['reps']} |")
        L.append("")
    if "profile" in s:
        p = s["profile"]
        L += ["## Where the time goes (profile.json)", "",
              f"`perf record -e cpu-clock` of one run (N = {p['n']}, ν = {p['nu']}, strain {p['strain']}, 1 thread), "
              f"self time per function. {p['note']}", "", "```"]
        L += [f"{t['percent']:5.1f}%  {t['dso'][:20]:<20} {t['symbol'][:100]}" for t in p["top"][:20]]
        L += ["```", "", "Grouped (functions above 0.5 %, by what they do):", ""]
        L += [f"- {k}: {v:.1f} %" for k, v in sorted(p.get("groups", {}).items(), key=lambda kv: -kv[1])]
        L += ["", "PROFILE.md (hand-written) has an instruction-level callgrind comparison with LAMMPS.", ""]
    if "kernel_variants" in s:
        k = s["kernel_variants"]
        L += ["## Skip what a scene does not need (kernel_variants.png, kernel_variants.csv)", "",
              f"Smooth specialisation (tangential = \"none\") over the general kernel at μ = 0 (tangential = \"spring\", "
              f"friction = 0; laws_from_scene.cpp builds a TangentialSpring for it): x{_f(s['smooth_vs_general_speedup'])} "
              f"(per ν: {', '.join(f'{n}: x{_f(v)}' for n, v in k['smooth_vs_general_speedup']['per_nu'].items())}). "
              f"Same results within 1 combined s.e.: {k['all_agree_within_se']} "
              f"(max |z| = {_f(max((abs(a['z']) for a in k['agreement']), default=float('nan')))}).",
              f"Measurements: none / all (every step + HDF5) = x{_f(k['measure_speed_ratio']['none_over_all'])}, "
              f"none / default (every 20 steps) = x{_f(k['measure_speed_ratio']['none_over_default'])}.", ""]
    L += ["## Stable time step (stability.json, from engine/bench/stability.py)", ""]
    if isinstance(s["stable_dt_over_tc"], dict):
        margin = s.get("stable_dt_margin") if isinstance(s.get("stable_dt_margin"), dict) else {}
        L += ["| contact law | largest stable dt/t_c | margin over the default t_c/50 |", "|---|---|---|"]
        L += [f"| {law} | {_f(v)} | {_f(margin.get(law))} |" for law, v in s["stable_dt_over_tc"].items()]
        L += ["", f"({s['stable_dt_over_tc_note']}.)", ""]
    else:
        L += [f"stable_dt_over_tc: {json.dumps(s['stable_dt_over_tc'])} ({s['stable_dt_over_tc_note']}).", ""]
    L += long_run_lines(path.parent / "stability.json")
    if "side_by_side" in s:
        L += ["## Google Benchmark and the LAMMPS side-by-side", "",
              f"See side_by_side.md (strain {s['side_by_side']['strain']}), benchmarks.json, lammps_comparison.json.", ""]
    path.write_text("\n".join(L) + "\n")


def long_run_lines(stability_json: Path) -> list[str]:
    """The long steady run of stability.py (full mode), as README lines; none if it did not run."""
    if not stability_json.exists():
        return []
    lr = json.loads(stability_json.read_text()).get("long_run")
    if not lr or "quantities" not in lr:
        return []
    zs = ", ".join(f"{k} z = {v['z']:+.2f}" + (f" (k = {v['k']:.2f})" if "k" in v else "")
                   for k, v in lr["quantities"].items())
    return [f"Long run: {lr['steps']} steps ({lr['strain']:g} strain units, N = {lr['n_particles']}, "
            f"nu = {lr['nu']}, e = {lr['e']}, k* = {lr['k_star']:g}) in {lr['wall_s']} s; second half "
            f"against first half of the steady part: {zs} ({lr['rule']}): "
            f"{'no drift' if lr['ok'] else 'DRIFT'}.", ""]


if __name__ == "__main__":
    sys.exit(main())
