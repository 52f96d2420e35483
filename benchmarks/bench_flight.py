"""Benchmark of the forward flight (aga_studio.physics.flight, issue 23 item 1).

One guided Mars AGA pass of ~560 s at 1 Hz (V_inf 10 km/s, a 20 t, 50 m^2 vehicle of the
paper's class through the Mars-GRAM average profile) under a cheap guidance, a PD altitude hold
at 38 km and a pull-up at 430 s (a few flops per call, as a tracking law costs): the median wall
time per pass of the compiled propagator (RK4, 10 substeps per cycle; target <= 50 ms on one
core), against scipy.integrate.solve_ivp (RK45, rtol 1e-8, events for exit and impact) flying
the same equations (point_mass_rates in numpy) under the same guidance with the same
zero-order hold, cycle by cycle, in the same process; the ratio, and how far apart the two
passes end (V_inf+). Prints the CPU model and the load average; one BLAS thread.

Then the guided pass with the `tracking` guidance (aga_studio.builtin.guidance, issue 23 item 2)
around a plan: the same vehicle as the refinement's casadi model (AgaFunctions: the Mars-GRAM
profile, the parabolic polar), the plan that model's flight under the altitude hold above, the pass
flown from an entry 0.05 deg steeper (so the feedback works) with the flown C_D the onboard
model's tables (as the flight study flies a refined vehicle): the median wall time
per pass (target <= 50 ms at 1 Hz on one core), and once the reset (the plan at the cycles and
its LQR gains); the altitude-hold pass above (as many cycles, a few flops of guidance) is its
baseline; the open-loop replay of the same plan from the same entry shows what the feedback buys.

Then the same pass flown by `predictor_corrector` (issue 23 item 2; target <= 1 s at 1 Hz on
one core), which needs no plan and predicts the rest of the pass three or four times per cycle
(three for its step, one more to test a step it takes), and one of its predictions compiled
against the same loop interpreted.

    python benchmarks/bench_flight.py [--strict] [--repeats N]

--strict exits with status 1 if the target is missed.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import threadpoolctl
from machine import print_machine
from scipy.integrate import solve_ivp

from aga_studio.builtin.atmosphere import BUILTIN_DATA_DIR, read_profile_csv
from aga_studio.physics.flight import (
    DensityTable,
    FlightPlanet,
    FlightVehicle,
    fly,
    hyperbolic_entry_state,
)
from aga_studio.physics.point_mass import point_mass_rates

TARGET_S = 50e-3
PREDICTOR_TARGET_S = 1.0
MU, RADIUS = 4.282837e13, 3396.2e3  # Mars (Konopliv et al. 2011; IAU WGCCRE 2018)
INTERFACE_M, HOLD_ALTITUDE_M, PULL_UP_S = 125e3, 38e3, 430.0
VEHICLE = FlightVehicle(20000.0, 50.0, lambda cl: 1.39 * cl * cl + 0.02, cl_max=1.0,
                        nose_radius_m=0.2, heating_coefficient=1.9027e-4)
PLANET = FlightPlanet(MU, RADIUS)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def altitude_hold(t, x, sensed):
    """Lift for the circular-orbit deficit plus a PD term on altitude (gains: ~25 s period),
    with a model density (an exponential fit near 40 km); C_L clipped to the vehicle's limit."""
    if t >= PULL_UP_S:
        return 0.6, 0.0
    radius, speed, gamma = x[0], x[3], x[4]
    altitude = radius - RADIUS
    dynamic = (0.5 * 2.357e-4 * math.exp(-(altitude - 40e3) / 8500.0) * speed * speed
               * VEHICLE.reference_area_m2 / VEHICLE.mass_kg)
    lift = (-(speed * speed / radius - MU / radius**2)
            - 1.17e-3 * (altitude - HOLD_ALTITUDE_M) - 0.0333 * speed * math.sin(gamma))
    return max(-1.0, min(1.0, lift / dynamic)), 0.0


def compiled_pass(entry, atmosphere):
    return fly(entry, altitude_hold, planet=PLANET, vehicle=VEHICLE, atmosphere=atmosphere,
               interface_altitude_m=INTERFACE_M, rate_hz=1.0, substeps=10)


def solve_ivp_pass(entry, atmosphere):
    """The same pass with solve_ivp between guidance cycles (the naive baseline): returns the
    exit time and V_inf+."""
    area_per_mass = VEHICLE.reference_area_m2 / VEHICLE.mass_kg
    x, t = np.asarray(entry, dtype=float), 0.0
    sensed = (0.0, 0.0)
    scale = np.array([1e6, 1.0, 1.0, 1e3, 1.0, 1.0])

    def exit_event(t, x, *args):
        return x[0] - (RADIUS + INTERFACE_M)
    exit_event.terminal, exit_event.direction = True, 1

    def impact_event(t, x, *args):
        return x[0] - RADIUS
    impact_event.terminal, impact_event.direction = True, -1

    def rates(t, x, cl, cd, bank):
        rho = float(atmosphere.density(x[0] - RADIUS))
        dynamic = 0.5 * rho * x[3] ** 2 * area_per_mass
        return point_mass_rates(*x, dynamic * cl, dynamic * cd, bank, MU)

    while t < 3000.0:
        cl, bank = altitude_hold(t, x, sensed)
        cd = VEHICLE.drag_polar(abs(cl))
        solution = solve_ivp(rates, (t, t + 1.0), x, method="RK45", rtol=1e-8,
                             atol=1e-8 * scale, args=(cl, cd, bank),
                             events=(exit_event, impact_event))
        x, t = solution.y[:, -1], float(solution.t[-1])
        rho = float(atmosphere.density(x[0] - RADIUS))
        dynamic = 0.5 * rho * x[3] ** 2 * area_per_mass
        sensed = (dynamic * cd, dynamic * cl)
        if solution.status == 1:
            break
    return t, math.sqrt(max(x[3] ** 2 - 2 * MU / x[0], 0.0))


def main(argv=None) -> int:
    print_machine()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strict", action="store_true", help="exit 1 if the target is missed")
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args(argv)
    threadpoolctl.threadpool_limits(1)
    print(f"CPU: {cpu_model()} ({os.cpu_count()} cores); load average before: "
          f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    profile = read_profile_csv(BUILTIN_DATA_DIR / "mars_gram_average_profile.csv")
    atmosphere = DensityTable(profile["altitude_m"], profile["density_kg_m3"])
    entry = hyperbolic_entry_state(10000.0, PLANET, INTERFACE_M,
                                   periapsis_radius_m=RADIUS + HOLD_ALTITUDE_M)

    compiled_pass(entry, atmosphere)  # warm-up (the compiled kernel is loaded from its cache)
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        result = compiled_pass(entry, atmosphere)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    ok = median <= TARGET_S
    print(f"compiled pass: {result.outcome} after {result.time_s[-1]:.1f} s "
          f"({result.time_s.size - 1} guidance cycles, min altitude "
          f"{result.min_altitude_m / 1e3:.1f} km, V_inf+ {result.v_inf_plus_m_s:.2f} m/s); "
          f"median {median * 1e3:.2f} ms, max {max(times) * 1e3:.2f} ms over {args.repeats}  "
          f"target <= {TARGET_S * 1e3:g} ms  {'ok' if ok else 'MISSED'}")

    baseline_times = []
    for _ in range(3):
        start = time.perf_counter()
        t_exit, v_inf = solve_ivp_pass(entry, atmosphere)
        baseline_times.append(time.perf_counter() - start)
    baseline = statistics.median(baseline_times)
    print(f"solve_ivp (RK45, rtol 1e-8) pass, same guidance and hold: exit after {t_exit:.1f} s, "
          f"V_inf+ {v_inf:.2f} m/s; median {baseline * 1e3:.1f} ms over 3; the compiled "
          f"propagator is {baseline / median:.0f}x faster; V_inf+ differs by "
          f"{abs(v_inf - result.v_inf_plus_m_s):.2e} m/s, exit time by "
          f"{abs(t_exit - result.time_s[-1]):.2e} s")
    tracked_ok = tracking_benchmark(args.repeats, profile)
    predicted_ok = predictor_corrector_benchmark(max(3, args.repeats // 5), profile)
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    ok = ok and tracked_ok and predicted_ok
    if not ok:
        return 1 if args.strict else 0
    print("target met")
    return 0


def tracking_setup(profile):
    """(entry, plan flight, guidance setup, flown vehicle, atmosphere) of the tracking
    benchmark: the plan is the altitude-hold pass above flown by the vehicle as the
    refinement's casadi model sees it (AgaFunctions through the Mars-GRAM profile)."""
    from aga_studio.contracts import GuidanceSetup
    from aga_studio.trajectory.aga import AgaFunctions, AgaModels, AgaScenario, AgaVehicle
    from aga_studio.trajectory.ocp import TrajectorySolution
    from aga_studio.trajectory.smooth import SmoothTable
    from aga_studio.trajectory.tracking import PassModel

    altitude = np.asarray(profile["altitude_m"], dtype=float)
    density = np.asarray(profile["density_kg_m3"], dtype=float)
    log_density = SmoothTable((altitude,), np.log(density))
    cl_grid = np.linspace(0.0, 1.0, 40)
    altitudes = np.linspace(0.0, INTERFACE_M, 5)
    aga_vehicle = AgaVehicle(20000.0, 50.0, np.full(5, math.sqrt(0.02 / 1.39)), 1.0, cl_grid,
                             altitudes, np.column_stack([0.02 + 1.39 * cl_grid**2] * 5))
    heating = SmoothTable((np.linspace(-30.0, 0.0, 6), np.linspace(500.0, 13000.0, 6)),
                          np.zeros((6, 6)))
    scenario = AgaScenario(MU, RADIUS, INTERFACE_M, 10000.0, 24000.0, math.radians(102.0))
    functions = AgaFunctions(scenario, AgaModels(log_density, heating, aga_vehicle))
    cl_star = float(aga_vehicle.cl_star[0])
    model = PassModel.of(functions, aga_vehicle, (-8.0, 8.0), INTERFACE_M + 10e3)
    vehicle = FlightVehicle(20000.0, 50.0,
                            lambda abs_cl, h: model.drag_coefficient(abs_cl / cl_star, h),
                            cl_max=1.0, drag_depends_on_altitude=True)
    atmosphere = DensityTable(altitude, density)
    entry = hyperbolic_entry_state(10000.0, PLANET, INTERFACE_M,
                                   periapsis_radius_m=RADIUS + HOLD_ALTITUDE_M)
    plan_flight = fly(entry, altitude_hold, planet=PLANET, vehicle=vehicle,
                      atmosphere=atmosphere, interface_altitude_m=INTERFACE_M)
    states = np.column_stack([plan_flight.state[:, 0] - RADIUS, plan_flight.state[:, 1],
                              plan_flight.state[:, 3], plan_flight.state[:, 4]])
    plan = TrajectorySolution("aga", "flown", "constant", plan_flight.time_s, states,
                              (plan_flight.lift_coefficient / cl_star)[:, None],
                              float(plan_flight.time_s[-1]), 0.0, True, "", 0, 0.0, 0.0, 0.0)
    steeper = hyperbolic_entry_state(10000.0, PLANET, INTERFACE_M,
                                     flight_path_angle_rad=entry[4] - math.radians(0.05))
    setup = GuidanceSetup(plan, model.cl_star, 1.0, 1.0, RADIUS, model=model)
    return steeper, plan_flight, setup, vehicle, atmosphere


def tracking_benchmark(repeats: int, profile) -> bool:
    from aga_studio.registry import plugin_class

    entry, plan_flight, setup, vehicle, atmosphere = tracking_setup(profile)
    tracking_class = plugin_class("guidance", "tracking")
    tracking = tracking_class(tracking_class.Params())
    start = time.perf_counter()
    tracking.reset(setup)
    reset_s = time.perf_counter() - start
    open_class = plugin_class("guidance", "open_loop")
    replay = open_class(open_class.Params())
    replay.reset(setup)

    def one_pass(guidance):
        return fly(entry, guidance.command, planet=PLANET, vehicle=vehicle, atmosphere=atmosphere,
                   interface_altitude_m=INTERFACE_M, rate_hz=1.0, substeps=10)

    medians, results = {}, {}
    for name, guidance in (("tracking", tracking), ("open_loop", replay)):
        one_pass(guidance)  # warm-up
        times = []
        for _ in range(repeats):
            guidance.reset(setup)  # the gains are kept for the same plan: a Monte Carlo's reset
            start = time.perf_counter()
            results[name] = one_pass(guidance)
            times.append(time.perf_counter() - start)
        medians[name] = statistics.median(times)
    ok = medians["tracking"] <= TARGET_S
    guided, replayed = results["tracking"], results["open_loop"]
    print(f"tracking pass (0.05 deg steeper than the plan): {guided.outcome} after "
          f"{guided.time_s[-1]:.1f} s ({guided.time_s.size - 1} cycles), V_inf+ "
          f"{guided.v_inf_plus_m_s:.1f} m/s (plan {plan_flight.v_inf_plus_m_s:.1f}); median "
          f"{medians['tracking'] * 1e3:.2f} ms over {repeats}  target <= {TARGET_S * 1e3:g} ms  "
          f"{'ok' if ok else 'MISSED'}; reset (plan at the cycles, LQR gains) {reset_s * 1e3:.0f}"
          f" ms once per plan")
    print(f"open-loop replay of the same plan and entry, same propagator and vehicle: "
          f"{replayed.outcome} after {replayed.time_s[-1]:.1f} s ({replayed.time_s.size - 1} "
          f"cycles), V_inf+ {replayed.v_inf_plus_m_s:.1f} m/s; median "
          f"{medians['open_loop'] * 1e3:.2f} ms")
    return ok


def predictor_corrector_benchmark(repeats: int, profile) -> bool:
    """The pass of the tracking benchmark flown by `predictor_corrector` (no plan: it predicts
    the rest of the pass every cycle), with a Sutton-Graves heating onboard (VEHICLE's k and
    nose radius) limited to 90 % of the altitude-hold pass's peak; the median wall time per pass
    (target <= PREDICTOR_TARGET_S), the reset (the onboard tables) once per model, and one
    prediction of the compiled kernel against the same prediction loop run by the Python
    interpreter (its inner calls still compiled) in the same process."""
    import dataclasses

    from aga_studio.registry import plugin_class
    from aga_studio.trajectory import predictor_corrector as pc
    from aga_studio.trajectory.aga import AgaScenario

    entry, plan_flight, setup, vehicle, atmosphere = tracking_setup(profile)
    k, nose = VEHICLE.heating_coefficient, VEHICLE.nose_radius_m

    def heat_rate_w_m2(density, speed):
        return k * np.sqrt(np.asarray(density) / nose) * np.asarray(speed) ** 3

    hold_peak = float(np.max(heat_rate_w_m2(plan_flight.density_kg_m3, plan_flight.state[:, 3])))
    setup = dataclasses.replace(
        setup, scenario=AgaScenario(MU, RADIUS, INTERFACE_M, 10000.0, 24000.0,
                                    math.radians(102.0)),
        heat_rate_w_m2=heat_rate_w_m2, heat_rate_limit_w_m2=0.9 * hold_peak)
    guidance_class = plugin_class("guidance", "predictor_corrector")
    guidance = guidance_class(guidance_class.Params())
    start = time.perf_counter()
    guidance.reset(setup)
    reset_s = time.perf_counter() - start

    def one_pass():
        return fly(entry, guidance.command, planet=PLANET, vehicle=vehicle,
                   atmosphere=atmosphere, interface_altitude_m=INTERFACE_M, rate_hz=1.0,
                   substeps=10)

    one_pass()  # warm-up
    times, cpu_times = [], []
    for _ in range(repeats):
        guidance.reset(setup)  # the tables are kept for the same model: a Monte Carlo's reset
        start, cpu_start = time.perf_counter(), time.process_time()
        result = one_pass()
        times.append(time.perf_counter() - start)
        cpu_times.append(time.process_time() - cpu_start)
    median, cpu_median = statistics.median(times), statistics.median(cpu_times)
    # the target is for one core: on the shared machine the wall time also counts the waits for
    # a core, so the process's CPU time (one thread) is what is compared
    ok = cpu_median <= PREDICTOR_TARGET_S
    peak = float(np.max(heat_rate_w_m2(result.density_kg_m3, result.state[:, 3])))
    print(f"predictor_corrector pass (0.05 deg steeper than the altitude hold's entry): "
          f"{result.outcome} after {result.time_s[-1]:.1f} s ({result.time_s.size - 1} cycles, "
          f"3-4 predictions each), V_inf+ {result.v_inf_plus_m_s:.1f} m/s, peak heating "
          f"{peak / setup.heat_rate_limit_w_m2:.3f} x the limit; median CPU time "
          f"{cpu_median * 1e3:.0f} ms (wall {median * 1e3:.0f} ms) over {repeats}  target <= "
          f"{PREDICTOR_TARGET_S * 1e3:g} ms CPU  "
          f"{'ok' if ok else 'MISSED'}; reset (the onboard tables) {reset_s * 1e3:.0f} ms once "
          f"per model")

    # one prediction from the entry with the profile of the pass's first cycle
    guidance.reset(setup)
    fly(entry, guidance.command, planet=PLANET, vehicle=vehicle, atmosphere=atmosphere,
        interface_altitude_m=INTERFACE_M, time_limit_s=1.0)
    predictor, start_profile = guidance._predictor, guidance.profile
    assert predictor is not None
    state = np.array([entry[0], entry[1], entry[3], entry[4]])
    results = np.zeros((1, 7))
    arguments = (state, 0.0, np.array([start_profile]), predictor.constants, predictor.log_rho,
                 predictor.cl_star, predictor.drag, predictor.log_q, results)
    compiled_s = min(_timed(pc._predict_compiled, arguments) for _ in range(5))
    pc._predict_compiled.py_func(*arguments)  # warm-up: the inner calls' dispatch
    interpreted_s = _timed(pc._predict_compiled.py_func, arguments)
    print(f"one prediction from the entry ({results[0, 6]:.0f} s to the predicted exit, "
          f"{pc.PREDICTION_STEP_S:g} s RK4 steps, the command held over each): compiled "
          f"{compiled_s * 1e3:.2f} ms, the same loop interpreted {interpreted_s * 1e3:.0f} ms "
          f"({interpreted_s / compiled_s:.0f}x)")
    return ok


def _timed(function, arguments) -> float:
    start = time.perf_counter()
    function(*arguments)
    return time.perf_counter() - start


if __name__ == "__main__":
    sys.exit(main())
