"""The geometry plugins: the waverider_shape study and mesh-file import (the studies through the
Python API in this process, conftest.run_study; the refusals through the CLI's own main,
conftest.cli_in_process)."""

import numpy as np
import pandas as pd
import pytest

from conftest import cli_in_process, run_study


@pytest.fixture(scope="module")
def shape_run(tmp_path_factory):
    work = tmp_path_factory.mktemp("shape")
    # in this process (conftest.run_study: the runner of `aga-studio run`; no CLI start)
    run_study("waverider_shape", "geometry.nose_radius_m=0.2", run_dir=work / "run")
    return work / "run"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_shape_study_writes_table_meshes_and_views(shape_run):
    shape = pd.read_parquet(shape_run / "shape.parquet")
    for column in ("volume_m3", "mass_kg", "planform_area_m2", "wetted_area_m2", "base_area_m2",
                   "feasible", "infeasible_reason"):
        assert column in shape.columns
    row = shape.iloc[0]
    assert bool(row.feasible) and row.infeasible_reason == ""
    assert row.mass_kg == pytest.approx(80.0 * row.volume_m3, rel=1e-12)  # 80 kg/m^3 default
    # blunting offsets the planform outline by r_n: S ~ w l / (n + 1) + r_n * (edge length), with
    # the edge y_p = A x^n on both sides (A = w / (2 l^n)); a 1 % check of the insertion
    x = np.linspace(1e-9, 20.0, 200001)
    a = 4.1509 / (2 * 20.0**0.5)
    edges = 2 * np.trapezoid(np.sqrt(1 + (0.5 * a * x**-0.5) ** 2), x)
    expected = 4.1509 * 20.0 / 1.5 + 0.2 * edges
    assert row.planform_area_m2 == pytest.approx(expected, rel=0.01)
    for name in ("shape.wgs", "shape.stl", "shape.vtk", "shape_views.png"):
        assert (shape_run / name).stat().st_size > 1000
    assert "CELL_DATA" in (shape_run / "shape.vtk").read_text()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_exported_lawgs_and_stl_read_back_with_the_same_volume(shape_run, workdir):
    volume = pd.read_parquet(shape_run / "shape.parquet").volume_m3.iloc[0]
    for name in ("shape.wgs", "shape.stl"):
        run_study("waverider_shape", "geometry=mesh_file", f"geometry.path={shape_run / name}",
                  run_dir=workdir / f"{name}.run")
        imported = pd.read_parquet(workdir / f"{name}.run" / "shape.parquet").iloc[0]
        assert imported.volume_m3 == pytest.approx(volume, rel=1e-6)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_infeasible_shape_is_a_result_not_a_crash(workdir):
    # concave lower surface: slope margin tan(d)/n - (tan(d) - tan(t))/m = 0.40 - 2.94 < 0
    run_study("waverider_shape", "geometry.theta_deg=4", "geometry.delta_deg=20",
              "geometry.m=0.1", "geometry.n=0.9", run_dir=workdir / "run")
    row = pd.read_parquet(workdir / "run" / "shape.parquet").iloc[0]
    assert not row.feasible and row.infeasible_reason and row.violation > 0
    assert not (workdir / "run" / "shape.stl").exists()


MALFORMED = {
    "truncated.wgs": ("aga\n'body'\n1 3 3 0 0 0 0 0 0 0 1 1 1 0\n0 0 0  1 0 0  2 0 0\n"
                      "0 1 0  1 1 0\n", "truncated.wgs"),
    "nonnumeric.wgs": ("aga\n'body'\n1 2 2 0 0 0 0 0 0 0 1 1 1 0\n0 0 0 1 0 zero\n"
                       "0 1 0 1 1 0\n", "nonnumeric.wgs, line 4"),
    "badcount.stl": ("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                     "endloop\nendfacet\nendsolid x\n", "badcount.stl, line"),
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_malformed_mesh_file_is_a_one_line_error(name, workdir):
    text, expected = MALFORMED[name]
    (workdir / name).write_text(text)
    result = cli_in_process("run", "+study=waverider_shape", "geometry=mesh_file",
                            f"geometry.path={name}", "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and "Traceback" not in result.stderr
    assert not (workdir / "run").exists()


def test_missing_mesh_file(workdir):
    result = cli_in_process("run", "+study=waverider_shape", "geometry=mesh_file",
                            "geometry.path=nowhere.stl", "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2 and "nowhere.stl" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_geometry_out_of_range_is_rejected(workdir):
    result = cli_in_process("run", "+study=waverider_shape", "geometry.theta_deg=95",
                            "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2 and "geometry.theta_deg" in result.stderr
