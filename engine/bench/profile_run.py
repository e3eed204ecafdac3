"""Where the time goes: a sampling profile (Linux `perf`) of one representative run.

The run: the Fig 2 scene at nu = 0.3 (smooth, e = 0.8, fig2 k* and dt/t_c), N = 1000, one
thread, a short strain. `perf record -e cpu-clock` samples the whole process (set-up included,
which is small next to the time loop at this length); `perf report --no-children` attributes
each sample to the function it was in (self time). If perf is missing or not permitted
(kernel.perf_event_paranoid), the section says so and PROFILE.md's callgrind recipe remains.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import bench_common as bc

PERF = shutil.which("perf")


# Which part of a step a function belongs to (first matching pattern wins); percent of all samples.
GROUPS = (("neighbour list (build, track, bins)", ("NeighbourList",)),
          # by the function's class, not its template arguments (Simulation<3, LinearSpringDashpot, ...>)
          ("contact forces", ("ContactForces", "::pair<")),
          ("measurement (stress samples, HDF5)", ("ShearSample", "H5", "steady_state", "ContactTally")),
          ("integration and boundaries (step, kick, drift, wrap, image)", ("Simulation", "Box", "nearbyint", "floor")),
          ("thread team (waiting, waking)", ("ThreadTeam", "libgomp")),
          ("kernel (system calls, page faults, scheduler)", ("[kernel",)),
          ("start-up (dynamic loader, scene, packing)", ("ld-linux", "_dl_", "packing", "Packing", "toml", "parse")))


def group(top: list[dict]) -> dict:
    out = {name: 0.0 for name, _ in GROUPS} | {"other": 0.0}
    for t in top:
        text = f"{t['dso']} {t['symbol']}"
        name = next((g for g, pats in GROUPS if any(p in text for p in pats)), "other")
        out[name] += t["percent"]
    return {k: round(v, 1) for k, v in out.items()}


def run(work: Path, quick: bool, log=print) -> dict:
    d = bc.fig2_defaults()
    n, strain = (125, 0.3) if quick else (1000, 2.0)
    doc = bc.scene(0.3, n, d["k_star"], d["steps_per_collision"], strain, 0.1 * strain, d["every"])
    info = {"perf": PERF, "n": n, "nu": 0.3, "strain": strain, "top": [], "note": ""}
    if not PERF:
        info["note"] = "perf not found; no profile (PROFILE.md has the callgrind recipe)"
        return info
    wd = work / "profile"
    try:
        s = bc.run_scene(wd, doc, wrapper=[PERF, "record", "-e", "cpu-clock", "-F", "999", "-o", str(wd / "perf.data"), "--"])
    except RuntimeError as e:
        info["note"] = f"perf record failed: {e}"
        return info
    r = subprocess.run([PERF, "report", "-i", str(wd / "perf.data"), "--stdio", "--no-children", "--sort", "dso,symbol",
                        "--percent-limit", "0.5"], capture_output=True, text=True)
    if r.returncode != 0:
        info["note"] = f"perf report failed: {r.stderr.strip()[-300:]}"
        return info
    for line in r.stdout.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[(.)\]\s+(.*\S)", line)
        if m:
            sym = re.sub(r"(\s+-)+\s*$", "", m.group(4))  # perf's empty extra columns
            info["top"].append({"percent": float(m.group(1)), "dso": m.group(2), "kernel": m.group(3) == "k",
                                "symbol": sym})
    info["groups"] = group(info["top"])
    info["wall_s"] = s["wall_s"]
    info["proc_wall_s"] = s["proc_wall_s"]
    info["particle_steps_per_s"] = s["particle_steps_per_s"]
    info["samples_total_note"] = "percent of all cpu-clock samples of the process (self time)"
    log("  " + "\n  ".join(f"{t['percent']:5.1f}%  {t['symbol'][:90]}" for t in info["top"][:12]))
    return info
