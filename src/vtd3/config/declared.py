"""A job's config, limited to what its rule declares it reads.

Snakemake reruns a job when its `params` change, never when a config value its script reads
without declaring it changes. So each rule declares the config its job reads (workflow/reads.py),
its `params.config` carries those values, and the job's script builds its config through
`job_config`: reading a section or key outside the declaration raises `UndeclaredConfigError`
naming the rule and the key, in every run, so a rule cannot depend on config that does not
retrigger it.

A declaration maps what is read to its value: a top-level key of the config (`"pd"`: the whole
section) or one key of a section (`"detector.imgsz"`; for `trajectories`, a trajectory's name);
`"*"` declares the whole config.

`raw`, the whole validated mapping, stays readable: it is what provenance hashes and what a TD3
recipe's config is built from (`recipes.recipe_config`, which keeps the declaration on the
recipe's config); the typed fields are how jobs read values.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from vtd3.config.errors import ConfigError
from vtd3.config.model import SCHEMA, Config, load_config

TOP_KEYS = frozenset(SCHEMA["properties"])
WHOLE = "*"


class UndeclaredConfigError(ConfigError):
    """A job read config that its rule's declaration (workflow/reads.py) leaves out."""


def job_config(config: Mapping[str, Any], declaration: Mapping[str, Any], rule: str) -> Config:
    """The typed config of a job of `rule`: `config` (Snakemake's) validated and frozen, then
    limited to `declaration`, the rule's `params.config`."""
    return declared(load_config(config), declaration, rule)


def declared(cfg: Config, declaration: Mapping[str, Any], rule: str) -> Config:
    """`cfg` as a job of `rule` may read it: a Config equal to it (a DeclaredConfig, so
    `isinstance` and the derived properties hold), whose fields outside `declaration` raise
    `UndeclaredConfigError` when read. The declaration's keys are top-level keys (`"pd"`: the
    whole section) or `"section.key"` (that key alone; for `trajectories`, a trajectory's name),
    as `config_slice` in workflow/reads.py writes them."""
    if WHOLE in declaration:
        return cfg
    whole: set[str] = set()
    some: dict[str, set[str]] = {}
    for entry in declaration:
        # `key@controller`: a job flying several controllers reads that key of each one's.
        section, _, key = entry.partition("@")[0].partition(".")
        if section not in TOP_KEYS:
            raise ConfigError(f"rule {rule} declares unknown config key {entry!r}")
        if key:
            some.setdefault(section, set()).add(key)
        else:
            whole.add(section)
    allowed = {**{s: frozenset(k) for s, k in some.items()}, **dict.fromkeys(whole)}
    return _view(cfg, (allowed, rule))


def _view(cfg: Config, declaration: tuple[Mapping[str, frozenset[str] | None], str]) -> Config:
    view = object.__new__(DeclaredConfig)
    view.__dict__.update(cfg.__dict__)
    view.__dict__["_declared"] = declaration
    return view


def redeclare(source: Config, cfg: Config) -> Config:
    """`cfg` under the declaration of `source` (a recipe's config built from a job's)."""
    found = source.__dict__.get("_declared")
    return cfg if found is None else _view(cfg, found)


def _refuse(rule: str, key: str) -> UndeclaredConfigError:
    return UndeclaredConfigError(
        f"rule {rule} read config key '{key}', which its declaration in workflow/reads.py leaves "
        f"out: declare it there, so that a change of it reruns the rule's jobs")


class DeclaredConfig(Config):
    """A Config whose top-level fields check the declaration when read."""

    def __getattribute__(self, name: str) -> Any:
        value = object.__getattribute__(self, name)
        if name not in TOP_KEYS:
            return value
        allowed, rule = object.__getattribute__(self, "__dict__")["_declared"]
        if name not in allowed:
            raise _refuse(rule, name)
        keys = allowed[name]
        if keys is None:
            return value
        if name == "trajectories":
            return _DeclaredMapping(value, keys, rule, name)
        return _DeclaredSection(value, keys, rule, name)


class _DeclaredMapping(Mapping[str, Any]):
    """A mapping of which only the declared keys may be read."""

    def __init__(self, mapping: Mapping[str, Any], keys: frozenset[str], rule: str,
                 section: str) -> None:
        self._mapping, self._keys, self._rule, self._section = mapping, keys, rule, section

    def __getitem__(self, key: str) -> Any:
        if key not in self._keys:
            raise _refuse(self._rule, f"{self._section}.{key}")
        return self._mapping[key]

    def __contains__(self, key: object) -> bool:
        if key not in self._keys:
            raise _refuse(self._rule, f"{self._section}.{key}")
        return key in self._mapping

    def __iter__(self) -> Iterator[str]:
        undeclared = sorted(set(self._mapping) - self._keys)
        if undeclared:
            raise _refuse(self._rule, f"{self._section}.{undeclared[0]}")
        return iter(self._mapping)

    def __len__(self) -> int:
        return len(self._mapping)


class _DeclaredSection:
    """A section object of which only the declared keys may be read."""

    def __init__(self, section: Any, keys: frozenset[str], rule: str, name: str) -> None:
        self.__dict__.update(_section=section, _keys=keys, _rule=rule, _name=name)

    def __getattr__(self, key: str) -> Any:
        if key not in self._keys:
            raise _refuse(self._rule, f"{self._name}.{key}")
        return getattr(self._section, key)
