"""Atmosphere models: consistency p = rho R T, hydrostatics, the shipped profile, range errors."""

from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from aga_studio import load_plugin
from aga_studio.errors import UserInputError
from aga_studio.physics.atmosphere import specific_gas_constant_j_kg_k

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
MARS = {"CO2": 0.953, "N2": 0.027, "Ar": 0.016}


def _config(group: str, name: str) -> dict:
    return OmegaConf.to_container(OmegaConf.load(CONFIGS / group / f"{name}.yaml"))


def _atmosphere(name: str):
    params = _config("atmosphere", name)
    params.pop("defaults", None)
    return load_plugin("atmosphere", params.pop("plugin"), **params)


def test_mars_gas_constant():
    # M = 43.34 g/mol for 95.3/2.7/1.6 % CO2/N2/Ar (normalized): R = 8.314462618 / M
    assert specific_gas_constant_j_kg_k(MARS) == pytest.approx(191.09, abs=0.01)


@pytest.mark.parametrize(("atmosphere", "planet"), [
    ("mars_paper_fit", "mars"), ("mars_exponential", "mars"), ("venus_exponential", "venus"),
    ("earth_exponential", "earth")])
def test_shipped_exponential_atmospheres_are_hydrostatic(atmosphere, planet):
    model = _atmosphere(atmosphere)
    body = _config("planet", planet)
    g0 = body["mu_m3_s2"] / body["radius_m"] ** 2
    h = np.linspace(0.0, 20e3, 201)
    state = model.state(h)
    np.testing.assert_allclose(state.pressure_pa, state.density_kg_m3 *
                               model.gas_constant_j_kg_k * state.temperature_k, rtol=1e-12)
    # dp/dh = -rho g at the surface, by a central difference over +-1 m, within 0.1 % (the
    # shipped temperatures T = g0 H / R are rounded to 0.01 K)
    p_minus, p_plus = model.state(np.array([-1.0, 1.0])).pressure_pa
    assert (p_plus - p_minus) / 2.0 == pytest.approx(-state.density_kg_m3[0] * g0, rel=1e-3)


def test_paper_fit_density_at_30_km():
    # docs/derivations.md §4: rho = 6.84e-3 exp(-h / 10.77 km)
    state = _atmosphere("mars_paper_fit").state(np.array([30e3]))
    assert state.density_kg_m3[0] == pytest.approx(6.84e-3 * np.exp(-30 / 10.77), rel=1e-12)


def test_gram_profile_reproduces_its_table_and_is_consistent():
    model = _atmosphere("mars_gram_average")
    # rows of the shipped Mars-GRAM average profile (AMAT mars-gram-avg.dat subset)
    h = np.array([0.0, 30e3, 40e3])
    state = model.state(h)
    np.testing.assert_allclose(state.density_kg_m3, [1.319e-2, 7.659e-4, 2.357e-4], rtol=1e-9)
    np.testing.assert_allclose(state.temperature_k, [227.5, 154.3, 137.7], rtol=1e-9)
    # pressure follows from p = rho R T; GRAM's own pressure column agrees within 2 %
    np.testing.assert_allclose(state.pressure_pa, [5.669e2, 2.234e1, 6.136], rtol=0.02)
    # about 2x denser than the paper fit at 30 km (docs/derivations.md §4)
    ratio = state.density_kg_m3[1] / (6.84e-3 * np.exp(-30 / 10.77))
    assert 1.8 < ratio < 2.3


def test_gram_profile_between_rows_is_log_linear():
    model = _atmosphere("mars_gram_average")
    mid = model.state(np.array([30.5e3])).density_kg_m3[0]
    assert mid == pytest.approx(np.sqrt(7.659e-4 * 6.792e-4), rel=1e-9)


def test_out_of_range_altitude_is_an_error():
    with pytest.raises(ValueError, match="outside the profile's range"):
        _atmosphere("mars_gram_average").state(np.array([130e3]))


def test_bad_profile_file_names_file_and_line(tmp_path):
    bad = tmp_path / "profile.csv"
    bad.write_text("altitude_m,temperature_k,pressure_pa,density_kg_m3\n0,200,600,0.01\n"
                   "1000,abc,500,0.009\n")
    with pytest.raises(UserInputError, match=r"profile.csv:3: temperature_k is 'abc'"):
        load_plugin("atmosphere", "tabulated", profile_csv=str(bad), composition_mole_fraction=MARS)


def test_composition_must_sum_to_one():
    with pytest.raises(UserInputError, match="sum to 1"):
        load_plugin("atmosphere", "exponential", surface_density_kg_m3=0.02, scale_height_m=1e4,
                    temperature_k=200.0, composition_mole_fraction={"CO2": 0.5})
