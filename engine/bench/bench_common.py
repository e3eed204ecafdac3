"""What every `make bench` section shares: the Fig 2 scene, one engine run with its cost, the
time budget, CSV output and the machine load.

The Fig 2 scene (smooth spheres, e = 0.8, Lees-Edwards simple shear) is read from
experiments/fig2_shear_sweep/experiment.toml ([base.*] tables and the profile `full`), so the
defaults marked on the Pareto plot are the experiment's own, not a copy.
"""
from __future__ import annotations

import copy
import csv
import json
import math
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bagnold_pipeline import tomlemit  # noqa: E402
from bagnold_pipeline.plotting import save_figure  # noqa: E402,F401  (re-exported for the sections)

import run_bench  # noqa: E402,F401  (the LAMMPS mapping and statistics, re-used by the sections)

FIG2_TOML = ROOT / "experiments" / "fig2_shear_sweep" / "experiment.toml"
GNU_TIME = "/usr/bin/time"


def bagnold_exe() -> Path:
    return run_bench.bagnold_exe()


# ---------------------------------------------------------------------------------------------
# The Fig 2 scene


def fig2_experiment() -> dict:
    return tomllib.loads(FIG2_TOML.read_text())


def fig2_defaults() -> dict:
    """k*, dt/t_c, N, strain, transient and sampling of the fig2_shear_sweep profile `full`."""
    exp = fig2_experiment()
    base = exp["base"]
    full = exp["profile"]["full"]["set"]
    return {"n": base["particles"]["count"], "k_star": base["contact"]["k_star"],
            "steps_per_collision": base["run"]["steps_per_collision"],
            "strain": full.get("run.strain", base["run"]["strain"]),
            "transient": full.get("measure.transient_strain", base["measure"]["transient_strain"]),
            "every": base["measure"]["every"], "e": base["contact"]["restitution"]}


def velocity_fluctuation(nu: float) -> float:
    """The experiment's initial fluctuation for this nu (group e080), interpolated in between."""
    e080 = next(s for s in fig2_experiment()["sweep"] if s["name"] == "e080")
    nus = e080["zip"]["particles.solids_fraction"]
    vfs = e080["zip"]["particles.velocity_fluctuation"]
    return float(np.interp(nu, nus, vfs))


def scene(nu: float, n: int, k_star: float, spc: float, strain: float, transient: float, every: int = 20,
          tangential: str = "none", friction: float = 0.0, seed: int | None = None,
          max_overlap: float | None = None, order: str | None = None) -> dict:
    """The Fig 2 base scene with the given settings (a dict; tomlemit writes it)."""
    doc = copy.deepcopy(fig2_experiment()["base"])
    doc["scene"]["name"] = f"bench nu={nu:g} N={n} k*={k_star:g} dt=t_c/{spc:g}"
    if seed is not None:
        doc["scene"]["seed"] = seed
    doc["particles"].update(count=int(n), solids_fraction=float(nu), velocity_fluctuation=velocity_fluctuation(nu))
    if order is not None:
        doc["particles"]["order"] = order
    doc["contact"].update(k_star=float(k_star), tangential=tangential)
    if tangential != "none":
        doc["contact"]["friction"] = float(friction)
    doc["run"].update(strain=float(strain), steps_per_collision=float(spc))
    if max_overlap is not None:
        doc["run"]["max_overlap"] = float(max_overlap)
    doc["measure"].update(every=int(every), transient_strain=float(transient))
    return doc


def dt_of(doc: dict) -> float:
    """The engine's time step for a linear-law scene: t_c / steps_per_collision (run_scene.cpp)."""
    p = run_bench.scene_params(doc["particles"]["solids_fraction"], 0.0, e=doc["contact"]["restitution"],
                               n=doc["particles"]["count"], k_star=doc["contact"]["k_star"],
                               steps_per_collision=doc["run"]["steps_per_collision"])
    return p["dt"]


# ---------------------------------------------------------------------------------------------
# One run and its cost


def run_scene(workdir: Path, doc: dict, threads: int = 1, out_h5: bool = False, env_extra: dict | None = None,
              wrapper: list[str] = (), args: list[str] = ()) -> dict:
    """`bagnold run` on `doc`; returns the summary plus proc_wall_s and max_rss_kb of the child.

    Max RSS comes from /usr/bin/time (GNU time, %M) around the engine: the rusage of a child
    forked straight from this Python process would include the forked copy of the interpreter
    (~70 MB with numpy), because Linux keeps the RSS high-water mark across execve. Without
    /usr/bin/time, os.wait4's ru_maxrss is used and flagged (rss_includes_fork = True).
    """
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "scene.toml").write_text(tomlemit.dumps(doc))
    timed = not wrapper and Path(GNU_TIME).exists()
    if timed:
        wrapper = [GNU_TIME, "-f", "%M", "-o", "max_rss_kb.txt"]
    cmd = list(wrapper) + [str(bagnold_exe()), "run", "scene.toml", "--summary", "summary.json",
                           "--threads", str(threads), "--quiet"]
    if out_h5:
        cmd += ["--out", "state.h5"]
    cmd += list(args)
    env = dict(os.environ) | (env_extra or {})
    t0 = time.perf_counter()
    with open(workdir / "stderr.txt", "w") as err:
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=subprocess.DEVNULL, stderr=err, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"bagnold run failed (exit {proc.returncode}) in {workdir}: "
                           f"{(workdir / 'stderr.txt').read_text().strip()[-800:]}")
    s = json.loads((workdir / "summary.json").read_text())
    s.pop("final_particles", None)
    s["proc_wall_s"] = wall
    s["max_rss_kb"] = int((workdir / "max_rss_kb.txt").read_text().split()[-1]) if timed else usage.ru_maxrss
    s["rss_includes_fork"] = not timed
    s["cpu_s"] = usage.ru_utime + usage.ru_stime
    return s


def steady(s: dict, name: str) -> tuple[float, float]:
    v = s["steady"][name]
    return float(v["mean"]), float(v["stderr"])


# ---------------------------------------------------------------------------------------------
# Budget, load, files


class Budget:
    """Planned and measured seconds per section; printed as each section ends and at the end."""

    def __init__(self, total_limit_s: float):
        self.limit = total_limit_s
        self.rows: list[dict] = []
        self.t0 = time.perf_counter()

    def section(self, name: str, planned_s: float):
        budget = self

        class _S:
            def __enter__(self):
                self.t = time.perf_counter()
                self.load = os.getloadavg()
                print(f"\n== {name} (budget {planned_s:.0f} s, load {self.load[0]:.2f}) ==", flush=True)
                return self

            def __exit__(self, *exc):
                used = time.perf_counter() - self.t
                budget.rows.append({"section": name, "planned_s": planned_s, "measured_s": used,
                                    "load_start": self.load[0], "load_end": os.getloadavg()[0],
                                    "ok": exc[0] is None})
                print(f"-- {name}: {used:.0f} s of {planned_s:.0f} s budgeted "
                      f"(total so far {budget.elapsed():.0f} s)", flush=True)
                return False

        return _S()

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def table(self) -> str:
        lines = [f"{'section':<34} {'budget s':>9} {'measured s':>11} {'load':>11}"]
        for r in self.rows:
            lines.append(f"{r['section']:<34} {r['planned_s']:9.0f} {r['measured_s']:11.1f} "
                         f"{r['load_start']:5.2f}-{r['load_end']:<5.2f}{'' if r['ok'] else '  FAILED'}")
        lines.append(f"{'total':<34} {sum(r['planned_s'] for r in self.rows):9.0f} {self.elapsed():11.1f}"
                     f"   (limit {self.limit:.0f} s)")
        return "\n".join(lines)


def write_csv(path: Path, rows: list[dict], keys: list[str] | None = None) -> None:
    keys = keys or list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})


def median(xs) -> float:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.median(xs)) if xs else float("nan")


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]
