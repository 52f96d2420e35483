"""Monte Carlo dispersions: the random draws of one case, and the statistics of a sample.

Distributions (Distribution): `normal` (mean, sigma), `truncated_normal` (mean, sigma, low,
high: the normal restricted to [low, high], drawn by inverting its CDF, so one uniform draw per
sample whatever the bounds), `uniform` (low, high). sigma 0 is a constant (the mean): a
dispersion that is off.

Atmosphere (density_factors): the true density is the mean table times 1 + delta(h), delta =
sigma(h) z(h), z a first-order Gauss-Markov process in altitude of unit variance and correlation
exp(-|dh| / L) (stationary: z(h0) ~ N(0, 1), z(h + dh) = phi z(h) + sqrt(1 - phi^2) w,
phi = exp(-dh / L), w ~ N(0, 1)); so Var delta(h) = sigma(h)^2 exactly at every altitude. This
is the structure of Mars-GRAM's density perturbations (Justus et al., Mars-GRAM 2010 Users Guide,
NASA/TM-2014-217499, section 2: a perturbation of the mean density whose standard deviation
grows with altitude, correlated over a vertical length scale) without its wave model. 1 + delta
is floored at MIN_DENSITY_FACTOR (delta below -0.95: a 4.75-sigma draw when sigma is 0.2).

Reproducibility: every dispersed quantity of case `index` draws from its own generator,
numpy.random.default_rng(SeedSequence(seed, spawn_key=(index, QUANTITIES.index(name)))): the
draws of a case depend on (seed, index, quantity) only, not on the order in which cases run,
on where they run, nor on which other quantities are dispersed.

Statistics: percentiles by numpy's default (linear interpolation between order statistics,
Hyndman & Fan 1996 type 7); the Wilson score interval of a binomial proportion (Wilson 1927;
Agresti & Coull 1998, Am. Stat. 52, 119, eq. 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DISTRIBUTIONS = ("normal", "truncated_normal", "uniform")
#: the dispersed quantities, in the fixed order that numbers their random streams
QUANTITIES = ("density_profile", "entry_gamma", "entry_periapsis", "v_inf", "v_inf_direction",
              "lift", "drag", "mass", "navigation_altitude", "navigation_speed",
              "navigation_gamma")
#: the smallest true / mean density a perturbation may give
MIN_DENSITY_FACTOR = 0.05
#: two-sided 95 % standard normal quantile (Phi^-1(0.975))
Z_95 = 1.959963984540054
#: percentiles of the statistics table
PERCENTILES = (1, 5, 50, 95, 99)


@dataclass(frozen=True)
class Distribution:
    """One dispersed scalar (module docstring); the checks raise ValueError naming the
    parameter."""

    kind: str
    mean: float = 0.0
    sigma: float = 0.0
    low: float = -math.inf
    high: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in DISTRIBUTIONS:
            raise ValueError(f"distribution: unknown {self.kind!r}; allowed: "
                             f"{', '.join(DISTRIBUTIONS)}")
        for name in ("mean", "sigma"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}: must be finite, got {getattr(self, name)}")
        if self.sigma < 0:
            raise ValueError(f"sigma: must be >= 0, got {self.sigma}")
        if self.kind != "normal" and not self.low < self.high:
            raise ValueError(f"low, high: low ({self.low}) must be below high ({self.high})")
        if self.kind == "uniform" and not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise ValueError("low, high: a uniform distribution needs finite bounds")
        if self.kind == "truncated_normal" and not self.low <= self.mean <= self.high:
            raise ValueError(f"mean: {self.mean} must lie in [low, high] = [{self.low}, "
                             f"{self.high}]")

    @property
    def is_constant(self) -> bool:
        return self.kind != "uniform" and self.sigma == 0.0

    def sample(self, rng: np.random.Generator) -> float:
        """One draw (the mean, without drawing, when sigma is 0)."""
        if self.kind == "uniform":
            return float(self.low + (self.high - self.low) * rng.random())
        if self.sigma == 0.0:
            return float(self.mean)
        if self.kind == "normal":
            return float(self.mean + self.sigma * rng.standard_normal())
        from scipy.special import ndtr, ndtri  # scipy: imported by the one draw that needs it

        # a <= 0 <= b (the mean lies within the bounds): Phi keeps its digits at both ends
        a, b = (self.low - self.mean) / self.sigma, (self.high - self.mean) / self.sigma
        low_cdf, high_cdf = ndtr(a), ndtr(b)
        z = float(ndtri(low_cdf + (high_cdf - low_cdf) * rng.random()))
        return float(self.mean + self.sigma * min(max(z, a), b))  # rounding at the bounds


def case_rng(seed: int, index: int, quantity: str) -> np.random.Generator:
    """The generator of one dispersed quantity of case `index` (module docstring)."""
    return np.random.default_rng(np.random.SeedSequence(
        seed, spawn_key=(index, QUANTITIES.index(quantity))))


def density_factors(altitude_m: np.ndarray, sigma_altitude_m: np.ndarray,
                    sigma: np.ndarray, correlation_length_m: float,
                    rng: np.random.Generator) -> np.ndarray:
    """1 + delta(h) at the altitudes (increasing), delta the Gauss-Markov perturbation of the
    module docstring with sigma(h) interpolated linearly in the (sigma_altitude_m, sigma)
    table (held beyond its ends). One standard normal draw per altitude."""
    h = np.asarray(altitude_m, dtype=float)
    if h.ndim != 1 or h.size < 1 or np.any(np.diff(h) <= 0):
        raise ValueError("altitudes must increase strictly")
    if not correlation_length_m > 0:
        raise ValueError(f"correlation_length_m: must be positive, got {correlation_length_m}")
    w = rng.standard_normal(h.size)
    phi = np.exp(-np.diff(h) / correlation_length_m)
    z = np.empty(h.size)
    z[0] = w[0]
    innovation = np.sqrt(1.0 - phi * phi) * w[1:]
    previous = z[0]
    for k in range(1, h.size):  # a few thousand rows: the plain loop is ~1 ms
        previous = phi[k - 1] * previous + innovation[k - 1]
        z[k] = previous
    delta = np.interp(h, sigma_altitude_m, sigma) * z
    return np.maximum(1.0 + delta, MIN_DENSITY_FACTOR)


def periapsis_radius_m(v_inf_m_s: float, radius_m: float, flight_path_angle_rad: float,
                       mu_m3_s2: float) -> float:
    """Vacuum periapsis radius of the hyperbola of excess speed v_inf through radius_m at the
    (inertial) flight-path angle: p / (1 + e), p = h^2 / mu, e = sqrt(1 + 2 eps h^2 / mu^2),
    h = r V cos(gamma), eps = v_inf^2 / 2."""
    speed = math.sqrt(v_inf_m_s ** 2 + 2.0 * mu_m3_s2 / radius_m)
    momentum = radius_m * speed * math.cos(flight_path_angle_rad)
    eccentricity = math.sqrt(1.0 + v_inf_m_s ** 2 * momentum ** 2 / mu_m3_s2 ** 2)
    return momentum ** 2 / mu_m3_s2 / (1.0 + eccentricity)


def sample_statistics(values) -> dict[str, float]:
    """n, mean, sigma (ddof 1), and the PERCENTILES of the finite values (NaN when none)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    out: dict[str, float] = {"n": float(x.size)}
    out["mean"] = float(np.mean(x)) if x.size else math.nan
    out["sigma"] = float(np.std(x, ddof=1)) if x.size > 1 else math.nan
    for q in PERCENTILES:
        out[f"p{q}"] = float(np.percentile(x, q)) if x.size else math.nan
    return out


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a proportion successes / trials."""
    if trials <= 0 or not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes ({successes}) <= trials ({trials}), trials > 0")
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z / (1 + z2 / trials) * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials ** 2))
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class AtmosphereDispersion:
    """The density perturbation of density_factors: sigma(h) table and correlation length."""

    sigma_altitude_m: tuple[float, ...]
    sigma: tuple[float, ...]
    correlation_length_m: float

    def __post_init__(self) -> None:
        h, s = np.asarray(self.sigma_altitude_m, float), np.asarray(self.sigma, float)
        if h.ndim != 1 or h.size < 1 or h.shape != s.shape:
            raise ValueError("sigma_altitude_m, sigma: one sigma per altitude, at least one")
        if np.any(np.diff(h) <= 0) or not np.all(np.isfinite(h)):
            raise ValueError("sigma_altitude_m: must be finite and increase strictly")
        if np.any(s < 0) or not np.all(np.isfinite(s)):
            raise ValueError(f"sigma: every value must be finite and >= 0, got {list(s)}")
        if not self.correlation_length_m > 0:
            raise ValueError(f"correlation_length_m: must be positive, got "
                             f"{self.correlation_length_m}")


@dataclass(frozen=True)
class NavigationError:
    """The navigated state of a guidance whose entry state estimate is off by (altitude, speed,
    flight-path angle) and which dead-reckons from it: the speed and angle errors stay, the
    altitude error grows at the climb-rate error they make, V0 cos(gamma0) d_gamma +
    sin(gamma0) dV (the gravity gradient over one pass neglected). State layout of
    aga_studio.physics.flight (R, lon, lat, V, gamma, psi)."""

    altitude_m: float
    speed_m_s: float
    gamma_rad: float
    climb_rate_m_s: float

    @classmethod
    def at_entry(cls, entry_state, altitude_m: float, speed_m_s: float,
                 gamma_rad: float) -> NavigationError:
        speed, gamma = float(entry_state[3]), float(entry_state[4])
        return cls(altitude_m, speed_m_s, gamma_rad,
                   speed * math.cos(gamma) * gamma_rad + math.sin(gamma) * speed_m_s)

    def __call__(self, time_s: float, state: np.ndarray) -> np.ndarray:
        navigated = np.array(state, dtype=float)
        navigated[0] += self.altitude_m + self.climb_rate_m_s * time_s
        navigated[3] += self.speed_m_s
        navigated[4] += self.gamma_rad
        return navigated


@dataclass(frozen=True)
class CaseDraw:
    """The dispersed inputs of one case (None / 0 / 1: not dispersed). Offsets are from the
    nominal: the entry flight-path angle (rad), the periapsis altitude (m), V_inf (m/s) and its
    direction (the approach angle, rad); scales multiply the vehicle's C_L, C_D and mass."""

    density_factors: np.ndarray | None
    entry_gamma_offset_rad: float
    entry_periapsis_offset_m: float | None
    v_inf_offset_m_s: float
    v_inf_direction_offset_rad: float
    lift_scale: float
    drag_scale: float
    mass_scale: float
    navigation_altitude_m: float
    navigation_speed_m_s: float
    navigation_gamma_rad: float


@dataclass(frozen=True)
class DispersionSet:
    """What a Monte Carlo disperses (None: not dispersed); angles' distributions in degrees
    (as configured), converted to radians in the draw."""

    atmosphere: AtmosphereDispersion | None = None
    entry_gamma_deg: Distribution | None = None
    entry_periapsis_m: Distribution | None = None
    v_inf_m_s: Distribution | None = None
    v_inf_direction_deg: Distribution | None = None
    lift_scale: Distribution | None = None
    drag_scale: Distribution | None = None
    mass_scale: Distribution | None = None
    navigation_altitude_m: Distribution | None = None
    navigation_speed_m_s: Distribution | None = None
    navigation_gamma_deg: Distribution | None = None

    def __post_init__(self) -> None:
        if self.entry_gamma_deg is not None and self.entry_periapsis_m is not None:
            raise ValueError("entry: disperse the flight-path angle or the periapsis, not both")

    def draw(self, seed: int, index: int, altitude_m: np.ndarray) -> CaseDraw:
        """Case `index`'s inputs; density factors at the altitudes (module docstring)."""

        def value(distribution: Distribution | None, quantity: str, default: float) -> float:
            if distribution is None:
                return default
            return distribution.sample(case_rng(seed, index, quantity))

        factors = None
        if self.atmosphere is not None:
            a = self.atmosphere
            factors = density_factors(altitude_m, np.asarray(a.sigma_altitude_m, float),
                                      np.asarray(a.sigma, float), a.correlation_length_m,
                                      case_rng(seed, index, "density_profile"))
        periapsis = (None if self.entry_periapsis_m is None
                     else value(self.entry_periapsis_m, "entry_periapsis", 0.0))
        return CaseDraw(
            density_factors=factors,
            entry_gamma_offset_rad=math.radians(value(self.entry_gamma_deg, "entry_gamma", 0.0)),
            entry_periapsis_offset_m=periapsis,
            v_inf_offset_m_s=value(self.v_inf_m_s, "v_inf", 0.0),
            v_inf_direction_offset_rad=math.radians(
                value(self.v_inf_direction_deg, "v_inf_direction", 0.0)),
            lift_scale=value(self.lift_scale, "lift", 1.0),
            drag_scale=value(self.drag_scale, "drag", 1.0),
            mass_scale=value(self.mass_scale, "mass", 1.0),
            navigation_altitude_m=value(self.navigation_altitude_m, "navigation_altitude", 0.0),
            navigation_speed_m_s=value(self.navigation_speed_m_s, "navigation_speed", 0.0),
            navigation_gamma_rad=math.radians(
                value(self.navigation_gamma_deg, "navigation_gamma", 0.0)))
