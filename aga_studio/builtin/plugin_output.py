"""What a plugin returns is checked where aga-studio receives it (aga_studio.contracts says what
each result must hold): finite numbers, the shapes asked for, the ranges the contract states.

A failed check is a PluginOutputError naming the plugin, the field and what was found. The
coupled evaluation turns it into an infeasible row (an optimization or a batch goes on); a study
of one design or one polar turns it into a one-line error with exit status 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from aga_studio.contracts import Shape
from aga_studio.physics.aerodynamics import AeroCoefficients
from aga_studio.physics.atmosphere import AtmosphereState
from aga_studio.physics.gas.tables import FlowTables
from aga_studio.physics.glide import GlideResult
from aga_studio.physics.heating import HeatingResult

#: violation of a design whose evaluation a plugin could not complete (no smoother measure)
PLUGIN_FAILURE_VIOLATION = 1.0e6

T = TypeVar("T")


class PluginOutputError(ValueError):
    """A plugin returned something its contract does not allow, or raised."""

    def __init__(self, plugin: str, message: str):
        super().__init__(f"{plugin}: {message}")
        self.plugin = plugin


def call_plugin(plugin: str, function: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """function(*args, **kwargs); any exception becomes a PluginOutputError naming the plugin."""
    try:
        return function(*args, **kwargs)
    except PluginOutputError:
        raise
    except Exception as error:  # a plugin's bug must not take the run down with a traceback
        text = " ".join(str(error).split())
        raise PluginOutputError(plugin, f"raised {type(error).__name__}: {text}") from error


def _array(plugin: str, name: str, value: Any, shape: tuple[int, ...] | None = None,
           minimum: float | None = None, strict: bool = False) -> np.ndarray:
    if value is None:
        raise PluginOutputError(plugin, f"{name} is missing (None)")
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PluginOutputError(plugin, f"{name} is {value!r}, not numbers") from None
    if shape is not None and array.shape != shape:
        raise PluginOutputError(plugin, f"{name} has shape {array.shape}, expected {shape}")
    bad = ~np.isfinite(array)
    if np.any(bad):
        index = np.unravel_index(int(np.argmax(bad)), array.shape) if array.ndim else ()
        where = f" at index {tuple(int(i) for i in index)}" if array.ndim else ""
        raise PluginOutputError(plugin, f"{name} = {float(array[index])!r}{where}: must be "
                                "finite")
    if minimum is not None:
        low = array <= minimum if strict else array < minimum
        if np.any(low):
            index = np.unravel_index(int(np.argmax(low)), array.shape) if array.ndim else ()
            where = f" at index {tuple(int(i) for i in index)}" if array.ndim else ""
            relation = ">" if strict else ">="
            raise PluginOutputError(plugin, f"{name} = {float(array[index])!r}{where}: must be "
                                    f"{relation} {minimum:g}")
    return array


def _number(plugin: str, name: str, value: Any, minimum: float | None = None,
            strict: bool = False) -> float:
    return float(_array(plugin, name, value, (), minimum, strict))


def check_shape(plugin: str, shape: Shape) -> Shape:
    """A built shape: infeasible with a reason and a violation, or feasible with a mesh and
    finite positive quantities."""
    feasible = getattr(shape, "feasible", None)
    if not isinstance(feasible, bool | np.bool_):
        raise PluginOutputError(plugin, f"feasible is {feasible!r}, expected True or False")
    if not feasible:
        _number(plugin, "violation", getattr(shape, "violation", None), 0.0, strict=True)
        if not isinstance(getattr(shape, "infeasible_reason", None), str):
            raise PluginOutputError(plugin, "infeasible_reason must be a string")
        return shape
    mesh = getattr(shape, "mesh", None)
    if mesh is None or getattr(mesh, "n_panels", 0) == 0:
        raise PluginOutputError(plugin, "mesh is empty or missing on a feasible shape")
    for name in ("volume_m3", "reference_area_m2", "length_m"):
        _number(plugin, name, getattr(shape, name, None), 0.0, strict=True)
    return shape


def check_coefficients(plugin: str, coefficients: AeroCoefficients,
                       alpha_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(C_L, C_D) of a polar: arrays of the angles' shape, finite, C_D > 0."""
    if not isinstance(coefficients, AeroCoefficients):
        raise PluginOutputError(plugin, f"polar returned {type(coefficients).__name__}, "
                                "expected AeroCoefficients")
    shape = np.shape(alpha_rad)
    cl = _array(plugin, "cl", coefficients.cl, shape)
    cd = _array(plugin, "cd", coefficients.cd, shape, 0.0, strict=True)
    return cl, cd


def check_heating(plugin: str, result: HeatingResult, shape: tuple[int, ...] = ()
                  ) -> HeatingResult:
    """Heat fluxes finite and >= 0, wall temperatures finite and > 0, of the inputs' shape."""
    for name in ("q_total_w_cm2", "q_conv_w_cm2", "q_rad_w_cm2"):
        _array(plugin, name, getattr(result, name, None), shape, 0.0)
    _array(plugin, "wall_temperature_k", getattr(result, "wall_temperature_k", None), shape,
           0.0, strict=True)
    _array(plugin, "margin_k", getattr(result, "margin_k", None), shape)
    return result


def check_glide(plugin: str, glide: GlideResult) -> GlideResult:
    """A flown pass: feasible with finite results, or infeasible with a reason and violation."""
    feasible = getattr(glide, "feasible", None)
    if not isinstance(feasible, bool | np.bool_):
        raise PluginOutputError(plugin, f"feasible is {feasible!r}, expected True or False")
    if not feasible:
        _number(plugin, "violation", glide.violation, 0.0, strict=True)
        return glide
    for name in ("v_s_plus_m_s", "v_inf_plus_m_s", "time_in_atmosphere_s", "cl_required_max"):
        _number(plugin, name, getattr(glide, name, None), 0.0)
    for name in ("bending_deg", "atmospheric_bending_deg"):
        _number(plugin, name, getattr(glide, name, None))
    return glide


def check_tables(plugin: str, tables: FlowTables) -> FlowTables:
    """Gas tables: a FlowTables with a finite C_p,max > 0 and detachment angle in (0, 90 deg]."""
    if not isinstance(tables, FlowTables):
        raise PluginOutputError(plugin, f"tables returned {type(tables).__name__}, expected "
                                "FlowTables")
    _number(plugin, "stagnation.cp_max", tables.cp_max, 0.0, strict=True)
    theta_max = _number(plugin, "theta_max", tables.theta_max, 0.0, strict=True)
    if theta_max > math.pi / 2:
        raise PluginOutputError(plugin, f"theta_max = {theta_max!r} rad: must be <= pi/2")
    return tables


def check_atmosphere(plugin: str, state: AtmosphereState, altitude_m: float) -> AtmosphereState:
    """Density, pressure and temperature at one altitude: finite and > 0."""
    for name in ("density_kg_m3", "pressure_pa", "temperature_k"):
        value = _array(plugin, name, getattr(state, name, None), minimum=0.0, strict=True)
        if value.size != 1:
            raise PluginOutputError(plugin, f"{name} has {value.size} values for one altitude "
                                    f"({altitude_m:g} m)")
    return state


def finite_or_nan(value: float) -> float:
    """A value for a result column: itself if finite, else NaN (never inf in a table)."""
    return value if math.isfinite(value) else math.nan
