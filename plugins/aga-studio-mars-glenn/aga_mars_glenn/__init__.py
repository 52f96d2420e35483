"""NASA Glenn's curve fit of the Mars atmosphere as an aga-studio atmosphere plugin."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from aga_studio.contracts import AtmosphereState, Composition, MixtureAtmosphere, PluginParams

#: altitude (m) where the fit switches from its lower to its upper temperature line
LAYER_BOUNDARY_M = 7000.0


def glenn_temperature_k(altitude_m):
    h = np.asarray(altitude_m, dtype=float)
    celsius = np.where(h < LAYER_BOUNDARY_M, -31.0 - 0.000998 * h, -23.4 - 0.00222 * h)
    return celsius + 273.15


def glenn_pressure_pa(altitude_m):
    return 699.0 * np.exp(-0.00009 * np.asarray(altitude_m, dtype=float))


class MarsGlennParams(PluginParams):
    max_altitude_m: float = Field(80000.0, gt=0, le=100000.0,
                                  description="highest altitude the fit is used at")
    composition_mole_fraction: Composition


class MarsGlennAtmosphere(MixtureAtmosphere):
    Params = MarsGlennParams
    summary = "NASA Glenn curve fit of the Mars atmosphere (T and p fits, rho = p / R T)"

    def state(self, altitude_m) -> AtmosphereState:
        h = np.asarray(altitude_m, dtype=float)
        if np.any((h < 0) | (h > self.params.max_altitude_m)):
            raise ValueError(f"altitude outside 0..{self.params.max_altitude_m} m of the Glenn fit")
        temperature = glenn_temperature_k(h)
        pressure = glenn_pressure_pa(h)
        return AtmosphereState(pressure / (self.gas_constant_j_kg_k * temperature), pressure,
                               temperature)
