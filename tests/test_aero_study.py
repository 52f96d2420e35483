"""The aerodynamics plugin: the aero_polar study on a waverider and on a sphere read from an STL
file. The studies whose tables are judged run in this process through the Python API
(conftest.run_study), `check` through the CLI's own main (conftest.cli_in_process); the failed run
(its exit 1 and line) is a CLI subprocess."""

import numpy as np
import pandas as pd
import pytest

from aga_studio.physics.mesh import PanelMesh
from aga_studio.physics.mesh_io import write_stl
from conftest import cli_in_process, icosphere, run_cli, run_study


@pytest.fixture(scope="module")
def polar_run(tmp_path_factory):
    work = tmp_path_factory.mktemp("polar")
    # in this process through the Python API (conftest.run_study: the runner of `aga-studio run`)
    run_study("aero_polar", "study.cp_vtk_alpha_deg=8", f"run.cache_dir={work / 'cache'}",
              run_dir=work / "run")
    return work / "run"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_polar_table_summary_and_files(polar_run):
    polar = pd.read_parquet(polar_run / "polar.parquet")
    for column in ("alpha_deg", "cl", "cd", "cm", "l_over_d", "cd_pressure", "cd_friction"):
        assert column in polar.columns
    np.testing.assert_allclose(polar.cd, polar.cd_pressure + polar.cd_friction, rtol=1e-12)
    summary = pd.read_parquet(polar_run / "polar_summary.parquet").iloc[0]
    assert summary.l_over_d_max == pytest.approx(polar.l_over_d.max(), rel=0.01)
    assert 0.0 < summary.alpha_l_over_d_max_deg < 20.0
    # Eq. 14 reproduces the computed polar closely over the lifting branch
    lifting = polar[polar.cl >= 0]
    fit = summary.polar_p1 * lifting.cl**2 + summary.polar_p2 * lifting.cl + summary.polar_p3
    np.testing.assert_allclose(fit, lifting.cd, atol=0.01 * polar.cd.max())
    assert "SCALARS cp" in (polar_run / "shape_cp.vtk").read_text()
    assert (polar_run / "polar.png").stat().st_size > 10000


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_sphere_from_a_mesh_file_gives_newtonian_drag(workdir):
    # modified Newtonian sphere: C_D = C_p,max / 2 on the frontal area (docs/derivations.md §7)
    vertices, faces = icosphere(4)
    write_stl(workdir / "sphere.stl", PanelMesh(vertices, faces))
    methods = "{nose:newtonian,leading_edge:newtonian,lower:newtonian,upper:newtonian," \
              "base:newtonian}"
    run_study("aero_polar", "geometry=mesh_file", f"geometry.path={workdir / 'sphere.stl'}",
              f"aerodynamics.methods={methods}", "aerodynamics.leeward_method=newtonian",
              "aerodynamics.friction=false", "study.alpha_min_deg=0", "study.alpha_max_deg=30",
              "study.alpha_step_deg=15", f"run.cache_dir={workdir / 'cache'}",
              run_dir=workdir / "run")
    polar = pd.read_parquet(workdir / "run" / "polar.parquet")
    summary = pd.read_parquet(workdir / "run" / "polar_summary.parquet").iloc[0]
    # the reference area of an imported body is its planform, pi R^2 (to the facets) here
    frontal = summary.reference_area_m2
    assert frontal == pytest.approx(np.pi, rel=0.01)
    np.testing.assert_allclose(polar.cd, summary.cp_max / 2, rtol=0.01)
    np.testing.assert_allclose(polar.cl, 0.0, atol=1e-3)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_mars_parametric_reproduces_table1_trends(workdir):
    # paper section III and Table 1: (L/D)max up with l, down with r_n and h; q_stag down with
    # r_n and h; bluntness moves the maximum to larger alpha
    run_study("mars_parametric", "study.alpha_step_deg=2", f"run.cache_dir={workdir / 'cache'}",
              run_dir=workdir / "run")
    check = cli_in_process("check", "run", cwd=workdir)
    assert check.returncode == 0, check.stdout
    assert "6 passed, 0 failed" in check.stdout
    for series in ("altitude", "length", "nose_radius"):
        assert (workdir / "run" / f"parametric_{series}.png").stat().st_size > 10000
    polar = pd.read_parquet(workdir / "run" / "parametric_polar.parquet")
    assert set(polar.series) == {"altitude", "length", "nose_radius"}
    assert len(polar) == 9 * 11  # nine cases, alpha 0..20 deg by 2


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_polar_of_an_infeasible_shape_is_a_failed_run(workdir):
    # concave lower surface crossing the upper one (slope margin < 0): no body to compute
    result = run_cli("run", "+study=aero_polar", "geometry.theta_deg=4", "geometry.delta_deg=20",
                     "geometry.m=0.1", "geometry.n=0.9", f"run.cache_dir={workdir / 'cache'}",
                     "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1].startswith("aga-studio: run failed: geometry")
    assert "Traceback" not in result.stderr
