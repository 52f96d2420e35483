"""Warm starts of the refinement (issue 28): a vehicle started from a neighbouring vehicle's
solution (its states and IPOPT's multipliers, MultipleShooting.solve) converges in at most a
third of the iterations of its start from the equilibrium glide, to the same optimum.

The pair: a point-mass vehicle at Mars (the parabolic polar C_D = 0.08 + 0.5 C_L^2 of
configs/point_mass_aerodynamics/parabolic_polar.yaml, m/S = 300 kg/m^2, |C_L| <= 0.8, the
exponential atmosphere of configs/atmosphere/mars_exponential.yaml, no heating limit) and the
same vehicle 1 % heavier, on 30 nodes: the cheapest pass that is still the refinement's problem.
Then the same vehicle with a heating limit (Sutton-Graves) lowered 5 %: the neighbour's solution
violates the new limit, and IPOPT_WARM_START_INFEASIBLE gives the violated rows' slacks room.
Iterations, not times, are compared (the machine may be shared).
"""

from __future__ import annotations

import math
from unittest import mock

import numpy as np
import pytest

from aga_studio.trajectory import multiple_shooting
from aga_studio.trajectory.aga import (
    AgaModels,
    AgaScenario,
    AgaVehicle,
    aga_problem,
    glide_guess,
)
from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.smooth import SmoothTable

MU, RADIUS, INTERFACE = 4.282837e13, 3396200.0, 100000.0  # configs/planet/mars.yaml
RHO0, SCALE_HEIGHT = 0.020, 11100.0  # configs/atmosphere/mars_exponential.yaml
CD0, K, CL_MAX = 0.08, 0.5, 0.8
SCENARIO = AgaScenario(MU, RADIUS, INTERFACE, 10000.0, 23312.4, math.radians(102.0))
MIN_ALTITUDE = 15000.0
GLIDE_ALTITUDE = 35000.0
#: Sutton-Graves convective heating at Mars, q = k sqrt(rho / r_n) V^3 (W/m^2, SI; Sutton and
#: Graves 1971, CO2), nose radius 1 m
SUTTON_GRAVES_MARS = 1.9027e-4


def models(mass_per_area: float) -> AgaModels:
    h_grid = np.arange(MIN_ALTITUDE - 5000.0, INTERFACE + 5250.0, 250.0)
    cl_grid = np.linspace(0.0, CL_MAX, 40)
    altitudes = np.linspace(MIN_ALTITUDE, INTERFACE, 4)  # a cubic B-spline needs 4 nodes
    drag = np.column_stack([CD0 + K * cl_grid**2] * altitudes.size)
    vehicle = AgaVehicle(mass_per_area, 1.0, np.full(altitudes.size, math.sqrt(CD0 / K)), CL_MAX,
                         cl_grid, altitudes, drag)
    log_rho, speed = np.linspace(-30.0, 0.0, 7), np.linspace(500.0, 13000.0, 60)
    heating = SmoothTable((log_rho, speed), math.log(SUTTON_GRAVES_MARS) + 0.5 * log_rho[:, None]
                          + 3.0 * np.log(speed)[None, :])
    return AgaModels(SmoothTable((h_grid,), math.log(RHO0) - h_grid / SCALE_HEIGHT), heating,
                     vehicle)


def glide(vehicle: AgaVehicle):
    """The equilibrium glide at GLIDE_ALTITUDE, upside down (the lift the constant altitude
    needs, L = m (V^2/r - mu/r^2), and dV/dt = -D/m), integrated by Euler steps of 1 s down to
    60 % of the entry speed: the kind of start the study takes from its dynamics plugin."""
    r = RADIUS + GLIDE_ALTITUDE
    rho = RHO0 * math.exp(-GLIDE_ALTITUDE / SCALE_HEIGHT)
    speed = math.sqrt(SCENARIO.v_inf_minus_m_s**2 + 2.0 * MU / r)
    t, arc, rows = 0.0, 0.0, []
    stop = 0.6 * speed
    while speed > stop:
        lift_per_mass = speed**2 / r - MU / r**2
        cl = 2.0 * vehicle.mass_kg * lift_per_mass / (rho * speed**2 * vehicle.reference_area_m2)
        rows.append((t, arc, speed, -cl))
        speed -= lift_per_mass * (CD0 + K * cl**2) / cl
        arc += speed / r
        t += 1.0
    time, arc_rad, speeds, cls = (np.array(c) for c in zip(*rows, strict=True))
    return glide_guess(SCENARIO, vehicle, GLIDE_ALTITUDE, time, arc_rad, speeds, cls)


def transcription(mass_per_area: float, q_max_w_m2: float | None = None):
    m = models(mass_per_area)
    problem, functions = aga_problem(SCENARIO, m, q_max_w_m2, MIN_ALTITUDE)
    return MultipleShooting(problem, nodes=30, substeps=4, control_interpolation="linear",
                            control_smoothing=1e-6), m.vehicle, functions


@pytest.fixture(scope="module")
def solves():

    base, base_vehicle, _ = transcription(300.0)
    neighbour = base.solve(glide(base_vehicle))
    heavier, heavier_vehicle, _ = transcription(303.0)
    from_glide = heavier.solve(glide(heavier_vehicle))
    warm = heavier.solve(neighbour)
    return neighbour, from_glide, warm


@pytest.mark.slow
def test_a_neighbours_solution_converges_in_a_third_of_the_iterations(solves):
    neighbour, from_glide, warm = solves
    assert neighbour.converged and from_glide.converged and warm.converged
    assert neighbour.constraint_multipliers is not None
    # issue 28: <= 1/3 of the glide start's iterations
    assert 3 * warm.iterations <= from_glide.iterations, (warm.iterations,
                                                          from_glide.iterations)
    # the same optimum: V_s+ within 1e-6 relative (studies/refinement.yaml's tolerance of the
    # refinement columns) and the same lowest altitude (1e-6 relative); the neighbour's is not
    # the same: in an exponential atmosphere 1 % more m/S flies H ln(1.01) = 110.4 m deeper
    # (the same rho V^2 S / m), to a few m (the grid's 30 nodes)
    assert warm.objective == pytest.approx(from_glide.objective, rel=1e-6)
    lowest = [s.states[:, 0].min() for s in (neighbour, from_glide, warm)]
    assert lowest[2] == pytest.approx(lowest[1], rel=1e-6)
    assert lowest[0] - lowest[1] == pytest.approx(SCALE_HEIGHT * math.log(1.01), abs=5.0)


@pytest.fixture(scope="module")
def lower_limit(solves):
    """The 300 kg/m^2 vehicle with its heating limited to 80 % of the free pass's peak (the
    neighbour), then to 5 % less from its glide, from the neighbour's solution with every slack
    1e-9 inside its bound (before) and with IPOPT_WARM_START_INFEASIBLE (now)."""
    free = solves[0]
    _, _, functions = transcription(300.0)
    peak = max(float(functions.heating(math.log(float(functions.density(h))), v))
               for h, v in free.states[:, [0, 2]])
    limited, vehicle, _ = transcription(300.0, 0.8 * peak)
    neighbour = limited.solve(glide(vehicle))
    lower, _, _ = transcription(300.0, 0.95 * 0.8 * peak)
    from_glide = lower.solve(glide(vehicle))
    with mock.patch.dict(multiple_shooting.IPOPT_WARM_START_INFEASIBLE, clear=True):
        before = lower.solve(neighbour)
    now = lower.solve(neighbour)
    return lower, neighbour, from_glide, before, now


@pytest.mark.slow
def test_a_neighbour_with_a_higher_heating_limit_gives_its_slacks_room(lower_limit):
    lower, neighbour, from_glide, before, now = lower_limit
    assert all(s.converged for s in (neighbour, from_glide, before, now))
    # the start violates the new limit by its 5 % (scaled by the limit: 1 / 0.95 - 1)
    excess = lower.measure(lower.decision_vector(neighbour))[1]
    assert excess == pytest.approx(1.0 / 0.95 - 1.0, rel=1e-3)
    # measured on 30 nodes: 9 iterations with the room, 11 without, 25 from the glide; on the
    # Mars refinement (benchmarks/bench_trajectory.py, 100 nodes) 10, 16 and 33
    assert now.iterations < before.iterations, (now.iterations, before.iterations)
    assert 2 * now.iterations <= from_glide.iterations, (now.iterations, from_glide.iterations)
    # the same optimum as the glide start's (1e-6 relative, as above), with the limit active
    assert now.objective == pytest.approx(from_glide.objective, rel=1e-6)
    assert now.max_path_violation < 1e-6
    assert now.objective > neighbour.objective  # a lower limit costs V_s+ (objective: -V_s+)
