#!/usr/bin/python3
"""`make bench`: engine throughput (Google Benchmark) and the Bagnold / LAMMPS side-by-side.

Outputs (reports/performance/): benchmarks.json (the Google Benchmark JSON), lammps_comparison.json
(one row per scene x engine x threads), README.md or --readme NAME (how produced, the machine).
The comparison table is printed on stdout. `make bench` runs this through report.py, which
passes a shorter strain and --readme side_by_side.md.

The side-by-side scene: 1000 monodisperse spheres (d = 1, rho_p = 1) in a simple-shear cell at
gamma_dot = 1, linear spring-dashpot with restitution e = 0.8 and k_star = k/(rho_p d^3 gamma_dot^2)
= 1e5, optional tangential spring kt = (2/7) kn with Coulomb friction mu and no tangential
dashpot, dt = t_c/50, stress sampled every 20 steps. The SAME scene is run by
  - Bagnold: `bagnold run scene.toml --summary s.json` (Lees-Edwards cell);
  - LAMMPS:  `lmp -in in.shear` (triclinic cell sheared by `fix deform xy erate` with `remap v`),
    started from Bagnold's own initial packing and velocities (a few steps into its run).

Mapping of the contact law onto LAMMPS `pair_style gran/hooke[/history] Kn Kt gamma_n gamma_t
xmu dampflag` (LAMMPS docs, pair_gran.html, 29 Sep 2021):
    F_n = Kn delta n_ij - m_eff gamma_n v_n        (force/length Kn; gamma_n is per unit m_eff,
    F_t = -(Kt Delta s_t + m_eff gamma_t v_t)      units 1/time; dampflag 0 switches gamma_t off)
Bagnold's linear law (engine/include/bagnold/contact/linear.hpp, REFERENCES.md sec. 3):
    f_n = k delta + c d(delta)/dt,  c = 2 zeta sqrt(k m_eff),  zeta = -ln e / sqrt(pi^2 + ln^2 e)
Hence Kn = k, gamma_n = c / m_eff = 2 zeta sqrt(k / m_eff) for the (monodisperse) pair reduced
mass m_eff = m/2, Kt = (2/7) k (Bagnold's default kt/kn), gamma_t = 0 and dampflag = 0 (Bagnold's
tangential spring has no dashpot by default), xmu = mu. For mu = 0 the history-free gran/hooke is
used (xmu = 0 zeroes its tangential force, as Bagnold's NoTangential).
Known residual differences (both small; see the README): LAMMPS caps |F_t| by xmu |F_n| even while
the dashpot pulls (F_n < 0), Bagnold releases the spring then; LAMMPS hooke/history projects the
stored shear displacement onto the tangent plane without rescaling it to its old length.

Lees-Edwards vs the deforming cell: with `fix deform ... remap v` an atom crossing a periodic
boundary in y has its x velocity changed by the box's tilt rate d(xy)/dt = gamma_dot L_y, and its
image above is displaced by the tilt xy; that is exactly the sliding-brick (Lees-Edwards)
boundary (LAMMPS docs fix_deform.html, "remap v"; Evans & Morriss 1990 ch. 6). Atom positions
are not remapped affinely (remap v, not remap x), so the bulk sees no body force. The initial
tilt is set to Bagnold's Lees-Edwards offset, so the copied state is the same periodic system.

Stress and temperature from LAMMPS: `compute T all temp/deform` subtracts the streaming velocity
u_x = gamma_dot (y - y_lo) implied by the box deformation rate (compute_temp_deform.html); its
vector is sum m C_a C_b (no factor 1/2; compute_temp.html). `compute P all pressure T` is
P_ab = [sum m C_a C_b + sum_pairs r_ab F_b] / V (compute_pressure.html: positive in compression,
kinetic part from the temperature compute's vector). That is Walton's/Bagnold's tensor
(engine/include/bagnold/run/shear_observables.hpp). Non-dimensional by rho_p d^2 gamma_dot^2 = 1
(units lj, d = rho_p = gamma_dot = 1). S = -P_xy, P = trace/3, T* = trace(sum m C C) / (3 M).
LAMMPS's streaming profile is zero at y_lo, Bagnold's at the box centre; the copied velocities
are shifted by +gamma_dot L_y / 2 in x (a uniform Galilean boost: relative velocities, images and
stresses are unchanged).

Statistical errors: the engine's blocking rule (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91, 461,
extrapolated from the last level with >= 4 blocks; engine/include/bagnold/stats/block_average.hpp)
on the samples after the transient strain. Bagnold's mean, stderr and dof are read from its
summary; the LAMMPS series go through the exact Python mirror of that rule
(engine/bench/stderr_estimators.py engine_rule_full), so both engines' errors are the same
estimator. The stderr has few dof (3-6), so the agreement verdict "within z = 2 combined standard
errors" uses the Student-t factor k of bagnold_pipeline.checks.k_factor (Welch-Satterthwaite dof
of the two engines' stderrs), as the scorecard does.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
LMP = "/usr/bin/lmp"
for _p in (str(Path(__file__).resolve().parent), str(ROOT / "engine" / "python")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import stderr_estimators  # noqa: E402  (engine/bench: the Python mirror of the engine's rule)
from bagnold_pipeline.checks import k_factor  # noqa: E402

AGREEMENT_Z = 2.0  # verdict at the confidence of +-2 sigma, as the scorecard's checks

# ---------------------------------------------------------------------------------------------
# Statistics


def block_average(x, min_blocks: int = 4) -> dict:
    """Mean, standard error and its dof of a correlated series by the engine's rule (module
    docstring): stderr_estimators.engine_rule_full, the exact mirror of engine/src/stats/
    block_average.cpp (stderr_calibration.py checks the two agree on the engine's own series)."""
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        raise ValueError(f"block_average: need at least 2 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise ValueError("block_average: the series has non-finite samples")
    r = stderr_estimators.engine_rule_full(x, min_blocks)
    return {"mean": float(x.mean()), "stderr": float(r["se"]), "dof": float(r["dof"]),
            "block_size": int(r["block_size"]), "n_blocks": int(r["n_blocks"]), "plateau": bool(r["plateau"])}


# ---------------------------------------------------------------------------------------------
# The scene and its parameters


def damping_ratio(e: float) -> float:
    """zeta for restitution e of a linear spring-dashpot (REFERENCES.md sec. 3)."""
    l = math.log(e)
    return -l / math.sqrt(math.pi ** 2 + l * l)


def sphere_mass(d: float = 1.0, rho: float = 1.0) -> float:
    return rho * math.pi / 6.0 * d ** 3


def contact_time(k: float, m_eff: float, e: float) -> float:
    z = damping_ratio(e)
    return math.pi / (math.sqrt(k / m_eff) * math.sqrt(1.0 - z * z))


def lammps_gran_coeffs(k: float, e: float, m_eff: float, mu: float) -> dict:
    """Arguments of pair_style gran/hooke[/history] for Bagnold's linear law (module docstring)."""
    return {"Kn": k, "Kt": 2.0 / 7.0 * k, "gamma_n": 2.0 * damping_ratio(e) * math.sqrt(k / m_eff),
            "gamma_t": 0.0, "xmu": mu, "dampflag": 0}


def scene_params(nu: float, mu: float, e: float = 0.8, n: int = 1000, k_star: float = 1.0e5,
                 steps_per_collision: float = 50.0, every: int = 20) -> dict:
    d = rho = gamma_dot = 1.0
    k = k_star * rho * d ** 3 * gamma_dot ** 2
    m_eff = 0.5 * sphere_mass(d, rho)
    return {"name": f"shear_nu{nu:g}_mu{mu:g}", "n": n, "nu": nu, "mu": mu, "e": e, "k_star": k_star,
            "k": k, "m_eff": m_eff, "shear_rate": gamma_dot, "dt": contact_time(k, m_eff, e) / steps_per_collision,
            "steps_per_collision": steps_per_collision, "every": every}


def bagnold_toml(p: dict, strain: float, transient: float, seed: int = 2024) -> str:
    tangential = 'tangential = "spring"\nfriction = {:g}'.format(p["mu"]) if p["mu"] > 0 else 'tangential = "none"'
    return f"""[scene]
name = "{p['name']} (make bench, side-by-side with LAMMPS)"
dimension = 3
seed = {seed}

[particles]
count = {p['n']}
diameter = 1.0
density = 1.0
solids_fraction = {p['nu']}
velocity_fluctuation = 0.5

[box]
boundary = "lees_edwards"
aspect = [1.0, 1.0, 1.0]
shear_rate = {p['shear_rate']}

[contact]
normal = "linear"
restitution = {p['e']}
k_star = {p['k_star']}
{tangential}

[run]
strain = {strain}
steps_per_collision = {p['steps_per_collision']}
skin = 0.1

[measure]
every = {p['every']}
transient_strain = {transient}
"""


# ---------------------------------------------------------------------------------------------
# LAMMPS input


def write_lammps_data(path: Path, x, v, box_length, tilt: float, diameter: float = 1.0,
                      density: float = 1.0, shear_rate: float = 1.0) -> None:
    """Atoms (atom_style sphere) in a triclinic box [-L/2, L/2)^3 with xy tilt.

    x, v are Bagnold's (centre-referenced streaming profile); v_x is shifted by +gamma_dot L_y/2
    to LAMMPS's y_lo-referenced profile (module docstring).
    """
    x = np.asarray(x, float)
    v = np.asarray(v, float).copy()
    L = np.asarray(box_length, float)
    if x.shape != v.shape or x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"x and v must both be (N, 3), got {x.shape} and {v.shape}")
    if not (np.isfinite(x).all() and np.isfinite(v).all()):
        raise ValueError("non-finite positions or velocities")
    v[:, 0] += shear_rate * L[1] / 2.0
    lo, hi = -L / 2.0, L / 2.0
    tilt = (tilt + L[0] / 2.0) % L[0] - L[0] / 2.0  # LAMMPS wants |xy| <= L_x / 2
    lines = ["LAMMPS data file written by engine/bench/run_bench.py", "",
             f"{len(x)} atoms", "1 atom types", "",
             f"{lo[0]:.16g} {hi[0]:.16g} xlo xhi", f"{lo[1]:.16g} {hi[1]:.16g} ylo yhi",
             f"{lo[2]:.16g} {hi[2]:.16g} zlo zhi", f"{tilt:.16g} 0 0 xy xz yz", "",
             "Atoms # sphere", ""]
    lines += [f"{i + 1} 1 {diameter:.16g} {density:.16g} {xi[0]:.16g} {xi[1]:.16g} {xi[2]:.16g}"
              for i, xi in enumerate(x)]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} {vi[0]:.16g} {vi[1]:.16g} {vi[2]:.16g} 0 0 0" for i, vi in enumerate(v)]
    path.write_text("\n".join(lines) + "\n")


def write_lammps_input(path: Path, data_file: str, p: dict, steps: int, samples_file: str,
                       skin: float = 0.1) -> None:
    c = lammps_gran_coeffs(p["k"], p["e"], p["m_eff"], p["mu"])
    style = "gran/hooke/history" if p["mu"] > 0 else "gran/hooke"
    every = p["every"]
    text = f"""# {p['name']}: written by engine/bench/run_bench.py (mapping: its module docstring)
units           lj
atom_style      sphere
dimension       3
boundary        p p p
comm_modify     vel yes
read_data       {data_file}

pair_style      {style} {c['Kn']:.16g} {c['Kt']:.16g} {c['gamma_n']:.16g} {c['gamma_t']:.16g} {c['xmu']:.16g} {c['dampflag']}
pair_coeff      * *
neighbor        {skin} bin
neigh_modify    delay 0 every 1 check yes

timestep        {p['dt']:.16g}
fix             integrate all nve/sphere
fix             shear all deform 1 xy erate {p['shear_rate']:.16g} remap v

compute         T all temp/deform
compute         P all pressure T
fix             samples all ave/time {every} 1 {every} c_P[1] c_P[2] c_P[3] c_P[4] c_P[5] c_P[6] c_T[1] c_T[2] c_T[3] file {samples_file} format " %.15g"

thermo_style    custom step atoms temp press
thermo_modify   temp T
thermo          {max(every, steps // 10)}
run             {steps}
"""
    path.write_text(text)


def read_lammps_samples(path: Path) -> np.ndarray:
    """Rows of (step, pxx, pyy, pzz, pxy, pxz, pyz, KExx, KEyy, KEzz) from the fix ave/time file."""
    rows = [list(map(float, line.split())) for line in path.read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    a = np.array(rows, dtype=float)
    if a.ndim != 2 or a.shape[1] != 10:
        raise ValueError(f"{path}: expected 10 columns per sample, got shape {a.shape}")
    return a


def lammps_observables(samples: np.ndarray, p: dict, transient_strain: float) -> dict:
    """S, P, T* (Bagnold's definitions, module docstring) with block-averaged errors."""
    strain = samples[:, 0] * p["dt"] * p["shear_rate"]
    keep = samples[strain >= transient_strain]
    if len(keep) < 16:
        raise ValueError(f"only {len(keep)} LAMMPS samples after strain {transient_strain}: run longer")
    scale = 1.0 * 1.0 ** 2 * p["shear_rate"] ** 2  # rho_p d^2 gamma_dot^2
    total_mass = p["n"] * sphere_mass()
    series = {
        "S": -keep[:, 4] / scale,
        "P": keep[:, 1:4].sum(axis=1) / 3.0 / scale,
        "T": keep[:, 7:10].sum(axis=1) / (3.0 * total_mass) / p["shear_rate"] ** 2,
    }
    return {name: block_average(s) for name, s in series.items()} | {"n_samples": int(len(keep))}


def parse_lammps_loop(log_text: str) -> tuple[float, int, int, int]:
    """(loop seconds, procs, steps, atoms) from LAMMPS's 'Loop time of ...' line."""
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log_text)
    if not m:
        raise ValueError("no 'Loop time of' line in the LAMMPS log: the run did not finish")
    return float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))


# Serial runs of both engines are pinned to one CPU (the same one): on this project's 2-vCPU
# machines the two vCPUs were measured to differ in speed, by 35-45 % and not always the same
# one faster (the same 1-thread run: 7.6e7 vs 4.3-5.0e7 particle-steps/s on vCPU 0 vs 1 one
# hour, 5.4e7 vs 7.3e7 the next; `cpu_rates` below repeats the probe on every run), so an
# unpinned serial run was timed on whichever vCPU the scheduler picked.
PIN_CPU = "0"


def pinned(cmd: list[str], workers: int) -> list[str]:
    """cmd run on PIN_CPU when it is serial and taskset exists (util-linux); else unchanged."""
    if workers == 1 and shutil.which("taskset"):
        return ["taskset", "-c", PIN_CPU] + cmd
    return cmd


def run_lammps(workdir: Path, p: dict, x, v, box_length, tilt: float, steps: int, nprocs: int = 1) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    write_lammps_data(workdir / "data.lmp", x, v, box_length, tilt, shear_rate=p["shear_rate"])
    write_lammps_input(workdir / "in.shear", "data.lmp", p, steps, "samples.txt")
    cmd = pinned([LMP, "-in", "in.shear", "-log", "log.lammps", "-screen", "none"], nprocs)
    env = dict(os.environ)
    if nprocs > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(nprocs)] + cmd
        if os.geteuid() == 0:  # containers run as root; OpenMPI refuses without this opt-in
            env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    r = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, env=env)
    log = (workdir / "log.lammps").read_text() if (workdir / "log.lammps").exists() else ""
    if r.returncode != 0:
        tail = "\n".join((log or r.stdout + r.stderr).splitlines()[-15:])
        raise RuntimeError(f"LAMMPS failed (exit {r.returncode}) in {workdir}:\n{tail}")
    loop, procs, nsteps, atoms = parse_lammps_loop(log)
    if atoms != len(x):
        raise RuntimeError(f"LAMMPS lost atoms: {atoms} of {len(x)} left ({workdir}/log.lammps)")
    return {"loop_s": loop, "procs": procs, "steps": nsteps, "atoms": atoms,
            "samples": read_lammps_samples(workdir / "samples.txt")}


# ---------------------------------------------------------------------------------------------
# Bagnold


def bagnold_exe() -> Path:
    build = Path(os.environ.get("BAGNOLD_BUILD", ROOT / "build"))
    return build / "bin" / "bagnold"


def run_bagnold(workdir: Path, toml: str, threads: int, extra: list[str] = (), out_h5: bool = False) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "scene.toml").write_text(toml)
    cmd = [str(bagnold_exe()), "run", "scene.toml", "--summary", "summary.json", "--threads", str(threads), "--quiet"]
    if out_h5:
        cmd += ["--out", "state.h5"]
    cmd += [a for kv in extra for a in ("--set", kv)]
    cmd = pinned(cmd, threads)
    r = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"bagnold run failed (exit {r.returncode}) in {workdir}: {r.stderr.strip()}")
    return json.loads((workdir / "summary.json").read_text())


def bagnold_initial_state(workdir: Path, toml: str) -> tuple:
    """Bagnold's initial packing a few steps in (positions, velocities, box, Lees-Edwards offset)."""
    import h5py  # only the side-by-side needs it

    run_bagnold(workdir, toml, 1, ["run.strain=0.001", "measure.every=1", "measure.transient_strain=0.0"], out_h5=True)
    with h5py.File(workdir / "state.h5", "r") as f:
        x, v = f["final/x"][...], f["final/v"][...]
        offset = float(f["final"].attrs["lees_edwards_offset"])
    box = json.loads((workdir / "summary.json").read_text())["box"]
    return x, v, box, offset


# ---------------------------------------------------------------------------------------------
# The comparison


def row(scene: str, engine: str, threads: int, p: dict, speed: float, obs: dict, **extra) -> dict:
    r = {"scene": scene, "engine": engine, "threads": threads, "n_particles": p["n"], "nu": p["nu"], "e": p["e"],
         "mu": p["mu"], "k_star": p["k_star"], "dt": p["dt"], "particle_steps_per_s": speed}
    for name in ("S", "P", "T"):
        r[name] = obs[name]["mean"]
        r[name + "_err"] = obs[name]["stderr"]
        r[name + "_dof"] = obs[name].get("dof")  # None from an engine summary without "dof"
        r[name + "_plateau"] = obs[name]["plateau"]
    r.update(extra)
    return r


def bagnold_obs(summary: dict) -> dict:
    st = summary["steady"]
    return {"S": st["S"], "P": st["P"], "T": st["T_star"]}


def interleaved_serial_speeds(work: Path, p: dict, x, v, box, offset, reps: int, strain: float) -> dict:
    """Serial particle-steps/s of both engines from `reps` short runs (`strain`) alternating
    Bagnold, LAMMPS, Bagnold, ... on the same pinned CPU: the speed of a vCPU here drifts by tens
    of per cent within minutes, and one long run of each engine in sequence let that drift into
    the ratio."""
    out = {"bagnold": [], "lammps": []}
    steps = math.ceil(strain / (p["shear_rate"] * p["dt"]) - 1e-9)
    for r in range(reps):
        s = run_bagnold(work / f"speed_b{r}", bagnold_toml(p, strain, 0.5 * strain), 1)
        out["bagnold"].append(s["particle_steps_per_s"])
        lr = run_lammps(work / f"speed_l{r}", p, x, v, box, offset, steps, 1)
        out["lammps"].append(lr["atoms"] * lr["steps"] / lr["loop_s"])
    return out


def compare_scene(work: Path, nu: float, mu: float, strain: float, transient: float, threads: list[int],
                  lammps_procs: list[int], parallel_strain: float, log=print, speed_reps: int = 3,
                  speed_strain: float = 2.0) -> list[dict]:
    """Rows for one scene. 1 thread / 1 rank run `strain` for the stresses; their speed is the
    median of `speed_reps` interleaved short runs (interleaved_serial_speeds; the long run's own
    rate is kept as long_run_particle_steps_per_s). Parallel runs (timing first) run
    `parallel_strain` (their S, P, T* have correspondingly larger errors)."""
    p = scene_params(nu, mu)
    toml = bagnold_toml(p, strain, transient)
    rows = []
    for t in threads:
        run_strain = strain if t == 1 else parallel_strain
        s = run_bagnold(work / p["name"] / f"bagnold_t{t}", bagnold_toml(p, run_strain, transient), t)
        if abs(s["dt"] - p["dt"]) > 1e-12 * p["dt"]:
            raise RuntimeError(f"time steps differ: Bagnold {s['dt']} vs this script's t_c/50 = {p['dt']}")
        rows.append(row(p["name"], "bagnold", t, p, s["particle_steps_per_s"], bagnold_obs(s),
                        steps=s["steps"], wall_s=s["wall_s"], strain=run_strain, transient_strain=transient))
        log(f"  bagnold  {p['name']} threads={t}: {s['particle_steps_per_s']:.3g} particle-steps/s")
    x, v, box, offset = bagnold_initial_state(work / p["name"] / "initial", toml)
    for n in lammps_procs:
        run_strain = strain if n == 1 else parallel_strain
        steps = math.ceil(run_strain / (p["shear_rate"] * p["dt"]) - 1e-9)
        r = run_lammps(work / p["name"] / f"lammps_np{n}", p, x, v, box, offset, steps, n)
        obs = lammps_observables(r["samples"], p, transient)
        speed = r["atoms"] * r["steps"] / r["loop_s"]
        rows.append(row(p["name"], "lammps", n, p, speed, obs, steps=r["steps"], wall_s=r["loop_s"], strain=run_strain,
                        transient_strain=transient, parallel="MPI ranks" if n > 1 else "serial"))
        log(f"  lammps   {p['name']} ranks={n}: {speed:.3g} particle-steps/s")
    if speed_reps > 0:
        speeds = interleaved_serial_speeds(work / p["name"] / "speed", p, x, v, box, offset, speed_reps, speed_strain)
        for r in rows:
            if r["threads"] == 1:
                reps = speeds[r["engine"]]
                r["long_run_particle_steps_per_s"] = r["particle_steps_per_s"]
                r["particle_steps_per_s"] = float(np.median(reps))
                r["speed_reps"] = reps
                r["speed_rule"] = (f"median of {len(reps)} interleaved serial runs of strain {speed_strain}, "
                                   f"pinned to CPU {PIN_CPU}")
        log(f"  serial speeds, interleaved: bagnold {[f'{x:.3g}' for x in speeds['bagnold']]}, "
            f"lammps {[f'{x:.3g}' for x in speeds['lammps']]}")
    return rows


def agreement(rows: list[dict]) -> list[dict]:
    """Per scene and quantity: z = (Bagnold - LAMMPS) / sqrt(err_B^2 + err_L^2), both engines' 1-thread
    rows; agree = |z| <= k, k the Student-t factor at the confidence of AGREEMENT_Z sigma with the
    Welch-Satterthwaite dof of the two stderrs (k = z when neither has a dof)."""
    out = []
    for scene in sorted({r["scene"] for r in rows}):
        b = next(r for r in rows if r["scene"] == scene and r["engine"] == "bagnold" and r["threads"] == 1)
        l = next(r for r in rows if r["scene"] == scene and r["engine"] == "lammps" and r["threads"] == 1)
        for q in ("S", "P", "T"):
            comb = math.hypot(b[q + "_err"], l[q + "_err"])
            parts = [(b[q + "_err"], b.get(q + "_dof")), (l[q + "_err"], l.get(q + "_dof"))]
            z = (b[q] - l[q]) / comb if comb > 0 else float("inf")
            k = k_factor(AGREEMENT_Z, *parts)
            out.append({"scene": scene, "quantity": q, "bagnold": b[q], "lammps": l[q], "difference": b[q] - l[q],
                        "combined_err": comb, "z": z, "bagnold_dof": parts[0][1], "lammps_dof": parts[1][1],
                        "k": k, "agree": bool(abs(z) <= k),
                        "relative_difference": (b[q] - l[q]) / l[q],
                        "speed_ratio_bagnold_over_lammps": b["particle_steps_per_s"] / l["particle_steps_per_s"]})
    return out


def print_table(rows: list[dict], agree: list[dict]) -> str:
    ref = {(r["scene"]): r["particle_steps_per_s"] for r in rows if r["engine"] == "lammps" and r["threads"] == 1}
    head = f"{'scene':<18} {'engine':<8} {'thr':>3} {'p-steps/s':>10} {'ratio':>6}  {'S +- err':>17}  {'P +- err':>17}  {'T* +- err':>17}"
    lines = [head, "-" * len(head)]
    for r in rows:
        ratio = r["particle_steps_per_s"] / ref[r["scene"]] if r["scene"] in ref else float("nan")
        cells = "  ".join(f"{r[q]:8.4f} +- {r[q + '_err']:6.4f}" for q in ("S", "P", "T"))
        lines.append(f"{r['scene']:<18} {r['engine']:<8} {r['threads']:>3} {r['particle_steps_per_s']:10.3g} {ratio:6.2f}  {cells}")
    lines += ["", "ratio = particle-steps/s relative to serial LAMMPS on the same scene",
              "Bagnold (1 thread) - LAMMPS (serial), in combined standard errors; OK if |z| <= k, k the",
              f"Student-t factor at the confidence of {AGREEMENT_Z:g} sigma with the Welch-Satterthwaite dof of the two stderrs:"]
    for a in agree:
        dofs = "/".join("-" if d is None else f"{d:.0f}" for d in (a["bagnold_dof"], a["lammps_dof"]))
        lines.append(f"  {a['scene']:<18} {a['quantity']:<2} diff {a['difference']:+.4f} ({100 * a['relative_difference']:+.1f} %)"
                     f"  = {a['z']:+.2f} combined s.e.  (dof {dofs}, k = {a['k']:.2f})  {'OK' if a['agree'] else 'DIFFERS'}")
    text = "\n".join(lines)
    print(text)
    return text


# ---------------------------------------------------------------------------------------------
# Google Benchmark


def bench_engine_exe() -> Path:
    return Path(os.environ.get("BAGNOLD_BUILD", ROOT / "build")) / "bin" / "bench_engine"


def run_benchmarks(out: Path, quick: bool) -> dict:
    exe = bench_engine_exe()
    if not exe.exists():
        raise RuntimeError(f"{exe} not found: build with -DBAGNOLD_BENCH=ON (libbenchmark-dev)")
    args = [str(exe), f"--benchmark_out={out}", "--benchmark_out_format=json"]
    if quick:
        args += ["--warmup_strain=0.3", "--benchmark_min_time=0.05", "--benchmark_repetitions=1"]
    else:
        args += ["--benchmark_min_time=0.3", "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"]
    subprocess.run(args, check=True)
    return json.loads(out.read_text())


def sync_probe(min_time: float = 0.1) -> dict | None:
    """The 2-member thread team's fork-join and barrier, microseconds (bench_engine BM_Team*):
    they follow the cache line round trip between the vCPUs, which varies with the host.
    None only when bench_engine was not built; a failing run raises."""
    exe = bench_engine_exe()
    if not exe.exists():
        return None
    r = subprocess.run([str(exe), "--benchmark_filter=BM_Team", f"--benchmark_min_time={min_time}",
                        "--benchmark_format=json"], capture_output=True, text=True, check=True)
    by = {b["run_name"].split("/")[0]: b for b in json.loads(r.stdout)["benchmarks"]}
    return {"fork_join_us": by["BM_TeamForkJoin"]["real_time"], "barrier_us": by["BM_TeamBarrier"]["s_per_barrier"] * 1e6}


def benchmark_figures(bench: dict) -> dict:
    """Median particle-steps/s per benchmark/threads, thread scaling, smooth vs general-kernel ratio."""
    med = {}
    for b in bench["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if "particle_steps_per_s" not in b:  # the thread team's synchronisation (BM_Team*)
            continue
        med.setdefault(b["run_name"], []).append(b["particle_steps_per_s"])
    med = {k: float(np.median(v)) for k, v in med.items()}
    fig = {"median_particle_steps_per_s": med, "thread_scaling_1_to_2": {}, "smooth_over_general_mu0": {}}
    for name, val in med.items():
        if "/threads:1" in name and name.replace("/threads:1", "/threads:2") in med:
            fig["thread_scaling_1_to_2"][name.split("/")[0]] = med[name.replace("/threads:1", "/threads:2")] / val
    for t in (1, 2):
        s = med.get(f"BM_ShearSmooth_nu030/threads:{t}/real_time")
        g = med.get(f"BM_ShearGeneralKernelMu0_nu030/threads:{t}/real_time")
        if s and g:
            fig["smooth_over_general_mu0"][f"threads:{t}"] = s / g
    return fig


# ---------------------------------------------------------------------------------------------


def cpu_rates(work: Path) -> dict:
    """The same short 1-thread Bagnold run (1000 smooth spheres, nu 0.3, strain 0.5) pinned to
    each CPU in turn: particle-steps/s by CPU, to show how alike the CPUs are."""
    if not shutil.which("taskset"):
        return {}
    p = scene_params(0.3, 0.0)
    out = {}
    for cpu in range(os.cpu_count() or 1):
        d = work / f"cpu{cpu}"
        d.mkdir(parents=True, exist_ok=True)
        (d / "scene.toml").write_text(bagnold_toml(p, 0.5, 0.2))
        cmd = ["taskset", "-c", str(cpu), str(bagnold_exe()), "run", "scene.toml", "--summary", "summary.json",
               "--quiet"]
        if subprocess.run(cmd, cwd=d, capture_output=True).returncode == 0:
            out[str(cpu)] = json.loads((d / "summary.json").read_text())["particle_steps_per_s"]
    return out


def machine() -> dict:
    cpu = "unknown"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    lmp_version = subprocess.run([LMP, "-h"], capture_output=True, text=True).stdout.splitlines()[1].strip()
    return {"nproc": os.cpu_count(), "cpu": cpu, "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "commit": commit + ("+dirty" if dirty else ""), "load_average": os.getloadavg(), "kernel": platform.release(),
            "lammps": lmp_version}


def write_readme(path: Path, info: dict, args, table: str, figs: dict, info_end: dict) -> None:
    scal = "\n".join(f"  {k}: x{v:.2f}" for k, v in figs["thread_scaling_1_to_2"].items())
    kern = "\n".join(f"  {k}: {v:.2f}" for k, v in figs["smooth_over_general_mu0"].items())
    med = "\n".join(f"  {k:<52} {v:10.4g}" for k, v in figs["median_particle_steps_per_s"].items())
    text = f"""# Performance: engine benchmarks and the LAMMPS side-by-side

Produced by `make bench` (engine/bench/run_bench.py{' --quick' if args.quick else ''}) on {info['date_utc']},
commit {info['commit']}.
Machine: {info['nproc']} logical CPUs, {info['cpu']}, Linux {info['kernel']}; {info['lammps']}.
Load average at start {tuple(round(x, 2) for x in info['load_average'])}, at end
{tuple(round(x, 2) for x in info_end['load_average'])} (the machine is shared: 2-thread numbers
are only meaningful when the load is below ~1).

Files: `benchmarks.json` (Google Benchmark JSON of build/bin/bench_engine; medians over
repetitions),
`lammps_comparison.json` (a list of rows: scene, engine, threads, n_particles, nu, e, mu,
particle_steps_per_s, S, S_err, S_dof, P, P_err, P_dof, T, T_err, T_dof, ...), `lammps_agreement.json`
(per scene and quantity the Bagnold - LAMMPS difference in combined standard errors z, the
Student-t factor k and the verdict |z| <= k, the benchmark figures and the machine at start and
end). Errors: the engine's blocking rule for both engines (LAMMPS series through its Python
mirror, engine/bench/stderr_estimators.py), dof 3-6 per stderr.

Serial runs of both engines are pinned to CPU {PIN_CPU} (taskset); the serial speeds in the table
are medians of {1 if args.quick else 3} interleaved short runs per engine (Bagnold, LAMMPS, Bagnold, ...;
`speed_reps` in lammps_comparison.json), the stresses come from the one long run of each. The same 1-thread run pinned
to each CPU, particle-steps/s: {info.get('one_thread_rate_by_cpu', {})}.

Side-by-side: strain {args.strain} (transient {args.transient} discarded), 1000 spheres,
e = 0.8, k_star = 1e5, dt = t_c/50, sampled every 20 steps; the scene mapping, the
LAMMPS input and the stress definitions are documented in engine/bench/run_bench.py.

```
{table}
```

Google Benchmark medians, particle-steps/s:
```
{med}
```

Thread scaling 1 -> 2 (Google Benchmark medians, particle-steps/s ratio):
{scal}

Smooth-sphere specialisation over the general frictional kernel at mu = 0 (same physics):
{kern}

Notes for reading the numbers:
- Both engines start from the same state (Bagnold's packing a few steps in), so short runs
  (`--quick`) are strongly correlated and their differences are far below the quoted errors;
  over the full strain the chaotic dynamics decorrelates them within a few strain units, and the
  comparison in combined standard errors is then one between independent estimates.
- 2-thread Bagnold rows and 2-rank LAMMPS rows run the shorter `--parallel-strain`
  ({args.parallel_strain}); they are there for speed, their stresses have larger errors.
- Bagnold's threads are its own team (engine/include/bagnold/thread_team.hpp; a waiting thread
  spins for at most 50 us, then sleeps), not OpenMP: OMP_* variables do not affect it. OpenMPI's
  busy polling can make 2 LAMMPS ranks slow on a loaded 2-core machine.
- LAMMPS here has no OPENMP package; its parallel rows are MPI ranks (mpirun -np 2).
"""
    path.write_text(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short smoke version (~1 minute)")
    ap.add_argument("--strain", type=float, default=None, help="run length of the side-by-side (default 30, quick 0.6)")
    ap.add_argument("--transient", type=float, default=None, help="strain discarded (default 5, quick 0.2)")
    ap.add_argument("--parallel-strain", type=float, default=None,
                    help="run length of the 2-thread / 2-rank runs (default min(strain, 10))")
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "performance")
    ap.add_argument("--skip-benchmarks", action="store_true")
    ap.add_argument("--keep-work", action="store_true", help="copy the run directories to OUT/work")
    ap.add_argument("--readme", default="README.md",
                    help="name of the Markdown file written in OUT (report.py asks for side_by_side.md)")
    ap.add_argument("--lammps-ranks", type=int, nargs="+", default=None,
                    help="LAMMPS MPI rank counts (default: 1; 2 as well in the full run)")
    args = ap.parse_args(argv)
    args.strain = args.strain if args.strain is not None else (0.6 if args.quick else 30.0)
    args.transient = args.transient if args.transient is not None else (0.2 if args.quick else 5.0)
    lammps_ranks = args.lammps_ranks or ([1] if args.quick else [1, 2])
    if args.parallel_strain is None:
        args.parallel_strain = min(args.strain, 10.0)
    if not (args.transient < min(args.strain, args.parallel_strain)):
        ap.error(f"--transient {args.transient} must be below the run strains {args.strain}, {args.parallel_strain}")
    if not Path(LMP).exists():
        print(f"run_bench: {LMP} not found: run `engine/scripts/install_deps.sh bench` (Debian package lammps)",
              file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    info = machine()
    print(f"machine: {info}")

    figs = {"median_particle_steps_per_s": {}, "thread_scaling_1_to_2": {}, "smooth_over_general_mu0": {}}
    if not args.skip_benchmarks:
        print("== Google Benchmark (build/bin/bench_engine) ==", flush=True)
        bench = run_benchmarks(args.out / "benchmarks.json", args.quick)
        figs = benchmark_figures(bench)

    print(f"== Side-by-side with LAMMPS: strain {args.strain}, transient {args.transient} ==", flush=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bagnold_bench_") as tmp:
        info["one_thread_rate_by_cpu"] = cpu_rates(Path(tmp) / "cpu_rates")
        print(f"1-thread rate by CPU: {info['one_thread_rate_by_cpu']}", flush=True)
        for nu in (0.3, 0.5):
            for mu in (0.0, 0.5):
                rows += compare_scene(Path(tmp), nu, mu, args.strain, args.transient, [1, 2], lammps_ranks,
                                      args.parallel_strain, log=lambda s: print(s, flush=True),
                                      speed_reps=1 if args.quick else 3, speed_strain=0.3 if args.quick else 2.0)
        if args.keep_work:
            shutil.copytree(tmp, args.out / "work", dirs_exist_ok=True)
    agree = agreement(rows)
    table = print_table(rows, agree)
    info_end = machine()
    (args.out / "lammps_comparison.json").write_text(json.dumps(rows, indent=1) + "\n")
    (args.out / "lammps_agreement.json").write_text(json.dumps(
        {"agreement": agree, "benchmark_figures": figs, "machine": info, "machine_end": info_end,
         "strain": args.strain, "transient_strain": args.transient, "quick": args.quick}, indent=1) + "\n")
    write_readme(args.out / args.readme, info, args, table, figs, info_end)
    print(f"wrote {args.out}/lammps_comparison.json, lammps_agreement.json, benchmarks.json, {args.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
