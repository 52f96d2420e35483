"""Compiled (numba) Newton iteration of
:func:`aga_studio.physics.heating.radiative_equilibrium_wall_temperature_k`: the numpy code it
replaced, step for step (the same operations in the same order), without an array pass per
operation: a leading edge of some 3 000 panels in tens of microseconds."""

from __future__ import annotations

import math

import numba

from .compiled import compile_cached

_f8_1d = numba.types.Array(numba.float64, 1, "C", readonly=True)
_SIGNATURE = numba.boolean(_f8_1d, _f8_1d, _f8_1d, numba.float64, numba.int64,
                           numba.types.Array(numba.float64, 1, "C"))


def _wall_temperature(q_total, eps_sigma, slope, tolerance_k, max_iterations, out):
    """out[k]: the root of eps_sigma T^4 + slope T = q_total (W/m^2, K); False if some element
    did not converge in max_iterations (a NaN input stays NaN, as in numpy). Every element takes
    the same number of steps, until the largest is below the tolerance: the loop over the
    elements has no branches and vectorizes (an element that stopped on its own was 4x slower)."""
    n = q_total.size
    for k in range(n):  # the upper bound: Newton descends from it monotonically
        out[k] = math.sqrt(math.sqrt(q_total[k] / eps_sigma[k]))
    for _ in range(max_iterations):
        pending = 0
        for k in range(n):
            t = out[k]
            t_sq = t * t
            residual = eps_sigma[k] * t_sq * t_sq + slope[k] * t - q_total[k]
            derivative = 4.0 * eps_sigma[k] * t_sq * t + slope[k]
            step = residual / derivative if derivative > 0.0 else 0.0
            out[k] = t - step
            pending += not abs(step) < tolerance_k
        if pending == 0:
            return True
    return False


wall_temperature_compiled = compile_cached(_SIGNATURE, _wall_temperature)
