"""The generic figure: one quantity against one swept parameter, with error bars and theory curves.

An experiment overrides it with `plot.py` (function `plot(ctx)`), see experiments/README.md.
"""
from __future__ import annotations

import csv
import pathlib
from collections import defaultdict
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .config import Experiment  # noqa: E402
from .records import MissingQuantity, Record  # noqa: E402
from .sweep import matches  # noqa: E402

# (spec, e, nus) -> values of the plotted quantity, one per nu
TheoryCurveFn = Callable[[dict, str, float, list[float]], list[float]]

G0_NAMES = {"carnahan-starling": "Carnahan–Starling", "lun-savage": "Lun–Savage"}
MODEL_NAMES = {"lun1984": "Lun et al. 1984", "gd1999": "Garzó & Dufty 1999", "dilute": "dilute limit"}


def save_figure(fig, out_dir: pathlib.Path, stem: str) -> list[pathlib.Path]:
    """Write `fig` as <stem>.png and <stem>.svg in out_dir, close it, return the files.
    One place for the format and resolution of every figure in reports/."""
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for ext in ("png", "svg"):
        f = out_dir / f"{stem}.{ext}"
        fig.savefig(f, dpi=150)
        files.append(f)
    plt.close(fig)
    return files


def point_label(template: str, rec: Record) -> str:
    """A sweep group's legend label with {key} replaced by the point's scene values."""
    out = template
    for k, v in rec.point.flat.items():
        out = out.replace("{" + k + "}", f"{v:g}" if isinstance(v, float) else str(v))
    return out


def theory_label(spec: dict) -> str:
    if spec.get("label"):
        return spec["label"]
    g0 = f", g0 {G0_NAMES.get(spec['g0'], spec['g0'])}" if spec.get("g0") else ""
    return f"{MODEL_NAMES.get(spec['model'], spec['model'])}{g0}"


def generic_plot(cfg: dict, exp: Experiment, records: list[Record], theory_curve: TheoryCurveFn,
                 out_dir: pathlib.Path) -> tuple[list[pathlib.Path], list[str]]:
    """Draw one [[plot]] table; returns (files written, warnings)."""
    if cfg.get("kind") == "profile":
        from . import profile_plot  # here: profile_plot imports this module
        return profile_plot.plot(cfg, exp, records, out_dir)
    warnings: list[str] = []
    xk, q = cfg["x"], cfg["y"]
    inputs = exp.theory_inputs or {}
    e_key, nu_key = inputs.get("e"), inputs.get("nu")
    # theory curves are drawn per value of the model's e, so by default the data are coloured by
    # it too; without a theory, by sweep group
    series_by = cfg.get("series_by", e_key)
    groups = {g.name: g for g in exp.sweeps}
    sel = [r for r in records if r.ok and matches(r.point, cfg["where"], cfg.get("groups"))]
    series: dict[tuple, list[tuple[float, float, float, str]]] = defaultdict(list)
    labels: dict[tuple, str] = {}
    for r in sel:
        try:
            y, s = r.value(q)
        except MissingQuantity as exc:
            warnings.append(str(exc))
            continue
        key = (r.point.group, r.point.get(series_by) if series_by else r.point.group)
        series[key].append((float(r.point.get(xk)), y, s, r.id))
        labels[key] = point_label(groups[r.point.group].label, r)
    svals = sorted({k[1] for k in series if isinstance(k[1], (int, float))}) if series_by else \
        [g for g in groups if any(k[0] == g for k in series)]
    palette = plt.get_cmap("tab10").colors
    color = {v: palette[i % len(palette)] for i, v in enumerate(svals)}

    fig, ax = plt.subplots(figsize=(9.0, 5.0))
    rows_csv = []
    order = {g: i for i, g in enumerate(groups)}
    for key, pts in sorted(series.items(), key=lambda kv: (order[kv[0][0]], str(kv[0][1]))):
        pts.sort()
        g = groups[key[0]]
        x, y, s = (np.array([p[i] for p in pts]) for i in range(3))
        ax.errorbar(x, y, yerr=s, fmt=g.marker + ("-" if g.line else ""), color=color.get(key[1], "k"),
                    capsize=3, ms=5, lw=1.2, label=labels[key])
        rows_csv += [(key[0], key[1], *p) for p in pts]

    theory_rows = []
    labelled_texts: set[str] = set()
    xs_data = [p[0] for pts in series.values() for p in pts]
    if cfg["theory"] and xk != nu_key:
        warnings.append(f"plot {cfg['name']}: theory curves need x = the theory's nu input "
                        f"{nu_key!r}, not {xk!r}; not drawn")
    elif cfg["theory"] and xs_data:
        lo, hi = cfg.get("theory_x", [min(xs_data), max(xs_data)])
        nus = [float(v) for v in np.round(np.linspace(lo, hi, 51), 6)]
        evals = sorted({float(r.point.get(e_key)) for r in sel if r.point.get(e_key) is not None})
        lines = [t for t in cfg["theory"] if t.get("style", "dashed") == "dashed"]
        bands = [t for t in cfg["theory"] if t.get("style") == "band"]
        labelled: set[int] = set()  # one legend entry per theory; the colour says which e

        def once(t, text):
            if id(t) in labelled:
                return None
            labelled.add(id(t))
            labelled_texts.add(text)
            return text
        for e in evals:
            c = color.get(e, "0.3") if series_by == e_key else "0.3"
            curves = {}
            for t in cfg["theory"]:
                try:
                    curves[id(t)] = np.array(theory_curve(t, q, e, nus))
                except Exception as exc:  # the figure is still drawn without the curve
                    warnings.append(f"theory {t['model']} at e={e:g}: {exc}")
                    continue
                theory_rows += [(t["model"], t.get("g0", ""), e, n, v) for n, v in zip(nus, curves[id(t)])]
            for j, t in enumerate(lines):
                if id(t) in curves:
                    ax.plot(nus, curves[id(t)], ls=("--", ":", "-.")[j % 3], color=c, lw=1.2,
                            label=once(t, f"{theory_label(t)} (colour: same e)"))
            base = next((curves[id(t)] for t in lines if id(t) in curves), None)
            for t in bands:
                if id(t) in curves and base is not None:
                    ax.fill_between(nus, base, curves[id(t)], color=c, alpha=0.18, lw=0,
                                    label=once(t, f"band: to {theory_label(t)}"))
    ax.set_xlabel(cfg.get("xlabel", xk))
    ax.set_ylabel(cfg.get("ylabel", q))
    if cfg.get("logy"):
        ax.set_yscale("log")
    if cfg.get("logx"):
        ax.set_xscale("log")
    if cfg.get("title"):
        ax.set_title(cfg["title"], fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    handles, texts = ax.get_legend_handles_labels()
    order = sorted(range(len(texts)), key=lambda i: texts[i] in labelled_texts)  # data, then theory
    if handles:
        ax.legend([handles[i] for i in order], [texts[i] for i in order], fontsize=7, loc="upper left",
                  bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    else:
        ax.text(0.5, 0.5, "no point ran", transform=ax.transAxes, ha="center")
        warnings.append(f"plot {cfg['name']}: no data")
    fig.tight_layout()
    files = save_figure(fig, out_dir, cfg['name'])
    data = out_dir / f"{cfg['name']}.csv"
    with open(data, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["group", series_by or "series", xk, q, f"{q}_stderr", "point"])
        w.writerows(rows_csv)
    files.append(data)
    if theory_rows:
        tf = out_dir / f"{cfg['name']}_theory.csv"
        with open(tf, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["model", "g0", e_key, nu_key, q])
            w.writerows(theory_rows)
        files.append(tf)
    return files, warnings
