"""What a plugin returns is checked where aga-studio receives it (aga_studio.contracts says what
each result must hold): finite numbers, the shapes asked for, the ranges the contract states.

A failed check is a PluginOutputError naming the plugin, the field and what was found. The
coupled evaluation turns it into an infeasible row (an optimization or a batch goes on); a study
of one design or one polar turns it into a one-line error with exit status 1. A plugin that
raises ModelDomainError (an input outside its validity) makes an infeasible row too; any other
exception of a plugin is a bug and fails the run (PluginFailed).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from aga_studio.builtin.executors import report_activity
from aga_studio.contracts import (
    AtmosphereModel,
    ModelDomainError,
    PointMassAerodynamics,
    PointMassHeating,
    Shape,
)
from aga_studio.errors import PluginFailed
from aga_studio.physics.aerodynamics import AeroCoefficients
from aga_studio.physics.atmosphere import AtmosphereState
from aga_studio.physics.gas.tables import FlowTables
from aga_studio.physics.glide import GlideResult
from aga_studio.physics.heating import HeatingResult

#: violation of a design whose evaluation a plugin could not complete (no smoother measure)
PLUGIN_FAILURE_VIOLATION = 1.0e6

T = TypeVar("T")


class PluginOutputError(ValueError):
    """A plugin returned something its contract does not allow."""

    def __init__(self, plugin: str, message: str):
        super().__init__(f"{plugin}: {message}")
        self.plugin = plugin
        self.message = message

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.plugin, self.message)


class OutsideValidity(PluginOutputError):
    """A plugin said (ModelDomainError) that its input is outside its model's validity."""

    def __init__(self, plugin: str, message: str, violation: float | None = None):
        super().__init__(plugin, message)
        self.violation = PLUGIN_FAILURE_VIOLATION if violation is None else violation

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.plugin, self.message, self.violation)


def call_plugin(plugin: str, function: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """function(*args, **kwargs) of the plugin named `plugin` (told to the executor, so that a
    worker that dies in it names it). A ModelDomainError becomes an OutsideValidity naming the
    plugin (the design is infeasible); any other exception a PluginFailed naming the plugin (a
    bug: the run fails, the traceback in its log)."""
    report_activity(plugin)
    try:
        return function(*args, **kwargs)
    except (PluginOutputError, PluginFailed):
        raise  # already named by a plugin call inside this one
    except ModelDomainError as error:
        raise OutsideValidity(plugin, f"outside the model's validity: {error.reason}",
                              error.violation) from error
    except Exception as error:
        text = " ".join(str(error).split())
        raise PluginFailed(plugin, f"{type(error).__name__}: {text}" if text
                           else type(error).__name__) from error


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
    # one reduction each on the common path (no mask): some 30 checks per design evaluation
    if not np.isfinite(array).all():
        bad = ~np.isfinite(array)
        index = np.unravel_index(int(np.argmax(bad)), array.shape) if array.ndim else ()
        where = f" at index {tuple(int(i) for i in index)}" if array.ndim else ""
        raise PluginOutputError(plugin, f"{name} = {float(array[index])!r}{where}: must be "
                                "finite")
    if minimum is not None:
        lowest = array.min(initial=math.inf)
        if lowest <= minimum if strict else lowest < minimum:
            low = array <= minimum if strict else array < minimum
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
    for name in ("q_total_w_m2", "q_conv_w_m2", "q_rad_w_m2"):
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


def _filled(plugin: str, name: str, value: Any, shape: tuple[int, ...],
            minimum: float | None = None, strict: bool = False) -> np.ndarray:
    """A numeric model output of the arguments' shape (a number stands for all of them)."""
    array = _array(plugin, name, value, minimum=minimum, strict=strict)
    if array.shape == ():
        return np.full(shape, float(array))
    return _array(plugin, name, array, shape)


def _same_symbolically(plugin: str, names: tuple[str, ...], function: Callable[..., Any],
                       arguments: tuple[np.ndarray, ...], numeric: tuple[np.ndarray, ...]
                       ) -> None:
    """The model's casadi expressions (function(*symbols, casadi)) are scalars whose values at
    the arguments equal its numpy values: the optimizer gets the model that was checked."""
    import casadi as ca

    symbols = [ca.SX.sym(f"x{i}") for i in range(len(arguments))]
    result = call_plugin(plugin, function, *symbols, ca)
    outputs = result if len(names) > 1 else (result,)
    if not isinstance(outputs, tuple | list) or len(outputs) != len(names):
        raise PluginOutputError(plugin, f"returned {result!r} with ops=casadi, expected "
                                f"{', '.join(names)}")
    expressions = []
    for name, value in zip(names, outputs, strict=True):
        if not isinstance(value, ca.SX | float | int) or ca.SX(value).shape != (1, 1):
            raise PluginOutputError(plugin, f"{name} with ops=casadi is {type(value).__name__}"
                                    f" {getattr(value, 'shape', '')}, expected a casadi scalar "
                                    "(use ops.FUNCTION, not numpy's)")
        expressions.append(ca.SX(value))
    evaluate = call_plugin(plugin, ca.Function, "model", symbols, expressions)
    values = evaluate.map(arguments[0].size)(*(a.reshape(1, -1) for a in arguments))
    values = values if isinstance(values, tuple | list) else (values,)
    for name, symbolic, expected in zip(names, values, numeric, strict=True):
        got = np.asarray(symbolic, dtype=float).ravel()
        close = np.isclose(got, expected.ravel(), rtol=1e-9, atol=1e-12 * np.max(np.abs(expected)))
        if not np.all(close):
            i = int(np.argmin(close))
            at = ", ".join(f"{a.ravel()[i]:.6g}" for a in arguments)
            raise PluginOutputError(plugin, f"{name} with ops=casadi ({got[i]:.6g}) differs "
                                    f"from ops=numpy ({expected.ravel()[i]:.6g}) at ({at})")


def check_point_mass_aerodynamics(plugin: str, model: PointMassAerodynamics,
                                  alpha_rad: np.ndarray) -> None:
    """C_L and C_D at the angles alpha_rad (A,): finite, C_D > 0, and the casadi expressions
    equal to the numbers (PointMassAerodynamics)."""
    alpha = np.asarray(alpha_rad, dtype=float)
    result = call_plugin(plugin, model.coefficients, alpha, np)
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise PluginOutputError(plugin, f"coefficients returned {type(result).__name__}, "
                                "expected (C_L, C_D)")
    cl = _filled(plugin, "C_L", result[0], alpha.shape)
    cd = _filled(plugin, "C_D", result[1], alpha.shape, 0.0, strict=True)
    _same_symbolically(plugin, ("C_L", "C_D"), model.coefficients, (alpha,), (cl, cd))


def check_point_mass_heating(plugin: str, model: PointMassHeating, density_kg_m3: np.ndarray,
                             speed_m_s: np.ndarray, alpha_rad: np.ndarray) -> None:
    """q at the points (density, speed, alpha) (arrays of one shape): finite, >= 0, and the
    casadi expression equal to the numbers (PointMassHeating)."""
    arguments = tuple(np.asarray(a, dtype=float) for a in (density_kg_m3, speed_m_s, alpha_rad))
    q = _filled(plugin, "heat flux", call_plugin(plugin, model.heat_flux_w_m2, *arguments, np),
                arguments[0].shape, 0.0)
    _same_symbolically(plugin, ("heat flux",), model.heat_flux_w_m2, arguments, (q,))


def has_density_expression(plugin: str, atmosphere: AtmosphereModel,
                           altitude_m: np.ndarray) -> bool:
    """Whether the atmosphere gives its density in closed form (density_expression); if it
    does, the values at the altitudes must be finite, > 0, state()'s (rel 1e-9) and those of its
    casadi expression."""
    h = np.asarray(altitude_m, dtype=float)
    value = call_plugin(plugin, atmosphere.density_expression, h, np)
    if value is None:
        return False
    rho = _filled(plugin, "density_expression", value, h.shape, 0.0, strict=True)
    state = _array(plugin, "density_kg_m3", call_plugin(plugin, atmosphere.state,
                                                        h).density_kg_m3, h.shape)
    differs = ~np.isclose(rho, state, rtol=1e-9, atol=0.0)
    if np.any(differs):
        i = int(np.argmax(differs))
        raise PluginOutputError(plugin, f"density_expression ({rho[i]:.6g} kg/m^3) differs from "
                                f"state() ({state[i]:.6g} kg/m^3) at {h[i]:g} m")
    _same_symbolically(plugin, ("density_expression",), atmosphere.density_expression, (h,),
                       (rho,))
    return True


def finite_or_nan(value: float) -> float:
    """A value for a result column: itself if finite, else NaN (never inf in a table)."""
    return value if math.isfinite(value) else math.nan
