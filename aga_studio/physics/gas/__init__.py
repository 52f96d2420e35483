"""Gas models for hypersonic surface pressures: calorically perfect gas and NASA CEA equilibrium.

Both models offer the same methods (SI units, angles in rad):
    freestream(V, rho1, T1) -> Freestream
    normal_shock(V, rho1, T1) -> NormalShockState
    stagnation(V, rho1, T1) -> StagnationState;  cp_max(V, rho1, T1) -> float
    detachment(V, rho1, T1) -> (theta_max, beta_max)
    oblique_shock(V, rho1, T1, deflection) -> ObliqueShockResult
    oblique_shock_table(V, rho1, T1, deflection) -> ObliqueShockResult (fast, for tables)
    expansion(V, rho1, T1, expansion_angle) -> ExpansionResult
    cache_params() -> dict (JSON-able; identifies the model in table cache keys)
tables.build_tables / tables.load_or_build tabulate them once per flight condition.
"""

from importlib import import_module

# name -> submodule; imported on first use, so that a user of the tables or of the perfect gas
# does not pay for CEA and scipy (the equilibrium model's imports, ~0.5 s)
_WHERE = {
    "MARS_COMPOSITION": "equilibrium", "CEAConvergenceError": "equilibrium",
    "CEAEquilibriumGas": "equilibrium",
    "ExpansionResult": "perfect_gas", "Freestream": "perfect_gas",
    "NormalShockState": "perfect_gas", "ObliqueShockResult": "perfect_gas",
    "PerfectGas": "perfect_gas", "StagnationState": "perfect_gas",
    "FlowTables": "tables", "TableCondition": "tables", "build_tables": "tables",
    "load_or_build": "tables",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
