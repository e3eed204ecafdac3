"""reports/scorecard.json and reports/scorecard.md.

Lines are counted apart by category (config.CATEGORIES, experiments/README.md "Categories and
verdicts"): paper claims first, then theory, benchmarks, invariants; calibration lines are shown
but not counted as results; the runner's own bookkeeping (category "pipeline") last."""
from __future__ import annotations

import json
import math
import pathlib
from typing import Any

from .config import CATEGORIES, PIPELINE, VERDICTS

REQUIRED_KEYS = ("experiment", "check", "value", "stderr", "reference", "reference_source",
                 "tolerance", "tolerance_origin", "passed", "note", "category", "verdict", "n_seeds",
                 "dof")
COUNTED = ("paper_claim", "theory", "benchmark", "invariant")  # the results; calibration is not one
UNCATEGORISED = "uncategorised"
_TITLES = {"paper_claim": "Paper claims (statements of Walton 1988)", "theory": "Theory",
           "benchmark": "Benchmarks", "invariant": "Invariants", "calibration": "Calibration",
           PIPELINE: "Pipeline", UNCATEGORISED: "Uncategorised"}
_VERDICT_WORDS = {"pass": "passed", "fail": "failed", "contradicts": "contradict the claim",
                  "unresolved": "unresolved", "report": "reported only", "skipped": "not in this profile"}


def counts(rows: list[dict]) -> dict[str, dict[str, int]]:
    """{category: {verdict: n}} over every line, categories in scorecard order (each present,
    possibly empty), verdicts in config.VERDICTS order, zero counts left out."""
    cats = [*CATEGORIES, PIPELINE]
    extra = sorted({r.get("category") or UNCATEGORISED for r in rows} - set(cats))
    out: dict[str, dict[str, int]] = {}
    for c in cats + extra:
        mine = [r for r in rows if (r.get("category") or UNCATEGORISED) == c]
        out[c] = {v: n for v in VERDICTS if (n := sum(r.get("verdict") == v for r in mine))}
    return out


def _tally(c: dict[str, int]) -> str:
    parts = [f"{c[v]} {_VERDICT_WORDS[v]}" for v in VERDICTS if c.get(v) and v != "skipped"]
    return ", ".join(parts) if parts else "none"


def headline(rows: list[dict], markdown: bool = True) -> str:
    """Paper claims first, then theory, benchmarks, invariants; calibration shown, not counted."""
    cnt = counts(rows)
    parts = [f"{_TITLES[c]}: {_tally(cnt[c])}" for c in COUNTED]
    cal = cnt["calibration"]
    n_cal = sum(n for v, n in cal.items() if v != "skipped")
    bad = sum(cal.get(v, 0) for v in ("fail", "contradicts", "unresolved"))
    cal_text = (f"Calibration: {n_cal} line(s) shown, not counted (echoes of a calibrated input)"
                + (f"; {bad} no longer hold(s) and fail(s) the run" if bad else ""))
    pipe = cnt[PIPELINE]
    pipe_text = f"Pipeline bookkeeping: {_tally(pipe)}"
    others = [f"{_TITLES.get(c, c)}: {_tally(cnt[c])}" for c in cnt if c not in (*CATEGORIES, PIPELINE)]
    n_skip = sum(c.get("skipped", 0) for c in cnt.values())
    skip_text = f"{n_skip} line(s) not in this profile" if n_skip else ""
    if not markdown:
        return "; ".join(p for p in [*parts, cal_text, pipe_text, *others, skip_text] if p)
    first, rest = parts[0], parts[1:]
    lines = [f"**{first}.**", ""] + [f"- {p}" for p in rest] + [f"- {cal_text}", f"- {pipe_text}"]
    lines += [f"- {p}" for p in others] + ([f"- {skip_text}"] if skip_text else [])
    return "\n".join(lines)


def _clean(v: Any) -> Any:
    """JSON has no NaN/inf: write them as null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


def _num(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def verdict(r: dict) -> str:
    """The row's verdict as shown in scorecard.md (failing verdicts in bold capitals)."""
    v = r.get("verdict")
    if v is None:  # a row from an older producer: derive it
        v = "skipped" if r.get("skipped") else {True: "pass", False: "fail", None: "report"}[r["passed"]]
    return f"**{v.upper()}**" if v in ("fail", "contradicts", "unresolved") else v


def _cell(x: Any) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


def _atomic_write(path: pathlib.Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _value_cell(r: dict) -> str:
    vs = _num(r["value"]) + (f" ± {_num(r['stderr'])}" if r.get("stderr") is not None else "")
    extra = []
    if r.get("dof") is not None:
        extra.append(f"{r['dof']:.3g} dof")
    if (r.get("n_seeds") or 1) > 1:
        extra.append(f"{r['n_seeds']} seeds")
    return vs + (f" ({', '.join(extra)})" if extra else "")


def markdown(header: dict, rows: list[dict]) -> str:
    lines = [
        "# Scorecard", "",
        f"profile `{header['profile']}` · commit `{header['git_commit']}` · engine "
        f"`{header['engine_version']}` · generated {header['generated_at']} · wall {header['wall_s']:.0f} s", "",
        headline(rows), "",
        "One line per check and point, counted by what it tests (experiments/README.md, \"Categories "
        "and verdicts\"): a *paper claim* is a statement of Walton (1988); *theory* compares with a "
        "published theory; a *benchmark* with a published numerical or experimental benchmark; an "
        "*invariant* is an identity the engine must satisfy by construction (conservation, symmetry, "
        "dimensional scaling, the rigid limit); a *calibration* line echoes a value fixed by an input "
        "and is shown, not counted. Each measured value is compared with its reference allowing for "
        "its standard error (its dof and the number of seeds behind it are given); the rule of each "
        "check is stated with its tolerance origin.", "",
    ]
    for exp in dict.fromkeys(r["experiment"] for r in rows):
        lines += [f"## {exp}", ""]
        erows = [r for r in rows if r["experiment"] == exp]
        ecnt = counts(erows)
        lines += ["- " + "; ".join(f"{c}: {_tally(v)}" for c, v in ecnt.items() if v), ""]
        for g in dict.fromkeys(r.get("group", r["check"]) for r in erows):
            grows = [r for r in erows if r.get("group", r["check"]) == g]
            first = grows[0]
            verdicts = [verdict(r) for r in grows]
            summary = ", ".join(f"{verdicts.count(v)} {v.strip('*').lower()}"
                                for v in dict.fromkeys(verdicts))
            lines += [f"### {g} — {summary}", "",
                      f"- category: `{first.get('category') or UNCATEGORISED}`"
                      + (f" ({first['category_reason']})" if first.get("category_reason") else ""),
                      f"- tolerance {_num(first['tolerance'])}; origin: {first['tolerance_origin']}"]
            if first.get("claim"):
                lines.append(f"- claim: {first['claim']}")

            def src(r):
                s = r["reference_source"]
                return s.removesuffix(f"; claim: {r['claim']}").removeprefix(f"claim: {r['claim']}") \
                    if r.get("claim") else s
            srcs = list(dict.fromkeys(src(r) for r in grows if src(r)))
            if len(srcs) == 1:
                lines.append(f"- reference: {srcs[0]}")
            lines += ["", "| at | value ± stderr | reference | result | note |", "|---|---|---|---|---|"]
            for r in grows:
                vs = _value_cell(r)
                ref = _num(r["reference"]) + (f" ± {_num(r['reference_stderr'])}"
                                              if r.get("reference_stderr") is not None else "")
                note = r.get("note", "")
                if len(srcs) > 1:
                    note = f"{note} (reference: {src(r)})".strip()
                lines.append("| " + " | ".join(_cell(c) for c in (r.get("at") or "–", vs, ref, verdict(r), note))
                             + " |")
            lines.append("")
    failed = [r for r in rows if r["passed"] is False]
    if failed:
        lines += ["## Failed checks", ""] + [
            f"- {r['experiment']}: {r['check']} [{r.get('category') or UNCATEGORISED}]: {r.get('note', '')}"
            for r in failed] + [""]
    return "\n".join(lines)


def write(path_json: pathlib.Path, path_md: pathlib.Path, header: dict, rows: list[dict]) -> None:
    doc = {**header, "counted_categories": list(COUNTED), "counts": counts(rows), "checks": rows}
    _atomic_write(path_json, json.dumps(_clean(doc), indent=1,
                                        ensure_ascii=False) + "\n")
    _atomic_write(path_md, markdown(header, rows))
