"""Chemical-equilibrium gas model built on NASA CEA (PyPI package ``cea``).

Normal shocks come from CEA's ``ShockSolver`` (incident shock, equilibrium, with transport);
where it does not converge, from a Rankine-Hugoniot iteration on CEA ``HP`` equilibrium solves.
The stagnation state comes from CEA ``SP`` solves (isentropic compression of the post-shock gas
to rest). Oblique shocks solve paper Eq. 5, tan(beta - theta) = V_n2 / V_t2, with the
equilibrium normal shock on the normal component.

Units at the CEA boundary (cea 3.x, see its Python API docs): pressure in bar, enthalpy and
entropy in kJ/kg and kJ/(kg K) on output, solver inputs h/R and s/R with h, s in J/kg and
J/(kg K) and R = cea.R in J/(kmol K), viscosity in millipoise. Everything here is converted to SI.

Documented choices and fallbacks:
- The freestream mixture is a mole-fraction dict, renormalized to 1 (default Mars 95.3 % CO2,
  2.7 % N2, 1.6 % Ar). Ions are on by default.
- Every CEA solve's convergence flag is checked; a failure raises CEAConvergenceError naming the
  state. The one fallback: where the ionized solve fails, the ion-free solve is accepted if its
  temperature is at most ``ion_fallback_max_t`` (default 4000 K). CEA's ionized solve does not
  converge at low temperatures (post-shock T below about 2000 K here, normal velocity below about
  2.5 km/s), where ions are negligible and the two solves agree to 1e-6 once both converge.
  Since T2 rises with the normal velocity, once the fallback was taken for a flight condition
  the ionized try is skipped below that normal velocity (a failed try costs ~10 solves).
- Weak shocks, normal Mach number below 3 (T2 well under 1000 K, no chemistry), are
  frozen-composition, thermally perfect Rankine-Hugoniot solutions with CEA's h(T), c_p(T) of the
  unreacted mixture: CEA's shock solver is slow or fails there, and CEA's equilibrium solves
  refuse post-shock temperatures under 200 K (cold Mars freestreams). Below normal Mach 1.02
  (deflections of hundredths of a degree at hypersonic speed) the shock is a perfect-gas shock
  with the freestream gamma.
- Leeward Prandtl-Meyer expansion: calorically perfect with the frozen freestream gamma (CEA's
  frozen c_p of the reactant mixture at T_inf) and the mixture gas constant. Its viscosity is
  CEA's transport viscosity of the freestream mixture at max(T_inf, 200 K), scaled by
  (T/T_anchor)^omega (omega = 0.75); 200 K is the lower limit of CEA's thermodynamic fits, below
  which CEA's freestream enthalpy and c_p are polynomial extrapolations.
- NormalShockState.h2 and s2 are on CEA's absolute scale (enthalpy of formation included).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import cea
import numpy as np

# scipy (optimize, interpolate) is imported in the methods that build a table: a run whose
# tables all come from the cache never needs it (~0.5 s of CPU a process)
from .perfect_gas import (
    ExpansionResult,
    Freestream,
    NormalShockState,
    ObliqueShockResult,
    PerfectGas,
    StagnationState,
    newtonian_fill,
    prandtl_meyer_expansion,
)

MARS_COMPOSITION = {"CO2": 0.953, "N2": 0.027, "Ar": 0.016}
THERMO_T_MIN = 200.0  # K, lower limit of CEA's NASA-9 fits of CO2, N2, Ar
MIN_NORMAL_MACH = 1.02  # below this the shock is treated as frozen (see module doc)
RH_MACH = 3.0  # below this normal Mach number: frozen-composition Rankine-Hugoniot
_BAR = 1.0e5  # Pa
_MILLIPOISE = 1.0e-4  # Pa s
_BETA_SWEEP_END = math.radians(89.5)


class CEAConvergenceError(RuntimeError):
    """A CEA solve did not converge (or gave an unphysical state); the message names the state."""


@dataclass(frozen=True)
class _Solvers:
    """CEA objects for one species set (with or without ions)."""

    reactants: cea.Mixture
    products: cea.Mixture
    weights: np.ndarray
    shock: cea.ShockSolver
    eq: cea.EqSolver


@dataclass
class _Sweep:
    """Equilibrium oblique shocks sampled over shock angle, for one flight condition."""

    beta: np.ndarray
    theta: np.ndarray
    states: dict  # name -> array over the samples (cp, t_e, p_e, rho_e, mu_e, u_e)
    theta_max: float
    beta_max: float


class CEAEquilibriumGas:
    """Equilibrium real gas from NASA CEA for a freestream mole-fraction mixture."""

    name = "cea_equilibrium"
    model_version = 1  # bump when the physics changes, to invalidate cached tables

    def __init__(
        self,
        composition: dict[str, float] | None = None,
        ions: bool = True,
        ion_fallback_max_t: float = 4000.0,
        n_beta_samples: int = 120,
        n_weak_samples: int = 16,
        leeward_viscosity_exponent: float = 0.75,
    ):
        comp = dict(MARS_COMPOSITION if composition is None else composition)
        if not comp or any(not (float(x) >= 0.0) for x in comp.values()):
            raise ValueError(f"composition needs non-negative mole fractions, got {comp}")
        total = sum(float(x) for x in comp.values())
        if not total > 0.0:
            raise ValueError(f"composition mole fractions sum to {total}")
        self.composition = {k: float(v) / total for k, v in comp.items() if float(v) > 0.0}
        self.ions = bool(ions)
        self.ion_fallback_max_t = float(ion_fallback_max_t)
        self.n_beta_samples = int(n_beta_samples)
        self.n_weak_samples = int(n_weak_samples)
        self.leeward_viscosity_exponent = float(leeward_viscosity_exponent)
        # CEA prints a warning line for every failed try; convergence flags are checked here.
        cea.set_log_level(cea.LOG_CRITICAL)
        names = list(self.composition)
        moles = np.array([self.composition[n] for n in names])
        self._solvers = {flag: _make_solvers(names, moles, flag) for flag in {self.ions, False}}
        weights = self._solvers[False].weights
        # weights are grams per mole-fraction unit: their sum is the mixture molar mass, g/mol
        self.molar_mass = float(np.sum(weights)) * 1.0e-3  # kg/mol
        self.gas_constant = cea.R / float(np.sum(weights))  # J/(kg K)
        self._sweeps: dict[tuple, _Sweep] = {}
        self._freestreams: dict[tuple, Freestream] = {}
        self._ion_floor: dict[tuple, float] = {}  # condition -> highest u1 of an ion fallback

    @property
    def product_species(self) -> tuple[str, ...]:
        """CEA's product species: every species of its thermo database made of the freestream's
        elements (N2-CH4 brings CN, HCN, H, C2H2, ... and graphite), with ions if enabled."""
        return tuple(self._solvers[self.ions].products.species_names)

    def cache_params(self) -> dict:
        """Everything the results depend on (used in the table cache key)."""
        return {
            "model": self.name,
            "model_version": self.model_version,
            "cea_version": cea.__version__,
            "composition": {k: self.composition[k] for k in sorted(self.composition)},
            "ions": self.ions,
            "ion_fallback_max_t": self.ion_fallback_max_t,
            "n_beta_samples": self.n_beta_samples,
            "n_weak_samples": self.n_weak_samples,
            "leeward_viscosity_exponent": self.leeward_viscosity_exponent,
        }

    # ----------------------------------------------------------------------- CEA wrappers

    def _eq_solve(self, kind: int, state1: float, state2_bar: float, ions: bool):
        """One CEA equilibrium solve (TP, HP, SP) with a fresh solution object: a failed solve
        leaves a bad initial guess behind that spoils the next ones."""
        s = self._solvers[ions]
        soln = cea.EqSolution(s.eq)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            s.eq.solve(soln, kind, state1, state2_bar, s.weights)
        if not soln.converged or not (soln.T > 0.0 and soln.density > 0.0):
            return None
        return soln

    def _eq_solve_checked(self, kind: int, state1: float, state2_bar: float, label: str):
        """Equilibrium solve with ions (if enabled) and the documented ion-free fallback."""
        if self.ions:
            soln = self._eq_solve(kind, state1, state2_bar, True)
            if soln is not None:
                return soln
        soln = self._eq_solve(kind, state1, state2_bar, False)
        if soln is None:
            raise CEAConvergenceError(
                f"CEA {label} solve did not converge at h or s = {state1 * cea.R:.6g} (SI), "
                f"p = {state2_bar * _BAR:.6g} Pa (ions={self.ions}, ion-free retry failed too)"
            )
        if self.ions and soln.T > self.ion_fallback_max_t:
            raise CEAConvergenceError(
                f"CEA {label} solve with ions did not converge; the ion-free solution "
                f"(T = {soln.T:.1f} K) is above the fallback limit {self.ion_fallback_max_t} K"
            )
        return soln

    def _shock_cea(self, u1: float, fs: Freestream, ions: bool) -> dict | None:
        """CEA incident-shock solve; None if it did not converge or is unphysical."""
        s = self._solvers[ions]
        soln = cea.ShockSolution(s.shock, reflected=False)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            s.shock.solve(soln, s.weights, fs.t, fs.p / _BAR, u1=u1, reflected=False)
        if not soln.converged:
            return None
        out = {
            "t2": float(soln.T[1]),
            "p2": float(soln.P[1]) * _BAR,
            "rho2": float(soln.density[1]),
            "h2": float(soln.enthalpy[1]) * 1.0e3,
            "u2": float(soln.velocity[1]),
            "mu2": float(soln.viscosity[1]) * _MILLIPOISE,
            "a2": float(soln.sonic_velocity[1]),
            "s2": float(soln.entropy[1]) * 1.0e3,
        }
        ok = (
            all(math.isfinite(v) for v in out.values())
            and out["t2"] > fs.t
            and out["p2"] > fs.p
            and out["rho2"] > fs.rho
            and 0.0 < out["u2"] < u1
            and out["mu2"] > 0.0
        )
        return out if ok else None

    def _shock_rankine_hugoniot(self, u1: float, fs: Freestream) -> dict:
        """Equilibrium normal shock from Rankine-Hugoniot on CEA HP solves (ion-free).

        Fallback where CEA's shock solver does not converge. With eps = rho1/rho2:
        p2 = p1 + rho1 u1^2 (1 - eps), h2 = h1 + u1^2 (1 - eps^2) / 2, and rho2 = rho(h2, p2)
        from CEA; the root in eps is bracketed away from the trivial eps = 1 (and rho2/rho1 < 100).
        """
        from scipy import optimize

        s = self._solvers[False]
        h1 = float(s.reactants.calc_property(cea.ENTHALPY, s.weights, fs.t))  # J/kg
        label = (f"the HP Rankine-Hugoniot fallback after CEA's shock solver failed (u1 = "
                 f"{u1:.6g} m/s, T1 = {fs.t:.6g} K, p1 = {fs.p:.6g} Pa)")

        def state(eps):
            p2 = fs.p + fs.rho * u1 * u1 * (1.0 - eps)
            h2 = h1 + 0.5 * u1 * u1 * (1.0 - eps * eps)
            soln = self._eq_solve(cea.HP, h2 / cea.R, p2 / _BAR, False)
            if soln is None:
                raise CEAConvergenceError(f"CEA HP solve did not converge in {label}")
            return soln, p2, h2

        def residual(eps):
            return eps - fs.rho / state(eps)[0].density

        mn2 = (u1 / fs.a) ** 2
        g = fs.gamma
        eps_frozen = ((g - 1.0) * mn2 + 2.0) / ((g + 1.0) * mn2)
        eps_hi = 1.0 - 0.5 * (1.0 - eps_frozen)  # between the shock root and the trivial root
        eps = optimize.brentq(residual, 0.01, eps_hi, xtol=1e-14, rtol=1e-11)
        soln, p2, h2 = state(eps)
        return {
            "t2": float(soln.T),
            "p2": p2,
            "rho2": float(soln.density),
            "h2": h2,
            "u2": u1 * eps,
            "mu2": float(soln.viscosity) * _MILLIPOISE,
            "a2": math.sqrt(float(soln.gamma_s) * p2 / float(soln.density)),
            "s2": float(soln.entropy) * 1.0e3,
        }

    def _shock_frozen(self, u1: float, fs: Freestream) -> dict:
        """Rankine-Hugoniot of the unreacted mixture, thermally perfect (CEA's h(T), c_p(T)).

        For weak shocks (normal Mach < RH_MACH, T2 well under 1000 K) where equilibrium
        chemistry is inactive; it also works below 200 K, where CEA's equilibrium solves refuse
        the state, through CEA's polynomial extrapolation of h and c_p.
        """
        from scipy import optimize

        s = self._solvers[False]
        mix, w, gas_r = s.reactants, s.weights, self.gas_constant
        h1 = float(mix.calc_property(cea.ENTHALPY, w, fs.t))
        label = f"frozen shock (u1 = {u1:.6g} m/s, T1 = {fs.t:.6g} K, p1 = {fs.p:.6g} Pa)"

        def temperature(h):
            t = fs.t
            for _ in range(60):  # Newton on h(T) = h; c_p > 0 makes it monotonic
                cp = float(mix.calc_property(cea.FROZEN_CP, w, t))
                step = (h - float(mix.calc_property(cea.ENTHALPY, w, t))) / cp
                t += step
                if abs(step) < 1e-12 * t:
                    return t
            raise CEAConvergenceError(f"{label}: T(h) did not converge at h = {h:.6g} J/kg")

        def state(eps):
            p2 = fs.p + fs.rho * u1 * u1 * (1.0 - eps)
            t2 = temperature(h1 + 0.5 * u1 * u1 * (1.0 - eps * eps))
            return p2, t2

        def residual(eps):
            p2, t2 = state(eps)
            return eps - fs.rho * gas_r * t2 / p2

        mn2 = (u1 / fs.a) ** 2
        g = fs.gamma
        eps_frozen = ((g - 1.0) * mn2 + 2.0) / ((g + 1.0) * mn2)
        eps_lo, eps_hi = 0.5 * eps_frozen, 1.0 - 0.5 * (1.0 - eps_frozen)
        if not (residual(eps_lo) < 0.0 < residual(eps_hi)):
            raise CEAConvergenceError(f"{label}: no shock solution bracketed")
        eps = optimize.brentq(residual, eps_lo, eps_hi, xtol=1e-15, rtol=1e-13)
        p2, t2 = state(eps)
        cp2 = float(mix.calc_property(cea.FROZEN_CP, w, t2))
        return {
            "t2": t2,
            "p2": p2,
            "rho2": p2 / (gas_r * t2),
            "h2": h1 + 0.5 * u1 * u1 * (1.0 - eps * eps),
            "u2": u1 * eps,
            "mu2": float(self._mixture_viscosity(t2, p2)),
            "a2": math.sqrt(cp2 / (cp2 - gas_r) * gas_r * t2),
            "s2": float(mix.calc_property(cea.ENTROPY, w, t2, pressure=p2 / _BAR)),
        }

    def _normal_shock_raw(self, u1: float, fs: Freestream):
        """Post-shock state for normal velocity u1; returns (state dict, ions used).

        Ionized CEA shock solve first; where it fails, the ion-free one (and its temperature
        must be below ion_fallback_max_t). The post-shock temperature rises with u1, so below
        the highest u1 where the fallback was taken the ionized try is skipped (a failed try
        costs 10x a solve). Weak shocks (normal Mach < RH_MACH, T2 well under 1000 K) are
        frozen-composition shocks (_shock_frozen): CEA's shock solver is slow or fails there,
        and chemistry and ions are inactive.
        """
        key = (fs.velocity, fs.rho, fs.t)
        floor = self._ion_floor.get(key, 0.0)
        out: dict | None
        if u1 < RH_MACH * fs.a:
            out = self._shock_frozen(u1, fs)
        else:
            if self.ions and u1 > floor:
                out = self._shock_cea(u1, fs, True)
                if out is not None:
                    return out, True
            out = self._shock_cea(u1, fs, False)
            if out is None:
                out = self._shock_rankine_hugoniot(u1, fs)
        if self.ions and out["t2"] > self.ion_fallback_max_t:
            raise CEAConvergenceError(
                f"CEA shock solve with ions did not converge at u1 = {u1:.6g} m/s, "
                f"T1 = {fs.t:.6g} K, p1 = {fs.p:.6g} Pa; the ion-free T2 = {out['t2']:.1f} K is "
                f"above the fallback limit {self.ion_fallback_max_t} K"
            )
        if self.ions and floor < u1 and u1 >= RH_MACH * fs.a:
            self._ion_floor[key] = u1  # the fallback was taken here
        return out, False

    # ----------------------------------------------------------------------- freestream

    def freestream(self, velocity: float, rho1: float, t1: float) -> Freestream:
        key = (float(velocity), float(rho1), float(t1))
        if key in self._freestreams:
            return self._freestreams[key]
        for label, value in zip(("velocity", "density", "temperature"), key, strict=True):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"flight condition {label} must be positive and finite: {value}")
        s = self._solvers[False]
        cp_fr = float(s.reactants.calc_property(cea.FROZEN_CP, s.weights, t1))  # J/(kg K)
        gamma = cp_fr / (cp_fr - self.gas_constant)
        p1 = rho1 * self.gas_constant * t1
        a1 = math.sqrt(gamma * self.gas_constant * t1)
        fs = Freestream(
            velocity=key[0],
            rho=key[1],
            t=key[2],
            p=p1,
            q=0.5 * rho1 * velocity**2,
            gamma=gamma,
            gas_constant=self.gas_constant,
            a=a1,
            mach=velocity / a1,
            mu=float(self._mixture_viscosity(t1, p1)),
        )
        self._freestreams[key] = fs
        return fs

    def _mixture_viscosity(self, t: float, p: float) -> float:
        """CEA transport viscosity of the (cold, unreacted) mixture at T, p; below 200 K, the
        200 K value scaled by (T / 200 K)^omega (see module doc)."""
        t_anchor = max(t, THERMO_T_MIN)
        soln = self._eq_solve(cea.TP, t_anchor, p / _BAR, False)
        # CEA's TP solve of N2-CH4 (Titan) fails at some cold (T, p) pairs (e.g. 300 K, 149 Pa)
        # and converges at their neighbours: the viscosity of an ideal gas does not depend on
        # the pressure (measured: within 1e-4 from 20 Pa to 1 kPa at 307 K), so retry at 1 bar
        # and 0.1 bar; a state where the first solve converges is unchanged.
        for retry_bar in (1.0, 0.1):
            if soln is not None:
                break
            soln = self._eq_solve(cea.TP, t_anchor, retry_bar, False)
        if soln is None:
            raise CEAConvergenceError(
                f"CEA TP solve did not converge at T = {t_anchor:.6g} K, p = {p:.6g} Pa"
            )
        mu_anchor = float(soln.viscosity) * _MILLIPOISE
        return mu_anchor * (t / t_anchor) ** self.leeward_viscosity_exponent

    # ----------------------------------------------------------------------- normal shock

    def normal_shock(self, velocity: float, rho1: float, t1: float) -> NormalShockState:
        """Equilibrium normal shock (NASA CEA incident shock)."""
        fs = self.freestream(velocity, rho1, t1)
        if velocity < MIN_NORMAL_MACH * fs.a:
            raise ValueError(f"normal shock needs M >= {MIN_NORMAL_MACH}, got M = {fs.mach:.4g}")
        out, _ = self._normal_shock_raw(fs.velocity, fs)
        return NormalShockState(
            v1=fs.velocity,
            rho1=fs.rho,
            t1=fs.t,
            p1=fs.p,
            q1=fs.q,
            cp_normal=(out["p2"] - fs.p) / fs.q,
            **out,
        )

    def stagnation(self, velocity: float, rho1: float, t1: float) -> StagnationState:
        """Normal shock, then isentropic equilibrium compression of the post-shock gas to rest.

        Newton on the isentrope s = s2: dh = dp / rho, so p <- p + rho (H0 - h(s2, p)).
        """
        fs = self.freestream(velocity, rho1, t1)
        ns = self.normal_shock(velocity, rho1, t1)
        h0 = ns.h2 + 0.5 * ns.u2**2
        p = ns.p2 + 0.5 * ns.rho2 * ns.u2**2  # incompressible first guess
        label = f"stagnation SP (V = {velocity:.6g} m/s, rho1 = {rho1:.6g}, T1 = {t1:.6g} K)"
        for _ in range(30):
            soln = self._eq_solve_checked(cea.SP, ns.s2 / cea.R, p / _BAR, label)
            step = float(soln.density) * (h0 - float(soln.enthalpy) * 1.0e3)
            p += step
            if abs(step) < 1.0e-7 * p:
                break
        else:
            raise CEAConvergenceError(f"{label}: isentropic compression did not converge")
        soln = self._eq_solve_checked(cea.SP, ns.s2 / cea.R, p / _BAR, label)
        return StagnationState(
            p0=p,
            t0=float(soln.T),
            rho0=float(soln.density),
            h0=h0,
            mu0=float(soln.viscosity) * _MILLIPOISE,
            cp_max=(p - fs.p) / fs.q,
        )

    def cp_max(self, velocity: float, rho1: float, t1: float) -> float:
        """Modified-Newtonian stagnation coefficient (p0 - p_inf) / q_inf."""
        return self.stagnation(velocity, rho1, t1).cp_max

    # ----------------------------------------------------------------------- oblique shocks

    def _frozen(self, fs: Freestream) -> PerfectGas:
        return PerfectGas(gamma=fs.gamma, gas_constant=self.gas_constant)

    def _oblique_at_beta(self, beta: float, fs: Freestream):
        """Deflection and edge state behind an equilibrium oblique shock of angle beta."""
        vn1 = fs.velocity * math.sin(beta)
        vt = fs.velocity * math.cos(beta)
        out, used_ions = self._normal_shock_raw(vn1, fs)
        theta = beta - math.atan(out["u2"] / vt)  # paper Eq. 5: tan(beta - theta) = V_n2 / V_t2
        state = {
            "cp": (out["p2"] - fs.p) / fs.q,
            "t_e": out["t2"],
            "p_e": out["p2"],
            "rho_e": out["rho2"],
            "mu_e": out["mu2"],
            "u_e": math.hypot(out["u2"], vt),
        }
        return theta, state, used_ions

    def _sweep(self, velocity: float, rho1: float, t1: float) -> _Sweep:
        """Sample the weak branch over beta and locate detachment (cached per condition)."""
        from scipy import optimize

        key = (float(velocity), float(rho1), float(t1))
        if key in self._sweeps:
            return self._sweeps[key]
        fs = self.freestream(velocity, rho1, t1)
        if fs.mach < 1.1:
            raise ValueError(f"oblique shocks need a supersonic freestream, M = {fs.mach:.4g}")
        beta_lo = math.asin(MIN_NORMAL_MACH / fs.mach)
        # uniform in beta, plus points graded towards the Mach wave where C_p(beta) bends most
        mn_weak = 1.0 + np.geomspace(MIN_NORMAL_MACH - 1.0, 2.0, self.n_weak_samples)
        betas = np.linspace(beta_lo, _BETA_SWEEP_END, self.n_beta_samples)
        betas = np.unique(np.concatenate([betas, np.arcsin(np.minimum(mn_weak / fs.mach, 1.0))]))
        keep = np.concatenate([[True], np.diff(betas) > 1e-4])  # near-duplicates only add noise
        betas = betas[keep]
        thetas = np.empty_like(betas)
        states = []
        # from strong to weak, so that the ion fallback floor is found once (_normal_shock_raw)
        for i in range(len(betas) - 1, -1, -1):
            thetas[i], st, _ = self._oblique_at_beta(betas[i], fs)
            states.append(st)
        states.reverse()
        i_max = int(np.argmax(thetas))
        if i_max in (0, len(betas) - 1):
            raise CEAConvergenceError(f"no interior detachment maximum for {fs}")
        res = optimize.minimize_scalar(
            lambda b: -self._oblique_at_beta(b, fs)[0],
            bounds=(betas[i_max - 1], betas[i_max + 1]),
            method="bounded",
            options={"xatol": 1e-7},
        )
        beta_max = float(res.x)
        theta_max, st_max, _ = self._oblique_at_beta(beta_max, fs)
        # weak branch below the refined maximum (a sample within noise of it would repeat u = 0)
        weak = (betas < beta_max) & (thetas < theta_max - 1e-9)
        weak[0] = True  # beta_lo: the lower end of the equilibrium range
        beta_w = np.concatenate([betas[weak], [beta_max]])
        theta_w = np.concatenate([thetas[weak], [theta_max]])
        if np.any(np.diff(theta_w) <= 0.0):
            raise CEAConvergenceError(f"equilibrium theta(beta) is not monotonic below detachment "
                                      f"for {fs}")
        names = list(st_max)
        arrays = {n: np.array([s[n] for s, w in zip(states, weak, strict=True) if w] + [st_max[n]])
                  for n in names}
        sweep = _Sweep(beta=beta_w, theta=theta_w, states=arrays, theta_max=theta_max,
                       beta_max=beta_max)
        self._sweeps[key] = sweep
        return sweep

    def detachment(self, velocity: float, rho1: float, t1: float) -> tuple[float, float]:
        """(theta_max, beta at theta_max), rad, of the equilibrium oblique shock."""
        sw = self._sweep(velocity, rho1, t1)
        return sw.theta_max, sw.beta_max

    def _result(self, theta, fs, values: dict, velocity, rho1, t1) -> ObliqueShockResult:
        """Assemble a result: freestream at theta <= 0, frozen shocks at the weakest angles,
        modified Newtonian beyond detachment."""
        sw = self._sweep(velocity, rho1, t1)
        detached = theta > sw.theta_max
        frozen = self._frozen(fs)
        weak = theta < sw.theta[0]  # below the weakest equilibrium sample, normal Mach 1.02
        if np.any(weak):
            fr = frozen.oblique_shock(velocity, rho1, t1, np.where(weak, theta, 0.0))
            for n in values:
                values[n] = np.where(weak, getattr(fr, n), values[n])
            # this model's viscosity, not the perfect gas's Sutherland law (T_e is about T_inf)
            mu_weak = fs.mu * (fr.t_e / fs.t) ** self.leeward_viscosity_exponent
            values["mu_e"] = np.where(weak, mu_weak, values["mu_e"])
        if np.any(detached):
            ns = self.normal_shock(velocity, rho1, t1)
            newtonian_fill(theta, values, detached, ns, self.cp_max(velocity, rho1, t1), fs)
        return ObliqueShockResult(deflection=theta, detached=detached, **values)

    def oblique_shock(self, velocity, rho1, t1, deflection_rad) -> ObliqueShockResult:
        """Equilibrium tangent wedge: for each deflection, iterate paper Eq. 5 on beta (Brent's
        method on the weak branch, one CEA normal-shock solve per iterate)."""
        from scipy import optimize

        fs = self.freestream(velocity, rho1, t1)
        theta = np.asarray(deflection_rad, dtype=float)
        sw = self._sweep(velocity, rho1, t1)
        beta_lo, theta_lo = sw.beta[0], sw.theta[0]  # normal Mach 1.02
        names = ("beta", "cp", "t_e", "p_e", "rho_e", "mu_e", "u_e")
        values = {n: np.zeros(theta.shape) for n in names}
        for idx in np.ndindex(theta.shape):
            th = float(theta[idx])
            if not (theta_lo <= th <= sw.theta_max):
                continue  # filled by _result
            if th == sw.theta_max:
                beta = sw.beta_max
            else:
                beta = optimize.brentq(
                    lambda b, th=th: self._oblique_at_beta(b, fs)[0] - th,
                    beta_lo,
                    sw.beta_max,
                    xtol=1e-10,
                )
            _, st, _ = self._oblique_at_beta(beta, fs)
            values["beta"][idx] = beta
            for n, v in st.items():
                values[n][idx] = v
        return self._result(theta, fs, values, velocity, rho1, t1)

    def oblique_shock_table(self, velocity, rho1, t1, deflection_rad) -> ObliqueShockResult:
        """Same as oblique_shock, but interpolated from the sweep over beta (for tables).

        Every quantity is a cubic spline in u = sqrt(theta_max - theta): theta(beta) has a
        quadratic maximum at detachment, so the states are smooth in u but not in theta there.
        """
        from scipy import interpolate

        fs = self.freestream(velocity, rho1, t1)
        theta = np.asarray(deflection_rad, dtype=float)
        sw = self._sweep(velocity, rho1, t1)
        u = np.sqrt(np.maximum(sw.theta_max - sw.theta, 0.0))[::-1]  # increasing
        u_query = np.sqrt(np.clip(sw.theta_max - theta, 0.0, sw.theta_max))
        values = {"beta": interpolate.CubicSpline(u, sw.beta[::-1])(u_query)}
        for n, arr in sw.states.items():
            values[n] = interpolate.CubicSpline(u, arr[::-1])(u_query)
        return self._result(theta, fs, values, velocity, rho1, t1)

    # ----------------------------------------------------------------------- expansion

    def expansion(self, velocity, rho1, t1, expansion_rad) -> ExpansionResult:
        """Prandtl-Meyer expansion, frozen freestream gamma (see module doc)."""
        fs = self.freestream(velocity, rho1, t1)
        omega = self.leeward_viscosity_exponent
        return prandtl_meyer_expansion(fs, expansion_rad, lambda t: fs.mu * (t / fs.t) ** omega)


def _make_solvers(names: list[str], moles: np.ndarray, ions: bool) -> _Solvers:
    try:
        reactants = cea.Mixture(names, ions=ions)  # ions add the electron to the element list
        products = cea.Mixture(names, products_from_reactants=True, ions=ions)
    except RuntimeError as exc:
        raise ValueError(f"CEA does not know the composition species {names}: {exc}") from exc
    weights = np.asarray(reactants.moles_to_weights(moles), dtype=float)
    return _Solvers(
        reactants=reactants,
        products=products,
        weights=weights,
        shock=cea.ShockSolver(products, reactants=reactants, transport=True, ions=ions),
        eq=cea.EqSolver(products, reactants=reactants, transport=True, ions=ions),
    )
