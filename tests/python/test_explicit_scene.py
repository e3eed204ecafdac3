"""Explicit scenes (listed particles, plane walls, gravity) through `bagnold run`: the building
block of the collision verification experiment. Answers from REFERENCES.md sec. 4 (Chung & Ooi
2011 test 3 and the sliding-regime closed form of test 4)."""
import json
import math
import subprocess

import pytest

WALL_SCENE = """
[particles]
[[particles.list]]
position = [0.0, 0.0026, 0.0]
velocity = [{vx}, {vy}, 0.0]
diameter = 0.005
density = 2500.0
[box]
boundary = "explicit"
lo = [-1.0, -0.01, -1.0]
length = [2.0, 2.0, 2.0]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[contact]
normal = "{law}"
restitution = {e}
stiffness = 1.0e6
tangential = "{tangential}"
{friction}
[run]
time = 2.0e-4
steps_per_collision = 400
[measure]
every = 10
"""


def impact(exe, tmp_path, *, law="linear", e=0.8, vx=0.0, vy=-3.9, mu=None):
    scene = tmp_path / "wall.toml"
    scene.write_text(WALL_SCENE.format(
        law=law, e=e, vx=vx, vy=vy, tangential="spring" if mu is not None else "none",
        friction=f"friction = {mu}" if mu is not None else ""))
    out = tmp_path / "wall.json"
    r = subprocess.run([exe, "run", scene, "--summary", out, "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    s = json.loads(out.read_text())
    return s["final_particles"][0]


@pytest.mark.parametrize("law", ["linear", "walton_braun"])
@pytest.mark.parametrize("e", [0.3, 0.8, 1.0])
def test_normal_impact_on_a_wall_rebounds_with_e(bagnold_exe, tmp_path, law, e):
    p = impact(bagnold_exe, tmp_path, law=law, e=e)
    # 0.5 %: the tolerance; strongly damped contacts need t_c/200 or finer for it at
    # every contact phase (tests/cpp/test_simulation.cpp), so this scene uses t_c/400
    assert p["velocity"][1] == pytest.approx(3.9 * e, rel=5e-3)
    assert p["velocity"][0] == 0.0 and p["angular_velocity"] == [0.0, 0.0, 0.0]


def test_oblique_sliding_impact_matches_the_closed_form(bagnold_exe, tmp_path):
    # Chung & Ooi test 4 geometry: |v| = 3.9 m/s at 60 deg from the normal, e = 0.98, mu = 0.092.
    # tan(60) > (7/2) mu (1 + e): sliding throughout, so w' = -5 mu (1 + e) v_n / (2 R) (in z,
    # sign from the right-hand rule for motion in +x) and v_t' = v_t - mu (1 + e) v_n.
    theta, v, mu, e, R = math.radians(60.0), 3.9, 0.092, 0.98, 0.0025
    vn, vt = v * math.cos(theta), v * math.sin(theta)
    p = impact(bagnold_exe, tmp_path, e=e, vx=vt, vy=-vn, mu=mu)
    assert p["angular_velocity"][2] == pytest.approx(-5 * mu * (1 + e) * vn / (2 * R), rel=1e-2)
    assert p["velocity"][0] == pytest.approx(vt - mu * (1 + e) * vn, rel=1e-2)
    assert p["velocity"][1] == pytest.approx(e * vn, rel=1e-2)


def test_explicit_scene_errors_name_the_key(bagnold_exe, tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text(WALL_SCENE.format(law="linear", e=0.8, vx=0, vy=-1, tangential="none", friction="")
                     .replace("normal = [0.0, 1.0, 0.0]", "normal = [0.0, 0.0, 0.0]"))
    r = subprocess.run([bagnold_exe, "run", scene], capture_output=True, text=True)
    assert r.returncode == 2 and "wall[0].normal" in r.stderr


def run_scene(exe, tmp_path, text, name="s"):
    scene = tmp_path / f"{name}.toml"
    scene.write_text(text)
    out = tmp_path / f"{name}.json"
    r = subprocess.run([exe, "run", scene, "--summary", out, "--quiet"], capture_output=True, text=True)
    return r, (json.loads(out.read_text()) if r.returncode == 0 else None)


def wall_scene(law="linear", e=0.9, wall_keys="", tangential="none", friction=""):
    return (WALL_SCENE.format(law=law, e=e, vx=0.0, vy=-3.9, tangential=tangential, friction=friction)
            .replace('normal = [0.0, 1.0, 0.0]\n', 'normal = [0.0, 1.0, 0.0]\n' + wall_keys + "\n", 1))


@pytest.mark.parametrize("law", ["linear", "walton_braun"])
def test_a_wall_of_its_own_material_rebounds_with_its_own_e(bagnold_exe, tmp_path, law):
    r, s = run_scene(bagnold_exe, tmp_path, wall_scene(law=law, e=0.9, wall_keys="restitution = 0.6"))
    assert r.returncode == 0, r.stderr
    # 0.5 %, as above (t_c/400 here)
    assert s["final_particles"][0]["velocity"][1] == pytest.approx(3.9 * 0.6, rel=5e-3)
    assert "e=0.6" in s["walls"][0]["laws"] and "e=0.9" in s["laws"]


def test_the_stiffest_particle_wall_contact_sets_the_time_step(bagnold_exe, tmp_path):
    r, s = run_scene(bagnold_exe, tmp_path, wall_scene(e=0.9, wall_keys="stiffness = 4.0e6\nrestitution = 0.5"))
    assert r.returncode == 0, r.stderr
    m = 2500.0 * math.pi / 6 * 0.005 ** 3
    zeta = -math.log(0.5) / math.sqrt(math.pi ** 2 + math.log(0.5) ** 2)
    t_wall = math.pi / (math.sqrt(4.0e6 / m) * math.sqrt(1 - zeta ** 2))  # linear.hpp, m_eff = m
    assert s["contact_time"] == pytest.approx(t_wall, rel=1e-12)
    assert s["dt"] == pytest.approx(t_wall / 400, rel=1e-12)


def test_a_sphere_dropped_on_a_cylinder_rebounds_with_e(bagnold_exe, tmp_path):
    text = WALL_SCENE.format(law="linear", e=0.8, vx=0.0, vy=-3.9, tangential="none", friction="")
    text = text.replace('point = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]',
                        'shape = "cylinder"\ncentre = [0.0, -0.01, 0.3]\nradius = 0.01')
    r, s = run_scene(bagnold_exe, tmp_path, text)
    assert r.returncode == 0, r.stderr
    p = s["final_particles"][0]
    assert p["velocity"][1] == pytest.approx(3.9 * 0.8, rel=5e-3)
    assert abs(p["velocity"][0]) < 1e-12 and s["walls"][0]["shape"] == "cylinder"


@pytest.mark.parametrize("law,keys,bad", [
    ("linear", "friction = 0.3", "wall[0].friction"),             # smooth spheres
    ("linear", "youngs_modulus = 1.0e9", "wall[0].youngs_modulus"),  # not a hertz law
    ("linear", "colour = 3", "wall[0].colour"),                   # a typo
])
def test_wall_material_keys_that_do_not_apply_are_refused(bagnold_exe, tmp_path, law, keys, bad):
    r, _ = run_scene(bagnold_exe, tmp_path, wall_scene(law=law, wall_keys=keys))
    assert r.returncode == 2 and bad in r.stderr, r.stderr


def test_hertz_walls_default_to_the_particles_material_and_may_be_rigid(bagnold_exe, tmp_path):
    hertz = "youngs_modulus = 7.0e10\npoisson_ratio = 0.33"
    base = WALL_SCENE.replace("stiffness = 1.0e6", hertz)
    same = base.format(law="hertz", e=0.9, vx=0.0, vy=-3.9, tangential="none", friction="")
    r, s = run_scene(bagnold_exe, tmp_path, same, "same")
    assert r.returncode == 0, r.stderr
    assert s["walls"][0]["laws"] == s["laws"]  # no wall material given: the sphere's own
    rigid = same.replace('normal = [0.0, 1.0, 0.0]\n', 'normal = [0.0, 1.0, 0.0]\nrigid = true\n', 1)
    r, t = run_scene(bagnold_exe, tmp_path, rigid, "rigid")
    assert r.returncode == 0, r.stderr
    assert "against rigid" in t["walls"][0]["laws"]
    assert t["contact_time"] < s["contact_time"]  # E* = E/(1-nu^2), twice the same-material value
    r, _ = run_scene(bagnold_exe, tmp_path, rigid.replace("rigid = true", "rigid = true\nyoungs_modulus = 1.0e9"), "bad")
    assert r.returncode == 2 and "wall[0].youngs_modulus" in r.stderr
