"""`snakemake --config` values read again by the schema's types.

Snakemake 9 parses a `--config key=value` with int, float, a bool parser and then YAML's
BaseLoader, which keeps every scalar inside a list or a mapping a string: `seeds=[0,1]` arrives
as ['0', '1'] and `td3={'policy_steps':5}` as {'policy_steps': '5'}, which the schema then
refuses ('0' is not of type 'integer'). `coerce` walks such a value beside the schema and reads
each string again with `yaml.safe_load` (and `float`, for the exponents YAML 1.1 reads as
strings: 1e-3) wherever the schema does not take a string, keeping the reading only if it has a
type the schema takes there. A string it cannot read so stays as it is, for the validation to
refuse naming its key. A string that YAML reads as null (null, ~) becomes None wherever the
schema allows null, strings or not: the command line has no other way to say null.

The Snakefile coerces the `--config` part only (`workflow.config_settings.config`) and lays it
over the config once more: a config file is parsed by a full YAML loader, so a quoted number in
it is a mistake the schema should name, as `load_config` does.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from typing import Any

import yaml

from vtd3.config.model import alternatives, deref, json_types

_FITS = {
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "string": lambda v: isinstance(v, str),
    "array": lambda v: isinstance(v, list),
    "object": lambda v: isinstance(v, Mapping),
    "null": lambda v: v is None,
}


def fits(value: Any, types: list[str]) -> bool:
    """Whether `value` has one of the JSON types (a node with no type takes anything)."""
    return not types or any(_FITS[t](value) for t in types)


def readings(text: str) -> list[Any]:
    """What a command-line string may mean: its YAML value, then its float value."""
    found = []
    with contextlib.suppress(yaml.YAMLError):
        found.append(yaml.safe_load(text))
    with contextlib.suppress(ValueError):
        found.append(float(text))
    return found


def coerce(value: Any, pointer: str = "#") -> Any:
    """`value` (the config, or the part of it at the schema node `pointer`) with every string
    read again where the schema wants another type; a new value, the input left unchanged."""
    pointer, node = deref(pointer)
    options = alternatives(pointer, node)
    if options:  # oneOf/anyOf: the first alternative the coerced value fits
        for option in options:
            coerced = coerce(value, option)
            if fits(coerced, json_types(deref(option)[1])):
                return coerced
        return value
    types = json_types(node)
    if isinstance(value, str) and types and ("string" not in types or "null" in types):
        value = next((r for r in readings(value) if fits(r, types)), value)
    if isinstance(value, list) and "items" in node:
        return [coerce(v, f"{pointer}/items") for v in value]
    if isinstance(value, Mapping):
        return {key: _coerce_entry(key, v, pointer, node) for key, v in value.items()}
    return value


def _coerce_entry(key: str, value: Any, pointer: str, node: Mapping[str, Any]) -> Any:
    if key in node.get("properties", {}):
        return coerce(value, f"{pointer}/properties/{key}")
    if isinstance(node.get("additionalProperties"), Mapping):
        return coerce(value, f"{pointer}/additionalProperties")
    return value  # a key the schema does not know: validation names it
