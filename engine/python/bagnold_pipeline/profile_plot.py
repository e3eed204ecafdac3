"""The `profile` plot kind: depth profiles of one quantity, the coordinate (y, normal to the base)
on the vertical axis as depth profiles are drawn, ±1 stderr shaded, the reference curve overlaid.

Writes <name>.{png,svg}, <name>.csv (point, group, coordinate, value, stderr) and, with a
reference curve, <name>_reference.csv (one curve for a data file; one per point for a formula,
evaluated at that point's bins).
"""
from __future__ import annotations

import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .config import Experiment  # noqa: E402
from .plotting import point_label, save_figure  # noqa: E402
from .records import MissingOutput, Record  # noqa: E402
from .refcurves import CurveError, load  # noqa: E402
from .sweep import matches  # noqa: E402


def plot(cfg: dict, exp: Experiment, records: list[Record],
         out_dir: pathlib.Path) -> tuple[list[pathlib.Path], list[str]]:
    warnings: list[str] = []
    name, q = cfg["name"], cfg["profile"]
    groups = {g.name: g for g in exp.sweeps}
    lo, hi = cfg.get("range", [-np.inf, np.inf])
    curve = None
    if cfg.get("reference_curve"):
        try:
            curve = load(cfg["reference_curve"], exp)
        except CurveError as exc:
            warnings.append(f"plot {name}: reference curve not drawn: {exc}")
    fig, ax = plt.subplots(figsize=(5.6, 6.0))
    palette = plt.get_cmap("tab10").colors
    data_rows, ref_rows, units = [], [], None
    for i, r in enumerate(r for r in records if r.ok and matches(r.point, cfg["where"], cfg.get("groups"))):
        try:
            prof = r.profile(q)
        except MissingOutput as exc:  # also ProfileError
            warnings.append(f"plot {name}: {exc}")
            continue
        units = units or (prof.units, prof.coordinate, prof.coordinate_units)
        keep = (prof.x >= lo) & (prof.x <= hi)
        y, v = prof.x[keep], prof.value[keep]
        s = prof.stderr[keep] if prof.stderr is not None else np.zeros(len(y))
        col = palette[i % len(palette)]
        ax.plot(v, y, "-", color=col, lw=1.3, label=point_label(groups[r.point.group].label, r))
        if prof.stderr is not None:
            ax.fill_betweenx(y, v - s, v + s, color=col, alpha=0.25, lw=0)
        data_rows += [(r.id, r.point.group, yy, vv, ss) for yy, vv, ss in zip(y, v, s)]
        if curve is not None and curve.fn is not None:
            try:
                rv, _ = curve.at(r.point, y)
            except (CurveError, ValueError) as exc:
                warnings.append(f"plot {name}: reference at {r.id}: {exc}")
                continue
            ax.plot(rv, y, "--", color=col, lw=1.0, label=f"{curve.label} ({r.id})")
            ref_rows += [(curve.label, r.id, yy, vv) for yy, vv in zip(y, rv)]
    if curve is not None and curve.fn is None:
        keep = (curve.x >= lo) & (curve.x <= hi)
        ax.plot(curve.value[keep], curve.x[keep], "k--", lw=1.0, label=curve.label)
        ref_rows += [(curve.label, "", yy, vv) for yy, vv in zip(curve.x[keep], curve.value[keep])]
    qunits, coord, cunits = units or ("", "y", "")
    ax.set_xlabel(cfg.get("xlabel", f"{q}" + (f" [{qunits}]" if qunits else "")))
    ax.set_ylabel(cfg.get("ylabel", f"{coord}" + (f" [{cunits}]" if cunits else "")))
    if cfg.get("logx"):
        ax.set_xscale("log")
    if cfg.get("title"):
        ax.set_title(cfg["title"], fontsize=10)
    ax.grid(True, alpha=0.25)
    if data_rows:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, f"no profile {q!r}", transform=ax.transAxes, ha="center")
        warnings.append(f"plot {name}: no point has a profile {q!r}")
    fig.tight_layout()
    files = save_figure(fig, out_dir, name)
    files.append(_csv(out_dir / f"{name}.csv", ["point", "group", coord, q, f"{q}_stderr"], data_rows))
    if ref_rows:
        files.append(_csv(out_dir / f"{name}_reference.csv", ["curve", "point", coord, q], ref_rows))
    return files, warnings


def _csv(path: pathlib.Path, header: list[str], rows: list[tuple]) -> pathlib.Path:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path
