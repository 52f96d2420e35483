"""Thermal history of any trajectory table with the configured heating plugin and material: the
adapter between tables and plugins and the vectorized physics of aga_studio.physics.thermal.

    from aga_studio.api import compose, design_evaluator
    from aga_studio.builtin.thermal import VehicleThermal
    run = compose("mars_design", ["+design.altitude_m=30000"])
    evaluator = design_evaluator(run, altitudes_m=(30000.0,))
    row, glide = evaluator.evaluate(design, with_history=True)
    vehicle = VehicleThermal.from_design(evaluator, design)
    frame = vehicle.history_frame(glide_history_table, altitude_m=design["altitude_m"])

A trajectory table needs the columns time_s (s, increasing), speed_m_s, altitude_m (or one
altitude for the whole table, as the equilibrium glide flies) and the lift coefficient cl (any
sign: negative lift is the vehicle flying upside down, its windward side is still the lower
surface) or angle_of_attack_deg. The angle of attack is the vehicle's polar C_L(alpha) (the
aerodynamics plugin on the study's alpha grid, DesignEvaluator.polar) inverted at |cl|, with the
polar computed at the evaluator's altitude nodes (each at the entry speed of that altitude, as the
refinement's vehicle model samples it) and interpolated linearly in altitude between them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aga_studio.builtin.evaluation import DesignEvaluator
from aga_studio.contracts import HeatingModel, Material
from aga_studio.errors import RunFailed, UserInputError
from aga_studio.physics import thermal
from aga_studio.physics.heating import W_PER_CM2, HeatingResult
from aga_studio.physics.mesh import PanelMesh

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

REGION_NAMES = ("stagnation", "leading_edge", "centerline")
HISTORY_UNITS = {"margin_k": "K", "region": "", "vehicle": ""}
PEAK_UNITS = {"heat_load_j_m2": "J/m^2", "heat_load_max_j_m2": "J/m^2"}
_RESULT_FIELDS = ("q_conv_w_m2", "q_rad_w_m2", "q_total_w_m2", "wall_temperature_k")


def polar_span_m(altitudes_m, step_m: float) -> list[float]:
    """The altitude span of the gas-table grid for a trajectory's polars: its altitudes widened
    to multiples of the step (the nodes the studies use, so that every path gives the same angle
    of attack); one altitude: that altitude itself (the polar exactly there)."""
    h = np.asarray(altitudes_m, dtype=float)
    if np.ptp(h) == 0.0:
        return [float(h[0]), float(h[0])]
    return [step_m * math.floor(h.min() / step_m), step_m * math.ceil(h.max() / step_m)]


def required_columns(columns: Sequence[str], altitude_given: bool) -> list[str]:
    """The columns a trajectory table lacks (empty: usable)."""
    have = set(columns)
    missing = [c for c in ("time_s", "speed_m_s") if c not in have]
    if "altitude_m" not in have and not altitude_given:
        missing.append("altitude_m")
    if "cl" not in have and "angle_of_attack_deg" not in have:
        missing.append("cl (or angle_of_attack_deg)")
    return missing


def check_trajectory_columns(columns: Sequence[str], source: str, altitude_given: bool) -> None:
    missing = required_columns(columns, altitude_given)
    if missing:
        raise UserInputError(f"{source}: trajectory table misses column(s) {', '.join(missing)};"
                             " needs time_s, speed_m_s, altitude_m (or one altitude given) and "
                             "cl or angle_of_attack_deg")


def _checked(result: object, shape: tuple[int, ...], plugin: str, method: str) -> HeatingResult:
    """The plugin's result if it is what the HeatingModel contract promises (finite arrays of the
    broadcast shape); else RunFailed naming the plugin, method and field."""
    if not isinstance(result, HeatingResult):
        raise RunFailed(f"heating plugin {plugin!r}: {method} returned "
                        f"{type(result).__name__}, not a HeatingResult")
    for field in _RESULT_FIELDS:
        value = np.asarray(getattr(result, field))
        if value.shape != shape:
            raise RunFailed(f"heating plugin {plugin!r}: {method} returned {field} of shape "
                            f"{value.shape}, expected {shape}")
        if not np.all(np.isfinite(value)):
            raise RunFailed(f"heating plugin {plugin!r}: {method} returned non-finite {field}")
    return result


@dataclass(frozen=True)
class BoundHeating:
    """The heating plugin bound to a material and the vehicle's radii: the three callables the
    physics layer takes, each checked where received."""

    heating: HeatingModel
    material: Material
    nose_radius_m: float
    leading_edge_radius_m: float

    @property
    def _name(self) -> str:
        return type(self.heating).__name__

    def stagnation(self, density, speed):
        shape = np.broadcast_shapes(np.shape(density), np.shape(speed))
        return _checked(self.heating.stagnation(density, speed, self.nose_radius_m,
                                                self.material), shape, self._name, "stagnation")

    def leading_edge(self, density, speed, sweep_rad, x_m, angle_of_attack_rad):
        shape = np.broadcast_shapes(*(np.shape(a) for a in (density, speed, sweep_rad, x_m,
                                                            angle_of_attack_rad)))
        return _checked(self.heating.leading_edge(
            density, speed, self.leading_edge_radius_m, sweep_rad, x_m, angle_of_attack_rad,
            self.material), shape, self._name, "leading_edge")

    def flat_plate(self, density, speed, x_m, incidence_rad):
        shape = np.broadcast_shapes(*(np.shape(a) for a in (density, speed, x_m, incidence_rad)))
        return _checked(self.heating.centerline(density, speed, x_m, incidence_rad,
                                                self.material), shape, self._name, "centerline")

    def callables(self) -> dict:
        return {"stagnation_heating": self.stagnation, "leading_edge_heating": self.leading_edge,
                "flat_plate_heating": self.flat_plate}


class VehicleThermal:
    """One vehicle's thermal model: its mesh and stations, its polar for the angle of attack, the
    heating plugin bound to the material. Build with from_design (a waverider design vector) or
    from_shape (any shape with mesh and reference_area_m2, e.g. a mesh file)."""

    def __init__(self, evaluator: DesignEvaluator, shape, nose_radius_m: float,
                 leading_edge_stations: int = 50, centerline_stations: int = 50):
        self.evaluator = evaluator
        self.shape = shape
        self.mesh: PanelMesh = shape.mesh
        self.nose_radius_m = float(nose_radius_m)
        try:
            self.edge = thermal.leading_edge_stations(self.mesh, leading_edge_stations)
            self.centerline = thermal.centerline_stations(self.mesh, centerline_stations)
        except thermal.MissingRegionError as error:
            raise UserInputError(str(error)) from None
        # the paper blunts nose and leading edge with the same radius r_n (section II.B)
        self.heating = BoundHeating(evaluator.heating, evaluator.material, self.nose_radius_m,
                                    self.nose_radius_m)
        self._polars: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    @classmethod
    def from_design(cls, evaluator: DesignEvaluator, design: Mapping[str, float],
                    **stations) -> VehicleThermal:
        shape = evaluator.shape(evaluator.problem.complete(design))
        if not shape.feasible:
            raise UserInputError(f"design: infeasible vehicle ({shape.infeasible_reason})")
        return cls(evaluator, shape, float(shape.nose_radius_m), **stations)

    @property
    def max_temperature_k(self) -> float:
        return float(self.evaluator.material.max_temperature_k)

    # --- angle of attack from the lift coefficient --------------------------------------------
    def _polar(self, altitude_m: float) -> tuple[np.ndarray, np.ndarray]:
        """C_L over the alpha grid at one altitude (cached), as the refinement samples it."""
        if altitude_m not in self._polars:
            ev = self.evaluator
            state = ev.atmosphere.state(np.array([altitude_m]))
            cl, _ = ev.polar(self.shape, altitude_m, float(state.density_kg_m3[0]),
                             float(state.temperature_k[0]), ev.scenario.entry_speed_m_s(altitude_m))
            if not np.all(np.diff(cl) > 0):
                raise RunFailed(f"the polar at {altitude_m:.0f} m is not monotone in C_L: no "
                                "angle of attack for a given C_L")
            self._polars[altitude_m] = (np.asarray(cl, dtype=float), self.evaluator.alpha_rad)
        return self._polars[altitude_m]

    def angle_of_attack_rad(self, altitude_m, cl) -> np.ndarray:
        """alpha at each node from |C_L| (clamped to the alpha grid), linear in altitude between
        the evaluator's altitude nodes; one altitude: the polar at that altitude itself."""
        h = np.asarray(altitude_m, dtype=float)
        lift = np.abs(np.asarray(cl, dtype=float))
        if np.ptp(h) == 0.0:
            cl_grid, alpha = self._polar(float(h[0]))
            return np.interp(lift, cl_grid, alpha)
        nodes = self.evaluator.grid.altitudes_m
        low = max(0, int(np.searchsorted(nodes, h.min(), side="right")) - 1)
        high = min(nodes.size, int(np.searchsorted(nodes, h.max(), side="left")) + 1)
        nodes = nodes[low:high]
        if nodes.size == 1:
            cl_grid, alpha = self._polar(float(nodes[0]))
            return np.interp(lift, cl_grid, alpha)
        per_node = np.array([np.interp(lift, *self._polar(float(node))) for node in nodes])
        index = np.clip(np.searchsorted(nodes, h) - 1, 0, nodes.size - 2)
        weight = np.clip((h - nodes[index]) / (nodes[index + 1] - nodes[index]), 0.0, 1.0)
        columns = np.arange(h.size)
        return (1.0 - weight) * per_node[index, columns] + weight * per_node[index + 1, columns]

    # --- histories ----------------------------------------------------------------------------
    def history(self, trajectory: pd.DataFrame, altitude_m: float | None = None,
                source: str = "trajectory") -> tuple[thermal.ThermalHistory, np.ndarray]:
        """ThermalHistory of a trajectory table, and the altitude of each node (m)."""
        check_trajectory_columns(list(trajectory.columns), source, altitude_m is not None)
        time = trajectory["time_s"].to_numpy(dtype=float)
        if time.size < 2 or not np.all(np.diff(time) > 0):
            raise UserInputError(f"{source}: time_s must increase over at least 2 rows")
        if "altitude_m" in trajectory:
            h = trajectory["altitude_m"].to_numpy(dtype=float)
        else:
            assert altitude_m is not None  # check_trajectory_columns asked for one
            h = np.full(time.size, float(altitude_m))
        speed = trajectory["speed_m_s"].to_numpy(dtype=float)
        if "angle_of_attack_deg" in trajectory:
            alpha = np.radians(trajectory["angle_of_attack_deg"].to_numpy(dtype=float))
        else:
            alpha = self.angle_of_attack_rad(h, trajectory["cl"].to_numpy(dtype=float))
        for name, values in (("altitude_m", h), ("speed_m_s", speed)):
            if not np.all(np.isfinite(values)) or np.any(values < 0):
                raise UserInputError(f"{source}: {name} must be finite and >= 0")
        rho = self.evaluator.atmosphere.state(h).density_kg_m3
        return thermal.thermal_history(time, rho, speed, alpha, self.edge, self.centerline,
                                       **self.heating.callables()), h

    def history_frame(self, trajectory: pd.DataFrame, vehicle: str = "vehicle",
                      altitude_m: float | None = None, source: str = "trajectory"
                      ) -> pd.DataFrame:
        """The long-format temperature history of a trajectory table (the columns of
        temperature_history.parquet)."""
        history, h = self.history(trajectory, altitude_m, source)
        speed = trajectory["speed_m_s"].to_numpy(dtype=float)
        return history_frame(vehicle, history, h, speed, self.max_temperature_k)

    def surface(self, density_kg_m3: float, speed_m_s: float,
                angle_of_attack_rad: float) -> thermal.SurfaceField:
        return thermal.surface_field(self.mesh, self.edge, density_kg_m3, speed_m_s,
                                     angle_of_attack_rad, **self.heating.callables(),
                                     min_running_length_m=self.nose_radius_m)


def _stations(history: thermal.ThermalHistory) -> dict[str, np.ndarray]:
    return {"stagnation": np.zeros(1), "leading_edge": history.leading_edge_stations.coordinate_m,
            "centerline": history.centerline_stations.x_m}


def _region_results(history: thermal.ThermalHistory) -> dict[str, HeatingResult]:
    return {"stagnation": history.stagnation, "leading_edge": history.leading_edge,
            "centerline": history.centerline}


def _as_2d(result: HeatingResult, field: str) -> np.ndarray:
    value = np.asarray(getattr(result, field), dtype=float)
    return value[:, None] if value.ndim == 1 else value


def history_frame(vehicle: str, history: thermal.ThermalHistory, altitude_m: np.ndarray,
                  speed_m_s: np.ndarray, max_temperature_k: float) -> pd.DataFrame:
    """Long format: one row per node, region and station."""
    import pandas as pd

    frames = []
    n = history.time_s.size
    stations = _stations(history)
    for region, result in _region_results(history).items():
        s = stations[region]
        count = s.size

        def per_node(values, count=count):
            return np.repeat(np.asarray(values, dtype=float), count)

        t_w = _as_2d(result, "wall_temperature_k").ravel()
        frames.append(pd.DataFrame({
            "vehicle": vehicle, "node": np.repeat(np.arange(n), count),
            "time_s": per_node(history.time_s), "altitude_m": per_node(altitude_m),
            "speed_m_s": per_node(speed_m_s),
            "angle_of_attack_deg": per_node(np.degrees(history.angle_of_attack_rad)),
            "region": region, "station_m": np.tile(s, n),
            "q_conv_w_cm2": _as_2d(result, "q_conv_w_m2").ravel() / W_PER_CM2,
            "q_rad_w_cm2": _as_2d(result, "q_rad_w_m2").ravel() / W_PER_CM2,
            "q_total_w_cm2": _as_2d(result, "q_total_w_m2").ravel() / W_PER_CM2,
            "wall_temp_k": t_w, "margin_k": max_temperature_k - t_w}))
    return pd.concat(frames, ignore_index=True)


def peak_rows(vehicle: str, history: thermal.ThermalHistory, altitude_m: np.ndarray,
              speed_m_s: np.ndarray, max_temperature_k: float) -> list[dict]:
    """Per region: peak T_w, where (station) and when (time, altitude, speed), the longest time
    any station spends above T_max, and the integrated heat load (J/m^2) at the hottest station
    and the largest over the stations."""
    rows = []
    time = history.time_s
    stations = _stations(history)
    for region, result in _region_results(history).items():
        t_w = _as_2d(result, "wall_temperature_k")
        q = _as_2d(result, "q_total_w_m2")
        node, station = np.unravel_index(int(np.argmax(t_w)), t_w.shape)
        loads = thermal.heat_load_j_m2(time, q)
        above = thermal.time_above_s(time, t_w, max_temperature_k)
        peak = float(t_w[node, station])
        rows.append({
            "vehicle": vehicle, "region": region, "peak_wall_temp_k": peak,
            "peak_margin_k": max_temperature_k - peak,
            "excess_over_max_temperature_k": peak - max_temperature_k,
            "peak_exceeds_max_temperature": float(peak > max_temperature_k),
            "peak_station_m": float(stations[region][station]),
            "peak_time_s": float(time[node]), "peak_node": int(node),
            "peak_altitude_m": float(altitude_m[node]), "peak_speed_m_s": float(speed_m_s[node]),
            "peak_q_total_w_cm2": float(q[node, station]) / W_PER_CM2,
            "time_above_max_temperature_s": float(np.max(above)),
            "heat_load_j_m2": float(loads[station]), "heat_load_max_j_m2": float(np.max(loads))})
    return rows


def leading_edge_profile(vehicle: str, history: thermal.ThermalHistory) -> pd.DataFrame:
    """Peak-over-time T_w along the leading edge, station 0 = the stagnation point."""
    import pandas as pd

    stagnation = float(np.max(history.stagnation.wall_temperature_k))
    edge = np.max(np.asarray(history.leading_edge.wall_temperature_k), axis=0)
    coordinate = history.leading_edge_stations.coordinate_m
    return pd.DataFrame({"vehicle": vehicle, "station_m": np.concatenate([[0.0], coordinate]),
                         "sweep_deg": np.concatenate(
                             [[0.0], np.degrees(history.leading_edge_stations.sweep_rad)]),
                         "peak_wall_temp_k": np.concatenate([[stagnation], edge])})


# --- figures -------------------------------------------------------------------------------------
def temperature_maps(vehicle: str, history: thermal.ThermalHistory, max_temperature_k: float,
                     run_dir: Path) -> list[Path]:
    """Figs. 14-17: leading-edge (station 0 = stagnation point) and ventral-centerline T_w over
    time and station, filled contours with the T_max contour drawn."""
    from aga_studio.builtin.figures import pyplot, save_figure

    plt = pyplot()

    edge_s = np.concatenate([[0.0], history.leading_edge_stations.coordinate_m])
    edge_t = np.column_stack([np.asarray(history.stagnation.wall_temperature_k),
                              np.asarray(history.leading_edge.wall_temperature_k)])
    maps = (("leading_edge", edge_s, edge_t, "leading-edge coordinate (0 = stagnation point), m"),
            ("centerline", history.centerline_stations.x_m,
             np.asarray(history.centerline.wall_temperature_k),
             "ventral centerline, distance from the nose, m"))
    paths = []
    for name, station, values, label in maps:
        fig, ax = plt.subplots(figsize=(7.0, 4.6))
        levels = np.linspace(np.nanmin(values), max(np.nanmax(values), max_temperature_k), 25)
        filled = ax.contourf(history.time_s, station, values.T, levels=levels, cmap="inferno")
        fig.colorbar(filled, ax=ax, label="wall temperature $T_w$, K")
        if np.nanmax(values) > max_temperature_k:
            line = ax.contour(history.time_s, station, values.T, levels=[max_temperature_k],
                              colors="cyan", linewidths=1.6)
            ax.clabel(line, fmt=f"T_max {max_temperature_k:.0f} K", fontsize=8)
        if name == "leading_edge":  # linear up to the first stations: the nose region visible
            ax.set_yscale("symlog", linthresh=max(2.0 * float(station[1]), 1e-3))
        title = {"leading_edge": "leading-edge", "centerline": "ventral-centerline"}[name]
        ax.set(xlabel="time, s", ylabel=label, title=f"{vehicle} {title} temperature "
               f"(peak {np.nanmax(values):.0f} K, T_max {max_temperature_k:.0f} K)")
        fig.tight_layout()
        paths.append(save_figure(fig, run_dir / f"temperature_{name}_{vehicle}.png"))
    return paths


def surface_views(mesh: PanelMesh, field: thermal.SurfaceField, max_temperature_k: float,
                  title: str, path: Path) -> Path:
    """Planform, side and base views coloured by T_w (grey: not modelled), T_max marked on the
    colour bar."""
    from aga_studio.builtin.figures import AXIS_NAMES, VIEWS, pyplot, save_figure

    plt = pyplot()
    from matplotlib.collections import PolyCollection

    values = field.wall_temperature_k
    finite = np.isfinite(values)
    top = max(float(np.nanmax(values)), max_temperature_k) if finite.any() else max_temperature_k
    norm = plt.Normalize(float(np.nanmin(values)) if finite.any() else 0.0, top)
    cmap = plt.get_cmap("inferno")
    colors = np.where(finite[:, None], cmap(norm(np.nan_to_num(values))), (0.75, 0.75, 0.75, 1.0))
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.6), gridspec_kw={"width_ratios": [3, 3, 1.3]})
    triangles = mesh.vertices[mesh.faces]
    for ax, (view, h, v, depth, sign) in zip(axes, VIEWS, strict=True):
        # the planform is seen from below here: the windward (lower) side is the hot one
        if depth == 2:
            sign, view = -1.0, "planform (from below)"
        order = np.argsort(sign * triangles[:, :, depth].mean(axis=1))
        ax.add_collection(PolyCollection(triangles[order][:, :, [h, v]], facecolors=colors[order],
                                         edgecolors=colors[order], linewidths=0.3))
        ax.set_xlim(triangles[:, :, h].min(), triangles[:, :, h].max())
        ax.set_ylim(triangles[:, :, v].min(), triangles[:, :, v].max())
        ax.set_aspect("equal")
        ax.set(xlabel=AXIS_NAMES[h], ylabel=AXIS_NAMES[v], title=view)
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.9,
                       label="wall temperature $T_w$, K (grey: leeward/base, not modelled)")
    bar.ax.axhline(max_temperature_k, color="cyan", lw=2)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, crop=True)  # laid out by the crop (the colour bar's axes)


def field_file_stem(time_s: float) -> str:
    return f"temperature_t{int(math.floor(time_s + 0.5))}"
