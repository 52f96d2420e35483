"""The `plane_change` study (issue 26): the 3-D AGA pass with bank control against the planar
refinement, its heliocentric inclination change recomputed here independently, the re-integration,
an active g-load limit, the trade curve, the point beyond the pass, bad input.

One run of the real CLI serves every assertion: the textbook parabolic-polar point-mass vehicle at
Mars (as tests/trajectory/test_point_mass_refinement.py flies it; no mesh, no gas tables), 30
nodes, the sweep delta_i = 0, 4 and 20 deg, and a load limit of 3.15 g that the pass at delta_i = 0
does not reach (measured 3.01 g) and the pass at 4 deg does (3.35 g without it).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.spatial.transform import Rotation

from aga_studio.physics.flyby import heliocentric_speed_after_m_s, planar_bending_rad
from aga_studio.trajectory.plane_change import (
    asymptotes,
    cartesian_state,
    heliocentric_velocity_after_m_s,
    inclination_change_rad,
)
from tests.conftest import cli_in_process, run_study

#: the full suite only (IPOPT solves of the planar and 3-D passes, ~30 s of CPU): every test of
#: the study run, and the CLI's refusals
slow = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
V_INF_M_S, APPROACH_DEG = 10000.0, 102.0
MAX_LOAD_G = 3.15
RUN = ("+study=plane_change", "atmosphere=mars_exponential",
       "+point_mass_aerodynamics=parabolic_polar", f"study.v_inf_minus_m_s={V_INF_M_S}",
       f"study.approach_angle_deg={APPROACH_DEG}", "study.mass_per_area_kg_m2=300",
       "study.cl_max=0.8", "study.nose_radius_m=0.5", "study.q_max_w_cm2=none",
       f"study.max_load_g={MAX_LOAD_G}", "study.inclination_changes_deg=[4,20]",
       "trajectory.nodes=30", "run.progress=false")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("plane_change")
    # in this process through the Python API (conftest.run_study: the runner of `aga-studio run`)
    run_study(RUN[0].removeprefix("+study="), *RUN[1:], f"run.cache_dir={work / 'cache'}",
              run_dir=work / "run")
    return work / "run"


@pytest.fixture(scope="module")
def table(run_dir) -> pd.DataFrame:
    return pd.read_parquet(run_dir / "plane_change.parquet")


@pytest.fixture(scope="module")
def trajectory(run_dir) -> pd.DataFrame:
    return pd.read_parquet(run_dir / "trajectory.parquet")


def _row(table: pd.DataFrame, pass_: str, required: float | None = None) -> pd.Series:
    rows = table[table["pass"] == pass_]
    if required is not None:
        rows = rows[rows.delta_i_required_deg == required]
    assert len(rows) == 1
    return rows.iloc[0]


def _planet() -> dict:
    planet = yaml.safe_load((ROOT / "configs" / "planet" / "mars.yaml").read_text())
    return {k: float(planet[k]) for k in ("mu_m3_s2", "radius_m", "heliocentric_speed_m_s")}


def independent_outcome(entry: pd.Series, exit_: pd.Series) -> tuple[float, float]:
    """(|delta_i| rad, V_s+ m/s) of a pass from its stored entry and exit nodes, computed here
    without the study's code: local frames and asymptotes by scipy rotations (the outgoing
    asymptote is the exit position direction turned about the angular momentum by
    f_inf - f, f from the orbit's energy and momentum), the planet frame mapped onto the
    heliocentric one by Rotation.align_vectors, the inclination from the orbit normal r x V_s+.
    Shared with the study are only its conventions (aga_studio.trajectory.plane_change's
    docstring): the incoming V_inf- in the planet's orbital plane at the approach angle from V_p,
    the incoming angular momentum mapped to minus the orbit normal, the planet's position normal
    to V_p."""
    planet = _planet()
    mu = planet["mu_m3_s2"]

    def cartesian(row):
        lon, lat = math.radians(row.lon_deg), math.radians(row.lat_deg)
        gamma, psi = math.radians(row.gamma_deg), math.radians(row.psi_deg)
        local = Rotation.from_euler("ZY", [lon, -lat])  # x: up, y: east, z: north
        radius = planet["radius_m"] + row.altitude_m
        velocity = row.speed_m_s * np.array([math.sin(gamma), math.cos(gamma) * math.cos(psi),
                                             math.cos(gamma) * math.sin(psi)])
        return local.apply([radius, 0.0, 0.0]), local.apply(velocity)

    def anomaly(r, v):
        h = np.cross(r, v)
        energy = 0.5 * v @ v - mu / np.linalg.norm(r)
        e = math.sqrt(1.0 + 2.0 * energy * (h @ h) / mu**2)
        cos_f = ((h @ h) / (mu * np.linalg.norm(r)) - 1.0) / e
        f = math.copysign(math.acos(np.clip(cos_f, -1.0, 1.0)), r @ v)
        return h / np.linalg.norm(h), f, math.acos(-1.0 / e), math.sqrt(2.0 * energy)

    r0, v0 = cartesian(entry)
    h0, f0, f_inf0, _ = anomaly(r0, v0)
    # far before the pass the position is at -f_inf and the velocity points the other way
    s_in = -Rotation.from_rotvec(h0 * (-f_inf0 - f0)).apply(r0 / np.linalg.norm(r0))
    r1, v1 = cartesian(exit_)
    h1, f1, f_inf1, v_inf_plus = anomaly(r1, v1)
    s_out = Rotation.from_rotvec(h1 * (f_inf1 - f1)).apply(r1 / np.linalg.norm(r1))
    alpha = math.radians(APPROACH_DEG)
    to_sun, _ = Rotation.align_vectors([[math.cos(alpha), math.sin(alpha), 0.0], [0, 0, -1.0]],
                                       [s_in, h0], weights=[1e6, 1.0])
    v_s_plus = np.array([planet["heliocentric_speed_m_s"], 0.0, 0.0]) \
        + to_sun.apply(v_inf_plus * s_out)
    normal = np.cross([0.0, -1.0, 0.0], v_s_plus)
    return math.acos(normal[2] / np.linalg.norm(normal)), float(np.linalg.norm(v_s_plus))


@slow
def test_zero_delta_i_is_the_planar_refinement(table, trajectory):
    planar = _row(table, "planar_refinement")
    level = _row(table, "aga_3d", 0.0)
    assert planar.converged and level.converged, (planar.message, level.message)
    # issue 26: V_s+ within 0.5 m/s of the planar refinement of the same vehicle (measured
    # 2e-6 m/s: the two OCPs share the models, the 3-D one has the planar optimum as a point)
    assert abs(level.v_s_plus_m_s - planar.v_s_plus_m_s) < 0.5
    bank = trajectory[(trajectory["pass"] == "aga_3d")
                      & (trajectory.delta_i_required_deg == 0.0)].bank_deg.to_numpy()
    # issue 26: the bank at 0 or 180 deg to 0.1 deg (lambda keeps its sign here: 0 deg)
    assert np.all(np.minimum(np.abs(bank), np.abs(np.abs(bank) - 180.0)) < 0.1)


@slow
def test_inclination_change_and_speed_recomputed_independently(table, trajectory):
    checked = 0
    for (pass_, required), nodes in trajectory.groupby(["pass", "delta_i_required_deg"],
                                                        dropna=False):
        row = table[(table["pass"] == pass_) & ((table.delta_i_required_deg == required)
                                                | (np.isnan(required)
                                                   & table.delta_i_required_deg.isna()))]
        row = row.iloc[0]
        delta_i, v_s_plus = independent_outcome(nodes.iloc[0], nodes.iloc[-1])
        # issue 26: delta_i to 1e-6 rad; V_s+ to 1e-6 relative (two ways of computing the same
        # asymptotes differ by round-off: measured on the Mars passes <= 7e-11 rad, acos near
        # delta_i = 0, else ~1e-15, and V_s+ 2e-16 relative)
        assert abs(delta_i - abs(math.radians(row.delta_i_deg))) < 1e-6, pass_
        assert v_s_plus == pytest.approx(row.v_s_plus_m_s, rel=1e-6)
        checked += 1
    assert checked == 3  # delta_i = 0, 4 deg and the largest


@slow
def test_every_3d_pass_survives_segmentwise_reintegration(table):
    passes = table[table["pass"].isin(["aga_3d", "max_inclination"]) & table.converged]
    assert len(passes) == 3
    # DOP853 (rtol 1e-10) from each node reaches the next: the RK4 truncation of 30 segments
    # (4 substeps of ~4 s) measured 2.2e-6 scaled, 1e-5 allowed (the planar refinement on 100
    # nodes: 1e-6, studies/mars_refinement.yaml); the path within 0.2 % between the nodes
    assert (passes.max_segment_error < 1e-5).all()
    assert (passes.max_path_excess < 2e-3).all()


@slow
def test_the_load_limit_binds_where_the_plane_change_needs_it(table):
    level = _row(table, "aga_3d", 0.0)
    tilted = _row(table, "aga_3d", 4.0)
    assert tilted.converged, tilted.message
    # inactive at delta_i = 0 (measured 3.01 g), at the limit at 4 deg (3.35 g without it):
    # the dense-grid peak within 0.2 % of the limit (the path is enforced at the substeps)
    assert level.load_peak_g < 0.99 * MAX_LOAD_G
    assert tilted.load_peak_g == pytest.approx(MAX_LOAD_G, rel=2e-3)
    assert abs(tilted.delta_i_deg - 4.0) < 1e-6  # the requirement binds too


@slow
def test_trade_curve_and_the_point_beyond_the_pass(table):
    widest = _row(table, "max_inclination")
    curve = table[table["pass"].isin(["aga_3d", "max_inclination"]) & table.converged]
    curve = curve.sort_values("delta_i_deg")
    # more delta_i costs V_s+: the 3-D optimum at a larger required delta_i is feasible at a
    # smaller one, so V_s+ cannot rise with delta_i (1e-3 m/s: the solver's tolerance)
    assert (np.diff(curve.v_s_plus_m_s.to_numpy()) < 1e-3).all()
    assert 4.0 < widest.delta_i_deg < 20.0
    beyond = _row(table, "aga_3d", 20.0)
    # reported as beyond the pass, with the largest delta_i, not a failed solve (no iterations)
    assert not beyond.converged and not beyond.feasible
    assert beyond.message.startswith("beyond the pass") and np.isnan(beyond.iterations)
    assert f"{widest.delta_i_deg:.4f}" in beyond.message


@slow
def test_pure_gravity_assist_beside_it(table):
    planet = _planet()
    flyby = _row(table, "gravity_assist", 0.0)
    # the planar flyby at the interface (its largest turn), by the law of cosines: e = 1 +
    # r_p V_inf^2 / mu, bending 2 asin(1/e), V_s+ = |V_p + V_inf+| at alpha - bending (exact to
    # round-off; the grid holds the planar flyby as a point)
    r_p = planet["radius_m"] + 100000.0
    bending = 2.0 * math.asin(1.0 / (1.0 + r_p * V_INF_M_S**2 / planet["mu_m3_s2"]))
    v_p = planet["heliocentric_speed_m_s"]
    expected = math.sqrt(v_p**2 + V_INF_M_S**2 + 2.0 * v_p * V_INF_M_S
                         * math.cos(math.radians(APPROACH_DEG) - bending))
    assert flyby.v_s_plus_m_s == pytest.approx(expected, rel=1e-12)
    largest = _row(table, "gravity_assist_max_inclination").delta_i_deg
    # its largest plane change: V_inf- turned by the bending straight out of the plane bounds
    # it (tan delta_i <= V_inf sin(bending) / (V_p - V_inf)), and the atmosphere adds to it
    assert largest < math.degrees(math.atan(V_INF_M_S * math.sin(bending) / (v_p - V_INF_M_S)))
    assert largest < _row(table, "max_inclination").delta_i_deg
    assert not _row(table, "gravity_assist", 20.0).feasible


@slow
def test_figures(run_dir):
    for name in ("plane_change_trade.png", "plane_change_controls.png", "plane_change_pass.png"):
        assert (run_dir / name).stat().st_size > 10000


@slow
@pytest.mark.parametrize("override, key", [
    ("study.inclination_changes_deg=[-1]", "study.inclination_changes_deg"),
    ("study.max_load_g=-2", "study.max_load_g"),
    ("study.node_doubling_check=true", "study.node_doubling_check"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, override, key):
    # refused before Hydra starts: the CLI's own main in this process (conftest.cli_in_process)
    result = cli_in_process("run", *RUN, override, "hydra.run.dir=run", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in result.stderr
    assert not (tmp_path / "run").exists()


def test_planar_pass_patches_as_the_planar_module_does():
    # a planar entry and exit (lat = heading = 0): the asymptotes from the eccentricity vector
    # give the planar module's bending (from the true anomalies, physics.flyby) and V_s+, and
    # delta_i = 0; to 1e-12 (round-off). Numbers: a Mars pass like the refinement's.
    mu, radius = 4.282837e13, 3396200.0 + 100000.0
    entry = cartesian_state(radius, 0.0, 0.0, 10993.0, math.radians(-8.0), 0.0)
    exit_ = cartesian_state(radius, 1.1, 0.0, 8700.0, math.radians(6.5), 0.0)
    s_in, _ = asymptotes(*entry, mu)
    _, s_out = asymptotes(*exit_, mu)
    a = float(np.dot(s_in, s_out))
    b = float(np.cross([0.0, 0.0, 1.0], s_in) @ np.array(s_out))
    bending = planar_bending_rad(0.0, radius, 10993.0, math.radians(-8.0), 1.1, radius, 8700.0,
                                 math.radians(6.5), mu)
    assert math.atan2(b, a) == pytest.approx(bending, abs=1e-12)
    assert abs(s_out[2]) < 1e-15
    v_inf = math.sqrt(8700.0**2 - 2.0 * mu / radius)
    v_x, v_y, v_z = heliocentric_velocity_after_m_s(23312.4, v_inf, math.radians(102.0), a, b,
                                                    float(s_out[2]))
    assert math.hypot(v_x, v_y, v_z) == pytest.approx(heliocentric_speed_after_m_s(
        23312.4, v_inf, math.radians(102.0), bending), rel=1e-12)
    assert abs(inclination_change_rad(v_x, v_z)) < 1e-15
