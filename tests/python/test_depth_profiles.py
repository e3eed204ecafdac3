"""[measure.profile]: coarse-grained depth profiles from a run, in the layout the pipeline reads.

The scene is the example pile (engine/examples/gravity_pile.toml) measured after it has come to
rest on its bumpy base: at rest the profiles must satisfy the static momentum balance exactly in
the coarse-grained sense, d sigma_yb / dy = rho g_b, wherever no base contact point lies within
the kernel's cutoff (below that, the base's forces enter the balance there)."""
import json
import pathlib
import subprocess
import sys

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))
from bagnold_pipeline import profiles  # noqa: E402

PILE = ROOT / "engine" / "examples" / "gravity_pile.toml"
AT_REST = ["--set", "run.time=40.0", "--set", "measure.transient_time=30.0"]  # at rest by t ~ 25


def run(exe, tmp_path, *args):
    out, summary = tmp_path / "pile.h5", tmp_path / "pile.json"
    r = subprocess.run([exe, "run", PILE, "--out", out, "--summary", summary, "--quiet", *AT_REST, *args],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(summary.read_text()), out


def test_profiles_follow_the_pipelines_contract_and_conserve_mass(bagnold_exe, tmp_path):
    s, out = run(bagnold_exe, tmp_path, "--set", "measure.profile.width=0.2")
    assert s["profiles"]["samples"] == s["n_samples_steady"] and s["profiles"]["batches"] == 20
    for name in s["profiles"]["names"]:
        p = profiles.read(out, name, "pile")  # the pipeline's own reader checks every required attribute
        assert p.kernel_width == 0.2 and p.window[0] >= 30.0
    with h5py.File(out) as f:
        y, rho = f["profiles/rho/y"][:], f["profiles/rho/value"][:]
        nu = f["profiles/nu/value"][:]
        assert f["profiles/rho"].attrs["dof"] == 19.0
    dy = y[1] - y[0]
    # cell averages integrate exactly (measure/gaussian_kernel.hpp): the 27 free unit spheres
    # (rho_p = 1) over the 5 x 5 base; the 25 fixed base spheres are a boundary, not in the fields
    mass = 27 * np.pi / 6
    assert abs(rho.sum() * dy - mass / 25.0) < 1e-12 * mass
    assert np.array_equal(nu, rho)  # rho_p = 1


def test_a_pile_at_rest_satisfies_the_momentum_balance_bin_by_bin(bagnold_exe, tmp_path):
    # gravity (0.1, -1, 0): sigma_yy(y) = int_y rho dy' and sigma_yx(y) = -0.1 int_y rho dy'
    # (momentum flux, positive in compression: r_y f_x < 0 for the friction holding the pile)
    _, out = run(bagnold_exe, tmp_path, "--set", "measure.profile.spacing=0.01")
    with h5py.File(out) as f:
        y, rho = f["profiles/rho/y"][:], f["profiles/rho/value"][:]
        syy, syx = f["profiles/sigma_yy/value"][:], f["profiles/sigma_yx/value"][:]
        ux, temp = f["profiles/u_x/value"][:], f["profiles/T/value"][:]
    dy = y[1] - y[0]
    above = np.cumsum(rho[::-1])[::-1] * dy - 0.5 * rho * dy  # weight above each cell centre
    # base contact points lie below y = 0.5 + 0.5 = 1.0 (the base spheres' tops), so from
    # y = 1.0 + cutoff (1.0) up the balance is the weight above alone; tolerance: the cell-midpoint
    # integration of the weight errs by O(dy^2) (measured 9e-6 of the bottom weight at dy = 0.01 d)
    zone = (y > 2.0) & (above > 1e-3 * above.max())
    assert zone.sum() > 20
    assert np.abs(syy[zone] - above[zone]).max() < 1e-4 * above.max()
    assert np.abs(syx[zone] + 0.1 * above[zone]).max() < 1e-4 * above.max()
    # at rest: no mean flow, no temperature (to the rounding of the settled state, 1e-12 speeds)
    assert np.abs(ux).max() < 1e-9 and temp.max() < 1e-18


def test_profiles_are_refused_where_y_is_not_a_depth(bagnold_exe, tmp_path):
    scene = tmp_path / "shear.toml"
    scene.write_text((ROOT / "engine" / "examples" / "sheared_smooth.toml").read_text())
    r = subprocess.run([bagnold_exe, "run", scene, "--set", "measure.profile.width=0.2"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "[measure.profile]" in r.stderr and "not periodic" in r.stderr
