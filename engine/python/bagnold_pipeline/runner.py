"""Orchestration: discover, resolve, run (cached, parallel), score, plot, write the scorecard."""
from __future__ import annotations

import csv
import datetime as dt
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time
import traceback

from . import checks as checks_mod
from . import config, engine, hooks, plotting, scorecard, sweep
from .cache import Cache, point_key
from .errors import ConfigError
from .executor import run_points
from .records import Record

DEFAULT_EXPERIMENTS = engine.REPO_ROOT / "experiments"
DEFAULT_REPORTS = engine.REPO_ROOT / "reports"


def _log(msg: str) -> None:
    print(f"[reproduce] {msg}", file=sys.stderr, flush=True)


def _git_commit(root: pathlib.Path) -> str:
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=30)
        return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def select(experiments_dir: pathlib.Path, names: list[str] | None) -> list[pathlib.Path]:
    found = config.discover(experiments_dir)
    if not names:
        return found
    by_name = {p.name: p for p in found}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ConfigError(f"unknown experiment(s) {unknown}; available in {experiments_dir}: "
                          f"{sorted(by_name)}")
    return [by_name[n] for n in dict.fromkeys(names)]


def _config_row(name: str, msg: str) -> dict:
    return checks_mod.make_row(name, "configuration", passed=False, note=msg,
                               tolerance_origin="an experiment must load and resolve to run at all",
                               kind="configuration", category=config.PIPELINE)


def _points_row(name: str, records: list[Record]) -> dict:
    bad = [r for r in records if not r.ok]
    note = "all points ran" if not bad else "points failed: " + "; ".join(
        f"{r.id}: {short_error(r.result.error) if r.result else 'not run'}" for r in bad)
    return checks_mod.make_row(name, "all sweep points ran", value=len(records) - len(bad),
                               reference=len(records), reference_source="the sweep declared in experiment.toml",
                               tolerance=0, tolerance_origin="every declared point must run; a failed "
                               "point is never dropped silently", passed=not bad, note=note,
                               kind="points", category=config.PIPELINE)


def short_error(err: str, limit: int = 240) -> str:
    """The gist of an engine failure: its last few stderr lines on one line."""
    lines = [ln.strip() for ln in err.strip().splitlines() if ln.strip()]
    text = " / ".join(lines[-3:]) or "?"
    return text if len(text) <= limit else "..." + text[-limit:]


def _write_points_csv(path: pathlib.Path, records: list[Record], keys: dict[int, str]) -> None:
    params = list(dict.fromkeys(k for r in records for k in r.point.params))
    names = sorted({n for r in records if r.ok for n in r.result.summary.get("steady", {})})
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["point", "group", "status", "cached", "wall_s", "cache_key", *params,
                    *[c for n in names for c in (n, f"{n}_stderr", f"{n}_dof")]])
        for r in records:
            vals = []
            for n in names:
                q = r.result.summary.get("steady", {}).get(n, {}) if r.ok else {}
                vals += [q.get("mean", ""), q.get("stderr", ""), q.get("dof", "")]
            w.writerow([r.id, r.point.group, "ok" if r.ok else "failed",
                        r.result.cached if r.result else "", f"{r.result.wall_s:.2f}" if r.result else "",
                        keys[id(r)], *[r.point.params.get(p, "") for p in params], *vals])


def _validated_hook_row(exp: config.Experiment, row: dict) -> dict:
    """A row from checks.py obeys the same rules as a declared check: it says where its
    tolerance comes from, or it fails; it names its category, or it is a configuration error
    (kind "configuration": the run exits 2) naming the experiment and the check."""
    base = checks_mod.make_row(exp.name, str(row.get("check", "checks.py row")))
    base.update(row)
    if "verdict" not in row:
        base["verdict"] = checks_mod.verdict_of(base["passed"], bool(base.get("skipped")))
    if not str(base.get("tolerance_origin") or "").strip():
        base["passed"] = False
        base["verdict"] = "fail"
        base["note"] = (base.get("note", "") + " | checks.py row without tolerance_origin").strip(" |")
    try:
        config.check_category(exp.directory / "checks.py", f"row {base['check']!r}", base.get("category"))
        if base["verdict"] not in config.VERDICTS:
            raise ConfigError(f"{exp.directory / 'checks.py'}: row {base['check']!r}: verdict "
                              f"{base['verdict']!r} is not one of {list(config.VERDICTS)}")
        if config.VERDICT_PASSED[base["verdict"]] is not base["passed"]:
            raise ConfigError(f"{exp.directory / 'checks.py'}: row {base['check']!r}: verdict "
                              f"{base['verdict']!r} needs passed = {config.VERDICT_PASSED[base['verdict']]}, "
                              f"got {base['passed']!r}")
    except ConfigError as exc:
        _log(f"configuration error: {exc}")
        base.update(passed=False, verdict="fail", kind="configuration", category=config.PIPELINE,
                    note=f"configuration error: {exc}" + (f" | {base['note']}" if base.get("note") else ""))
    return base


def _score_experiment(exp: config.Experiment, profile: str, records: list[Record], exe: pathlib.Path,
                      out_dir: pathlib.Path) -> list[dict]:
    def theory_fn(spec, q, e, nu):
        return engine.theory_at(exe, spec, q, e, nu)

    def theory_curve(spec, q, e, nus):
        doc = engine.theory(exe, spec["model"], e, None if spec["model"] == "dilute" else nus,
                            spec.get("g0"), spec.get("nu_max"))
        if spec["model"] == "dilute":
            return [float(doc[q])] * len(nus)
        return [float(r[q]) for r in doc["rows"]]

    rows = [_points_row(exp.name, records)]
    rows += checks_mod.evaluate(exp, profile, records, theory_fn)
    ctx = hooks.HookContext(exp, profile, records, out_dir, theory_fn, theory_curve,
                            lambda cfg: plotting.generic_plot(cfg, exp, records, theory_curve, out_dir))
    def hook_failed(filename: str, exc: Exception) -> dict:
        where = traceback.format_exc(limit=3).splitlines()[-2].strip()
        return checks_mod.make_row(exp.name, f"{filename} hook", passed=False, kind="hook",
                                   category=config.PIPELINE,
                                   tolerance_origin="an experiment's own Python must run without error",
                                   note=f"{type(exc).__name__}: {exc} | {where}")

    try:
        mod = hooks.load(exp, "checks.py")
        if mod is not None and hasattr(mod, "extra_checks"):
            rows += [_validated_hook_row(exp, r) for r in (mod.extra_checks(ctx) or [])]
    except Exception as exc:
        rows.append(hook_failed("checks.py", exc))
    try:
        mod = hooks.load(exp, "plot.py")
        if mod is not None and hasattr(mod, "plot"):
            mod.plot(ctx)
        else:
            for p in exp.plots:
                if not p.get("profiles") or profile in p["profiles"]:
                    ctx.warnings += ctx.generic_plot(p)[1]
    except Exception as exc:
        rows.append(hook_failed("plot.py" if (exp.directory / "plot.py").is_file() else "figures", exc))
    for w in ctx.warnings:
        _log(f"{exp.name}: {w}")
    (out_dir / "warnings.txt").write_text("".join(w + "\n" for w in ctx.warnings))
    return rows


def _run(paths: list[pathlib.Path], profile: str, reports_dir: pathlib.Path, exe: pathlib.Path | None,
         jobs: int | None) -> tuple[list[dict], dict, bool]:
    t0 = time.monotonic()
    rows: list[dict] = []
    config_error = False
    loaded: list[tuple[config.Experiment, list[sweep.Point]]] = []
    for p in paths:
        try:
            exp = config.load(p)
            pts = sweep.resolve(exp, profile)
            if not pts:
                raise ConfigError(f"{exp.toml_path}: profile {profile!r} selects no sweep points")
            loaded.append((exp, pts))
        except ConfigError as exc:
            config_error = True
            _log(f"configuration error: {exc}")
            rows.append(_config_row(p.name, str(exc)))

    if exe is not None and not (exe.is_file() and os.access(exe, os.X_OK)):
        raise ConfigError(f"engine executable {exe} not found or not executable")
    ident = engine.identify(exe.resolve() if exe is not None else engine.find_engine())
    cache = Cache(reports_dir / ".cache")
    all_points = [pt for _, pts in loaded for pt in pts]
    _log(f"profile {profile}: {len(loaded)} experiment(s), {len(all_points)} point(s), "
         f"engine {ident.version} ({ident.exe}), {jobs or os.cpu_count()} parallel")
    results = run_points(all_points, ident, cache, jobs, log=_log) if all_points else {}

    for exp, pts in loaded:
        out_dir = reports_dir / exp.name
        out_dir.mkdir(parents=True, exist_ok=True)
        keys = {}
        records = []
        for pt in pts:
            k = point_key(pt.text, ident)
            rec = Record(pt, results.get(k))
            keys[id(rec)] = k
            records.append(rec)
        logs = out_dir / "logs"
        shutil.rmtree(logs, ignore_errors=True)  # logs of points that failed in an earlier run
        for r in records:
            if not r.ok:
                logs.mkdir(exist_ok=True)
                (logs / f"{r.id.replace('/', '_')}.log").write_text(
                    r.point.text + "\n# engine stderr\n" + (r.result.error if r.result else "not run"))
        _write_points_csv(out_dir / "points.csv", records, keys)
        try:
            exp_rows = _score_experiment(exp, profile, records, ident.exe, out_dir)
        except Exception as exc:  # one broken experiment must not take the others down
            exp_rows = [_points_row(exp.name, records), checks_mod.make_row(
                exp.name, "scoring", passed=False, kind="scoring", category=config.PIPELINE,
                tolerance_origin="scoring and plotting must run without error",
                note=f"{type(exc).__name__}: {exc}")]
            _log(f"{exp.name}: scoring failed:\n{traceback.format_exc()}")
        (out_dir / "checks.json").write_text(json.dumps(scorecard._clean(exp_rows), indent=1,
                                                        ensure_ascii=False) + "\n")
        rows += exp_rows
        config_error |= any(r.get("kind") == "configuration" for r in exp_rows)

    header = {
        "profile": profile,
        "git_commit": _git_commit(engine.REPO_ROOT),  # the code that produced the numbers
        "generated_at": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "engine_version": ident.version,
        "wall_s": time.monotonic() - t0,
    }
    return rows, header, config_error


def run_experiment(name: str, profile: str = "quick", *, experiments_dir=None, reports_dir=None,
                   exe=None, jobs: int | None = None) -> list[dict]:
    """Run one experiment (cached, parallel), write reports/<name>/, return its scorecard rows.

    Each row has experiment, check, value, stderr, dof, n_seeds, reference, reference_source,
    tolerance, tolerance_origin, category, verdict, passed (True/False, None for report-only or
    skipped), note. Does not write the global scorecard. Raises ConfigError for an unknown experiment or a missing engine.
    """
    exp_dir = pathlib.Path(experiments_dir or DEFAULT_EXPERIMENTS)
    rep_dir = pathlib.Path(reports_dir or DEFAULT_REPORTS)
    rows, _, _ = _run(select(exp_dir, [name]), profile, rep_dir, pathlib.Path(exe) if exe else None, jobs)
    return rows


def reproduce(profile: str = "full", names: list[str] | None = None, *, experiments_dir=None,
              reports_dir=None, exe=None, jobs: int | None = None) -> int:
    """The `make reproduce` entry point; returns the process exit code (0 all checks pass,
    1 some line failed, calibration lines included, 2 a configuration error)."""
    exp_dir = pathlib.Path(experiments_dir or DEFAULT_EXPERIMENTS)
    rep_dir = pathlib.Path(reports_dir or DEFAULT_REPORTS)
    rows, header, config_error = _run(select(exp_dir, names), profile, rep_dir,
                                      pathlib.Path(exe) if exe else None, jobs)
    scorecard.write(rep_dir / "scorecard.json", rep_dir / "scorecard.md", header, rows)
    # Every line whose passed is False fails the run, calibration lines included: they are not
    # counted as results, but a calibration that no longer holds breaks the lines that rely on it
    # (experiments/README.md, "Categories and verdicts").
    failed = [r for r in rows if r["passed"] is False]
    print(f"scorecard: {scorecard.headline(rows, markdown=False)} -> {rep_dir / 'scorecard.md'}")
    for r in failed:
        cat = r.get("category")
        print(f"FAILED {r['experiment']}: {r['check']}" + (f" [{cat}]" if cat else "")
              + (f" ({r['note']})" if r.get("note") else ""))
    if config_error:
        return 2
    return 1 if failed else 0
