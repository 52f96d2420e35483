"""Wall temperatures along trajectories (study mars_temperatures, aga_studio.physics.thermal).

Independent checks (not derived from the code under test):
- Eq. 12 solved by this module's own bisection, to 1e-6 relative;
- the swept cylinder at sweep 0 against the cylinder stagnation line: for the same freestream, the
  stagnation line of a cylinder gets 1/sqrt(2) of the heating of a sphere of the same radius
  (the velocity-gradient ratio of Newtonian flow, Tauber 1989 / Fay-Riddell), so Eq. 9 at
  Lambda = 0 equals Eq. 7 / sqrt(2) (0.955 vs 1.35 / sqrt(2) = 0.9546: within 0.05 %);
- the leading-edge length against the analytic planform (Eq. 3), the centerline incidence
  against the wedge angle theta, time-above and heat-load integrals against closed forms.
The paper's qualitative results and the consistency checks are the study's own references,
enforced here through `aga-studio check` on a real run (soln 1 and soln 3, refined once per test
session).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from aga_studio.physics import heating as ht
from aga_studio.physics import thermal
from aga_studio.physics.mesh import LEADING_EDGE, LOWER, NOSE, PanelMesh
from aga_studio.physics.mesh_io import LawgsObject, write_lawgs
from aga_studio.physics.waverider import build_waverider
from conftest import cli_in_process, run_cli, run_study

#: slow: the full suite only (the README's test command), not the fast tier;
#: refinements of Table 2's vehicles
pytestmark = pytest.mark.slow

EMISSIVITY, CP, T_MAX = 0.85, 795.0, 3033.0  # configs/material/uhtc.yaml (paper section II.D)
SIGMA = 5.670374e-8  # W/(m^2 K^4), CODATA 2018
SOLN1 = dict(length_m=19.849143, width_m=5.849566, theta_deg=4.321791, delta_deg=6.073424,
             m=0.28174, n=0.861854, nose_radius_m=0.1)  # aga_studio/data/mars_refinement_...


def bisection_wall_temperature(q_c, recovery_j_kg, q_f):
    """This test's own root of eps sigma T^4 = q_c (1 - c_p T / h_r) + q_f (Eq. 12), W/m^2."""

    def residual(t):
        return EMISSIVITY * SIGMA * t**4 - q_c * (1.0 - CP * t / recovery_j_kg) - q_f

    low, high = 0.0, 2.0e4
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if residual(mid) < 0 else (low, mid)
    return 0.5 * (low + high)


def callables(nose_radius_m=0.1):
    """The paper's correlations bound as the physics layer takes them (what the plugin does)."""
    material = dict(emissivity=EMISSIVITY, wall_cp_j_kg_k=CP, max_temperature_k=T_MAX)
    return {
        "stagnation_heating": lambda rho, v: ht.stagnation_heating(rho, v, nose_radius_m,
                                                                   **material),
        "leading_edge_heating": lambda rho, v, sweep, x, alpha: ht.leading_edge_heating(
            rho, v, nose_radius_m, sweep, x, angle_of_attack_rad=alpha, **material),
        "flat_plate_heating": lambda rho, v, x, t: ht.centerline_heating(rho, v, x, t,
                                                                         **material)}


@pytest.fixture(scope="module")
def soln1_mesh() -> PanelMesh:
    return build_waverider(**SOLN1).mesh


@pytest.fixture(scope="module")
def history(soln1_mesh):
    n = 40
    time = np.linspace(0.0, 500.0, n)
    rho = 6.84e-3 * np.exp(-np.linspace(60e3, 21e3, n) / 10.77e3)  # mars_paper_fit density
    speed = np.linspace(11150.0, 8700.0, n)
    alpha = np.radians(np.linspace(2.0, 6.0, n))
    edge = thermal.leading_edge_stations(soln1_mesh, 30)
    center = thermal.centerline_stations(soln1_mesh, 20)
    return thermal.thermal_history(time, rho, speed, alpha, edge, center, **callables())


# --- physics, against independent references --------------------------------------------------
def test_wall_temperatures_solve_eq12_by_an_independent_root_finder(history):
    rho, v = history.density_kg_m3, history.speed_m_s
    for node in (0, 17, 39):
        cold = float(ht.convective_stagnation_w_m2(rho[node], v[node], 0.1))
        q_rad = float(history.stagnation.q_rad_w_m2[node])
        expected = bisection_wall_temperature(cold, 0.5 * v[node] ** 2, q_rad)
        assert history.stagnation.wall_temperature_k[node] == pytest.approx(expected, rel=1e-6)
        station = 7
        sweep = history.leading_edge_stations.sweep_rad[station]
        cold = float(ht.leading_edge_w_m2(rho[node], v[node], 0.1, sweep,
                                           history.leading_edge_stations.coordinate_m[station],
                                           history.angle_of_attack_rad[node]))
        h_aw = float(ht.adiabatic_wall_enthalpy_j_kg(v[node], sweep))
        expected = bisection_wall_temperature(cold, h_aw, 0.0)
        assert history.leading_edge.wall_temperature_k[node, station] == pytest.approx(
            expected, rel=1e-6)
        incidence = history.centerline_incidence_rad[node, 3]
        cold = float(ht.flat_plate_laminar_w_m2(rho[node], v[node],
                                                 history.centerline_stations.x_m[3], incidence))
        expected = bisection_wall_temperature(cold, 0.5 * v[node] ** 2, 0.0)
        assert history.centerline.wall_temperature_k[node, 3] == pytest.approx(expected, rel=1e-6)


def test_swept_cylinder_at_zero_sweep_is_the_cylinder_stagnation_line():
    rho, v, r = 2.0e-4, 10500.0, 0.3
    cylinder = ht.swept_cylinder_w_m2(rho, v, r, 0.0)
    sphere = ht.convective_stagnation_w_m2(rho, v, r)
    # stagnation line of a cylinder = sphere / sqrt(2) (Newtonian velocity gradient), 0.05 %
    assert cylinder == pytest.approx(sphere / math.sqrt(2.0), rel=5e-4)
    # and Eq. 8 reduces to it at zero sweep (the flat-plate term carries sin(Lambda)), times
    # cos(alpha): exact
    alpha = math.radians(7.0)
    assert ht.leading_edge_w_m2(rho, v, r, 0.0, 1.0, alpha) == pytest.approx(
        cylinder * math.cos(alpha), rel=1e-12)


def test_leading_edge_stations_follow_the_planform(soln1_mesh):
    edge = thermal.leading_edge_stations(soln1_mesh, 50)
    assert edge.coordinate_m.shape == (50,) and np.all(np.diff(edge.coordinate_m) > 0)
    # arc length of the edge line of Eq. 3: (x, A x^n, -x tan(delta)), from the tip to the base
    a = 0.5 * SOLN1["width_m"] / SOLN1["length_m"] ** SOLN1["n"]
    x = np.linspace(0.0, SOLN1["length_m"], 200001)
    curve = np.column_stack([x, a * x ** SOLN1["n"], -x * math.tan(math.radians(6.073424))])
    length = np.sum(np.linalg.norm(np.diff(curve, axis=0), axis=1))
    # the last station is the centroid of the last bin, within a bin's length of the base
    assert edge.coordinate_m[-1] == pytest.approx(length, rel=0.03)
    sweep = np.degrees(edge.sweep_rad)
    assert np.all((sweep > 0) & (sweep < 90)) and np.all(np.diff(sweep) >= -1e-9)


def test_centerline_incidence_at_zero_alpha_is_the_wedge_angle(soln1_mesh):
    center = thermal.centerline_stations(soln1_mesh, 50)
    assert center.x_m[0] == pytest.approx(0.5 * SOLN1["length_m"] / 50, rel=1e-9)
    incidence = np.degrees(thermal.local_incidence_rad(center.normals, 0.0))
    # the lower surface at eta = 0 is z = -x tan(theta) - r_n (Eq. 3): a wedge of angle theta
    assert incidence == pytest.approx(SOLN1["theta_deg"], abs=0.05)
    at_alpha = np.degrees(thermal.local_incidence_rad(center.normals, np.radians([5.0])))
    assert at_alpha == pytest.approx(SOLN1["theta_deg"] + 5.0, abs=0.05)


def test_time_above_and_heat_load_against_closed_forms():
    time = np.array([0.0, 10.0, 20.0])
    values = np.array([[0.0], [100.0], [0.0]])  # a triangle peaking at 100
    # above 50: from t = 5 to t = 15
    assert thermal.time_above_s(time, values, 50.0) == pytest.approx([10.0])
    assert thermal.time_above_s(time, values, 200.0) == pytest.approx([0.0])
    # a 100 W/cm^2 = 1e6 W/m^2 triangle over 20 s: 1000 W s/cm^2 = 1e7 J/m^2
    assert thermal.heat_load_j_m2(time, values * 1e4) == pytest.approx([1.0e7])


def test_vectorized_history_equals_a_loop_over_nodes_and_stations(history):
    fns = callables()
    for node in (0, 21):
        rho, v = history.density_kg_m3[node], history.speed_m_s[node]
        alpha = history.angle_of_attack_rad[node]
        for station in (0, 13, 29):
            one = fns["leading_edge_heating"](
                rho, v, history.leading_edge_stations.sweep_rad[station],
                history.leading_edge_stations.coordinate_m[station], alpha)
            assert history.leading_edge.wall_temperature_k[node, station] == pytest.approx(
                float(one.wall_temperature_k), rel=1e-12)


def test_temperatures_fall_along_the_leading_edge_and_centerline(history):
    stagnation = history.stagnation.wall_temperature_k
    edge = history.leading_edge.wall_temperature_k
    assert np.all(edge < stagnation[:, None])  # Eq. 9 < Eq. 7 (cylinder vs sphere, swept)
    assert np.all(np.diff(edge, axis=1) < 0)
    assert np.all(np.diff(history.centerline.wall_temperature_k, axis=1) < 0)  # x^-1/2


def test_surface_field_per_region(soln1_mesh, history):
    edge = history.leading_edge_stations
    node = 20
    state = (history.density_kg_m3[node], history.speed_m_s[node],
             history.angle_of_attack_rad[node])
    field = thermal.surface_field(soln1_mesh, edge, *state, **callables(),
                                  min_running_length_m=0.1)
    nose = soln1_mesh.region == NOSE
    assert field.wall_temperature_k[nose] == pytest.approx(
        float(history.stagnation.wall_temperature_k[node]))
    leading = soln1_mesh.region == LEADING_EDGE
    assert np.all(field.wall_temperature_k[leading] < history.stagnation.wall_temperature_k[node])
    lower = soln1_mesh.region == LOWER
    assert np.all(np.isfinite(field.wall_temperature_k[lower]))  # all windward at alpha > 0
    leeward = field.method == thermal.LEEWARD_METHOD
    assert leeward.any() and np.all(np.isnan(field.wall_temperature_k[leeward]))
    assert np.all(field.incidence_rad[leeward] <= 0)


def test_meshes_without_the_regions_are_refused(soln1_mesh):
    no_edge = soln1_mesh.with_tags(region=np.where(soln1_mesh.region == LEADING_EDGE, LOWER,
                                                   soln1_mesh.region))
    with pytest.raises(thermal.MissingRegionError, match="no leading_edge panels"):
        thermal.leading_edge_stations(no_edge, 10)
    no_lower = soln1_mesh.with_tags(region=np.where(soln1_mesh.region == LOWER, LEADING_EDGE,
                                                    soln1_mesh.region))
    with pytest.raises(thermal.MissingRegionError, match="lower-surface panels"):
        thermal.centerline_stations(no_lower, 10)


# --- the study through the real CLI ---------------------------------------------------------------
# The runs whose tables are judged go through the Python API in this process (conftest.run_study:
# the runner of `aga-studio run`), `check` and the refusals made before Hydra starts through the
# CLI's own main (conftest.cli_in_process); the resumed run and the refusals made while the study
# runs are CLI subprocesses.
@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("temperatures")


@pytest.fixture(scope="module")
def temperatures_run(work):
    """One real run: the refinement of soln 1 and soln 3 in the study itself, then the
    temperatures (the refinement is the expensive part: done once per test session)."""
    run_study("mars_temperatures", "study.vehicles=[soln1,soln3]", "run.progress=false",
              f"run.cache_dir={work / 'cache'}", run_dir=work / "refined")
    return work / "refined"


def test_check_passes_every_declared_reference(temperatures_run):
    result = cli_in_process("check", str(temperatures_run), cwd=temperatures_run.parent)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "16 passed, 0 failed" in result.stdout


def test_tables_figures_and_surface_fields(temperatures_run):
    history = pd.read_parquet(temperatures_run / "temperature_history.parquet")
    assert set(history["region"]) == {"stagnation", "leading_edge", "centerline"}
    assert set(history["vehicle"]) == {"soln1", "soln3"}
    per_node = history.groupby(["vehicle", "node"]).size()
    assert set(per_node) == {1 + 50 + 50}
    assert np.allclose(history["margin_k"], T_MAX - history["wall_temp_k"])
    stagnation = history[history.region == "stagnation"]
    assert np.all(stagnation["station_m"] == 0.0)
    # the stagnation values are the refinement's own (same plugin, same nodes)
    trajectory = pd.read_parquet(temperatures_run / "trajectory.parquet")
    merged = stagnation.merge(trajectory, on=["vehicle", "node"], suffixes=("", "_refined"))
    assert np.allclose(merged["wall_temp_k"], merged["wall_temp_k_refined"], rtol=1e-9)
    units = {f.name: (f.metadata or {}).get(b"unit", b"").decode()
             for f in pq.read_schema(temperatures_run / "temperature_peaks.parquet")}
    assert units["heat_load_j_m2"] == "J/m^2" and units["peak_wall_temp_k"] == "K"
    peaks = pd.read_parquet(temperatures_run / "temperature_peaks.parquet")
    assert len(peaks) == 6 and np.all(peaks["heat_load_j_m2"] > 0)
    for vehicle in ("soln1", "soln3"):
        for region in ("leading_edge", "centerline"):
            assert (temperatures_run / f"temperature_{region}_{vehicle}.png").stat().st_size > 0
        fields = list((temperatures_run / "surface" / vehicle).glob("temperature_t*.vtk"))
        assert len(fields) == 1 and fields[0].with_suffix(".png").is_file()
        text = fields[0].read_text()
        n_panels = int(text.split("POLYGONS ")[1].split()[0])
        assert f"CELL_DATA {n_panels}" in text and "SCALARS wall_temp_k double 1" in text
        # the default time is the peak-heating node
        row = peaks[(peaks.vehicle == vehicle) & (peaks.region == "stagnation")].iloc[0]
        assert fields[0].stem == f"temperature_t{int(math.floor(row.peak_time_s + 0.5))}"


def test_reading_the_refinement_run_gives_the_same_temperatures(temperatures_run, work):
    run_study("mars_temperatures", f"study.refinement_run={temperatures_run}",
              "study.figure_vehicles=all", "study.field_times_s=[50,300]", "run.progress=false",
              f"run.cache_dir={work / 'cache'}", run_dir=work / "reread")
    again = pd.read_parquet(work / "reread" / "temperature_history.parquet")
    first = pd.read_parquet(temperatures_run / "temperature_history.parquet")
    pd.testing.assert_frame_equal(again, first)
    assert not (work / "reread" / "refinement.parquet").exists()  # nothing re-refined
    assert len(list((work / "reread" / "surface" / "soln1").glob("*.vtk"))) == 2


def test_glide_history_of_mars_design_gives_its_wall_temperature(work):
    """The equilibrium glide of the simplified model: the stagnation T_w at entry from this
    study equals designs.parquet's wall_temp_k (1 K), through the real tables of both studies."""
    # one design syntax for both studies: +design.NAME=VALUE
    design = [f"+design.{k}={v}" for k, v in SOLN1.items()] + ["+design.altitude_m=30000"]
    common = ["run.progress=false", f"run.cache_dir={work / 'cache'}"]
    run_study("mars_design", *design, *common, run_dir=work / "glide")
    run_study("mars_temperatures",
              f"study.trajectory_file={work / 'glide' / 'glide_history.parquet'}",
              "study.altitude_m=30000", *design, *common, run_dir=work / "glide_t")
    designs = pd.read_parquet(work / "glide" / "designs.parquet")
    history = pd.read_parquet(work / "glide_t" / "temperature_history.parquet")
    entry = history[(history.region == "stagnation") & (history.node == 0)]
    assert float(entry["wall_temp_k"].iloc[0]) == pytest.approx(
        float(designs["wall_temp_k"].iloc[0]), abs=1.0)


def test_trajectory_with_missing_columns_exits_2_naming_them(workdir):
    path = workdir / "flight.csv"
    pd.DataFrame({"time_s": [0.0, 1.0], "speed_m_s": [1e4, 1e4]}).to_csv(path, index=False)
    result = cli_in_process("run", "+study=mars_temperatures", f"study.trajectory_file={path}",
                            "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert "altitude_m" in lines[0] and "cl (or angle_of_attack_deg)" in lines[0]
    assert str(path) in lines[0]
    assert not list((workdir / "run").glob("*.parquet")) if (workdir / "run").exists() else True


def test_mesh_without_leading_edge_panels_exits_2(workdir, soln1_mesh):
    shape = build_waverider(**SOLN1)
    # the waverider's own LaWGS objects, the nose and leading edge renamed to lower surface
    objects = [LawgsObject("lower" if name in ("nose", "leading_edge") else name, grid, isyml=1)
               for name, grid in shape.patches]
    mesh_path = workdir / "no_edge.wgs"
    write_lawgs(mesh_path, objects)
    flight = workdir / "flight.csv"
    pd.DataFrame({"time_s": [0.0, 1.0], "speed_m_s": [1e4, 1e4], "altitude_m": [3e4, 3e4],
                  "cl": [0.1, 0.1]}).to_csv(flight, index=False)
    result = run_cli("run", "+study=mars_temperatures", f"study.trajectory_file={flight}",
                     f"study.mesh_file={mesh_path}", "study.nose_radius_m=0.1",
                     "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "no leading_edge panels" in lines[0]
    assert str(mesh_path) in lines[0]
    assert not (workdir / "run" / "temperature_history.parquet").exists()


def test_a_killed_run_resumes_after_the_refinement(temperatures_run, work):
    """Killed after the refinement's tables: the rerun into the same directory reuses them."""
    import json
    import shutil

    resumed = work / "resumed"
    resumed.mkdir()
    for name in ("refinement.parquet", "trajectory.parquet", "provenance.json"):
        shutil.copy2(temperatures_run / name, resumed / name)
    # (no .hydra/ copied: temperatures_run ran through the Python API; the CLI rerun below
    # writes its own, and resuming reads only provenance.json and the tables)
    provenance = json.loads((resumed / "provenance.json").read_text())
    (resumed / "provenance.json").write_text(json.dumps({**provenance, "status": "running"}))
    stamp = (resumed / "refinement.parquet").stat().st_mtime_ns
    result = run_cli("run", "+study=mars_temperatures", "study.vehicles=[soln1,soln3]",
                     "run.progress=false", f"run.cache_dir={work / 'cache'}",
                     "hydra.run.dir=resumed", cwd=work)
    assert result.returncode == 0, result.stderr
    assert (resumed / "refinement.parquet").stat().st_mtime_ns == stamp  # not refined again
    pd.testing.assert_frame_equal(
        pd.read_parquet(resumed / "temperature_peaks.parquet"),
        pd.read_parquet(temperatures_run / "temperature_peaks.parquet"))


def test_the_api_function_gives_the_study_table(temperatures_run, work):
    """aga_studio.api.thermal_history on one vehicle's trajectory.parquet rows: the study's own
    temperature_history rows of that vehicle."""
    from aga_studio.api import compose, thermal_history

    run = compose("mars_temperatures", [f"run.cache_dir={work / 'cache'}",
                                        "run.progress=false"])
    refinement = pd.read_parquet(temperatures_run / "refinement.parquet")
    row = refinement[refinement.vehicle == "soln3"].iloc[0]
    design = {k: float(row[k]) for k in ("length_m", "width_m", "theta_deg", "delta_deg", "m",
                                         "n", "nose_radius_m", "altitude_m")}
    trajectory = pd.read_parquet(temperatures_run / "trajectory.parquet")
    frame = thermal_history(run, trajectory[trajectory.vehicle == "soln3"], design,
                            vehicle="soln3")
    study = pd.read_parquet(temperatures_run / "temperature_history.parquet")
    study = study[study.vehicle == "soln3"].reset_index(drop=True)
    pd.testing.assert_frame_equal(frame, study)
    from aga_studio.errors import UserInputError

    with pytest.raises(UserInputError, match="misses column"):
        thermal_history(run, trajectory[["time_s", "speed_m_s"]], design)


def test_a_trajectory_file_of_several_vehicles_needs_one_chosen(temperatures_run, workdir):
    result = cli_in_process("run", "+study=mars_temperatures",
                            f"study.trajectory_file={temperatures_run / 'trajectory.parquet'}",
                            "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2
    assert "holds vehicles soln1, soln3" in result.stderr and len(
        result.stderr.strip().splitlines()) == 1


def test_heating_results_are_checked_where_received():
    """A heating plugin whose result has the wrong shape is named, not silently broadcast."""
    from aga_studio.builtin.heating import TauberSuttonHeating, TauberSuttonParams
    from aga_studio.builtin.thermal import BoundHeating
    from aga_studio.errors import RunFailed
    from aga_studio.spec import MaterialSpec

    class FirstStationOnly(TauberSuttonHeating):
        def leading_edge(self, density_kg_m3, speed_m_s, radius_m, sweep_rad, x_m,
                         angle_of_attack_rad, material):
            return super().leading_edge(density_kg_m3, speed_m_s, radius_m,
                                        np.asarray(sweep_rad)[..., :1], np.asarray(x_m)[..., :1],
                                        angle_of_attack_rad, material)

    material = MaterialSpec(name="uhtc", specific_heat_j_kg_k=CP, max_temperature_k=T_MAX,
                            emissivity=EMISSIVITY)
    good = BoundHeating(TauberSuttonHeating(TauberSuttonParams()), material, 0.1, 0.1)
    bad = BoundHeating(FirstStationOnly(TauberSuttonParams()), material, 0.1, 0.1)
    args = (np.full((3, 1), 1e-4), np.full((3, 1), 1e4), np.full((1, 4), 1.2),
            np.full((1, 4), 2.0), np.full((3, 1), 0.05))
    assert np.shape(good.leading_edge(*args).wall_temperature_k) == (3, 4)
    with pytest.raises(RunFailed, match=r"FirstStationOnly.*leading_edge.*\(3, 1\).*\(3, 4\)"):
        bad.leading_edge(*args)
