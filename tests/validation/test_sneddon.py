"""Sneddon's pressurised crack loaded by SPH water (lagfsi.validation.sneddon) and its
finite-element reference (lagfsi.validation.slot_fe), docs/validation.md §14."""

import numpy as np
import pytest

from lagfsi.validation.slot_fe import slot_opening
from lagfsi.validation.sneddon import sneddon

E, NU, P, A = 72e9, 0.22, 1e6, 0.01


def sneddon_w(x):
    return 4 * (1 - NU**2) * P / E * np.sqrt(A * A - np.asarray(x) ** 2)


def test_the_finite_elements_give_sneddons_opening_for_a_slit_in_a_wide_plate():
    x = np.array([0.0, 0.5 * A])
    w = slot_opening(x, 0.0, 20 * A, 20 * A, A, 0.0, P, E, NU, A / 40)
    assert w == pytest.approx(sneddon_w(x), rel=0.01)
    # a plate 10 a wide opens more, and a slot of height 0.3 a more again (the case's effects)
    narrow = slot_opening(x[:1], 0.0, 5 * A, 5 * A, A, 0.0, P, E, NU, A / 40)[0]
    slot = slot_opening(x[:1], 0.15 * A, 5 * A, 5 * A, A, 0.15 * A, P, E, NU, A / 40)[0]
    assert sneddon_w(0.0) * 1.02 < narrow < slot


def test_water_in_a_slot_opens_it_as_elasticity_says_and_sets_the_growth_pressure(tmp_path):
    # coarse: 5 particles per a, a plate 8 a wide, a looser rest test (1.0 % and -4.9 % measured;
    # pumped -4.9 %)
    res = sneddon(str(tmp_path), per_a=5, width_a=8, tol=2e-3)
    q = res.quantities
    assert res.parameters["converged"] and res.parameters["bonds_broken"] == 0
    assert q["opening_mid.fe"].rel_error < 0.03
    assert q["growth_pressure"].rel_error < 0.10
    # pumped: the first bond breaks at the pressure the linear criterion gives (-4.9 % both)
    assert q["growth_pressure.pumped"].rel_error < 0.10
    assert q["growth_pressure.pumped"].value == pytest.approx(q["growth_pressure"].value, rel=0.02)
    assert q["face_load_over_p"].value == pytest.approx(1.0, abs=0.1)
    assert (tmp_path / "sneddon.png").exists()
