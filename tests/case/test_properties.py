"""Property-based tests (hypothesis): bad input anywhere in a case file or an API call gives an
InputError naming a field, never a traceback from inside and never a run that produces NaN."""

import copy
import math
import tomllib

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import lagfsi as lf
from lagfsi.case import Case
from lagfsi.errors import InputError, SimulationError
from lagfsi.validation.cases import CASES_DIR

BASE = tomllib.loads((CASES_DIR / "cantilever.toml").read_text())
BASE["simulation"]["steps"] = 20
BASE["output"] = {}


def _paths(node, prefix=()):
    """Every (path, value) leaf of a parsed case."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from _paths(v, prefix + (k,))
    else:
        yield prefix, node


LEAVES = [p for p, _ in _paths(BASE)]
junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.text(max_size=5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(-1, 1), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _set(d, path, value):
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is None:
        del node[path[-1]]
    else:
        node[path[-1]] = value


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(st.sampled_from(LEAVES), junk), min_size=1, max_size=3),
    st.sampled_from([None, "extra_key"]),
)
def test_mutated_case_is_refused_clearly_or_runs_finite(edits, extra):
    d = copy.deepcopy(BASE)
    for path, value in edits:
        try:
            _set(d, path, value)
        except (KeyError, IndexError, TypeError):
            pass  # an earlier edit removed or replaced this branch
    if extra:
        d["simulation"][extra] = 1
    try:
        case = Case.from_dict(d)
        model = case.build()
        sim = lf.Simulation(
            model, dt=case.spec.simulation.dt, safety=case.spec.simulation.safety, log=None
        )
        sim.run(steps=5)
    except InputError as exc:
        assert exc.field and "expected" in str(exc)
        return
    except SimulationError:
        return  # stopped with a message; the state was rolled back
    assert np.all(np.isfinite(sim.state.u)) and np.all(np.isfinite(sim.state.v))


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 5),
    st.text(max_size=2),
    st.none(),
)


@settings(max_examples=200, deadline=None)
@given(numbers, numbers, numbers)
@example(5e-324, 0.0, 1.0)  # a subnormal E: G = E / 2 underflows to 0
def test_material_is_valid_or_refused(E, nu, rho):
    try:
        m = lf.ElasticSolid(E=E, nu=nu, rho=rho)
    except InputError as exc:
        assert exc.field.split(".")[-1] in ("E", "nu", "rho")
        return
    assert m.E > 0 and -1 < m.nu < 0.5 and m.rho > 0
    assert math.isfinite(m.lam) and m.G > 0 and m.p_wave_speed() > 0


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(st.floats(-1, 1), st.just(math.nan), st.just(math.inf), st.just(0.0)),
    st.lists(st.integers(-2, 6), min_size=2, max_size=4),
    st.sampled_from(["strain", "stress", "x"]),
)
def test_builder_is_valid_or_refused(dx, counts, plane):
    try:
        b = lf.ModelBuilder(len(counts) if len(counts) in (2, 3) else 2, dx, plane=plane)
        b.add_box("b", counts, lf.STEEL)
        model = b.build()
    except InputError as exc:
        assert exc.field and "expected" in str(exc)
        return
    assert model.n == int(np.prod(counts)) and np.all(np.isfinite(model.Kinv))
