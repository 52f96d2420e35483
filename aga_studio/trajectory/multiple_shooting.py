"""Direct multiple shooting (the paper's section V method) with IPOPT or SLSQP.

The pass [0, tf] is cut into N equal segments in normalized time tau = t / tf (free final time:
tf is a decision variable). Each segment is integrated from its node state by `substeps` fixed
RK4 steps under the segment's control, piecewise constant or linear between control nodes; the
continuity defects x_end(k) - x(k+1) = 0 are equality constraints of the NLP, path constraints
are enforced at the N+1 nodes, and every variable and constraint is scaled to O(1) by the
problem's scales.

Decision vector z = [x~(0) .. x~(N), u~(0) .. u~(K-1), tf~] with x~ = x / state_scale,
u~ = u / control_scale, tf~ = tf / time_scale; K = N (constant) or N + 1 (linear controls).

Solvers: "ipopt" (CasADi's nlpsol; exact Hessian of the Lagrangian) and "slsqp" (scipy, the
paper's SQP family; exact gradients and Jacobians from the same CasADi graph, quasi-Newton
Hessian). Both return a TrajectorySolution; a solver that fails is a solution with
converged=False and the solver's own reason, never an exception.

Other methods on the same transcription (aga_studio.trajectory.scvx) read its NLP through the
public attributes: nlp_variables, nlp_constraints and nlp_objective (the casadi graph of z, g(z)
and f(z)), their bounds, the scales, segment and inner_path, and build their results with
measure() and solution().
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
from scipy.optimize import minimize

from aga_studio.trajectory.ocp import (
    OptimalControlProblem,
    ProgressCallback,
    TrajectoryGuess,
    TrajectorySolution,
)

SOLVERS = ("ipopt", "slsqp")
#: IPOPT's options for a start from a neighbour's primal-dual solution: the start kept as it is
#: (no push away from the bounds) and a barrier parameter near the converged one; measured on the
#: Mars refinement (soln 1, 100 nodes): a design 1 % away converges in 2 iterations instead of 32,
#: soln 1 from soln 2's solution in 13 instead of 31 (17 from soln 2's states alone)
IPOPT_WARM_START = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                    "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
                    "ipopt.warm_start_slack_bound_push": 1e-9}
#: ... and where the start violates the new problem's inequality constraints (the neighbour's
#: heating limit was higher): the slacks of the violated rows start 1e-3 inside their bounds, not
#: 1e-9, or the fraction-to-the-boundary rule cuts IPOPT's steps to 1e-3..0.3 for ten iterations;
#: measured on the same refinement: a limit 5 % lower in 10 iterations instead of 16 (2 % lower: 8
#: instead of 7), the glide's 31-33. Not for a feasible start: a design 1 % away takes 6, not 2.
IPOPT_WARM_START_INFEASIBLE = {"ipopt.warm_start_slack_bound_push": 1e-3}
#: the largest scaled constraint excess (outside the defects) of a feasible start
FEASIBLE_EXCESS = 1e-6
CONTROL_INTERPOLATIONS = ("constant", "linear")


class MultipleShooting:
    """The NLP of one problem on one grid; built once, solvable from several guesses."""

    def __init__(self, problem: OptimalControlProblem, nodes: int = 100, substeps: int = 4,
                 control_interpolation: str = "constant", control_smoothing: float = 0.0):
        if nodes < 2:
            raise ValueError(f"nodes must be >= 2, found {nodes}")
        if substeps < 1:
            raise ValueError(f"substeps must be >= 1, found {substeps}")
        if control_interpolation not in CONTROL_INTERPOLATIONS:
            raise ValueError(f"control_interpolation must be one of {CONTROL_INTERPOLATIONS}, "
                             f"found {control_interpolation!r}")
        self.problem = problem
        self.nodes = nodes
        self.substeps = substeps
        self.control_interpolation = control_interpolation
        self.control_smoothing = float(control_smoothing)
        self.n_control_nodes = nodes if control_interpolation == "constant" else nodes + 1
        self._build()

    # ------------------------------------------------------------------ transcription
    def _build(self) -> None:
        p = self.problem
        nx, nu, n = p.n_states, p.n_controls, self.nodes
        sx = np.asarray(p.state_scale, dtype=float)
        su = np.asarray(p.control_scale, dtype=float)
        self.state_scale, self.control_scale = sx, su
        self.time_scale_s = float(p.time_scale_s)

        # One segment: scaled state, scaled controls at both ends, scaled tf -> scaled end state.
        x = ca.SX.sym("x", nx)
        u0 = ca.SX.sym("u0", nu)
        u1 = ca.SX.sym("u1", nu)
        tf = ca.SX.sym("tf")
        h = 1.0 / (n * self.substeps)  # normalized-time step

        def rate(xs, us):  # d(x~)/d(tau)
            return tf * self.time_scale_s * p.dynamics(xs * sx, us * su) / sx

        xs = x
        inner = []  # the states after each substep but the last: where the path is also enforced
        for step in range(self.substeps):
            a = step / self.substeps
            b = (step + 0.5) / self.substeps
            c = (step + 1.0) / self.substeps
            ua, ub, uc = (u0 + (u1 - u0) * s for s in (a, b, c))
            k1 = rate(xs, ua)
            k2 = rate(xs + 0.5 * h * k1, ub)
            k3 = rate(xs + 0.5 * h * k2, ub)
            k4 = rate(xs + h * k3, uc)
            xs = xs + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            if step < self.substeps - 1:
                inner.append((xs, uc))
        #: (x~_k, u~ at both ends, tf~) -> x~ at the segment's end (scaled)
        self.segment = ca.Function("segment", [x, u0, u1, tf], [xs])
        #: the same arguments -> the path constraints at the segment's inner substeps (physical
        #: units, substeps - 1 blocks of n_path); None without path constraints or substeps
        self.inner_path: ca.Function | None = None
        segment_outputs = [xs]
        if p.path is not None and p.n_path and inner:
            values = ca.vertcat(*[p.path(xi * sx, ui * su) for xi, ui in inner])
            self.inner_path = ca.Function("inner_path", [x, u0, u1, tf], [values])
            if np.any(np.isfinite(p.path_lower) | np.isfinite(p.path_upper)):
                segment_outputs.append(values)
        # The NLP evaluates both in one function: the inner path constraints are taken at the
        # segment's own substep states, whose RK4 stages (and their derivatives) it then
        # computes once, not twice (one segment and inner_path each: ~1.5x the iteration cost)
        segment_and_path = ca.Function("segment_and_path", [x, u0, u1, tf], segment_outputs)

        nz_x, nz_u = (n + 1) * nx, self.n_control_nodes * nu
        z = ca.MX.sym("z", nz_x + nz_u + 1)
        X = ca.reshape(z[:nz_x], nx, n + 1)
        U = ca.reshape(z[nz_x:nz_x + nz_u], nu, self.n_control_nodes)
        TF = z[-1]
        if self.control_interpolation == "constant":
            U_start, U_end, U_node = U, U, ca.horzcat(U, U[:, -1])
        else:
            U_start, U_end, U_node = U[:, :-1], U[:, 1:], U
        # call() returns a list whatever the number of outputs (a call with one output would
        # return the output itself, and [0] would take its first element)
        mapped = segment_and_path.map(n, "thread", 2).call([X[:, :-1], U_start, U_end,
                                                            ca.repmat(TF, 1, n)])
        ends = mapped[0]
        defects = ca.vec(ends - X[:, 1:])
        constraints = [defects]
        lower = [np.zeros(n * nx)]
        upper = [np.zeros(n * nx)]
        path_function = p.path if p.n_path and bool(
            np.any(np.isfinite(p.path_lower) | np.isfinite(p.path_upper))) else None
        if path_function is not None:  # a path constraint with no finite bound is no constraint
            scale = np.asarray(p.path_scale, dtype=float)
            path = path_function.map(n + 1)(X * sx[:, None], U_node * su[:, None])
            constraints.append(ca.vec(path / scale[:, None]))
            lower.append(np.tile(np.asarray(p.path_lower, float) / scale, n + 1))
            upper.append(np.tile(np.asarray(p.path_upper, float) / scale, n + 1))
            if self.inner_path is not None:  # between the nodes too, at every RK4 substep
                between = mapped[1]
                reps = n * (self.substeps - 1)
                constraints.append(ca.vec(between) / np.tile(scale, reps))
                lower.append(np.tile(np.asarray(p.path_lower, float) / scale, reps))
                upper.append(np.tile(np.asarray(p.path_upper, float) / scale, reps))
        x0, xf, tf_phys = X[:, 0] * sx, X[:, -1] * sx, TF * self.time_scale_s
        if p.boundary is not None and len(p.boundary_names):
            scale = np.asarray(p.boundary_scale, dtype=float)
            constraints.append(p.boundary(x0, xf, tf_phys) / scale)
            lower.append(np.asarray(p.boundary_lower, float) / scale)
            upper.append(np.asarray(p.boundary_upper, float) / scale)
        #: g(z): the defects (the first n_defects rows), the path constraints at the nodes,
        #: at the inner substeps, then the boundary constraints, all scaled; g_lower <= g <= g_upper
        self.nlp_constraints = ca.vertcat(*constraints)
        self.g_lower = np.concatenate(lower)
        self.g_upper = np.concatenate(upper)
        #: f(z), minimized: the problem's objective / objective_scale (+ the control smoothing)
        self.nlp_objective = p.objective(x0, xf, tf_phys) / p.objective_scale
        if self.control_smoothing > 0.0:
            # A small penalty on the scaled control steps: where the control has no effect (the
            # near-vacuum ends of an entry) it makes the Hessian regular instead of singular.
            steps = U[:, 1:] - U[:, :-1]
            self.nlp_objective = self.nlp_objective + self.control_smoothing * ca.sumsqr(steps) / n
        #: z, the scaled decision vector (casadi symbol); z_lower <= z <= z_upper
        self.nlp_variables = z
        self.n_defects = n * nx
        self._g_function = ca.Function("g", [z], [self.nlp_constraints])

        # variable bounds (scaled)
        x_lo = np.tile(np.asarray(p.state_lower, float) / sx, (n + 1, 1))
        x_hi = np.tile(np.asarray(p.state_upper, float) / sx, (n + 1, 1))
        x_lo[0] = np.maximum(x_lo[0], np.asarray(p.initial_lower, float) / sx)
        x_hi[0] = np.minimum(x_hi[0], np.asarray(p.initial_upper, float) / sx)
        x_lo[-1] = np.maximum(x_lo[-1], np.asarray(p.final_lower, float) / sx)
        x_hi[-1] = np.minimum(x_hi[-1], np.asarray(p.final_upper, float) / sx)
        u_lo = np.tile(np.asarray(p.control_lower, float) / su, (self.n_control_nodes, 1))
        u_hi = np.tile(np.asarray(p.control_upper, float) / su, (self.n_control_nodes, 1))
        tf_lo, tf_hi = (b / self.time_scale_s for b in p.final_time_bounds_s)
        self.z_lower = np.concatenate([x_lo.ravel(), u_lo.ravel(), [tf_lo]])
        self.z_upper = np.concatenate([x_hi.ravel(), u_hi.ravel(), [tf_hi]])

    # ------------------------------------------------------------------ packing
    def pack(self, guess: TrajectoryGuess) -> np.ndarray:
        """The scaled decision vector of a guess (interpolated onto the nodes, clipped to the
        bounds)."""
        p = self.problem
        t = np.asarray(guess.time_s, dtype=float)
        tf = float(t[-1] - t[0])
        node_t = t[0] + np.linspace(0.0, tf, self.nodes + 1)
        states = np.column_stack([np.interp(node_t, t, guess.states[:, i])
                                  for i in range(p.n_states)])
        control_t = node_t[:self.n_control_nodes] if self.control_interpolation == "linear" \
            else node_t[:-1] + 0.5 * tf / self.nodes
        controls = np.column_stack([np.interp(control_t, t, guess.controls[:, i])
                                    for i in range(p.n_controls)])
        return self._scaled(states, controls, tf)

    def _scaled(self, states: np.ndarray, controls: np.ndarray, tf: float) -> np.ndarray:
        """z of states (N+1, nx) and controls (n_control_nodes, nu) at the nodes, clipped."""
        z = np.concatenate([(states / self.state_scale).ravel(),
                            (controls / self.control_scale).ravel(), [tf / self.time_scale_s]])
        return np.clip(z, self.z_lower, self.z_upper)

    def unpack(self, z: np.ndarray):
        """(time_s (N+1,), states (N+1, nx), controls (N+1, nu), tf) of a scaled vector."""
        p, n = self.problem, self.nodes
        nz_x = (n + 1) * p.n_states
        nz_u = self.n_control_nodes * p.n_controls
        states = z[:nz_x].reshape(n + 1, p.n_states) * self.state_scale
        controls = z[nz_x:nz_x + nz_u].reshape(self.n_control_nodes, p.n_controls) * \
            self.control_scale
        if self.control_interpolation == "constant":
            controls = np.vstack([controls, controls[-1]])
        tf = float(z[-1] * self.time_scale_s)
        return np.linspace(0.0, tf, n + 1), states, controls, tf

    def measure(self, z: np.ndarray) -> tuple[float, float]:
        """(max scaled defect, max scaled constraint excess outside the defects)."""
        g = np.asarray(self._g_function(z)).ravel()
        defect = float(np.max(np.abs(g[:self.n_defects]), initial=0.0))
        rest = g[self.n_defects:]
        excess = np.maximum(rest - self.g_upper[self.n_defects:],
                            self.g_lower[self.n_defects:] - rest)
        return defect, float(np.max(excess, initial=0.0))

    def solution(self, z: np.ndarray, solver: str, converged: bool, message: str,
                 iterations: int, wall_time_s: float, objective: float,
                 multipliers: tuple[np.ndarray, np.ndarray] | None = None
                 ) -> TrajectorySolution:
        """The TrajectorySolution of a scaled vector z found by `solver` (objective: f(z), the
        scaled objective the NLP minimizes; multipliers: of g and of z's bounds, if any)."""
        z = np.asarray(z, dtype=float).ravel()
        t, states, controls, tf = self.unpack(z)
        defect, excess = self.measure(z)
        return TrajectorySolution(
            problem_name=self.problem.name, solver=solver,
            control_interpolation=self.control_interpolation, time_s=t, states=states,
            controls=controls, final_time_s=tf, objective=float(objective) *
            self.problem.objective_scale, converged=bool(converged), message=str(message),
            iterations=int(iterations), wall_time_s=float(wall_time_s), max_defect=defect,
            max_path_violation=excess,
            constraint_multipliers=None if multipliers is None else multipliers[0],
            bound_multipliers=None if multipliers is None else multipliers[1])

    # ------------------------------------------------------------------ solvers
    def solve(self, guess: TrajectoryGuess | np.ndarray | TrajectorySolution,
              solver: str = "ipopt", max_iterations: int = 1000, tolerance: float = 1e-8,
              progress: ProgressCallback | None = None) -> TrajectorySolution:
        """Solve from a guess: a TrajectoryGuess, a scaled decision vector (e.g. the previous
        solution's on this grid), or a solution, e.g. a neighbouring vehicle's (a front, a
        sweep, a dispersed case): its states, and with IPOPT its multipliers too when it was
        solved on a grid like this one (a primal-dual warm start, IPOPT_WARM_START, and
        IPOPT_WARM_START_INFEASIBLE where it violates this problem's inequalities)."""
        if solver not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, found {solver!r}")
        multipliers = None
        if isinstance(guess, TrajectorySolution):
            z0 = self.decision_vector(guess)
            if (guess.constraint_multipliers is not None and guess.bound_multipliers is not None
                    and guess.constraint_multipliers.size == self.g_lower.size
                    and guess.bound_multipliers.size == z0.size):
                multipliers = (guess.constraint_multipliers, guess.bound_multipliers)
        else:
            z0 = guess if isinstance(guess, np.ndarray) else self.pack(guess)
        if solver == "ipopt":
            return self._solve_ipopt(z0, max_iterations, tolerance, progress, multipliers)
        return self._solve_slsqp(z0, max_iterations, tolerance, progress)

    def decision_vector(self, solution: TrajectorySolution) -> np.ndarray:
        """The scaled decision vector of a solution (a warm start): node for node when it is on
        this grid (same nodes and control interpolation), else interpolated like a guess."""
        if (solution.time_s.size == self.nodes + 1
                and solution.control_interpolation == self.control_interpolation):
            return self._scaled(solution.states, solution.controls[:self.n_control_nodes],
                                solution.final_time_s)
        return self.pack(TrajectoryGuess(solution.time_s, solution.states, solution.controls))

    def _solve_ipopt(self, z0, max_iterations, tolerance, progress, multipliers=None):
        options = {"ipopt.max_iter": int(max_iterations), "ipopt.tol": float(tolerance),
                   "ipopt.constr_viol_tol": 1e-9, "ipopt.print_level": 0, "print_time": False,
                   "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive"}
        start_values = {}
        if multipliers is not None:
            options.update(IPOPT_WARM_START)
            if self.measure(z0)[1] > FEASIBLE_EXCESS:
                options.update(IPOPT_WARM_START_INFEASIBLE)
            start_values = {"lam_g0": multipliers[0],
                            "lam_x0": multipliers[1]}
        callback = _IpoptProgress(self, progress) if progress else None
        if callback is not None:
            options["iteration_callback"] = callback
        nlp = {"x": self.nlp_variables, "f": self.nlp_objective, "g": self.nlp_constraints}
        solver = ca.nlpsol("multiple_shooting", "ipopt", nlp, options)  # type: ignore[arg-type]
        start = time.perf_counter()
        result = solver(x0=z0, lbx=self.z_lower, ubx=self.z_upper, lbg=self.g_lower,
                        ubg=self.g_upper, **start_values)
        wall = time.perf_counter() - start
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        converged = bool(stats.get("success", False))
        return self.solution(np.asarray(result["x"]).ravel(), "ipopt", converged, status,
                             stats.get("iter_count", 0), wall, float(result["f"]),
                             (np.asarray(result["lam_g"]).ravel(),
                              np.asarray(result["lam_x"]).ravel()))

    def _solve_slsqp(self, z0, max_iterations, tolerance, progress):
        z, f_z, g_z = self.nlp_variables, self.nlp_objective, self.nlp_constraints
        f = ca.Function("objective", [z], [f_z])
        grad = ca.Function("objective_gradient", [z], [ca.gradient(f_z, z)])
        jac = ca.Function("constraint_jacobian", [z], [ca.jacobian(g_z, z)])
        g = self._g_function
        lo, hi = self.g_lower, self.g_upper
        equal = np.isclose(lo, hi)
        lower_rows = ~equal & np.isfinite(lo)
        upper_rows = ~equal & np.isfinite(hi)
        cache: dict[str, tuple[bytes, np.ndarray]] = {}

        def cached(name, function, z):  # SLSQP asks for the same point's g and J twice
            key = z.tobytes()
            if name not in cache or cache[name][0] != key:
                value = function(z)
                value = value.full() if hasattr(value, "full") else value
                cache[name] = (key, np.asarray(value))
            return cache[name][1]

        def g_eq(z):
            return cached("g", g, z).ravel()[equal] - lo[equal]

        def g_in(z):
            values = cached("g", g, z).ravel()
            return np.concatenate([values[lower_rows] - lo[lower_rows],
                                   hi[upper_rows] - values[upper_rows]])

        def j_eq(z):
            return cached("jac", jac, z)[equal]

        def j_in(z):
            full = cached("jac", jac, z)
            return np.vstack([full[lower_rows], -full[upper_rows]])

        constraints = [{"type": "eq", "fun": g_eq, "jac": j_eq}]
        if np.any(lower_rows) or np.any(upper_rows):
            constraints.append({"type": "ineq", "fun": g_in, "jac": j_in})
        iteration = [0]

        def report(z):
            iteration[0] += 1
            if progress is not None:
                defect, excess = self.measure(z)
                progress(iteration[0], float(f(z)) * self.problem.objective_scale,
                         max(defect, excess))

        start = time.perf_counter()
        result = minimize(lambda z: float(f(z)), z0, jac=lambda z: np.asarray(grad(z)).ravel(),
                          bounds=list(zip(self.z_lower, self.z_upper, strict=True)),
                          constraints=constraints, method="SLSQP", callback=report,
                          options={"maxiter": int(max_iterations), "ftol": float(tolerance)})
        wall = time.perf_counter() - start
        return self.solution(result.x, "slsqp", bool(result.success), result.message,
                             result.nit, wall, float(result.fun))


class _IpoptProgress(ca.Callback):
    """CasADi iteration callback: reports (iteration, objective, constraint violation) as the
    SLSQP path does: the problem's objective (IPOPT sees it divided by objective_scale) and the
    larger of the max scaled defect and constraint excess."""

    def __init__(self, transcription: MultipleShooting, progress: ProgressCallback):
        ca.Callback.__init__(self)
        self.transcription, self.progress, self.iteration = transcription, progress, 0
        self.nx = transcription.nlp_variables.numel()
        self.ng = transcription.nlp_constraints.numel()
        self.construct("ipopt_progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name in ("f",):
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.iteration += 1
        defect, excess = self.transcription.measure(np.asarray(arg[0]).ravel())
        self.progress(self.iteration, float(arg[1]) * self.transcription.problem.objective_scale,
                      max(defect, excess))
        return [0]
