"""Profiles in the pipeline: the HDF5 layout (profiles.py), the one accessor to a point's output
(Record.output_path / Record.profile), the `profile` check and plot kinds, and the declared theory
inputs. A FAKE engine writes synthetic profiles with h5py, so no real engine runs here.

The fake profile of every point is nu(y) = 0.55 - 0.01 y + offset + slope*y + bump*[y > 8] on
y = 0.25, 0.5, ..., 9.75 with per-bin stderr `err`; the reference CSV is nu = 0.55 - 0.01 z on
z = 0, 0.5, ..., 10. So measured - reference is known in closed form at every coordinate.
"""
import csv
import importlib.util
import json
import math
import re
import pathlib
import sys
import types

import h5py
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))

from bagnold_pipeline import ConfigError, config, profiles  # noqa: E402
from bagnold_pipeline.cli import main as cli_main  # noqa: E402
from bagnold_pipeline.executor import PointResult  # noqa: E402
from bagnold_pipeline.profile_check import trapezoid_weights  # noqa: E402
from bagnold_pipeline.records import MissingOutput, Record  # noqa: E402
from bagnold_pipeline.scorecard import REQUIRED_KEYS  # noqa: E402

FAKE_ENGINE = r'''#!/usr/bin/python3
import json, sys, tomllib
import numpy as np
sys.path.insert(0, "PIPELINE")
from bagnold_pipeline import profiles
args = sys.argv[1:]
if args == ["--version"]:
    print("bagnold 0.0.0-fake-profiles")
    sys.exit(0)
scene = tomllib.load(open(args[1], "rb"))
out, summ = args[args.index("--out") + 1], args[args.index("--summary") + 1]
c = scene["chute"]
y = np.arange(0.25, 10.0, 0.25)
nu = 0.55 - 0.01 * y + c["offset"] + c["slope"] * y + c["bump"] * (y > 8.0)
if c.get("copy_csv"):  # measured = a reference csv's (z, nu) columns, z -> y shifted by copy_shift
    t = np.loadtxt(c["copy_csv"], delimiter=",", comments="#", skiprows=3)
    y, nu = t[:, 0] + c.get("copy_shift", 0.0), t[:, 1] + c["offset"]
import h5py
if not c.get("no_h5", False):
    h5py.File(out, "w").close()
if not c.get("no_profile", False) and not c.get("no_h5", False):
    profiles.write(out, "nu", y, nu, stderr=np.full(len(y), c["err"]), dof=c.get("dof"),
                   units="1", kernel_width=c.get("kernel_width", 0.0), window=[10.0, 20.0])
json.dump({"steady": {"S": {"mean": 1.0, "stderr": 0.01}}, "wall_s": 0.0}, open(summ, "w"))
'''.replace("PIPELINE", str(ROOT / "engine" / "python"))

EXPERIMENT = '''
[experiment]
name = "chute"
title = "toy chute profiles"

[base.scene]
name = "toy"
[base.chute]
offset = 0.0
slope = 0.0
bump = 0.0
err = 0.001
no_profile = false

[profile.full]
[profile.quick]

[[sweep]]
name = "flows"
label = "offset {chute.offset}"
zip = { "chute.offset" = OFFSETS }

CHECKS
'''

REF_META = '''
[dataset]
name = "toyref"
paper = "a toy reference"
source = "written by the test"
[[files]]
file = "ref.csv"
format = "csv"
source = "written by the test"
uncertainty = "exact"
[[files.columns]]
name = "z"
quantity = "height"
unit = "d"
[[files.columns]]
name = "nu"
quantity = "solids fraction"
unit = "1"
'''

REF_ERR_META = '''
[[files]]
file = "ref_err.csv"
format = "csv"
source = "written by the test, with a stderr column"
[[files.columns]]
name = "z"
[[files.columns]]
name = "nu"
unit = "1"
[[files.columns]]
name = "nu_err"
'''

CURVE = '{ data = "toyref/ref.csv", coordinate = "z", value = "nu" }'


def check(name="nu profile", norm="L2", tol=0.01, extra="", curve=CURVE):
    return f'''
[[check]]
name = "{name}"
category = "benchmark"
kind = "profile"
quantity = "nu"
reference_curve = {curve}
norm = "{norm}"
tolerance = {tol}
tolerance_origin = "toy"
{extra}
'''


@pytest.fixture
def env(tmp_path, monkeypatch, capsys):
    exe = tmp_path / "fake_bagnold"
    exe.write_text(FAKE_ENGINE)
    exe.chmod(0o755)
    monkeypatch.setenv("BAGNOLD_EXE", str(exe))
    ref = tmp_path / "reference_data" / "toyref"
    ref.mkdir(parents=True)
    z = np.arange(0.0, 10.01, 0.5)
    (ref / "ref.csv").write_text("# toy\nz,nu\n" + "".join(f"{a:g},{0.55 - 0.01 * a!r}\n" for a in z))
    (ref / "metadata.toml").write_text(REF_META + REF_ERR_META)
    (ref / "ref_err.csv").write_text("z,nu,nu_err\n" + "".join(f"{a:g},{0.55 - 0.01 * a!r},0.002\n" for a in z))
    return types.SimpleNamespace(tmp=tmp_path, exps=tmp_path / "experiments", reports=tmp_path / "reports",
                                 capsys=capsys, z=z)


def write(env, checks, offsets=(0.0,), hooks=None):
    d = env.exps / "chute"
    d.mkdir(parents=True, exist_ok=True)
    (d / "experiment.toml").write_text(EXPERIMENT.replace("OFFSETS", json.dumps(list(offsets)))
                                       .replace("CHECKS", checks))
    if hooks:
        (d / "checks.py").write_text(hooks)


def edit(env, old, new):
    """Change the base scene of the toy experiment (the fake engine's profile formula)."""
    f = env.exps / "chute" / "experiment.toml"
    text = f.read_text()
    assert old in text, old
    f.write_text(text.replace(old, new, 1))


def reproduce(env, rc=None):
    env.capsys.readouterr()
    code = cli_main(["reproduce", "--profile", "quick", "--experiments-dir", str(env.exps),
                     "--reports-dir", str(env.reports), "--jobs", "1"])
    out = env.capsys.readouterr()
    if rc is not None:
        assert code == rc, out.out + out.err
    card = json.loads((env.reports / "scorecard.json").read_text())
    return [r for r in card["checks"] if r["kind"] == "profile"], code


def run(env, checks, offsets=(0.0,), hooks=None, rc=None):
    write(env, checks, offsets, hooks)
    return reproduce(env, rc)


def expected_norm(d, y, norm):
    w = trapezoid_weights(np.asarray(y, float))
    a = np.abs(d)
    return {"L1": float(np.sum(w * a)), "L2": float(math.sqrt(np.sum(w * a * a))), "max": float(a.max())}[norm]


# --- the HDF5 layout and the accessor ------------------------------------------------------------

def _record(tmp_path, key="k1", write=True, **kw):
    d = tmp_path / ".cache" / key
    d.mkdir(parents=True)
    if write:
        profiles.write(d / "out.h5", "nu", [0.5, 1.5, 2.5], [0.5, 0.4, 0.3], stderr=[0.01, 0.02, 0.03],
                       kernel_width=0.2, window=[1.0, 2.0], **kw)
    point = types.SimpleNamespace(id="g[x=1]", group="g", params={}, flat={}, get=lambda k: None)
    return Record(point, PointResult(key, True, {"steady": {}}, True, 0.0, out_dir=d))


def test_profile_round_trips_through_the_layout(tmp_path):
    rec = _record(tmp_path, dof=4.0)
    p = rec.profile("nu")
    assert p.coordinate == "y" and p.units == "1" and p.coordinate_units == "d"
    assert p.x.tolist() == [0.5, 1.5, 2.5] and p.value.tolist() == [0.5, 0.4, 0.3]
    assert p.stderr.tolist() == [0.01, 0.02, 0.03] and p.dof.tolist() == [4.0, 4.0, 4.0]
    assert p.kernel_width == 0.2 and p.window == (1.0, 2.0)
    assert p.source == "out.h5:/profiles/nu"


def test_missing_profile_dataset_or_attribute_names_the_point_and_the_dataset(tmp_path):
    rec = _record(tmp_path)
    with pytest.raises(profiles.ProfileError, match=r"point g\[x=1\]: .*out\.h5: no profile /profiles/T; the file has \['nu'\]"):
        rec.profile("T")
    with h5py.File(rec.output_path(), "a") as h:
        del h["profiles/nu/value"]
        del h["profiles/nu"].attrs["window"]
    with pytest.raises(profiles.ProfileError, match=r"/profiles/nu lacks attribute\(s\) \['window'\]"):
        rec.profile("nu")
    with h5py.File(rec.output_path(), "a") as h:
        h["profiles/nu"].attrs["window"] = [0.0, 1.0]
    with pytest.raises(profiles.ProfileError, match=r"no dataset /profiles/nu/value"):
        rec.profile("nu")
    empty = _record(tmp_path, key="k2", write=False)
    with pytest.raises(MissingOutput, match=r"point g\[x=1\]: no output file .*k2/out\.h5"):
        empty.profile("nu")
    h5py.File(empty.result.out_dir / "out.h5", "w").close()
    with pytest.raises(profiles.ProfileError, match=r"no group /profiles \(the engine wrote no profiles\); needed: /profiles/nu"):
        empty.profile("nu")


def test_fig4_asymmetry_reads_out_h5_through_the_accessor_with_the_same_numbers(tmp_path):
    """fig4's checks.py formerly built reports/.cache/<key>/out.h5 itself; the accessor must give
    the file at that very place, hence the same rms."""
    reports = tmp_path / "reports"
    key = "abc123"
    d = reports / ".cache" / key
    d.mkdir(parents=True)
    rng = np.random.default_rng(1)
    strain = np.linspace(0.0, 15.0, 200)
    pxy, pyx = 1.0 + 0.1 * rng.standard_normal(200), 1.0 + 0.1 * rng.standard_normal(200)
    with h5py.File(d / "out.h5", "w") as h:
        for n, v in (("strain", strain), ("p_xy", pxy), ("p_yx", pyx)):
            h[f"timeseries/{n}"] = v
    spec = importlib.util.spec_from_file_location("fig4_checks_t", ROOT / "experiments" / "fig4_frictional_shear" / "checks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    point = types.SimpleNamespace(id="mu050[x]", get=lambda k: 5.0 if k == "measure.transient_strain" else None)
    rec = Record(point, PointResult(key, True, {"steady": {}}, False, 0.0, out_dir=d))
    ctx = types.SimpleNamespace(out_dir=reports / "fig4_frictional_shear")
    old_path = ctx.out_dir.parent / ".cache" / rec.result.key / "out.h5"  # the former construction
    assert rec.output_path() == old_path
    keep = strain >= 5.0
    a = (pxy - pyx)[keep]
    assert mod.asymmetry_rms(ctx, rec) == float(np.sqrt(np.mean(a * a)) / abs(np.mean(pxy[keep])))
    gone = Record(point, PointResult("nokey", True, {"steady": {}}, False, 0.0, out_dir=reports / ".cache" / "nokey"))
    assert mod.asymmetry_rms(ctx, gone) is None  # no file: reported as n/a, as before


# --- the profile check ---------------------------------------------------------------------------

RANGE = "range = [0.5, 9.5]"  # the reference's z inside the measured bins 0.25 ... 9.75


def test_profile_check_passes_and_fails_with_the_stated_rule(env):
    rows, code = run(env, check(tol=0.01, extra=RANGE), offsets=[0.0, 0.005, 0.05])
    assert code == 1
    assert [r["verdict"] for r in rows] == ["pass", "pass", "fail"]
    for r, off in zip(rows, [0.0, 0.005, 0.05]):
        assert r["value"] == pytest.approx(off, abs=1e-12)
        assert set(REQUIRED_KEYS) <= set(r)
        assert r["experiment"] == "chute" and r["check"] == f"nu profile @ {r['at']}"
        assert r["category"] == "benchmark" and r["n_seeds"] == 1 and r["dof"] is None
        assert r["reference"] == 0.0 and r["tolerance"] == 0.01
        assert "reference_data/toyref/ref.csv column nu" in r["reference_source"]
        assert "source: written by the test" in r["reference_source"]
        assert "out.h5:/profiles/nu" in r["reference_source"]
        assert "passes when N <= 0.01 + k*stderr" in r["tolerance_origin"]
        assert "N = L2 = sqrt(sum w_i d_i^2)" in r["tolerance_origin"] and "g_i = w_i |d_i| / N" in r["tolerance_origin"]
        assert "19 y in [0.5, 9.5]" in r["note"]
    assert rows[2]["passed"] is False and rows[0]["passed"] is True


def test_reference_coordinates_outside_the_measured_bins_fail_naming_them(env):
    rows, _ = run(env, check(extra='at = "reference"'), offsets=[0.0])
    assert rows[0]["verdict"] == "fail"
    assert "[0.0" in rows[0]["note"] and "no extrapolation" in rows[0]["note"]
    assert rows[0]["at"] == "flows[offset=0]"


@pytest.mark.parametrize("norm", ["L1", "L2", "max"])
def test_norm_choices_give_the_closed_form_values_and_stderr(env, norm):
    slope = 0.002
    write(env, check(norm=norm, tol=1.0, extra=RANGE))
    edit(env, "slope = 0.0", f"slope = {slope}")
    rows, _ = reproduce(env)
    r = rows[0]
    y = env.z[(env.z >= 0.5) & (env.z <= 9.5)]
    d = slope * y
    assert r["value"] == pytest.approx(expected_norm(d, y, norm), rel=1e-9)
    w = trapezoid_weights(y)
    s = 0.001  # per-bin stderr of the fake profile
    want = {"L1": s * math.sqrt(np.sum(w * w)),
            "L2": s * math.sqrt(np.sum((w * d) ** 2)) / expected_norm(d, y, "L2"),
            "max": s}[norm]
    assert r["stderr"] == pytest.approx(want, rel=1e-9)
    assert r["verdict"] == "pass"


def test_norms_differ_as_they_should_on_one_profile(env):
    write(env, check("l1", norm="L1", tol=1.0, extra=RANGE) + check("l2", norm="L2", tol=1.0, extra=RANGE)
          + check("max", norm="max", tol=1.0, extra=RANGE))
    edit(env, "slope = 0.0", "slope = 0.002")
    rows, _ = reproduce(env)
    l1, l2, mx = (r["value"] for r in rows)
    assert l1 < l2 < mx and mx == pytest.approx(0.002 * 9.5, rel=1e-9)


def test_range_restriction_leaves_out_a_difference_outside_it(env):
    write(env, check("whole", tol=0.01, extra=RANGE) + check("below 7", tol=0.01, extra="range = [0.5, 7.0]"))
    edit(env, "bump = 0.0", "bump = 0.2")
    rows, _ = reproduce(env)
    whole, below = rows
    assert whole["verdict"] == "fail" and whole["value"] > 0.01
    assert below["verdict"] == "pass" and below["value"] == pytest.approx(0.0, abs=1e-12)
    assert "in [0.5, 7]" in below["note"]


def test_relative_norm_at_stated_coordinates(env):
    rows, _ = run(env, check(norm="max", tol=0.1, extra="relative = true\nat = [1.0, 2.0, 5.0]"),
                  offsets=[0.01])
    ref = 0.55 - 0.01 * np.array([1.0, 2.0, 5.0])
    assert rows[0]["value"] == pytest.approx(float(np.max(0.01 / ref)), rel=1e-9)
    assert rows[0]["stderr"] == pytest.approx(0.001 / ref[np.argmax(0.01 / ref)], rel=1e-9)
    assert "3 y in [1, 5]" in rows[0]["note"] and "relative" in rows[0]["note"]


def test_missing_profile_fails_the_check_naming_point_and_dataset(env):
    write(env, check(extra=RANGE))
    edit(env, "no_profile = false", "no_profile = true")
    rows, code = reproduce(env)
    assert code == 1
    assert rows[0]["verdict"] == "fail"
    assert "point flows[offset=0]" in rows[0]["note"] and "/profiles/nu" in rows[0]["note"]


def test_dof_of_the_per_bin_stderr_sets_k(env):
    # 0.0035 above the reference with stderr 0.001 and tol 0.001: |d| - tol = 2.5 stderr.
    # exact stderr: k = 2 fails; at 3 dof (max norm: one bin) k = 3.31 passes
    rows, _ = run(env, check(norm="max", tol=0.001, extra=RANGE), offsets=[0.0035])
    assert rows[0]["verdict"] == "fail" and rows[0]["dof"] is None
    edit(env, "err = 0.001\n", "err = 0.001\ndof = 3.0\n")
    rows, _ = reproduce(env)
    assert rows[0]["verdict"] == "pass" and rows[0]["dof"] == pytest.approx(3.0)
    assert "k = 3.31" in rows[0]["note"]


HOOKS = '''
import numpy as np

def linear_nu(point, y):
    return 0.55 - 0.01 * np.asarray(y) + point.get("chute.offset")
'''


def test_reference_formula_from_a_hook_is_scored_at_the_measured_bins(env):
    curve = '{ hook = "linear_nu", source = "toy formula" }'
    rows, code = run(env, check(curve=curve, tol=1e-9), offsets=[0.0, 0.02], hooks=HOOKS, rc=0)
    assert [r["verdict"] for r in rows] == ["pass", "pass"]
    assert all(r["value"] == pytest.approx(0.0, abs=1e-12) for r in rows)
    assert "toy formula (formula: checks.py linear_nu)" in rows[0]["reference_source"]
    assert "39 y in [0.25, 9.75]" in rows[0]["note"]


def test_kernel_wider_than_the_comparison_spacing_is_noted(env):
    write(env, check(extra='at = "measured"\nrange = [0.5, 9.5]'))
    edit(env, "err = 0.001\n", "err = 0.001\nkernel_width = 0.5\n")
    rows, _ = reproduce(env)
    assert "kernel width 0.5" in rows[0]["note"] and "stderr is underestimated" in rows[0]["note"]


@pytest.mark.parametrize("extra, msg", [
    ('norm = "L3"', "allowed ['L1', 'L2', 'max']"),
    ('reference_curve = { data = "x.csv" }', "key(s) ['coordinate', 'value'] required"),
    ('reference_curve = { hook = "f" }', "key(s) ['source'] required"),
    ('reference_curve = { hook = "f", source = "s" }\nat = "reference"', "has no coordinates of its own"),
    ('range = [2.0, 1.0]', "low < high"),
])
def test_bad_profile_check_tables_are_configuration_errors(env, extra, msg):
    d = env.exps / "chute"
    d.mkdir(parents=True)
    body = check(extra="").replace('norm = "L2"\n', "") if "norm" in extra else check(extra="")
    if "reference_curve" in extra:
        body = body.replace(f"reference_curve = {CURVE}\n", "")
    (d / "experiment.toml").write_text(EXPERIMENT.replace("OFFSETS", "[0.0]").replace("CHECKS", body + extra + "\n"))
    with pytest.raises(ConfigError) as exc:
        config.load(d)
    assert msg in str(exc.value)


# --- the profile plot ----------------------------------------------------------------------------

PLOT = '''
[[plot]]
name = "nu_profile"
kind = "profile"
profile = "nu"
reference_curve = REF
title = "toy"
'''


def test_profile_plot_draws_depth_profiles_with_the_reference_and_writes_its_data(env):
    run(env, PLOT.replace("REF", CURVE), offsets=[0.0, 0.01], rc=0)
    out = env.reports / "chute"
    for f in ("nu_profile.png", "nu_profile.svg", "nu_profile.csv", "nu_profile_reference.csv"):
        assert (out / f).is_file(), f
    rows = list(csv.reader(open(out / "nu_profile.csv")))
    assert rows[0] == ["point", "group", "y", "nu", "nu_stderr"] and len(rows) == 1 + 2 * 39
    ref = list(csv.reader(open(out / "nu_profile_reference.csv")))
    assert ref[0] == ["curve", "point", "y", "nu"] and len(ref) == 1 + len(env.z)
    assert (out / "warnings.txt").read_text() == ""


def test_profile_plot_with_a_formula_and_a_missing_profile_warns(env):
    run(env, PLOT.replace("REF", '{ hook = "linear_nu", source = "toy" }'), offsets=[0.0], hooks=HOOKS, rc=0)
    ref = list(csv.reader(open(env.reports / "chute" / "nu_profile_reference.csv")))
    assert len(ref) == 1 + 39 and ref[1][:2] == ["linear_nu", "flows[offset=0]"]
    edit(env, "no_profile = false", "no_profile = true")
    reproduce(env)
    w = (env.reports / "chute" / "warnings.txt").read_text()
    assert "point flows[offset=0]" in w and "/profiles/nu" in w


# --- theory inputs are declared ------------------------------------------------------------------

def test_a_theory_without_declared_inputs_is_a_configuration_error(env):
    d = env.exps / "chute"
    d.mkdir(parents=True)
    theory = '''
[[check]]
name = "S vs lun"
category = "theory"
kind = "theory_deviation"
quantity = "S"
theory = { model = "lun1984" }
tolerance = 0.1
tolerance_origin = "toy"
'''
    (d / "experiment.toml").write_text(EXPERIMENT.replace("OFFSETS", "[0.0]").replace("CHECKS", theory))
    with pytest.raises(ConfigError, match=r"theory_inputs: missing: check 'S vs lun' uses a kinetic theory"):
        config.load(d)
    text = (d / "experiment.toml").read_text().replace('title = "toy chute profiles"\n',
                                                      'title = "t"\ntheory_inputs = { e = "chute.e" }\n')
    (d / "experiment.toml").write_text(text)
    with pytest.raises(ConfigError, match=r"must be a table with keys \['e', 'nu'\]"):
        config.load(d)
    (d / "experiment.toml").write_text(text.replace('{ e = "chute.e" }', '{ e = "chute.e", nu = "chute.nu" }'))
    assert config.load(d).theory_inputs == {"e": "chute.e", "nu": "chute.nu"}


def test_repository_experiments_declare_the_theory_inputs_they_use():
    for tom in sorted((ROOT / "experiments").glob("*/experiment.toml")):
        exp = config.load(tom.parent)
        uses = any("theory" in c for c in exp.checks) or any(p.get("theory") for p in exp.plots)
        assert exp.theory_inputs is not None or not uses, exp.name
    fig2 = config.load(ROOT / "experiments" / "fig2_shear_sweep")
    assert fig2.theory_inputs == {"e": "contact.restitution", "nu": "particles.solids_fraction"}


# --- the repository's chute reference, both formats ----------------------------------------------

def test_weinhart_chute_reference_reads_from_its_csv_and_its_mercury_stat_file_alike():
    """The extracted _profile.csv and the raw .stat file of reference_data/weinhart_2012_chute give
    the same nu(z) to the csv's rounding (4 decimals; metadata.toml), through the metadata's columns."""
    from bagnold_pipeline import refcurves
    exp = config.load(ROOT / "experiments" / "fig2_shear_sweep")  # any experiment: the folder is shared
    case = "weinhart_2012_chute/H10A26L2M0.5B0.5W0.2Stress1"
    a = refcurves.load({"data": f"{case}_profile.csv", "coordinate": "z", "value": "nu"}, exp)
    b = refcurves.load({"data": f"{case}.stat", "coordinate": "z", "value": "Nu"}, exp)
    assert len(a.x) == 100 and len(b.x) == 500
    y = a.x[(a.x > 0.0) & (a.x < 10.0)]
    assert np.max(np.abs(a.at(None, y)[0] - b.at(None, y)[0])) < 5e-4
    assert "kuwt/MercuryDPM_fork@fb0ebf1d" in a.source and a.units == "1"
    shifted = refcurves.load({"data": f"{case}_profile.csv", "coordinate": "z", "value": "nu",
                              "coordinate_shift": 1.0, "value_scale": 2.0}, exp)
    assert shifted.x[0] == pytest.approx(a.x[0] + 1.0) and shifted.value[5] == pytest.approx(2 * a.value[5])
    with pytest.raises(refcurves.CurveError, match=r"has no column\(s\) \['nu_missing'\]"):
        refcurves.load({"data": f"{case}_profile.csv", "coordinate": "z", "value": "nu_missing"}, exp)


def test_a_reference_stderr_column_adds_to_the_measured_stderr(env):
    curve = '{ data = "toyref/ref_err.csv", coordinate = "z", value = "nu", stderr = "nu_err" }'
    rows, _ = run(env, check(norm="max", tol=0.01, curve=curve, extra=RANGE), offsets=[0.0])
    assert rows[0]["stderr"] == pytest.approx(math.hypot(0.001, 0.002), rel=1e-9)
    assert rows[0]["dof"] is None and rows[0]["verdict"] == "pass"


def test_a_chute_profile_is_scored_against_the_weinhart_reference_with_z_mapped_to_y(env):
    """The gravity-flow use: the reference's z (MercuryDPM, normal to the base) is Bagnold's y; a
    measured profile equal to the reference but 0.5 d higher is found 0.5 d off unless the curve
    says coordinate_shift = 0.5, and the bulk range leaves the base and the free surface out."""
    case = "weinhart_2012_chute/H10A26L2M0.5B0.5W0.2Stress1_profile.csv"
    env.tmp.joinpath("reference_data", "weinhart_2012_chute").symlink_to(ROOT / "reference_data" / "weinhart_2012_chute")
    curve = f'{{ data = "{case}", coordinate = "z", value = "nu" }}'
    shifted = f'{{ data = "{case}", coordinate = "z", value = "nu", coordinate_shift = 0.5 }}'
    write(env, check("unshifted", tol=0.005, curve=curve, extra="range = [2.0, 8.0]")
          + check("shifted", tol=0.005, curve=shifted, extra="range = [2.0, 8.0]"))
    edit(env, "no_profile = false", f"no_profile = false\ncopy_csv = \"{ROOT / 'reference_data' / case}\"\ncopy_shift = 0.5")
    rows, _ = reproduce(env)
    unshifted, shifted_row = rows
    assert shifted_row["verdict"] == "pass" and shifted_row["value"] == pytest.approx(0.0, abs=1e-12)
    assert unshifted["value"] > 0.005 and unshifted["verdict"] == "fail"
    assert "Weinhart" in shifted_row["reference_source"] and "against z + 0.5" in shifted_row["reference_source"]


@pytest.mark.parametrize("curve, msg", [
    ('{ data = "toyref/nope.csv", coordinate = "z", value = "nu" }', "reference file .*nope.csv not found"),
    ('{ data = "toyref/extra.csv", coordinate = "z", value = "nu" }', r"no \[\[files\]\] entry with a source for 'extra.csv'"),
    ('{ data = "toyref/ref.csv", coordinate = "z", value = "T" }', r"has no column\(s\) \['T'\]"),
    ('{ hook = "nowhere", source = "s" }', "hook 'nowhere': no such function"),
])
def test_a_reference_curve_that_cannot_be_read_fails_the_check_saying_why(env, curve, msg):
    (env.tmp / "reference_data" / "toyref" / "extra.csv").write_text("z,nu\n0,1\n1,1\n")
    rows, code = run(env, check(curve=curve, extra='at = "measured"'), offsets=[0.0])
    assert code == 1 and len(rows) == 1 and rows[0]["verdict"] == "fail"
    assert re.search(msg, rows[0]["note"]), rows[0]["note"]


def test_a_point_without_an_output_file_or_with_a_failing_formula_fails_its_row(env):
    write(env, check(extra=RANGE))
    edit(env, "no_profile = false", "no_profile = false\nno_h5 = true")
    rows, _ = reproduce(env)
    assert rows[0]["verdict"] == "fail" and "point flows[offset=0]: no output file" in rows[0]["note"]
    hooks = "def broken(point, y):\n    raise ZeroDivisionError('oops')\n"
    rows, code = run(env, check(curve='{ hook = "broken", source = "s" }'), hooks=hooks)
    assert rows[0]["verdict"] == "fail" and "the formula raised ZeroDivisionError: oops" in rows[0]["note"]
