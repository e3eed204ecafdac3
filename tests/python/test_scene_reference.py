"""engine/docs/scene_reference.md stays true to the code.

(a) every key in the page's scene-key tables is accepted by `bagnold run` in a context where it
    is allowed (a scene of a few particles run for a few steps, exit 0);
(b) every key name the parser reads (engine/src/scene/scene.cpp) appears in those tables;
(c) the time-series table lists kSampleColumns, in order;
(d) the summary JSON keys of a run, of a timed run and of a run stopped by the health check
    are all documented, and the steady-value table matches the steady values a run reports.
"""
import copy
import json
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

DOC = ROOT / "engine" / "docs" / "scene_reference.md"
PARSER = ROOT / "engine" / "src" / "scene" / "scene.cpp"
COLUMNS = ROOT / "engine" / "include" / "bagnold" / "run" / "shear_observables.hpp"


def section(heading: str) -> str:
    """The page's text from `heading` (a whole line) to the next heading of the same or higher level."""
    text = DOC.read_text()
    level = heading.split()[0]
    start = text.index("\n" + heading + "\n")
    rest = text[start + len(heading) + 2:]
    m = re.search(r"^#{1,%d} " % len(level), rest, re.M)
    return rest[:m.start()] if m else rest


def first_column_names(text: str) -> list:
    return re.findall(r"^\| `([A-Za-z_][\w.\[\]]*)` \|", text, re.M)


def documented_keys() -> list:
    keys = first_column_names(section("## Scene keys"))
    assert len(keys) == len(set(keys)), "a key is documented twice"
    return keys


# --- minimal valid scenes, one per context ------------------------------------------------

SHEARED = {
    "particles": {"count": 8, "diameter": 1.0, "density": 1.0, "solids_fraction": 0.1},
    "box": {"boundary": "lees_edwards"},
    "contact": {"normal": "linear", "restitution": 0.9, "k_star": 1.0e3},
    "run": {"strain": 0.004},  # k* = 1e3: t_c = 0.05, dt = 0.001: four steps
    "measure": {"every": 1},   # steady values need at least 2 samples
}
SPECIES = copy.deepcopy(SHEARED)
SPECIES["particles"] = {"species": [{"count": 4, "diameter": 1.0, "density": 1.0},
                                    {"count": 4, "diameter": 0.8, "density": 1.0}],
                        "solids_fraction": 0.1}
PERIODIC = {
    "particles": {"count": 8, "diameter": 1.0, "density": 1.0, "solids_fraction": 0.1},
    "box": {"boundary": "periodic"},
    "contact": {"restitution": 0.9, "stiffness": 1.0e3},
    "run": {"time": 0.004},
    "measure": {"every": 1},
}
EXPLICIT = {  # a sphere just above a floor
    "particles": {"list": [{"position": [0.0, 0.0026, 0.0], "velocity": [0.0, -1.0, 0.0],
                            "diameter": 0.005, "density": 2500.0}]},
    "box": {"boundary": "explicit", "lo": [-1.0, -0.01, -1.0], "length": [2.0, 2.0, 2.0]},
    "wall": [{"point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0]}],
    "contact": {"restitution": 0.9, "stiffness": 1.0e6},
    "run": {"time": 4.0e-6},  # t_c ~ 4e-5, dt ~ 8e-7: five steps
    "measure": {"every": 1},
}
BASES = {"sheared": SHEARED, "species": SPECIES, "periodic": PERIODIC, "explicit": EXPLICIT}

DELETE = object()
HERTZ = {"contact.normal": "hertz", "contact.k_star": DELETE, "contact.youngs_modulus": 1.0e5}
SPRING = {"contact.tangential": "spring", "contact.friction": 0.5}
WALTON_BRAUN = {"contact.normal": "walton_braun"}
# a base below the floor (fixed spheres never meet walls) and a fill high above the sphere
BASE = {"particles.base": {"count": 4, "diameter": 0.005, "density": 2500.0, "y": -0.0025}}
FILL = {"particles.fill": [{"count": 2, "diameter": 0.005, "density": 2500.0, "from": 0.5, "to": 0.9}]}
CYLINDER = {"wall[].shape": "cylinder", "wall[].point": DELETE, "wall[].normal": DELETE,
            "wall[].centre": [0.0, -0.2, 0.0], "wall[].radius": 0.1}
EXPLICIT_HERTZ = {"contact.normal": "hertz", "contact.stiffness": DELETE, "contact.youngs_modulus": 1.0e7,
                  "run.time": 4.0e-5}  # t_c ~ 4e-4 at E = 1e7: five steps

# (documented key, context, value, companion keys the context needs)
PROBES = [
    ("scene.name", "sheared", "probe", {}),
    ("scene.dimension", "sheared", 3, {}),
    ("scene.seed", "sheared", 7, {}),
    ("particles.count", "sheared", 9, {}),
    ("particles.diameter", "sheared", 1.1, {}),
    ("particles.density", "sheared", 2.0, {}),
    ("particles.species[].count", "species", 5, {}),
    ("particles.species[].diameter", "species", 1.2, {}),
    ("particles.species[].density", "species", 1.0, {}),
    ("particles.solids_fraction", "sheared", 0.2, {}),
    ("particles.velocity_fluctuation", "sheared", 0.3, {}),
    ("particles.order", "sheared", "layers", {}),
    ("particles.order", "periodic", "packing", {}),
    ("particles.list[].position", "explicit", [0.1, 0.0026, 0.0], {}),
    ("particles.list[].velocity", "explicit", [0.5, -1.0, 0.0], {}),
    ("particles.list[].angular_velocity", "explicit", [0.0, 0.0, 3.0], {}),
    ("particles.list[].diameter", "explicit", 0.005, {}),
    ("particles.list[].density", "explicit", 2000.0, {}),
    ("particles.list[].fixed", "explicit", False, {}),
    ("particles.base", "explicit", {"count": 4, "diameter": 0.005, "density": 2500.0, "y": -0.0025}, {}),
    ("particles.base.count", "explicit", 3, BASE),
    ("particles.base.diameter", "explicit", 0.004, BASE),
    ("particles.base.density", "explicit", 1000.0, BASE),
    ("particles.base.y", "explicit", -0.003, BASE),
    ("particles.fill", "explicit", [{"count": 2, "diameter": 0.005, "density": 2500.0, "from": 0.5, "to": 0.9}], {}),
    ("particles.fill[].count", "explicit", 3, FILL),
    ("particles.fill[].diameter", "explicit", 0.004, FILL),
    ("particles.fill[].density", "explicit", 1000.0, FILL),
    ("particles.fill[].from", "explicit", 0.6, FILL),
    ("particles.fill[].to", "explicit", 0.8, FILL),
    ("box.boundary", "sheared", "lees_edwards", {}),
    ("box.boundary", "periodic", "periodic", {}),
    ("box.boundary", "explicit", "explicit", {}),
    ("box.aspect", "sheared", [1.2, 1.0, 1.0], {}),
    ("box.aspect", "periodic", [1.0, 1.2, 1.0], {}),
    ("box.shear_rate", "sheared", 2.0, {}),
    ("box.lo", "explicit", [-1.0, -0.02, -1.0], {}),
    ("box.length", "explicit", [2.0, 1.0, 2.0], {}),
    ("box.periodic", "explicit", [True, False, True], {}),
    ("wall[].point", "explicit", [0.0, 0.0, 0.0], {}),
    ("wall[].normal", "explicit", [0.0, 2.0, 0.0], {}),
    ("wall[].velocity", "explicit", [0.1, 0.0, 0.0], {}),
    ("wall[].shape", "explicit", "plane", {}),
    ("wall[].shape", "explicit", "cylinder", CYLINDER),
    ("wall[].centre", "explicit", [0.0, -0.2, 0.0], CYLINDER),
    ("wall[].radius", "explicit", 0.1, CYLINDER),
    ("wall[].spin", "explicit", 2.0, CYLINDER),
    ("wall[].restitution", "explicit", 0.5, {}),
    ("wall[].friction", "explicit", 0.2, SPRING),
    ("wall[].stiffness", "explicit", 5.0e5, {}),
    ("wall[].youngs_modulus", "explicit", 1.0e8, EXPLICIT_HERTZ),
    ("wall[].poisson_ratio", "explicit", 0.25, EXPLICIT_HERTZ),
    ("wall[].rigid", "explicit", True, EXPLICIT_HERTZ),
    ("body.gravity", "explicit", [0.0, -9.81, 0.0], {}),
    ("contact.normal", "sheared", "linear", {}),
    ("contact.normal", "sheared", "walton_braun", {}),
    ("contact.normal", "sheared", "hertz", {"contact.k_star": DELETE, "contact.youngs_modulus": 1.0e5}),
    ("contact.restitution", "sheared", 0.7, {}),
    ("contact.k_star", "sheared", 2.0e3, {}),
    ("contact.k_star", "sheared", 2.0e3, WALTON_BRAUN),
    ("contact.stiffness", "periodic", 2.0e3, {}),
    ("contact.stiffness", "sheared", 2.0e3, {"contact.k_star": DELETE}),
    ("contact.stiffness", "periodic", 2.0e3, WALTON_BRAUN),
    ("contact.limit_damping", "sheared", True, {}),
    ("contact.limit_damping", "sheared", True, HERTZ),
    ("contact.reference_speed", "sheared", 1.0, WALTON_BRAUN),
    ("contact.youngs_modulus", "sheared", 2.0e5, HERTZ),
    ("contact.poisson_ratio", "sheared", 0.25, HERTZ),
    ("contact.tangential", "sheared", "none", {}),
    ("contact.tangential", "sheared", "spring", {"contact.friction": 0.5}),
    ("contact.tangential", "sheared", "spring", {**HERTZ, "contact.friction": 0.5}),
    ("contact.tangential", "sheared", "mindlin_deresiewicz", {**HERTZ, "contact.friction": 0.5}),
    ("contact.friction", "sheared", 0.3, SPRING),
    ("contact.friction", "explicit", 0.3, {**SPRING, **WALTON_BRAUN}),
    ("contact.friction", "sheared", 0.3, {**HERTZ, "contact.tangential": "mindlin_deresiewicz"}),
    ("contact.tangential_stiffness_ratio", "sheared", 0.4, SPRING),
    ("run.strain", "sheared", 0.003, {}),
    ("run.time", "periodic", 0.003, {}),
    ("run.time", "explicit", 3.0e-6, {}),
    ("run.steps_per_collision", "sheared", 10, {"run.strain": 0.02}),
    ("run.steps_per_collision", "sheared", 2, {"run.allow_unsafe_dt": True, "run.strain": 0.1}),
    ("run.dt", "sheared", 0.0005, {}),
    ("run.allow_unsafe_dt", "sheared", True, {}),
    ("run.skin", "sheared", 0.2, {}),
    ("run.max_overlap", "sheared", 0.2, {}),
    ("run.warn_overlap", "sheared", 0.05, {}),
    ("run.check_every", "sheared", 5, {}),
    ("run.checkpoint_every", "sheared", 1, {}),  # the runner adds --checkpoint
    ("measure.every", "sheared", 2, {}),
    ("measure.transient_strain", "sheared", 0.001, {}),
    ("measure.transient_time", "periodic", 0.001, {}),
    ("measure.transient_time", "explicit", 1.0e-6, {}),
    ("measure.profile", "explicit", {"width": 0.2}, {}),
    ("measure.profile.width", "explicit", 0.3, {}),
    ("measure.profile.cutoff", "explicit", 0.9, {}),
    ("measure.profile.spacing", "explicit", 0.02, {}),
    ("measure.profile.batches", "explicit", 2, {}),
]


def put(scene: dict, dotted: str, value) -> None:
    """Set (or with DELETE remove) a documented key; `name[]` is the first entry of an array of tables."""
    *tables, key = dotted.split(".")
    t = scene
    for part in tables:
        if part.endswith("[]"):
            t = t[part[:-2]][0]
        else:
            t = t.setdefault(part, {})
    if value is DELETE:
        t.pop(key, None)
    else:
        t[key] = value


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def to_toml(scene: dict, prefix: str = "") -> str:
    scalars, tables, arrays = [], [], []
    for k, v in scene.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            arrays.append((k, v))
        else:
            scalars.append(f"{k} = {toml_value(v)}")
    out = ""
    if scalars:
        out += (f"[{prefix}]\n" if prefix else "") + "\n".join(scalars) + "\n"
    for k, v in tables:
        out += to_toml(v, f"{prefix}.{k}" if prefix else k)
    for k, entries in arrays:
        for e in entries:
            out += f"[[{prefix + '.' if prefix else ''}{k}]]\n" + to_toml(e, "").strip() + "\n"
    return out


def run(exe, tmp_path, scene: dict, *args):
    path = tmp_path / "scene.toml"
    path.write_text(to_toml(scene))
    return subprocess.run([exe, "run", path, "--quiet", *args], capture_output=True, text=True, timeout=60)


def probe_scene(key, context, value, companions):
    scene = copy.deepcopy(BASES[context])
    for k, v in companions.items():
        put(scene, k, v)
    put(scene, key, value)
    return scene


def test_every_documented_key_has_a_probe():
    probed = {p[0] for p in PROBES}
    missing = [k for k in documented_keys() if k not in probed]
    assert not missing, f"documented keys without a probe in this test (add one): {missing}"
    stale = sorted(probed - set(documented_keys()))
    assert not stale, f"probed keys not documented in {DOC.name}: {stale}"


@pytest.mark.parametrize("key,context,value,companions", PROBES,
                         ids=[f"{p[0]}@{p[1]}-{i}" for i, p in enumerate(PROBES)])
def test_documented_key_is_accepted(bagnold_exe, tmp_path, key, context, value, companions):
    scene = probe_scene(key, context, value, companions)
    args = ["--summary", tmp_path / "s.json"]
    if key == "run.checkpoint_every":
        args += ["--checkpoint", tmp_path / "ckpt.h5"]
    r = run(bagnold_exe, tmp_path, scene, *args)
    assert r.returncode == 0, f"{key} = {value!r} ({context}): exit {r.returncode}: {r.stderr}\n{to_toml(scene)}"
    # a valid probe: steady values need two samples after the transient (refused as bad input otherwise)
    assert json.loads((tmp_path / "s.json").read_text())["n_samples_steady"] >= 2, to_toml(scene)


def test_the_probe_detects_a_refused_key(bagnold_exe, tmp_path):
    # the probes above would see a key the parser does not read: exit 2, naming the key
    scene = probe_scene("contact.friction", "sheared", 0.3, {})  # friction without a tangential law
    r = run(bagnold_exe, tmp_path, scene)
    assert r.returncode == 2 and "contact.friction" in r.stderr, r.stderr


READERS = r"number_in|number|choice|integer_in|boolean|booleans|numbers|string|tables|table|has"


def parser_key_names() -> set:
    src = PARSER.read_text()
    names = set()
    for m in re.finditer(r"\.(?:%s)\(" % READERS, src):
        # the first argument: up to the first comma or closing parenthesis outside quotes and
        # outside calls like c.sheared(); a literal or a ternary of literals
        # (transient_strain / transient_time)
        arg = re.match(r'((?:"[^"]*"|\([^()]*\)|[^,()"])*)', src[m.end():]).group(1)
        names.update(re.findall(r'"(\w+)"', arg))
    # vec3(table, "key", fallback): the helper that reads 3-vectors
    names.update(re.findall(r'\bvec3\(\s*\w+\s*,\s*"(\w+)"', src))
    return names


def test_every_key_the_parser_reads_is_documented():
    names = parser_key_names()
    # the extraction itself works: keys read through each route are found
    assert {"count", "k_star", "transient_strain", "transient_time", "position", "gravity",
            "species", "list", "wall", "body", "periodic"} <= names, names
    components = {part.replace("[]", "") for key in documented_keys() for part in key.split(".")}
    missing = sorted(names - components)
    assert not missing, f"keys read by {PARSER.name} but not in {DOC.name}: {missing}"


def test_time_series_table_lists_the_sample_columns_in_order():
    src = COLUMNS.read_text()
    body = re.search(r"kSampleColumns = \{(.*?)\};", src, re.S).group(1)
    body = re.sub(r"//[^\n]*", "", body)
    columns = re.findall(r'"(\w+)"', body)
    assert first_column_names(section("### Time series columns")) == columns


def test_summary_keys_and_steady_values_are_documented(bagnold_exe, tmp_path):
    facts = set(first_column_names(section("### Run facts")))
    steady_doc = first_column_names(section("### Steady values"))

    def flat(summary):
        keys = set()
        for k, v in summary.items():
            keys.add(k)
            if k in ("health", "timing_s"):
                keys.update(f"{k}.{sub}" for sub in v)
            if k == "final_particles":
                keys.update(f"{k}[].{sub}" for p in v for sub in p)
        return keys

    # a sheared run long enough for steady values (50 samples), with --timing
    scene = probe_scene("measure.every", "sheared", 1, {"run.strain": 0.05})
    out = tmp_path / "s.json"
    r = run(bagnold_exe, tmp_path, scene, "--summary", out, "--timing")
    assert r.returncode == 0, r.stderr
    s = json.loads(out.read_text())
    assert not flat(s) - facts, f"undocumented summary keys: {sorted(flat(s) - facts)}"
    assert sorted(s["steady"]) == sorted(steady_doc)
    for v in s["steady"].values():
        assert set(v) == {"mean", "stderr", "block_size", "n_blocks", "plateau", "dof"}

    # unsheared and explicit runs
    for context in ("periodic", "explicit"):
        r = run(bagnold_exe, tmp_path, BASES[context], "--summary", out)
        assert r.returncode == 0, r.stderr
        keys = flat(json.loads(out.read_text()))
        assert not keys - facts, f"{context}: undocumented summary keys: {sorted(keys - facts)}"

    # a run stopped by the health check (exit 3): a sphere driven into the floor at 100 m/s
    # overlaps it by ~25 % of its diameter (v sqrt(m / k) = 1.3e-3 m)
    scene = probe_scene("particles.list[].velocity", "explicit", [0.0, -100.0, 0.0], {"run.time": 3.0e-5})
    r = run(bagnold_exe, tmp_path, scene, "--summary", out)
    assert r.returncode == 3, r.stderr
    keys = flat(json.loads(out.read_text()))
    assert {"failure", "failure_kind", "failure_step", "failure_ids", "last_good_step"} <= keys, keys
    assert not keys - facts, f"stopped run: undocumented summary keys: {sorted(keys - facts)}"
