"""`bagnold run`: the contract in ARCHITECTURE.md (summary JSON, HDF5 layout, errors, determinism)."""
import json
import subprocess

import h5py
import numpy as np
import pytest

SCENE = """
[scene]
name = "cli probe"
seed = 5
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
k_star = 1.0e4
[run]
strain = 2.0
[measure]
every = 20
transient_strain = 0.5
"""


@pytest.fixture()
def scene(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def run(exe, scene, *args):
    return subprocess.run([exe, "run", scene, *args], capture_output=True, text=True)


def test_summary_and_hdf5_follow_the_documented_layout(bagnold_exe, scene, tmp_path):
    out, summary = tmp_path / "run.h5", tmp_path / "run.json"
    r = run(bagnold_exe, scene, "--out", out, "--summary", summary)
    assert r.returncode == 0, r.stderr
    s = json.loads(summary.read_text())
    for key in ("engine_version", "n_particles", "box", "dt", "steps", "wall_s",
                "particle_steps_per_s", "strain", "transient_strain", "n_samples", "steady", "ok"):
        assert key in s, key
    assert s["n_particles"] == 64 and s["ok"] is True
    for name in ("S", "P", "T_star", "N1_over_p", "N2_over_p", "S_kinetic", "S_contact",
                 "P_kinetic", "P_contact", "p_xx", "p_yy", "p_zz", "p_xy", "p_yx",
                 "Txx_over_Tyy", "T_rot_star", "mean_overlap_over_d", "max_overlap_over_d",
                 "contacts_per_particle"):
        v = s["steady"][name]
        assert set(v) >= {"mean", "stderr", "block_size", "n_blocks", "plateau", "dof"}, name
        assert np.isfinite(v["mean"]) and v["stderr"] >= 0, name
    # smooth spheres: no rotation at all
    assert s["steady"]["T_rot_star"]["mean"] == 0.0
    # S is the sum of its parts
    st = s["steady"]
    assert st["S"]["mean"] == pytest.approx(st["S_kinetic"]["mean"] + st["S_contact"]["mean"], rel=1e-9)
    with h5py.File(out, "r") as f:
        assert "k_star = 10000" in f["/config"].attrs["scene_toml"]
        strain = f["/timeseries/strain"][:]
        assert len(strain) == s["n_samples"]
        assert np.all(np.diff(strain) > 0) and strain[-1] <= 2.0 + 1e-9
        assert f["/final/x"].shape == (64, 3)
        assert sorted(f["/final/id"][:]) == list(range(64))
        assert json.loads(f["/summary"].attrs["json"])["steps"] == s["steps"]


def test_same_seed_gives_bit_identical_time_series(bagnold_exe, scene, tmp_path):
    series = []
    for k in range(2):
        out = tmp_path / f"r{k}.h5"
        assert run(bagnold_exe, scene, "--out", out, "--summary", tmp_path / f"r{k}.json").returncode == 0
        with h5py.File(out, "r") as f:
            series.append(f["/timeseries/p_xy"][:])
    assert np.array_equal(series[0], series[1])
    out = tmp_path / "other.h5"
    assert run(bagnold_exe, scene, "--set", "scene.seed=6", "--out", out,
               "--summary", tmp_path / "o.json").returncode == 0
    with h5py.File(out, "r") as f:
        assert not np.array_equal(f["/timeseries/p_xy"][:], series[0])


def test_timing_breaks_the_wall_time_into_phases_and_changes_no_result(bagnold_exe, scene, tmp_path):
    plain, timed = tmp_path / "plain.json", tmp_path / "timed.json"
    longer = ("--set", "run.strain=10")  # ~40 ms of loop: a scheduler hiccup is a small part of it
    assert run(bagnold_exe, scene, "--summary", plain, *longer).returncode == 0
    r = run(bagnold_exe, scene, "--summary", timed, "--timing", *longer)
    assert r.returncode == 0, r.stderr
    p, t = json.loads(plain.read_text()), json.loads(timed.read_text())
    assert "timing_s" not in p
    phases = t["timing_s"]
    assert set(phases) == {"integrate", "neighbour_build", "neighbour_prune", "forces", "checks_and_samples", "other"}
    assert all(phases[k] > 0 for k in phases if k != "other")
    # the timed phases cover the loop: what is left (the loop's own bookkeeping) was 4-5 % of it
    # here, and leaving the forces phase (~12 %) untimed would push it above the bound
    assert 0 <= phases["other"] < 0.15 * t["wall_s"]
    assert t["steady"] == p["steady"]


def test_bad_input_exits_2_and_names_the_key(bagnold_exe, scene):
    r = run(bagnold_exe, scene, "--set", "contact.restitution=2")
    assert r.returncode == 2
    assert "contact.restitution" in r.stderr and "(0, 1]" in r.stderr
    r = run(bagnold_exe, scene, "--set", "box.shaer_rate=2")
    assert r.returncode == 2 and "box.shaer_rate" in r.stderr and "unknown key" in r.stderr


def test_time_step_above_a_fifth_of_the_contact_time_is_refused(bagnold_exe, scene):
    r = run(bagnold_exe, scene, "--set", "run.dt=0.5")
    assert r.returncode == 2 and "run.dt" in r.stderr and "t_c/5" in r.stderr


def test_too_soft_particles_stop_the_run_with_a_named_pair(bagnold_exe, scene, tmp_path):
    out = tmp_path / "soft.h5"
    r = run(bagnold_exe, scene, "--set", "contact.k_star=3", "--set", "run.max_overlap=0.05",
            "--out", out, "--summary", tmp_path / "soft.json")
    assert r.returncode == 3  # stopped by the health check (engine/app/commands.hpp)
    assert "overlap of particles id" in r.stderr and "k_star" in r.stderr
    s = json.loads((tmp_path / "soft.json").read_text())
    assert s["ok"] is False and "overlap" in s["failure"]
    with h5py.File(out, "r") as f:  # the last good state and the samples so far are kept
        assert f["/final/x"].shape == (64, 3)
