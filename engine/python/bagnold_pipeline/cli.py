"""Command line: `reproduce` and `list`."""
from __future__ import annotations

import argparse
import pathlib
import sys

from . import config, sweep
from .cache import Cache, point_key
from .engine import find_engine, identify
from .errors import ConfigError
from .runner import DEFAULT_EXPERIMENTS, DEFAULT_REPORTS, reproduce, select


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="bagnold_pipeline", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, help_ in (("reproduce", "run experiments, write reports/ and the scorecard"),
                        ("list", "list the experiments and their points per profile")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--profile", default="full" if name == "reproduce" else "quick",
                       help="profile declared by every experiment: quick or full")
        p.add_argument("--experiments", nargs="*", default=None, metavar="NAME",
                       help="experiment names (default: all)")
        p.add_argument("--experiments-dir", type=pathlib.Path, default=DEFAULT_EXPERIMENTS)
        p.add_argument("--reports-dir", type=pathlib.Path, default=DEFAULT_REPORTS)
        if name == "reproduce":
            p.add_argument("--jobs", type=int, default=None, help="parallel engine runs (default: all cores)")
    return ap


def _list(args) -> int:
    try:
        ident = identify(find_engine())
    except ConfigError:
        ident = None
    cache = Cache(args.reports_dir / ".cache")
    rc = 0
    for p in select(args.experiments_dir, args.experiments):
        try:
            exp = config.load(p)
            pts = sweep.resolve(exp, args.profile)
        except ConfigError as exc:
            print(f"{p.name}: CONFIGURATION ERROR: {exc}")
            rc = 2
            continue
        cached = sum(cache.lookup(point_key(pt.text, ident)) is not None for pt in pts) if ident else 0
        groups = ", ".join(f"{g}: {sum(pt.group == g for pt in pts)}"
                           for g in dict.fromkeys(pt.group for pt in pts))
        cats = ", ".join(f"{c} {n}" for c in config.CATEGORIES
                         if (n := sum(k["category"] == c for k in exp.checks)))
        print(f"{exp.name}: {exp.title}\n  profile {args.profile}: {len(pts)} points ({cached} cached) "
              f"[{groups}], {len(exp.checks)} declared checks" + (f" ({cats})" if cats else "")
              + ("; checks.py adds its own" if (exp.directory / "checks.py").is_file() else ""))
    return rc


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.cmd == "list":
            return _list(args)
        return reproduce(args.profile, args.experiments or None, experiments_dir=args.experiments_dir,
                         reports_dir=args.reports_dir, jobs=args.jobs)
    except ConfigError as exc:
        print(f"bagnold_pipeline: error: {exc}", file=sys.stderr)
        return 2
