"""A dam break on a brittle gate (lagfsi.validation.gate_brittle, docs/validation.md §16):
the twin cases, the brittle gate's criterion; the whole comparison in the slow tier."""

import pytest

from lagfsi.validation.gate_brittle import gate_brittle, twin_cases


def test_the_twin_is_the_brittle_gate_without_its_fracture_energy():
    brittle, twin = twin_cases()
    assert brittle.spec.materials["rubber"].fracture_energy == 200.0
    assert twin.spec.materials["rubber"].fracture_energy is None
    b, t = brittle.data, twin.data
    assert {k: v for k, v in b.items() if k != "materials"} == {
        k: v for k, v in t.items() if k != "materials"
    }


def test_the_brittle_gate_breaks_below_the_twins_largest_stretch():
    # the criterion's s0 for G_c = 200 J/m^2 at this dx and solid: about 0.039, under the 0.055
    # that the unbreakable gate reaches (docs/validation.md §16)
    sim = twin_cases()[0].build(log=None)
    s0 = float(sim.solid.model.critical_stretch.min())
    assert 0.03 < s0 < 0.05


@pytest.mark.slow
def test_the_brittle_gate_follows_its_twin_until_it_breaks_where_and_when_the_twin_says():
    res = gate_brittle()
    for name in ("tip_until_break", "first_break_time", "first_break_place"):
        assert res.quantities[name].passed, name
