"""Guidance laws (the `guidance` plugin kind, issue 23), flown by aga_studio.physics.flight.fly.

open_loop replays the planned lambda(t) of a refinement's solution: C_L = lambda(t) C_L*(h) at
the flown altitude h, |C_L| clipped to the vehicle's limit, bank 0. It is the baseline that shows
why a guidance is needed: inverted flight near equilibrium is unstable in altitude (e-folding in
~20 s on the Mars pass), so a replayed plan drifts away from any entry it was not planned for.
lambda is sampled at the guidance cycles and held (the flight's zero-order hold), whatever the
refinement's control interpolation; after the plan's last node its last lambda is held.

tracking flies the same plan closed loop: time-varying LQR feedback on (altitude, speed,
flight-path angle) around it, with gains from the refinement's own dynamics linearized along the
plan, and the navigated altitude replaced by the density altitude of an onboard density estimate
(aga_studio.trajectory.tracking explains both). Its commands: lambda within the refinement's
bounds, then |C_L| <= the vehicle's limit.

predictor_corrector needs no plan: each cycle it predicts the rest of the pass with the onboard
model under a feedback profile of four parameters (a dive with lambda ramping to lambda_1, an
altitude hold at h_hold down to the speed V_2, an exit at lambda_3 fading as it climbs, a heating
guard throughout) and corrects one of them per cycle toward the largest predicted V_s+ (or a
target bending) within the heating limit, searching its coarse grid again where the predicted
V_s+ collapses, with
the onboard density estimate scaling the model's density (the module
aga_studio.trajectory.predictor_corrector explains the profile, the corrector and whom it
follows). Its commands: lambda within the refinement's bounds, then |C_L| <= the vehicle's
limit.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydantic import Field

from aga_studio.contracts import Guidance, GuidanceSetup, PluginParams
from aga_studio.trajectory.tracking import (
    FEEDBACK_STATES,
    DensityEstimate,
    TrackingPlan,
    density_altitude,
    tracking_plan,
)

if TYPE_CHECKING:  # numba's import is slow: the predictor is imported by the guidance flying it
    from aga_studio.trajectory.predictor_corrector import PassGoal, PassPredictor


class GuidanceParams(PluginParams):
    rate_hz: float = Field(1.0, gt=0, description="guidance cycles per second (commands held "
                           "between them); the study flying it passes it to reset()")


class OpenLoopParams(GuidanceParams):
    """open_loop has nothing else to set: the plan and the vehicle arrive with reset()."""


class OpenLoopGuidance(Guidance):
    Params = OpenLoopParams
    params: OpenLoopParams
    summary = "replays the refined lambda(t) as C_L = lambda C_L*(h): the open-loop baseline"

    _setup: GuidanceSetup | None = None

    def reset(self, setup: GuidanceSetup) -> None:
        if setup.nominal is None:
            raise ValueError("guidance open_loop needs a nominal pass (a refinement's solution) "
                             "to replay; none was given")
        if setup.nominal.controls.ndim != 2 or setup.nominal.controls.shape[1] != 1:
            raise ValueError(f"guidance open_loop replays one control (lambda); the nominal "
                             f"has controls of shape {setup.nominal.controls.shape}")
        self._setup = setup

    def command(self, time_s: float, state: np.ndarray,
                sensed_m_s2: tuple[float, float]) -> tuple[float, float]:
        setup = self._setup
        if setup is None:
            raise RuntimeError("OpenLoopGuidance.command before reset(): no nominal to replay")
        nominal = setup.nominal
        assert nominal is not None  # reset() refuses a setup without one
        lam = float(nominal.control_at(time_s)[0])
        cl = lam * float(setup.cl_star_of_altitude(float(state[0]) - setup.planet_radius_m))
        return max(-setup.cl_max, min(setup.cl_max, cl)), 0.0


class TrackingParams(GuidanceParams):
    altitude_tolerance_m: float = Field(500.0, gt=0, description="Bryson's rule: the altitude "
                                        "error worth a full lambda tolerance")
    speed_tolerance_m_s: float = Field(50.0, gt=0, description="the same for speed")
    gamma_tolerance_deg: float = Field(0.2, gt=0, description="the same for the flight-path "
                                       "angle")
    lambda_tolerance: float = Field(1.0, gt=0, description="the lambda correction worth one "
                                    "tolerance of each state")
    density_filter_gain: float = Field(0.3, ge=0, le=1, description="low-pass gain of the "
                                       "density estimate per cycle (0: no estimate, track the "
                                       "geometric altitude)")


class TrackingGuidance(Guidance):
    Params = TrackingParams
    params: TrackingParams
    summary = "time-varying LQR tracking of the refined pass, with an onboard density estimate"

    _setup: GuidanceSetup | None = None
    _plan: TrackingPlan | None = None
    _density: DensityEstimate | None = None
    _last_lambda: float = math.nan
    _lam: list[float]
    _states: list[list[float]]
    _gains: list[list[float]]
    #: the density ratio estimated at the last command (rho_true / rho_model), for the records
    density_ratio: float = 1.0

    def reset(self, setup: GuidanceSetup) -> None:
        if setup.nominal is None or setup.model is None:
            raise ValueError("guidance tracking needs a nominal pass and its model (a "
                             "refinement's solution and dynamics); none was given")
        p = self.params
        same_plan = (self._setup is not None and self._setup.nominal is setup.nominal
                     and self._setup.model is setup.model
                     and self._setup.rate_hz == setup.rate_hz)
        if not same_plan:  # the gains are the plan's: a Monte Carlo reuses them
            self._plan = tracking_plan(setup.model, setup.nominal, setup.rate_hz,
                                       (p.altitude_tolerance_m, p.speed_tolerance_m_s,
                                        math.radians(p.gamma_tolerance_deg)),
                                       p.lambda_tolerance)
            self._density = DensityEstimate(setup.model, p.density_filter_gain)
            # plain floats per cycle (numpy's per-call overhead would dominate a cycle)
            self._lam = self._plan.lam.tolist()
            self._states = self._plan.states[:, list(FEEDBACK_STATES)].tolist()
            self._gains = self._plan.gains.tolist()
        self._setup = setup
        assert self._density is not None
        self._density.reset()
        self.density_ratio = 1.0
        self._last_lambda = math.nan

    def command(self, time_s: float, state: np.ndarray,
                sensed_m_s2: tuple[float, float]) -> tuple[float, float]:
        setup, plan, density = self._setup, self._plan, self._density
        if setup is None or plan is None or density is None:
            raise RuntimeError("TrackingGuidance.command before reset(): no plan to track")
        assert setup.model is not None
        altitude = float(state[0]) - setup.planet_radius_m
        speed, gamma = float(state[3]), float(state[4])
        if math.isfinite(self._last_lambda):
            self.density_ratio = density.update(altitude, speed, self._last_lambda,
                                                sensed_m_s2[0])
        k = plan.row(time_s)
        lam = self._lam[k]
        if k < len(self._lam) - 1:
            h_plan, v_plan, gamma_plan = self._states[k]
            k_h, k_v, k_gamma = self._gains[k]
            lam -= (k_h * (density_altitude(setup.model, altitude, self.density_ratio) - h_plan)
                    + k_v * (speed - v_plan) + k_gamma * (gamma - gamma_plan))
        low, high = setup.model.lambda_bounds
        lam = min(max(lam, low), high)
        cl_star = float(setup.cl_star_of_altitude(altitude))
        cl = max(-setup.cl_max, min(setup.cl_max, lam * cl_star))
        self._last_lambda = cl / cl_star
        return cl, 0.0


class PredictorCorrectorParams(GuidanceParams):
    path_gain_per_s: float = Field(0.1, gt=0, le=1, description="k_path: the rate at which "
                                   "the law's heating guard brings ln q to the limit's")
    hold_gain_per_s: float = Field(0.03, gt=0, le=1, description="k_hold: the rate at which "
                                   "the law brings the altitude to the hold's")
    gamma_gain_per_s: float = Field(0.3, gt=0, le=1, description="k_gamma: the rate of its "
                                    "inner flight-path-angle loop")
    altitude_step_m: float = Field(100.0, gt=0, le=5000, description="the corrector's "
                                   "finite-difference step of the hold altitude h_hold")
    speed_step_m_s: float = Field(20.0, gt=0, le=500, description="the same of the speed V_2 "
                                  "that ends the hold")
    lambda_step: float = Field(0.02, gt=0, le=0.5, description="the same of lambda_1 and "
                               "lambda_3")
    max_step: float = Field(3.0, ge=1, le=20, description="trust region: the largest "
                            "correction per cycle, in finite-difference steps")
    heating_margin: float = Field(1.0, gt=0.5, le=1.0, description="the law holds the "
                                  "heating at this times the vehicle's limit")
    density_filter_gain: float = Field(0.3, ge=0, le=1, description="low-pass gain of the "
                                       "density estimate per cycle (0: no estimate)")
    target_bending_deg: float | None = Field(None, gt=0, lt=180, description="null: maximize "
                                             "V_s+; else aim the pass at this bending")
    initial_iterations: int = Field(40, ge=1, le=1000, description="corrector steps at the "
                                    "first cycle (afterwards one per cycle)")


#: a cycle whose predicted J falls by more than this below the last cycle's (m/s) searches the
#: coarse grid again: the largest fall between cycles measured on the nominal passes of Table
#: 2's vehicles is 68 m/s (the heating penalty moving with the pull-out); in the x0.8 density
#: the estimate's first cycles dropped J by 130, then 1460 m/s, which the corrector's steps
#: (3 finite-difference steps of one parameter per cycle) took 25 cycles to climb back
RESTART_DROP_M_S = 200.0
#: the first cycle's coarse start: h_hold (m), V_2 (a fraction of the entry speed), lambda_3,
#: lambda_1 (the dive's lambda DIVE_RAMP_S after the entry)
START_HOLD_ALTITUDES_M = np.linspace(18e3, 42e3, 7)
START_HOLD_END_FRACTIONS = np.linspace(0.68, 0.88, 6)
START_LAMBDAS = np.array([-0.8, -0.4])
START_DIVE_LAMBDAS = np.array([-2.0, -1.0])


class PredictorCorrectorGuidance(Guidance):
    Params = PredictorCorrectorParams
    params: PredictorCorrectorParams
    summary = ("numerical predictor-corrector: dive, heating-guarded altitude hold, exit; "
               "corrected each cycle to the best predicted V_s+")

    _setup: GuidanceSetup | None = None
    _predictor: PassPredictor | None = None
    _density: DensityEstimate | None = None
    _goal: PassGoal | None = None
    _profile: np.ndarray | None = None
    _last_lambda: float = math.nan
    #: the density ratio estimated at the last command (rho_true / rho_model), for the records
    density_ratio: float = 1.0
    #: the corrected (h_hold m, V_2 m/s, lambda_3, lambda_1, diving 1/0) and the predicted J
    #: (m/s) at the last command
    profile: tuple[float, ...] = (math.nan,) * 5
    _cycle: int = 0
    predicted_objective_m_s: float = math.nan

    def reset(self, setup: GuidanceSetup) -> None:
        if (setup.model is None or setup.scenario is None or setup.heat_rate_w_m2 is None
                or not math.isfinite(setup.heat_rate_limit_w_m2)):
            raise ValueError("guidance predictor_corrector needs the onboard model, the flyby "
                             "scenario and the heating model with its limit; the setup lacks "
                             "one of them")
        p = self.params
        same_model = (self._setup is not None and self._setup.model is setup.model
                      and self._setup.heat_rate_w_m2 is setup.heat_rate_w_m2
                      and self._setup.heat_rate_limit_w_m2 == setup.heat_rate_limit_w_m2)
        if not same_model:  # the tables are the model's: a Monte Carlo reuses them
            from aga_studio.trajectory.predictor_corrector import (
                CorrectorSettings,
                PassPredictor,
                prediction_step_s,
            )

            scenario = setup.scenario
            self._predictor = PassPredictor(
                setup.model, setup.heat_rate_w_m2, setup.heat_rate_limit_w_m2,
                scenario.mu_m3_s2, setup.planet_radius_m, scenario.interface_altitude_m,
                setup.cl_max, scenario.entry_speed_m_s,
                CorrectorSettings(p.path_gain_per_s, p.gamma_gain_per_s,
                                  (p.altitude_step_m, p.speed_step_m_s, p.lambda_step,
                                   p.lambda_step),
                                  p.max_step, p.heating_margin, k_hold=p.hold_gain_per_s,
                                  step_s=prediction_step_s(setup.rate_hz)))
            self._density = DensityEstimate(setup.model, p.density_filter_gain)
        self._setup = setup
        assert self._density is not None
        self._density.reset()
        self.density_ratio = 1.0
        self._last_lambda = math.nan
        self._goal = None
        self._profile = None
        self._cycle = 0
        self.predicted_objective_m_s = math.nan

    def command(self, time_s: float, state: np.ndarray,
                sensed_m_s2: tuple[float, float]) -> tuple[float, float]:
        setup, predictor, density = self._setup, self._predictor, self._density
        if setup is None or predictor is None or density is None:
            raise RuntimeError("PredictorCorrectorGuidance.command before reset()")
        assert setup.scenario is not None
        altitude = float(state[0]) - setup.planet_radius_m
        speed = float(state[3])
        if math.isfinite(self._last_lambda):
            self.density_ratio = density.update(altitude, speed, self._last_lambda,
                                                sensed_m_s2[0])
        predictor.set_density_ratio(self.density_ratio)
        planar = np.array([state[0], state[1], state[3], state[4]], dtype=float)
        if self._goal is None or self._profile is None:  # the first cycle: the pass's entry
            from aga_studio.trajectory.predictor_corrector import PassGoal

            scenario = setup.scenario
            target = self.params.target_bending_deg
            self._goal = PassGoal(scenario.mu_m3_s2, scenario.planet_speed_m_s,
                                  scenario.approach_angle_rad,
                                  (planar[1], planar[0], planar[2], planar[3]),
                                  None if target is None else math.radians(target))
            self._profile = self._start(planar, time_s, self._goal)
            iterations = self.params.initial_iterations
        else:
            iterations = 1
        previous = self.predicted_objective_m_s  # nan at the first cycle
        self._profile, self.predicted_objective_m_s = predictor.correct(
            planar, time_s, self._profile, self._goal, iterations, self._cycle)
        value = self.predicted_objective_m_s
        if not math.isfinite(value) or value < previous - RESTART_DROP_M_S:
            # the profile and its neighbours all fail to exit (the cliff beside the optimum
            # moved under them), or the predicted J fell by more than the corrector's steps
            # climb back in a few cycles (the density estimate moved the optimum): start again
            # from the coarse grid over the phases ahead, kept unless it predicts worse
            restarted, restarted_value = predictor.correct(
                planar, time_s, self._start(planar, time_s, self._goal, self._profile),
                self._goal, self.params.initial_iterations, self._cycle)
            if not restarted_value < value:
                self._profile, self.predicted_objective_m_s = restarted, restarted_value
        self._cycle += iterations
        self.profile = tuple(float(v) for v in self._profile)
        lam, heating, heating_rate = predictor.command(planar, time_s, self._profile)
        if self._profile[4] > 0 and predictor.dive_over(planar, self._profile, heating,
                                                        heating_rate):
            self._profile[4] = 0.0  # the dive is over (as the prediction ends it)
            lam = predictor.command(planar, time_s, self._profile)[0]
        cl_star = float(setup.cl_star_of_altitude(altitude))
        cl = max(-setup.cl_max, min(setup.cl_max, lam * cl_star))
        self._last_lambda = cl / cl_star
        return cl, 0.0

    def _start(self, planar: np.ndarray, time_s: float, goal: PassGoal,
               profile: np.ndarray | None = None) -> np.ndarray:
        """The best (h_hold, V_2, lambda_3, lambda_1, diving) of the coarse grid, predicted from
        this state: at the entry over all four (diving); later (profile given) over those of
        the phases still ahead, the others kept. Where none exits, the first: the corrector
        then finds no side to move to, and the pass ends as the law flies it (an outcome row,
        not an error)."""
        assert self._predictor is not None
        entry_speed = goal.entry[2]
        axes = [START_HOLD_ALTITUDES_M, START_HOLD_END_FRACTIONS * entry_speed, START_LAMBDAS,
                START_DIVE_LAMBDAS]
        if profile is not None:
            from aga_studio.trajectory.predictor_corrector import free_parameters

            free = free_parameters(planar, profile)
            axes = [axis if i in free else np.array([profile[i]]) for i, axis in enumerate(axes)]
        columns = np.meshgrid(*axes, indexing="ij")
        diving = 1.0 if profile is None else profile[4]
        grid = np.column_stack([c.ravel() for c in columns] + [np.full(columns[0].size, diving)])
        value = goal.objective(self._predictor.predict(planar, time_s, grid))
        return grid[int(np.argmax(value))].copy()
