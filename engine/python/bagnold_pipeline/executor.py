"""Running many points at once (one single-threaded engine per core), with a progress line."""
from __future__ import annotations

import concurrent.futures as cf
import json
import os
import pathlib
import sys
import threading
import time
from dataclasses import dataclass

from .cache import Cache, point_key
from .engine import EngineIdentity, run_scene
from .sweep import Point


@dataclass
class PointResult:
    key: str
    ok: bool
    summary: dict | None
    cached: bool
    wall_s: float
    error: str = ""
    out_dir: pathlib.Path | None = None  # the finished point's cache directory (out.h5 etc.)


def cost(p: Point) -> float:
    """Relative cost of a point, for ordering (longest first) and the ETA.

    Steps scale with strain * steps_per_collision * sqrt(k_star) (dt ~ t_c ~ k^-1/2), work per
    step with the particle count.
    """
    def num(key, default):
        v = p.get(key)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else default
    k = num("contact.k_star", 1.0e5)
    return (num("particles.count", 100.0) * num("run.strain", 10.0)
            * num("run.steps_per_collision", 50.0) * max(k, 1.0) ** 0.5)


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m{s % 60:02d}s" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


class Progress:
    def __init__(self, total: int, cached: int, total_cost: float, jobs: int):
        self.total, self.cached, self.done, self.failed = total, cached, cached, 0
        self.remaining_cost, self.done_cost = total_cost, 0.0
        self.jobs = jobs
        self.t0 = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.lock = threading.Lock()

    def update(self, ok: bool, c: float) -> None:
        with self.lock:
            self.done += 1
            self.failed += 0 if ok else 1
            self.done_cost += c
            self.remaining_cost -= c
            self.show()

    def show(self, final: bool = False) -> None:
        el = time.monotonic() - self.t0
        eta = "?"
        if self.done_cost > 0:
            eta = _hms(el * self.remaining_cost / self.done_cost)
        line = (f"[reproduce] {self.done}/{self.total} points done ({self.cached} cached, "
                f"{self.failed} failed), elapsed {_hms(el)}, ETA {eta if self.done < self.total else '0m00s'}")
        if self.tty:
            sys.stderr.write("\r" + line + ("\n" if final else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def run_points(points: list[Point], engine: EngineIdentity, cache: Cache, jobs: int | None = None,
               log=None) -> dict[str, PointResult]:
    """Run every point not already in the cache; returns results by cache key.

    Identical scenes (same key) run once. Failed points are not cached, so a rerun retries them.
    """
    jobs = max(1, jobs or os.cpu_count() or 1)
    stale = cache.sweep_stale()
    if stale and log:
        log(f"removed {stale} unfinished point(s) left by an interrupted run")
    by_key: dict[str, Point] = {}
    for p in points:
        by_key.setdefault(point_key(p.text, engine), p)
    results: dict[str, PointResult] = {}
    todo = []
    for key, p in by_key.items():
        summary = cache.lookup(key)
        if summary is not None:
            results[key] = PointResult(key, True, summary, True, float(summary.get("wall_s", 0.0)),
                                       out_dir=cache.path(key))
        else:
            todo.append((key, p))
    todo.sort(key=lambda kp: -cost(kp[1]))
    prog = Progress(len(by_key), len(results), sum(cost(p) for _, p in todo), jobs)
    prog.show(final=not todo)
    if not todo:
        return results

    def work(key: str, p: Point) -> PointResult:
        tmp = cache.scratch(key)
        t0 = time.monotonic()
        try:
            out = run_scene(engine.exe, tmp, p.text)
            wall = time.monotonic() - t0
            summary = None
            if out.returncode == 0:
                try:
                    summary = json.loads((tmp / "summary.json").read_text())
                except (OSError, json.JSONDecodeError) as exc:
                    return PointResult(key, False, None, False, wall, f"engine exited 0 but summary.json "
                                       f"is unreadable: {exc}")
                cache.commit(tmp, key, {"point": p.id, "experiment": p.experiment, "wall_s": wall,
                                        "engine": engine.token})
                return PointResult(key, True, summary, False, wall, out_dir=cache.path(key))
            tail = out.stderr.strip()[-2000:]
            return PointResult(key, False, None, False, wall, f"engine exit {out.returncode}: {tail}")
        finally:
            if tmp.exists():
                Cache.discard(tmp)

    with cf.ThreadPoolExecutor(max_workers=jobs) as pool:
        futs = {pool.submit(work, key, p): (key, p) for key, p in todo}
        for fut in cf.as_completed(futs):
            key, p = futs[fut]
            try:
                r = fut.result()
            except Exception as exc:  # an OS error in one point must not lose the others
                r = PointResult(key, False, None, False, 0.0, f"{type(exc).__name__}: {exc}")
            results[key] = r
            prog.update(r.ok, cost(p))
            if not r.ok and log:
                gist = " / ".join(ln.strip() for ln in r.error.splitlines()[-3:] if ln.strip())
                log(f"point {p.experiment}/{p.id} failed: {gist[-300:]}")
    if prog.tty:
        sys.stderr.write("\n")
    return results
