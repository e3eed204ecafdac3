"""A sweep point together with what running it gave."""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

from .executor import PointResult
from .sweep import Point


class MissingQuantity(KeyError):
    pass


class MissingOutput(MissingQuantity):
    """A point's output file or a dataset in it is not there. The message names the point and
    the file (a KeyError would print it quoted)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass
class Record:
    point: Point
    result: PointResult | None

    @property
    def ok(self) -> bool:
        return self.result is not None and self.result.ok

    @property
    def id(self) -> str:
        return self.point.id

    def value(self, quantity: str) -> tuple[float, float]:
        """(mean, stderr) of a steady quantity from the engine summary; scalars have stderr 0."""
        if not self.ok:
            raise MissingQuantity(f"point {self.id} did not run")
        s = self.result.summary
        steady = s.get("steady", {})
        if quantity in steady:
            q = steady[quantity]
            m = q.get("mean")
            e = q.get("stderr")
            return (float("nan") if m is None else float(m), float("nan") if e is None else float(e))
        if isinstance(s.get(quantity), (int, float)):
            return float(s[quantity]), 0.0
        raise MissingQuantity(f"quantity {quantity!r} is not in the summary of {self.id}; steady has "
                              f"{sorted(steady)}")

    def output_path(self, filename: str = "out.h5") -> pathlib.Path:
        """The one place that knows where a point's engine output lives (its cache directory):
        checks and plots read the HDF5 file through this, never by building a path themselves.
        Raises MissingOutput naming the point if it did not run or the file is not there."""
        if not self.ok:
            raise MissingOutput(f"point {self.id} did not run: it has no {filename}")
        d = self.result.out_dir
        path = d / filename if d is not None else None
        if path is None or not path.is_file():
            raise MissingOutput(f"point {self.id}: no output file {path or filename} "
                                "(the run's cache directory holds none)")
        return path

    def profile(self, name: str):
        """The depth profile `name` from this point's out.h5 (layout: profiles.py and
        experiments/README.md, "Profiles in the run output"); ProfileError if it is not there."""
        from . import profiles  # profiles imports this module
        return profiles.read(self.output_path(), name, self.id)

    def dof(self, quantity: str) -> float | None:
        """Effective degrees of freedom of the stderr (summary key "dof"), or None if the summary
        has none (older engines, or a value that is not a statistical estimate): the verdict then
        treats the stderr as exact."""
        q = (self.result.summary or {}).get("steady", {}).get(quantity, {}) if self.ok else {}
        d = q.get("dof") if isinstance(q, dict) else None
        return float(d) if isinstance(d, (int, float)) and not isinstance(d, bool) and d > 0 else None

    def plateau(self, quantity: str) -> bool:
        q = (self.result.summary or {}).get("steady", {}).get(quantity, {}) if self.ok else {}
        return bool(q.get("plateau", True))


def finite(*xs: float) -> bool:
    return all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in xs)
