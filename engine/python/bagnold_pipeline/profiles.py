"""Depth profiles in a run's HDF5 output: the layout the engine writes and the pipeline reads.

The contract (experiments/README.md, "Profiles in the run output"), one group per quantity:

    /profiles/<name>/               e.g. nu, u_x, T, sigma_yy
        <coordinate>  float64 [n]   bin centres (or coarse-graining points), strictly increasing;
                                    the dataset is named by the group's `coordinate` attribute
        value         float64 [n]   the time-averaged quantity at each coordinate
        stderr        float64 [n]   optional: its standard error, bin by bin
        dof           float64 [n]   optional: the effective dof of each stderr (or a scalar `dof`
                                    attribute for all bins); absent: the stderr is treated as exact
      attributes:
        coordinate        str       "y" (normal to the base in Bagnold's convention)
        coordinate_units  str       e.g. "d"
        units             str       units of value, e.g. "1", "(g d)^(1/2)", "rho_p g d"
        kernel_width      float     coarse-graining width in coordinate units (0: sharp bins)
        window            float[2]  [start, end] of the time average, in the run's time units

A missing group, dataset or attribute is a ProfileError naming the point, the file and the
dataset, so an engine that does not (yet) write a profile fails the check that needs it loudly.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from .records import MissingOutput

GROUP = "profiles"
REQUIRED_ATTRS = ("coordinate", "coordinate_units", "units", "kernel_width", "window")


class ProfileError(MissingOutput):
    pass


@dataclass(frozen=True)
class Profile:
    name: str
    coordinate: str             # the coordinate's name, e.g. "y"
    x: np.ndarray               # coordinate values, increasing
    value: np.ndarray
    stderr: np.ndarray | None   # None: the output gives no per-bin stderr
    dof: np.ndarray | None      # per-bin effective dof; None: exact (or not known)
    units: str
    coordinate_units: str
    kernel_width: float
    window: tuple[float, float]
    source: str                 # "<file>:/profiles/<name>", for notes and error messages


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def read(path: pathlib.Path, name: str, point: str) -> Profile:
    """The profile `name` of one point's output file (see the module docstring for the layout)."""
    import h5py  # here, not at import: only experiments with profiles need it

    where = f"/{GROUP}/{name}"

    def fail(msg: str) -> ProfileError:
        return ProfileError(f"point {point}: {path}: {msg}")

    with h5py.File(path, "r") as h:
        if GROUP not in h:
            raise fail(f"no group /{GROUP} (the engine wrote no profiles); needed: {where}")
        if name not in h[GROUP]:
            raise fail(f"no profile {where}; the file has {sorted(h[GROUP])}")
        g = h[GROUP][name]
        missing = [a for a in REQUIRED_ATTRS if a not in g.attrs]
        if missing:
            raise fail(f"{where} lacks attribute(s) {missing} (required: {list(REQUIRED_ATTRS)})")
        coord = _text(g.attrs["coordinate"])
        for ds in (coord, "value"):
            if ds not in g:
                raise fail(f"no dataset {where}/{ds}")
        x = np.asarray(g[coord][()], dtype=float)
        value = np.asarray(g["value"][()], dtype=float)
        stderr = np.asarray(g["stderr"][()], dtype=float) if "stderr" in g else None
        if "dof" in g:
            dof = np.asarray(g["dof"][()], dtype=float)
        elif "dof" in g.attrs:
            dof = np.full(x.shape, float(g.attrs["dof"]))
        else:
            dof = None
        window = tuple(float(w) for w in np.ravel(g.attrs["window"]))
        attrs = {a: g.attrs[a] for a in ("units", "coordinate_units", "kernel_width")}
    for label, arr in (("value", value), ("stderr", stderr), ("dof", dof)):
        if arr is not None and arr.shape != x.shape:
            raise fail(f"{where}/{label} has shape {arr.shape}, {where}/{coord} has {x.shape}")
    if x.ndim != 1 or len(x) < 2 or not np.all(np.diff(x) > 0):
        raise fail(f"{where}/{coord} must be 1-D, strictly increasing, with >= 2 entries")
    if len(window) != 2:
        raise fail(f"{where} attribute window must be [start, end], got {window}")
    return Profile(name=name, coordinate=coord, x=x, value=value, stderr=stderr, dof=dof,
                   units=_text(attrs["units"]), coordinate_units=_text(attrs["coordinate_units"]),
                   kernel_width=float(attrs["kernel_width"]), window=window,
                   source=f"{path.name}:{where}")


def write(path: pathlib.Path, name: str, x, value, *, stderr=None, dof=None, coordinate: str = "y",
          units: str = "1", coordinate_units: str = "d", kernel_width: float = 0.0,
          window=(0.0, 0.0)) -> None:
    """Append one profile in the contract's layout: the reference for the engine side, and what
    the tests write synthetic outputs with."""
    import h5py

    with h5py.File(path, "a") as h:
        g = h.require_group(GROUP).create_group(name)
        g.create_dataset(coordinate, data=np.asarray(x, dtype=float))
        g.create_dataset("value", data=np.asarray(value, dtype=float))
        if stderr is not None:
            g.create_dataset("stderr", data=np.asarray(stderr, dtype=float))
        if dof is not None:
            if np.ndim(dof) == 0:
                g.attrs["dof"] = float(dof)
            else:
                g.create_dataset("dof", data=np.asarray(dof, dtype=float))
        g.attrs.update(coordinate=coordinate, coordinate_units=coordinate_units, units=units,
                       kernel_width=float(kernel_width), window=np.asarray(window, dtype=float))
