"""The design problem, declared once: the geometry's design variables followed by the flight
variables (the equilibrium-glide altitude), with units, built from the configured geometry.

The paper's problem (section IV) is the power-law waverider's (l, w, theta, delta, m, n, r_n) and
h; a body read from a mesh file has no shape variables, so its design vector is h alone. Every
study that evaluates designs (mars_design, mars_pareto, mars_table2, the API) takes its names,
bounds and design points from here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError

from aga_studio.contracts import AtmosphereModel, GeometryModel, Planet
from aga_studio.store import unit_of

#: flight variables of every design, after the geometry's
FLIGHT_VARIABLES = ("altitude_m",)


@dataclass(frozen=True)
class DesignProblem:
    """Names (and units) of the design vector, and how a design point becomes a geometry."""

    geometry: GeometryModel  # as configured: the values of its non-design parameters
    geometry_variables: tuple[str, ...]

    @classmethod
    def of(cls, geometry: GeometryModel) -> DesignProblem:
        fields = type(geometry).Params.model_fields
        missing = [name for name in geometry.design_variables if name not in fields]
        if missing:
            raise TypeError(f"{type(geometry).__name__}.design_variables names "
                            f"{', '.join(missing)}, which are not fields of its Params")
        return cls(geometry, tuple(geometry.design_variables))

    @property
    def variables(self) -> tuple[str, ...]:
        return (*self.geometry_variables, *FLIGHT_VARIABLES)

    def units(self) -> dict[str, str]:
        """The unit of each variable, as its name states it (aga_studio.store.unit_of)."""
        return {name: unit_of(name) for name in self.variables}

    def bounds(self, bounds: Mapping[str, Sequence[float]], key: str = "bounds"
               ) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) in the order of the design vector; ValueError naming the key unless
        bounds names exactly the variables, each with finite lower < upper."""
        missing = [name for name in self.variables if name not in bounds]
        extra = [name for name in bounds if name not in self.variables]
        if missing or extra:
            raise ValueError(f"{key}: must name exactly the design variables "
                             f"{', '.join(self.variables)} (missing {missing}, unknown {extra})")
        for name in self.variables:
            low, high = bounds[name]
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f"{key}.{name}: [{low}, {high}] must be finite with lower < "
                                 "upper")
        lower = np.array([float(bounds[name][0]) for name in self.variables])
        upper = np.array([float(bounds[name][1]) for name in self.variables])
        return lower, upper

    def point(self, x: Sequence[float]) -> dict[str, float]:
        """The design of a vector in the order of `variables`."""
        return dict(zip(self.variables, map(float, x), strict=True))

    def complete(self, values: Mapping[str, Any], key: str = "design") -> dict[str, float]:
        """A full design from a partial one: geometry variables not given keep the configured
        geometry's values; the flight variables are required. ValueError naming the key."""
        unknown = [name for name in values if name not in self.variables]
        if unknown:
            raise ValueError(f"{key}.{unknown[0]}: not a design variable of geometry "
                             f"{type(self.geometry).__name__} (design variables: "
                             f"{', '.join(self.variables)})")
        missing = [name for name in FLIGHT_VARIABLES if name not in values]
        if missing:
            raise ValueError(f"{key}.{missing[0]}: required key is missing")
        design = {}
        for name in self.variables:
            value = values.get(name, getattr(self.geometry.params, name, None))
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{key}.{name}: expected a number, found {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"{key}.{name}: expected a finite number, found {value!r}")
            design[name] = float(value)
        return design

    def shape_model(self, design: Mapping[str, float]) -> GeometryModel:
        """The geometry of a design point; DesignOutOfDomain if the geometry's Params refuse it."""
        try:
            return self.geometry.with_design(
                **{name: float(design[name]) for name in self.geometry_variables})
        except ValidationError as error:
            raise DesignOutOfDomain.from_validation(error) from None


class DesignOutOfDomain(ValueError):
    """A design variable outside its geometry's domain: the reason names the field and value;
    the violation is 1 + the relative distance to the nearest limit (as the waverider's)."""

    def __init__(self, reason: str, violation: float):
        super().__init__(reason)
        self.violation = violation

    @classmethod
    def from_validation(cls, error: ValidationError) -> DesignOutOfDomain:
        reasons, violation = [], 0.0
        for item in error.errors():
            name = ".".join(str(part) for part in item["loc"])
            value = item.get("input")
            reasons.append(f"{name} = {value!r}: {item['msg']}")
            violation += 1.0 + _distance_to_limit(value, item.get("ctx") or {})
        return cls("; ".join(reasons), violation)


def _distance_to_limit(value: Any, context: Mapping[str, Any]) -> float:
    limits = [float(context[k]) for k in ("gt", "ge", "lt", "le") if k in context]
    if not limits or isinstance(value, bool) or not isinstance(value, int | float):
        return 0.0
    limit = limits[0]
    if not math.isfinite(value):
        return 1.0e6
    return abs(float(value) - limit) / max(abs(limit), 1.0)


def check_altitudes(atmosphere: AtmosphereModel, planet: Planet, low_m: float, high_m: float,
                    key: str) -> None:
    """ValueError naming `key` unless [low_m, high_m] lies inside the atmosphere (up to the
    planet's interface altitude) and the atmosphere model serves it with finite states."""
    top = float(planet.atmosphere_interface_altitude_m)
    if not (0.0 <= low_m <= high_m <= top):
        raise ValueError(f"{key}: altitudes {low_m:g}..{high_m:g} m are outside the atmosphere "
                         f"of {planet.name} (0..{top:g} m, planet.atmosphere_interface_"
                         "altitude_m)")
    try:
        state = atmosphere.state(np.array([low_m, high_m]))
    except ValueError as error:
        raise ValueError(f"{key}: {' '.join(str(error).split())}") from None
    for name in ("density_kg_m3", "temperature_k", "pressure_pa"):
        values = np.asarray(getattr(state, name), dtype=float)
        if not np.all(np.isfinite(values) & (values > 0)):
            raise ValueError(f"{key}: the atmosphere model gives {name} = {values.tolist()} at "
                             f"{low_m:g}..{high_m:g} m; it cannot serve these altitudes")
