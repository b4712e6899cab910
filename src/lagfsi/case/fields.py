"""Initial fields given in a case file: an arithmetic expression of the position, or values at
points in a CSV file, evaluated at the particles.

An expression (e.g. ``"sin(2*pi*x)*cos(2*pi*y)"``) may use the coordinates ``x``, ``y``, ``z``
[m] (and the time ``t`` [s] where a field may change in time, as an inflow's), numbers, ``pi`` and ``e``, the operators ``+ - * / ** %`` and the functions in
:data:`FUNCTIONS`; nothing else is evaluated (the expression is parsed, checked node by node
and then computed with NumPy), so a case file cannot run code. A CSV file holds one point per
row, ``x, y[, z]`` then the field's components; values are interpolated linearly between the
points (SciPy's Delaunay interpolation) and taken from the nearest point outside their hull.
"""

from __future__ import annotations

import ast
import pathlib

import numpy as np

from ..errors import InputError

#: The functions an expression may call.
FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log,
    "sqrt": np.sqrt, "abs": np.abs, "tanh": np.tanh, "sinh": np.sinh, "cosh": np.cosh,
    "arctan2": np.arctan2, "minimum": np.minimum, "maximum": np.maximum,
}  # fmt: skip
CONSTANTS = {"pi": np.pi, "e": np.e}
_OPERATORS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.USub, ast.UAdd)


def _check(node: ast.AST, names: set[str], field: str, text: str) -> None:
    def refuse(what: str):
        raise InputError(field, text, f"an expression of {', '.join(sorted(names))} with numbers, "
                         f"+ - * / ** %, pi, e and {', '.join(FUNCTIONS)} ({what})")  # fmt: skip

    for n in ast.walk(node):
        if isinstance(n, ast.Expression | ast.Load) or isinstance(n, _OPERATORS):
            continue
        if isinstance(n, ast.BinOp | ast.UnaryOp):
            continue
        if isinstance(n, ast.Constant):
            if not isinstance(n.value, int | float) or isinstance(n.value, bool):
                refuse(f"the constant {n.value!r}")
            continue
        if isinstance(n, ast.Name):
            if n.id not in names and n.id not in CONSTANTS and n.id not in FUNCTIONS:
                refuse(f"the name {n.id!r}")
            continue
        if isinstance(n, ast.Call):
            if not (isinstance(n.func, ast.Name) and n.func.id in FUNCTIONS) or n.keywords:
                refuse("a call of something else")
            continue
        refuse(f"not {type(n).__name__}")


class Expression:
    """An arithmetic expression (module docstring) parsed and checked once, for evaluating
    often (an inflow's velocity, every step): ``Expression(text, field, timed)(points, t)``.
    InputError naming ``field`` if it is not such an expression."""

    def __init__(self, text: str, field: str, timed: bool = False) -> None:
        self.text, self.field, self.timed = str(text), field, timed
        names = {"x", "y", "z"} | ({"t"} if timed else set())
        try:
            tree = ast.parse(self.text, mode="eval")
        except SyntaxError as exc:
            raise InputError(field, text, f"an arithmetic expression ({exc.msg})") from None
        _check(tree, names, field, text)
        self.code = compile(tree, field, "eval")

    def __call__(self, points: np.ndarray, t: float | None = None) -> np.ndarray:
        """(n,) values at ``points`` (n, dim) [m] (and time ``t`` [s]); InputError if any is
        not finite."""
        dim = points.shape[1]
        env = {**FUNCTIONS, **CONSTANTS, "__builtins__": {}}
        for a, name in enumerate(("x", "y", "z")):
            env[name] = points[:, a] if a < dim else np.zeros(points.shape[0])
        if self.timed:
            env["t"] = float(t)
        with np.errstate(all="ignore"):
            out = np.broadcast_to(np.asarray(eval(self.code, env), float),
                                  (points.shape[0],)).copy()  # fmt: skip
        if not np.all(np.isfinite(out)):
            bad = int(np.flatnonzero(~np.isfinite(out))[0])
            when = f", t = {t:g} s" if self.timed else ""
            raise InputError(self.field, self.text,
                             f"finite values (not at {points[bad].tolist()} m{when})")  # fmt: skip
        return out


def evaluate(text: str, points: np.ndarray, field: str, t: float | None = None) -> np.ndarray:
    """The expression ``text`` at ``points`` (n, dim) [m] (and, if given, the time ``t`` [s]):
    (n,) values. InputError naming ``field`` if it is not such an expression or gives
    non-finite values."""
    return Expression(text, field, t is not None)(points, t)


def read_field_csv(path: pathlib.Path, dim: int, components: int, field: str) -> tuple:
    """(points (m, dim), values (m, components)) of a CSV file of rows x, y[, z], values."""
    try:
        data = np.loadtxt(path, delimiter=",", ndmin=2, comments="#")
    except (OSError, ValueError) as exc:
        raise InputError(field, str(path), f"a CSV file of numbers ({exc})") from None
    if data.shape[1] != dim + components or data.shape[0] < 1 or not np.all(np.isfinite(data)):
        raise InputError(field, str(path), f"finite rows of {dim} coordinates [m] and "
                         f"{components} values")  # fmt: skip
    return data[:, :dim], data[:, dim:]


def interpolate(points: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``values`` (m, k) given at ``points`` (m, dim), at ``at`` (n, dim): linear inside the
    points' hull, the nearest point's outside (module docstring)."""
    from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator
    from scipy.spatial import QhullError

    nearest = NearestNDInterpolator(points, values)(at)
    if points.shape[0] <= points.shape[1]:
        return nearest
    try:
        linear = LinearNDInterpolator(points, values)(at)
    except QhullError:  # a degenerate point set (all on a line): the nearest point's values
        return nearest
    return np.where(np.isnan(linear), nearest, linear)
