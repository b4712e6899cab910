"""Declared options (lagfsi.core.options): one declaration checks the Python API and the case
files alike, and names the field, the value and what is allowed."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import pytest

from lagfsi.core.options import POSITIVE, Options, Range, describe_fields, from_table, option
from lagfsi.errors import InputError


@dataclass(frozen=True, kw_only=True)
class Inner(Options):
    type: Literal["a"] = option(doc="kind a")
    size: float = option(1.0, "a size", unit="m", range=POSITIVE)


@dataclass(frozen=True, kw_only=True)
class Other(Options):
    type: Literal["b"] = option(doc="kind b")
    count: int = option(doc="a count", range=Range(1, None))


@dataclass(frozen=True, kw_only=True)
class Demo(Options):
    TABLE = "demo"
    mode: Literal["x", "y"] = option("x", "a choice")
    dim: Literal[2, 3] = option(2, "a dimension")
    ratio: float = option(0.5, "a ratio", range=Range(0.0, 1.0, high_open=True))
    flag: bool = option(True, "a switch")
    steps: int | None = option(None, "a count", range=Range(1, None))
    vec: list[float] | None = option(None, "a vector", unit="m")
    either: float | list[float] | None = option(None, "one number or several", range=POSITIVE)
    part: Inner | Other | None = option(None, "a typed sub-table")
    parts: list[Inner] = option(factory=list, doc="sub-tables")
    named: dict[str, Inner] = option(factory=dict, doc="named sub-tables")

    def check(self) -> None:
        if self.mode == "y" and self.steps is None:
            raise InputError(f"{self.table}.steps", None, "a count for mode 'y'")


def _error(fn, *a, **k) -> InputError:
    with pytest.raises(InputError) as exc:
        fn(*a, **k)
    assert "is not allowed: expected" in str(exc.value)
    return exc.value


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(mode="z"), "demo.mode"),
        (dict(dim=2.0), "demo.dim"),  # a float is not the integer choice
        (dict(dim=True), "demo.dim"),
        (dict(ratio=1.0), "demo.ratio"),  # open upper end
        (dict(ratio=float("nan")), "demo.ratio"),
        (dict(ratio="0.5"), "demo.ratio"),  # no string coercion
        (dict(flag="no"), "demo.flag"),  # strict booleans
        (dict(flag=1), "demo.flag"),
        (dict(steps=0), "demo.steps"),
        (dict(steps=1.5), "demo.steps"),
        (dict(steps=True), "demo.steps"),
        (dict(vec=3.0), "demo.vec"),
        (dict(vec=[1.0, "a"]), "demo.vec[1]"),
        (dict(either=-1.0), "demo.either"),
        (dict(either=[1.0, -2.0]), "demo.either[1]"),
        (dict(mode="y"), "demo.steps"),  # a rule between fields
    ],
)
def test_the_python_api_is_checked(kwargs, field):
    assert _error(Demo, **kwargs).field == field


def test_values_are_converted_and_defaults_kept():
    d = Demo(ratio=0, steps=3, either=2)
    assert d.ratio == 0.0 and isinstance(d.ratio, float) and d.either == 2.0
    assert Demo().part is None and Demo().parts == []


@pytest.mark.parametrize(
    "table, field, words",
    [
        ({"ratoi": 0.1}, "case.demo.ratoi", "did you mean 'ratio'"),
        ({"part": {"type": "c"}}, "case.demo.part.type", "'a', 'b'"),
        ({"part": {"type": "b"}}, "case.demo.part.count", "required"),
        ({"part": {"type": "a", "count": 2}}, "case.demo.part.count", "no such key"),
        ({"parts": [{"type": "a"}, {"type": "a", "size": 0}]}, "case.demo.parts[1].size", "> 0"),
        ({"named": {"k": {"type": "a", "size": "big"}}}, "case.demo.named.k.size", "a number"),
        ({"named": []}, "case.demo.named", "a table of tables"),
        ({"mode": "y"}, "case.demo.steps", "mode 'y'"),  # check() names the file's path
    ],
)
def test_tables_are_checked_with_the_path_in_the_file(table, field, words):
    exc = _error(from_table, Demo, table, "case.demo")
    assert exc.field == field and words in str(exc), str(exc)


def test_tables_build_nested_options():
    d = from_table(
        Demo,
        {"part": {"type": "b", "count": 4}, "parts": [{"type": "a"}], "either": [1, 2]},
        "case.demo",
    )
    assert d.part == Other(type="b", count=4) and d.parts == [Inner(type="a")]
    assert d.either == [1.0, 2.0]


def test_the_declaration_describes_the_fields():
    rows = {r["key"]: r for r in describe_fields(Demo)}
    assert rows["ratio"]["allowed"] == "a number in [0, 1)" and rows["ratio"]["default"] == "0.5"
    assert rows["vec"]["unit"] == "m" and rows["vec"]["allowed"] == "a list of numbers"
    assert rows["mode"]["allowed"] == "one of 'x', 'y'"
    assert rows["part"]["allowed"] == "a table (with a type)"
