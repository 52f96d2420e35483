"""Successive convexification (SCvx) with a penalized trust region, on the multiple-shooting grid.

The transcription is MultipleShooting's, unchanged: the same scaled decision vector
z = [x~(0) .. x~(N), u~(0) .. u~(K-1), tf~] (free final time by time dilation: tau = t / tf),
the same RK4 segment maps, the same constraint vector g(z) (continuity defects, path constraints
at the nodes and at every RK4 substep, boundary constraints) and objective f(z), so an SCvx
optimum and an IPOPT optimum on one grid are the same point. What differs is how the NLP is
solved: each iteration linearizes g and f about the current iterate z_bar (exact sparse
Jacobians from the CasADi graph of the problem's own dynamics) and solves the convex subproblem

    minimize    grad f . dz + dz' H+ dz / 2 + w_vc (||v||_1 + sum s) + w_tr ||W dz||^2
    subject to  g_eq(z_bar) + J_eq dz + v = g_eq_target           (defects, equality rows)
                g_up(z_bar) + J_up dz <= g_upper + s,  s >= 0     (path/boundary, upper side)
                g_lo(z_bar) + J_lo dz >= g_lower - s,  s >= 0     (lower side)
                z_lower <= z_bar + dz <= z_upper                   (bounds: convex, kept exact)

v are virtual controls and s virtual buffers (Mao, Szmuk & Acikmese 2016): they keep every
subproblem feasible however far the linearization is from the truth, and the exact (l1) penalty
weight w_vc drives them to zero at a solution of the NLP once w_vc exceeds the constraint
multipliers. The trust region is a penalty, not a hard radius (Malyuta et al., "Convex
optimization for trajectory generation", IEEE CSM 2022): a hard infinity-norm box with a linear
subproblem lands every step on the box edge when the optimal controls are interior, and the radius
collapses. A step is judged by the ratio of the actual to the predicted reduction of the merit
phi(z) = f(z) + w_vc (l1 norm of the nonlinear constraint violations): rejected below
`accept_ratio` (w_tr x `trust_increase`), accepted otherwise, and w_tr x `trust_decrease` after a
very good one (ratio above `good_ratio`). When the iterate stops moving with the virtual controls
still alive, w_vc is too small for this problem: it is raised (x `virtual_increase`) up to
`virtual_weight_max`, and past that the run stops as "virtual controls not driven to zero".

Three additions to the textbook method, each because the plain one stalled on the shuttle:
- H+ (curvature="lagrangian"): the Lagrangian's exact Hessian, term by term (each segment on
  (x_k, u_k, u_k+1, tf), the last node, objective + boundary), each block projected onto the PSD
  cone, with the multipliers of the previous subproblem. Without it (curvature="none", a linear
  model plus the step penalty) the method is first order: on the shuttle (40 nodes, warm start
  from the 20-node optimum) 300 iterations left theta_f 7e-5 deg and tf 0.3 s from the optimum,
  not yet stationary; with it, 111 iterations to convergence. The blockwise projection drops
  negative curvature that other blocks would cancel, so convergence stays linear (rate ~0.7
  near the optimum), not quadratic as SQP's.
- a second-order correction after a rejected step (Maratos effect: at a feasible point the step
  along the linearized constraints raises the nonlinear violation at second order and the l1
  merit rejects every good step). First the least-norm step back onto the constraints that the
  model holds (Nocedal & Wright, Numerical Optimization, 2nd ed., eq. 15.36: one sparse solve);
  if the merit rejects that too, a re-solve of the subproblem with the constraint values at the
  trial point. On the shuttle's heating sweep the sparse step is taken in ~2 of 3 corrections,
  each saving a conic solve.
- W: the step of the final time weighs sqrt(N) times a node's, since tf moves every segment (with
  W = I the first iterations from the straight-line guess shortened tf from 2000 s to ~950 s,
  cutting all defects at once, far from the optimum's 2009 s).

The convex subproblem is one cvxpy problem, built once per solver object with cp.Parameters for
everything that changes between iterations (Jacobian values in the fixed CasADi sparsity pattern,
constraint offsets, bound offsets, gradient, both weights), DPP-compliant, so that each iteration
only re-applies the parameter values to the cached canonicalization and calls the conic solver
(Clarabel by default).
"""

from __future__ import annotations

import hashlib
import math
import time
import warnings
from dataclasses import dataclass, fields

import casadi as ca
import cvxpy as cp
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.ocp import (
    OptimalControlProblem,
    ProgressCallback,
    TrajectoryGuess,
    TrajectorySolution,
)

CONIC_SOLVERS = ("CLARABEL", "ECOS", "SCS")
CURVATURES = ("lagrangian", "none")


@dataclass(frozen=True)
class ScvxSettings:
    """The knobs of the method (all on the scaled problem; weights are dimensionless)."""

    max_iterations: int = 2000
    conic_solver: str = "CLARABEL"
    # "lagrangian": the step penalty adds the curvature of the Lagrangian (exact CasADi
    # Hessians of each segment's, node's and the boundary's terms with the multipliers of the
    # last subproblem, each block projected onto the PSD cone), so the subproblem stays convex
    # and the iteration converges like SQP; "none": the plain linearized SCvx subproblem,
    # first-order (hundreds to thousands of iterations on entry problems)
    curvature: str = "lagrangian"
    virtual_weight: float = 1.0e2  # w_vc, exact penalty on virtual controls and buffers
    virtual_weight_max: float = 1.0e6
    virtual_increase: float = 10.0
    trust_weight: float = 1.0  # w_tr, weight of the quadratic step penalty
    trust_weight_min: float = 1.0e-6
    trust_weight_max: float = 1.0e9  # above it the trust region has collapsed
    trust_increase: float = 4.0  # on a rejected step
    trust_decrease: float = 0.5  # on a very good step
    accept_ratio: float = 1.0e-4
    second_order_correction: bool = True
    # an inequality the linearized step leaves within this of its bound (scaled) is held there
    # by the least-norm correction: the conic solver's accuracy (Clarabel's tol_feas, 1e-8).
    # Looser sets take inactive rows along (on the shuttle's sweep 1e-7 made 8 of 70
    # corrections succeed, 1e-8 52 of 55)
    active_tolerance: float = 1.0e-8
    good_ratio: float = 0.3
    # converged when the predicted merit reduction is below this (relative to 1 + |f|), the
    # largest scaled defect and constraint excess below feasibility_tolerance and the largest
    # virtual control / buffer below virtual_tolerance. The convergence is linear (see above)
    # and the final time converges last: on the shuttle's heating sweep (100 nodes) 1e-9 leaves
    # theta_f within 5e-7 deg and tf within ~0.3 s of IPOPT's optimum (1e-10: 1e-8 deg, 0.05 s)
    # in 20-30 % fewer iterations; issue 16 asks 0.01 deg and 1 s
    optimality_tolerance: float = 1.0e-9
    feasibility_tolerance: float = 1.0e-7
    virtual_tolerance: float = 1.0e-7

    def __post_init__(self):
        if self.curvature not in CURVATURES:
            raise ValueError(f"curvature must be one of {CURVATURES}, found {self.curvature!r}")
        if self.conic_solver.upper() not in CONIC_SOLVERS:
            raise ValueError(f"conic_solver must be one of {CONIC_SOLVERS}, "
                             f"found {self.conic_solver!r}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, found {self.max_iterations}")
        for name in ("virtual_weight", "trust_weight", "trust_weight_max", "virtual_weight_max"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, found {getattr(self, name)}")


@dataclass(frozen=True)
class ScvxHistory:
    """One entry per iteration (arrays of equal length). cost: the objective f at the iterate
    after the iteration (physical objective / objective_scale, as the NLP sees it); merit: phi
    there; virtual_norm: the largest |virtual control| or buffer of the subproblem solution;
    defect: the largest scaled continuity defect of the iterate; ratio: actual / predicted merit
    reduction; accepted: whether the step was taken; trust_weight / virtual_weight: the weights
    the subproblem was solved with; linearize_s: CasADi evaluation of g, f, their Jacobians
    and the curvature blocks (0 after a rejected step: the linearization is kept);
    canonicalize_s: cvxpy's parameter-to-problem-data step (the first iteration of a new
    subproblem includes its one-time compilation); solve_s: the conic solver's own reported
    time; subproblem_s: the wall time of the cvxpy calls (canonicalization, solve, unpacking;
    the two solver clocks do not add up to it exactly). With a second-order correction the
    iteration's figures add both subproblems; correction: 0 none, 1 the least-norm step, 2 the
    re-solved subproblem (the one taken, or tried last)."""

    iteration: np.ndarray
    cost: np.ndarray
    merit: np.ndarray
    virtual_norm: np.ndarray
    defect: np.ndarray
    ratio: np.ndarray
    accepted: np.ndarray
    trust_weight: np.ndarray
    virtual_weight: np.ndarray
    linearize_s: np.ndarray
    canonicalize_s: np.ndarray
    solve_s: np.ndarray
    subproblem_s: np.ndarray
    correction: np.ndarray

    def as_columns(self) -> dict[str, np.ndarray]:
        """The history as named columns (units in the names), e.g. for a Parquet table."""
        return {("time_" + f.name if f.name.endswith("_s") else f.name): getattr(self, f.name)
                for f in fields(self)}


@dataclass(frozen=True)
class CurvatureBlock:
    """One kind of term of the Lagrangian (e.g. every segment's): a casadi Function of
    (w (size, count), y (rows, count)) -> the terms' Hessians in w, side by side (size,
    count * size); index (count, size): the z entries of each instance's w; rows (count, r): the
    rows of g whose multipliers are its y."""

    hessian: ca.Function
    index: np.ndarray
    rows: np.ndarray

    @property
    def size(self) -> int:
        return int(self.index.shape[1])

    @property
    def count(self) -> int:
        return int(self.index.shape[0])


@dataclass(frozen=True)
class Subproblem:
    """The convex subproblem as one cvxpy problem, built once, with the Parameters an iteration
    sets and the variables and constraints it reads back (the duals give the multipliers)."""

    problem: cp.Problem
    dz: cp.Variable
    jacobian_values: cp.Parameter
    gradient: cp.Parameter
    trust_weight: cp.Parameter
    virtual_weight: cp.Parameter
    equality_offsets: cp.Parameter
    upper_offsets: cp.Parameter
    lower_offsets: cp.Parameter
    lower_bound_offsets: cp.Parameter
    upper_bound_offsets: cp.Parameter
    curvature_factors: cp.Parameter | None  # None with curvature="none"
    equality: cp.Constraint | None  # None when the problem has no such rows
    upper: cp.Constraint | None
    lower: cp.Constraint | None
    virtual: tuple[cp.Variable, ...]  # the virtual controls and buffers
    quadratic: cp.Expression | None  # the model's quadratic part (None: linear model)


@dataclass(frozen=True)
class ScvxResult:
    solution: TrajectorySolution
    history: ScvxHistory
    build_s: float  # constructing the cvxpy problem (once per object; its one-time compilation
    # is in the first iteration's canonicalize_s)
    final_trust_weight: float
    final_virtual_weight: float


class SuccessiveConvexification:
    """SCvx of one problem on one multiple-shooting grid; the convex subproblem is built once and
    re-solved for every iteration and every later solve (e.g. a warm-started sweep)."""

    def __init__(self, problem: OptimalControlProblem, nodes: int = 100, substeps: int = 4,
                 control_interpolation: str = "constant", control_smoothing: float = 0.0,
                 settings: ScvxSettings = ScvxSettings(),
                 share_subproblem: SuccessiveConvexification | None = None):
        """share_subproblem: another SCvx of a problem with the same structure (e.g. the same
        vehicle under another heating limit): its cvxpy problem, already canonicalized, is reused
        instead of building one (only the parameter values differ). The two must not solve at
        the same time."""
        self.problem = problem
        self.settings = settings
        self.transcription = MultipleShooting(problem, nodes=nodes, substeps=substeps,
                                              control_interpolation=control_interpolation,
                                              control_smoothing=control_smoothing)
        ms = self.transcription
        # the NLP's own graph: one transcription, one truth
        z, g, f = ms.nlp_variables, ms.nlp_constraints, ms.nlp_objective
        jacobian = ca.jacobian(g, z)
        self._linearize = ca.Function("scvx_linearization", [z],
                                      [g, jacobian, f, ca.gradient(f, z)])
        self._merit_parts = ca.Function("scvx_values", [z], [g, f])
        rows, cols = jacobian.sparsity().get_triplet()
        self._rows = np.asarray(rows, dtype=int)
        self._cols = np.asarray(cols, dtype=int)
        self.n_z = int(z.numel())
        self.n_g = int(g.numel())
        self._build_curvature_blocks()
        lo, hi = ms.g_lower, ms.g_upper
        equal = np.isfinite(lo) & np.isfinite(hi) & (lo == hi)
        self._eq_rows = np.flatnonzero(equal)
        self._up_rows = np.flatnonzero(np.isfinite(hi) & ~equal)
        self._lo_rows = np.flatnonzero(np.isfinite(lo) & ~equal)
        self._z_lo_index = np.flatnonzero(np.isfinite(ms.z_lower))
        self._z_hi_index = np.flatnonzero(np.isfinite(ms.z_upper))
        self.structure = self._structure_digest()
        start = time.perf_counter()
        if share_subproblem is None:
            self.convex = self.build_subproblem()
        else:
            if share_subproblem.structure != self.structure:
                raise ValueError("share_subproblem: the other problem's structure differs "
                                 "(grid, sparsity, bounded rows or settings)")
            self.convex = share_subproblem.convex
        self.build_s = time.perf_counter() - start

    @property
    def subproblem(self) -> cp.Problem:
        """The cvxpy problem (built once; shared with share_subproblem's)."""
        return self.convex.problem

    def _structure_digest(self) -> str:
        """What the cvxpy subproblem depends on: sparsity, which rows and bounds are finite,
        the curvature blocks, the settings that shape it."""
        parts = [self._rows, self._cols, self._eq_rows, self._up_rows, self._lo_rows,
                 self._z_lo_index, self._z_hi_index]
        parts += [b.index for b in self._blocks] + [b.rows for b in self._blocks]
        digest = hashlib.sha256(repr((self.settings.curvature, self._smoothing[0],
                                      self.n_z, self.n_g)).encode())
        for part in parts:
            digest.update(np.ascontiguousarray(part, dtype=np.int64).tobytes() + b"|")
        return digest.hexdigest()

    # ------------------------------------------------------------------ curvature
    def _build_curvature_blocks(self) -> None:
        """The Lagrangian f + y.g of the transcription is a sum of small terms, each depending on
        a few entries of z: segment k (its defects, its node's path, its substeps' path) on
        (x_k, u_k[, u_k+1], tf), the last node's path on (x_N, u_N), and objective + boundary on
        (x_0, x_N, tf). Each term's exact Hessian, projected onto the PSD cone, is a convex
        quadratic; their sum is the step metric. Here: one CasADi Hessian function per kind of
        term (mapped over its instances), the z indices of each instance's variables, and the
        rows of g whose multipliers weight it."""
        ms, p = self.transcription, self.problem
        nx, nu, n = p.n_states, p.n_controls, ms.nodes
        sx, su, st = ms.state_scale, ms.control_scale, ms.time_scale_s
        nz_x = (n + 1) * nx
        linear = ms.control_interpolation == "linear"
        bounded = bool(p.path is not None and p.n_path and np.any(
            np.isfinite(p.path_lower) | np.isfinite(p.path_upper)))
        ng = p.n_path if bounded else 0
        inner_path = ms.inner_path if bounded else None
        n_inner = (ms.substeps - 1) * ng if inner_path is not None else 0
        nb = len(p.boundary_names) if p.boundary is not None else 0
        path_scale = np.asarray(p.path_scale, dtype=float)
        node_rows0 = n * nx
        inner_rows0 = node_rows0 + (n + 1) * ng
        boundary_rows0 = inner_rows0 + n * n_inner
        self._blocks: list[CurvatureBlock] = []

        def x_index(k):
            return k * nx + np.arange(nx)

        def u_index(j):
            return nz_x + j * nu + np.arange(nu)

        tf_index = np.array([self.n_z - 1])

        # segments
        x = ca.SX.sym("x", nx)
        ua = ca.SX.sym("ua", nu)
        ub = ca.SX.sym("ub", nu) if linear else ua
        tf = ca.SX.sym("tf")
        lam = ca.SX.sym("lam", nx)
        nu_path = ca.SX.sym("nu", ng)
        mu = ca.SX.sym("mu", n_inner)
        term = ca.dot(lam, ms.segment(x, ua, ub, tf))
        if p.path is not None and ng:
            term += ca.dot(nu_path, p.path(x * sx, ua * su) / path_scale)
        if inner_path is not None:
            term += ca.dot(mu, inner_path(x, ua, ub, tf) / np.tile(path_scale, ms.substeps - 1))
        w = ca.vertcat(x, ua, ub, tf) if linear else ca.vertcat(x, ua, tf)
        y = ca.vertcat(lam, nu_path, mu)
        index = np.array([np.concatenate([x_index(k), u_index(k)]
                                         + ([u_index(k + 1)] if linear else []) + [tf_index])
                          for k in range(n)])
        rows = np.array([np.concatenate([k * nx + np.arange(nx),
                                         node_rows0 + k * ng + np.arange(ng),
                                         inner_rows0 + k * n_inner + np.arange(n_inner)])
                         for k in range(n)]).astype(int)
        self._add_block(w, y, term, index, rows)

        if p.path is not None and ng:  # the last node's path
            x = ca.SX.sym("x", nx)
            u = ca.SX.sym("u", nu)
            nu_path = ca.SX.sym("nu", ng)
            last_u = n if linear else n - 1
            self._add_block(ca.vertcat(x, u), nu_path,
                            ca.dot(nu_path, p.path(x * sx, u * su) / path_scale),
                            np.concatenate([x_index(n), u_index(last_u)])[None, :],
                            (node_rows0 + n * ng + np.arange(ng))[None, :])

        # objective and boundary
        x0 = ca.SX.sym("x0", nx)
        xf = ca.SX.sym("xf", nx)
        tf = ca.SX.sym("tf")
        beta = ca.SX.sym("beta", nb)
        term = p.objective(x0 * sx, xf * sx, tf * st) / p.objective_scale
        if p.boundary is not None and nb:
            term += ca.dot(beta, p.boundary(x0 * sx, xf * sx, tf * st)
                           / np.asarray(p.boundary_scale, dtype=float))
        self._add_block(ca.vertcat(x0, xf, tf), beta, term,
                        np.concatenate([x_index(0), x_index(n), tf_index])[None, :],
                        (boundary_rows0 + np.arange(nb))[None, :])
        # the control smoothing is an exact convex quadratic of the controls
        u_start = np.array([u_index(j) for j in range(ms.n_control_nodes - 1)]).ravel()
        self._smoothing = (ms.control_smoothing / n, u_start, u_start + nu)

    def _add_block(self, w: ca.SX, y: ca.SX, term: ca.SX, index: np.ndarray,
                   rows: np.ndarray) -> None:
        hessian = ca.Function("hessian", [w, y], [ca.hessian(term, w)[0]])
        count = index.shape[0]
        # threads as the transcription's segment map (the Hessians are most of a linearization)
        self._blocks.append(CurvatureBlock(hessian.map(count, "thread", 2) if count > 1
                                           else hessian, index, rows))

    def _curvature_factors(self, z: np.ndarray, multipliers: np.ndarray) -> np.ndarray:
        """F with ||F dz||^2 = dz' H+ dz / 2, H+ the blockwise PSD projection of the
        Lagrangian Hessian at z (block factors flattened in the subproblem's order)."""
        values = []
        for block in self._blocks:
            m, count = block.size, block.count
            w = z[block.index].T  # (m, count)
            y = multipliers[block.rows].T if block.rows.size else np.zeros((0, count))
            h = np.asarray(block.hessian(w, y)).reshape(m, count, m).transpose(1, 0, 2)
            h = 0.5 * (h + h.transpose(0, 2, 1))
            eigenvalues, vectors = np.linalg.eigh(h)
            root = np.sqrt(0.5 * np.maximum(eigenvalues, 0.0))
            values.append((root[:, :, None] * vectors.transpose(0, 2, 1)).ravel())
        return np.concatenate(values)

    # ------------------------------------------------------------------ the convex subproblem
    def build_subproblem(self) -> Subproblem:
        """A new cvxpy problem of this structure (the constructor builds one; built again only
        to measure what the parameterized re-solve saves)."""
        nnz = self._rows.size
        # J dz = R (J_values * (S dz)): S gathers the column of every nonzero, R sums them by row
        gather = sp.csr_matrix((np.ones(nnz), (np.arange(nnz), self._cols)),
                               shape=(nnz, self.n_z))
        row_sum = sp.csr_matrix((np.ones(nnz), (self._rows, np.arange(nnz))),
                                shape=(self.n_g, nnz))

        dz = cp.Variable(self.n_z, name="dz")
        jacobian_values = cp.Parameter(nnz, name="jacobian_values")
        gradient = cp.Parameter(self.n_z, name="gradient")
        trust_weight = cp.Parameter(nonneg=True, name="trust_weight")
        virtual_weight = cp.Parameter(nonneg=True, name="virtual_weight")
        products = cp.multiply(jacobian_values, gather @ dz)
        constraints: list[cp.Constraint] = []
        penalties: list[cp.Expression] = []
        virtual: list[cp.Variable] = []
        equality = upper = lower = None
        equality_offsets = cp.Parameter(self._eq_rows.size, name="equality_offsets")
        upper_offsets = cp.Parameter(self._up_rows.size, name="upper_offsets")
        lower_offsets = cp.Parameter(self._lo_rows.size, name="lower_offsets")
        if self._eq_rows.size:
            v = cp.Variable(self._eq_rows.size, name="virtual_controls")
            equality = row_sum[self._eq_rows] @ products + equality_offsets + v == 0
            constraints.append(equality)
            penalties.append(cp.norm1(v))
            virtual.append(v)
        if self._up_rows.size:
            s = cp.Variable(self._up_rows.size, nonneg=True, name="upper_buffers")
            upper = row_sum[self._up_rows] @ products + upper_offsets <= s
            constraints.append(upper)
            penalties.append(cp.sum(s))
            virtual.append(s)
        if self._lo_rows.size:
            s = cp.Variable(self._lo_rows.size, nonneg=True, name="lower_buffers")
            lower = row_sum[self._lo_rows] @ products + lower_offsets >= -s
            constraints.append(lower)
            penalties.append(cp.sum(s))
            virtual.append(s)
        lower_bound_offsets = cp.Parameter(self._z_lo_index.size, name="lower_bound_offsets")
        upper_bound_offsets = cp.Parameter(self._z_hi_index.size, name="upper_bound_offsets")
        constraints += [dz[self._z_lo_index] >= lower_bound_offsets,
                        dz[self._z_hi_index] <= upper_bound_offsets]
        # the quadratic part of the model: blockwise-PSD Lagrangian curvature and the smoothing
        quadratics: list[cp.Expression] = []
        curvature_factors = None
        if self.settings.curvature == "lagrangian":
            gather_cols, sum_rows, row0 = [], [], 0
            for block in self._blocks:
                m, count, index = block.size, block.count, block.index
                b, r, c = np.meshgrid(np.arange(count), np.arange(m), np.arange(m),
                                      indexing="ij")
                gather_cols.append(index[b, c].ravel())
                sum_rows.append((row0 + b * m + r).ravel())
                row0 += m * count
            columns = np.concatenate(gather_cols)
            n_entries = columns.size
            entries = np.arange(n_entries)
            curvature_gather = sp.csr_matrix((np.ones(n_entries), (entries, columns)),
                                             shape=(n_entries, self.n_z))
            curvature_sum = sp.csr_matrix((np.ones(n_entries), (np.concatenate(sum_rows),
                                                                entries)),
                                          shape=(row0, n_entries))
            curvature_factors = cp.Parameter(n_entries, name="curvature_factors")
            quadratics.append(cp.sum_squares(
                curvature_sum @ cp.multiply(curvature_factors, curvature_gather @ dz)))
        # constant quadratics as quad_form(dz, P): P goes to the solver as it is, where
        # sum_squares(A dz) would add a variable and an equality row per row of A
        weight, first, second = self._smoothing
        if weight > 0 and first.size:
            steps = sp.csr_matrix((np.r_[np.ones(first.size), -np.ones(first.size)],
                                   (np.r_[np.arange(first.size), np.arange(first.size)],
                                    np.r_[second, first])), shape=(first.size, self.n_z))
            quadratics.append(cp.quad_form(dz, weight * (steps.T @ steps), assume_PSD=True))
        quadratic = sum(quadratics[1:], quadratics[0]) if quadratics else None
        # the final time moves every segment at once: its step costs as much as one step of
        # every node (else the first iterations shorten tf to cut all defects cheaply)
        trust_metric = np.ones(self.n_z)
        trust_metric[-1] = self.transcription.nodes  # squared: sqrt(N) on the step
        objective = gradient @ dz + trust_weight * cp.quad_form(dz, sp.diags(trust_metric),
                                                                assume_PSD=True)
        if penalties:
            objective = objective + virtual_weight * sum(penalties[1:], penalties[0])
        if quadratic is not None:
            objective = objective + quadratic
        return Subproblem(
            cp.Problem(cp.Minimize(objective), constraints), dz, jacobian_values, gradient,
            trust_weight, virtual_weight, equality_offsets, upper_offsets, lower_offsets,
            lower_bound_offsets, upper_bound_offsets, curvature_factors, equality, upper, lower,
            tuple(virtual), quadratic)

    def is_dpp(self) -> bool:
        return bool(self.subproblem.is_dcp(dpp=True))

    # ------------------------------------------------------------------ merit
    def _violation(self, g: np.ndarray) -> np.ndarray:
        """The nonlinear constraint violations (scaled), one entry per modelled row."""
        ms = self.transcription
        return np.concatenate([
            np.abs(g[self._eq_rows] - ms.g_lower[self._eq_rows]),
            np.maximum(g[self._up_rows] - ms.g_upper[self._up_rows], 0.0),
            np.maximum(ms.g_lower[self._lo_rows] - g[self._lo_rows], 0.0)])

    def _merit(self, z: np.ndarray, virtual_weight: float) -> tuple[float, float, np.ndarray]:
        g, f = self._merit_parts(z)
        g = np.asarray(g).ravel()
        f = float(f)
        return f + virtual_weight * float(np.sum(self._violation(g))), f, g

    # ------------------------------------------------------------------ iterations
    def initial_vector(self, guess: TrajectoryGuess | TrajectorySolution | np.ndarray
                       ) -> np.ndarray:
        """The scaled decision vector of a guess: a TrajectoryGuess (interpolated onto the
        nodes), a TrajectorySolution (a warm start; taken node for node when it is on this grid)
        or a scaled vector."""
        ms = self.transcription
        if isinstance(guess, np.ndarray):
            return np.clip(np.asarray(guess, dtype=float).ravel(), ms.z_lower, ms.z_upper)
        if isinstance(guess, TrajectorySolution):
            return ms.decision_vector(guess)
        return ms.pack(guess)

    def solve(self, guess: TrajectoryGuess | TrajectorySolution | np.ndarray,
              trust_weight: float | None = None, virtual_weight: float | None = None,
              progress: ProgressCallback | None = None) -> ScvxResult:
        """Iterate from a guess until converged or stopped. trust_weight / virtual_weight
        override the settings' initial weights (a warm start can pass the previous run's final
        weights)."""
        cfg = self.settings
        ms = self.transcription
        sub = self.convex
        solver = cfg.conic_solver.upper()
        w_tr = float(cfg.trust_weight if trust_weight is None else trust_weight)
        w_vc = float(cfg.virtual_weight if virtual_weight is None else virtual_weight)
        z = self.initial_vector(guess)
        merit, cost, g = self._merit(z, w_vc)
        records: list[tuple] = []
        reason, converged = "iteration limit", False
        start = time.perf_counter()
        linearization = None
        multipliers = np.zeros(self.n_g)
        for iteration in range(1, cfg.max_iterations + 1):
            t0 = time.perf_counter()
            if linearization is None:  # a rejected step keeps the linearization
                g_val, jac, f_val, grad = self._linearize(z)
                g_val = np.asarray(g_val).ravel()
                linearization = (g_val, np.asarray(jac.nonzeros()), float(f_val),
                                 np.asarray(grad).ravel())
                if sub.curvature_factors is not None:
                    sub.curvature_factors.value = self._curvature_factors(z, multipliers)
            g_val, jac_values, f_val, grad = linearization
            sub.jacobian_values.value = jac_values
            sub.gradient.value = grad
            self._set_offsets(g_val)
            sub.lower_bound_offsets.value = ms.z_lower[self._z_lo_index] - z[self._z_lo_index]
            sub.upper_bound_offsets.value = ms.z_upper[self._z_hi_index] - z[self._z_hi_index]
            sub.trust_weight.value = w_tr
            sub.virtual_weight.value = w_vc
            t1 = time.perf_counter()
            try:
                sub.problem.solve(solver=solver, ignore_dpp=False)
                status = sub.problem.status
            except cp.error.SolverError as error:
                status = f"solver error: {error}"
            t2 = time.perf_counter()
            canonicalize = float(sub.problem.compilation_time or 0.0)
            stats = sub.problem.solver_stats
            solve_time = float(stats.solve_time or 0.0) if stats is not None else 0.0
            if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                reason = f"convex subproblem {status}"
                records.append((iteration, cost, merit, math.nan, self._defect(g), math.nan,
                                False, w_tr, w_vc, t1 - t0, canonicalize, solve_time,
                                t2 - t1, 0))
                break
            dz = _solved(sub.dz.value).ravel()
            virtual = max((float(np.max(np.abs(_solved(v.value)), initial=0.0))
                           for v in sub.virtual), default=0.0)
            virtual_sum = sum(float(np.sum(np.abs(_solved(v.value)))) for v in sub.virtual)
            quadratic = float(_solved(sub.quadratic.value)) if sub.quadratic is not None \
                else 0.0
            model = f_val + float(grad @ dz) + quadratic + w_vc * virtual_sum
            predicted = merit - model
            candidate = np.clip(z + dz, ms.z_lower, ms.z_upper)
            new_merit, new_cost, new_g = self._merit(candidate, w_vc)
            actual = merit - new_merit  # a trial point where the model overflows: -inf or nan
            ratio = actual / predicted if predicted > 0 else (1.0 if actual >= 0 else -1.0)
            if not math.isfinite(ratio):
                ratio = -math.inf
            # stationary: the predicted reduction is small, measured as if the step penalty
            # had weight <= 1 (a heavy penalty makes any step, hence its prediction, small)
            threshold = cfg.optimality_tolerance * (1.0 + abs(f_val))
            small = predicted * max(1.0, w_tr) <= threshold
            # a stationary step is taken unless it makes the merit measurably worse
            accepted = ratio >= cfg.accept_ratio or (small and actual >= -threshold)
            correction = 0
            if not accepted and not small and cfg.second_order_correction \
                    and np.all(np.isfinite(new_g)):
                # Maratos effect: near a feasible point the step along the linearized
                # constraints raises the nonlinear violation at second order and the l1 merit
                # rejects a good step. First the least-norm step from the trial point back onto
                # the constraints the model holds (a sparse solve); then a re-solve with the
                # constraint values at the trial point (same Jacobians, same curvature: the
                # corrected step returns to the constraints; Fletcher's second-order correction)
                for correction in (1, 2):
                    if correction == 1:
                        trial = self._least_norm_correction(candidate, new_g, g_val,
                                                            jac_values, dz)
                    else:
                        trial, wall, solved, compiled = self._resolved_correction(
                            z, new_g, g_val, jac_values, dz, solver)
                        t2 += wall  # t2 - t1: the cvxpy calls' wall time
                        solve_time += solved
                        canonicalize += compiled
                    if trial is None:
                        continue
                    trial_merit, trial_cost, trial_g = self._merit(trial, w_vc)
                    trial_ratio = (merit - trial_merit) / predicted
                    if math.isfinite(trial_ratio) and trial_ratio >= cfg.accept_ratio:
                        accepted, ratio = True, trial_ratio
                        candidate, new_merit, new_cost, new_g = (trial, trial_merit,
                                                                 trial_cost, trial_g)
                        break
            if accepted:
                z, merit, cost, g = candidate, new_merit, new_cost, new_g
                multipliers = self._multipliers()
                linearization = None
                if ratio > cfg.good_ratio:
                    w_tr = max(w_tr * cfg.trust_decrease, cfg.trust_weight_min)
            else:
                w_tr *= cfg.trust_increase
            records.append((iteration, cost, merit, virtual, self._defect(g), ratio, accepted,
                            float(sub.trust_weight.value), w_vc, t1 - t0, canonicalize, solve_time,
                            t2 - t1, correction))
            if progress is not None:
                progress(iteration, cost * self.problem.objective_scale, self._excess(g))
            if small:
                if self._excess(g) <= cfg.feasibility_tolerance and \
                        virtual <= cfg.virtual_tolerance:
                    reason, converged = "converged", True
                    break
                if virtual > cfg.virtual_tolerance:
                    if w_vc >= cfg.virtual_weight_max:
                        reason = (f"virtual controls not driven to zero (max {virtual:.3g} at "
                                  f"virtual-control weight {w_vc:.3g})")
                        break
                    w_vc = min(w_vc * cfg.virtual_increase, cfg.virtual_weight_max)
                    merit, cost, g = self._merit(z, w_vc)
            if w_tr > cfg.trust_weight_max:
                reason = f"trust region collapse (trust weight {w_tr:.3g} > " \
                         f"{cfg.trust_weight_max:.3g})"
                break
        wall = time.perf_counter() - start
        solution = ms.solution(z, "scvx", converged, reason, len(records), wall, cost)
        history = ScvxHistory(*(np.asarray(column) for column in zip(*records, strict=True))) \
            if records else ScvxHistory(*(np.zeros(0) for _ in fields(ScvxHistory)))
        return ScvxResult(solution, history, self.build_s, w_tr, w_vc)

    def _set_offsets(self, g_val: np.ndarray) -> None:
        ms, sub = self.transcription, self.convex
        sub.equality_offsets.value = g_val[self._eq_rows] - ms.g_lower[self._eq_rows]
        sub.upper_offsets.value = g_val[self._up_rows] - ms.g_upper[self._up_rows]
        sub.lower_offsets.value = g_val[self._lo_rows] - ms.g_lower[self._lo_rows]

    def _correction_offsets(self, g_trial, jac_values, dz) -> np.ndarray:
        """g(z + dz) - J dz: the linearization's constant part for a second-order correction."""
        j_dz = np.bincount(self._rows, weights=jac_values * dz[self._cols], minlength=self.n_g)
        return g_trial - j_dz

    def _resolved_correction(self, z: np.ndarray, g_trial: np.ndarray, g_val: np.ndarray,
                             jac_values: np.ndarray, dz: np.ndarray, solver: str
                             ) -> tuple[np.ndarray | None, float, float, float]:
        """(the corrected trial point or None, the cvxpy call's wall time, the conic solver's
        time, cvxpy's canonicalization time) of the subproblem re-solved with the constraint
        values g(z + dz) - J dz; the offsets are restored afterwards."""
        sub, ms = self.convex, self.transcription
        self._set_offsets(self._correction_offsets(g_trial, jac_values, dz))
        start = time.perf_counter()
        try:
            sub.problem.solve(solver=solver, ignore_dpp=False)
            corrected = sub.problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
        except cp.error.SolverError:
            corrected = False
        wall = time.perf_counter() - start
        self._set_offsets(g_val)
        if not corrected:
            return None, wall, 0.0, 0.0
        stats = sub.problem.solver_stats
        trial = np.clip(z + _solved(sub.dz.value).ravel(), ms.z_lower, ms.z_upper)
        return (trial, wall, float(stats.solve_time or 0.0) if stats is not None else 0.0,
                float(sub.problem.compilation_time or 0.0))

    def _least_norm_correction(self, trial: np.ndarray, g_trial: np.ndarray,
                               g_val: np.ndarray, jac_values: np.ndarray, dz: np.ndarray
                               ) -> np.ndarray | None:
        """trial - A'(AA')^-1 c(trial) (Nocedal & Wright eq. 15.36): A the Jacobian rows of the
        constraints the linearized step holds (the equalities and the inequalities it leaves at
        their bound), in the variables not at a bound; c those constraints' residuals at the
        trial point. None if AA' is singular."""
        ms = self.transcription
        model = g_val + np.bincount(self._rows, weights=jac_values * dz[self._cols],
                                    minlength=self.n_g)
        held = self.settings.active_tolerance
        up = self._up_rows[model[self._up_rows] >= ms.g_upper[self._up_rows] - held]
        lo = self._lo_rows[model[self._lo_rows] <= ms.g_lower[self._lo_rows] + held]
        rows = np.concatenate([self._eq_rows, up, lo])
        target = np.concatenate([ms.g_lower[self._eq_rows], ms.g_upper[up], ms.g_lower[lo]])
        free = np.flatnonzero((trial > ms.z_lower) & (trial < ms.z_upper))
        jacobian = sp.csr_matrix((jac_values, (self._rows, self._cols)),
                                 shape=(self.n_g, self.n_z))
        a = jacobian[rows][:, free]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", spla.MatrixRankWarning)
                y = spla.spsolve((a @ a.T).tocsc(), g_trial[rows] - target)
        except (spla.MatrixRankWarning, RuntimeError):
            return None
        corrected = trial.copy()
        corrected[free] -= a.T @ y
        if not np.all(np.isfinite(corrected)):
            return None
        return np.clip(corrected, ms.z_lower, ms.z_upper)

    def _multipliers(self) -> np.ndarray:
        """y of the Lagrangian f + y.g from the subproblem's duals (cvxpy: lhs - rhs)."""
        sub = self.convex
        y = np.zeros(self.n_g)
        if sub.equality is not None:
            y[self._eq_rows] += np.asarray(sub.equality.dual_value).ravel()
        if sub.upper is not None:
            y[self._up_rows] += np.asarray(sub.upper.dual_value).ravel()
        if sub.lower is not None:
            y[self._lo_rows] -= np.asarray(sub.lower.dual_value).ravel()
        return y

    def _defect(self, g: np.ndarray) -> float:
        return float(np.max(np.abs(g[:self.transcription.n_defects]), initial=0.0))

    def _excess(self, g: np.ndarray) -> float:
        return float(np.max(self._violation(g), initial=0.0))


def _solved(value: np.ndarray | None) -> np.ndarray:
    """A cvxpy variable's or expression's value after an optimal solve (None only before)."""
    assert value is not None, "read before an optimal solve"
    return np.asarray(value)
