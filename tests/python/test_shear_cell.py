"""Lees-Edwards simple shear of smooth inelastic spheres: physics checks with quick profiles.

These run the real engine on short runs (seconds each). Tolerances are stated where used.
"""
import json
import subprocess

import h5py
import numpy as np
import pytest

BASE = """
[scene]
seed = {seed}
[particles]
count = {n}
diameter = 1.0
density = 1.0
solids_fraction = {nu}
[box]
boundary = "lees_edwards"
shear_rate = 1.0
[contact]
normal = "linear"
restitution = {e}
k_star = 1.0e5
[run]
strain = {strain}
[measure]
every = 20
transient_strain = {transient}
"""


def run_scene(exe, tmp_path, name, **kw):
    params = dict(seed=1, n=125, nu=0.3, e=0.8, strain=10.0, transient=3.0)
    params.update(kw)
    scene = tmp_path / f"{name}.toml"
    scene.write_text(BASE.format(**params))
    out, summary = tmp_path / f"{name}.h5", tmp_path / f"{name}.json"
    r = subprocess.run([exe, "run", scene, "--out", out, "--summary", summary, "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(summary.read_text()), out


def theory(exe, model, e, nu):
    r = subprocess.run([exe, "theory", model, "--e", str(e), "--nu", str(nu), "--format", "json"],
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout)["rows"][0]


def test_against_lun_1984_at_nu_0p3_e_0p8(bagnold_exe, tmp_path):
    """Issue 4's acceptance check: S, P and T* within 15 % of Lun et al. (1984), CS g0.

    1000 spheres (the 125-sphere cell reads about 6 % low from its finite size, measured), rigid
    enough that overlaps stay below 1 % of d. The tolerance is the issue's; the Lun-GD99 spread at
    this state is 3-10 % (REFERENCES.md sec. 1.4), a fair measure of the theory's own accuracy.
    Measured at strain 12: S -6 %, P -8 %, T* -12 % (printed below).
    """
    s, _ = run_scene(bagnold_exe, tmp_path, "lun", n=1000, strain=12.0, transient=4.0)
    lun = theory(bagnold_exe, "lun1984", 0.8, 0.3)
    st = s["steady"]
    assert st["max_overlap_over_d"]["mean"] < 0.01
    for key, ref in (("S", lun["S"]), ("P", lun["P"]), ("T_star", lun["T_star"])):
        value, err = st[key]["mean"], st[key]["stderr"]
        print(f"{key}: {value:.4f} +- {err:.4f}  Lun {ref:.4f}  deviation {value / ref - 1:+.1%}")
        assert abs(value - ref) <= 0.15 * ref + 2 * err, key


def test_smooth_spheres_have_a_symmetric_stress_tensor(bagnold_exe, tmp_path):
    # Central forces and a symmetric kinetic dyad: p_xy = p_yx to rounding.
    s, _ = run_scene(bagnold_exe, tmp_path, "sym", strain=3.0, transient=1.0)
    st = s["steady"]
    assert abs(st["p_xy"]["mean"] - st["p_yx"]["mean"]) <= 1e-12 * abs(st["p_xy"]["mean"])
    assert st["S"]["mean"] > 0


def test_mean_velocity_profile_is_the_imposed_shear(bagnold_exe, tmp_path):
    # Fluctuation velocities C = v - gamma_dot (y - y_c) of the final state: a fitted slope of
    # v_x against y equals gamma_dot = 1 within its regression error (3 sigma) after the transient.
    _, out = run_scene(bagnold_exe, tmp_path, "profile", n=1000, strain=4.0, transient=1.0)
    with h5py.File(out, "r") as f:
        x, v = f["/final/x"][:], f["/final/v"][:]
    slope, intercept = np.polyfit(x[:, 1], v[:, 0], 1)
    resid = v[:, 0] - (slope * x[:, 1] + intercept)
    slope_err = resid.std() / (x[:, 1].std() * np.sqrt(len(x)))
    assert abs(slope - 1.0) < 3 * slope_err + 1e-3, (slope, slope_err)


def test_elastic_spheres_heat_without_bound_inelastic_reach_a_steady_state(bagnold_exe, tmp_path):
    # e = 1: viscous heating with no dissipation, T grows steadily (no steady state).
    # e = 0.8: the energy input balances collisional loss; T of the last two quarters agree.
    _, out1 = run_scene(bagnold_exe, tmp_path, "elastic", e=1.0, strain=8.0, transient=1.0)
    _, out8 = run_scene(bagnold_exe, tmp_path, "inelastic", e=0.8, strain=8.0, transient=1.0)

    def quarters(path):
        with h5py.File(path, "r") as f:
            t = (f["/timeseries/T_xx"][:] + f["/timeseries/T_yy"][:] + f["/timeseries/T_zz"][:]) / 3
        return [q.mean() for q in np.array_split(t, 4)]

    q1, q8 = quarters(out1), quarters(out8)
    assert q1[3] > 1.5 * q1[1] and q1[2] > q1[1] and q1[3] > q1[2], q1
    assert abs(q8[3] / q8[2] - 1) < 0.15, q8  # 15 %: fluctuation of a quarter of 8 strains, 125 spheres


def test_layer_order_puts_the_same_packing_in_y_layers(bagnold_exe, tmp_path):
    """particles.order = "layers" (initial_state.cpp): the packer's positions, renumbered so that
    slots (and ids) run through y layers one diameter thick, then z layers, then x."""
    finals = {}
    for order in ("packing", "layers"):
        scene = tmp_path / f"{order}.toml"
        text = BASE.format(seed=3, n=216, nu=0.3, e=0.8, strain=1e-4, transient=0.0)
        scene.write_text(text.replace("solids_fraction = 0.3", f"solids_fraction = 0.3\norder = \"{order}\""))
        out = tmp_path / f"{order}.h5"
        r = subprocess.run([bagnold_exe, "run", scene, "--out", out, "--quiet"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        with h5py.File(out, "r") as f:
            finals[order] = f["/final/x"][:]
    x_pack, x_layer = finals["packing"], finals["layers"]
    # the same set of positions (after 1e-4 strain: displacements below 1e-3 d)
    key = lambda x: x[np.lexsort((x[:, 0], x[:, 2], x[:, 1]))]
    assert np.allclose(key(x_pack), key(x_layer), atol=1e-3)
    # in slot order the y layer does not decrease in layer order (but for a particle that has
    # just crossed a layer boundary, at most ~1e-3 d from it), and often does in packing order
    lo = -0.5 * (216 * np.pi / 6 / 0.3) ** (1 / 3)
    steps = lambda x: np.diff(np.floor((x[:, 1] - lo) / 1.0))
    assert np.count_nonzero(steps(x_layer) < 0) <= 2
    assert np.count_nonzero(steps(x_pack) < 0) > 20


def test_auto_order_is_packing_on_one_thread_and_layers_on_two(bagnold_exe, tmp_path):
    """particles.order = "auto", the default: one thread keeps the packer's order (the same run as
    order = "packing", bit for bit), two threads take the layer order (same as "layers")."""
    finals, orders = {}, {}
    for order, threads in (("auto", 1), ("packing", 1), ("auto", 2), ("layers", 2)):
        scene = tmp_path / f"{order}{threads}.toml"
        text = BASE.format(seed=3, n=216, nu=0.3, e=0.8, strain=1e-4, transient=0.0)
        if order != "auto":
            text = text.replace("solids_fraction = 0.3", f"solids_fraction = 0.3\norder = \"{order}\"")
        scene.write_text(text)
        out, summary = tmp_path / f"{order}{threads}.h5", tmp_path / f"{order}{threads}.json"
        r = subprocess.run([bagnold_exe, "run", scene, "--out", out, "--summary", summary, "--quiet",
                            "--threads", str(threads)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        with h5py.File(out, "r") as f:
            finals[(order, threads)] = f["/final/x"][:]
        orders[(order, threads)] = json.loads(summary.read_text())["particle_order"]
    assert np.array_equal(finals[("auto", 1)], finals[("packing", 1)])
    assert orders[("auto", 1)] == "packing" and orders[("auto", 2)] == "layers"
    assert np.array_equal(finals[("auto", 2)], finals[("layers", 2)])
    assert not np.allclose(finals[("auto", 2)], finals[("packing", 1)], atol=1e-3)
