"""The coupled evaluation of one design: the function the optimizer calls tens of thousands of
times (paper section IV).

    design (l, w, theta, delta, m, n, r_n, h)
      -> geometry (mesh, volume) -> mass = volume x vehicle density
      -> flight condition at h: rho(h), T(h), V0 = sqrt(V_inf^2 + 2 mu / (R + h))
      -> gas tables of the nearest altitude node (built once per study, cached on disk)
      -> polar over the angle grid -> (L/D)_max and the Eq. 14 drag polar
      -> equilibrium glide -> V_s+, bending
      -> stagnation heating (convective + radiative) and wall temperature at (rho(h), V0)

The altitude is a design variable, so CEA cannot run per design: an AltitudeTableGrid holds the
tables at altitude nodes. A design uses the node nearest to its altitude for the shock and
expansion tables, which depend little on density, and scales the friction coefficients to its own
Reynolds number (C_f ~ Re^-1/2, Eq. 6), which is where the altitude acts most on L/D (paper
section III). tests/test_evaluation.py measures the resulting (L/D)_max error against tables built
at the design's own altitude.

Infeasible designs (shape, or lift not attainable) are rows with a reason and a violation, never
exceptions.
"""

from __future__ import annotations

import math
import multiprocessing
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
import threadpoolctl
from scipy.interpolate import PchipInterpolator

from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    DynamicsModel,
    GasModel,
    GeometryModel,
    HeatingModel,
    Material,
)
from aga_studio.lifecycle import exit_with_parent
from aga_studio.physics.aerodynamics import fit_drag_polar, max_lift_to_drag
from aga_studio.physics.flyby import periapsis_speed_m_s
from aga_studio.physics.gas.tables import FlowTables
from aga_studio.physics.mesh import LEADING_EDGE

#: the design vector of the paper, in order
DESIGN_VARIABLES = ("length_m", "width_m", "theta_deg", "delta_deg", "m", "n", "nose_radius_m",
                    "altitude_m")
GEOMETRY_VARIABLES = DESIGN_VARIABLES[:-1]
RESULT_COLUMNS = ("v_s_plus_m_s", "bending_deg", "atmospheric_bending_deg", "v_inf_plus_m_s",
                  "time_in_atmosphere_s", "cl_required_max", "l_over_d_max", "polar_p1",
                  "polar_p2", "polar_p3",
                  "alpha_l_over_d_max_deg", "q_stag_w_cm2", "q_conv_w_cm2", "q_rad_w_cm2",
                  "wall_temp_k", "wall_temp_margin_k", "q_leading_edge_max_w_cm2",
                  "wall_temp_leading_edge_k", "q_centerline_w_cm2", "wall_temp_centerline_k",
                  "alpha_entry_deg", "mass_kg", "volume_m3",
                  "reference_area_m2", "feasible", "infeasible_reason", "violation")


@dataclass(frozen=True)
class Scenario:
    """The flyby: planet, incoming hyperbola, and the vehicle's density."""

    mu_m3_s2: float
    planet_radius_m: float
    v_inf_minus_m_s: float
    approach_angle_deg: float
    planet_speed_m_s: float
    vehicle_density_kg_m3: float

    def entry_speed_m_s(self, altitude_m: float) -> float:
        return float(periapsis_speed_m_s(self.v_inf_minus_m_s, self.planet_radius_m + altitude_m,
                                         self.mu_m3_s2))


class AltitudeTableGrid:
    """Gas tables at altitude nodes, each at its own entry speed V0(h)."""

    def __init__(self, altitudes_m: Sequence[float], tables: Sequence[FlowTables]):
        self.altitudes_m = np.asarray(altitudes_m, dtype=float)
        self.tables = list(tables)
        if self.altitudes_m.size != len(self.tables) or self.altitudes_m.size == 0:
            raise ValueError("one table set per altitude node")
        if np.any(np.diff(self.altitudes_m) <= 0):
            raise ValueError("altitude nodes must increase")

    @classmethod
    def build(cls, gas: GasModel, atmosphere: AtmosphereModel, scenario: Scenario,
              altitude_min_m: float, altitude_max_m: float, step_m: float, cache_dir,
              progress: Callable[[int, int], None] | None = None) -> AltitudeTableGrid:
        count = max(0, int(math.ceil((altitude_max_m - altitude_min_m) / step_m - 1e-9)))
        nodes = np.linspace(altitude_min_m, altitude_max_m, count + 1)
        tables = []
        for index, h in enumerate(nodes):
            state = atmosphere.state(np.array([h]))
            tables.append(gas.tables(scenario.entry_speed_m_s(h), float(state.density_kg_m3[0]),
                                     float(state.temperature_k[0]),
                                     atmosphere.composition_mole_fraction, cache_dir))
            if progress is not None:
                progress(index + 1, len(nodes))
        return cls(nodes, tables)

    def nearest(self, altitude_m: float) -> FlowTables:
        low, high = self.altitudes_m[0], self.altitudes_m[-1]
        if not low - 1e-6 <= altitude_m <= high + 1e-6:
            raise ValueError(f"altitude {altitude_m} m is outside the table grid {low}..{high} m")
        return self.tables[int(np.argmin(np.abs(self.altitudes_m - altitude_m)))]


def _infeasible_row(design: Mapping[str, float], reason: str, violation: float,
                    **known) -> dict:
    row = {name: float(design[name]) for name in DESIGN_VARIABLES}
    row.update({column: math.nan for column in RESULT_COLUMNS})
    row.update(known, feasible=False, infeasible_reason=reason, violation=float(violation))
    return row


class DesignEvaluator:
    """Evaluates designs (mappings with DESIGN_VARIABLES) into result rows; picklable, so that
    worker processes get one copy each."""

    def __init__(self, *, geometry_cls: type[GeometryModel], geometry_options: Mapping,
                 aerodynamics: AerodynamicsModel, heating: HeatingModel,
                 dynamics: DynamicsModel, atmosphere: AtmosphereModel, material: Material,
                 scenario: Scenario, grid: AltitudeTableGrid, alpha_deg: Sequence[float],
                 viscosity_exponent: float = 0.75):
        self.geometry_cls = geometry_cls
        self.geometry_options = dict(geometry_options)  # non-design geometry params (resolution)
        self.aerodynamics = aerodynamics
        self.heating = heating
        self.dynamics = dynamics
        self.atmosphere = atmosphere
        self.material = material
        self.scenario = scenario
        self.grid = grid
        self.alpha_rad = np.radians(np.asarray(alpha_deg, dtype=float))
        self.viscosity_exponent = viscosity_exponent

    def polar(self, shape, altitude_m: float, density_kg_m3: float, temperature_k: float,
              speed_m_s: float):
        """Coefficients on the nearest node's tables, friction scaled to this Reynolds number."""
        tables = self.grid.nearest(altitude_m)
        coefficients = self.aerodynamics.polar(shape.mesh, tables, self.alpha_rad,
                                               reference_area_m2=shape.reference_area_m2)
        node = tables.freestream
        mu = node.mu * (temperature_k / node.t) ** self.viscosity_exponent
        scale = math.sqrt((node.rho * node.velocity / node.mu) / (density_kg_m3 * speed_m_s / mu))
        cl = coefficients.cl_pressure + scale * coefficients.cl_friction
        cd = coefficients.cd_pressure + scale * coefficients.cd_friction
        return cl, cd

    def evaluate(self, design: Mapping[str, float], with_history: bool = False):
        """One design -> (row, glide history or None)."""
        try:
            params = {**self.geometry_options, **{k: float(design[k]) for k in GEOMETRY_VARIABLES}}
            shape = self.geometry_cls(self.geometry_cls.Params(**params)).build()
        except ValueError as error:  # out of the geometry's domain (pydantic or physics)
            return _infeasible_row(design, f"invalid geometry: {error}".splitlines()[0], 1e6), None
        if not shape.feasible:
            return _infeasible_row(design, shape.infeasible_reason, shape.violation), None
        h = float(design["altitude_m"])
        state = self.atmosphere.state(np.array([h]))
        rho, temperature = float(state.density_kg_m3[0]), float(state.temperature_k[0])
        speed = self.scenario.entry_speed_m_s(h)
        mass = shape.volume_m3 * self.scenario.vehicle_density_kg_m3
        known = {"mass_kg": mass, "volume_m3": shape.volume_m3,
                 "reference_area_m2": shape.reference_area_m2}

        cl, cd = self.polar(shape, h, rho, temperature, speed)
        best = max_lift_to_drag(self.alpha_rad, cl / cd)
        # C_D(C_L) for the glide: a monotone cubic through the computed points (C_L grows with
        # alpha over the grid), so that it is exact at the points and follows the polar's
        # curvature between them; the Eq. 14 quadratic is kept for the reports
        lifting = cl >= 0.0
        fit = fit_drag_polar(cl[lifting], cd[lifting])
        if np.all(np.diff(cl) > 0):
            drag_polar = PchipInterpolator(cl, cd, extrapolate=True)
        else:  # C_L not monotone in alpha: C_D(C_L) is no function of the points; use Eq. 14
            drag_polar = fit.cd
        stagnation = self.heating.stagnation(rho, speed, float(design["nose_radius_m"]),
                                             self.material)
        known.update(polar_p1=fit.p1, polar_p2=fit.p2, polar_p3=fit.p3,
                     l_over_d_max=best.l_over_d, alpha_l_over_d_max_deg=math.degrees(
            best.alpha_rad), q_stag_w_cm2=float(stagnation.q_total_w_cm2),
            q_conv_w_cm2=float(stagnation.q_conv_w_cm2),
            q_rad_w_cm2=float(stagnation.q_rad_w_cm2),
            wall_temp_k=float(stagnation.wall_temperature_k),
            wall_temp_margin_k=float(stagnation.margin_k))

        def heating_along(density, speed_m_s):
            return self.heating.stagnation(density, speed_m_s, float(design["nose_radius_m"]),
                                           self.material).q_total_w_cm2

        glide = self.dynamics.fly(
            drag_polar=drag_polar, cl_max=float(np.max(cl)), mass_kg=mass,
            reference_area_m2=shape.reference_area_m2, altitude_m=h, density_kg_m3=rho,
            mu_m3_s2=self.scenario.mu_m3_s2, planet_radius_m=self.scenario.planet_radius_m,
            v_inf_minus_m_s=self.scenario.v_inf_minus_m_s,
            planet_speed_m_s=self.scenario.planet_speed_m_s,
            approach_angle_rad=math.radians(self.scenario.approach_angle_deg),
            heating=heating_along if with_history else None)
        if not glide.feasible:
            return _infeasible_row(design, glide.infeasible_reason, glide.violation,
                                   cl_required_max=glide.cl_required_max, **known), None
        known.update(self.region_heating(shape, design, rho, speed, cl, glide.cl_required_max))
        row = {name: float(design[name]) for name in DESIGN_VARIABLES}
        row.update(known, v_s_plus_m_s=glide.v_s_plus_m_s, bending_deg=glide.bending_deg,
                   atmospheric_bending_deg=glide.atmospheric_bending_deg,
                   v_inf_plus_m_s=glide.v_inf_plus_m_s,
                   time_in_atmosphere_s=glide.time_in_atmosphere_s,
                   cl_required_max=glide.cl_required_max, feasible=True, infeasible_reason="",
                   violation=0.0)
        return row, glide.history if with_history else None

    def region_heating(self, shape, design, rho: float, speed: float, cl: np.ndarray,
                       cl_entry: float) -> dict:
        """Leading-edge (Eqs. 8-10) and ventral-centerline (Eq. 10) heating at entry.

        The angle of attack is the one that gives the entry C_L; the leading edge is taken over
        its panels (sweep from the mesh, x their streamwise distance from the nose); the
        centerline value is at mid-length with the local incidence theta + alpha."""
        alpha = float(np.interp(cl_entry, cl, self.alpha_rad))
        mesh = shape.mesh
        edge = mesh.region == LEADING_EDGE
        x_edge = np.maximum(mesh.centroids[edge, 0], 1e-3)
        edge_heat = self.heating.leading_edge(rho, speed, float(design["nose_radius_m"]),
                                              np.radians(mesh.sweep_deg[edge]), x_edge, alpha,
                                              self.material)
        hottest = int(np.argmax(edge_heat.q_total_w_cm2))
        x_mid = 0.5 * float(design["length_m"])
        incidence = math.radians(float(design["theta_deg"])) + alpha
        center = self.heating.centerline(rho, speed, x_mid, incidence, self.material)
        return {"alpha_entry_deg": math.degrees(alpha),
                "q_leading_edge_max_w_cm2": float(edge_heat.q_total_w_cm2[hottest]),
                "wall_temp_leading_edge_k": float(edge_heat.wall_temperature_k[hottest]),
                "q_centerline_w_cm2": float(center.q_total_w_cm2),
                "wall_temp_centerline_k": float(center.wall_temperature_k)}

    def evaluate_many(self, designs: Sequence[Mapping[str, float]], workers: int = 1,
                      progress: Callable[[int], None] | None = None) -> list[dict]:
        """Rows for many designs, in order; `workers` > 1 uses that many processes."""
        if workers <= 1 or len(designs) < 2:
            rows = []
            for design in designs:
                rows.append(self.evaluate(design)[0])
                if progress is not None:
                    progress(1)
            return rows
        context = multiprocessing.get_context("fork")
        chunk = max(1, len(designs) // (8 * workers))
        with ProcessPoolExecutor(workers, mp_context=context, initializer=_set_worker,
                                 initargs=(self, os.getpid())) as pool:
            rows = []
            for row in pool.map(_evaluate_in_worker, designs, chunksize=chunk):
                rows.append(row)
                if progress is not None:
                    progress(1)
            return rows


_WORKER_EVALUATOR: DesignEvaluator | None = None


def _set_worker(evaluator: DesignEvaluator, parent_pid: int) -> None:
    global _WORKER_EVALUATOR
    exit_with_parent(parent_pid)  # a killed run must not leave workers holding its pipes
    _WORKER_EVALUATOR = evaluator
    # one BLAS thread per worker: the workers already fill the cores
    threadpoolctl.threadpool_limits(1)


def _evaluate_in_worker(design: Mapping[str, float]) -> dict:
    return _WORKER_EVALUATOR.evaluate(design)[0]
