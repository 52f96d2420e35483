"""A point-mass vehicle of one's own through the `refinement` study (issue 22 item 5): the
textbook parabolic polar at Mars, no mesh and no gas tables, no heating limit said as `none`,
checked against an independent solution of the same optimal control problem.

The independent check (`independent_optimum`): the pass written again from scratch in this file
(planar point-mass equations, the exponential atmosphere and the polar in closed form, C_L itself
as the control, the patched-conic bending from the hyperbolas' true anomalies), transcribed by
trapezoidal collocation on 200 intervals (the study: multiple shooting, RK4, 30 nodes, B-splines
of sampled models) and solved by IPOPT. It shares with the study only the problem statement and
the planet's constants (configs/planet/mars.yaml, configs/atmosphere/mars_exponential.yaml).
"""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd
import pytest
import yaml

from tests.conftest import cli_in_process, run_cli

ROOT = Path(__file__).resolve().parents[2]
MASS_PER_AREA_KG_M2 = 300.0
CL_MAX = 0.8
CD0, K = 0.08, 0.5  # configs/point_mass_aerodynamics/parabolic_polar.yaml: (L/D)max = 2.5
V_INF_M_S, APPROACH_DEG = 10000.0, 102.0
POINT_MASS = ("+study=refinement", "atmosphere=mars_exponential",
              "+point_mass_aerodynamics=parabolic_polar", f"study.v_inf_minus_m_s={V_INF_M_S}",
              f"study.approach_angle_deg={APPROACH_DEG}", "trajectory.nodes=30",
              "study.node_doubling_check=false", "run.progress=false")
VEHICLE = (f"study.mass_per_area_kg_m2={MASS_PER_AREA_KG_M2}", f"study.cl_max={CL_MAX}",
           "study.nose_radius_m=0.5")


def _config(path: str) -> dict:
    return yaml.safe_load((ROOT / "configs" / path).read_text())


def independent_optimum(cl_max: float, intervals: int = 200) -> dict:
    """max V_s+ of the pass by trapezoidal collocation (see the module docstring)."""
    planet = _config("planet/mars.yaml")
    air = _config("atmosphere/mars_exponential.yaml")
    # float(): PyYAML reads 4.282837e13 (no exponent sign) as a string
    mu, radius = float(planet["mu_m3_s2"]), float(planet["radius_m"])
    h_i = float(planet["atmosphere_interface_altitude_m"])
    v_p = float(planet["heliocentric_speed_m_s"])
    rho0, scale = float(air["surface_density_kg_m3"]), float(air["scale_height_m"])
    v_entry = math.sqrt(V_INF_M_S**2 + 2.0 * mu / (radius + h_i))
    approach = math.radians(APPROACH_DEG)

    def rates(x, cl):
        h, _, v, gamma = x[0], x[1], x[2], x[3]
        r = radius + h
        q_per_mass = 0.5 * rho0 * ca.exp(-h / scale) * v**2 / MASS_PER_AREA_KG_M2
        return ca.vertcat(v * ca.sin(gamma), v * ca.cos(gamma) / r,
                          -q_per_mass * (CD0 + K * cl**2) - mu * ca.sin(gamma) / r**2,
                          q_per_mass * cl / v + (v / r - mu / (r**2 * v)) * ca.cos(gamma))

    def true_anomaly(r, v, gamma):  # of the hyperbola through the state; its eccentricity
        v_inf = ca.sqrt(v**2 - 2.0 * mu / r)
        momentum = r * v * ca.cos(gamma)
        e = ca.sqrt(1.0 + (momentum * v_inf / mu) ** 2)
        return ca.acos((momentum**2 / (mu * r) - 1.0) / e), e, v_inf

    opti = ca.Opti()
    x = opti.variable(4, intervals + 1)   # altitude m, longitude rad, speed m/s, gamma rad
    cl = opti.variable(1, intervals + 1)
    tf = opti.variable()
    dt = tf / intervals
    for i in range(intervals):
        opti.subject_to(x[:, i + 1] - x[:, i] == 0.5 * dt * (rates(x[:, i], cl[i])
                                                             + rates(x[:, i + 1], cl[i + 1])))
    f_in, e_in, _ = true_anomaly(radius + x[0, 0], x[2, 0], x[3, 0])
    f_out, e_out, v_inf_out = true_anomaly(radius + x[0, -1], x[2, -1], x[3, -1])
    # velocity direction turned from the incoming to the outgoing asymptote: the hyperbolas' turns
    # (from -f_inf to the entry's -f_in, from f_out to f_inf) plus the atmospheric arc's
    bending = (x[1, -1] - x[1, 0]) - f_in - f_out + ca.acos(-1.0 / e_in) \
        + ca.acos(-1.0 / e_out) - math.pi
    out = approach - bending
    v_s_plus = ca.sqrt((v_p + v_inf_out * ca.cos(out))**2 + (v_inf_out * ca.sin(out))**2)
    opti.minimize(-v_s_plus / 1e4)
    opti.subject_to([x[0, 0] == h_i, x[0, -1] == h_i, x[1, 0] == 0.0, x[2, 0] == v_entry,
                     x[3, 0] <= 0.0, x[3, -1] >= 0.0, x[0, :] >= 15000.0,
                     opti.bounded(-cl_max, cl, cl_max), opti.bounded(10.0, tf, 4000.0),
                     opti.bounded(0.0, bending, math.pi)])
    s = np.linspace(0.0, 1.0, intervals + 1)
    opti.set_initial(x[0, :], h_i - 55000.0 * np.sin(math.pi * s))
    opti.set_initial(x[1, :], 1.25 * s)
    opti.set_initial(x[2, :], v_entry - 3000.0 * s)
    opti.set_initial(x[3, :], np.radians(-9.0 + 18.0 * s))
    opti.set_initial(cl, -0.4)
    opti.set_initial(tf, 460.0)
    # mu_strategy adaptive: the same optimum at the same tol (measured: V_s+ equal to 1e-11 m/s at
    # cl_max 0.8 and 2e-6 m/s at 0.3, bending 1e-8 deg, lowest altitude 2e-6 m), reached in
    # 1.8 s instead of 134 s at cl_max 0.8 (122 iterations of the monotone strategy)
    opti.solver("ipopt", {"print_time": False, "expand": True},
                {"print_level": 0, "tol": 1e-10, "max_iter": 3000, "mu_strategy": "adaptive"})
    solution = opti.solve()
    return {"v_s_plus_m_s": float(solution.value(v_s_plus)),
            "bending_deg": math.degrees(float(solution.value(bending))),
            "min_altitude_m": float(np.min(solution.value(x[0, :]))),
            "time_in_atmosphere_s": float(solution.value(tf)),
            "max_abs_cl": float(np.max(np.abs(solution.value(cl))))}


def _run(tmp_path: Path, *extra: str, cli=run_cli) -> tuple[object, Path]:
    run_dir = tmp_path / "run"
    result = cli("run", *POINT_MASS, *extra, f"hydra.run.dir={run_dir}",
                 f"run.cache_dir={tmp_path / 'cache'}", cwd=tmp_path)
    return result, run_dir


@pytest.mark.slow
@pytest.mark.parametrize("cl_max", [CL_MAX, 0.3])
def test_parabolic_polar_at_mars_matches_an_independent_transcription(tmp_path, cl_max):
    """cl_max 0.8: above C_L* = sqrt(C_D0/k) = 0.4, the optimum flies (L/D)max; 0.3: below it,
    |C_L| is bounded by the vehicle's own C_L,max (not by an alpha grid) and the bound binds."""
    result, run_dir = _run(tmp_path, f"study.mass_per_area_kg_m2={MASS_PER_AREA_KG_M2}",
                           f"study.cl_max={cl_max}", "study.nose_radius_m=0.5",
                           "study.q_max_w_cm2=none")
    assert result.returncode == 0, result.stderr
    row = pd.read_parquet(run_dir / "refinement.parquet").iloc[0]
    trajectory = pd.read_parquet(run_dir / "trajectory.parquet")
    assert bool(row["converged"]), row["message"]
    reference = independent_optimum(cl_max)
    # measured (this machine): V_s+ 0.004 m/s apart, bending 6e-5 deg, lowest altitude 3 m,
    # time 0.02 s; the bounds ~10x that, as the discretizations differ (RK4 on 30 nodes with a
    # piecewise-linear control against trapezoids on 200 intervals: 0.003 m/s of V_s+ between
    # 200 and 400 trapezoids)
    assert row["v_s_plus_m_s"] == pytest.approx(reference["v_s_plus_m_s"], abs=0.05)
    assert row["bending_deg"] == pytest.approx(reference["bending_deg"], abs=1e-3)
    assert row["min_altitude_m"] == pytest.approx(reference["min_altitude_m"], abs=30.0)
    assert row["time_in_atmosphere_s"] == pytest.approx(reference["time_in_atmosphere_s"],
                                                        abs=0.2)
    # the vehicle is the point-mass one: m/S, and |C_L| within its own bound (1e-6: IPOPT)
    assert row["mass_kg"] / row["reference_area_m2"] == MASS_PER_AREA_KG_M2
    assert trajectory["cl"].abs().max() <= cl_max * (1 + 1e-6)
    if cl_max < math.sqrt(CD0 / K):  # the bound binds: at it below 60 km (as the reference)
        bulk = trajectory[trajectory["altitude_m"] < 60000.0]
        assert bulk["cl"].abs().min() == pytest.approx(cl_max, rel=1e-4)
        assert reference["max_abs_cl"] == pytest.approx(cl_max, rel=1e-6)
    else:  # C_D = C_D0 + k C_L^2: L/D = (L/D)max = 2.5 at C_L* = 0.4 (closed form), 0.1 %
        bulk = trajectory[trajectory["altitude_m"] < 60000.0]
        assert (bulk["l_over_d"] / 2.5).to_numpy() == pytest.approx(1.0, abs=1e-3)
    # no heating limit: none of its columns claim one
    assert math.isnan(row["q_limit_w_cm2"]) and math.isnan(row["q_max_over_limit"])
    # no mesh, no gas work: no gas-table cache written, the log names none
    assert not (tmp_path / "cache").exists() or not any((tmp_path / "cache").iterdir())
    log = (run_dir / "aga_studio.log").read_text()
    assert "gas" not in log.lower() and "mesh" not in log.lower()


@pytest.mark.slow  # the fast tier as it was (in this process now: ~1 s each)
@pytest.mark.parametrize(("override", "key"), [
    ("study.mass_per_area_kg_m2=0", "study.mass_per_area_kg_m2"),
    ("study.mass_per_area_kg_m2=-5", "study.mass_per_area_kg_m2"),
    ("study.cl_max=0", "study.cl_max"),
    ("study.cl_max=-0.2", "study.cl_max"),
    ("study.nose_radius_m=0", "study.nose_radius_m"),
    ("study.mass_per_area_kg_m2=null", "study.mass_per_area_kg_m2"),  # missing for point mass
    ("study.cl_max=null", "study.cl_max"),
    ("study.q_max_w_cm2=null", "study.q_max_w_cm2"),  # a point-mass vehicle: no own heating
    ("study.q_max_w_cm2=nothing", "study.q_max_w_cm2"),
    ("study.cl_max=50", "study.cl_max"),  # C_L = 2 alpha does not reach 50 by 90 deg
    ("+point_mass_heating=betts_heating", "point_mass_heating"),
])
def test_bad_point_mass_input_is_one_line_naming_the_key(tmp_path, override, key):
    # refused before Hydra starts: the CLI's own main in this process (conftest.cli_in_process)
    result, _ = _run(tmp_path, *VEHICLE, "study.q_max_w_cm2=none", override, cli=cli_in_process)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in result.stderr, \
        result.stderr


@pytest.mark.slow  # the fast tier as it was (in this process now: ~1 s)
def test_point_mass_keys_are_refused_for_a_waverider(tmp_path):
    result = cli_in_process("run", "+study=mars_refinement", "study.mass_per_area_kg_m2=300",
                     f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert result.returncode == 2
    assert "study.mass_per_area_kg_m2" in result.stderr and "point-mass" in result.stderr
