"""Study `atlas`: where an aerogravity assist pays, over planets, V_inf- and approach angles.

The vehicle is given by a constant L/D, its ballistic coefficient m/(C_D S) and its nose radius.
At every grid point (planet x V_inf- x approach angle) and every equilibrium altitude of
study.altitudes_m the paper's simplified model (aga_studio.physics.glide.equilibrium_glide, a
constant-L/D polar) flies the AGA; the row keeps the altitude with the largest V_s+ gain over the
pure gravity assist at the planet's interface periapsis (aga_studio.physics.flyby).

Why the ballistic coefficient changes no column but its own: with a constant L/D the glide's
bending and time are quadratures in sigma = ln((V0^2 - g r)/(V^2 - g r)) whose rates are
(L/D)/2 and (r/V)(L/D)/2, independent of m/S and of the density (glide.py's module notes), and
the equilibrium fixes the lift, so the g-load is (V^2/r - g) sqrt(1 + (L/D)^-2) / g0 as well. The
ballistic coefficient sets which density the vehicle needs at its trim point, reported as
trim_density_kg_m3 = 2 beta (1 - g r / V0^2) / ((L/D) r) (lift = m (V0^2/r - g) at entry).

Peak values are at entry: the density is constant on the arc and the speed only falls. The peak
stagnation heating is the convective correlation the planet's config names (Sutton-Graves
constants, configs/heating/tauber_sutton.yaml; the paper's Eq. 7 where the planet names none),
cold wall; radiative heating is not included (said in the table's heating_model column).

Refinement at chosen points (study.refine_points, with +trajectory=OPTION): the same vehicle
flown by the trajectory optimizer from the interface back to it (the refinement study's problem,
aga_studio.trajectory.aga), its V_s+ beside the glide estimate in a second table,
atlas_refinement. A constant-L/D point mass has no C_L of its own, only m/(C_D S): its polar is
C_D = C_L / (L/D) for 0 <= C_L <= REFINE_CL_MAX with m/S = beta C_L,trim / (L/D), so that at
C_L,trim = REFINE_TRIM_CL (lambda = 1) its ballistic coefficient is the atlas's; the guess is its
equilibrium glide at the trim altitude (where the entry needs C_L,trim), whose entry heating is
the limit (the refinement's default for a design: its own glide heating), by the tauber_sutton
heating plugin with the planet's convective correlation (hot wall; radiative none, as the glide
estimate).

Planets are read from the same config files `aga-studio run planet=NAME` composes
(configs/planet/NAME.yaml and the atmosphere its defaults list selects, first in aga-studio's
configs, then in the installed plugins' config packages); a planet without an atmosphere is
refused. Why not through aga_studio.composition and PlanetSpec: the import-linter layers put
aga_studio.builtin below both, so a built-in study cannot compose (a framework hook that hands a
study a composed planet by name would remove this reader).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, model_validator

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.problem import check_altitudes
from aga_studio.builtin.refinement import (
    CL_GRID_POINTS,
    flight_tables,
    point_mass_glide_altitude_m,
)
from aga_studio.builtin.studies.refinement import RefinementStudy
from aga_studio.builtin.trajectory import checked_solution
from aga_studio.contracts import (
    AtmosphereModel,
    HeatingModel,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
    TrajectoryOptimizer,
)
from aga_studio.physics.flyby import gravity_assist
from aga_studio.physics.glide import constant_lift_to_drag_polar, equilibrium_glide
from aga_studio.physics.heating import (
    CONVECTIVE_CORRELATIONS,
    W_PER_CM2,
    convective_stagnation_w_m2,
)
from aga_studio.registry import core_config_dir, load_plugin, plugin_config_search_paths
from aga_studio.trajectory.aga import (
    AgaModels,
    AgaScenario,
    AgaVehicle,
    aga_problem,
    glide_guess,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

STANDARD_GRAVITY_M_S2 = 9.80665  # g0 of the g-load (CGPM 1901)
# The paper's Mars case (section I): marked on the Mars chart.
PAPER_MARS_POINT = (10000.0, 102.0)
#: the refined point mass: C_L at the trim (lambda = 1, where m/(C_D S) is the atlas's) and its
#: |C_L| bound (twice the trim: room to pull down harder than the glide)
REFINE_TRIM_CL = 0.5
REFINE_CL_MAX = 1.0


class AtlasRefinePoint(PluginParams):
    planet: str = Field(description="one of study.planets")
    v_inf_minus_m_s: float = Field(description="one of study.v_inf_minus_m_s")
    approach_angle_deg: float = Field(description="one of study.approach_angle_deg")


class AtlasParams(PluginParams):
    planets: list[str] = Field(min_length=1, description="planet configs (configs/planet) to map")
    v_inf_minus_m_s: list[float] = Field(min_length=1, description="V_inf- values of the grid")
    approach_angle_deg: list[float] = Field(min_length=1, description="approach angles of the "
                                            "grid (between V_inf- and V_p)")
    altitudes_m: list[float] = Field(min_length=1, description="equilibrium altitudes; each row "
                                     "keeps the one with the largest V_s+ gain")
    lift_to_drag: float = Field(gt=0, description="the vehicle's constant L/D")
    ballistic_coefficient_kg_m2: float = Field(gt=0, description="m/(C_D S)")
    nose_radius_m: float = Field(gt=0, description="stagnation-point nose radius")
    q_max_w_cm2: float = Field(gt=0, description="heating limit drawn on the charts")
    refine_points: list[AtlasRefinePoint] = Field(
        default_factory=list, description="grid points to refine with the trajectory optimizer "
        "(+trajectory=OPTION); their table is atlas_refinement")
    refine_min_altitude_m: float = Field(20000.0, gt=0, description="lowest altitude a refined "
                                         "pass may fly")

    @model_validator(mode="after")
    def _points_on_the_grid(self) -> AtlasParams:
        for index, point in enumerate(self.refine_points):
            for key, grid in (("planet", self.planets), ("v_inf_minus_m_s", self.v_inf_minus_m_s),
                              ("approach_angle_deg", self.approach_angle_deg)):
                if getattr(point, key) not in grid:
                    raise ValueError(f"refine_points.{index}.{key}: {getattr(point, key)!r} is "
                                     f"not on the grid; study.{key} is {grid}")
        return self


@dataclass(frozen=True)
class AtlasPlanetSpec:
    """A planet config's values under the Planet contract's names (PlanetSpec's defaults)."""

    name: str
    mu_m3_s2: float
    radius_m: float
    atmosphere_interface_altitude_m: float
    heliocentric_speed_m_s: float
    rotation_rate_rad_s: float = 0.0
    j2: float = 0.0
    has_atmosphere: bool = True
    convective_heating: str | None = None
    radiative_heating: str | None = None


@dataclass(frozen=True)
class AtlasPlanet:
    spec: AtlasPlanetSpec
    atmosphere: AtmosphereModel
    convective_heating: str


_ATMOSPHERE_DEFAULT = "/atmosphere@_global_.atmosphere"  # how a planet file names its atmosphere


def _config_file(group: str, name: str, key: str) -> Path:
    roots = [core_config_dir(), *(Path(entry.removeprefix("file://"))
                                  for entry in plugin_config_search_paths())]
    for root in roots:
        path = root / group / f"{name}.yaml"
        if path.is_file():
            return path
    options = sorted({p.stem for root in roots for p in (root / group).glob("*.yaml")})
    raise ValueError(f"{key}: no {group} config {name!r}; available: {', '.join(options)}")


def _read_config(path: Path) -> dict[str, Any]:
    from omegaconf import OmegaConf

    config = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    if not isinstance(config, dict):
        raise ValueError(f"{path}: expected a mapping")
    return {str(key): value for key, value in config.items()}


def load_atlas_planet(name: str) -> AtlasPlanet:
    """Planet NAME's config with its default atmosphere and convective heating."""
    path = _config_file("planet", name, "study.planets")
    config = _read_config(path)
    defaults = config.pop("defaults", [])
    if not config.get("has_atmosphere", True):
        raise ValueError(f"study.planets: {name} has no atmosphere (planet.has_atmosphere: "
                         "false); the atlas flies through one: give venus, earth, mars, titan or "
                         "another planet with an atmosphere")
    try:
        spec = AtlasPlanetSpec(
            name, mu_m3_s2=float(config["mu_m3_s2"]), radius_m=float(config["radius_m"]),
            atmosphere_interface_altitude_m=float(config["atmosphere_interface_altitude_m"]),
            heliocentric_speed_m_s=float(config["heliocentric_speed_m_s"]),
            rotation_rate_rad_s=float(config.get("rotation_rate_rad_s", 0.0)),
            j2=float(config.get("j2", 0.0)), convective_heating=config.get("convective_heating"),
            radiative_heating=config.get("radiative_heating"))
    except (KeyError, TypeError, ValueError) as error:
        raise ValueError(f"{path}: {error}: the atlas needs mu_m3_s2, radius_m, "
                         "atmosphere_interface_altitude_m and heliocentric_speed_m_s") from None
    choice = next((entry[_ATMOSPHERE_DEFAULT] for entry in defaults
                   if isinstance(entry, dict) and _ATMOSPHERE_DEFAULT in entry), None)
    if choice is None:
        raise ValueError(f"{path}: no default atmosphere ({_ATMOSPHERE_DEFAULT} in its defaults)")
    atmosphere_config = _read_config(_config_file("atmosphere", str(choice), str(path)))
    atmosphere = load_plugin("atmosphere", atmosphere_config.pop("plugin"), **atmosphere_config)
    assert isinstance(atmosphere, AtmosphereModel)
    # configs/heating/tauber_sutton.yaml: the planet's constant, else the paper's Eq. 7
    return AtlasPlanet(spec, atmosphere, spec.convective_heating or "paper")


def atlas_table(params: AtlasParams, planets: Mapping[str, AtlasPlanet]) -> pd.DataFrame:
    """One row per planet x V_inf- x approach angle (the best of the altitudes)."""
    import pandas as pd

    polar = constant_lift_to_drag_polar(params.lift_to_drag)
    lift_to_drag = params.lift_to_drag
    rows = []
    for name in params.planets:
        planet = planets[name]
        spec = planet.spec
        correlation = CONVECTIVE_CORRELATIONS[planet.convective_heating]
        altitudes = np.asarray(params.altitudes_m, dtype=float)
        densities = np.asarray(planet.atmosphere.state(altitudes).density_kg_m3, dtype=float)
        v_inf_grid, angle_grid = np.meshgrid(params.v_inf_minus_m_s, params.approach_angle_deg,
                                             indexing="ij")
        v_inf, angle = v_inf_grid.ravel(), angle_grid.ravel()
        flyby = gravity_assist(v_inf, np.radians(angle), spec.heliocentric_speed_m_s,
                               spec.radius_m + spec.atmosphere_interface_altitude_m,
                               spec.mu_m3_s2)
        for k in range(v_inf.size):
            best = None
            for altitude, density in zip(altitudes, densities, strict=True):
                glide = equilibrium_glide(
                    mass_kg=params.ballistic_coefficient_kg_m2, reference_area_m2=1.0,
                    density_kg_m3=float(density), mu_m3_s2=spec.mu_m3_s2,
                    planet_radius_m=spec.radius_m, altitude_m=float(altitude),
                    v_inf_minus_m_s=float(v_inf[k]), planet_speed_m_s=spec.heliocentric_speed_m_s,
                    approach_angle_rad=math.radians(angle[k]), drag_polar=polar)
                if best is None or glide.v_s_plus_m_s > best[0].v_s_plus_m_s:
                    best = (glide, float(altitude), float(density))
            assert best is not None  # altitudes_m has at least one value
            glide, altitude, density = best
            r = spec.radius_m + altitude
            gr = spec.mu_m3_s2 / r
            v0 = glide.entry_speed_m_s
            rows.append({
                "planet": name,
                "v_inf_minus_m_s": float(v_inf[k]),
                "approach_angle_deg": float(angle[k]),
                "planet_speed_m_s": spec.heliocentric_speed_m_s,
                "v_s_minus_m_s": glide.v_s_minus_m_s,
                "gravity_assist_periapsis_altitude_m": spec.atmosphere_interface_altitude_m,
                "gravity_assist_bending_deg": math.degrees(float(flyby.bending_rad[k])),
                "gravity_assist_v_s_plus_m_s": float(flyby.v_s_plus_m_s[k]),
                "altitude_m": altitude,
                "density_kg_m3": density,
                "v_s_plus_m_s": glide.v_s_plus_m_s,
                "delta_v_s_plus_m_s": glide.v_s_plus_m_s - float(flyby.v_s_plus_m_s[k]),
                "bending_deg": glide.bending_deg,
                "atmospheric_bending_deg": glide.atmospheric_bending_deg,
                "v_inf_plus_m_s": glide.v_inf_plus_m_s,
                "entry_speed_m_s": v0,
                "exit_speed_m_s": glide.exit_speed_m_s,
                "time_in_atmosphere_s": glide.time_in_atmosphere_s,
                "q_stag_peak_w_cm2": float(convective_stagnation_w_m2(
                    density, v0, params.nose_radius_m, correlation=correlation)) / W_PER_CM2,
                "g_load_peak_g0": (v0**2 / r - gr / r) * math.sqrt(1.0 + lift_to_drag**-2)
                / STANDARD_GRAVITY_M_S2,
                "trim_density_kg_m3": 2.0 * params.ballistic_coefficient_kg_m2
                * (1.0 - gr / v0**2) / (lift_to_drag * r),
                "heating_model": f"convective {planet.convective_heating}, cold wall; "
                                 "radiative not included",
            })
    return pd.DataFrame(rows)


#: the atlas_refinement table's columns (a point that did not converge leaves NaN)
REFINED_COLUMNS = ["planet", "v_inf_minus_m_s", "approach_angle_deg", "v_s_plus_glide_m_s",
                   "glide_altitude_m", "mass_per_area_kg_m2", "trim_altitude_m",
                   "v_s_plus_trim_glide_m_s", "q_limit_w_cm2", "v_s_plus_m_s", "bending_deg",
                   "v_inf_plus_m_s", "gain_over_glide", "converged", "message",
                   "max_segment_error"]


class AtlasStudy(Study):
    Params = AtlasParams
    params: AtlasParams
    summary = ("AGA atlas: equilibrium-glide V_s+ gain over the gravity assist, bending, peak "
               "q and g-load over planets x V_inf- x approach angle")
    tables = ("atlas", "atlas_refinement")
    needs_atmosphere = False  # the atlas composes its own planets (study.planets)
    #: the trajectory optimizer of study.refine_points
    optional_needs = (TrajectoryOptimizer,)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        if self.params.refine_points and "trajectory" not in models:
            raise ValueError("study.refine_points: the refinement needs a trajectory optimizer; "
                             "add +trajectory=multiple_shooting (or study.refine_points=[])")
        self._planets()

    def _planets(self) -> dict[str, AtlasPlanet]:
        planets = {}
        low, high = min(self.params.altitudes_m), max(self.params.altitudes_m)
        for name in self.params.planets:
            planets[name] = load_atlas_planet(name)
            check_altitudes(planets[name].atmosphere, planets[name].spec, low, high,
                            "study.altitudes_m")
        return planets

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        table = atlas_table(self.params, self._planets())
        context.write_table("atlas", table, units={"g_load_peak_g0": "g0"})  # in g0 = 9.80665 m/s^2
        for name, rows in table.groupby("planet", sort=False):
            self._figure(str(name), rows, context)
        refined = [self._refine(context, point, table) for point in self.params.refine_points]
        context.write_table("atlas_refinement", pd.DataFrame(refined, columns=REFINED_COLUMNS))

    def _refine(self, context: StudyContext, point: AtlasRefinePoint,
                table: pd.DataFrame) -> dict[str, Any]:
        """The refinement of the atlas's vehicle at one grid point (the module notes)."""
        from aga_studio.trajectory.verify import verify

        p = self.params
        glide_row = table[(table.planet == point.planet)
                          & (table.v_inf_minus_m_s == point.v_inf_minus_m_s)
                          & (table.approach_angle_deg == point.approach_angle_deg)].iloc[0]
        planet = load_atlas_planet(point.planet)
        spec = planet.spec
        scenario = AgaScenario(spec.mu_m3_s2, spec.radius_m, spec.atmosphere_interface_altitude_m,
                               point.v_inf_minus_m_s, spec.heliocentric_speed_m_s,
                               math.radians(point.approach_angle_deg))
        heating = load_plugin("heating", "tauber_sutton", convective=planet.convective_heating,
                              radiative="none")
        assert isinstance(heating, HeatingModel)
        mass_per_area = p.ballistic_coefficient_kg_m2 * REFINE_TRIM_CL / p.lift_to_drag
        cl_grid = np.linspace(0.0, REFINE_CL_MAX, CL_GRID_POINTS)
        altitudes = np.linspace(p.refine_min_altitude_m, scenario.interface_altitude_m, 4)
        vehicle = AgaVehicle(mass_per_area, 1.0, np.full(altitudes.size, REFINE_TRIM_CL),
                             REFINE_CL_MAX, cl_grid, altitudes,
                             np.tile((cl_grid / p.lift_to_drag)[:, None], altitudes.size))
        models = AgaModels(*flight_tables(planet.atmosphere, heating, context.material,
                                          p.nose_radius_m, scenario, p.refine_min_altitude_m),
                           vehicle)
        altitude = point_mass_glide_altitude_m(models, scenario, p.refine_min_altitude_m)
        density = float(planet.atmosphere.state(np.array([altitude])).density_kg_m3[0])
        glide = equilibrium_glide(
            mass_kg=mass_per_area, reference_area_m2=1.0, density_kg_m3=density,
            mu_m3_s2=spec.mu_m3_s2, planet_radius_m=spec.radius_m, altitude_m=altitude,
            v_inf_minus_m_s=point.v_inf_minus_m_s, planet_speed_m_s=spec.heliocentric_speed_m_s,
            approach_angle_rad=scenario.approach_angle_rad,
            drag_polar=lambda cl: np.abs(cl) / p.lift_to_drag, cl_max=REFINE_CL_MAX)
        limit = float(heating.stagnation(density, glide.entry_speed_m_s, p.nose_radius_m,
                                         context.material).q_total_w_m2)
        row: dict[str, Any] = {
            "planet": point.planet, "v_inf_minus_m_s": point.v_inf_minus_m_s,
            "approach_angle_deg": point.approach_angle_deg,
            "v_s_plus_glide_m_s": float(glide_row.v_s_plus_m_s),
            "glide_altitude_m": float(glide_row.altitude_m),
            "mass_per_area_kg_m2": mass_per_area, "trim_altitude_m": altitude,
            "v_s_plus_trim_glide_m_s": glide.v_s_plus_m_s, "q_limit_w_cm2": limit / W_PER_CM2}
        if not glide.feasible or glide.history is None:
            return {**row, "converged": False,
                    "message": f"no equilibrium glide to start from: {glide.infeasible_reason}"}
        h = glide.history
        guess = glide_guess(scenario, vehicle, altitude, h.time_s, np.radians(h.arc_angle_deg),
                            h.speed_m_s, h.cl)
        problem, _ = aga_problem(scenario, models, limit, p.refine_min_altitude_m)
        optimizer = context.load_model(TrajectoryOptimizer)
        solution = checked_solution(context.model_name("trajectory"), problem,
                                    optimizer.solve(problem, guess))
        outcome = RefinementStudy._outcome(scenario, solution)
        row.update(v_s_plus_m_s=outcome["v_s_plus_m_s"], bending_deg=outcome["bending_deg"],
                   v_inf_plus_m_s=outcome["v_inf_plus_m_s"],
                   gain_over_glide=outcome["v_s_plus_m_s"] / row["v_s_plus_glide_m_s"] - 1.0,
                   converged=solution.converged, message=solution.message)
        if solution.converged:
            row["max_segment_error"] = verify(problem, solution).max_segment_error
        return row

    def _figure(self, name: str, rows: pd.DataFrame, context: StudyContext) -> None:
        plt = pyplot()

        v_inf = np.unique(rows.v_inf_minus_m_s.to_numpy())
        angle = np.unique(rows.approach_angle_deg.to_numpy())
        grid = rows.set_index(["v_inf_minus_m_s", "approach_angle_deg"])
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        if v_inf.size >= 2 and angle.size >= 2:
            gain = grid.delta_v_s_plus_m_s.unstack().loc[v_inf, angle].to_numpy().T / 1e3
            heating = grid.q_stag_peak_w_cm2.unstack().loc[v_inf, angle].to_numpy().T
            filled = ax.contourf(v_inf / 1e3, angle, gain, levels=12, cmap="viridis")
            fig.colorbar(filled, ax=ax, label=r"$\Delta V_s^+$ over the gravity assist, km/s")
            if heating.min() < self.params.q_max_w_cm2 < heating.max():
                limit = ax.contour(v_inf / 1e3, angle, heating, levels=[self.params.q_max_w_cm2],
                                   colors="red", linewidths=1.5)
                ax.clabel(limit, fmt=f"q = {self.params.q_max_w_cm2:g} W/cm²", fontsize=8)
        else:  # a line or a point: no contours, the values as colours
            points = ax.scatter(rows.v_inf_minus_m_s / 1e3, rows.approach_angle_deg,
                                c=rows.delta_v_s_plus_m_s / 1e3, cmap="viridis")
            fig.colorbar(points, ax=ax, label=r"$\Delta V_s^+$ over the gravity assist, km/s")
        if name == "mars":
            ax.plot(PAPER_MARS_POINT[0] / 1e3, PAPER_MARS_POINT[1], marker="*", color="white",
                    markeredgecolor="black", markersize=14, linestyle="none",
                    label="paper: 10 km/s, 102°")
            ax.legend(loc="lower right", fontsize=8)
        ax.set(xlabel=r"$V_\infty^-$, km/s", ylabel="approach angle, deg",
               title=f"{name}: L/D = {self.params.lift_to_drag:g}, "
                     f"r_n = {self.params.nose_radius_m:g} m")
        fig.tight_layout()
        save_figure(fig, context.run_dir / f"atlas_{name}.png")
