"""Bad inputs to `bagnold run` and `bagnold theory`, one row per case (issue #15).

The rows live in bad_inputs.toml next to this file, and so do the valid base scenes they modify.
A new case is one line (an inline table) in its `case = [...]` list; this module only applies it
and checks the result.

Every row asserts its own exit code and message fragments (case-insensitive substrings of
stderr, which must name the key or option and, where the engine says it, the value and the
allowed range), and in general:

- no crash: the process was not killed by a signal, and stderr has no "terminate called", no
  sanitizer report, no assertion;
- it finishes within TIMEOUT_S;
- the message is the engine's own (stderr starts with "bagnold run:" / "bagnold theory:", unless
  the row's `prefix` says otherwise), not a CLI11 usage error;
- with exit 1 or 2 nothing was written: the row's directory holds only what the harness put there
  (none of the --out, --summary, --checkpoint paths given, no temporary file next to them), and
  stdout is empty (no summary printed in place of --summary).

Row fields (all but id, exit and message are optional; unknown fields are an error):

  id          test id, unique
  base        name of a [base.*] scene; the scene file written to {scene}
  set         list of `key=value` strings, each passed as `--set key=value`
  put         inline table {"table.key" = "raw TOML value"}: replace the key's line in that
              table of the scene text, or add it (and the table, if absent); an entry of an array
              of tables is addressed as "particles.list[1].diameter"
  drop        list of "table.key" lines to remove (each must exist)
  drop_table  list of tables ("measure", "particles.list[1]", "wall[0]") to remove, header and
              body (each must exist)
  replace     list of [old, new] literal replacements in the scene text (old must occur once)
  append      raw text appended to the scene
  text        the whole scene text instead of a base
  args        extra CLI arguments after the default ones
  argv        the whole argument list instead of the default
              ["run", "{scene}", "--out", "{out}", "--summary", "{summary}", "--quiet"]
  exit        expected exit code
  message     a fragment, or a list of fragments, expected in stderr (case-insensitive)
  prefix      what stderr must start with; default "bagnold run:" / "bagnold theory:" (the
              engine's own message), "" for none (e.g. a CLI11 usage error)
  note        free text: why the row exists, or what is odd about today's behaviour

Placeholders in set/args/argv: {scene} {out} {summary} {checkpoint} (a path in the row's
directory, not created) {dir} (an existing directory) {empty} (an empty file) {tmp} (the row's
directory) {ckpt:BASE} (a checkpoint of base scene BASE, started with `--set CKPT_SET`),
{h5:BASE} (the HDF5 output of a finished run of BASE: not a checkpoint), {toml:BASE} (a copy
of the base scene's text, elsewhere than {scene}) and {truncated_ckpt:BASE} (the first 4000
bytes of {ckpt:BASE}), {ckpt_without_v:BASE} and {ckpt_without_step:BASE} ({ckpt:BASE} without
its /particles/v dataset, without its `step` attribute).
"""
import pathlib
import re
import subprocess
import tomllib

import pytest

HERE = pathlib.Path(__file__).resolve().parent
TABLE = tomllib.loads((HERE / "bad_inputs.toml").read_text())
BASES: dict = TABLE["base"]
CASES: list = TABLE["case"]

TIMEOUT_S = 30
DEFAULT_ARGV = ["run", "{scene}", "--out", "{out}", "--summary", "{summary}", "--quiet"]
CKPT_SET = "run.checkpoint_every=20"  # how the checkpoints behind {ckpt:BASE} were started
FIELDS = {"id", "base", "set", "put", "drop", "drop_table", "replace", "append", "text", "args",
          "argv", "exit", "message", "prefix", "note"}
CRASH_TEXT = ("terminate called", "AddressSanitizer", "UndefinedBehaviorSanitizer", "LeakSanitizer",
              "ThreadSanitizer", "runtime error:", "Segmentation fault", "core dumped",
              "Assertion", "Aborted", "std::bad_alloc")
OUTPUT_PLACEHOLDERS = ("{out}", "{summary}", "{checkpoint}")
NAMES = re.compile(r"`|\[|^-|--|MODEL|line \d|[a-z_]+\.[a-z_]+")  # `key`, [table], option, line, table.key


# -- scene text editing ---------------------------------------------------------------------------

HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?\s*(#.*)?$")


def sections(lines):
    """[(name, header_line, first_line, end_line)] of the tables in `lines`; the root is "" (its
    header line -1). Entries of arrays of tables are named "name[k]"; end_line is one past the
    table's last line."""
    starts, seen = [("", -1)], {}
    for i, line in enumerate(lines):
        m = HEADER.match(line)
        if not m:
            continue
        name = m.group(2)
        if m.group(1) == "[[":
            k = seen.get(name, 0)
            seen[name] = k + 1
            name = f"{name}[{k}]"
        starts.append((name, i))
    ends = [h for _, h in starts[1:]] + [len(lines)]
    return [(name, h, h + 1, end) for (name, h), end in zip(starts, ends)]


def split_key(path):
    table, _, key = path.rpartition(".")
    if "[" in key:  # "particles.list[1]" has no key part
        raise ValueError(f"`{path}`: expected table.key")
    return table, key


def find_section(lines, table):
    for name, h, first, end in sections(lines):
        if name == table:
            return h, first, end
    return None


def key_line(lines, first, end, key):
    pat = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for i in range(first, end):
        if pat.match(lines[i]):
            return i
    return None


def put_key(lines, path, raw):
    table, key = split_key(path)
    sec = find_section(lines, table)
    if sec is None:
        if "[" in table:
            raise ValueError(f"put `{path}`: no table {table} in the scene")
        return lines + ["", f"[{table}]", f"{key} = {raw}"]
    _, first, end = sec
    i = key_line(lines, first, end, key)
    if i is not None:
        return lines[:i] + [f"{key} = {raw}"] + lines[i + 1:]
    last = end
    while last > first and not lines[last - 1].strip():
        last -= 1
    return lines[:last] + [f"{key} = {raw}"] + lines[last:]


def drop_key(lines, path):
    table, key = split_key(path)
    sec = find_section(lines, table)
    i = key_line(lines, sec[1], sec[2], key) if sec else None
    if i is None:
        raise ValueError(f"drop `{path}`: no such key in the base scene")
    return lines[:i] + lines[i + 1:]


def drop_table(lines, table):
    sec = find_section(lines, table)
    if sec is None or sec[0] < 0:
        raise ValueError(f"drop_table `{table}`: no such table in the base scene")
    h, _, end = sec
    return lines[:h] + lines[end:]


def scene_text(case):
    if "text" in case:
        return case["text"]
    text = BASES[case["base"]]["text"]
    for old, new in case.get("replace", []):
        if text.count(old) != 1:
            raise ValueError(f"replace: `{old}` occurs {text.count(old)} times in base {case['base']}")
        text = text.replace(old, new)
    lines = text.splitlines()
    for path, raw in case.get("put", {}).items():
        lines = put_key(lines, path, raw)
    for path in case.get("drop", []):
        lines = drop_key(lines, path)
    # tables are dropped last to first, so that "particles.list[1]" still names the same entry
    for table in sorted(case.get("drop_table", []), reverse=True):
        lines = drop_table(lines, table)
    text = "\n".join(lines) + "\n"
    return text + case.get("append", "")


# -- fixtures -------------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def prepared(bagnold_exe, tmp_path_factory):
    """Files some rows point at, made once on first use: checkpoints and run outputs of bases."""
    root = tmp_path_factory.mktemp("bad_inputs_files")
    cache = {}

    def base_file(name):
        path = root / f"{name}.toml"
        if not path.exists():
            path.write_text(BASES[name]["text"])
        return path

    def get(kind, name):
        if (kind, name) in cache:
            return cache[(kind, name)]
        if kind == "ckpt":
            path = root / f"{name}.ckpt"
            r = subprocess.run([bagnold_exe, "run", base_file(name), "--set", CKPT_SET, "--checkpoint", path,
                                "--summary", root / f"{name}.ckpt.json", "--quiet"],
                               capture_output=True, text=True, timeout=TIMEOUT_S)
            assert r.returncode == 0 and path.exists(), r.stderr
        elif kind == "h5":
            path = root / f"{name}.h5"
            r = subprocess.run([bagnold_exe, "run", base_file(name), "--out", path, "--summary",
                                root / f"{name}.json", "--quiet"], capture_output=True, text=True, timeout=TIMEOUT_S)
            assert r.returncode == 0 and path.exists(), r.stderr
        elif kind == "toml":
            path = base_file(name)
        elif kind in ("ckpt_without_v", "ckpt_without_step"):
            import h5py  # only these rows need it

            path = root / f"{name}.{kind}.ckpt"
            path.write_bytes(get("ckpt", name).read_bytes())
            with h5py.File(path, "a") as f:
                if kind == "ckpt_without_v":
                    del f["particles/v"]
                else:
                    del f.attrs["step"]
        elif kind == "truncated_ckpt":
            path = root / f"{name}.truncated.ckpt"
            path.write_bytes(get("ckpt", name).read_bytes()[:4000])
        else:
            raise ValueError(f"unknown placeholder kind `{kind}`")
        cache[(kind, name)] = path
        return path

    return get


def expand(arg, paths, prepared):
    def sub(m):
        word = m.group(1)
        if ":" in word:
            kind, name = word.split(":", 1)
            return str(prepared(kind, name))
        return str(paths[word])

    return re.sub(r"\{([a-z_0-9]+(?::[a-z_0-9]+)?)\}", sub, arg)


# -- the table's own checks -----------------------------------------------------------------------


def test_table_is_well_formed():
    ids = [c.get("id") for c in CASES]
    assert len(ids) == len(set(ids)), sorted({i for i in ids if ids.count(i) > 1})
    for c in CASES:
        assert set(c) <= FIELDS, (c.get("id"), set(c) - FIELDS)
        assert {"id", "exit", "message"} <= set(c), c
        assert isinstance(c["exit"], int) and c["exit"] != 0, c["id"]
        frags = c["message"] if isinstance(c["message"], list) else [c["message"]]
        assert frags and all(isinstance(f, str) and f.strip() for f in frags), c["id"]
        # the expected message names what is wrong: a key, a [table], an option or MODEL, a line
        assert any(NAMES.search(f) for f in frags), f"{c['id']}: no fragment names the key or option"
        argv = c.get("argv", DEFAULT_ARGV)
        if "{scene}" in " ".join(argv):
            assert ("base" in c) != ("text" in c), f"{c['id']}: give exactly one of base or text"
            assert "base" not in c or c["base"] in BASES, c["id"]
        if "argv" not in c:  # the row must change something: the scene, --set or the arguments
            changed = any(k in c for k in ("set", "args", "text")) or scene_text(c) != BASES[c["base"]]["text"]
            assert changed, f"{c['id']}: the row does not modify its base"
    assert len(CASES) >= 130


@pytest.mark.parametrize("name", sorted(BASES))
def test_base_scene_is_valid(bagnold_exe, tmp_path, name):
    """The rows are only meaningful if the unmodified scene runs: exit 0, outputs written."""
    scene = tmp_path / "scene.toml"
    scene.write_text(BASES[name]["text"])
    out, summary = tmp_path / "run.h5", tmp_path / "run.json"
    r = subprocess.run([bagnold_exe, "run", scene, "--out", out, "--summary", summary, "--quiet"],
                       capture_output=True, text=True, timeout=TIMEOUT_S)
    assert r.returncode == 0, r.stderr
    assert out.exists() and summary.exists()


def test_checkpoint_restarts_with_its_own_scene(bagnold_exe, tmp_path, prepared):
    """Positive control of the restart rows: the same scene and --set restart from {ckpt:smooth}."""
    scene = tmp_path / "scene.toml"
    scene.write_text(BASES["smooth"]["text"])
    r = subprocess.run([bagnold_exe, "run", scene, "--set", CKPT_SET, "--restart", prepared("ckpt", "smooth"),
                        "--checkpoint", tmp_path / "c.ckpt", "--summary", tmp_path / "s.json", "--quiet"],
                       capture_output=True, text=True, timeout=TIMEOUT_S)
    assert r.returncode == 0, r.stderr


# -- the rows -------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_bad_input(bagnold_exe, tmp_path, prepared, case):
    paths = {"tmp": tmp_path, "scene": tmp_path / "scene.toml", "out": tmp_path / "out.h5",
             "summary": tmp_path / "summary.json", "checkpoint": tmp_path / "run.ckpt", "dir": tmp_path / "a_dir",
             "empty": tmp_path / "empty.toml"}
    paths["dir"].mkdir()
    paths["empty"].write_text("")
    made = {paths["dir"].name, paths["empty"].name}
    argv = list(case.get("argv", DEFAULT_ARGV)) + list(case.get("args", []))
    for s in case.get("set", []):
        argv += ["--set", s]
    if "base" in case or "text" in case:
        paths["scene"].write_text(scene_text(case))
        made.add(paths["scene"].name)
    outputs = [paths[p.strip("{}")] for p in OUTPUT_PLACEHOLDERS if any(p in a for a in argv)]
    argv = [expand(a, paths, prepared) for a in argv]

    try:
        r = subprocess.run([bagnold_exe, *argv], capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"no answer within {TIMEOUT_S} s: bagnold {' '.join(argv)}")
    err = r.stderr
    where = f"bagnold {' '.join(argv)}\nexit {r.returncode}\nstderr:\n{err}"

    assert r.returncode >= 0, f"killed by signal {-r.returncode}\n{where}"
    for text in CRASH_TEXT:
        assert text.lower() not in err.lower(), f"crash text `{text}`\n{where}"
    assert r.returncode == case["exit"], where
    frags = case["message"] if isinstance(case["message"], list) else [case["message"]]
    for f in frags:
        assert f.lower() in err.lower(), f"message fragment `{f}` missing\n{where}"
    prefix = case.get("prefix", f"bagnold {argv[0]}:")
    assert err.startswith(prefix), f"stderr does not start with `{prefix}`\n{where}"
    if r.returncode in (1, 2):
        assert r.stdout == "", f"stdout not empty:\n{r.stdout[:500]}\n{where}"
        written = [str(p) for p in outputs if p.exists()] + sorted(p.name for p in tmp_path.iterdir() if p.name not in made)
        assert not written, f"written despite exit {r.returncode}: {written}\n{where}"
