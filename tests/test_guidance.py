"""The guidance plugin kind (issue 23 item 2): the contract, and open_loop flown through the
forward-flight propagator."""

import math

import numpy as np
import pytest

from aga_studio.contracts import Guidance, GuidanceSetup
from aga_studio.physics.flight import (
    DensityTable,
    FlightPlanet,
    FlightVehicle,
    fly,
    hyperbolic_entry_state,
)
from aga_studio.registry import plugin_class
from aga_studio.trajectory.ocp import TrajectorySolution

MU, RADIUS = 4.282837e13, 3396.2e3  # Mars (Konopliv et al. 2011; IAU WGCCRE 2018)
PLANET = FlightPlanet(MU, RADIUS)
VEHICLE = FlightVehicle(20000.0, 50.0, lambda cl: 1.39 * cl * cl + 0.02, cl_max=1.0)
ATMOSPHERE = DensityTable.exponential(0.0158, 9354.5, 200e3)  # a Mars fit (AMAT's values)


def cl_star(altitude_m):
    """C_L at (L/D)max of the polar above, sqrt(C_D0 / k), slightly altitude dependent here so
    that the replay has to use the flown altitude."""
    return math.sqrt(0.02 / 1.39) * (1.0 + 1e-6 * altitude_m)


def planned_pass():
    """A 'plan' in the form a refinement returns it: a flown pass (lift down, then up) sampled
    at 1 s, its controls as lambda = C_L / C_L*(h), piecewise constant."""
    entry = hyperbolic_entry_state(8000.0, PLANET, 125e3, periapsis_radius_m=RADIUS + 30e3)

    def down_then_up(t, x, sensed):
        lam = -1.5 if t < 100.0 else 3.0
        return lam * cl_star(x[0] - RADIUS), 0.0

    flown = fly(entry, down_then_up, planet=PLANET, vehicle=VEHICLE, atmosphere=ATMOSPHERE,
                interface_altitude_m=125e3)
    altitude = flown.state[:, 0] - RADIUS
    lam = flown.lift_coefficient / np.array([cl_star(h) for h in altitude])
    states = np.column_stack([altitude, flown.state[:, 1], flown.state[:, 3], flown.state[:, 4]])
    plan = TrajectorySolution("aga", "flown", "constant", flown.time_s, states, lam[:, None],
                              float(flown.time_s[-1]), 0.0, True, "", 0, 0.0, 0.0, 0.0)
    return entry, flown, plan


def open_loop(plan, cl_max=1.0):
    guidance = plugin_class("guidance", "open_loop")(plugin_class("guidance", "open_loop").Params())
    assert isinstance(guidance, Guidance)
    guidance.reset(GuidanceSetup(plan, cl_star, cl_max, 1.0, RADIUS))
    return guidance


def test_open_loop_replays_the_plan():
    # Flown from the plan's own entry, the replay reproduces the planned pass: the same C_L
    # at every cycle (lambda C_L*(h), to round-off, 1e-12) and so the same exit (1e-9).
    entry, flown, plan = planned_pass()
    replay = fly(entry, open_loop(plan).command, planet=PLANET, vehicle=VEHICLE,
                 atmosphere=ATMOSPHERE, interface_altitude_m=125e3)
    assert replay.outcome == flown.outcome == "exited"
    np.testing.assert_allclose(replay.lift_coefficient, flown.lift_coefficient, rtol=1e-12)
    np.testing.assert_allclose(replay.state[-1], flown.state[-1], rtol=1e-9)


def test_open_loop_does_not_correct_a_perturbed_entry():
    # 0.05 deg steeper: the replayed plan does nothing about it (it is open loop): the lift-down
    # phase flies ~1.9 km lower and the pass leaves ~170 m/s slower (asserted: > 100 m/s).
    entry, flown, plan = planned_pass()
    steeper = hyperbolic_entry_state(8000.0, PLANET, 125e3,
                                     flight_path_angle_rad=entry[4] - math.radians(0.05))
    replay = fly(steeper, open_loop(plan).command, planet=PLANET, vehicle=VEHICLE,
                 atmosphere=ATMOSPHERE, interface_altitude_m=125e3)
    assert replay.outcome == "exited"
    assert replay.min_altitude_m < flown.min_altitude_m - 1e3
    assert flown.v_inf_plus_m_s - replay.v_inf_plus_m_s > 100.0


def test_open_loop_clips_to_the_vehicle_limit_and_needs_a_plan():
    _, _, plan = planned_pass()
    guidance = open_loop(plan, cl_max=0.1)  # the plan's lambda 3 asks for C_L ~ 0.36
    cl, bank = guidance.command(150.0, np.array([RADIUS + 40e3, 0, 0, 7000.0, 0.0, 0.0]),
                                (0.0, 0.0))
    assert cl == 0.1 and bank == 0.0
    with pytest.raises(ValueError, match="needs a nominal pass"):
        guidance.reset(GuidanceSetup(None, cl_star, 1.0, 1.0, RADIUS))


# --- tracking: LQR feedback around a plan, on a model built the refinement's way ---

def aga_model(cl_max=1.0):
    """The exponential atmosphere and the parabolic polar above as the refinement's casadi
    model (aga_studio.trajectory.aga.AgaFunctions): what tracking linearizes."""
    from aga_studio.trajectory.aga import AgaFunctions, AgaModels, AgaScenario, AgaVehicle
    from aga_studio.trajectory.smooth import SmoothTable

    h_grid = np.arange(-5e3, 135e3, 250.0)
    log_density = SmoothTable((h_grid,), math.log(0.0158) - h_grid / 9354.5)
    cl_grid = np.linspace(0.0, cl_max, 40)
    altitudes = np.linspace(0.0, 130e3, 5)  # a cubic B-spline needs >= 4 nodes a dimension
    drag = np.column_stack([0.02 + 1.39 * cl_grid**2] * altitudes.size)
    vehicle = AgaVehicle(20000.0, 50.0, np.full(altitudes.size, math.sqrt(0.02 / 1.39)),
                         cl_max, cl_grid,
                         altitudes, drag)
    log_heating = SmoothTable((np.linspace(-30.0, 0.0, 6), np.linspace(500.0, 13000.0, 6)),
                              np.zeros((6, 6)))
    scenario = AgaScenario(MU, RADIUS, 125e3, 8000.0, 24000.0, math.radians(100.0))
    return AgaFunctions(scenario, AgaModels(log_density, log_heating, vehicle)), vehicle


def tracking_setup():
    """A plan flown through the model itself (the truth = the model: the flight's C_D is the
    onboard model's at the commanded lambda), the guidance setup, and the FlightVehicle."""
    from aga_studio.trajectory.tracking import PassModel

    functions, aga_vehicle = aga_model()
    cl_star_value = float(aga_vehicle.cl_star[0])
    model = PassModel.of(functions, aga_vehicle, (-8.0, 8.0), 135e3)
    vehicle = FlightVehicle(20000.0, 50.0,
                            lambda abs_cl, h: model.drag_coefficient(abs_cl / cl_star_value, h),
                            cl_max=1.0, drag_depends_on_altitude=True)
    entry = hyperbolic_entry_state(8000.0, PLANET, 125e3, periapsis_radius_m=RADIUS + 30e3)

    def down_then_up(t, x, sensed):
        return (-1.5 if t < 100.0 else 3.0) * cl_star_value, 0.0

    flown = fly(entry, down_then_up, planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
                interface_altitude_m=125e3)
    states = np.column_stack([flown.state[:, 0] - RADIUS, flown.state[:, 1],
                              flown.state[:, 3], flown.state[:, 4]])
    plan = TrajectorySolution("aga", "flown", "constant", flown.time_s, states,
                              (flown.lift_coefficient / cl_star_value)[:, None],
                              float(flown.time_s[-1]), 0.0, True, "", 0, 0.0, 0.0, 0.0)
    setup = GuidanceSetup(plan, model.cl_star, 1.0, 1.0, RADIUS, model=model)
    return entry, flown, setup, vehicle


def tracking(setup, **params):
    cls = plugin_class("guidance", "tracking")
    guidance = cls(cls.Params(**params))
    guidance.reset(setup)
    return guidance


def test_lqr_gains_reach_the_infinite_horizon_gain():
    # Time-invariant (A, B) over a long horizon: the recursion's first gain is the stationary
    # one of the discrete algebraic Riccati equation (scipy.linalg.solve_discrete_are, an
    # independent solver), to round-off (1e-10 relative).
    import scipy.linalg

    from aga_studio.trajectory.tracking import lqr_gains

    a = np.array([[1.05, 0.1, 0.0], [0.0, 0.98, 0.2], [0.01, 0.0, 1.0]])
    b = np.array([0.0, 0.1, 0.3])
    q, r = np.diag([1.0, 2.0, 3.0]), 0.5
    gains = lqr_gains(np.repeat(a[None], 400, 0), np.repeat(b[None], 400, 0), q, r)
    p = scipy.linalg.solve_discrete_are(a, b[:, None], q, np.array([[r]]))
    np.testing.assert_allclose(gains[0], (b @ p @ a) / (r + b @ p @ b), rtol=1e-10)


def test_density_altitude_of_an_exponential_atmosphere():
    # rho(h') = k rho(h) in rho0 exp(-h/H): h' = h - H ln k (closed form), to 1e-3 m
    from aga_studio.trajectory.tracking import PassModel, density_altitude

    model = PassModel(None, lambda h: math.log(0.0158) - h / 9354.5, lambda lam, h: 0.05,
                      1.0, (-1.0, 1.0), lambda h: 0.1)
    for ratio in (0.8, 1.0, 1.25):
        assert density_altitude(model, 40e3, ratio) == pytest.approx(
            40e3 - 9354.5 * math.log(ratio), abs=1e-3)


def test_tracking_flies_the_plan_from_its_own_entry():
    # On the plan's own entry in the plan's own atmosphere the feedback has nothing to correct
    # (the plan is the same propagator's flight, its lambda constant over each cycle): the same
    # exit speed to round-off (1e-6 m/s; measured 2e-12).
    entry, flown, setup, vehicle = tracking_setup()
    replay = fly(entry, tracking(setup).command, planet=PLANET, vehicle=vehicle,
                 atmosphere=ATMOSPHERE, interface_altitude_m=125e3)
    assert replay.outcome == "exited"
    assert replay.v_inf_plus_m_s == pytest.approx(flown.v_inf_plus_m_s, abs=1e-6)


def test_tracking_corrects_what_open_loop_does_not():
    # 0.05 deg steeper (the open-loop test above: open_loop loses > 100 m/s there): the LQR
    # feedback brings the pass back to the plan's exit speed within 2 m/s (measured 0.9 m/s;
    # open loop: -256 m/s), with gains computed from the model alone (nothing tuned to it).
    entry, flown, setup, vehicle = tracking_setup()
    steeper = hyperbolic_entry_state(8000.0, PLANET, 125e3,
                                     flight_path_angle_rad=entry[4] - math.radians(0.05))
    guided = fly(steeper, tracking(setup).command, planet=PLANET, vehicle=vehicle,
                 atmosphere=ATMOSPHERE, interface_altitude_m=125e3)
    replay = fly(steeper, open_loop(setup.nominal).command, planet=PLANET, vehicle=vehicle,
                 atmosphere=ATMOSPHERE, interface_altitude_m=125e3)
    assert guided.outcome == "exited"
    assert abs(guided.v_inf_plus_m_s - flown.v_inf_plus_m_s) < 2.0
    assert flown.v_inf_plus_m_s - replay.v_inf_plus_m_s > 100.0


def test_tracking_estimates_a_denser_atmosphere():
    # Density x 1.25 at all altitudes: the onboard estimate (measured over model drag, with the
    # model's own C_D: exact but for the filter's lag) reads 1.25 within 0.5 % where the drag
    # is large (> 1 m/s^2), and the pass exits.
    entry, flown, setup, vehicle = tracking_setup()
    denser = DensityTable(ATMOSPHERE.altitude_m, 1.25 * ATMOSPHERE.density_kg_m3)
    guidance = tracking(setup)
    ratios = []

    def recorded(t, x, sensed):
        command = guidance.command(t, x, sensed)
        ratios.append((sensed[0], guidance.density_ratio))
        return command

    guided = fly(entry, recorded, planet=PLANET, vehicle=vehicle, atmosphere=denser,
                 interface_altitude_m=125e3)
    assert guided.outcome == "exited"
    measured = np.array([ratio for drag, ratio in ratios if drag > 1.0])
    assert measured.size > 50
    np.testing.assert_allclose(measured[5:], 1.25, rtol=5e-3)


def test_tracking_keeps_its_commands_in_the_limits_and_needs_a_model():
    _, _, setup, _ = tracking_setup()
    guidance = tracking(setup)
    # 5 km below the plan at 50 s: the correction asks for more lift than the vehicle has
    plan_row = setup.nominal.states[50]
    state = np.array([RADIUS + plan_row[0] - 5e3, plan_row[1], 0.0, plan_row[2], plan_row[3],
                      0.0])
    cl, bank = guidance.command(50.0, state, (0.0, 0.0))
    assert abs(cl) <= setup.cl_max and bank == 0.0
    import dataclasses

    with pytest.raises(ValueError, match="needs a nominal pass and its model"):
        guidance.reset(dataclasses.replace(setup, model=None))


# --- predictor_corrector: predicts the rest of the pass each cycle with the onboard model ---

#: a Sutton-Graves-type stagnation heating onboard and in the truth (k SI, nose radius m; the
#: benchmark's values): q = k sqrt(rho / r_n) V^3
HEAT_K, NOSE_M = 1.9027e-4, 0.2


def heat_rate_w_m2(density, speed):
    return HEAT_K * np.sqrt(np.asarray(density) / NOSE_M) * np.asarray(speed) ** 3


@pytest.fixture(scope="module")
def predictor_case():
    """(entry, setup, vehicle, the V_s+-optimal closed-loop pass, its guidance): built once."""
    entry, setup, vehicle = predictor_setup()
    guidance = predictor_corrector(setup)
    best = fly(entry, guidance.command, planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
               interface_altitude_m=125e3)
    return entry, setup, vehicle, best, guidance


def predictor_setup():
    """tracking_setup's model and entry with the flyby and a heating limit at 80 % of the
    down-then-up pass's peak (so that the limit binds)."""
    import dataclasses

    from aga_studio.trajectory.aga import AgaScenario

    entry, flown, setup, vehicle = tracking_setup()
    limit = 0.8 * float(np.max(heat_rate_w_m2(flown.density_kg_m3, flown.state[:, 3])))
    setup = dataclasses.replace(
        setup, scenario=AgaScenario(MU, RADIUS, 125e3, 8000.0, 24000.0, math.radians(100.0)),
        heat_rate_w_m2=heat_rate_w_m2, heat_rate_limit_w_m2=limit)
    return entry, setup, vehicle


def predictor_corrector(setup, **params):
    cls = plugin_class("guidance", "predictor_corrector")
    guidance = cls(cls.Params(**params))
    guidance.reset(setup)
    return guidance


def bending_deg(entry, result):
    from aga_studio.physics.flyby import planar_bending_rad

    end = result.state[-1]
    return math.degrees(planar_bending_rad(entry[1], entry[0], entry[3], entry[4], end[1],
                                           end[0], end[3], end[4], MU))


def test_parabola_step_finds_the_vertex_and_keeps_off_the_edge():
    from aga_studio.trajectory.predictor_corrector import parabola_step

    # J = -(x - 0.4)^2 sampled at -1, 0, 1: the vertex 0.4 exactly (a parabola is its own fit)
    assert parabola_step(-1.96, -0.16, -0.36, 3.0) == pytest.approx(0.4, abs=1e-12)
    # J = -2 (x + 1.5)^2 + 3: the vertex -1.5, within the trust region of 3; clamped at 1
    assert parabola_step(2.5, -1.5, -9.5, 3.0) == pytest.approx(-1.5, abs=1e-12)
    assert parabola_step(2.5, -1.5, -9.5, 1.0) == -1.0
    assert parabola_step(0.0, 1.0, 5.0, 3.0) == 3.0  # convex: the better side, the trust region
    # a side that does not exit: away from it where the other side is better, else stay
    assert parabola_step(2.0, 1.0, -math.inf, 3.0) == -3.0
    assert parabola_step(0.5, 1.0, -math.inf, 3.0) == 0.0


def test_predictor_matches_the_flight_propagator(predictor_case):
    # One profile held fixed (the start of the corrector at the entry), predicted from the entry
    # by the guidance's RK4 at 1 s with the command held over each step, and flown by the
    # propagator (RK4 at 0.1 s, the command held over 1 s cycles) through the same model: the
    # inverted pass amplifies the differences of the two integrations over ~560 s, and still
    # the exits agree to 2 m/s in V_inf+ (measured 0.08), 0.5 s in time (0.050) and 0.1 % in
    # peak heating (5e-4 %).
    entry, setup, vehicle, _, _ = predictor_case
    guidance = predictor_corrector(setup)
    fly(entry, guidance.command, planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
        interface_altitude_m=125e3, time_limit_s=1.0)  # one cycle: the corrected start profile
    predictor, profile = guidance._predictor, np.array(guidance.profile)
    assert predictor is not None and profile[4] == 1.0  # still diving
    predicted = predictor.predict(np.array([entry[0], entry[1], entry[3], entry[4]]), 0.0,
                                  profile[None, :])[0]

    def fixed_profile(t, x, sensed):
        planar = np.array([x[0], x[1], x[3], x[4]])
        lam, heating, heating_rate = predictor.command(planar, t, profile)
        if profile[4] > 0 and predictor.dive_over(planar, profile, heating, heating_rate):
            profile[4] = 0.0
            lam = predictor.command(planar, t, profile)[0]
        return max(-1.0, min(1.0, lam * setup.cl_star_of_altitude(x[0] - RADIUS))), 0.0

    flown = fly(entry, fixed_profile, planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
                interface_altitude_m=125e3)
    assert predicted[0] == 1.0 and flown.outcome == "exited"
    v_inf_predicted = math.sqrt(predicted[3] ** 2 - 2.0 * MU / predicted[1])
    assert v_inf_predicted == pytest.approx(flown.v_inf_plus_m_s, abs=2.0)
    assert predicted[6] == pytest.approx(flown.time_s[-1], abs=0.5)
    peak = float(np.max(heat_rate_w_m2(flown.density_kg_m3, flown.state[:, 3])))
    assert predicted[5] == pytest.approx(peak / setup.heat_rate_limit_w_m2, rel=0.001)


def test_predicted_objective_is_continuous_in_the_hold_end_speed(predictor_case):
    # The hold ends at the speed V_2, which the prediction tests once per 1 s step: switched
    # there, J was a staircase in V_2 (constant over the speed lost in a step, then a jump), and
    # the corrector's parabola through three samples of it stepped at random. Blended into the
    # exit over the 50 m/s below V_2, J changes at every 1 m/s of V_2 over +-20 m/s about the
    # corrected start, and smoothly: its largest change between samples at most 3 x the mean
    # (measured 2.1; with the switch at V_2, 9.9, and most samples unchanged).
    entry, setup, vehicle, _, _ = predictor_case
    guidance = predictor_corrector(setup)
    fly(entry, guidance.command, planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
        interface_altitude_m=125e3, time_limit_s=1.0)  # one cycle: the corrected start profile
    predictor, goal = guidance._predictor, guidance._goal
    assert predictor is not None and goal is not None
    trial = np.repeat(np.array(guidance.profile)[None, :], 41, axis=0)
    trial[:, 1] += np.linspace(-20.0, 20.0, 41)
    planar = np.array([entry[0], entry[1], entry[3], entry[4]])
    change = np.abs(np.diff(goal.objective(predictor.predict(planar, 0.0, trial))))
    assert np.all(change > 1e-9)
    assert change.max() <= 3.0 * change.mean()


def test_predictor_corrector_rides_the_heating_limit_and_exits_as_predicted(predictor_case):
    # Closed loop in the model's own atmosphere: the pass exits with the peak heating within 1 %
    # of the limit (measured 1.0022; issue 23's nominal target), and its V_s+ is what the last
    # cycle predicted (to 1 m/s, measured 7e-5: the predictor is the model's own) and more than
    # the best profile of the corrector's start grid gives (the corrector gains).
    from aga_studio.physics.flyby import heliocentric_speed_after_m_s

    entry, setup, vehicle, result, guidance = predictor_case
    assert result.outcome == "exited"
    peak = float(np.max(heat_rate_w_m2(result.density_kg_m3, result.state[:, 3])))
    assert peak / setup.heat_rate_limit_w_m2 == pytest.approx(1.0, abs=0.01)
    scenario = setup.scenario
    v_s_plus = float(heliocentric_speed_after_m_s(
        scenario.planet_speed_m_s, result.v_inf_plus_m_s, scenario.approach_angle_rad,
        math.radians(bending_deg(entry, result))))
    assert v_s_plus == pytest.approx(guidance.predicted_objective_m_s, abs=1.0)
    # the start grid's best profile, predicted from the entry (the model's own, so its flight)
    from aga_studio.trajectory.predictor_corrector import PassGoal

    planar = np.array([entry[0], entry[1], entry[3], entry[4]])
    goal = PassGoal(scenario.mu_m3_s2, scenario.planet_speed_m_s, scenario.approach_angle_rad,
                    (planar[1], planar[0], planar[2], planar[3]))
    start = guidance._start(planar, 0.0, goal)
    assert v_s_plus > float(goal.objective(guidance._predictor.predict(planar, 0.0,
                                                                       start[None, :]))[0])


def test_predictor_corrector_hits_a_target_bending(predictor_case):
    # target_bending_deg: the corrector aims the pass at a bending instead of the best V_s+;
    # 5 and 10 deg less than the V_s+-optimal pass bends, reached within 0.01 deg (measured
    # 6e-6 and 5e-6 deg), the heating never above 1.01 x the limit.
    entry, setup, vehicle, best, _ = predictor_case
    for less in (5.0, 10.0):
        target = bending_deg(entry, best) - less
        result = fly(entry, predictor_corrector(setup, target_bending_deg=target).command,
                     planet=PLANET, vehicle=vehicle, atmosphere=ATMOSPHERE,
                     interface_altitude_m=125e3)
        assert result.outcome == "exited"
        assert bending_deg(entry, result) == pytest.approx(target, abs=0.01)
        peak = float(np.max(heat_rate_w_m2(result.density_kg_m3, result.state[:, 3])))
        assert peak <= 1.01 * setup.heat_rate_limit_w_m2


def test_predictor_corrector_needs_the_flyby_and_the_heating():
    import dataclasses

    from aga_studio.trajectory.aga import AgaScenario
    from aga_studio.trajectory.tracking import PassModel

    # refused before anything is built: a setup of cheap stand-ins, one part missing at a time
    model = PassModel(None, lambda h: math.log(0.0158) - h / 9354.5, lambda lam, h: 0.05,
                      1.0, (-1.0, 1.0), lambda h: 0.1)
    setup = GuidanceSetup(None, cl_star, 1.0, 1.0, RADIUS, model=model,
                          scenario=AgaScenario(MU, RADIUS, 125e3, 8000.0, 24000.0, 1.7),
                          heat_rate_w_m2=heat_rate_w_m2, heat_rate_limit_w_m2=1e6)
    for missing in ({"scenario": None}, {"heat_rate_w_m2": None},
                    {"heat_rate_limit_w_m2": math.inf}, {"model": None}):
        with pytest.raises(ValueError, match="needs the onboard model, the flyby"):
            predictor_corrector(dataclasses.replace(setup, **missing))
