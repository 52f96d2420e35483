"""Smooth (C^2) models for derivative-based trajectory optimizers.

Plugins give numbers; an NLP needs twice-differentiable functions with exact derivatives. A
SmoothTable holds samples of a model on a grid and gives the cubic B-spline through them as a
casadi Function; smooth_abs rounds off the cusp of |x|.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # casadi (~0.2 s) is imported by the functions that build expressions
    import casadi as ca


@dataclass(frozen=True)
class SmoothTable:
    """Samples of a smooth model on a grid (one array of nodes per dimension; values shaped
    like the grid) and the cubic B-spline through them (casadi, C^2)."""

    grids: tuple[np.ndarray, ...]
    values: np.ndarray

    def spline(self, name: str) -> ca.Function:
        import casadi as ca

        return ca.interpolant(name, "bspline", [list(map(float, g)) for g in self.grids],
                              np.asarray(self.values, dtype=float).ravel(order="F").tolist())

    def clamp(self, dimension: int, value):
        import casadi as ca

        grid = self.grids[dimension]
        return ca.fmin(ca.fmax(value, float(grid[0])), float(grid[-1]))


def exp_of_spline(table: SmoothTable, name: str) -> Callable[[Any, Any], Any]:
    """(x, ops) -> exp(spline(x)) of a 1-D table of a logarithm (log density over altitude), x
    clamped to the grid: a model function for casadi expressions (ops is casadi)."""
    spline = table.spline(name)

    def value(x, ops):
        return ops.exp(spline(table.clamp(0, x)))

    return value


def smooth_abs(x, width):
    """|x|, exact for |x| >= width and the even quartic 3w/8 + 3x^2/(4w) - x^4/(8w^3) inside,
    which matches |x| in value, slope and curvature at +-width (C^2)."""
    import casadi as ca

    quartic = 3.0 * width / 8.0 + 3.0 * x**2 / (4.0 * width) - x**4 / (8.0 * width**3)
    return ca.if_else(x**2 < width**2, quartic, ca.fabs(x))
