"""Added mass by shape (octolib.core.fluid): the potential-flow formulas against their known
limits and tabulated values."""

from __future__ import annotations

import numpy as np
import pytest

from octolib.core import fluid
from octolib.core.fluid import WATER


def _vol(a, b, c):
    return 4 / 3 * np.pi * a * b * c


def test_ellipsoid_of_equal_axes_is_the_sphere():
    r = 0.035
    e = fluid.added_mass_ellipsoid((r, r, r), WATER)
    s = fluid.added_mass_sphere(r, WATER)
    assert np.allclose(e.translation_kg, 0.5 * WATER.density * _vol(r, r, r), rtol=1e-6)
    assert np.allclose(e.translation_kg, s.translation_kg, rtol=1e-6)
    assert e.rotation_kg_m2 == (0.0, 0.0, 0.0) and s.rotation_kg_m2 == (0.0, 0.0, 0.0)


def test_prolate_spheroid_matches_lambs_table():
    # Lamb's k1 (axial) and k2 (transverse) for a prolate spheroid of axis ratio 2: 0.210, 0.704
    e = fluid.added_mass_ellipsoid((0.01, 0.01, 0.02), WATER)
    m = WATER.density * _vol(0.01, 0.01, 0.02)
    assert e.translation_kg[2] / m == pytest.approx(0.210, abs=0.002)
    assert e.translation_kg[0] / m == pytest.approx(0.704, abs=0.002)
    # Lamb's k' (rotation about a transverse axis) for ratio 2: 0.240, of the body's own
    # moment of inertia about that axis, V rho (a^2 + c^2) / 5
    i_body = m * (0.01**2 + 0.02**2) / 5
    assert e.rotation_kg_m2[0] / i_body == pytest.approx(0.240, abs=0.003)
    assert e.rotation_kg_m2[2] == 0.0


def test_slender_and_flat_limits():
    # a long prolate spheroid: transverse coefficient -> 1, axial -> 0
    e = fluid.added_mass_ellipsoid((0.001, 0.001, 0.1), WATER)
    m = WATER.density * _vol(0.001, 0.001, 0.1)
    assert e.translation_kg[0] / m == pytest.approx(1.0, abs=0.01)
    assert e.translation_kg[2] / m < 0.01
    # a thin circular disc broadside: 8/3 rho a^3 (Lamb art. 108); edgewise about nothing
    a = 0.05
    d = fluid.added_mass_ellipsoid((a, a, a * 1e-3), WATER)
    assert d.translation_kg[2] == pytest.approx(8 / 3 * WATER.density * a**3, rel=0.01)
    assert d.translation_kg[0] < 0.01 * d.translation_kg[2]


def test_slender_segment_by_strips():
    s = fluid.added_mass_slender_segment(0.01, 0.015, WATER)
    m = WATER.density * np.pi * 0.01**2 * 0.015
    assert s.translation_kg == pytest.approx((m, m, 0.0))
    assert s.rotation_kg_m2 == pytest.approx((m * 0.015**2 / 12, m * 0.015**2 / 12, 0.0))


def test_a_flat_box_has_more_added_mass_broadside():
    b = fluid.added_mass_box((0.035, 0.05, 0.007), WATER)
    # broadside (z) most, then across the short edge (x), least along the long edge (y)
    assert b.translation_kg[2] > 3 * b.translation_kg[0] > 3 * b.translation_kg[1]
    assert b.scaled(2.0).translation_kg[2] == pytest.approx(2 * b.translation_kg[2])


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError, match="semi-axes"):
        fluid.added_mass_ellipsoid((0.01, 0.0, 0.01), WATER)
    with pytest.raises(ValueError, match="radius"):
        fluid.added_mass_sphere(-1.0, WATER)
