"""engine/bench/report.py (`make bench`): the quick mode end to end (structure, keys and plots,
not numbers), and the pieces whose logic can be checked on synthetic data: the Pareto front, the
reference extrapolation, the rigid-limit convergence rule and the stability.py merge.
"""
import importlib
import json
import math
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "bench"))

report = importlib.import_module("report")
pareto = importlib.import_module("pareto")
rigid_limit = importlib.import_module("rigid_limit")
run_bench = importlib.import_module("run_bench")

LMP = pathlib.Path("/usr/bin/lmp")


def test_front_keeps_only_non_dominated_rows():
    rows = [{"wall_s": 1.0, "rel_error_S": 0.1}, {"wall_s": 2.0, "rel_error_S": 0.05},
            {"wall_s": 3.0, "rel_error_S": 0.08},  # dominated by the 2 s run
            {"wall_s": 0.5, "rel_error_S": 0.3}, {"wall_s": 2.0, "rel_error_S": 0.2}]  # dominated
    assert [(r["wall_s"], r["rel_error_S"]) for r in pareto.front(rows)] == [(0.5, 0.3), (1.0, 0.1), (2.0, 0.05)]


def _ladder(nu, slope, k_stars, se=1e-3):
    # exact straight line in k*^(-1/2) with S(inf) = 1: the extrapolation must find 1
    return [{"engine": "bagnold", "nu": nu, "k_star": k, "n": 125, "dt_over_tc": 0.02, "avg_strain": 20.0,
             "S": 1.0 + slope * k ** -0.5, "S_err": se, "P": 2.0, "P_err": se, "T": 0.5, "T_err": se} for k in k_stars]


def test_reference_is_extrapolated_only_when_the_trend_is_resolved():
    plan = {"nus": (0.3, 0.5), "default": {"n": 125, "k_star": 1e5, "spc": 50.0}, "rigid_k_fit_min": 1e4,
            "dt_ladder_avg_strain": 20.0}
    rigid = _ladder(0.3, 30.0, (1e4, 1e5, 1e6)) + _ladder(0.5, 0.0, (1e4, 1e5, 1e6))
    runs = {f"{nu:g}": {"n": 512, "k_star": 1e5, "dt_over_tc": 0.02, "avg_strain": 100.0,
                        "S": 1.0 + (30.0 if nu == 0.3 else 0.0) * 1e5 ** -0.5, "S_err": 1e-3, "P": 2.0, "P_err": 1e-3}
            for nu in plan["nus"]}
    ref = pareto.reference({"plan": plan, "rows": [], "reference_runs": runs}, rigid)
    # slope 30 / (s.e. ~1e-3 / spread of x) is resolved: shifted to the k* -> inf value 1.0
    assert ref["0.3"]["S"]["corrections"]["stiffness"]["resolved"]
    assert ref["0.3"]["S"]["value"] == pytest.approx(1.0, abs=1e-9)
    assert ref["0.3"]["S"]["stderr"] > 1e-3  # the shift's uncertainty is carried
    # no trend: the run's value and s.e. unchanged
    assert not ref["0.5"]["S"]["corrections"]["stiffness"]["resolved"]
    assert ref["0.5"]["S"]["value"] == 1.0 and ref["0.5"]["S"]["stderr"] == 1e-3
    rows = pareto.errors([{"nu": 0.5, "S": 1.0005, "S_err": 1e-3, "P": 2.1, "P_err": 1e-3}], ref)
    assert not rows[0]["resolved_S"] and rows[0]["resolved_P"]
    assert rows[0]["rel_error_P"] == pytest.approx(0.05)
    assert rows[0]["rel_error_P_unc"] == pytest.approx(math.hypot(1e-3, 1e-3) / 2.0)


def test_converged_k_is_the_first_rung_all_stiffer_runs_agree_with():
    rows = _ladder(0.3, 0.0, (1e3, 1e4, 1e5, 1e6))
    rows[0]["S"] += 0.1  # the softest rung is off by 100 s.e.
    assert rigid_limit.converged_k(rows) == {"0.3": 1e4}
    rows[-1]["T"] += 0.1  # now the stiffest differs from everything below it
    assert rigid_limit.converged_k(rows) == {"0.3": None}


def test_stability_results_are_merged_or_reported_missing(tmp_path, monkeypatch):
    monkeypatch.setattr(report, "STABILITY", tmp_path / "absent.py")
    got = report.stability(tmp_path, quick=True)
    assert got["stable_dt_over_tc"] is None and "not present" in got["note"]
    script = tmp_path / "stability.py"
    script.write_text("import json, pathlib, sys\n"
                      "out = pathlib.Path(sys.argv[sys.argv.index('--out') + 1]); out.mkdir(parents=True)\n"
                      "assert '--quick' in sys.argv\n"
                      "(out / 'stability.json').write_text(json.dumps({'stable_dt_over_tc': {'linear': 0.31}}))\n")
    monkeypatch.setattr(report, "STABILITY", script)
    got = report.stability(tmp_path / "out", quick=True)
    assert got["stable_dt_over_tc"] == {"linear": 0.31}
    assert (tmp_path / "out" / "stability.json").exists()  # written next to the report's files


@pytest.mark.skipif(not LMP.exists(), reason=f"{LMP} missing (Debian package lammps)")
def test_quick_report_writes_every_section(tmp_path, bagnold_exe):
    # the side-by-side has its own tests (test_bench_quick.py) and costs a minute; stability.py
    # belongs to another module: both are skipped here
    rc = report.main(["--quick", "--out", str(tmp_path), "--skip", "side_by_side", "stability"])
    assert rc == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("pareto", "pareto_reference", "pareto_front", "error_per_second", "stable_dt_over_tc",
                "smooth_vs_general_speedup", "threads_2_over_1", "rigid_limit", "cost_scaling", "kernel_variants",
                "profile", "time_budget", "machine"):
        assert key in s, key
    assert not s["failed_sections"]
    engines = {r["engine"] for r in s["pareto"]}
    assert engines == {"bagnold", "lammps"}
    assert {r["nu"] for r in s["pareto"]} == {0.1, 0.3, 0.5}
    for r in s["pareto"]:
        for k in ("engine", "nu", "wall_s", "rel_error_S", "n", "k_star", "dt_over_tc", "avg_strain"):
            assert k in r
    assert any(r["is_default"] for r in s["pareto"])
    assert set(s["error_per_second"]) == {"bagnold", "lammps"}
    assert set(s["threads_2_over_1"]) == {"1000", "10000"}
    assert s["threads_2_over_1"]["1000"] > 0  # the quick scan has N = 1000 at the thread nu
    # the vCPU probe (both CPUs, every repetition) and the per-phase thread ratios
    sync = s["cost_scaling"]["sync_probe"]
    assert (sync is None) == (not run_bench.bench_engine_exe().exists())  # None only without bench_engine
    assert sync is None or (len(sync["fork_join_us"]) == len(sync["barrier_us"]) > 0
                            and all(0 < x < 1e4 for x in sync["fork_join_us"] + sync["barrier_us"]))
    probe = s["cost_scaling"]["vcpu_probe"]
    assert probe is None or (0 < s["threads_even_split_ceiling"] <= 2.0 and probe["slow_over_fast"])
    phases = s["cost_scaling"]["phase_1_over_2_threads"]
    assert phases and all(r["forces"] > 0 and 0 < r["share_1_thread"]["integrate"] < 1 for r in phases)
    assert s["stable_dt_over_tc"] is None and s["stable_dt_over_tc_note"]
    assert s["machine"]["load_average_start"]
    for stem in ("pareto", "rigid_limit", "cost_scaling", "kernel_variants"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 0
        assert (tmp_path / f"{stem}.csv").exists() or (tmp_path / f"{stem}_summary.json").exists()
    readme = (tmp_path / "README.md").read_text()
    assert "Time budget" in readme and "QUICK" in readme
    assert "Per phase (`bagnold run --timing`)" in readme
