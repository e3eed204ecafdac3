"""Stability stress tests of `bagnold run` (issue 7): extreme inputs and blow-up detection
(engine/include/bagnold/run/health_check.hpp), each a run of a few seconds at most, and the quick
mode of engine/bench/stability.py."""
import importlib.util
import json
import pathlib
import subprocess

import h5py
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BLOW_UP = 3  # exit code of a run stopped by the health check (engine/app/commands.hpp)

SHEAR = """
[scene]
seed = 4
[particles]
count = 64
diameter = 1.0
density = 1.0
solids_fraction = 0.3
[box]
boundary = "lees_edwards"
shear_rate = 1.0
[contact]
normal = "linear"
restitution = 0.8
k_star = 1.0e5
[run]
strain = 1.0
[measure]
every = 20
transient_strain = 0.2
"""

# Elastic spheres in a periodic box without shear: nothing feeds energy in, so any growth is the
# integrator's. t_c = pi sqrt(m_eff / k) = 5.08e-3 for k = 1e5, d = rho = 1.
GAS = """
[scene]
seed = 3
[particles]
count = 64
diameter = 1.0
density = 1.0
solids_fraction = 0.3
velocity_fluctuation = 1.0
[box]
boundary = "periodic"
[contact]
normal = "linear"
stiffness = 1.0e5
restitution = 1.0
[run]
time = 5.0
allow_unsafe_dt = true
[measure]
every = 20
"""


def run(exe, tmp_path, text, *sets, name="run"):
    scene = tmp_path / f"{name}.toml"
    scene.write_text(text)
    out, summary = tmp_path / f"{name}.h5", tmp_path / f"{name}.json"
    args = [a for kv in sets for a in ("--set", kv)]
    r = subprocess.run([exe, "run", scene, "--out", out, "--summary", summary, "--quiet", *args],
                       capture_output=True, text=True)
    s = json.loads(summary.read_text()) if summary.exists() else None
    return r, s, out


def test_soft_particles_are_reported_once_then_refused(bagnold_exe, tmp_path):
    # k* = 300: collisions overlap 2-10 % of d (overlap ~ v sqrt(m/k)): reported, not refused
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, "contact.k_star=300", name="soft")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("warning: overlap") == 1, r.stderr  # once on stderr ...
    h = s["health"]
    assert h["warn_overlap"] == 0.02
    assert 0.02 < h["largest_overlap_ratio"] < 0.1
    assert h["checks_above_warn_overlap"] > 1  # ... while every check is counted
    assert any("run.warn_overlap" in w and f"of {h['checks']} checks" in w for w in s["warnings"]), s["warnings"]
    # k* = 3: the first check already sees overlaps of a third of the radius sum
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, "contact.k_star=3", name="softer")
    assert r.returncode == BLOW_UP
    assert s["failure_kind"] == "overlap" and "particles too soft" in r.stderr
    i, j = s["failure_ids"]
    assert f"particles id {i} and id {j}" in r.stderr and f"at step {s['failure_step']}" in r.stderr


def test_stiff_particles_time_step_follows_the_contact_time(bagnold_exe, tmp_path):
    short = "measure.transient_strain=0.0"
    _, soft, _ = run(bagnold_exe, tmp_path, SHEAR, "run.strain=0.05", "contact.k_star=1e4", short, name="k4")
    r, stiff, _ = run(bagnold_exe, tmp_path, SHEAR, "run.strain=0.002", "contact.k_star=1e8", short, name="k8")
    assert r.returncode == 0, r.stderr
    for s in (soft, stiff):
        assert s["dt"] == pytest.approx(s["contact_time"] / 50, rel=1e-12)
    # linear law: t_c = pi sqrt(m_eff / k), so 1e4 x the stiffness is 1/100 of the time step
    assert soft["dt"] / stiff["dt"] == pytest.approx(100.0, rel=1e-9)


def test_unsafe_time_steps_need_the_study_key_and_stop_at_t_c(bagnold_exe, tmp_path):
    r, _, _ = run(bagnold_exe, tmp_path, SHEAR, "run.steps_per_collision=3", name="a")
    assert r.returncode == 2 and "run.steps_per_collision" in r.stderr
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, "run.steps_per_collision=3", "run.allow_unsafe_dt=true",
                  "run.strain=0.05", "measure.transient_strain=0.0", name="b")
    assert r.returncode == 0, r.stderr
    assert s["dt"] == pytest.approx(s["contact_time"] / 3) and "allow_unsafe_dt" in s["warnings"][0]
    r, _, _ = run(bagnold_exe, tmp_path, SHEAR, "run.dt=1.0", "run.allow_unsafe_dt=true", name="c")
    assert r.returncode == 2 and "run.dt" in r.stderr and "even with run.allow_unsafe_dt" in r.stderr


@pytest.mark.parametrize("seed", [4, 5])
def test_near_random_close_packing_packs_and_runs_or_refuses_clearly(bagnold_exe, tmp_path, seed):
    # nu = 0.62 is the packer's edge for 64 spheres (seed 5 packs, seed 4 does not): either it
    # packs and the run is stable, or it refuses naming the key
    r, s, out = run(bagnold_exe, tmp_path, SHEAR, "particles.solids_fraction=0.62", "run.strain=0.5",
                    f"scene.seed={seed}", name="dense")
    if r.returncode == 2:
        assert "particles.solids_fraction" in r.stderr and "could not pack" in r.stderr
    else:
        assert r.returncode == 0, r.stderr
        assert s["health"]["largest_overlap_ratio"] < s["health"]["max_overlap"]
        with h5py.File(out, "r") as f:
            assert np.all(np.isfinite(f["/timeseries/p_xy"][:])) and np.all(np.isfinite(f["/final/v"][:]))
    assert (r.returncode == 0) == (seed == 5)  # the outcome is deterministic for a seed
    # the packer's reach, not random close packing (~0.64), is the scene's limit: 0.63 is refused
    r, _, _ = run(bagnold_exe, tmp_path, SHEAR, "particles.solids_fraction=0.63", f"scene.seed={seed}", name="rcp")
    assert r.returncode == 2
    assert "particles.solids_fraction" in r.stderr and "(0, 0.62]" in r.stderr


def test_very_high_shear_rate_depends_on_k_star_only(bagnold_exe, tmp_path):
    _, slow, _ = run(bagnold_exe, tmp_path, SHEAR, name="slow")
    r, fast, _ = run(bagnold_exe, tmp_path, SHEAR, "box.shear_rate=1000.0", name="fast")
    assert r.returncode == 0, r.stderr
    # Same k*, e and scaled initial state: the same non-dimensional dynamics, up to rounding
    # (every number is scaled by gamma_dot) amplified by the chaotic collisions over one strain
    # unit; measured 7e-13, 1e-9 leaves room for another compiler.
    for q in ("S", "P", "T_star"):
        assert fast["steady"][q]["mean"] == pytest.approx(slow["steady"][q]["mean"], rel=1e-9), q
    assert fast["dt"] == pytest.approx(slow["dt"] / 1000.0, rel=1e-12)
    # a fixed stiffness sheared 1000 x faster is 1e6 x softer in k*: refused as too soft
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, "box.shear_rate=1000.0", "contact.k_star=0.1", name="fsoft")
    assert r.returncode == BLOW_UP and "too soft for this shear rate" in r.stderr


def test_forced_blow_up_stops_with_the_cause_and_keeps_everything_before(bagnold_exe, tmp_path):
    # dt = t_c / 2 (allowed for stability studies only): below Verlet's limit 2/omega = 0.64 t_c for
    # one isolated contact, but the gas gains energy at every collision and soon overlaps deeply.
    r, s, out = run(bagnold_exe, tmp_path, GAS, "run.steps_per_collision=2", name="boom")
    assert r.returncode == BLOW_UP, r.stderr
    msg = r.stderr
    assert s["failure_kind"] == "overlap" and f"at step {s['failure_step']}" in msg
    i, j = s["failure_ids"]
    assert f"particles id {i} and id {j}" in msg
    assert "time step dt = " in msg and "too large for the stiffness: dt/t_c = 0.5" in msg
    good = s["last_good_step"]
    assert s["failure_step"] - good == 20  # the check before the failing one
    assert s["n_samples"] > 50  # the run got well under way before it failed
    with h5py.File(out, "r") as f:
        assert f["/config"].attrs["scene_toml"] and f["/failure"].attrs["kind"] == "overlap"
        t = f["/timeseries/time"][:]
        assert len(t) == s["n_samples"] and np.all(np.isfinite(f["/timeseries/ke_translational"][:]))
        assert f["/final"].attrs["step"] == good == f["/last_good"].attrs["step"]
        assert t[-1] == pytest.approx(f["/final"].attrs["time"], rel=1e-12)  # sampled up to it
        x = f["/final/x"][:]
        assert x.shape == (64, 3) and np.all(np.isfinite(x)) and np.all(np.isfinite(f["/final/v"][:]))
        assert np.array_equal(x, f["/last_good/particles/x"][:])
        assert f["/last_good/samples"].shape == (len(t), len(f["/timeseries"]))
        for k in ("x", "v", "w", "f", "tau", "radius", "mass", "id", "species", "fixed"):  # checkpoint layout
            assert f[f"/last_good/particles/{k}"].shape[0] == 64, k
        assert f["/last_good"].attrs["time"] == f["/final"].attrs["time"]
        lg_v, lg_w = f["/last_good/particles/v"][:], f["/last_good/particles/w"][:]
    # The last good state is replayed from a snapshot taken up to 16 checks earlier (run_scene.cpp):
    # it must be exactly the state of the same run stopped there by its run length.
    assert good > 16 * 20  # the replay spans more than one snapshot interval here
    r2, s2, out2 = run(bagnold_exe, tmp_path, GAS, "run.steps_per_collision=2", f"run.time={(good - 0.5) * s['dt']!r}",
                       name="upto")
    assert r2.returncode == 0 and s2["steps"] == good, r2.stderr
    with h5py.File(out2, "r") as f:
        assert np.array_equal(f["/final/x"][:], x)
        assert np.array_equal(f["/final/v"][:], lg_v) and np.array_equal(f["/final/w"][:], lg_w)


def test_a_stopped_frictional_run_keeps_its_contact_history(bagnold_exe, tmp_path):
    r, s, out = run(bagnold_exe, tmp_path, SHEAR, "contact.k_star=30", "contact.tangential=\"spring\"",
                    "contact.friction=0.5", name="fric")
    assert r.returncode == BLOW_UP and s["failure_kind"] == "overlap", r.stderr
    with h5py.File(out, "r") as f:
        lg = f["/last_good"]
        assert lg.attrs["history_doubles"] > 0  # the tangential spring's stored displacement
        n_pairs = len(lg["history/pair_i"][:])
        assert n_pairs > 0 and len(lg["history/pair"][:]) == n_pairs * lg.attrs["history_doubles"]
        assert np.all(np.isfinite(lg["history/pair"][:]))


def test_energy_explosion_is_detected_before_the_overlap_limit(bagnold_exe, tmp_path):
    r, s, _ = run(bagnold_exe, tmp_path, GAS, "run.steps_per_collision=1.7", "run.max_overlap=0.5",
                  "run.check_every=5", name="energy")
    assert r.returncode == BLOW_UP, r.stderr
    assert s["failure_kind"] == "energy" and "kinetic energy exploded" in r.stderr
    assert "dt/t_c = 0.588" in r.stderr and "fastest particle id" in r.stderr


def test_elastic_shear_from_rest_does_not_trip_the_energy_rule(bagnold_exe, tmp_path):
    # The hardest healthy case: e = 1 (heats without bound) from zero fluctuation. E grows by far
    # more than x100 within the first strain unit, so the growth condition alone would fire; the
    # drive floor (1/2) M (gamma_dot L_y)^2 is what keeps it quiet. (Left to run, the gas heats
    # until k* = 1e5 is too soft for its temperature: overlaps pass 0.1 d near strain 10.)
    r, s, out = run(bagnold_exe, tmp_path, SHEAR, "contact.restitution=1.0", "particles.velocity_fluctuation=0.0",
                    "particles.solids_fraction=0.5", "run.strain=5", name="elastic")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        ke, strain = f["/timeseries/ke_translational"][:], f["/timeseries/strain"][:]
    growth = max(ke[k] / ke[np.searchsorted(strain, strain[k] - 1.0):k + 1].min() for k in range(len(ke)))
    assert growth > 100.0
    assert ke.max() < 100.0 * s["health"]["energy_floor"]


def test_stability_script_quick_mode(bagnold_exe, tmp_path):
    spec = importlib.util.spec_from_file_location("stability", ROOT / "engine" / "bench" / "stability.py")
    st = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(st)
    doc = st.run(tmp_path, quick=True, jobs=2)
    on_disk = json.loads((tmp_path / "stability.json").read_text())
    assert on_disk["stable_dt_over_tc"] == doc["stable_dt_over_tc"]
    assert (tmp_path / "stability_energy_drift.png").stat().st_size > 0
    rows = {(r["law"], r["steps_per_collision"]): r for r in doc["rows"]}
    for law in ("linear", "walton_braun", "hertz"):
        assert abs(rows[(law, 50)]["rel_drift"]) < 1e-3  # the default time step conserves energy
        assert doc["stable_dt_over_tc"][law] >= doc["default_dt_over_tc"]
        assert not rows[(law, 1.3)]["stable"]  # dt = 0.77 t_c: unstable for every law
    # Walton-Braun with K2 = K1 is the linear spring: same trajectory, same drift
    assert rows[("walton_braun", 2)]["rel_drift"] == rows[("linear", 2)]["rel_drift"]
    assert doc["margin"] == pytest.approx(min(v for v in doc["stable_dt_over_tc"].values()) / 0.02)
