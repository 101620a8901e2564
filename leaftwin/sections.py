"""Turns one TOML table into a component's config dataclass, with errors that name the key.

Unknown keys are rejected with the list of valid ones; lists become tuples where the field is
a tuple; nested dataclasses read nested tables; a value of the wrong type is named in words
(`expected a number or nothing (leave the key out), got "fast" (text)`), and invalid values
(the dataclass's own `__post_init__` checks) name the section and key.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, TypeVar

T = TypeVar("T")

# What a TOML value of each Python type is called in an error, and what a field of it accepts.
_WORDS = {bool: "true or false", int: "a whole number", float: "a number", str: "text"}
_PLURALS = {bool: "true/false values", int: "whole numbers", float: "numbers",
            str: "text values"}
_ACCEPTS: dict[Any, tuple[type, ...]] = {bool: (bool,), int: (int,), float: (int, float),
                                         str: (str,)}


class ConfigError(ValueError):
    """A config file or section is wrong; the message names where and what."""


def _options(annotation: Any) -> list[Any]:
    """The alternatives of a union (`float | None` -> [float, NoneType]), else [annotation]."""
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return list(typing.get_args(annotation))
    return [annotation]


def _is_tuple(annotation: Any) -> bool:
    return any(typing.get_origin(o) is tuple for o in _options(annotation))


def _dataclass_of(annotation: Any) -> type | None:
    return next((o for o in _options(annotation) if dataclasses.is_dataclass(o)
                 and isinstance(o, type)), None)


def _matches(value: Any, annotation: Any) -> bool | None:
    """Whether a TOML value fits a field's type; None where the type is not one checked here."""
    if annotation is type(None):
        return value is None
    if dataclasses.is_dataclass(annotation):
        return isinstance(value, dict)
    if typing.get_origin(annotation) is tuple:
        return isinstance(value, list) and _items_match(value, typing.get_args(annotation))
    kinds = _ACCEPTS.get(annotation)
    if kinds is None:
        return None
    return isinstance(value, kinds) and (bool in kinds or not isinstance(value, bool))


def _items_match(items: list[Any], args: tuple[Any, ...]) -> bool:
    if len(args) == 2 and args[1] is Ellipsis:
        args = (args[0],) * len(items)
    return len(items) == len(args) and all(_matches(v, a) is not False
                                           for v, a in zip(items, args, strict=True))


def type_words(annotation: Any) -> str:
    """A field's type in words: 'a number or nothing (leave the key out)', 'a list of 2 numbers'."""
    options = _options(annotation)
    if type(None) in options and len(options) > 1:
        rest = [o for o in options if o is not type(None)]
        return " or ".join(_one_type(o) for o in rest) + " or nothing (leave the key out)"
    return " or ".join(_one_type(o) for o in options)


def _one_type(annotation: Any) -> str:
    if dataclasses.is_dataclass(annotation):
        return "a table"
    if typing.get_origin(annotation) is tuple:
        args = typing.get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_PLURALS.get(args[0], 'values')}"
        if len(set(args)) == 1:
            return f"a list of {len(args)} {_PLURALS.get(args[0], 'values')}"
        return f"a list of {len(args)} values ({', '.join(_one_type(a) for a in args)})"
    return _WORDS.get(annotation) or getattr(annotation, "__name__", str(annotation))


def value_words(value: Any) -> str:
    """A TOML value as given, and what it is: '"fast" (text)', '[1, 2] (a list of 2)'."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (true or false)"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        shown = "[" + ", ".join(_toml(v) for v in value) + "]"
        return f"{shown} (a list of {len(value)})"
    kind = {int: "a whole number", float: "a number", str: "text"}.get(type(value))
    return f"{_toml(value)} ({kind})" if kind else _toml(value)


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{...}"
    return repr(value)


def _check_type(where: str, value: Any, annotation: Any) -> None:
    """Raises ConfigError when no alternative of the field's type fits the value."""
    fits = [_matches(value, o) for o in _options(annotation)]
    if any(f is None for f in fits) or any(fits):
        return
    raise ConfigError(f"{where}: expected {type_words(annotation)}, got {value_words(value)}")


def _nested(where: str, key: str) -> str:
    """A nested table's name as TOML spells it: '[bench]', 'sequencer': '[bench.sequencer]'."""
    if where.endswith("]"):
        return f"{where[:-1]}.{key}]"
    return f"{where}.{key}"


def from_section(cls: type[T], table: dict[str, Any], where: str) -> T:
    """Builds `cls` from a TOML table.

    Args:
        cls: the config dataclass.
        table: the table's keys and values.
        where: how to name the table in errors, e.g. 'configs/field.toml [scene]'.

    Raises:
        ConfigError: an unknown key, a value of the wrong type, or one the dataclass rejects.
    """
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table, got {value_words(table)}")
    hints = typing.get_type_hints(cls)
    valid = [f.name for f in dataclasses.fields(cls) if f.init]  # type: ignore[arg-type]
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid: {sorted(valid)}")
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        annotation = hints[key]
        _check_type(f"{where} {key}", value, annotation)
        nested = _dataclass_of(annotation)
        if nested is not None and isinstance(value, dict):
            kwargs[key] = from_section(nested, value, _nested(where, key))
        elif isinstance(value, list) and _is_tuple(annotation):
            kwargs[key] = tuple(value)
        else:
            kwargs[key] = value
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as error:
        raise ConfigError(f"{where}: {error}") from None
