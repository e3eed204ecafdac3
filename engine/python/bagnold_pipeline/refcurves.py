"""Reference curves for profile checks and plots: a column pair of a file in reference_data/ (with
its metadata.toml entry, reference_data/README.md), or a formula from the experiment's checks.py.

    reference_curve = { data = "weinhart_2012_chute/H10A26L2M0.5B0.5W0.2Stress1_profile.csv",
                        coordinate = "z", value = "nu",          # column names in the metadata
                        stderr = "nu_err",                        # optional column
                        coordinate_shift = 0.0, value_scale = 1.0 }  # optional: y = z + shift
    reference_curve = { hook = "bagnold_velocity", source = "Silbert et al. 2001, eq. 7" }

`data` is relative to the reference_data/ folder beside the experiments folder. A hook is a
function `f(point, y) -> values` or `-> (values, stderr)` of checks.py, evaluated at the
comparison coordinates of each point (it may read the point's scene: `point.get("key")`).
"""
from __future__ import annotations

import pathlib
import tomllib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .config import Experiment


class CurveError(ValueError):
    pass


@dataclass
class ReferenceCurve:
    source: str                       # cited in the scorecard row
    units: str
    x: np.ndarray | None = None       # own coordinates (shifted); None for a formula
    value: np.ndarray | None = None
    stderr: np.ndarray | None = None
    fn: Callable | None = None
    label: str = "reference"

    def at(self, point, coords: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(values, stderr or None) at `coords`; linear interpolation of a tabulated curve, never
        extrapolated (a coordinate outside the table is a CurveError)."""
        coords = np.asarray(coords, dtype=float)
        if self.fn is not None:
            try:
                out = self.fn(point, coords)
            except Exception as exc:  # an experiment's formula must fail its row, not the run
                raise CurveError(f"{self.label}: the formula raised {type(exc).__name__}: {exc}") from None
            vals, err = out if isinstance(out, tuple) else (out, None)
            vals = np.broadcast_to(np.asarray(vals, dtype=float), coords.shape).copy()
            return vals, None if err is None else np.broadcast_to(np.asarray(err, float), coords.shape).copy()
        outside = coords[(coords < self.x[0]) | (coords > self.x[-1])]
        if len(outside):
            raise CurveError(f"{self.label}: coordinate(s) {outside[:3].tolist()} outside the "
                             f"reference's range [{self.x[0]:g}, {self.x[-1]:g}] (no extrapolation)")
        err = None if self.stderr is None else np.interp(coords, self.x, self.stderr)
        return np.interp(coords, self.x, self.value), err


def reference_root(exp: Experiment) -> pathlib.Path:
    return exp.directory.resolve().parent.parent / "reference_data"


def load(spec: dict, exp: Experiment) -> ReferenceCurve:
    if "hook" in spec:
        return _hook(spec, exp)
    return _data(spec, exp)


def _hook(spec: dict, exp: Experiment) -> ReferenceCurve:
    from . import hooks  # here: hooks imports checks, which imports this module
    mod = hooks.load(exp, "checks.py")
    fn = getattr(mod, spec["hook"], None) if mod is not None else None
    if not callable(fn):
        raise CurveError(f"reference_curve hook {spec['hook']!r}: no such function in "
                         f"{exp.directory / 'checks.py'}")
    return ReferenceCurve(source=f"{spec['source']} (formula: checks.py {spec['hook']})",
                          units=spec.get("units", "as the measured profile"), fn=fn,
                          label=spec.get("label", spec["hook"]))


def _data(spec: dict, exp: Experiment) -> ReferenceCurve:
    root = reference_root(exp)
    path = root / spec["data"]
    meta_path = path.parent / "metadata.toml"
    if not path.is_file():
        raise CurveError(f"reference file {path} not found")
    if not meta_path.is_file():
        raise CurveError(f"{path}: no metadata.toml beside it (reference_data/README.md: every "
                         "reference names its source)")
    with open(meta_path, "rb") as fh:
        meta = tomllib.load(fh)
    entry = next((f for f in meta.get("files", []) if f.get("file") == path.name), None)
    if entry is None or not str(entry.get("source", "")).strip():
        raise CurveError(f"{meta_path}: no [[files]] entry with a source for {path.name!r}")
    columns = {c.get("name"): c for c in entry.get("columns", [])}
    wanted = [spec["coordinate"], spec["value"]] + ([spec["stderr"]] if spec.get("stderr") else [])
    unknown = [c for c in wanted if c not in columns]
    if unknown:
        raise CurveError(f"{meta_path}: {path.name} has no column(s) {unknown}; it has {list(columns)}")
    table = _read(path, entry, list(columns))
    x = table[spec["coordinate"]] + float(spec.get("coordinate_shift", 0.0))
    order = np.argsort(x, kind="stable")
    scale = float(spec.get("value_scale", 1.0))
    value = table[spec["value"]][order] * scale
    err = np.abs(table[spec["stderr"]][order] * scale) if spec.get("stderr") else None
    ds = meta.get("dataset", {})
    col = columns[spec["value"]]
    units = col.get("unit", "not stated") + (f" x {scale:g}" if scale != 1.0 else "")
    src = (f"{ds.get('paper', ds.get('name', path.parent.name))}; reference_data/{spec['data']} "
           f"column {spec['value']} ({col.get('quantity', '')}, {units}) against "
           f"{spec['coordinate']}{_shift(spec)}; source: {entry['source']}; uncertainty: "
           f"{entry.get('uncertainty', ds.get('uncertainty', 'not stated'))}")
    return ReferenceCurve(source=src, units=units, x=x[order], value=value, stderr=err,
                          label=spec.get("label", f"reference: {path.name}"))


def _shift(spec: dict) -> str:
    s = float(spec.get("coordinate_shift", 0.0))
    return f" {'+' if s >= 0 else '-'} {abs(s):g}" if s else ""


def _read(path: pathlib.Path, entry: dict, names: list[str]) -> dict[str, np.ndarray]:
    """Columns of a csv ('#' comments, one header line) or mercury-stat file (header_lines, then
    whitespace-separated rows in the metadata's column order), as reference_data/README.md says."""
    fmt = entry.get("format")
    lines = path.read_text().splitlines()
    if fmt == "csv":
        lines = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
        names = [n.strip() for n in lines[0].split(",")]
        rows = [ln.split(",") for ln in lines[1:]]
    elif fmt == "mercury-stat":
        rows = [ln.split() for ln in lines[int(entry.get("header_lines", 3)):] if ln.strip()]
    else:
        raise CurveError(f"{path}: format {fmt!r} cannot give a profile (csv or mercury-stat)")
    try:
        data = np.array([[float(t) for t in r] for r in rows], dtype=float)
    except ValueError as exc:
        raise CurveError(f"{path}: not a table of numbers: {exc}") from None
    if data.ndim != 2 or data.shape[1] != len(names):
        raise CurveError(f"{path}: {data.shape[1] if data.ndim == 2 else 0} columns, the header or "
                         f"metadata names {len(names)}")
    return {n: data[:, i] for i, n in enumerate(names)}


