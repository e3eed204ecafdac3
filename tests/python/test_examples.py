"""The example scenes in engine/examples/ run as documented and show what their comments say.

Every *.toml there is run (a new example is tested by being added); the checks below are the
claims each example's comment makes, with tolerances from the physics they show."""
import json
import pathlib
import subprocess

import h5py
import numpy as np
import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "engine" / "examples"


def run(exe, tmp_path, scene):
    out, summary = tmp_path / "out.h5", tmp_path / "s.json"
    r = subprocess.run([exe, "run", scene, "--out", out, "--summary", summary, "--quiet"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    s = json.loads(summary.read_text())
    assert s["ok"] and s["warnings"] == [], s["warnings"]
    return s, out


@pytest.mark.parametrize("scene", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_example_runs_cleanly(bagnold_exe, tmp_path, scene):
    run(bagnold_exe, tmp_path, scene)


def test_sheared_smooth_spheres_reach_a_steady_shear_stress(bagnold_exe, tmp_path):
    s, _ = run(bagnold_exe, tmp_path, EXAMPLES / "sheared_smooth.toml")
    st = s["steady"]
    # a resolved steady shear stress (several standard errors from zero) and no rotation at all
    assert st["S"]["mean"] > 5 * st["S"]["stderr"] > 0
    assert st["T_rot_star"]["mean"] == 0.0


def test_dense_frictional_spheres_rotate_and_carry_stress_by_contact(bagnold_exe, tmp_path):
    s, _ = run(bagnold_exe, tmp_path, EXAMPLES / "sheared_dense_frictional.toml")
    st = s["steady"]
    assert st["T_rot_star"]["mean"] > 5 * st["T_rot_star"]["stderr"] > 0
    # "at high solids packings ... the stresses are almost entirely due to ... collisions" (Walton
    # 1988); the committed fig2 runs give S_contact / S = 0.97 at nu = 0.5 (smooth, e = 0.8)
    assert st["S_contact"]["mean"] / st["S"]["mean"] > 0.9


def test_gravity_pile_settles_on_its_base(bagnold_exe, tmp_path):
    s, out = run(bagnold_exe, tmp_path, EXAMPLES / "gravity_pile.toml")
    with h5py.File(out) as f:
        x, v, r = f["final/x"][:], f["final/v"][:], f["final/radius"][:]
        free = x[:, 1] > 0.9  # the base spheres sit at y = 0.5
    assert free.sum() == 27
    # at rest (tan(theta) = 0.1 is below mu = 0.5, so it sticks): what is left of the contact
    # springs' swing decays exponentially (measured 1e-12 sqrt(g d) at t = 30); 1e-6 is far below
    # any motion and far above that rounding
    assert np.abs(v[free]).max() < 1e-6
    # every free sphere rests on the base or on others: no centre lower than a sphere seated in
    # a hollow of the square base, 0.5 + sqrt(1 - 0.5) d, less the overlap allowance
    assert x[free, 1].min() > 0.5 + np.sqrt(0.5) - 0.01
    assert np.all(r == 0.5)


def test_a_wall_of_another_material_gives_its_own_restitution(bagnold_exe, tmp_path):
    s, _ = run(bagnold_exe, tmp_path, EXAMPLES / "sphere_on_a_wall_of_another_material.toml")
    v = s["final_particles"][0]["velocity"]
    # the floor's e = 0.6, not the spheres' 0.9; at t_c/200 the restitution error is below 0.5 %
    # for e >= 0.3 (ARCHITECTURE.md, measured in tests/cpp/test_simulation.cpp; 0.14 % here)
    assert v[1] == pytest.approx(0.6, rel=5e-3)
    assert v[0] == 0.0 and v[2] == 0.0
    assert s["walls"][0]["laws"].count("e=0.6") == 1


def test_the_chute_starts_to_flow_down_the_slope_over_its_base(bagnold_exe, tmp_path):
    s, out = run(bagnold_exe, tmp_path, EXAMPLES / "chute.toml")
    assert s["n_particles"] == 330 and s["profiles"]["samples"] == s["n_samples_steady"]
    with h5py.File(out) as f:
        y, rho = f["profiles/rho/y"][:], f["profiles/rho/value"][:]
        ux, nu = f["profiles/u_x/value"][:], f["profiles/nu/value"][:]
        v, fixed_y = f["final/v"][:], f["final/x"][:30, 1]
    # the base stays where it was put, and every free sphere's mass is in the profile
    assert np.all(fixed_y == 0.5) and np.all(v[:30] == 0.0)
    assert abs(rho.sum() * (y[1] - y[0]) - 300 * np.pi / 6 / 60.0) < 1e-12
    # "starts to flow": down the slope, faster away from the base (no-slip at a rough base)
    layer = nu > 0.3
    low, high = y[layer].min(), y[layer].max()
    assert v[30:, 0].mean() > 0.05
    assert ux[layer & (y > 0.5 * (low + high))].mean() > ux[layer & (y < 0.5 * (low + high))].mean() > 0
