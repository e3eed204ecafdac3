"""Reading and validating one experiment's experiment.toml (schema: experiments/README.md)."""
from __future__ import annotations

import pathlib
import tomllib
from dataclasses import dataclass, field
from typing import Any

from .errors import ConfigError

CHECK_KINDS = ("theory_deviation", "minimum_location", "monotonic", "greater_than", "agreement",
               "profile")
PLOT_KINDS = ("points", "profile")
PROFILE_NORMS = ("L1", "L2", "max")

# What a check tests (experiments/README.md, "Categories and verdicts"). Every declared check and
# every checks.py row names one. The scorecard counts them apart, in this order; calibration lines
# are shown but not counted. PIPELINE is the runner's own bookkeeping (all points ran, a
# configuration or hook error) and cannot be declared.
CATEGORIES = ("paper_claim", "theory", "benchmark", "invariant", "calibration")
PIPELINE = "pipeline"
VERDICTS = ("pass", "fail", "contradicts", "unresolved", "report", "skipped")
# The `passed` each verdict implies: True passes, False fails the run, None is recorded only.
VERDICT_PASSED = {"pass": True, "fail": False, "contradicts": False, "unresolved": False,
                  "report": None, "skipped": None}

_COMMON_CHECK_KEYS = {"name", "kind", "quantity", "where", "groups", "tolerance",
                      "tolerance_origin", "z", "report_only", "profiles", "source", "ignore",
                      "category", "category_reason"}
_KIND_KEYS = {
    "theory_deviation": {"theory"},
    "minimum_location": {"x", "range"},
    "monotonic": {"over", "direction", "theory", "aggregate"},
    "greater_than": {"greater", "lesser"},
    "agreement": {"vary", "value", "reference_value"},
    "profile": {"reference_curve", "at", "range", "norm", "relative"},
}
_KIND_REQUIRED = {
    "theory_deviation": {"quantity", "theory", "tolerance"},
    "minimum_location": {"quantity", "x", "range"},
    "monotonic": {"quantity", "over", "direction"},
    "greater_than": {"greater", "lesser"},
    "agreement": {"quantity", "vary", "value", "reference_value"},
    "profile": {"quantity", "reference_curve", "norm", "tolerance"},
}
_TOP_KEYS = {"experiment", "base", "profile", "sweep", "check", "plot", "reference"}
_SWEEP_KEYS = {"name", "label", "params", "zip", "set", "profile", "marker", "line"}
_SWEEP_PROFILE_KEYS = {"params", "zip", "set", "skip"}
_PLOT_KEYS = {"name", "title", "x", "y", "xlabel", "ylabel", "logx", "logy", "groups", "where",
              "series_by", "theory", "theory_x", "profiles", "kind"}
_PROFILE_PLOT_KEYS = {"name", "kind", "title", "profile", "reference_curve", "range", "xlabel",
                      "ylabel", "logx", "groups", "where", "profiles"}
_CURVE_DATA_KEYS = {"data", "coordinate", "value", "stderr", "coordinate_shift", "value_scale", "label"}
_CURVE_HOOK_KEYS = {"hook", "source", "units", "label"}
_PLOT_THEORY_KEYS = {"model", "g0", "nu_max", "style", "label"}
THEORY_MODELS = ("lun1984", "gd1999", "dilute")
# The state point of the kinetic-theory models (`bagnold theory MODEL --e E --nu NU`). Which scene
# keys give e and nu is the experiment's to declare ([experiment].theory_inputs): a chute or a
# cylinder array may have no single solids fraction, and its restitution may come from a law.
THEORY_INPUTS = ("e", "nu")
_EXPERIMENT_KEYS = {"name", "title", "theory_inputs"}


@dataclass
class SweepGroup:
    name: str
    label: str
    params: dict[str, list]
    zip: dict[str, list]
    set: dict[str, Any]
    profiles: dict[str, dict[str, Any]]
    marker: str = "o"
    line: bool = False


@dataclass
class Experiment:
    name: str
    directory: pathlib.Path
    title: str
    base: dict[str, Any]
    profiles: dict[str, dict[str, Any]]
    sweeps: list[SweepGroup]
    checks: list[dict[str, Any]]
    plots: list[dict[str, Any]]
    references: dict[str, dict[str, Any]] = field(default_factory=dict)
    # {"e": scene key, "nu": scene key}, or None when the experiment draws and scores no theory
    theory_inputs: dict[str, str] | None = None

    @property
    def toml_path(self) -> pathlib.Path:
        return self.directory / "experiment.toml"


def flatten(tbl: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """{"run": {"strain": 10}} and {"run.strain": 10} both become {"run.strain": 10}."""
    out: dict[str, Any] = {}
    for k, v in tbl.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _fail(path: pathlib.Path, where: str, msg: str) -> ConfigError:
    return ConfigError(f"{path}: {where}: {msg}")


def _unknown(path, where, tbl, allowed):
    extra = sorted(set(tbl) - set(allowed))
    if extra:
        raise _fail(path, where, f"unknown key(s) {extra}; allowed: {sorted(allowed)}")


def _list_table(path, where, tbl) -> dict[str, list]:
    out = flatten(tbl)
    for k, v in out.items():
        if not isinstance(v, list) or not v:
            raise _fail(path, f"{where}.{k!r}", f"must be a non-empty list of values, got {v!r}")
    return out


def load(directory: pathlib.Path) -> Experiment:
    path = directory / "experiment.toml"
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    _unknown(path, "top level", doc, _TOP_KEYS)

    meta = doc.get("experiment", {})
    _unknown(path, "experiment", meta, _EXPERIMENT_KEYS)
    name = meta.get("name", directory.name)
    if name != directory.name:
        raise _fail(path, "experiment.name", f"{name!r} must equal the directory name {directory.name!r}")
    if "base" not in doc or not isinstance(doc["base"], dict):
        raise _fail(path, "base", "a [base] scene (tables scene, particles, box, ...) is required")

    profiles = doc.get("profile", {})
    for required in ("quick", "full"):
        if required not in profiles:
            raise _fail(path, "profile", f"profile {required!r} is missing; every experiment declares "
                        "[profile.quick] and [profile.full]")
    for pname, prof in profiles.items():
        _unknown(path, f"profile.{pname}", prof, {"description", "set"})
        prof["set"] = flatten(prof.get("set", {}))

    sweeps = []
    raw_sweeps = doc.get("sweep", [])
    if not raw_sweeps:
        raise _fail(path, "sweep", "at least one [[sweep]] group is required")
    seen = set()
    for i, s in enumerate(raw_sweeps):
        where = f"sweep[{i}]"
        _unknown(path, where, s, _SWEEP_KEYS)
        gname = s.get("name")
        if not isinstance(gname, str) or not gname:
            raise _fail(path, f"{where}.name", "each sweep group needs a non-empty string name")
        if gname in seen:
            raise _fail(path, f"{where}.name", f"duplicate sweep group name {gname!r}")
        seen.add(gname)
        gprofiles = {}
        for pname, gp in s.get("profile", {}).items():
            if pname not in profiles:
                raise _fail(path, f"{where}.profile.{pname}", f"profile {pname!r} is not declared; "
                            f"declared: {sorted(profiles)}")
            _unknown(path, f"{where}.profile.{pname}", gp, _SWEEP_PROFILE_KEYS)
            gprofiles[pname] = {
                "params": _list_table(path, f"{where}.profile.{pname}.params", gp.get("params", {})),
                "zip": _list_table(path, f"{where}.profile.{pname}.zip", gp.get("zip", {})),
                "set": flatten(gp.get("set", {})),
                "skip": bool(gp.get("skip", False)),
            }
        sweeps.append(SweepGroup(
            name=gname, label=s.get("label", gname),
            params=_list_table(path, f"{where}.params", s.get("params", {})),
            zip=_list_table(path, f"{where}.zip", s.get("zip", {})),
            set=flatten(s.get("set", {})), profiles=gprofiles,
            marker=s.get("marker", "o"), line=bool(s.get("line", False))))

    checks = [_validate_check(path, i, c, profiles, seen) for i, c in enumerate(doc.get("check", []))]
    names = [c["name"] for c in checks]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise _fail(path, "check", f"duplicate check name(s) {sorted(dup)}")
    plots = [_validate_plot(path, i, p, seen) for i, p in enumerate(doc.get("plot", []))]
    refs = {}
    for r in doc.get("reference", []):
        if "id" not in r or "citation" not in r:
            raise _fail(path, "reference", f"each [[reference]] needs id and citation, got {r!r}")
        refs[r["id"]] = r
    inputs = _validate_theory_inputs(path, meta.get("theory_inputs"), checks, plots)
    return Experiment(name=name, directory=directory, title=meta.get("title", name), base=doc["base"],
                      profiles=profiles, sweeps=sweeps, checks=checks, plots=plots, references=refs,
                      theory_inputs=inputs)


def _validate_theory_inputs(path, inputs, checks, plots) -> dict[str, str] | None:
    users = [f"check {c['name']!r}" for c in checks if "theory" in c]
    users += [f"plot {p['name']!r}" for p in plots if p.get("theory")]
    if inputs is None:
        if users:
            raise _fail(path, "experiment.theory_inputs",
                        f"missing: {users[0]} uses a kinetic theory, which needs the scene keys of its "
                        'state point, e.g. theory_inputs = { e = "contact.restitution", nu = '
                        '"particles.solids_fraction" }')
        return None
    if (not isinstance(inputs, dict) or set(inputs) != set(THEORY_INPUTS)
            or not all(isinstance(v, str) and "." in v for v in inputs.values())):
        raise _fail(path, "experiment.theory_inputs",
                    f"must be a table with keys {list(THEORY_INPUTS)}, each a dotted scene key "
                    f"(e.g. \"contact.restitution\"), got {inputs!r}")
    return dict(inputs)


def _validate_theory(path, where, t) -> dict:
    if not isinstance(t, dict) or t.get("model") not in THEORY_MODELS:
        raise _fail(path, where, f"theory must be a table with model one of {THEORY_MODELS}, got {t!r}")
    _unknown(path, where, t, _PLOT_THEORY_KEYS)
    return t


def _validate_check(path, i, c, profiles, groups) -> dict:
    name = c.get("name")
    where = f"check[{i}]" + (f" ({name!r})" if name else "")
    if not isinstance(name, str) or not name:
        raise _fail(path, where, "each [[check]] needs a non-empty string name")
    kind = c.get("kind")
    if kind not in CHECK_KINDS:
        raise _fail(path, f"{where}.kind", f"{kind!r} is not a check kind; allowed: {list(CHECK_KINDS)}")
    _unknown(path, where, c, _COMMON_CHECK_KEYS | _KIND_KEYS[kind])
    required = _KIND_REQUIRED[kind] - ({"tolerance"} if c.get("report_only") else set())
    missing = sorted(k for k in required if k not in c)
    if missing:
        raise _fail(path, where, f"kind {kind!r} requires key(s) {missing}")
    check_category(path, where, c.get("category"))
    reason = c.get("category_reason")
    if reason is not None and (not isinstance(reason, str) or not reason.strip()):
        raise _fail(path, f"{where}.category_reason", f"must be a non-empty string, got {reason!r}")
    origin = c.get("tolerance_origin")
    if not isinstance(origin, str) or not origin.strip():
        raise _fail(path, f"{where}.tolerance_origin",
                    "missing: every check must say where its tolerance comes from "
                    "(a physical or numerical reason, or a cited source)")
    tol = c.get("tolerance", 0.0)
    if not isinstance(tol, (int, float)) or isinstance(tol, bool) or tol < 0:
        raise _fail(path, f"{where}.tolerance", f"must be a number >= 0, got {tol!r}")
    c["tolerance"] = float(tol)
    z = c.get("z", 2.0)
    if not isinstance(z, (int, float)) or z < 0:
        raise _fail(path, f"{where}.z", f"must be a number >= 0 (stderr multiplier), got {z!r}")
    c["z"] = float(z)
    for p in c.get("profiles", []):
        if p not in profiles:
            raise _fail(path, f"{where}.profiles", f"profile {p!r} is not declared; declared: {sorted(profiles)}")
    for g in c.get("groups", []):
        if g not in groups:
            raise _fail(path, f"{where}.groups", f"sweep group {g!r} is not declared; declared: {sorted(groups)}")
    if "theory" in c:
        _validate_theory(path, f"{where}.theory", c["theory"])
    if kind == "minimum_location" or (kind == "profile" and "range" in c):
        _validate_range(path, f"{where}.range", c["range"])
    if kind == "profile":
        _validate_profile_check(path, where, c)
    if kind == "monotonic":
        if c["direction"] not in ("increasing", "decreasing"):
            raise _fail(path, f"{where}.direction", f"{c['direction']!r}: allowed 'increasing', 'decreasing'")
        if c.get("aggregate", "none") not in ("none", "mean"):
            raise _fail(path, f"{where}.aggregate", f"{c['aggregate']!r}: allowed 'none', 'mean'")
    c["where"] = _validate_where(path, f"{where}.where", c.get("where", {}))
    return c


def _validate_range(path, where, r) -> None:
    if not (isinstance(r, list) and len(r) == 2 and all(isinstance(b, (int, float)) for b in r)
            and r[0] < r[1]):
        raise _fail(path, where, f"must be [low, high] with low < high, got {r!r}")


def _validate_curve(path, where, spec) -> dict:
    """A reference curve: a file in reference_data/ (data, coordinate, value) or a checks.py
    formula (hook, source); refcurves.py reads it."""
    if not isinstance(spec, dict) or ("data" in spec) == ("hook" in spec):
        raise _fail(path, where, "must be a table with either data (a file in reference_data/, with "
                    f"coordinate and value columns) or hook (a checks.py function, with source), got {spec!r}")
    if "data" in spec:
        _unknown(path, where, spec, _CURVE_DATA_KEYS)
        missing = [k for k in ("coordinate", "value") if not isinstance(spec.get(k), str)]
    else:
        _unknown(path, where, spec, _CURVE_HOOK_KEYS)
        missing = [k for k in ("source",) if not str(spec.get(k, "")).strip()]
    if missing:
        raise _fail(path, where, f"key(s) {missing} required (strings)")
    for k in ("coordinate_shift", "value_scale"):
        if k in spec and (not isinstance(spec[k], (int, float)) or isinstance(spec[k], bool)):
            raise _fail(path, f"{where}.{k}", f"must be a number, got {spec[k]!r}")
    return spec


def _validate_profile_check(path, where, c) -> None:
    _validate_curve(path, f"{where}.reference_curve", c["reference_curve"])
    if c["norm"] not in PROFILE_NORMS:
        raise _fail(path, f"{where}.norm", f"{c['norm']!r}: allowed {list(PROFILE_NORMS)}")
    if not isinstance(c.get("relative", False), bool):
        raise _fail(path, f"{where}.relative", f"must be true or false, got {c['relative']!r}")
    at = c.get("at")
    hook = "hook" in c["reference_curve"]
    if at is None or at == "measured" or (at == "reference" and not hook):
        return
    if at == "reference":
        raise _fail(path, f"{where}.at", "a formula (hook) has no coordinates of its own: use "
                    "'measured' or a list of coordinates")
    if not (isinstance(at, list) and at and all(isinstance(v, (int, float)) for v in at)):
        raise _fail(path, f"{where}.at", f"'reference', 'measured' or a non-empty list of "
                    f"coordinates, got {at!r}")


def check_category(path, where, category) -> str:
    """The category of a declared check or of a checks.py row: one of CATEGORIES, or a
    ConfigError naming the file, the experiment's check and what is allowed."""
    if category is None:
        raise _fail(path, f"{where}.category",
                    f"missing: every check must say what it tests, one of {list(CATEGORIES)} "
                    "(experiments/README.md, 'Categories and verdicts')")
    if category not in CATEGORIES:
        raise _fail(path, f"{where}.category",
                    f"{category!r} is not a category; allowed: {list(CATEGORIES)}"
                    + (" ('pipeline' is the runner's own)" if category == PIPELINE else ""))
    return category


def _validate_where(path, where, w) -> dict:
    # Keys are quoted dotted scene keys ("contact.restitution"), because a selector may itself be
    # a table ({ge = 0.1}) and nesting would make the two unreadable.
    if not isinstance(w, dict):
        raise _fail(path, where, f"must be a table of selectors, got {w!r}")
    for k, sel in w.items():
        if "." not in k:
            raise _fail(path, f"{where}.{k}", 'keys are quoted dotted scene keys, e.g. "contact.restitution"')
        _validate_selector(path, f"{where}.{k!r}", sel)
    return w


_RANGE_OPS = {"lt", "le", "gt", "ge"}


def _validate_selector(path, where, sel):
    if isinstance(sel, dict):
        if not sel or set(sel) - _RANGE_OPS:
            raise _fail(path, where, f"a range selector uses keys {sorted(_RANGE_OPS)}, got {sel!r}")
    elif isinstance(sel, list):
        if not sel:
            raise _fail(path, where, "an empty list selects nothing")


def _validate_plot(path, i, p, groups) -> dict:
    where = f"plot[{i}]"
    if p.get("kind", "points") not in PLOT_KINDS:
        raise _fail(path, f"{where}.kind", f"{p['kind']!r}: allowed {list(PLOT_KINDS)}")
    if p.get("kind") == "profile":
        return _validate_profile_plot(path, where, p, groups)
    _unknown(path, where, p, _PLOT_KEYS)
    for k in ("name", "x", "y"):
        if k not in p:
            raise _fail(path, where, f"key {k!r} is required")
    for g in p.get("groups", []):
        if g not in groups:
            raise _fail(path, f"{where}.groups", f"sweep group {g!r} is not declared")
    p["theory"] = [_validate_theory(path, f"{where}.theory[{j}]", t) for j, t in enumerate(p.get("theory", []))]
    for t in p["theory"]:
        if t.get("style", "dashed") not in ("dashed", "band"):
            raise _fail(path, f"{where}.theory", f"style {t['style']!r}: allowed 'dashed', 'band'")
    p["where"] = _validate_where(path, f"{where}.where", p.get("where", {}))
    return p


def _validate_profile_plot(path, where, p, groups) -> dict:
    _unknown(path, where, p, _PROFILE_PLOT_KEYS)
    for k in ("name", "profile"):
        if not isinstance(p.get(k), str):
            raise _fail(path, where, f"key {k!r} is required (a string)")
    for g in p.get("groups", []):
        if g not in groups:
            raise _fail(path, f"{where}.groups", f"sweep group {g!r} is not declared")
    if "reference_curve" in p:
        _validate_curve(path, f"{where}.reference_curve", p["reference_curve"])
    if "range" in p:
        _validate_range(path, f"{where}.range", p["range"])
    p["where"] = _validate_where(path, f"{where}.where", p.get("where", {}))
    return p


def discover(experiments_dir: pathlib.Path) -> list[pathlib.Path]:
    """Every immediate subdirectory holding an experiment.toml, sorted by name."""
    if not experiments_dir.is_dir():
        raise ConfigError(f"experiments directory {experiments_dir} does not exist")
    return sorted(p for p in experiments_dir.iterdir() if (p / "experiment.toml").is_file())
