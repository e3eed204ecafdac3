"""A sheared frictional run killed mid-way and restarted from its checkpoint ends bit-identical
to the uninterrupted run (time series, summary, final state): nothing is lost by an interruption."""
import json
import subprocess
import time

import h5py
import numpy as np

SCENE = """
[scene]
seed = 11
[particles]
count = 125
diameter = 1.0
density = 1.0
solids_fraction = 0.4
[box]
shear_rate = 1.0
[contact]
normal = "walton_braun"
restitution = 0.8
k_star = 1.0e5
tangential = "spring"
friction = 0.5
[run]
strain = 6.0
checkpoint_every = 5000
[measure]
transient_strain = 1.0
"""


def test_killed_run_restarts_bit_identically(bagnold_exe, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    ref = subprocess.run([bagnold_exe, "run", scene, "--out", tmp_path / "ref.h5", "--summary",
                          tmp_path / "ref.json", "--checkpoint", tmp_path / "ref.ckpt", "--quiet"],
                         capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr

    ckpt = tmp_path / "run.ckpt"
    proc = subprocess.Popen([bagnold_exe, "run", scene, "--out", tmp_path / "a.h5", "--summary",
                             tmp_path / "a.json", "--checkpoint", ckpt, "--quiet"])
    deadline = time.time() + 60
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    proc.kill()
    proc.wait()
    assert ckpt.exists(), "no checkpoint was written before the kill"
    with h5py.File(ckpt, "r") as f:
        assert 0 < f.attrs["step"] < json.loads((tmp_path / "ref.json").read_text())["steps"]
        assert f.attrs["run_threads"] == 1
        builds_before, prunes_before = f.attrs["neighbour_builds"], f.attrs["neighbour_prunes"]

    r = subprocess.run([bagnold_exe, "run", scene, "--restart", ckpt, "--checkpoint", ckpt,
                        "--out", tmp_path / "b.h5", "--summary", tmp_path / "b.json", "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a = json.loads((tmp_path / "ref.json").read_text())
    b = json.loads((tmp_path / "b.json").read_text())
    assert a["steady"] == b["steady"]
    # the summary counts the whole run, not only its resumed part: health checks fall on the same
    # steps, so they agree exactly; the list counts include the resumed part's rebuild on restart
    # and may shift by a build or two from there (the skin rule restarts with that rebuild)
    assert a["health"] == b["health"]
    assert b["neighbour_builds"] > builds_before and b["neighbour_prunes"] > prunes_before
    assert abs(b["neighbour_builds"] - a["neighbour_builds"]) <= 3, (a["neighbour_builds"], b["neighbour_builds"])
    with h5py.File(tmp_path / "ref.h5", "r") as fa, h5py.File(tmp_path / "b.h5", "r") as fb:
        for k in fa["timeseries"]:
            assert np.array_equal(fa["timeseries"][k][:], fb["timeseries"][k][:]), k
        for k in ("x", "v", "w"):
            assert np.array_equal(fa["final"][k][:], fb["final"][k][:]), k


SHORT = ["--set", "run.strain=1.2", "--set", "measure.transient_strain=0.5"]


def short_checkpoint(bagnold_exe, tmp_path):
    """The scene, run short with SHORT, and the checkpoint it left."""
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    ckpt = tmp_path / "c.ckpt"
    assert subprocess.run([bagnold_exe, "run", scene, *SHORT, "--checkpoint", ckpt, "--summary",
                           tmp_path / "s.json", "--quiet"]).returncode == 0
    return scene, ckpt


def test_restart_with_another_scene_is_refused(bagnold_exe, tmp_path):
    scene, ckpt = short_checkpoint(bagnold_exe, tmp_path)
    r = subprocess.run([bagnold_exe, "run", scene, "--restart", ckpt, "--checkpoint", ckpt,
                        "--summary", tmp_path / "t.json"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "different scene" in r.stderr


def test_restart_on_another_thread_count_is_refused(bagnold_exe, tmp_path):
    scene, ckpt = short_checkpoint(bagnold_exe, tmp_path)
    r = subprocess.run([bagnold_exe, "run", scene, *SHORT, "--restart", ckpt, "--checkpoint", ckpt,
                        "--threads", "2", "--summary", tmp_path / "t.json"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "1 threads" in r.stderr and "--threads 1" in r.stderr, r.stderr


def wall_pile_scene():
    """20 frictional spheres dropped between two side walls onto a floor of its own material."""
    parts = []
    for k in range(20):
        x, y, z = 0.6 + 1.1 * (k % 4), 0.7 + 1.2 * (k // 8), 0.6 + 1.3 * ((k // 4) % 2)
        parts.append(f"[[particles.list]]\nposition = [{x}, {y}, {z}]\n"
                     f"velocity = [{0.1 * (k % 3)}, -0.5, {0.2 * (k % 2) - 0.1}]\ndiameter = 1.0\ndensity = 1.0")
    return "[particles]\n" + "\n".join(parts) + """
[box]
boundary = "explicit"
lo = [0.0, 0.0, 0.0]
length = [4.5, 20.0, 2.6]
periodic = [true, false, false]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
restitution = 0.5
friction = 0.8
stiffness = 4.0e4
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
friction = 0.1
[[wall]]
point = [0.0, 0.0, 2.6]
normal = [0.0, 0.0, -1.0]
velocity = [0.2, 0.0, 0.0]
[body]
gravity = [0.4, -1.0, 0.0]
[contact]
normal = "walton_braun"
restitution = 0.8
stiffness = 2.0e4
tangential = "spring"
friction = 0.5
[run]
time = 12.0
checkpoint_every = 7919
[measure]
every = 25
transient_time = 2.0
"""


def test_wall_scene_restarts_bit_identically_with_its_wall_loads(bagnold_exe, tmp_path):
    # the checkpoint left by a complete run is its last one, before the end: restarting from it
    # replays the rest, which must end as the uninterrupted run did (sparse wall history restored)
    scene = tmp_path / "pile.toml"
    scene.write_text(wall_pile_scene())
    ckpt = tmp_path / "pile.ckpt"
    ref = subprocess.run([bagnold_exe, "run", scene, "--out", tmp_path / "ref.h5", "--summary", tmp_path / "ref.json",
                          "--checkpoint", ckpt, "--quiet"], capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr
    a = json.loads((tmp_path / "ref.json").read_text())
    with h5py.File(ckpt, "r") as f:
        assert 0 < f.attrs["step"] < a["steps"]
        assert len(f["history/wall_slot"]) > 0, "the test needs wall contacts with history at the checkpoint"
    r = subprocess.run([bagnold_exe, "run", scene, "--restart", ckpt, "--checkpoint", tmp_path / "b.ckpt", "--out", tmp_path / "b.h5",
                        "--summary", tmp_path / "b.json", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    b = json.loads((tmp_path / "b.json").read_text())
    assert a["steady"] == b["steady"] and a["walls"] == b["walls"]
    assert a["walls"][0]["contacts"] > 0 and "e=0.5" in a["walls"][0]["laws"]
    with h5py.File(tmp_path / "ref.h5", "r") as fa, h5py.File(tmp_path / "b.h5", "r") as fb:
        for group in ("timeseries", "wall_timeseries"):
            for k in fa[group]:
                assert np.array_equal(fa[group][k][:], fb[group][k][:]), (group, k)
        for k in ("x", "v", "w"):
            assert np.array_equal(fa["final"][k][:], fb["final"][k][:]), k
