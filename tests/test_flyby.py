"""Patched-conic gravity assist against the paper's Table 3 and the reference notes."""

import numpy as np
import pytest

from aga_studio.physics.flyby import gravity_assist, half_deflection_rad, heliocentric_speed_m_s

MU_MARS = 4.282837e13  # m^3/s^2, docs/derivations.md §2
R_MARS = 3396.2e3  # m, equatorial radius
V_P = 23312.4  # m/s, derived from the paper's V_s- (docs/derivations.md §2)
ALPHA = np.radians(102.0)


def test_gravity_assist_reproduces_table3_ga_column():
    result = gravity_assist(10000.0, ALPHA, V_P, R_MARS + 100e3, MU_MARS)
    # Armellin et al., Table 3 "GA": V_s- 23 378, V_s+ 25 454 m/s, bending 12.5 deg
    assert float(result.v_s_minus_m_s) == pytest.approx(23378.0, abs=5.0)
    assert float(result.v_s_plus_m_s) == pytest.approx(25454.0, abs=10.0)
    assert float(np.degrees(result.bending_rad)) == pytest.approx(12.5, abs=0.1)
    assert float(result.v_inf_plus_m_s) == 10000.0


@pytest.mark.parametrize(("v_inf_plus", "bending_deg", "v_s_plus_paper"), [
    (6981.8, 78.89, 29857.0), (6692.9, 75.22, 29439.0), (6321.4, 70.69, 28898.0)])
def test_outgoing_heliocentric_speed_matches_table3_aga_columns(v_inf_plus, bending_deg,
                                                                v_s_plus_paper):
    # docs/derivations.md §2: the law of cosines with alpha - delta reproduces Table 3 to 4 m/s.
    # NOT INDEPENDENT: V_P was derived from the same paper's V_s- (Table 2); the independent
    # checks are the analytic hyperbola tests below
    v_s_plus = heliocentric_speed_m_s(V_P, v_inf_plus, ALPHA - np.radians(bending_deg))
    assert float(v_s_plus) == pytest.approx(v_s_plus_paper, abs=4.0)


def test_half_deflection_is_the_analytic_hyperbola():
    # e = 1 + r_p v^2 / mu; a parabola-like slow flyby bends by almost 180 deg
    r_p, v = 3.5e6, 1.0
    e = 1 + r_p * v**2 / MU_MARS
    assert float(half_deflection_rad(v, r_p, MU_MARS)) == pytest.approx(np.arcsin(1 / e), rel=1e-15)
    assert float(np.degrees(2 * half_deflection_rad(v, r_p, MU_MARS))) > 179.9


def test_vectorized_over_periapsis():
    altitudes = np.array([50e3, 100e3, 200e3])
    result = gravity_assist(10000.0, ALPHA, V_P, R_MARS + altitudes, MU_MARS)
    assert result.bending_rad.shape == (3,)
    assert np.all(np.diff(result.bending_rad) < 0)  # a higher periapsis bends less
