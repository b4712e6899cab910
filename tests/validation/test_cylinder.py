"""The cylinder-flow validations (lagfsi.validation.cylinder) and the open-channel Poiseuille
case: their set-up at other resolutions and the Strouhal number's frequency estimate."""

import numpy as np
import pytest

from lagfsi.validation.channel import parabola
from lagfsi.validation.cylinder import cylinder_case, peak_frequency


def test_the_peak_frequency_is_the_spectral_peak_of_a_noisy_sine():
    rng = np.random.default_rng(1)
    t = np.arange(5.0, 8.0, 0.01)
    cl = 0.8 * np.sin(2 * np.pi * 3.07 * t + 0.4) + 0.02 + 0.2 * rng.standard_normal(t.size)
    assert peak_frequency(t, cl) == pytest.approx(3.07, rel=0.005)


@pytest.mark.parametrize("dx", [0.01, 0.005])
def test_the_cylinder_case_scales_its_buffers_with_dx(dx):
    model = cylinder_case(dx, u_m=1.5, c0=20.0).build()
    inflow, outflow = model.open_boundaries
    assert inflow.layers == outflow.layers == 5  # 2h + skin h / 2 = 4.25 dx -> 5 layers
    assert inflow.plane == 0.0 and outflow.plane == 2.2
    v = inflow.prescribed_velocity(np.array([[-dx, 0.205]]), 3.0)
    assert v[0, 0] == pytest.approx(1.5 * 4 * 0.205 * (0.41 - 0.205) / 0.41**2)  # peak 1.5
    # the channel's walls start half a spacing outside its faces, at every dx
    for name, face, out in (("bottom", 0.0, -1.0), ("top", 0.41, 1.0)):
        w = model.wall_x[model.wall_of == model.wall_names.index(name), 1]
        assert np.abs(w - face).min() == pytest.approx(0.5 * dx, rel=1e-9)
        assert np.all(out * (w - face) > 0)
    # no fluid inside the cylinder's wall, and the wall is there
    cyl = model.wall_x[model.wall_of == model.wall_names.index("cylinder")]
    assert np.all(np.hypot(cyl[:, 0] - 0.2, cyl[:, 1] - 0.2) <= 0.05)
    assert not np.any(np.hypot(model.x_init[:, 0] - 0.2, model.x_init[:, 1] - 0.2) < 0.05)


def test_the_open_channel_reference_is_the_parabola_of_mean_u():
    y = np.linspace(0.0, 0.1, 100001)
    assert np.trapezoid(parabola(y), y) / 0.1 == pytest.approx(0.05, rel=1e-9)
    assert parabola(0.05) == pytest.approx(1.5 * 0.05)


@pytest.mark.slow
def test_the_open_channel_meets_its_targets():
    from lagfsi.validation import CASES

    res = CASES["poiseuille_open"]()
    for name, q in res.quantities.items():
        assert q.passed is not False, f"{name}: {q.value} vs {q.reference} ({q.note})"


@pytest.mark.slow
def test_schaefer_turek_2d1_drag_within_3_percent():
    from lagfsi.validation import CASES

    q = CASES["cylinder"]().quantities["C_D"]
    assert q.passed, f"C_D = {q.value} vs {q.reference}"
