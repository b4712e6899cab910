"""Sizes from the tables alone: `lagfsi info` describes a huge case without building it, a run
that cannot fit in memory is refused before anything is built, the counts are fill()'s, and
info refuses the time step that a run refuses."""

from __future__ import annotations

import copy
import time

import pytest
from click.testing import CliRunner

from lagfsi.case import Case
from lagfsi.cli import main
from lagfsi.core import Annulus, Disk, fill
from lagfsi.errors import InputError
from lagfsi.run import run_case
from lagfsi.run.estimate import MAX_EXACT_CELLS, case_size, count_particles
from lagfsi.validation.cases import CASES_DIR
from lagfsi.validation.cases import data as builtin_case_dict


def huge_block() -> dict:
    """A 3-D steel block of 64 million particles (it used to die in a MemoryError)."""
    d = copy.deepcopy(builtin_case_dict("tension"))
    d["bodies"][0]["shape"]["counts"] = [400, 400, 400]
    return d


def test_info_describes_a_huge_case_without_building_it():
    t0 = time.perf_counter()
    res = CliRunner().invoke(main, ["info", str(CASES_DIR / "tension.toml")])
    assert res.exit_code == 0, res.output
    case = Case.from_dict(huge_block())
    from lagfsi.run import describe_case

    text = describe_case(case)
    assert time.perf_counter() - t0 < 10
    assert "64,000,000 particles" in text and "without building" in text
    assert "GiB" in text and "stable dt" in text


def test_a_case_that_cannot_fit_in_memory_is_refused_before_building(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(InputError) as exc:
        run_case(Case.from_dict(huge_block()), str(tmp_path), quiet=True)
    assert time.perf_counter() - t0 < 10
    assert exc.value.field == "case" and "fits in memory" in str(exc.value)
    assert "64,000,000" in str(exc.value) and "GiB" in str(exc.value)


@pytest.mark.parametrize("shape", [Disk((0.0, 0.0), 1.0), Annulus((0.3, -0.2), 0.5, 1.0)])
def test_sampled_counts_are_within_a_fraction_of_a_percent(shape):
    dx = 2.0 / 2400  # 5.8 million bounding-box cells: above the exact limit
    assert (2.0 / dx) ** 2 > MAX_EXACT_CELLS
    exact = fill(shape, dx).shape[0]
    assert abs(count_particles(shape, dx) - exact) / exact < 2e-3


def test_exact_counts_of_every_built_in_case():
    from lagfsi.validation import cases

    for name in cases.names():
        case = cases.load(name)
        size = case_size(case)
        if case.physics == "solid":
            assert size.counts == {"solid": case.build().n}, name
        elif case.physics == "fluid":
            m = case.build()
            assert size.counts == {"fluid": m.n_fluid, "wall": m.n_wall}, name


def test_info_refuses_the_time_step_that_a_run_refuses():
    d = copy.deepcopy(builtin_case_dict("cantilever"))
    d["simulation"]["dt"] = 1e-5  # 15x the stable step
    case = Case.from_dict(d)
    from lagfsi.run import describe_case

    with pytest.raises(InputError, match="dt"):
        describe_case(case)
    with pytest.raises(InputError, match="dt"):
        case.simulation(log=None)
