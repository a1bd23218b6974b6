"""Typed configuration, built from `config/schema.yaml` and the validated config mapping.

The schema is the one definition of every key: its type, range, default and description, what
Snakemake validates and what `load_config` validates. The typed section objects that library
code takes (`SimParams`, `TD3Params`, ..., `Config`) are not declared a second time: at import,
`section` makes each one a frozen dataclass whose fields are the `properties` of its schema
section, in their order, typed from the JSON types (integer -> int, number -> float, boolean ->
bool, string -> str, array -> tuple, a nullable key -> `| None`), and whose docstring is the
section's `description`. A key added to the schema is a field at once; only what is derived
from the keys (`TD3Params.total_steps`, `Config.physics_dt`, ...) is written here, on mixins.

Why dataclasses made from the schema, not pydantic models: Snakemake validates a JSON Schema
file, so the schema has to exist as JSON Schema, descriptions and all. With pydantic the Python
models would be the definition and that file a generated copy to keep in step; made from the
schema, the classes cannot drift from it. Frozen dataclasses also keep what the library does
with them (`dataclasses.replace`, equality, pickling) without a new dependency in its types.

`load_config` validates a raw mapping against the schema (filling defaults), runs the checks a
JSON Schema cannot express (checks.py) and freezes the result: lists become tuples, nested
lists tuples of tuples. Library code takes these objects, never a dict or the Snakemake object.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import operator
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from vtd3.config import checks
from vtd3.config.errors import ConfigError

SCHEMA_PATH = Path(__file__).resolve().parents[3] / "config" / "schema.yaml"
# libyaml's parser where PyYAML has it: a tenth of the pure-Python one's time, at every import.
SCHEMA: Mapping[str, Any] = yaml.load(SCHEMA_PATH.read_text(),
                                      Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))

JSON_TYPES: Mapping[str, Any] = {"integer": int, "number": float, "boolean": bool, "string": str,
                                 "null": None}

# ----------------------------------------------------------------------------- the schema walk


def lookup(pointer: str) -> Mapping[str, Any]:
    """The schema node at a JSON pointer within the schema ("#/properties/td3", "#/oneOf/1")."""
    node: Any = SCHEMA
    for part in pointer.removeprefix("#").strip("/").split("/"):
        if part:
            node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def deref(pointer: str) -> tuple[str, Mapping[str, Any]]:
    """Follow `$ref` to the node that defines the type: its pointer and the node. The keys beside
    a `$ref` (default, description) say nothing of the type."""
    node = lookup(pointer)
    while "$ref" in node:
        pointer = node["$ref"]
        node = lookup(pointer)
    return pointer, node


def alternatives(pointer: str, node: Mapping[str, Any]) -> list[str]:
    """Pointers of a node's `oneOf`/`anyOf` alternatives (none for a plain node)."""
    return [f"{pointer}/{key}/{i}" for key in ("oneOf", "anyOf")
            for i in range(len(node.get(key, ())))]


def json_types(node: Mapping[str, Any]) -> list[str]:
    types = node.get("type", [])
    return [types] if isinstance(types, str) else list(types)


# ----------------------------------------------------------------------------- the classes

CLASSES: dict[str, type] = {}
"""Class of each schema object that has one, by the object's pointer."""


def annotation(pointer: str) -> Any:
    """The Python type of the values the schema node at `pointer` allows."""
    pointer, node = deref(pointer)
    if pointer in CLASSES:
        return CLASSES[pointer]
    options = alternatives(pointer, node)
    if options:
        return functools.reduce(operator.or_, map(annotation, options))
    return functools.reduce(operator.or_, (_single(t, pointer, node) for t in json_types(node)))


def _single(json_type: str, pointer: str, node: Mapping[str, Any]) -> Any:
    if json_type == "array":
        item = annotation(f"{pointer}/items")
        n = node.get("minItems")
        fixed = n is not None and n == node.get("maxItems")
        return tuple[(item,) * n] if fixed else tuple[item, ...]
    if json_type == "object":
        if "properties" in node:
            raise TypeError(f"schema object {pointer} has no class: give it a section() here")
        return Mapping[str, annotation(f"{pointer}/additionalProperties")]
    return JSON_TYPES[json_type]


def section(pointer: str, name: str, *bases: type,
            first: Sequence[tuple[str, Any]] = (), last: Sequence[tuple[str, Any]] = ()) -> type:
    """A frozen dataclass of the schema object at `pointer`: one field per property, `first` and
    `last` (keys that are not properties: a trajectory's name) around them; the object's
    description as its docstring. `bases` add the hand-written derived properties."""
    node = lookup(pointer)
    fields = [*first, *((key, annotation(f"{pointer}/properties/{key}"))
                        for key in node["properties"]), *last]
    cls = dataclasses.make_dataclass(name, fields, bases=bases, frozen=True)
    cls.__doc__ = " ".join(node["description"].split())
    cls.__module__ = __name__
    CLASSES[pointer] = cls
    return cls


class TD3Derived:
    """What `TD3Params` derives from its keys."""

    @property
    def total_steps(self) -> int:
        """MAX_STEPS: the three stages back to back."""
        return self.random_steps + self.noise_steps + self.policy_steps


class ConfigDerived:
    """What `Config` derives from its keys."""

    @property
    def physics_dt(self) -> float:
        return 1.0 / self.sim.physics_hz

    @property
    def physics_steps_per_control(self) -> int:
        return round(self.sim.control_period_s * self.sim.physics_hz)

    @property
    def physics_steps_per_log(self) -> int:
        return round(self.sim.log_period_s * self.sim.physics_hz)

    @property
    def ablation_perceptions(self) -> tuple[str, ...]:
        """The perception ablation's perceptions: the study's own first, the reference of every
        paired change, then the others of ablation.perceptions in their order."""
        return (self.perception,
                *(p for p in self.ablation.perceptions if p != self.perception))


# Objects inside others first: a field's type is the class of its object.
Wall = section("#/definitions/wall", "Wall")
Trajectory = section("#/definitions/trajectory", "Trajectory", first=[("name", str)])
AblationParams = section("#/properties/ablation", "AblationParams")
SimParams = section("#/properties/sim", "SimParams")
DroneParams = section("#/properties/drone", "DroneParams")
PX4Params = section("#/properties/px4", "PX4Params")
CameraParams = section("#/properties/camera", "CameraParams")
VehicleParams = section("#/properties/vehicle", "VehicleParams")
PDParams = section("#/properties/pd", "PDParams")
PIParams = section("#/properties/pi", "PIParams")
PDSearchParams = section("#/properties/pd_search", "PDSearchParams")
PDFrontParams = section("#/properties/pd_front", "PDFrontParams")
PIFrontParams = section("#/properties/pi_front", "PIFrontParams")
ReportParams = section("#/properties/report", "ReportParams")
DatasetParams = section("#/properties/dataset", "DatasetParams")
DetectorParams = section("#/properties/detector", "DetectorParams")
TrackerParams = section("#/properties/tracker", "TrackerParams")
EnvParams = section("#/properties/env", "EnvParams")
RewardParams = section("#/properties/reward", "RewardParams")
TD3Params = section("#/properties/td3", "TD3Params", TD3Derived)
TD3PaperParams = section("#/properties/td3_paper", "TD3PaperParams")
# The whole config, and the validated mapping it was frozen from (what the jobs hash).
Config = section("#", "Config", ConfigDerived, last=[("raw", Mapping[str, Any])])


# ----------------------------------------------------------------------------- freezing


def freeze(value: Any, pointer: str) -> Any:
    """A validated value as its typed object: an object with a class built from its keys, lists
    as tuples (nested ones as tuples of tuples), every other value as it is."""
    pointer, node = deref(pointer)
    if pointer in CLASSES:
        return build(CLASSES[pointer], pointer, value)
    if isinstance(value, list):
        items = [p for p in (pointer, *alternatives(pointer, node)) if "items" in deref(p)[1]]
        pointer = deref(items[0])[0]
        return tuple(freeze(v, f"{pointer}/items") for v in value)
    return value


def build(cls: type, pointer: str, mapping: Mapping[str, Any], **given: Any) -> Any:
    """An instance of the class of the schema object at `pointer` from a validated mapping (its
    defaults filled); `given` fields are taken as they are."""
    keys = (key for key in lookup(pointer)["properties"] if key not in given)
    return cls(**{key: freeze(mapping[key], f"{pointer}/properties/{key}") for key in keys},
               **given)


def trajectory(name: str, spec: Mapping[str, Any]) -> Any:
    """A configured trajectory, its waypoints in floats (YAML writes most as integers)."""
    waypoints = tuple(tuple(map(float, w)) for w in spec["waypoints"])
    return build(Trajectory, "#/definitions/trajectory", spec, name=name, waypoints=waypoints)


# ----------------------------------------------------------------------------- loading


def validate_schema(cfg: dict[str, Any], schema_path: Path | str = SCHEMA_PATH) -> None:
    """Validate `cfg` in place against the schema, filling its defaults, as the Snakefile needs
    for Snakemake's own `config`. Uses `snakemake.utils.validate`, so a config the tests accept
    is exactly one the workflow accepts. Raises ConfigError naming the bad key."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate as snakemake_validate

    try:
        snakemake_validate(cfg, str(schema_path), set_default=True)
    except WorkflowError as err:
        raise ConfigError(_schema_message(err)) from None


def validate(raw: Mapping[str, Any], schema_path: Path = SCHEMA_PATH) -> dict[str, Any]:
    """Validate `raw` against the schema, fill defaults, run the cross-key checks and return the
    completed mapping. Raises ConfigError naming the bad key."""
    cfg = copy.deepcopy(dict(raw))
    validate_schema(cfg, schema_path)
    checks.check_finite(cfg)  # first, so that no check below computes with a NaN
    checks.check_cross_references(cfg)
    checks.check_config(cfg)  # trajectories as physics, files named
    return cfg


def _schema_message(err: Exception) -> str:
    """Condense snakemake's validation error to the jsonschema message and the key path; for an
    unknown key, the nearest known key there."""
    import jsonschema

    cause = err.__cause__ or err.__context__
    if not isinstance(cause, jsonschema.ValidationError):
        return f"invalid config: {err}"
    path = "/".join(str(p) for p in cause.absolute_path) or "<top level>"
    message = f"invalid config at '{path}': {cause.message}"
    if cause.validator == "additionalProperties" and cause.validator_value is False:
        message += _nearest_keys(cause)
    return message


def _nearest_keys(cause: Any) -> str:
    """The nearest known key (difflib) to each key an object of the schema does not know:
    "; did you mean `seeds`?", "; did you mean `batch_size` for 'batch' and `policy_steps` for
    'polcy_steps'?"."""
    known = list(cause.schema.get("properties", {}))
    unknown = sorted(str(key) for key in cause.instance if key not in known)
    near = {key: found[0] for key in unknown
            if (found := difflib.get_close_matches(key, known, n=1))}
    if not near:
        return (f"; no known key is like {'it' if len(unknown) == 1 else 'them'} "
                "(config/schema.yaml lists them)")
    if len(unknown) == 1:
        return f"; did you mean `{near[unknown[0]]}`?"
    return "; did you mean " + " and ".join(f"`{v}` for '{k}'" for k, v in near.items()) + "?"


def merge(base: Mapping[str, Any], overlay: Mapping[str, Any]) -> dict[str, Any]:
    """Recursively overlay one config mapping on another, as `snakemake --configfile` does."""
    out = copy.deepcopy(dict(base))
    for key, value in overlay.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_yaml(*paths: str | Path) -> dict[str, Any]:
    """Read config files and overlay them left to right (config.yaml first, then overlays)."""
    raw: dict[str, Any] = {}
    for path in paths:
        raw = merge(raw, read_config_file(path))
    return raw


def read_config_file(path: str | Path) -> dict[str, Any]:
    """One config file's mapping (an empty file: none). Raises ConfigError, one line naming the
    file, where it is missing, is not YAML (with the line), or holds no mapping of keys."""
    name = f"config file '{path}'"
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise ConfigError(f"invalid {name}: it does not exist (relative paths start at "
                          f"{Path.cwd()})") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"invalid {name}: it cannot be read ({err})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ConfigError(f"invalid {name}{_yaml_problem(err)}") from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"invalid {name}: it holds a {type(data).__name__}, not a mapping of "
                          "keys (key: value lines)")
    return dict(data)


def _yaml_problem(err: yaml.YAMLError) -> str:
    """Where and why PyYAML refused a file: ", line 3: not valid YAML: expected ... (while
    parsing a flow sequence from line 2)"."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None)
    if mark is None or problem is None:
        return f": not valid YAML ({' '.join(str(err).split())})"
    context, opened = getattr(err, "context", None), getattr(err, "context_mark", None)
    where = f" (while {context.removeprefix('while ')}" if context else ""
    if where and opened is not None and opened.line != mark.line:
        where += f" from line {opened.line + 1}"
    return f", line {mark.line + 1}: not valid YAML: {problem}{where + ')' if where else ''}"


def load_config(source: str | Path | Mapping[str, Any]) -> Config:
    """Validate a config file (or an already-parsed mapping) and freeze it into `Config`."""
    raw = read_yaml(source) if isinstance(source, (str, Path)) else source
    cfg = validate(raw)
    trajectories = {name: trajectory(name, spec) for name, spec in cfg["trajectories"].items()}
    return build(Config, "#", cfg, trajectories=trajectories, raw=cfg)
