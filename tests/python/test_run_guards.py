"""Valid runs at the edges of the input boundary (issue #15): told what they will not deliver,
refused before they take memory they cannot have, and normalised where a value is extreme but
meaningful. The refused bad inputs are rows of bad_inputs.toml; these need more than a row."""
import json
import pathlib
import resource
import subprocess

import h5py
import numpy as np

# the example sheared cell, cut short (its own comments say what it is)
SHEAR = (pathlib.Path(__file__).resolve().parents[2] / "engine" / "examples" / "sheared_smooth.toml").read_text()
SHORT = ["--set", "run.strain=0.2", "--set", "measure.transient_strain=0.0"]

# one sphere falling onto a plane wall
WALL = """
[[particles.list]]
position = [0.0, 0.0030, 0.0]
velocity = [0.0, {v}, 0.0]
diameter = 0.005
density = 2500.0
[box]
boundary = "explicit"
lo = [-0.05, -0.01, -0.05]
length = [0.1, 0.1, 0.1]
periodic = [true, false, true]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = {normal}
velocity = [0.0, {wall_v}, 0.0]
[contact]
normal = "{law}"
restitution = 0.8
{stiffness}
[run]
time = 2.0e-3
[measure]
every = 10
"""


def run(exe, tmp_path, text, *args, name="r", preexec_fn=None):
    scene = tmp_path / f"{name}.toml"
    scene.write_text(text)
    out, summary = tmp_path / f"{name}.h5", tmp_path / f"{name}.json"
    r = subprocess.run([exe, "run", scene, "--out", out, "--summary", summary, "--quiet", *args],
                       capture_output=True, text=True, timeout=60, preexec_fn=preexec_fn)
    s = json.loads(summary.read_text()) if summary.exists() else None
    return r, s, out


def wall_scene(v=-1.0, normal="[0.0, 1.0, 0.0]", wall_v=0.0, law="linear", stiffness="stiffness = 1.0e6"):
    return WALL.format(v=v, normal=normal, wall_v=wall_v, law=law, stiffness=stiffness)


def test_a_run_with_no_sample_is_run_and_warned(bagnold_exe, tmp_path):
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, *SHORT, "--set", "measure.every=100000")
    assert r.returncode == 0, r.stderr
    assert s["steady"] == {} and s["n_samples"] == 0
    assert any("steady table is empty" in w and "measure.every = 100000" in w for w in s["warnings"])
    assert "warning: the summary's steady table is empty" in r.stderr


def test_a_checkpoint_cadence_beyond_the_run_is_warned(bagnold_exe, tmp_path):
    ckpt = tmp_path / "c.ckpt"
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, *SHORT, "--set", "run.checkpoint_every=1000000", "--checkpoint", ckpt)
    assert r.returncode == 0, r.stderr
    assert not ckpt.exists()
    assert any("no checkpoint will be written" in w for w in s["warnings"])


def test_more_particles_than_the_memory_limit_is_refused_before_packing(bagnold_exe, tmp_path):
    # 10 million spheres need ~14 GB by the run plan's measured 1.4 kB each; with the address space limited
    # to 2 GB the run must be refused by name, not die in bad_alloc half-way through packing
    limit = 2 * 1024 ** 3
    r, s, _ = run(bagnold_exe, tmp_path, SHEAR, *SHORT, "--set", "particles.count=10000000",
                  preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit)))
    assert r.returncode == 2, r.stderr
    assert "`particles.count`" in r.stderr and "GB" in r.stderr and s is None


def test_an_extreme_but_valid_wall_normal_is_normalised_exactly(bagnold_exe, tmp_path):
    _, a, out_a = run(bagnold_exe, tmp_path, wall_scene(), name="unit")
    r, b, out_b = run(bagnold_exe, tmp_path, wall_scene(normal="[0.0, 1e300, 0.0]"), name="huge")
    assert r.returncode == 0, r.stderr
    r, _, out_c = run(bagnold_exe, tmp_path, wall_scene(normal="[0.0, 1e-310, 0.0]"), name="tiny")
    assert r.returncode == 0, r.stderr
    with h5py.File(out_a) as fa, h5py.File(out_b) as fb, h5py.File(out_c) as fc:
        assert np.array_equal(fa["final/v"][:], fb["final/v"][:])
        assert np.array_equal(fa["final/v"][:], fc["final/v"][:])
        assert fa["final/v"][0, 1] > 0  # it bounced


def test_the_overlap_warning_names_a_wall_as_a_wall(bagnold_exe, tmp_path):
    # 10 m/s onto k = 1e6: peak overlap v sqrt(m/k) ~ 1.3e-4 m, 2.6 % of d, above warn_overlap 2 %
    r, s, _ = run(bagnold_exe, tmp_path, wall_scene(v=-10.0))
    assert r.returncode == 0, r.stderr
    assert "overlap of particle id 0 and a wall" in r.stderr
    assert "and a wall" in " ".join(s["warnings"])


def test_a_moving_wall_sets_the_impact_speed_as_a_moving_sphere_does(bagnold_exe, tmp_path):
    # Hertz contact times depend on the impact speed: a wall at 5 m/s onto a resting sphere is the
    # same impact as the sphere at 5 m/s onto a resting wall (was: t_c at 1e-12 m/s, 4 steps)
    hertz = "youngs_modulus = 1.0e8"
    _, moving_sphere, _ = run(bagnold_exe, tmp_path, wall_scene(v=-5.0, law="hertz", stiffness=hertz), name="s")
    r, moving_wall, _ = run(bagnold_exe, tmp_path, wall_scene(v=0.0, wall_v=5.0, law="hertz", stiffness=hertz),
                            name="w")
    assert r.returncode == 0, r.stderr
    assert moving_wall["contact_time"] == moving_sphere["contact_time"]
    assert moving_wall["steps"] > 100
