"""Wall scenes for the bit-identity check of the walls refactor (a build of the commit before the
wall pass, 46b185e, against a later build): writes the scenes into the current directory.

  python3 make_scenes.py
  ./run_all.sh BASE/build/bin/bagnold base; ./run_all.sh build/bin/bagnold new
  /usr/bin/python3 compare.py base new        # every /final/{x,v,w} byte for byte

Only scenes that give no wall material (the base has none) are comparable."""
import random

HEAD = """
[box]
boundary = "explicit"
lo = [0.0, 0.0, 0.0]
length = [{lx}, 12.0, {lz}]
periodic = [true, false, false]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
velocity = [0.05, 0.0, 0.0]
[[wall]]
point = [0.0, 0.0, {lz}]
normal = [0.0, 0.0, -1.0]
[body]
gravity = [0.35, -1.0, 0.0]
[run]
time = {time}
[measure]
every = 50
"""

LAWS = {
    "linear_spring": """[contact]
normal = "linear"
restitution = 0.7
stiffness = 2.0e4
tangential = "spring"
friction = 0.5
""",
    "wb_smooth": """[contact]
normal = "walton_braun"
restitution = 0.8
stiffness = 2.0e4
""",
    "hertz_mindlin": """[contact]
normal = "hertz"
restitution = 0.8
youngs_modulus = 1.0e6
poisson_ratio = 0.3
tangential = "spring"
friction = 0.4
""",
    "hertz_md": """[contact]
normal = "hertz"
restitution = 0.8
youngs_modulus = 1.0e6
poisson_ratio = 0.3
tangential = "mindlin_deresiewicz"
friction = 0.4
""",
}


def pile(seed=3):
    rng = random.Random(seed)
    lx, lz = 6.0, 4.0
    out = ["[particles]"]
    # a bumpy base: fixed spheres resting on the floor wall
    for ix in range(6):
        for iz in range(4):
            out.append("[[particles.list]]")
            out.append(f"position = [{ix + 0.5}, 0.5, {iz + 0.5 + 0.0}]")
            out.append("diameter = 1.0\ndensity = 1.0\nfixed = true")
    # free spheres falling on it, a few touching the side walls
    for iy in range(4):
        for ix in range(5):
            for iz in range(3):
                x = 0.6 + ix * 1.15 + rng.uniform(-0.05, 0.05)
                z = 0.55 + iz * 1.4 + rng.uniform(-0.05, 0.05)
                y = 1.8 + iy * 1.2 + rng.uniform(-0.05, 0.05)
                d = rng.uniform(0.9, 1.05)
                out.append("[[particles.list]]")
                out.append(f"position = [{x}, {y}, {z}]")
                out.append(f"velocity = [{rng.uniform(-0.3, 0.3)}, {rng.uniform(-0.3, 0.3)}, {rng.uniform(-0.5, 0.5)}]")
                out.append(f"angular_velocity = [{rng.uniform(-1, 1)}, {rng.uniform(-1, 1)}, {rng.uniform(-1, 1)}]")
                out.append(f"diameter = {d}\ndensity = 1.0")
    return "\n".join(out) + "\n" + HEAD.format(lx=lx, lz=lz, time=20.0)


for name, law in LAWS.items():
    open(f"pile_{name}.toml", "w").write(pile() + law)

IMPACT = """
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
open("impact_linear.toml", "w").write(IMPACT.format(vx=0.0, vy=-3.9, law="linear", e=0.8, tangential="none", friction=""))
open("impact_wb.toml", "w").write(IMPACT.format(vx=0.0, vy=-3.9, law="walton_braun", e=0.3, tangential="none", friction=""))
open("impact_oblique.toml", "w").write(IMPACT.format(vx=3.377, vy=-1.95, law="linear", e=0.98, tangential="spring", friction="friction = 0.092"))
