#!/usr/bin/python3
"""Do two `bagnold` binaries give the same results bit for bit?

Runs every point of every experiment's chosen profile (default: quick), the example scenes and
gravity piles on walls of its own (four law pairs, side walls, one sliding, a bumpy base, one
and two threads) with both binaries, and compares the final
x, v, w and the summary's steady values exactly. A refactor that promises unchanged results
proves it with this:

    engine/scripts/compare_engines.py OLD/bin/bagnold build/bin/bagnold [--profile quick] [--jobs 2]

Exit 0 when every scene agrees bit for bit, 1 otherwise (each difference is listed).
"""
from __future__ import annotations

import argparse
import concurrent.futures
import json
import pathlib
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "engine" / "python"))
from bagnold_pipeline import config, sweep  # noqa: E402

# Scenes the experiments do not cover: four gravity piles on a floor and two side walls (one
# sliding) over a bumpy base of fixed spheres, x periodic, y and z closed, one per law pair that
# makes walls differ (the piles of the walls refactor's check), and the example scenes.
WALLS = """
[box]
boundary = "explicit"
lo = [0.0, 0.0, 0.0]
length = [6.0, 12.0, 4.0]
periodic = [true, false, false]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
velocity = [0.05, 0.0, 0.0]
[[wall]]
point = [0.0, 0.0, 4.0]
normal = [0.0, 0.0, -1.0]
[body]
gravity = [0.35, -1.0, 0.0]
[run]
time = 20.0
[measure]
every = 50
"""

LAWS = {
    "linear_spring": 'normal = "linear"\nrestitution = 0.7\nstiffness = 2.0e4\ntangential = "spring"\nfriction = 0.5',
    "wb_smooth": 'normal = "walton_braun"\nrestitution = 0.8\nstiffness = 2.0e4',
    "hertz_mindlin": 'normal = "hertz"\nrestitution = 0.8\nyoungs_modulus = 1.0e6\npoisson_ratio = 0.3\n'
                     'tangential = "spring"\nfriction = 0.4',
    "hertz_md": 'normal = "hertz"\nrestitution = 0.8\nyoungs_modulus = 1.0e6\npoisson_ratio = 0.3\n'
                'tangential = "mindlin_deresiewicz"\nfriction = 0.4',
}


def pile_scene(law: str, seed: int = 3) -> str:
    rng = np.random.default_rng(seed)
    rows = []
    for ix in range(6):          # the bumpy base on the floor
        for iz in range(4):
            rows.append(f"[[particles.list]]\nposition = [{ix + 0.5}, 0.5, {iz + 0.5}]\ndiameter = 1.0\n"
                        "density = 1.0\nfixed = true")
    for iy in range(4):          # 60 free spheres of mixed sizes, spinning, some touching the walls
        for ix in range(5):
            for iz in range(3):
                x = [0.6 + 1.15 * ix, 1.8 + 1.2 * iy, 0.55 + 1.4 * iz] + rng.uniform(-0.05, 0.05, 3)
                v, w = rng.uniform(-0.3, 0.3, 3), rng.uniform(-1.0, 1.0, 3)
                rows.append(f"[[particles.list]]\nposition = {list(map(float, x))}\nvelocity = {list(map(float, v))}\n"
                            f"angular_velocity = {list(map(float, w))}\ndiameter = {float(rng.uniform(0.9, 1.05))}\n"
                            "density = 1.0")
    return "\n".join(rows) + "\n" + WALLS + "[contact]\n" + LAWS[law] + "\n"


def scenes(profile: str, only: list[str] | None = None) -> list[tuple[str, str, list[str]]]:
    """(name, scene text, extra arguments) for every scene to compare."""
    out = []
    for path in config.discover(ROOT / "experiments"):
        exp = config.load(path)
        if only and exp.name not in only:
            continue
        for p in sweep.resolve(exp, profile):
            out.append((f"{exp.name}/{p.id}", p.text, []))
    for law in LAWS:
        pile = pile_scene(law)
        out.append((f"own/pile_{law}", pile, []))
        out.append((f"own/pile_{law}-2-threads", pile, ["--threads", "2"]))
    for example in sorted((ROOT / "engine" / "examples").glob("*.toml")):
        out.append((f"example/{example.stem}", example.read_text(), []))
    sheared = next((t for n, t, _ in out if n.startswith("fig4")), None)  # frictional, sheared
    if sheared:
        out.append(("own/fig4-first-point-2-threads", sheared, ["--threads", "2"]))
    return out


def run(exe: str, work: pathlib.Path, text: str, args: list[str]) -> tuple[int, dict, dict]:
    work.mkdir(parents=True)
    (work / "scene.toml").write_text(text)
    r = subprocess.run([exe, "run", work / "scene.toml", "--out", work / "o.h5", "--summary", work / "s.json",
                        "--quiet", *args], capture_output=True, text=True)
    final = {}
    if (work / "o.h5").exists():
        with h5py.File(work / "o.h5", "r") as f:
            final = {k: f["final"][k][:] for k in ("x", "v", "w") if "final" in f}
    summary = json.loads((work / "s.json").read_text()) if (work / "s.json").exists() else {}
    return r.returncode, final, summary


def compare(name: str, text: str, args: list[str], old: str, new: str, tmp: pathlib.Path) -> list[str]:
    safe = "".join(c if c.isalnum() else "_" for c in name)
    a = run(old, tmp / safe / "old", text, args)
    b = run(new, tmp / safe / "new", text, args)
    diffs = []
    if a[0] != b[0]:
        diffs.append(f"exit code {a[0]} vs {b[0]}")
    for k in ("x", "v", "w"):
        if k in a[1] and (k not in b[1] or not np.array_equal(a[1][k], b[1][k])):
            diffs.append(f"final {k} differs")
    sa, sb = a[2].get("steady", {}), b[2].get("steady", {})
    if sa != sb:
        keys = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
        diffs.append("summary steady values differ: " + ", ".join(keys))
    return diffs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--profile", default="quick")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--experiments", nargs="*", help="only these experiments (default: all)")
    args = ap.parse_args()
    todo = scenes(args.profile, args.experiments)
    bad = 0
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(compare, n, t, a, args.old, args.new, pathlib.Path(tmp)): n for n, t, a in todo}
        for fut in concurrent.futures.as_completed(futures):
            diffs = fut.result()
            bad += bool(diffs)
            print(f"{'DIFFERS' if diffs else 'same   '} {futures[fut]}{': ' + '; '.join(diffs) if diffs else ''}")
    print(f"{len(todo) - bad} of {len(todo)} scenes bit-identical")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
