"""Quick checks of engine/bench/run_bench.py: the LAMMPS input writer, the contact-law mapping (a
head-on collision in LAMMPS rebounds with the restitution Bagnold was given), the stress
extraction on a tiny sheared cell, the block-averaging error estimate and the agreement verdict. No speed is asserted.
"""
import importlib.util
import math
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LMP = pathlib.Path("/usr/bin/lmp")


def _load_run_bench():
    spec = importlib.util.spec_from_file_location("run_bench", ROOT / "engine" / "bench" / "run_bench.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


rb = _load_run_bench()
needs_lammps = pytest.mark.skipif(not LMP.exists(), reason=f"{LMP} missing (Debian package lammps; "
                                  "engine/scripts/install_deps.sh bench)")


def lattice_state(n_side: int, nu: float, seed: int = 3):
    """Simple cubic lattice at solids fraction nu (no overlaps for nu < pi/6) with random velocities."""
    n = n_side ** 3
    L = (n * math.pi / 6.0 / nu) ** (1.0 / 3.0)
    g = (np.arange(n_side) + 0.5) * L / n_side - L / 2.0
    x = np.array([(a, b, c) for a in g for b in g for c in g])
    rng = np.random.default_rng(seed)
    v = rng.normal(0.0, 0.3, size=(n, 3))
    v -= v.mean(axis=0)
    v[:, 0] += x[:, 1]  # Bagnold's centred streaming profile, gamma_dot = 1
    return x, v, [L, L, L]


def test_block_average_is_the_engine_rule_and_calibrated():
    # AR(1) series x_t = phi x_{t-1} + noise: the exact standard error of the mean for large n is
    # sigma_x sqrt((1 + phi) / ((1 - phi) n)). The engine's rule (block_average.hpp) is
    # conservative there: rms SE / exact SE 1.22-1.23 for tau_int 1-50 samples at n = 9812
    # (reports/statistics/STDERR_CALIBRATION.md), coverage of t(dof) 0.99. Bounds: 300 replicas
    # of a 3-6 dof SE^2 give the rms ratio to +-0.03 (1 sigma), so [1.05, 1.40] is > 5 sigma wide;
    # the coverage (binomial sd 0.006 at 0.99) must reach 0.95, the nominal 0.954 at least.
    from scipy import signal, stats
    rng = np.random.default_rng(11)
    n, phi, reps = 8192, 0.9, 300
    exact = math.sqrt((1 + phi) / ((1 - phi) * n)) / math.sqrt(1.0 - phi * phi)
    se2, covered = [], 0
    for _ in range(reps):
        x = signal.lfilter([1.0], [1.0, -phi], rng.normal(size=n + 200))[200:]  # 200 burn-in
        got = rb.block_average(x)
        assert got["dof"] == got["n_blocks"] - 1 and 4 <= got["n_blocks"] <= 7
        assert got["block_size"] * got["n_blocks"] <= n
        mirror = rb.stderr_estimators.engine_rule(x)
        assert (got["stderr"], got["dof"]) == (mirror[0], mirror[1])
        se2.append(got["stderr"] ** 2)
        k = stats.t.ppf(stats.norm.cdf(2.0), got["dof"])
        covered += abs(got["mean"]) <= k * got["stderr"]
    rms = math.sqrt(np.mean(se2)) / exact
    assert 1.05 < rms < 1.40, f"rms SE / exact = {rms:.3f}"
    assert covered / reps >= 0.95, f"coverage {covered / reps:.3f}"
    with pytest.raises(ValueError):
        rb.block_average([1.0])
    with pytest.raises(ValueError):
        rb.block_average([1.0, float("nan"), 2.0])


def test_lammps_agreement_uses_the_t_factor_of_the_two_dofs():
    def rows(err_b, dof_b, err_l, dof_l, diff):
        base = {"scene": "s", "threads": 1, "particle_steps_per_s": 1.0}
        b = base | {"engine": "bagnold"} | {q: 1.0 + diff for q in "SPT"} \
            | {q + "_err": err_b for q in "SPT"} | {q + "_dof": dof_b for q in "SPT"}
        l = base | {"engine": "lammps"} | {q: 1.0 for q in "SPT"} \
            | {q + "_err": err_l for q in "SPT"} | {q + "_dof": dof_l for q in "SPT"}
        return [b, l]
    # z = 2.4 combined stderr: beyond 2, but within k(6 dof) = 2.517 (two stderrs of 3 dof each)
    a = rb.agreement(rows(0.1, 3.0, 0.1, 3.0, 2.4 * math.hypot(0.1, 0.1)))[0]
    assert a["z"] == pytest.approx(2.4) and a["k"] == pytest.approx(2.5165, abs=1e-3) and a["agree"]
    # without dof (an older summary, and exact LAMMPS errors) the factor is z = 2: differs
    a = rb.agreement(rows(0.1, None, 0.1, None, 2.4 * math.hypot(0.1, 0.1)))[0]
    assert a["k"] == 2.0 and not a["agree"]


def test_data_and_input_files_are_well_formed(tmp_path):
    x, v, box = lattice_state(5, 0.3)
    p = rb.scene_params(0.3, 0.5, n=len(x))
    rb.write_lammps_data(tmp_path / "data.lmp", x, v, box, tilt=0.75 * box[0])
    rb.write_lammps_input(tmp_path / "in.shear", "data.lmp", p, 100, "samples.txt")
    data = (tmp_path / "data.lmp").read_text().splitlines()
    assert f"{len(x)} atoms" in data
    tilt_line = next(line for line in data if line.endswith("xy xz yz"))
    tilt = float(tilt_line.split()[0])
    # 0.75 L is the same Lees-Edwards image as -0.25 L; LAMMPS requires |xy| <= L/2
    assert tilt == pytest.approx(-0.25 * box[0])
    atoms = data.index("Atoms # sphere")
    vel = data.index("Velocities")
    atom_rows = [r.split() for r in data[atoms + 2: vel - 1]]
    vel_rows = [r.split() for r in data[vel + 2:] if r.strip()]
    assert len(atom_rows) == len(vel_rows) == len(x)
    assert all(len(r) == 7 for r in atom_rows) and all(len(r) == 7 for r in vel_rows)
    # velocities shifted to the y_lo-referenced profile: the mean x velocity is gamma_dot L / 2
    vx = np.array([float(r[1]) for r in vel_rows])
    assert vx.mean() == pytest.approx(box[1] / 2.0, abs=1e-9)
    text = (tmp_path / "in.shear").read_text()
    c = rb.lammps_gran_coeffs(p["k"], p["e"], p["m_eff"], p["mu"])
    pair = next(line for line in text.splitlines() if line.startswith("pair_style")).split()
    assert pair[1] == "gran/hooke/history"
    assert [float(a) for a in pair[2:7]] == pytest.approx([c["Kn"], c["Kt"], c["gamma_n"], 0.0, 0.5])
    assert "remap v" in text and "temp/deform" in text
    with pytest.raises(ValueError):
        rb.write_lammps_data(tmp_path / "bad.lmp", x, v[:-1], box, 0.0)


def test_damping_mapping_inverts_to_the_restitution():
    # Under-damped linear oscillator (LAMMPS form, damping force m_eff gamma_n v_n):
    # e = exp(-pi zeta / sqrt(1 - zeta^2)) with zeta = gamma_n / (2 sqrt(k / m_eff)).
    for e in (0.2, 0.5, 0.8, 0.95):
        c = rb.lammps_gran_coeffs(1e5, e, math.pi / 12, 0.0)
        zeta = c["gamma_n"] / (2.0 * math.sqrt(1e5 / (math.pi / 12)))
        assert math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta)) == pytest.approx(e, rel=1e-12)


@needs_lammps
def test_lammps_head_on_collision_rebounds_with_e(tmp_path):
    # Two spheres approach at relative speed 1 in a large periodic box. With the mapped gamma_n,
    # LAMMPS must return e. Its dashpot sees the half-step velocity, so the error is first order in
    # dt: measured 0.7986 (-0.17 %) at dt = t_c/50; the 1 % tolerance leaves room for that order
    # of error without admitting a wrong mapping (a factor-2 error in gamma_n shifts e by > 15 %).
    e = 0.8
    p = rb.scene_params(0.3, 0.0, e=e, n=2)
    x = np.array([[-0.51, 0.0, 0.0], [0.51, 0.0, 0.0]])
    v = np.array([[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]])
    rb.write_lammps_data(tmp_path / "data.lmp", x, v, [20.0, 20.0, 20.0], 0.0, shear_rate=0.0)
    c = rb.lammps_gran_coeffs(p["k"], p["e"], p["m_eff"], 0.0)
    (tmp_path / "in.collide").write_text(f"""units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data data.lmp
pair_style gran/hooke {c['Kn']} {c['Kt']} {c['gamma_n']} 0 0 0
pair_coeff * *
neighbor 0.1 bin
timestep {p['dt']}
fix 1 all nve/sphere
run 1000
write_dump all custom final.txt id vx modify sort id
""")
    r = subprocess.run([str(LMP), "-in", "in.collide", "-log", "log.lammps", "-screen", "none"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, (tmp_path / "log.lammps").read_text()[-2000:]
    rows = (tmp_path / "final.txt").read_text().splitlines()
    items = rows.index("ITEM: ATOMS id vx")
    vx = [float(line.split()[1]) for line in rows[items + 1: items + 3]]
    assert (vx[1] - vx[0]) / 1.0 == pytest.approx(e, rel=0.01)


@needs_lammps
@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_tiny_sheared_cell_gives_finite_stresses(tmp_path, mu):
    x, v, box = lattice_state(5, 0.3)
    p = rb.scene_params(0.3, mu, n=len(x))
    steps = 2000
    out = rb.run_lammps(tmp_path, p, x, v, box, 0.0, steps)
    assert out["steps"] == steps and out["atoms"] == len(x)
    s = out["samples"]
    assert s.shape == (steps // p["every"] + 1, 10)
    assert np.isfinite(s).all()
    obs = rb.lammps_observables(s, p, transient_strain=0.0)
    for q in ("S", "P", "T"):
        assert math.isfinite(obs[q]["mean"]) and math.isfinite(obs[q]["stderr"]) and obs[q]["stderr"] > 0
    # compressive pressure and a positive temperature; a lattice started with fluctuations
    # sheared at gamma_dot = 1 already transfers momentum down the gradient (S > 0)
    assert obs["P"]["mean"] > 0 and obs["T"]["mean"] > 0 and obs["S"]["mean"] > 0
    # the kinetic trace equals sum m C^2 with C measured from LAMMPS's streaming profile
    first = s[0]
    m = math.pi / 6
    c = np.asarray(v) - np.c_[np.asarray(x)[:, 1], np.zeros(len(x)), np.zeros(len(x))]
    assert first[7:10].sum() == pytest.approx(m * (c ** 2).sum(), rel=1e-9)
