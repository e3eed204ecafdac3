"""The verdicts use a Student-t quantile when the engine states the stderr's degrees of freedom
(engine/include/bagnold/stats/block_average.hpp; reports/statistics/STDERR_CALIBRATION.md)."""
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "engine" / "python"))

from bagnold_pipeline import checks  # noqa: E402
from bagnold_pipeline.records import Record  # noqa: E402


def test_k_is_z_without_dof_and_the_t_quantile_with_it():
    assert checks.k_factor(2.0, (0.1, None)) == 2.0
    assert checks.k_factor(2.0) == 2.0
    # dof 3: t at P = Phi(2) = 0.97725 (scipy: 3.3068)
    assert checks.k_factor(2.0, (0.1, 3.0)) == pytest.approx(stats.t.ppf(stats.norm.cdf(2.0), 3), rel=1e-12)
    assert checks.k_factor(2.0, (0.1, 3.0)) == pytest.approx(3.3068, abs=1e-3)
    # many dof: back to z
    assert checks.k_factor(2.0, (0.1, 1e6)) == pytest.approx(2.0, abs=1e-4)


def test_combined_dof_is_welch_satterthwaite():
    # equal stderrs, dof 3 each: (2 s^2)^2 / (2 s^4 / 3) = 6 dof
    assert checks.k_factor(2.0, (0.1, 3.0), (0.1, 3.0)) == pytest.approx(stats.t.ppf(stats.norm.cdf(2.0), 6))
    # an exact partner contributes variance but no dof uncertainty: (s1^2 + s2^2)^2 / (s1^4 / 3)
    nu = (0.01 + 0.01) ** 2 / (0.1 ** 4 / 3)
    assert checks.k_factor(2.0, (0.1, 3.0), (0.1, None)) == pytest.approx(stats.t.ppf(stats.norm.cdf(2.0), nu))


def _record(mean, stderr, dof):
    q = {"mean": mean, "stderr": stderr, "plateau": True}
    if dof is not None:
        q["dof"] = dof
    point = SimpleNamespace(id="p", get=lambda k: {"contact.restitution": 0.8,
                                                   "particles.solids_fraction": 0.3}[k])
    return Record(point=point, result=SimpleNamespace(ok=True, summary={"steady": {"S": q}}))


def _theory_rows(rec):
    exp = SimpleNamespace(name="toy", references={},
                          theory_inputs={"e": "contact.restitution", "nu": "particles.solids_fraction"})
    check = {"name": "S vs theory", "kind": "theory_deviation", "quantity": "S", "z": 2.0,
             "tolerance": 0.0, "tolerance_origin": "test", "theory": {"model": "lun1984"},
             "category": "theory"}
    cx = checks._Ctx(exp, check, theory=lambda spec, q, e, nu: 1.0)
    return checks.theory_deviation(cx, [rec])


def test_theory_deviation_widens_with_few_dof_only():
    # 2.5 stderr off: fails at k = z = 2 (no dof stated, an old summary), passes at dof 3
    # (k = 3.31), fails again at dof 1000 (k = 2.00).
    assert _theory_rows(_record(1.25, 0.1, None))[0]["passed"] is False
    row = _theory_rows(_record(1.25, 0.1, 3))[0]
    assert row["passed"] is True
    assert "k = 3.31" in row["note"] and "Student-t" in row["tolerance_origin"]
    assert _theory_rows(_record(1.25, 0.1, 1000))[0]["passed"] is False
    assert not math.isnan(row["value"])
