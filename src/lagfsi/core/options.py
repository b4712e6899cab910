"""Declaring options: one declaration per option serves the checks, the case files and the docs.

An options class is a frozen dataclass derived from :class:`Options` whose fields are made with
:func:`option`: a default, a sentence saying what it is, its unit and the values it takes (the
field's type annotation, a :class:`Range`, or a ``Literal`` of choices). From that one
declaration

- constructing the class checks every field (``SolidOptions(viscosity=0.3)`` raises an
  :class:`~lagfsi.errors.InputError` naming ``solid.viscosity``, the value and what is allowed);
- :func:`from_table` reads the class from a TOML table of a case file, refusing unknown keys
  (with the closest valid key), missing required keys and wrong types, naming the field by its
  path in the file (``case.solid.viscosity``);
- the case-file reference in ``docs/case-files.md`` is generated (:func:`describe_fields`).

Supported field types: ``bool``, ``int``, ``float``, ``str``, ``Literal[...]``, ``X | None``,
``list[X]``, ``dict[str, X]``, nested option classes (a sub-table), unions of option classes
told apart by their ``type`` key, and unions of a scalar and a list (``float | list[float]``).
A class named in ``converters`` (e.g. a geometry shape, written as a table in a case file) is
made by the converter given to :func:`from_table`.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import numbers
import types
import typing
from collections.abc import Callable, Mapping
from contextvars import ContextVar
from dataclasses import MISSING
from typing import Any, Literal

from ..errors import InputError


@dataclasses.dataclass(frozen=True)
class Range:
    """An interval of allowed numbers; ``None`` is unbounded, ``*_open`` excludes the end."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, x: float) -> bool:
        if self.low is not None and (x < self.low or (self.low_open and x == self.low)):
            return False
        return not (
            self.high is not None and (x > self.high or (self.high_open and x == self.high))
        )

    def __str__(self) -> str:
        if self.low is not None and self.high is not None:
            lo, hi = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"in {lo}{self.low:g}, {self.high:g}{hi}"
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"{'<' if self.high_open else '<='} {self.high:g}"
        return "finite"


#: The path of the table an options object is being read from (set by :func:`from_table` while
#: it constructs one), so that its own checks name fields by their place in the case file.
_WHERE: ContextVar[str | None] = ContextVar("lagfsi_options_path", default=None)

POSITIVE = Range(0.0, None, low_open=True)
NON_NEGATIVE = Range(0.0, None)


def option(
    default: Any = MISSING,
    doc: str = "",
    *,
    unit: str = "",
    range: Range | None = None,  # noqa: A002 (the natural name in a declaration)
    factory: Callable[[], Any] | None = None,
) -> Any:
    """A dataclass field with its meaning ``doc``, its ``unit`` (SI; "" for none) and the
    ``range`` of numbers it takes; no ``default`` (nor ``factory``) makes it required."""
    meta = {"doc": doc, "unit": unit, "range": range}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


class Options:
    """Base of the options classes: checks every field on construction (module docstring).

    ``TABLE`` is where the class sits in a case file (``"solid"``); errors name fields
    ``TABLE.field``. :meth:`check` is for rules between fields (subclasses add them).
    """

    TABLE: typing.ClassVar[str] = "options"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            tp = field_types(type(self))[f.name]
            value = convert(getattr(self, f.name), tp, f"{self.table}.{f.name}", f, {})
            object.__setattr__(self, f.name, value)
        self.check()

    @property
    def table(self) -> str:
        """The prefix of this object's field names in errors: its path in the case file while
        :func:`from_table` reads it, else :meth:`default_table`."""
        return _WHERE.get() or self.default_table()

    def default_table(self) -> str:
        """The prefix of field names outside a case file (``TABLE``)."""
        return self.TABLE

    def check(self) -> None:
        """Rules between fields; raise InputError naming the field."""


@functools.cache
def field_types(cls: type) -> dict[str, Any]:
    """The resolved type annotation of each field of the dataclass ``cls``."""
    return typing.get_type_hints(cls)


def _choices(tp: Any) -> tuple | None:
    return typing.get_args(tp) if typing.get_origin(tp) is Literal else None


def _members(tp: Any) -> tuple:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return typing.get_args(tp)
    return (tp,)


def describe_type(tp: Any) -> str:
    """What a value of type ``tp`` is, in words (for errors and docs)."""
    members = [m for m in _members(tp) if m is not type(None)]
    if len(members) > 1 and all(dataclasses.is_dataclass(m) for m in members):
        return "a table (with a type)"
    if len(members) > 1:
        return " or ".join(describe_type(m) for m in members)
    tp = members[0]
    choices = _choices(tp)
    if choices is not None:
        return "one of " + ", ".join(repr(c) for c in choices)
    origin = typing.get_origin(tp)
    if origin is list:
        return "a list of " + _plural(typing.get_args(tp)[0])
    if origin is dict:
        return "a table of " + _plural(typing.get_args(tp)[1])
    if dataclasses.is_dataclass(tp):
        return "a table"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}.get(
        tp, getattr(tp, "__name__", str(tp))
    )


def _plural(tp: Any) -> str:
    """What many values of type ``tp`` are, in words ("numbers", "tables")."""
    names = {bool: "booleans", int: "integers", float: "numbers", str: "strings"}
    if tp in names:
        return names[tp]
    if dataclasses.is_dataclass(tp) or all(dataclasses.is_dataclass(m) for m in _members(tp)):
        return "tables"
    if typing.get_origin(tp) is list:
        return "lists of " + _plural(typing.get_args(tp)[0])
    return f"({describe_type(tp)})"


def _tag(cls: type) -> tuple | None:
    """The ``type`` values of an option class told apart from others by its ``type`` key."""
    tp = field_types(cls).get("type")
    return _choices(tp) if tp is not None else None


def _tag_default(cls: type) -> Any:
    for f in dataclasses.fields(cls):
        if f.name == "type" and f.default is not MISSING:
            return f.default
    return None


def convert(
    value: Any,
    tp: Any,
    path: str,
    f: dataclasses.Field | None = None,
    converters: Mapping[type, Callable] | None = None,
) -> Any:
    """``value`` checked against the type ``tp`` (and the field's range), converted (ints to
    float, tables to option classes); InputError naming ``path`` if it does not fit."""
    converters = converters or {}
    members = _members(tp)
    if value is None:
        if type(None) in members:
            return None
        raise InputError(path, None, "a value: this key is required")
    members = tuple(m for m in members if m is not type(None))
    if len(members) > 1:
        return _convert_union(value, members, path, f, converters)
    tp = members[0]
    rng = f.metadata.get("range") if f is not None else None
    choices = _choices(tp)
    if choices is not None:
        if not any(value == c and type(value) is type(c) for c in choices):
            raise InputError(path, value, "one of " + ", ".join(repr(c) for c in choices))
        return value
    if tp in converters and not isinstance(value, tp):
        return converters[tp](value, path)
    origin = typing.get_origin(tp)
    if origin is list:
        if not isinstance(value, (list, tuple)):
            raise InputError(path, value, describe_type(tp))
        (item,) = typing.get_args(tp)
        return [convert(v, item, f"{path}[{k}]", f, converters) for k, v in enumerate(value)]
    if origin is dict:
        if not isinstance(value, Mapping):
            raise InputError(path, value, describe_type(tp))
        item = typing.get_args(tp)[1]
        return {k: convert(v, item, f"{path}.{k}", f, converters) for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        return from_table(tp, value, path, converters)
    if tp is bool:
        if not isinstance(value, bool):
            raise InputError(path, value, "true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise InputError(path, value, "a string")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int) and not _is_integer(value):
            raise InputError(path, value, "an integer" + (f" {rng}" if rng else ""))
        value = int(value)
    elif tp is float:
        if isinstance(value, bool) or not _is_real(value):
            raise InputError(path, value, "a number" + (f" {rng}" if rng else ""))
        value = float(value)
        if not math.isfinite(value):
            raise InputError(path, value, "a finite number" + (f" {rng}" if rng else ""))
    elif tp is Any or tp is object:
        return value
    elif isinstance(tp, type):
        if not isinstance(value, tp):
            raise InputError(path, value, f"a {tp.__name__}")
        return value
    if rng is not None and value not in rng:
        raise InputError(path, value, f"{describe_type(tp)} {rng}")
    return value


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real)


def _is_integer(value: Any) -> bool:
    return isinstance(value, numbers.Integral)


def _convert_union(value, members, path, f, converters):
    """A union: option classes by their ``type`` key; otherwise a list or a scalar member."""
    tables = [m for m in members if dataclasses.is_dataclass(m)]
    if tables and isinstance(value, Mapping):
        if len(tables) == 1:
            return convert(value, tables[0], path, f, converters)
        kind = value.get("type")
        if kind is None:  # the member whose ``type`` has a default, if exactly one has
            with_default = [m for m in tables if _tag_default(m) is not None]
            if len(with_default) == 1:
                return from_table(with_default[0], value, path, converters)
        for m in tables:
            if kind in (_tag(m) or ()):
                return from_table(m, value, path, converters)
        allowed = [c for m in tables for c in (_tag(m) or ())]
        raise InputError(f"{path}.type", kind, "one of " + ", ".join(repr(c) for c in allowed))
    for m in members:
        if isinstance(m, type) and dataclasses.is_dataclass(m) and isinstance(value, m):
            return value
    lists = [m for m in members if typing.get_origin(m) is list]
    scalars = [m for m in members if m not in lists and m not in tables]
    pick = lists if isinstance(value, (list, tuple)) else scalars
    errors = []
    for m in pick:
        try:
            return convert(value, m, path, f, converters)
        except InputError as exc:
            errors.append(exc)
    if len(errors) == 1:
        raise errors[0]
    raise InputError(path, value, " or ".join(describe_type(m) for m in members))


def from_table(
    cls: type,
    table: Any,
    path: str,
    converters: Mapping[type, Callable] | None = None,
) -> Any:
    """An instance of the option class ``cls`` from a case file's ``table`` (a dict), whose
    place in the file is ``path`` (``case.solid``). Unknown keys are refused, naming the
    closest valid one; each value is checked against its field's declaration."""
    if not isinstance(table, Mapping):
        raise InputError(path, table, "a table of keys")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in table:
        if key not in fields:
            near = difflib.get_close_matches(str(key), list(fields), n=1)
            hint = f"did you mean {near[0]!r}? " if near else ""
            raise InputError(
                f"{path}.{key}",
                table[key],
                f"no such key here ({hint}the keys are {', '.join(fields)})",
            )
    kwargs = {}
    types_ = field_types(cls)
    for name, f in fields.items():
        if name not in table:
            if f.default is MISSING and f.default_factory is MISSING:
                raise InputError(f"{path}.{name}", None, "a value: this key is required")
            continue
        kwargs[name] = convert(table[name], types_[name], f"{path}.{name}", f, converters)
    token = _WHERE.set(path)
    try:
        return cls(**kwargs)
    finally:
        _WHERE.reset(token)


def describe_fields(cls: type) -> list[dict[str, str]]:
    """One row per field of the option class ``cls``: key, type (allowed values), default,
    unit and meaning, for the generated case-file reference."""
    rows = []
    types_ = field_types(cls)
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        tp = types_[f.name]
        allowed = describe_type(tp)
        rng = f.metadata.get("range")
        if rng is not None:
            allowed += f" {rng}"
        if f.default is not MISSING:
            default = "none" if f.default is None else repr(f.default)
        elif f.default_factory is not MISSING:
            made = f.default_factory()
            default = "[]" if made == [] else "{}" if made == {} else "(table defaults)"
        else:
            default = "required"
        rows.append(
            {
                "key": f.name,
                "allowed": allowed,
                "default": default,
                "unit": f.metadata.get("unit", ""),
                "doc": f.metadata.get("doc", ""),
            }
        )
    return rows
