"""The built-in case files (package data): the validation cases and the examples.

``path(name)`` is the file ``NAME.toml`` here, ``load(name)`` the checked case, ``data(name)``
its parsed TOML (for the validation code, which changes a few keys before building). They ship
with the package, so ``lagfsi validate`` and ``lagfsi run NAME`` work from any folder.
"""

from __future__ import annotations

import pathlib
import tomllib
from typing import Any

from ...case import Case
from ...errors import InputError

#: The folder of the built-in case files.
CASES_DIR = pathlib.Path(__file__).resolve().parent


def names() -> list[str]:
    """The built-in case names, sorted."""
    return sorted(p.stem for p in CASES_DIR.glob("*.toml"))


def path(name: str) -> pathlib.Path:
    """The file of the built-in case ``name``; InputError naming the known ones if none."""
    p = CASES_DIR / f"{name}.toml"
    if not p.is_file():
        raise InputError("built-in case", name, f"one of {', '.join(names())}")
    return p


def data(name: str) -> dict[str, Any]:
    """The parsed TOML of the built-in case ``name``."""
    return tomllib.loads(path(name).read_text())


def load(name: str) -> Case:
    """The checked built-in case ``name``."""
    return Case.load(path(name))
