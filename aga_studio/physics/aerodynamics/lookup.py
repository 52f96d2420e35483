"""Resampled gas-table lookups for the panel method: C_p and T_e of the tangent-wedge and
Prandtl-Meyer branches of one FlowTables on a grid uniform in sin(theta), which the panel normals
give without any trigonometry (see aga_studio.physics.aerodynamics.panel)."""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..gas.tables import FlowTables

_LOOKUP_INTERVALS_PER_UNIT = 32768  # grid intervals per unit of sin(theta)


class IncidenceLookup:
    """C_p and T_e of the tangent-wedge (sin theta > 0) and Prandtl-Meyer (sin theta < 0) branches
    of one FlowTables, on a grid uniform in s = sin(theta) over [-1, 1].

    Nodes are s_k = s0 + k ds with ds = sin(theta_max) / N, so detachment is a node; each interval
    stores its own end values (left limit, slope), so the jump from the tangent-wedge solution to
    the tables' modified-Newtonian fallback at detachment is represented exactly.
    """

    def __init__(self, tables: FlowTables, intervals_per_unit: int = _LOOKUP_INTERVALS_PER_UNIT):
        s_det = math.sin(tables.theta_max)
        n_w = max(4, math.ceil(s_det * intervals_per_unit))
        ds = s_det / n_w
        n_l = math.ceil(1.0 / ds)  # leeward intervals: s from -n_l ds <= -1 to 0
        n_d = max(1, math.ceil((1.0 - s_det) / ds))  # detached intervals up to >= 1
        k = np.arange(-n_l, n_w + n_d + 1)
        s = k * ds
        s[n_l] = 0.0
        s[n_l + n_w] = s_det
        theta = np.arcsin(np.clip(s, -1.0, 1.0))
        cp = np.empty(s.shape)
        te = np.empty(s.shape)
        lee = k < 0
        ex = tables.edge_state_leeward(-theta[lee])
        cp[lee], te[lee] = ex.cp, ex.t_e
        ob = tables.edge_state(theta[~lee])
        cp[~lee], te[~lee] = ob.cp, ob.t_e
        # interval values: left end (right limit at the node), right end (left limit)
        left_cp, right_cp = cp[:-1].copy(), cp[1:].copy()
        left_te, right_te = te[:-1].copy(), te[1:].copy()
        # intervals starting at detachment begin from the detached (Newtonian) side
        det = tables.edge_state(np.array([np.nextafter(tables.theta_max, np.inf)]))
        left_cp[n_l + n_w] = det.cp[0]
        left_te[n_l + n_w] = det.t_e[0]
        self.s0 = float(s[0])
        self.inv_ds = 1.0 / ds
        self.n_intervals = s.size - 1
        self.s_detachment = s_det
        # per interval, side by side (C_p left value, C_p slope, T_e left value, T_e slope):
        # the compiled kernel's gather reads one cache line per panel-angle, not four
        self.intervals = np.column_stack([left_cp, right_cp - left_cp, left_te,
                                          right_te - left_te])
        self.intervals.flags.writeable = False
        self.cp0, self.cp_slope, self.te0, self.te_slope = self.intervals.T

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C_p, T_e) at s = sin(theta), any shape, |s| <= 1."""
        x = s - self.s0
        x *= self.inv_ds
        i = x.astype(np.intp)  # x >= 0: truncation is floor
        np.clip(i, 0, self.n_intervals - 1, out=i)
        x -= i
        cp = self.cp_slope.take(i)
        cp *= x
        cp += self.cp0.take(i)
        te = self.te_slope.take(i)
        te *= x
        te += self.te0.take(i)
        return cp, te


_LOOKUPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def incidence_lookup(tables: FlowTables) -> IncidenceLookup:
    """The resampled lookup of a FlowTables object, built on first use and kept while it lives."""
    lookup = _LOOKUPS.get(tables)
    if lookup is None:
        lookup = IncidenceLookup(tables)
        _LOOKUPS[tables] = lookup
    return lookup


def lookup_accuracy(tables: FlowTables, n: int = 20001) -> dict[str, float]:
    """Max relative differences between the resampled lookup and the tables' own lookups, over
    deflections 0.5 deg .. 99.9 % of detachment and expansions 0.5 deg .. 99 % of the limit."""
    lk = incidence_lookup(tables)
    theta = np.linspace(math.radians(0.5), 0.999 * tables.theta_max, n)
    cp, te = lk(np.sin(theta))
    ob = tables.edge_state(theta)
    delta = np.linspace(math.radians(0.5), 0.99 * min(tables.expansion_max, 0.5 * math.pi), n)
    cpl, tel = lk(-np.sin(delta))
    ex = tables.edge_state_leeward(delta)
    return {
        "windward_cp": float(np.max(np.abs(cp / ob.cp - 1.0))),
        "windward_te": float(np.max(np.abs(te / ob.t_e - 1.0))),
        "leeward_cp": float(np.max(np.abs(cpl / ex.cp - 1.0))),
        "leeward_te": float(np.max(np.abs(tel / ex.t_e - 1.0))),
    }

