"""Cost growth: particle-steps per second against N and nu, 1 and 2 threads, and memory per particle.

Scene: the Fig 2 scene (smooth, e = 0.8, k* and dt/t_c of fig2_shear_sweep) run for a fixed number
of particle-steps (so every run's time loop takes a similar time). Speed is the engine's own
particle_steps_per_s (time loop only); the start-up (process wall minus loop: scene, packing,
first neighbour list) is recorded separately: it grows faster than N (~30 s at N = 64000 here,
NeighbourList::build in the packing, perf), and a --restart from a checkpoint costs the same.
The configurations are interleaved (rep -> config -> threads) and repeated; medians and the
median of the per-repetition 2/1 thread ratio are quoted (threads: the engine's own team,
thread_team.hpp, which spins at most 50 us before it sleeps). All runs (1 and 2 threads) start in
particles.order = "layers" (slots by y layer; initial_state.cpp says why it matters for threads
and not otherwise), so the 2/1 ratio compares like with like.

Every run is timed by phase (`bagnold run --timing`); the summary gives, per N, the median over
repetitions of each phase's 1-thread time over its 2-thread time (which phases scale, which do
not). The two vCPUs of a shared machine need not be equally fast: each repetition also runs one
short 1-thread probe (N = 1000, nu of the N scan) pinned to CPU 0 and to CPU 1 (taskset). With the
fixed, even split of work that bit-reproducible threads need, a 2-thread run is no faster than
its slower half: 2 x (slower / faster) bounds the 2/1 ratio from above (`even_split_ceiling`,
the median over repetitions), against the faster CPU's 1-thread speed. Each repetition also
times the 2-member thread team's fork-join and barrier (`sync_probe`, bench_engine BM_Team*):
they follow the cache line round trip between the two vCPUs, which on this host has changed
from ~0.19 to ~0.45 us and back within minutes, and a 1000-sphere step pays two fork-joins and a
barrier against ~7 us of work.

Memory: the engine's max RSS from GNU time (bench_common.run_scene), 1-thread runs. Per particle =
(RSS(N) - RSS(N_min)) / (N - N_min), the smallest system being the baseline (executable,
libraries, the scene), and the slope of a straight-line fit of RSS against N over all N.
"""
from __future__ import annotations

import itertools
import os
import shutil
from pathlib import Path

import numpy as np

import bench_common as bc


def plan(quick: bool) -> dict:
    d = bc.fig2_defaults()
    if quick:
        return {"ns": (125, 1000), "nus": (0.1, 0.3), "nu_n": 125, "n_nu": 0.3, "threads": (1, 2), "reps": 1,
                "particle_steps": 2e5, "k_star": 1e4, "spc": 20.0, "every": d["every"]}
    # N = 64000 costs ~30 s of start-up per run (see above); runs of ~5e6 particle-steps
    # (~1 s of time loop) each
    return {"ns": (125, 1000, 3375, 10000, 64000), "nus": (0.05, 0.1, 0.2, 0.4, 0.5, 0.6), "nu_n": 1000,
            "n_nu": 0.3, "threads": (1, 2), "reps": 3, "particle_steps": 5.0e6, "k_star": d["k_star"],
            "spc": d["steps_per_collision"], "every": d["every"]}


def configs(p: dict) -> list[tuple[int, float]]:
    c = [(n, p["n_nu"]) for n in p["ns"]] + [(p["nu_n"], nu) for nu in p["nus"]]
    return list(dict.fromkeys(c))


PHASES = ("integrate", "neighbour_build", "neighbour_prune", "forces", "checks_and_samples", "other")


def run(work: Path, quick: bool, log=print) -> list[dict]:
    p = plan(quick)
    rows = []
    for rep, (n, nu), t in itertools.product(range(p["reps"]), configs(p), p["threads"]):
        if (n, nu, t) == (*configs(p)[0], p["threads"][0]):  # each repetition starts with the probes
            rows += vcpu_probe(work, p, rep, log)
            sync = bc.run_bench.sync_probe()
            if sync:
                rows.append({"sync_probe": True, "rep": rep} | sync)
                log(f"  sync probe rep {rep}: fork-join {sync['fork_join_us']:.2f} us, barrier {sync['barrier_us']:.2f} us")
        probe = bc.scene(nu, n, p["k_star"], p["spc"], 1.0, 0.0, p["every"])
        timed = max(100, int(p["particle_steps"] / n))
        strain = timed * bc.dt_of(probe)
        doc = bc.scene(nu, n, p["k_star"], p["spc"], strain, 0.2 * strain, p["every"], order="layers")
        s = bc.run_scene(work / f"cost_n{n}_nu{nu:g}_t{t}_r{rep}", doc, threads=t, args=["--timing"])
        rows.append({"n": n, "nu": nu, "threads": t, "rep": rep, "steps": s["steps"], "wall_s": s["wall_s"],
                     "proc_wall_s": s["proc_wall_s"], "particle_steps_per_s": s["particle_steps_per_s"],
                     "max_rss_kb": s["max_rss_kb"], "startup_s": s["proc_wall_s"] - s["wall_s"], "neighbour_builds": s["neighbour_builds"],
                     "contacts_per_particle": s["steady"]["contacts_per_particle"]["mean"], "load": bc.load()[0]}
                    | {f"t_{k}": s["timing_s"][k] for k in PHASES})
        log(f"  N={n:6d} nu={nu:<4g} threads={t} rep {rep}: {rows[-1]['particle_steps_per_s']:.3g} p-steps/s, "
            f"RSS {s['max_rss_kb'] / 1024:.1f} MiB, start-up {rows[-1]['startup_s']:.1f} s")
    return rows


def vcpu_probe(work: Path, p: dict, rep: int, log=print) -> list[dict]:
    """The same short 1-thread run pinned to CPU 0, then CPU 1 (nothing without taskset or 2 CPUs)."""
    if not shutil.which("taskset") or (os.cpu_count() or 1) < 2:
        return []
    n = 1000
    probe = bc.scene(p["n_nu"], n, p["k_star"], p["spc"], 1.0, 0.0, p["every"])
    # a quarter of a scan run's particle-steps (~0.3 s of loop in the full plan): long enough for a
    # stable rate, short enough that both CPUs are measured within the same second or two
    strain = max(100, int(p["particle_steps"] / n / 4)) * bc.dt_of(probe)
    doc = bc.scene(p["n_nu"], n, p["k_star"], p["spc"], strain, 0.2 * strain, p["every"], order="layers")
    out = []
    for cpu in (0, 1):
        s = bc.run_scene(work / f"vcpu{cpu}_r{rep}", doc, threads=1, wrapper=["taskset", "-c", str(cpu)])
        out.append({"probe_cpu": cpu, "rep": rep, "n": n, "nu": p["n_nu"], "threads": 1,
                    "particle_steps_per_s": s["particle_steps_per_s"], "load": bc.load()[0]})
    log(f"  vCPU probe rep {rep}: CPU 0 {out[0]['particle_steps_per_s']:.3g}, CPU 1 {out[1]['particle_steps_per_s']:.3g} p-steps/s")
    return out


def summarise(rows: list[dict]) -> dict:
    probes = [r for r in rows if "probe_cpu" in r]
    syncs = [r for r in rows if r.get("sync_probe")]
    rows = [r for r in rows if "probe_cpu" not in r and not r.get("sync_probe")]
    med = {}
    for (n, nu, t) in sorted({(r["n"], r["nu"], r["threads"]) for r in rows}):
        sel = [r for r in rows if (r["n"], r["nu"], r["threads"]) == (n, nu, t)]
        med[(n, nu, t)] = {"n": n, "nu": nu, "threads": t, "particle_steps_per_s": bc.median(r["particle_steps_per_s"] for r in sel),
                           "max_rss_kb": bc.median(r["max_rss_kb"] for r in sel),
                           "startup_s": bc.median(r["startup_s"] for r in sel), "reps": len(sel)}
    ratios, phases = {}, {}
    for (n, nu) in sorted({(r["n"], r["nu"]) for r in rows}):
        per_rep, per_phase = [], {k: [] for k in PHASES}
        for rep in sorted({r["rep"] for r in rows}):
            one = [r for r in rows if (r["n"], r["nu"], r["rep"], r["threads"]) == (n, nu, rep, 1)]
            two = [r for r in rows if (r["n"], r["nu"], r["rep"], r["threads"]) == (n, nu, rep, 2)]
            if one and two:
                per_rep.append(two[0]["particle_steps_per_s"] / one[0]["particle_steps_per_s"])
                for k in PHASES:
                    if one[0].get(f"t_{k}", 0) > 0 and two[0].get(f"t_{k}", 0) > 0:
                        # per step: the two runs have the same step count
                        per_phase[k].append(one[0][f"t_{k}"] / two[0][f"t_{k}"])
        ratios[(n, nu)] = bc.median(per_rep)
        phases[(n, nu)] = {k: bc.median(v) for k, v in per_phase.items() if v}
        one_t = [r for r in rows if (r["n"], r["nu"], r["threads"]) == (n, nu, 1)]
        if one_t:  # each phase's share of the 1-thread loop
            phases[(n, nu)]["share_1_thread"] = {k: bc.median(r[f"t_{k}"] / r["wall_s"] for r in one_t) for k in PHASES
                                                 if f"t_{k}" in one_t[0]}
    vcpu = None
    reps = sorted({r["rep"] for r in probes})
    slow_over_fast = []
    for rep in reps:
        sp = {r["probe_cpu"]: r["particle_steps_per_s"] for r in probes if r["rep"] == rep}
        if len(sp) == 2:
            slow_over_fast.append(min(sp.values()) / max(sp.values()))
    if slow_over_fast:
        vcpu = {"cpu0_particle_steps_per_s": bc.median(r["particle_steps_per_s"] for r in probes if r["probe_cpu"] == 0),
                "cpu1_particle_steps_per_s": bc.median(r["particle_steps_per_s"] for r in probes if r["probe_cpu"] == 1),
                "slow_over_fast": slow_over_fast, "even_split_ceiling": 2.0 * bc.median(slow_over_fast)}
    one_t = sorted((m for m in med.values() if m["threads"] == 1), key=lambda m: m["n"])
    nus_at = {}
    for m in one_t:
        nus_at.setdefault(m["nu"], []).append(m)
    # memory: the N scan (one nu), 1 thread
    n_scan = max(nus_at.values(), key=len)
    mem = []
    base = n_scan[0]
    for m in n_scan[1:]:
        mem.append({"n": m["n"], "bytes_per_particle": (m["max_rss_kb"] - base["max_rss_kb"]) * 1024.0 / (m["n"] - base["n"])})
    slope = float(np.polyfit([m["n"] for m in n_scan], [m["max_rss_kb"] * 1024.0 for m in n_scan], 1)[0]) if len(n_scan) > 1 else float("nan")
    return {"medians": list(med.values()),
            "threads_2_over_1": [{"n": n, "nu": nu, "ratio": v} for (n, nu), v in ratios.items()],
            "phase_1_over_2_threads": [{"n": n, "nu": nu} | v for (n, nu), v in phases.items()],
            "vcpu_probe": vcpu,
            "sync_probe": {"fork_join_us": [r["fork_join_us"] for r in syncs], "barrier_us": [r["barrier_us"] for r in syncs]}
            if syncs else None,
            "memory": {"baseline_n": base["n"], "baseline_rss_kb": base["max_rss_kb"], "per_n": mem,
                       "fit_bytes_per_particle": slope, "nu": base["nu"]}}


def threads_ratio_at(summary: dict, n: int, nu: float) -> float | None:
    for r in summary.get("threads_2_over_1", []):
        if r["n"] == n and abs(r["nu"] - nu) < 1e-12:
            return r["ratio"]
    return None


def plot(summary: dict, p: dict, out: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    med = summary["medians"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for t, marker in ((1, "o"), (2, "s")):
        sel = sorted((m for m in med if m["threads"] == t and abs(m["nu"] - p["n_nu"]) < 1e-12), key=lambda m: m["n"])
        axes[0].plot([m["n"] for m in sel], [m["particle_steps_per_s"] for m in sel], marker=marker, label=f"{t} thread(s)")
        sel = sorted((m for m in med if m["threads"] == t and m["n"] == p["nu_n"]), key=lambda m: m["nu"])
        axes[1].plot([m["nu"] for m in sel], [m["particle_steps_per_s"] for m in sel], marker=marker, label=f"{t} thread(s)")
    axes[0].set_xscale("log")
    axes[0].set_xlabel("N")
    axes[0].set_title(f"ν = {p['n_nu']:g}")
    axes[1].set_xlabel("solids fraction ν")
    axes[1].set_title(f"N = {p['nu_n']}")
    for ax in axes[:2]:
        ax.set_ylabel("particle-steps / s (median)")
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    mem = summary["memory"]["per_n"]
    axes[2].plot([m["n"] for m in mem], [m["bytes_per_particle"] for m in mem], marker="o")
    axes[2].set_xscale("log")
    axes[2].set_xlabel("N")
    axes[2].set_ylabel(f"(max RSS - RSS(N={summary['memory']['baseline_n']})) / ΔN  (bytes)")
    axes[2].set_title("memory per particle, 1 thread")
    axes[2].grid(alpha=0.3)
    fig.suptitle(f"Cost growth (smooth, e = 0.8, k* = {p['k_star']:g}, dt = t_c/{p['spc']:g}; medians of {p['reps']} interleaved reps)")
    fig.tight_layout()
    return bc.save_figure(fig, out, "cost_scaling")
