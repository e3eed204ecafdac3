"""A sweep point together with what running it gave."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .executor import PointResult
from .sweep import Point


class MissingQuantity(KeyError):
    pass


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
