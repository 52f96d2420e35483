"""The real CLI end to end: run, check, multirun sweeps on three launchers, results, help."""

import json

import pandas as pd
import pyarrow.parquet as pq
import pytest

from aga_studio.store import write_table
from conftest import cli_in_process, run_cli

STUDY = "+study=mars_gravity_assist"


@pytest.fixture(scope="module")
def ga_run(tmp_path_factory):
    work = tmp_path_factory.mktemp("ga")
    result = run_cli("run", STUDY, "hydra.run.dir=run", cwd=work)
    assert result.returncode == 0, result.stderr
    return work / "run"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_default_run_writes_flyby_with_table3_values(ga_run):
    flyby = pd.read_parquet(ga_run / "flyby.parquet")
    assert len(flyby) == 1
    for column in ("v_inf_minus_m_s", "v_s_minus_m_s", "periapsis_altitude_m", "bending_deg",
                   "v_inf_plus_m_s", "v_s_plus_m_s"):
        assert column in flyby.columns
    row = flyby.iloc[0]
    # Armellin et al., Table 3 "GA" column, with the tolerances
    assert row.v_s_minus_m_s == pytest.approx(23378.0, abs=5.0)
    assert row.v_s_plus_m_s == pytest.approx(25454.0, abs=10.0)
    assert row.bending_deg == pytest.approx(12.5, abs=0.1)
    assert row.periapsis_altitude_m == 100000.0  # the Mars config's atmosphere interface


def test_check_passes_on_the_default_run(ga_run):
    result = run_cli("check", str(ga_run), cwd=ga_run.parent)
    assert result.returncode == 0, result.stdout + result.stderr
    for header in ("quantity", "reference", "value", "deviation", "tolerance"):
        assert header in result.stdout
    assert "4 passed, 0 failed" in result.stdout


def test_check_fails_on_a_perturbed_result(ga_run, tmp_path):
    perturbed = tmp_path / "perturbed"
    perturbed.mkdir()
    (perturbed / "provenance.json").write_text((ga_run / "provenance.json").read_text())
    table = pd.read_parquet(ga_run / "flyby.parquet")
    table["v_s_plus_m_s"] = 25454.0 + 10.5  # just outside Table 3's 25 454 +- 10 m/s
    provenance = json.loads((ga_run / "provenance.json").read_text())
    write_table(perturbed / "flyby.parquet", table, provenance)
    # check's verdict through the CLI's own main in this process (conftest.cli_in_process; the
    # subprocess is test_check_passes_on_the_default_run's)
    result = cli_in_process("check", str(perturbed), cwd=tmp_path)
    assert result.returncode == 1
    # the value is outside its tolerance, and the table is not the one the run wrote
    assert "FAIL" in result.stdout and "3 passed, 2 failed" in result.stdout
    assert "sha256 mismatch" in result.stdout


def test_provenance_is_in_json_and_in_parquet_metadata(ga_run):
    provenance = json.loads((ga_run / "provenance.json").read_text())
    for key in ("config", "physics_hash", "git_commit", "versions", "seed", "start_time",
                "end_time", "host", "plugins"):
        assert key in provenance
    assert provenance["status"] == "complete"
    assert provenance["config"]["study"]["heliocentric_speed_m_s"] == 23312.4  # resolved
    assert provenance["plugins"]["atmosphere"]["name"] == "tabulated"
    assert provenance["versions"]["aga-studio"] and provenance["versions"]["numpy"]
    schema = pq.read_schema(ga_run / "flyby.parquet")
    embedded = json.loads(schema.metadata[b"aga_studio.provenance"])
    assert embedded["physics_hash"] == provenance["physics_hash"]
    assert schema.field("v_s_plus_m_s").metadata[b"unit"] == b"m/s"
    assert schema.field("bending_deg").metadata[b"unit"] == b"deg"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_rerun_into_a_finished_run_dir_skips_and_another_config_is_refused(ga_run):
    again = run_cli("run", STUDY, "hydra.run.dir=run", cwd=ga_run.parent)
    assert again.returncode == 0 and "nothing to do" in again.stdout + again.stderr
    # refused before Hydra starts: the CLI's own main in this process
    other = cli_in_process("run", STUDY, "study.v_inf_minus_m_s=9000", "hydra.run.dir=run",
                           cwd=ga_run.parent)
    assert other.returncode == 2 and "another configuration" in other.stderr


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("launcher", ["basic", "joblib", "submitit_local"])
def test_multirun_over_periapsis_gives_one_row_per_point(launcher, workdir):
    altitudes = [80000, 100000, 150000]
    result = run_cli("run", "-m", STUDY, f"hydra/launcher={launcher}",
                     "study.periapsis_altitude_m=" + ",".join(map(str, altitudes)),
                     "hydra.sweep.dir=sweep", cwd=workdir)
    assert result.returncode == 0, result.stderr
    gathered = cli_in_process("results", "sweep", "flyby", "--out", "all.parquet", cwd=workdir)
    assert gathered.returncode == 0, gathered.stderr
    table = pd.read_parquet(workdir / "all.parquet").sort_values("periapsis_altitude_m")
    assert list(table.periapsis_altitude_m) == altitudes
    assert table.bending_deg.is_monotonic_decreasing  # higher periapsis, smaller bending
    # the same jobs read as one pyarrow dataset, as the README documents
    import pyarrow.dataset as ds
    dataset = ds.dataset(sorted(str(p) for p in (workdir / "sweep").glob("*/flyby.parquet")))
    assert dataset.count_rows() == 3


def test_cfg_job_prints_the_composed_config(workdir):
    result = run_cli("run", STUDY, "atmosphere=mars_paper_fit", "--cfg", "job", cwd=workdir)
    assert result.returncode == 0, result.stderr
    assert "surface_density_kg_m3: 0.00684" in result.stdout
    assert "runner: gravity_assist" in result.stdout
    assert list(workdir.iterdir()) == []


def test_help_lists_commands_groups_and_studies(workdir):
    result = run_cli("--help", cwd=workdir)
    assert result.returncode == 0
    for text in ("run", "plugins", "check", "results", "planet",
                 "earth, jupiter, mars, neptune, saturn, titan, uranus, venus",
                 "mars_paper_fit", "mars_gram_average", "mars_exponential", "uhtc",
                 "mars_gravity_assist", "geometry", "optimizer"):
        assert text in result.stdout


def test_plugins_lists_builtins_through_entry_points(workdir):
    result = run_cli("plugins", cwd=workdir)
    assert result.returncode == 0
    # kind, name, distribution, version, then the plugin's summary, then its status
    lines = [(words[:4], words[-1]) for words in map(str.split, result.stdout.splitlines())]
    assert (["atmosphere", "exponential", "aga-studio", "0.1.0"], "ok") in lines
    assert (["study", "gravity_assist", "aga-studio", "0.1.0"], "ok") in lines
