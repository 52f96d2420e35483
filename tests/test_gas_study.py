"""The gas plugins: the gas_tables study, its references, its cache (the study through the Python
API in this process, conftest.run_study; `check` and the refusal through the CLI's own main,
conftest.cli_in_process)."""

import math

import pandas as pd
import pytest

from conftest import cli_in_process, run_study


@pytest.fixture(scope="module")
def gas_run(tmp_path_factory):
    work = tmp_path_factory.mktemp("gas")
    # in this process through the Python API (conftest.run_study: the runner of `aga-studio run`)
    run_study("gas_tables", f"run.cache_dir={work / 'cache'}", run_dir=work / "run")
    return work / "run"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_default_condition_passes_the_cea_reference_check(gas_run):
    # docs/derivations.md §6 (CEA with ions): T2, rho2/rho1, Cp, Cp,max, wedge Cp and beta
    result = cli_in_process("check", str(gas_run), cwd=gas_run.parent)
    assert result.returncode == 0, result.stdout
    assert "11 passed, 0 failed" in result.stdout


def test_tables_have_the_documented_columns_and_units(gas_run):
    normal = pd.read_parquet(gas_run / "normal_shock.parquet")
    for column in ("t2_k", "p2_pa", "rho2_over_rho1", "cp_normal_shock", "cp_max"):
        assert column in normal.columns
    oblique = pd.read_parquet(gas_run / "oblique_shock.parquet")
    for column in ("deflection_deg", "beta_deg", "cp", "t_edge_k", "p_edge_pa",
                   "rho_edge_kg_m3", "mu_edge_pa_s", "detached"):
        assert column in oblique.columns
    for model, rows in oblique.groupby("model"):
        assert rows.cp.is_monotonic_increasing, model  # C_p grows up to detachment
        assert not rows.detached.any()
    assert (gas_run / "gas_tables.png").stat().st_size > 10000
    assert list((gas_run.parent / "cache").glob("*.npz")), "tables are cached on disk"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_condition_by_altitude_through_the_atmosphere(workdir):
    run_study("gas_tables", "study.altitude_m=30000", "study.density_kg_m3=null",
              "study.temperature_k=null", "atmosphere=mars_paper_fit", "study.speed_m_s=10500",
              f"run.cache_dir={workdir / 'cache'}", run_dir=workdir / "run")
    normal = pd.read_parquet(workdir / "run" / "normal_shock.parquet").set_index("model")
    # mars_paper_fit: rho = 6.84e-3 exp(-30/10.77), isothermal 209.28 K
    expected = 6.84e-3 * math.exp(-30 / 10.77)
    assert normal.loc["cea_equilibrium", "rho1_kg_m3"] == pytest.approx(expected, rel=1e-12)
    assert normal.loc["cea_equilibrium", "t1_k"] == pytest.approx(209.28)
    # equilibrium chemistry: a far denser, far cooler shock layer than the perfect gas
    assert normal.loc["cea_equilibrium", "rho2_over_rho1"] > 1.5 * normal.loc[
        "perfect_gas", "rho2_over_rho1"]


def test_condition_must_be_given_one_way(workdir):
    result = cli_in_process("run", "+study=gas_tables", "study.altitude_m=30000",
                            "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2
    assert "give altitude_m or density_kg_m3 and temperature_k, not both" in result.stderr
    assert not (workdir / "run").exists()
