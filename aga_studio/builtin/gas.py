"""Gas plugins: NASA CEA chemical equilibrium and a calorically perfect gas.

Both turn one flight condition into FlowTables (aga_studio.physics.gas.tables), cached in memory
and on disk by a hash of the gas model's parameters and the condition.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import Field

from aga_studio.contracts import GasModel, PluginParams
from aga_studio.physics.atmosphere import specific_gas_constant_j_kg_k
from aga_studio.physics.gas.perfect_gas import PerfectGas
from aga_studio.physics.gas.tables import FlowTables, TableCondition, load_or_build

if TYPE_CHECKING:  # CEA and scipy: imported when an equilibrium model is built
    from aga_studio.physics.gas.equilibrium import CEAEquilibriumGas


def _composition_key(composition: Mapping[str, float]) -> tuple[tuple[str, float], ...]:
    return tuple(sorted((species, round(float(x), 12)) for species, x in composition.items()))


class CEAParams(PluginParams):
    ions: bool = Field(True, description="include ionized species (needed above ~8 km/s)")
    ion_fallback_max_t_k: float = Field(
        4000.0, gt=0, description="where CEA's ionized solve fails, accept the ion-free one "
        "if its post-shock temperature is below this")


class CEAEquilibriumPlugin(GasModel):
    """NASA CEA (PyPI `cea`) equilibrium normal/oblique shocks, stagnation and expansions."""

    Params = CEAParams
    params: CEAParams
    summary = "NASA CEA chemical equilibrium (ions on by default), as the paper uses"

    def __init__(self, params: CEAParams):
        super().__init__(params)
        self._models: dict[tuple, CEAEquilibriumGas] = {}

    def model(self, composition: Mapping[str, float]) -> CEAEquilibriumGas:
        key = _composition_key(composition)
        if key not in self._models:
            from aga_studio.physics.gas.equilibrium import CEAEquilibriumGas

            self._models[key] = CEAEquilibriumGas(
                dict(composition), ions=self.params.ions,
                ion_fallback_max_t=self.params.ion_fallback_max_t_k)
        return self._models[key]

    def tables(self, speed_m_s, density_kg_m3, temperature_k, composition_mole_fraction,
               cache_dir: Path | None = None) -> FlowTables:
        condition = TableCondition(float(speed_m_s), float(density_kg_m3), float(temperature_k))
        return load_or_build(self.model(composition_mole_fraction), condition, cache_dir)


class PerfectGasParams(PluginParams):
    gamma: float = Field(1.29, gt=1.0, le=5.0 / 3.0, description="ratio of specific heats")
    gas_constant_j_kg_k: float | None = Field(
        None, gt=0, description="R; null takes the atmosphere mixture's")
    viscosity_law: Literal["sutherland", "power"] = "sutherland"


class PerfectGasPlugin(GasModel):
    """Calorically perfect gas: exact theta-beta-M, Rankine-Hugoniot, Rayleigh pitot, P-M."""

    Params = PerfectGasParams
    params: PerfectGasParams
    summary = "calorically perfect gas (gamma, R): exact oblique and normal shocks"

    def model(self, composition: Mapping[str, float]) -> PerfectGas:
        r = self.params.gas_constant_j_kg_k or specific_gas_constant_j_kg_k(composition)
        return PerfectGas(gamma=self.params.gamma, gas_constant=r,
                          viscosity_law=self.params.viscosity_law)

    def tables(self, speed_m_s, density_kg_m3, temperature_k, composition_mole_fraction,
               cache_dir: Path | None = None) -> FlowTables:
        condition = TableCondition(float(speed_m_s), float(density_kg_m3), float(temperature_k))
        return load_or_build(self.model(composition_mole_fraction), condition, cache_dir)
