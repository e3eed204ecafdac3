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


def test_restart_with_another_scene_is_refused(bagnold_exe, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    ckpt = tmp_path / "c.ckpt"
    assert subprocess.run([bagnold_exe, "run", scene, "--set", "run.strain=1.2", "--set",
                           "measure.transient_strain=0.5", "--checkpoint", ckpt, "--summary",
                           tmp_path / "s.json", "--quiet"]).returncode == 0
    r = subprocess.run([bagnold_exe, "run", scene, "--restart", ckpt, "--checkpoint", ckpt,
                        "--summary", tmp_path / "t.json"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "different scene" in r.stderr


def test_restart_on_another_thread_count_is_refused(bagnold_exe, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    ckpt = tmp_path / "c.ckpt"
    assert subprocess.run([bagnold_exe, "run", scene, "--set", "run.strain=1.2", "--set",
                           "measure.transient_strain=0.5", "--checkpoint", ckpt, "--summary",
                           tmp_path / "s.json", "--quiet"]).returncode == 0
    r = subprocess.run([bagnold_exe, "run", scene, "--set", "run.strain=1.2", "--set",
                        "measure.transient_strain=0.5", "--restart", ckpt, "--checkpoint", ckpt,
                        "--threads", "2", "--summary", tmp_path / "t.json"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "1 threads" in r.stderr and "--threads 1" in r.stderr, r.stderr
