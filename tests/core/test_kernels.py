import numpy as np
import pytest
from scipy import integrate

from lagfsi.core.kernels import CUBIC_SPLINE, WENDLAND_C2, kernel_dwdr, kernel_w


@pytest.mark.parametrize("kind", [CUBIC_SPLINE, WENDLAND_C2])
@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_integrates_to_one(kind, dim):
    h = 0.37
    shell = (lambda r: 2 * np.pi * r) if dim == 2 else (lambda r: 4 * np.pi * r * r)
    total = integrate.quad(lambda r: kernel_w(kind, r, h, dim) * shell(r), 0, 2 * h, points=[h])[0]
    assert total == pytest.approx(1.0, rel=1e-10)


@pytest.mark.parametrize("kind", [CUBIC_SPLINE, WENDLAND_C2])
def test_derivative_matches_finite_difference(kind):
    for r in (0.1, 0.5, 0.99, 1.01, 1.5, 1.9):
        e = 1e-6
        fd = (kernel_w(kind, r + e, 1.0, 3) - kernel_w(kind, r - e, 1.0, 3)) / (2 * e)
        assert kernel_dwdr(kind, r, 1.0, 3) == pytest.approx(fd, rel=1e-6, abs=1e-9)
    assert kernel_w(kind, 2.0, 1.0, 2) == 0.0 and kernel_dwdr(kind, 2.5, 1.0, 2) == 0.0
