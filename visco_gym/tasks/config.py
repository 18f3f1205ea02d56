"""Typed, validated task configuration.

A task declares a *schema*: a nested mapping whose leaves are :class:`Param` objects (kind,
default, admissible range, unit, doc). :func:`resolve` merges, in order, the schema defaults, a
YAML file or mapping, and keyword overrides, and validates the result. A wrong type, a value
out of range or an unknown key is a :class:`ValueError` naming the dotted key.

Kinds:

- ``float``, ``int``, ``bool``, ``str`` (with ``choices``);
- ``range``: a quantity drawn per episode, written as a number (fixed) or ``[low, high]``
  (uniform, or log-uniform when the parameter says ``log=True``); resolved to ``(low, high)``;
- ``floats``: a fixed-length list of numbers;
- ``material``: a fingertip material mapping (see :meth:`visco_gym.model.Material.from_dict`)
  or the path of a YAML file holding one (``visco-gym fit-material`` writes them), or a list of
  them (each optionally ``{material: ..., weight: w}``) drawn per episode;
- ``mapping``: a free mapping, checked by its user (e.g. keyword arguments of another library);
- ``ints``: a non-empty list of integers.

The committed YAML files in ``configs/envs/`` are generated from the schemas
(:func:`to_yaml`) and a test keeps them identical.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..model import Material


@dataclass(frozen=True)
class Param:
    """One configuration value: its kind, default, admissible interval, unit and meaning."""

    kind: str
    default: Any
    doc: str
    unit: str = ""
    low: float = -math.inf
    high: float = math.inf
    choices: tuple = ()
    length: int = 0
    log: bool = False
    open_low: bool = False  # the lower bound itself is not admissible


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _check_number(key: str, value, param: Param) -> float:
    if not _is_number(value):
        hint = " (YAML 1.1 reads 1e5 as text: write 1.0e+5)" if isinstance(value, str) else ""
        raise ValueError(f"config key {key!r}: expected a number, got {value!r}{hint}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"config key {key!r}: must be finite, got {value!r}")
    below = value <= param.low if param.open_low else value < param.low
    if below or value > param.high:
        bracket = "(" if param.open_low else "["
        raise ValueError(
            f"config key {key!r}: must lie in {bracket}{param.low:g}, {param.high:g}], "
            f"got {value!r}"
        )
    return value


def _check_leaf(key: str, value, param: Param):
    kind = param.kind
    if kind == "float":
        return _check_number(key, value, param)
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"config key {key!r}: expected an integer, got {value!r}")
        return int(_check_number(key, value, param))
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"config key {key!r}: expected true or false, got {value!r}")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise ValueError(f"config key {key!r}: expected text, got {value!r}")
        if param.choices and value not in param.choices:
            raise ValueError(
                f"config key {key!r}: must be one of {list(param.choices)}, got {value!r}"
            )
        return value
    if kind == "range":
        if _is_number(value):
            value = [value, value]
        if not isinstance(value, list | tuple) or len(value) != 2:
            raise ValueError(f"config key {key!r}: expected a number or [low, high], got {value!r}")
        low, high = (_check_number(key, v, param) for v in value)
        if low > high:
            raise ValueError(f"config key {key!r}: low must not exceed high, got {list(value)!r}")
        if param.log and low <= 0:
            raise ValueError(f"config key {key!r}: a log-uniform range must be > 0, got {low!r}")
        return (low, high)
    if kind == "floats":
        if not isinstance(value, list | tuple) or len(value) != param.length:
            raise ValueError(
                f"config key {key!r}: expected a list of {param.length} numbers, got {value!r}"
            )
        return tuple(_check_number(key, v, param) for v in value)
    if kind == "mapping":
        if not isinstance(value, Mapping):
            raise ValueError(f"config key {key!r}: expected a mapping, got {value!r}")
        return copy.deepcopy(dict(value))
    if kind == "ints":
        if not isinstance(value, list | tuple) or not value:
            raise ValueError(f"config key {key!r}: expected a list of integers, got {value!r}")
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int):
                raise ValueError(f"config key {key!r}: expected integers, got {v!r}")
            _check_number(key, v, param)
        return [int(v) for v in value]
    if kind == "material":
        if isinstance(value, list | tuple):  # materials drawn per episode, with weights
            return _material_list(key, value)
        return _one_material(key, value)
    raise AssertionError(f"unknown parameter kind {kind!r}")  # a schema bug, not user input


def _one_material(key: str, value) -> dict:
    """Return a material mapping (loaded from its file if ``value`` is a path), checked."""
    if isinstance(value, str | Path):  # a material YAML file (visco-gym fit-material's)
        value = load_material_file(key, value)
    try:
        Material.from_dict(value)
    except ValueError as exc:
        raise ValueError(f"config key {key!r}: {exc}") from None
    return dict(value)


def _material_list(key: str, entries) -> list[dict]:
    """Return ``[{"material": mapping, "weight": w}, ...]`` of a list of materials.

    Each entry is a material (a mapping or a file's path), or ``{material: ..., weight: w}``
    with ``w > 0`` (1 by default): the episode's material is drawn with probability
    proportional to its weight.
    """
    if not entries:
        raise ValueError(f"config key {key!r}: a list of materials must not be empty")
    out = []
    for i, entry in enumerate(entries):
        where = f"{key}[{i}]"
        weight = 1.0
        if isinstance(entry, Mapping) and "material" in entry:
            unknown = set(entry) - {"material", "weight"}
            if unknown:
                raise ValueError(f"config key {where!r}: unknown key(s) {sorted(unknown)}")
            weight = entry.get("weight", 1.0)
            if not (_is_number(weight) and math.isfinite(weight) and weight > 0):
                raise ValueError(
                    f"config key {where + '.weight'!r}: expected a number > 0, got {weight!r}"
                )
            entry = entry["material"]
        out.append({"material": _one_material(where, entry), "weight": float(weight)})
    return out


def materials_of(value) -> tuple[tuple, tuple]:
    """Return ``(materials, cumulative probabilities)`` of a resolved ``material`` value.

    One material: ``((material,), (1.0,))``; a list: its materials and the running sums of
    their normalized weights (the last exactly 1).
    """
    if isinstance(value, Mapping):
        return (Material.from_dict(value),), (1.0,)
    materials = tuple(Material.from_dict(entry["material"]) for entry in value)
    weights = [entry["weight"] for entry in value]
    total = math.fsum(weights)
    cumulative = [math.fsum(weights[: i + 1]) / total for i in range(len(weights))]
    cumulative[-1] = 1.0
    return materials, tuple(cumulative)


def load_material_file(key: str, path) -> dict:
    """Return the mapping of a material YAML file, or a ValueError naming the key and file."""
    path = Path(path)
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise ValueError(f"config key {key!r}: a material file must be .yaml, got {str(path)!r}")
    try:
        spec = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ValueError(
            f"config key {key!r}: cannot read {str(path)!r}: {error.strerror}"
        ) from None
    except yaml.YAMLError as error:
        raise ValueError(f"config key {key!r}: {str(path)!r} is not YAML: {error}") from None
    if not isinstance(spec, Mapping):
        raise ValueError(f"config key {key!r}: {str(path)!r} holds no material mapping")
    return dict(spec)


def defaults(schema: Mapping) -> dict:
    """Return the schema's default configuration (a nested dict of plain values)."""
    return {
        k: defaults(v) if isinstance(v, Mapping) else copy.deepcopy(v.default)
        for k, v in schema.items()
    }


def _merge(base: dict, update: Mapping, schema: Mapping, prefix: str) -> None:
    for key, value in update.items():
        dotted = f"{prefix}{key}"
        if "." in key:  # "object.mass": [0.1, 0.2] as a keyword override
            head, rest = key.split(".", 1)
            _merge(base, {head: {rest: value}}, schema, prefix)
            continue
        if key not in schema:
            raise ValueError(f"unknown config key {dotted!r}; known: {sorted(schema)}")
        if isinstance(schema[key], Mapping):
            if not isinstance(value, Mapping):
                raise ValueError(
                    f"config key {dotted!r}: expected a mapping of {sorted(schema[key])}, "
                    f"got {value!r}"
                )
            _merge(base[key], value, schema[key], dotted + ".")
        else:
            base[key] = value


def _validate(config: dict, schema: Mapping, prefix: str = "") -> dict:
    return {
        key: _validate(config[key], sub, f"{prefix}{key}.")
        if isinstance(sub, Mapping)
        else _check_leaf(f"{prefix}{key}", config[key], sub)
        for key, sub in schema.items()
    }


def load_mapping(config) -> dict:
    """Load a config given as a path to a YAML file, a mapping or None (empty)."""
    if config is None:
        return {}
    if isinstance(config, str | Path):
        path = Path(config)
        if not path.is_file():
            raise ValueError(f"config file not found: {str(config)!r}")
        try:
            loaded = yaml.safe_load(path.read_text())
        except yaml.YAMLError as exc:
            raise ValueError(f"config file {str(config)!r} is not valid YAML: {exc}") from None
        if loaded is None:
            return {}
        if not isinstance(loaded, Mapping):
            raise ValueError(
                f"config file {str(config)!r} must hold a mapping, got {type(loaded).__name__}"
            )
        return dict(loaded)
    if isinstance(config, Mapping):
        return copy.deepcopy(dict(config))
    raise ValueError(f"config must be a path to a YAML file or a mapping, got {config!r}")


def resolve(schema: Mapping, config=None, **overrides) -> dict:
    """Defaults, then ``config`` (YAML path or mapping), then ``overrides``; validated."""
    merged = defaults(schema)
    _merge(merged, load_mapping(config), schema, "")
    _merge(merged, overrides, schema, "")
    return _validate(merged, schema)


def to_yaml(schema: Mapping, title: str, name: str) -> str:
    """Return the default configuration as commented YAML (doc, unit, admissible range per key)."""
    lines = [f"# {title}", f"# Generated from the task schema by `visco-gym config {name}`.", ""]

    def emit(node: Mapping, indent: int) -> None:
        pad = "  " * indent
        for key, value in node.items():
            if isinstance(value, Mapping):
                lines.append(f"{pad}{key}:")
                emit(value, indent + 1)
                continue
            notes = [value.doc + (f" [{value.unit}]" if value.unit else "")]
            if value.kind == "range":
                notes.append(
                    "number or [low, high]" + (", log-uniform" if value.log else ", uniform")
                )
            if math.isfinite(value.low) or math.isfinite(value.high):
                low = f"> {value.low:g}" if value.open_low else f"{value.low:g}"
                notes.append(f"admissible {low} .. {value.high:g}")
            if value.choices:
                notes.append("one of " + ", ".join(map(str, value.choices)))
            lines.append(f"{pad}# {'; '.join(notes)}")
            dumped = yaml.safe_dump(
                {key: _plain(value.default)}, default_flow_style=True, width=1000
            )
            lines.append(pad + dumped.strip()[1:-1])

    emit(schema, 0)
    return "\n".join(lines) + "\n"


def _plain(value):
    return [_plain(v) for v in value] if isinstance(value, tuple) else value
