"""Tests of the reproduction pipeline (engine/python/bagnold_pipeline) against a FAKE engine.

The fake `bagnold` is a Python script written into tmp_path: `run` reads the scene TOML and
writes a summary whose values are formulas of the scene (so checks have known answers), `theory`
answers with formulas too, and every `run` appends to a counter file so caching is observable.
"""
import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time
import tomllib
import types

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))

from bagnold_pipeline import ConfigError, config, run_experiment, sweep, tomlemit  # noqa: E402
from bagnold_pipeline.cli import main as cli_main  # noqa: E402
from bagnold_pipeline.scorecard import REQUIRED_KEYS  # noqa: E402

FAKE_ENGINE = r'''#!/usr/bin/python3
# Fake bagnold: S = e*(0.1/nu + 4 nu^2) (U-shaped, minimum at nu = 0.232), stderr 1 % of S.
import fcntl, json, os, sys, time, tomllib

def s_parts(e, nu):
    return e * 0.1 / nu, e * 4.0 * nu * nu

args = sys.argv[1:]
if args == ["--version"]:
    print("bagnold 0.0.0-fake")
    sys.exit(0)
if args[0] == "theory":
    model, e = args[1], float(args[args.index("--e") + 1])
    nus = [float(x) for x in args[args.index("--nu") + 1].split(",")] if "--nu" in args else []
    scale = {"lun1984": 1.0 / 1.05, "gd1999": 1.0}[model] if model != "dilute" else 1.0
    if model == "dilute":
        print(json.dumps({"model": "dilute", "e": e, "N1_over_p": 5 * (1 - e) / (3 - e), "S_over_P": 0.4}))
        sys.exit(0)
    rows = [{"nu": nu, "T_star": 1.0, "S": scale * sum(s_parts(e, nu)), "P": 1.0, "S_over_P": 0.4}
            for nu in nus]
    print(json.dumps({"model": model, "e": e, "g0": "carnahan-starling", "nu_max": 0.64, "rows": rows}))
    sys.exit(0)
assert args[0] == "run", args
scene = tomllib.load(open(args[1], "rb"))
out, summ = args[args.index("--out") + 1], args[args.index("--summary") + 1]
assert args[args.index("--threads") + 1] == "1"
counter = os.environ["FAKE_COUNTER"]
with open(counter, "a") as f:
    fcntl.flock(f, fcntl.LOCK_EX)
    f.write(scene["particles"]["count"].__repr__() + " " + repr(scene["particles"]["solids_fraction"]) + "\n")
    f.flush()
    calls = sum(1 for _ in open(counter))
time.sleep(float(os.environ.get("FAKE_SLEEP", "0")))
if calls == int(os.environ.get("FAKE_FAIL_ON", "0")):
    open(summ, "w").write('{"steady": {"S": ')  # half-written, then the run dies
    print("fake engine: simulated failure", file=sys.stderr)
    sys.exit(1)
e, nu = scene["contact"]["restitution"], scene["particles"]["solids_fraction"]
kin, con = s_parts(e, nu)
q = lambda m: {"mean": m, "stderr": 0.01 * abs(m), "block_size": 10, "n_blocks": 20, "plateau": True}
open(out, "wb").write(b"")
json.dump({"engine_version": "0.0.0-fake", "n_particles": scene["particles"]["count"], "wall_s": 0.01,
           "steady": {"S": q(kin + con), "S_kinetic": q(kin), "S_contact": q(con), "P": q(2 * (kin + con))}},
          open(summ, "w"))
'''

EXPERIMENT = '''
[experiment]
name = "toy"
title = "toy sweep"
theory_inputs = { e = "contact.restitution", nu = "particles.solids_fraction" }

[[reference]]
id = "lun1984"
citation = "fake Lun"

[base.scene]
name = "toy"
seed = 1
[base.particles]
count = 10
solids_fraction = 0.3
[base.contact]
restitution = 0.8
k_star = 1.0e5
[base.run]
strain = 100.0

[profile.full]
set = { "run.strain" = 100.0 }
[profile.quick]
set = { "run.strain" = 10.0 }

[[sweep]]
name = "curve"
label = "e = {contact.restitution}"
line = true
params = { "contact.restitution" = [0.8], "particles.solids_fraction" = [0.1, 0.2, 0.3, 0.4] }

[[sweep]]
name = "other"
params = { "contact.restitution" = [0.6], "particles.solids_fraction" = [0.2] }
profile.full.params = { "particles.solids_fraction" = [0.2, 0.4] }

[[plot]]
name = "toy_S"
x = "particles.solids_fraction"
y = "S"
logy = true
theory = [{ model = "lun1984", g0 = "carnahan-starling" }, { model = "gd1999", style = "band" }]

[[check]]
name = "U minimum"
category = "paper_claim"
kind = "minimum_location"
quantity = "S"
x = "particles.solids_fraction"
range = [MIN_LO, 0.3]
groups = ["curve"]
tolerance_origin = "toy"

[[check]]
name = "S vs lun"
category = "theory"
kind = "theory_deviation"
quantity = "S"
theory = { model = "lun1984", g0 = "carnahan-starling" }
tolerance = 0.1
tolerance_origin = "toy: the fake engine is 5 % above the fake theory"

[[check]]
name = "lower e lower S"
category = "paper_claim"
kind = "monotonic"
quantity = "S"
over = "contact.restitution"
direction = "increasing"
tolerance_origin = "toy"

[[check]]
name = "kinetic dominates"
category = "invariant"
kind = "greater_than"
greater = "S_kinetic"
lesser = "S_contact"
where = { "particles.solids_fraction" = { lt = 0.15 } }
tolerance_origin = "toy"
'''


@pytest.fixture
def env(tmp_path, monkeypatch, capsys):
    exe = tmp_path / "fake_bagnold"
    exe.write_text(FAKE_ENGINE)
    exe.chmod(0o755)
    counter = tmp_path / "calls.txt"
    counter.write_text("")
    monkeypatch.setenv("BAGNOLD_EXE", str(exe))
    monkeypatch.setenv("FAKE_COUNTER", str(counter))
    exps = tmp_path / "experiments"
    write_experiment(exps, EXPERIMENT)
    return {"exe": exe, "counter": counter, "exps": exps, "reports": tmp_path / "reports",
            "mp": monkeypatch, "capsys": capsys}


def write_experiment(exps: pathlib.Path, text: str, name: str = "toy", min_lo: float = 0.15):
    d = exps / name
    d.mkdir(parents=True, exist_ok=True)
    (d / "experiment.toml").write_text(text.replace("MIN_LO", repr(min_lo)))
    return d


def calls(env) -> int:
    return len(env["counter"].read_text().splitlines())


def reproduce(env, profile="quick", cli=False, **fake_env):
    """Run `reproduce` in this process (fast), or through `python -m bagnold_pipeline` (cli=True)."""
    args = ["reproduce", "--profile", profile, "--experiments-dir", str(env["exps"]),
            "--reports-dir", str(env["reports"]), "--jobs", "2"]
    if cli:
        e = {**os.environ, "PYTHONPATH": str(ROOT / "engine" / "python"), **fake_env}
        return subprocess.run([sys.executable, "-m", "bagnold_pipeline", *args], capture_output=True,
                              text=True, env=e, timeout=120)
    for k, v in fake_env.items():
        env["mp"].setenv(k, v)
    env["capsys"].readouterr()
    rc = cli_main(args)
    out = env["capsys"].readouterr()
    for k in fake_env:
        env["mp"].delenv(k)
    return types.SimpleNamespace(returncode=rc, stdout=out.out, stderr=out.err)


def scorecard(env) -> dict:
    return json.loads((env["reports"] / "scorecard.json").read_text())


# --- building blocks -------------------------------------------------------------------------

def test_toml_emitter_round_trips_scene_value_types():
    doc = {"scene": {"name": 'a "quoted" ν name\\', "seed": 7, "flag": True, "off": False},
           "box": {"aspect": [1.0, 2.5, 1e-5], "shear_rate": 1e16},
           "deep": {"inner": {"x": -0.1, "tags": ["a", "b"]}}, "key with space": {"v": 1}}
    text = tomlemit.dumps(doc)
    assert tomllib.loads(text) == doc
    assert tomlemit.dumps(doc) == text  # deterministic: the text is part of the cache key
    with pytest.raises(TypeError):
        tomlemit.dumps({"t": {"bad": object()}})


def test_explicit_scene_lists_are_written_and_swept_by_index():
    # an explicit scene: [[particles.list]] and a top-level [[wall]] (arrays of tables)
    base = {"wall": [{"point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0]}],
            "particles": {"list": [{"position": [0.0, 1.0, 0.0], "velocity": [0.0, -1.0, 0.0],
                                    "diameter": 1.0, "density": 2.0}]},
            "box": {"boundary": "explicit"}}
    text = tomlemit.dumps(base)
    assert tomllib.loads(text) == base and tomlemit.dumps(base) == text
    scene = json.loads(json.dumps(base))
    sweep.set_key(scene, "particles.list.0.velocity", [0.5, -1.0, 0.0], "t")
    assert scene["particles"]["list"][0]["velocity"] == [0.5, -1.0, 0.0]
    assert base["particles"]["list"][0]["velocity"] == [0.0, -1.0, 0.0]  # a copy was changed
    for bad in ("particles.list.1.velocity", "particles.list.x.velocity", "particles.list.1"):
        with pytest.raises(ConfigError, match="must index the list"):
            sweep.set_key(scene, bad, 1.0, "sweep 'g'")
    pt = sweep.Point("x", "g", "", {"particles.list.0.velocity": [0.5, -1.0, 0.0]}, scene, "")
    assert pt.get("particles.list.0.velocity") == [0.5, -1.0, 0.0]
    assert pt.get("particles.list.3.velocity") is None and pt.get("wall.0.normal") == [0.0, 1.0, 0.0]
    assert pt.id == "g[velocity=[0.5,-1,0]]"


def test_discovery_finds_only_directories_with_experiment_toml(env):
    (env["exps"] / "not_an_experiment").mkdir()
    (env["exps"] / "README.md").write_text("x")
    write_experiment(env["exps"], EXPERIMENT.replace('name = "toy"', 'name = "aaa"', 1), name="aaa")
    assert [p.name for p in config.discover(env["exps"])] == ["aaa", "toy"]


def test_sweep_resolves_products_profiles_and_overrides(env):
    exp = config.load(env["exps"] / "toy")
    quick = sweep.resolve(exp, "quick")
    full = sweep.resolve(exp, "full")
    assert len(quick) == 5 and len(full) == 6
    nus = [p.get("particles.solids_fraction") for p in quick if p.group == "curve"]
    assert nus == [0.1, 0.2, 0.3, 0.4]
    assert {p.get("run.strain") for p in quick} == {10.0}
    assert {p.get("run.strain") for p in full} == {100.0}
    assert [p.get("particles.solids_fraction") for p in full if p.group == "other"] == [0.2, 0.4]
    for p in quick:  # every point is a complete scene the engine can read
        assert tomllib.loads(p.text) == p.scene
        assert p.scene["particles"]["count"] == 10 and p.scene["scene"]["name"] == "toy"


def test_zip_groups_pair_values_and_reject_unequal_lengths(env):
    text = EXPERIMENT.replace(
        'params = { "contact.restitution" = [0.6], "particles.solids_fraction" = [0.2] }',
        'params = { "contact.restitution" = [0.6, 0.7] }\nzip = { "particles.solids_fraction" = [0.2, 0.3], "run.strain" = [5.0, 6.0] }')
    write_experiment(env["exps"], text)
    pts = [p for p in sweep.resolve(config.load(env["exps"] / "toy"), "quick") if p.group == "other"]
    got = [(p.get("contact.restitution"), p.get("particles.solids_fraction"), p.get("run.strain")) for p in pts]
    assert got == [(0.6, 0.2, 5.0), (0.6, 0.3, 6.0), (0.7, 0.2, 5.0), (0.7, 0.3, 6.0)]
    write_experiment(env["exps"], text.replace("[5.0, 6.0]", "[5.0]"))
    with pytest.raises(ConfigError, match="equal lengths"):
        sweep.resolve(config.load(env["exps"] / "toy"), "quick")


def test_check_without_tolerance_origin_is_rejected_with_a_clear_message(env):
    write_experiment(env["exps"], EXPERIMENT.replace('tolerance_origin = "toy: the fake engine is 5 % above the fake theory"', ""))
    with pytest.raises(ConfigError, match=r"'S vs lun'.*tolerance_origin.*missing"):
        config.load(env["exps"] / "toy")
    out = reproduce(env, cli=True)
    assert out.returncode != 0
    assert "tolerance_origin" in out.stderr and "S vs lun" in out.stderr


def test_unknown_keys_and_kinds_are_configuration_errors(env):
    write_experiment(env["exps"], EXPERIMENT.replace('kind = "greater_than"', 'kind = "bigger"'))
    with pytest.raises(ConfigError, match="'bigger' is not a check kind"):
        config.load(env["exps"] / "toy")
    write_experiment(env["exps"], EXPERIMENT.replace('line = true', 'line = true\nlnie = 1'))
    with pytest.raises(ConfigError, match="unknown key.*lnie"):
        config.load(env["exps"] / "toy")


# --- the whole run, through the command line ------------------------------------------------

def test_reproduce_scores_writes_figures_and_a_complete_scorecard(env):
    out = reproduce(env)
    assert out.returncode == 0, out.stdout + out.stderr
    assert calls(env) == 5
    card = scorecard(env)
    for k in ("profile", "git_commit", "generated_at", "engine_version", "wall_s", "checks"):
        assert k in card
    assert card["profile"] == "quick" and card["engine_version"] == "bagnold 0.0.0-fake"
    for row in card["checks"]:
        for k in REQUIRED_KEYS:
            assert k in row, (k, row)
        assert row["tolerance_origin"]
    by = {r["check"]: r for r in card["checks"]}
    u = next(r for n, r in by.items() if n.startswith("U minimum"))
    assert u["passed"] is True and 0.2 < u["value"] < 0.3   # fake minimum at 0.232
    lun = [r for n, r in by.items() if n.startswith("S vs lun @")]
    assert len(lun) == 5 and all(r["passed"] for r in lun)
    assert all(abs(r["deviation"] - 0.05) < 1e-9 for r in lun)
    mono = [r for n, r in by.items() if n.startswith("lower e lower S")]
    assert len(mono) == 1 and mono[0]["passed"] is True
    kin = [r for n, r in by.items() if n.startswith("kinetic dominates")]
    assert len(kin) == 1 and kin[0]["passed"] is True     # only nu = 0.1 is below 0.15
    rep = env["reports"] / "toy"
    for f in ("toy_S.png", "toy_S.svg", "toy_S.csv", "toy_S_theory.csv", "points.csv"):
        assert (rep / f).stat().st_size > 0, f
    md = (env["reports"] / "scorecard.md").read_text()
    assert "### S vs lun — 5 pass" in md and "| curve[restitution=0.8,solids_fraction=0.1] |" in md
    assert "3/5" in out.stderr or "5/5 points done" in out.stderr


def test_second_run_recomputes_nothing(env):
    assert reproduce(env).returncode == 0
    assert calls(env) == 5
    out = reproduce(env)
    assert out.returncode == 0 and calls(env) == 5
    assert "5 cached" in out.stderr


def test_changed_parameter_recomputes_exactly_the_changed_points(env):
    assert reproduce(env).returncode == 0
    write_experiment(env["exps"], EXPERIMENT.replace("[0.1, 0.2, 0.3, 0.4]", "[0.1, 0.2, 0.3, 0.35]"))
    assert reproduce(env).returncode == 0
    assert calls(env) == 6
    assert env["counter"].read_text().splitlines()[-1] == "10 0.35"


def test_rebuilt_engine_invalidates_the_cache(env):
    assert reproduce(env).returncode == 0
    env["exe"].write_text(FAKE_ENGINE + "\n# rebuilt\n")
    assert reproduce(env).returncode == 0
    assert calls(env) == 10


def test_interrupted_run_is_reported_and_the_rerun_reuses_finished_points(env):
    out = reproduce(env, FAKE_FAIL_ON="3")
    assert out.returncode != 0
    assert "all sweep points ran" in out.stdout
    card = scorecard(env)
    ran = next(r for r in card["checks"] if r["check"] == "all sweep points ran")
    assert ran["passed"] is False and ran["value"] == 4 and "simulated failure" in ran["note"]
    assert any(r["passed"] is False and r["note"] == "point did not run" for r in card["checks"])
    assert not list((env["reports"] / ".cache").glob(".tmp-*"))  # no half point left behind
    assert calls(env) == 5
    out = reproduce(env)
    assert out.returncode == 0, out.stdout
    assert calls(env) == 6  # only the failed point ran again


def test_killed_run_resumes_without_reading_half_points(env):
    cmd = [sys.executable, "-m", "bagnold_pipeline", "reproduce", "--profile", "quick",
           "--experiments-dir", str(env["exps"]), "--reports-dir", str(env["reports"]), "--jobs", "1"]
    e = {**os.environ, "PYTHONPATH": str(ROOT / "engine" / "python"), "FAKE_SLEEP": "0.4"}
    proc = subprocess.Popen(cmd, env=e, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 60
    while calls(env) < 3 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the runner and the engine it started, mid-point
    proc.wait()
    finished = [p for p in (env["reports"] / ".cache").iterdir() if not p.name.startswith(".tmp-")]
    assert 1 <= len(finished) <= 3
    assert list((env["reports"] / ".cache").glob(".tmp-*"))  # the point being run when killed
    before = calls(env)
    out = reproduce(env)
    assert out.returncode == 0, out.stdout + out.stderr
    assert calls(env) - before == 5 - len(finished)
    assert "left by an interrupted run" in out.stderr
    assert not list((env["reports"] / ".cache").glob(".tmp-*"))


def test_failing_check_gives_nonzero_exit_and_names_the_check(env):
    write_experiment(env["exps"], EXPERIMENT, min_lo=0.25)  # fake minimum is at 0.232
    out = reproduce(env, cli=True)
    assert out.returncode == 1
    assert "FAILED toy: U minimum" in out.stdout
    assert "U minimum" in (env["reports"] / "scorecard.md").read_text().split("## Failed checks")[1]


def test_theory_tolerance_is_applied_with_the_stderr(env):
    # 5 % above theory with a 1 % stderr: a 2 % tolerance + 2 stderr (~4 %) must fail.
    write_experiment(env["exps"], EXPERIMENT.replace("tolerance = 0.1", "tolerance = 0.02"))
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    lun = [r for r in rows if r["check"].startswith("S vs lun @")]
    assert lun and not any(r["passed"] for r in lun)
    assert "k*stderr, z = 2;" in lun[0]["tolerance_origin"]
    assert "Student-t" in lun[0]["tolerance_origin"]  # the fake engine states no dof: k = z


def test_report_only_rows_never_fail_the_run(env):
    write_experiment(env["exps"], EXPERIMENT.replace("tolerance = 0.1", "report_only = true"))
    out = reproduce(env)
    assert out.returncode == 0, out.stdout
    lun = [r for r in scorecard(env)["checks"] if r["check"].startswith("S vs lun @")]
    assert lun and all(r["passed"] is None for r in lun) and all(r["deviation"] for r in lun)


def test_profile_restricted_check_is_listed_not_scored(env):
    write_experiment(env["exps"], EXPERIMENT.replace('kind = "greater_than"', 'kind = "greater_than"\nprofiles = ["full"]'))
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    kin = [r for r in rows if r["check"].startswith("kinetic dominates")]
    assert len(kin) == 1 and kin[0]["passed"] is None and "not evaluated" in kin[0]["note"]


def test_agreement_pairs_points_that_differ_in_one_parameter(env):
    text = EXPERIMENT + textwrap.dedent('''
        [[sweep]]
        name = "stiff"
        params = { "particles.solids_fraction" = [0.3] }
        set = { "contact.k_star" = 4.0e5 }

        [[check]]
        name = "stiffness"
        category = "invariant"
        kind = "agreement"
        quantity = "S"
        vary = "contact.k_star"
        value = 4.0e5
        reference_value = 1.0e5
        tolerance_origin = "toy"
        ''')
    write_experiment(env["exps"], text)
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    st = [r for r in rows if r["check"].startswith("stiffness")]
    assert len(st) == 1 and st[0]["passed"] is True and st[0]["reference_source"].startswith("simulation: curve[")
    assert calls(env) == 6


def test_list_subcommand(env):
    e = {**os.environ, "PYTHONPATH": str(ROOT / "engine" / "python")}
    out = subprocess.run([sys.executable, "-m", "bagnold_pipeline", "list", "--experiments-dir",
                          str(env["exps"]), "--reports-dir", str(env["reports"])],
                         capture_output=True, text=True, env=e, timeout=60)
    assert out.returncode == 0 and "toy: toy sweep" in out.stdout and "5 points" in out.stdout


def test_repository_experiments_load_and_resolve():
    for d in config.discover(ROOT / "experiments"):
        exp = config.load(d)
        for profile in ("quick", "full"):
            pts = sweep.resolve(exp, profile)
            assert pts, (d.name, profile)
            for p in pts:
                assert tomllib.loads(p.text) == p.scene


def test_experiment_hooks_add_checks_and_replace_plots(env):
    d = env["exps"] / "toy"
    (d / "checks.py").write_text(textwrap.dedent('''
        def extra_checks(ctx):
            s = [r.value("S")[0] for r in ctx.records if r.ok]
            return [ctx.make_row("max S", value=max(s), reference=1.0, reference_source="toy",
                                 tolerance=0.0, tolerance_origin="toy", passed=max(s) < 1.0,
                                 category="benchmark")]
        '''))
    (d / "plot.py").write_text("def plot(ctx):\n    raise RuntimeError('broken figure')\n")
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    by = {r["check"]: r for r in rows}
    assert by["max S"]["passed"] is True and abs(by["max S"]["value"] - 0.832) < 1e-9
    assert by["plot.py hook"]["passed"] is False and "broken figure" in by["plot.py hook"]["note"]
    assert not (env["reports"] / "toy" / "toy_S.png").exists()  # plot.py replaces the generic figure


def test_keys_zipped_with_the_varied_key_do_not_break_pairing(env):
    text = EXPERIMENT.replace(
        'params = { "contact.restitution" = [0.8], "particles.solids_fraction" = [0.1, 0.2, 0.3, 0.4] }',
        'params = { "contact.restitution" = [0.8] }\nzip = { "particles.solids_fraction" = [0.1, 0.2, 0.3, 0.4], '
        '"particles.velocity_fluctuation" = [3.0, 2.0, 1.0, 1.0] }')
    write_experiment(env["exps"], text)
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    u = [r for r in rows if r["check"].startswith("U minimum")]
    assert len(u) == 1 and u[0]["passed"] is True
    # the e = 0.6 point has no velocity_fluctuation, so it is not paired with any e = 0.8 point
    mono = [r for r in rows if r["check"].startswith("lower e lower S")]
    assert len(mono) == 1 and mono[0]["passed"] is False and "differ only in" in mono[0]["note"]


def test_a_misspelt_sweep_axis_fails_the_check_with_its_name(env):
    write_experiment(env["exps"], EXPERIMENT.replace('x = "particles.solids_fraction"\nrange',
                                                     'x = "particles.solid_fraction"\nrange'))
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    u = [r for r in rows if r["check"].startswith("U minimum")]
    assert len(u) == 1 and u[0]["passed"] is False and "'particles.solid_fraction'" in u[0]["note"]


# --- categories, verdicts and the scorecard's counts (issue #17) -------------------------------

def test_check_without_a_known_category_is_a_configuration_error_naming_it(env):
    write_experiment(env["exps"], EXPERIMENT.replace('name = "S vs lun"\ncategory = "theory"\n', 'name = "S vs lun"\n'))
    with pytest.raises(ConfigError, match=r"toy/experiment.toml: check\[1\] \('S vs lun'\)\.category: missing"):
        config.load(env["exps"] / "toy")
    out = reproduce(env, cli=True)
    assert out.returncode == 2 and "S vs lun" in out.stderr and "category" in out.stderr
    for bad in ("paper", "pipeline", "Theory"):
        write_experiment(env["exps"], EXPERIMENT.replace('category = "theory"', f'category = "{bad}"'))
        with pytest.raises(ConfigError, match=rf"toy/experiment.toml: check\[1\] \('S vs lun'\)\.category: "
                                              rf"'{bad}' is not a category; allowed: \['paper_claim'"):
            config.load(env["exps"] / "toy")
    write_experiment(env["exps"], EXPERIMENT.replace('category = "theory"', 'category = "theory"\ncategory_reason = ""'))
    with pytest.raises(ConfigError, match="category_reason: must be a non-empty string"):
        config.load(env["exps"] / "toy")


def test_checks_py_row_without_a_known_category_is_a_configuration_error(env):
    (env["exps"] / "toy" / "checks.py").write_text(textwrap.dedent('''
        def extra_checks(ctx):
            return [ctx.make_row("no category", tolerance_origin="toy", passed=True),
                    ctx.make_row("bad category", tolerance_origin="toy", passed=True, category="claim"),
                    ctx.make_row("bad verdict", tolerance_origin="toy", passed=True, category="theory",
                                 verdict="unresolved"),
                    ctx.make_row("fine", tolerance_origin="toy", passed=True, category="benchmark")]
        '''))
    out = reproduce(env)
    assert out.returncode == 2, out.stdout + out.stderr
    by = {r["check"]: r for r in scorecard(env)["checks"]}
    for name in ("no category", "bad category", "bad verdict"):
        r = by[name]
        assert r["passed"] is False and r["kind"] == "configuration" and r["category"] == "pipeline", r
        assert "toy/checks.py" in r["note"] and repr(name) in r["note"], r["note"]
        assert "FAILED toy: " + name in out.stdout
    assert "missing" in by["no category"]["note"] and "'claim' is not a category" in by["bad category"]["note"]
    assert "needs passed = False" in by["bad verdict"]["note"]
    assert by["fine"]["passed"] is True and by["fine"]["category"] == "benchmark"


def test_every_row_has_category_verdict_n_seeds_dof_and_the_json_counts_them(env):
    assert reproduce(env).returncode == 0
    card = scorecard(env)
    rows = card["checks"]
    for r in rows:
        for k in ("category", "verdict", "n_seeds", "dof"):
            assert k in r, (k, r)
        assert r["verdict"] in config.VERDICTS and r["n_seeds"] == 1
        assert r["dof"] is None  # the fake engine states no dof
    assert card["counted_categories"] == ["paper_claim", "theory", "benchmark", "invariant"]
    assert list(card["counts"]) == [*config.CATEGORIES, "pipeline"]
    expect: dict = {}
    for r in rows:
        expect.setdefault(r["category"], {}).setdefault(r["verdict"], 0)
        expect[r["category"]][r["verdict"]] += 1
    assert {c: v for c, v in card["counts"].items() if v} == expect
    # the toy declares U minimum and lower e lower S as paper claims (one line each), S vs lun as
    # theory (5 points), kinetic dominates as an invariant (1 point); the runner adds one line
    assert card["counts"]["paper_claim"] == {"pass": 2}
    assert card["counts"]["theory"] == {"pass": 5}
    assert card["counts"]["invariant"] == {"pass": 1}
    assert card["counts"]["benchmark"] == {} and card["counts"]["calibration"] == {}
    assert card["counts"]["pipeline"] == {"pass": 1}
    by = {r["check"]: r for r in rows}
    assert by["all sweep points ran"]["category"] == "pipeline"
    assert by["U minimum @ curve"]["category"] == "paper_claim" and by["U minimum @ curve"]["verdict"] == "pass"


def test_headline_reports_paper_claims_first_then_theory_benchmark_invariant(env):
    out = reproduce(env)
    assert out.returncode == 0
    md = (env["reports"] / "scorecard.md").read_text()
    head = md.split("## toy")[0]
    assert "**Paper claims (statements of Walton 1988): 2 passed.**" in head
    order = [head.index(s) for s in ("Paper claims", "- Theory: 5 passed", "- Benchmarks: none",
                                     "- Invariants: 1 passed", "- Calibration: 0 line(s) shown, not counted",
                                     "- Pipeline bookkeeping: 1 passed")]
    assert order == sorted(order), head
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("scorecard:"))
    assert line.index("Paper claims") < line.index("Theory") < line.index("Benchmarks") < line.index("Invariants")
    assert "### S vs lun — 5 pass" in md and "- category: `theory`" in md


CALIBRATION = '''
[[check]]
name = "calibrated S"
category = "calibration"
category_reason = "toy: the input was tuned to give this value"
kind = "theory_deviation"
quantity = "S"
theory = { model = "lun1984", g0 = "carnahan-starling" }
tolerance = TOL
tolerance_origin = "toy"
'''


def test_calibration_lines_are_shown_not_counted_but_a_failed_one_fails_the_run(env):
    write_experiment(env["exps"], EXPERIMENT + CALIBRATION.replace("TOL", "0.1"))
    out = reproduce(env)
    assert out.returncode == 0, out.stdout
    card = scorecard(env)
    cal = [r for r in card["checks"] if r["category"] == "calibration"]
    assert len(cal) == 5 and all(r["verdict"] == "pass" for r in cal)
    assert card["counts"]["calibration"] == {"pass": 5}
    md = (env["reports"] / "scorecard.md").read_text()
    head = md.split("## toy")[0]
    # not counted: the results' tallies are those without the calibration check
    assert "**Paper claims (statements of Walton 1988): 2 passed.**" in head
    assert "- Theory: 5 passed" in head and "- Calibration: 5 line(s) shown, not counted" in head
    assert "no longer hold" not in head
    assert "| curve[restitution=0.8,solids_fraction=0.1] |" in md and "### calibrated S — 5 pass" in md
    # a calibration that no longer holds: still not counted as a result, but the run fails
    write_experiment(env["exps"], EXPERIMENT + CALIBRATION.replace("TOL", "0.01"))
    out = reproduce(env)
    assert out.returncode == 1
    assert "FAILED toy: calibrated S @ curve[restitution=0.8,solids_fraction=0.1] [calibration]" in out.stdout
    head = (env["reports"] / "scorecard.md").read_text().split("## toy")[0]
    assert "**Paper claims (statements of Walton 1988): 2 passed.**" in head
    assert "- Calibration: 5 line(s) shown, not counted (echoes of a calibrated input); 5 no longer hold(s)" in head
    # report-only calibration lines never fail it
    write_experiment(env["exps"], EXPERIMENT + CALIBRATION.replace("TOL", "0.01") + "report_only = true\n")
    assert reproduce(env).returncode == 0
    assert scorecard(env)["counts"]["calibration"] == {"report": 5}


def test_n_seeds_counts_points_that_differ_only_in_the_seed(env):
    text = EXPERIMENT + textwrap.dedent('''
        [[sweep]]
        name = "replicas"
        params = { "contact.restitution" = [0.7], "scene.seed" = [1, 2, 3] }
        ''')
    write_experiment(env["exps"], text)
    (env["exps"] / "toy" / "checks.py").write_text(textwrap.dedent('''
        from bagnold_pipeline.checks import n_seeds
        def extra_checks(ctx):
            reps = [r for r in ctx.records if r.point.group == "replicas"]
            return [ctx.make_row("replicas", tolerance_origin="toy", passed=True, category="invariant",
                                 n_seeds=n_seeds(reps)),
                    ctx.make_row("mixed", tolerance_origin="toy", passed=True, category="invariant",
                                 n_seeds=n_seeds(ctx.records))]
        '''))
    rows = run_experiment("toy", "quick", experiments_dir=env["exps"], reports_dir=env["reports"])
    by = {r["check"]: r for r in rows}
    assert by["replicas"]["n_seeds"] == 3 and by["mixed"]["n_seeds"] == 1
    assert all(r["n_seeds"] == 1 for r in rows if r["check"].startswith("S vs lun @ curve"))


def test_every_repository_experiment_readme_names_its_paper_claim_checks():
    for d in config.discover(ROOT / "experiments"):
        exp = config.load(d)
        text = (d / "README.md").read_text()
        assert "## Paper statements scored" in text, d.name
        section = text.split("## Paper statements scored", 1)[1].split("\n## ", 1)[0]
        for c in exp.checks:
            assert c["category"] in config.CATEGORIES
            if c["category"] == "paper_claim":
                assert f"`{c['name']}`" in section, (d.name, c["name"])
