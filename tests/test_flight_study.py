"""The flight study (issue 23 item 3): a refined vehicle flown closed loop through the real CLI.

What is asserted and against what:
- nominal atmosphere: `tracking` flies Table 2's vehicles to within 5 m/s of their refined V_s+
  with the peak stagnation heating within 1 % of the limit (issue 23's acceptance; the refined
  V_s+ is the refinement's own, computed in the same session on the quick 30-node grid);
- `open_loop` on the same plan and entry: the instability (docs/studies/flight.md says where and how
  the pass ends);
- perturbed truth (density x 0.8 and x 1.25, +30 % between 30 and 50 km, entry angle +-0.1 deg,
  C_L -5 %): tracking exits, heating under 1.05 x the limit, and V_s+ against the refinement
  solved knowing the perturbation (study.perfect_knowledge), the bound on any guidance;
- `predictor_corrector` (no plan): the same nominal and perturbed cases, against the same
  refined V_s+ and perfect-knowledge optima (solved once for both guidances);
- bad input: a clear line and exit 2.

The studies run in this process through the Python API (conftest.run_study: the same
composition, validation and runner as `aga-studio run`); the CLI runs only where its own
behaviour is asserted (bad input, third-party plugins installed in a scratch environment).
"""

from __future__ import annotations

import pandas as pd
import pytest

from aga_studio.errors import UserInputError
from conftest import cli_in_process, run_cli, run_study

QUICK = ("trajectory.nodes=30", "run.progress=false")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("flight")


def refine(work, vehicles: str, name: str):
    # a finished run directory is not redone (the runner leaves a complete run as it is)
    provenance = run_study("mars_refinement", f"study.vehicles=[{vehicles}]",
                           "study.node_doubling_check=false", *QUICK,
                           f"run.cache_dir={work / 'cache'}", run_dir=work / name)
    assert provenance["status"] == "complete"
    return work / name


@pytest.fixture(scope="module")
def refined(work):
    """The min-heating vehicle (soln3) refined once for the module (the quick profile)."""
    return refine(work, "soln3", "refined_soln3")


def fly(work, run, name, *overrides):
    provenance = run_study("mars_flight", f"study.refinement_run={run}", *QUICK,
                           f"run.cache_dir={work / 'cache'}", *overrides, run_dir=work / name)
    assert provenance["status"] == "complete"
    summary = pd.read_parquet(work / name / "flight_summary.parquet").iloc[0]
    return summary, pd.read_parquet(work / name / "flight.parquet")


@pytest.fixture(scope="module")
def nominal_tracking(work, refined):
    """soln3 flown by tracking in the nominal atmosphere: one run shared by the tests that
    judge it and compare open_loop with it."""
    return fly(work, refined, "soln3_tracking", "guidance=tracking")


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_tracking_flies_the_min_heating_vehicle_as_refined(work, nominal_tracking):
    summary, flight = nominal_tracking
    assert summary["outcome"] == "exited"
    assert abs(summary["v_s_plus_m_s"] - summary["v_s_plus_refined_m_s"]) < 5.0
    assert summary["peak_q_over_limit"] == pytest.approx(1.0, abs=0.01)
    # one row per guidance cycle (1 Hz) and the last at the exit, with the estimate recorded
    assert flight["time_s"].diff().iloc[1:-1].round(9).eq(1.0).all()
    assert flight["density_estimated_kg_m3"].notna().all()
    assert (work / "soln3_tracking" / "flight.png").is_file()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_open_loop_replay_does_not_hold_the_plan(work, refined, nominal_tracking):
    # The same plan replayed from the same entry: the inverted pass is unstable in altitude, and
    # the replay's own small differences from the plan (the hold at 1 Hz of a lambda the plan
    # interpolates linearly, the 30-node grid) grow into docs/studies/flight.md's failure.
    summary, flight = fly(work, refined, "soln3_open_loop", "guidance=open_loop")
    tracked, _ = nominal_tracking
    assert (summary["outcome"] != "exited"
            or abs(summary["v_s_plus_m_s"] - summary["v_s_plus_refined_m_s"])
            > 10 * abs(tracked["v_s_plus_m_s"] - tracked["v_s_plus_refined_m_s"]))


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_bad_input_is_one_line(work, refined):
    # refused while the study runs: the CLI's line and exit status once (a subprocess), the
    # other refusals' messages in this process (conftest.run_study), where they are the same
    unknown = run_cli("run", "+study=mars_flight", f"study.refinement_run={refined}",
                      "study.vehicle=soln9", *QUICK, "hydra.run.dir=bad_vehicle", cwd=work)
    assert unknown.returncode == 2
    assert unknown.stderr.strip().splitlines()[-1] == (
        "aga-studio: error: study.vehicle: unknown soln9; available: soln3")
    assert "Traceback" not in unknown.stderr
    with pytest.raises(UserInputError) as upward:
        run_study("mars_flight", f"study.refinement_run={refined}",
                  "study.entry_gamma_offset_deg=20", *QUICK, f"run.cache_dir={work / 'cache'}",
                  run_dir=work / "bad_entry")
    assert str(upward.value).startswith("study.entry_gamma_offset_deg")
    assert "never enters the atmosphere" in str(upward.value)
    # refused before Hydra starts: the CLI's own main in this process (conftest.cli_in_process)
    missing = cli_in_process("run", "+study=mars_flight",
                             f"study.refinement_run={work / 'nothing'}", *QUICK,
                             "hydra.run.dir=bad_run", cwd=work)
    assert missing.returncode == 2
    assert "refinement_run" in missing.stderr and "not found" in missing.stderr
    # rotation asked for a planet without rotation data (its rate 0)
    with pytest.raises(UserInputError) as rotating:
        run_study("mars_flight", f"study.refinement_run={refined}", "study.rotation=true",
                  "planet.rotation_rate_rad_s=0", *QUICK, run_dir=work / "bad_rotation")
    assert str(rotating.value) == (
        "study.rotation: planet 'mars' has no rotation data "
        "(planet.rotation_rate_rad_s is 0); give its rate or set study.rotation=false")


#: issue 23's perturbed cases: (name, overrides of the truth)
PERTURBED = (
    ("density_x0.8", ("study.density_scale=0.8",)),
    ("density_x1.25", ("study.density_scale=1.25",)),
    ("bump_+30%_30-50km", ("study.density_bump={low_m: 30000, high_m: 50000, factor: 1.3}",)),
    ("entry_gamma_+0.1deg", ("study.entry_gamma_offset_deg=0.1",)),
    ("entry_gamma_-0.1deg", ("study.entry_gamma_offset_deg=-0.1",)),
    ("cl_-5%", ("study.cl_scale=0.95",)),
)


@pytest.fixture(scope="module")
def perturbed_tracking(work, refined):
    """tracking flown through each perturbed case with the perfect-knowledge optimum solved
    (study.perfect_knowledge): one run per case for the module, its bound shared by the
    guidances' tests."""
    return {name: fly(work, refined, f"tracking_{name}", "guidance=tracking",
                      "study.perfect_knowledge=true", *overrides)[0]
            for name, overrides in PERTURBED}


@pytest.mark.slow
def test_tracking_exits_every_perturbed_case_near_the_perfect_knowledge_optimum(
        work, refined, perturbed_tracking):
    # Tracking knows none of the perturbations (it has the nominal models and its drag
    # measurements); the bound is the refinement solved knowing them (study.perfect_knowledge).
    # Issue 23's targets: exit, V_s+ within 1 % of that bound, peak heating <= 1.05 x the limit
    # (measured, docs/studies/flight.md: worst 0.41 % under the bound, soln1 in the bump; heating
    # at most 1.018 x the limit, soln3 in the bump).
    # open_loop replays the plan: it fails (impact, or >= 500 m/s lost) in every case.
    for name, overrides in PERTURBED:
        tracked = perturbed_tracking[name]
        assert tracked["outcome"] == "exited", (name, tracked["reason"])
        assert tracked["perfect_knowledge_converged"], name
        assert tracked["v_s_plus_over_perfect_knowledge"] == pytest.approx(1.0, abs=0.01), name
        assert tracked["peak_q_over_limit"] <= 1.05, name
        replayed, _ = fly(work, refined, f"open_loop_{name}", "guidance=open_loop", *overrides)
        assert (replayed["outcome"] == "impact" or replayed["v_s_plus_m_s"]
                <= tracked["v_s_plus_perfect_knowledge_m_s"] - 500.0), name


@pytest.mark.slow
def test_predictor_corrector_exits_every_perturbed_case_near_the_perfect_knowledge_optimum(
        work, refined, perturbed_tracking):
    # predictor_corrector needs no plan and knows none of the perturbations (its onboard model
    # is the nominal one, its density estimate from the measured drag); the bound is the same
    # perfect-knowledge optimum as tracking's (solved once, in perturbed_tracking). Issue 23's
    # targets: exit, V_s+ within 1 % of the bound, peak heating <= 1.05 x the limit (measured,
    # docs/studies/flight.md: soln3 from 0.12 % under the bound, at x0.8, to 0.02 % over it,
    # heating at most 1.034 x in the bump; over all three vehicles at worst 0.24 % under, soln2
    # at x0.8).
    for name, overrides in PERTURBED:
        bound = perturbed_tracking[name]["v_s_plus_perfect_knowledge_m_s"]
        flown, _ = fly(work, refined, f"predictor_corrector_{name}",
                       "guidance=predictor_corrector", *overrides)
        assert flown["outcome"] == "exited", (name, flown["reason"])
        assert flown["v_s_plus_m_s"] / bound == pytest.approx(1.0, abs=0.01), name
        assert flown["peak_q_over_limit"] <= 1.05, name


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["soln1", "soln2"])
def test_tracking_flies_the_other_table2_vehicles_as_refined(work, vehicle):
    run = refine(work, vehicle, f"refined_{vehicle}")
    summary, _ = fly(work, run, f"{vehicle}_tracking", "guidance=tracking")
    assert summary["outcome"] == "exited"
    assert abs(summary["v_s_plus_m_s"] - summary["v_s_plus_refined_m_s"]) < 5.0
    assert summary["peak_q_over_limit"] == pytest.approx(1.0, abs=0.01)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_guidance_that_misbehaves_is_an_outcome_row(work, refined, tmp_path_factory):
    # Third-party guidance plugins installed for real (tests/data/bad_guidance): a NaN command
    # and a |C_L| beyond the vehicle's limit end the pass as `invalid_command` with the reason,
    # written to flight_summary like any other outcome; the run itself succeeds.
    import shutil

    from conftest import REPO, make_venv, pip_install

    root = tmp_path_factory.mktemp("bad-guidance")
    python = make_venv(root / "venv")
    shutil.copytree(REPO / "tests" / "data" / "bad_guidance", root / "bad_guidance")
    pip_install(python, str(root / "bad_guidance"))
    plugins = {"nan_after_50s": "not finite", "beyond_the_limit": "beyond the vehicle's limit"}
    # both plugins in one multirun (one interpreter start): jobs 0, 1 in the sweep's order
    result = run_cli("run", "-m", "+study=mars_flight", f"study.refinement_run={refined}",
                     "guidance=open_loop", f"guidance.plugin={','.join(plugins)}", *QUICK,
                     f"run.cache_dir={work / 'cache'}", "hydra.sweep.dir=bad_guidance",
                     cwd=work, python=str(python), timeout=900)
    assert result.returncode == 0, result.stderr
    for job, (plugin, reason) in enumerate(plugins.items()):
        summary = pd.read_parquet(work / "bad_guidance" / str(job)
                                  / "flight_summary.parquet").iloc[0]
        assert summary["guidance"] == plugin  # the job is the plugin's
        assert summary["outcome"] == "invalid_command"
        assert reason in summary["reason"]


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "entry_offset_deg"), [
    ("soln3", 0.0), ("soln1", 0.0), ("soln2", 0.0),
    # where the corrector lost 9.5 and 10.8 m/s before the changes below, and 10.7 with the
    # exit's blend alone
    ("soln3", -3e-3), ("soln1", 3e-3), ("soln1", 2e-4)])
def test_predictor_corrector_flies_the_table2_vehicles(work, vehicle, entry_offset_deg):
    # Nominal atmosphere, no plan (the refinement gives only the vehicle and its limit), from
    # the nominal entry and from entries a little off it (nothing physical changes: the optimum
    # moves by ~0.03 m/s, but the corrector's path does), against the refined optimum (the
    # refinement's own, computed in this session on the quick 30-node grid); V_s+ within 5 m/s
    # and the peak heating within 1 % of the limit (issue 23). Measured on this project's Zen 4
    # (docs/studies/flight.md) over the nominal entry and 17 offsets from 1e-4 to 3e-2 deg
    # (+-1e-4, +-2e-4, +-3e-4, +-5e-4, +-1e-3, +-3e-3, +-1e-2, +-3e-2, +2e-3): soln3 -1.7 to
    # -4.1 m/s, soln1 -2.0 to -3.9, soln2 -2.0 to -4.0, the heating at most 1.0029 x the
    # limit. Before the hold blended into the exit, the dive ended at the heating's peak and the
    # corrector tested its steps (aga_studio/trajectory/predictor_corrector.py), eight of these
    # offsets lost up to 9.5 (soln3) and 10.8 m/s (soln1), and the test bounded 12 m/s.
    run = refine(work, vehicle, f"refined_{vehicle}")  # a finished run directory is not redone
    summary, _ = fly(work, run, f"{vehicle}_predictor_corrector_{entry_offset_deg:+g}",
                     "guidance=predictor_corrector",
                     f"study.entry_gamma_offset_deg={entry_offset_deg}")
    assert summary["outcome"] == "exited"
    assert summary["peak_q_over_limit"] == pytest.approx(1.0, abs=0.01)
    assert abs(summary["v_s_plus_m_s"] - summary["v_s_plus_refined_m_s"]) < 5.0


@pytest.mark.slow  # >= 3 s measured (a CLI start)
def test_predictor_corrector_bad_config_is_one_line(work):
    # out of range: rejected before anything runs (no refinement is read)
    result = cli_in_process("run", "+study=mars_flight", "guidance=predictor_corrector",
                            "guidance.heating_margin=2", *QUICK, "hydra.run.dir=bad_margin",
                            cwd=work)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1] == (
        "aga-studio: error: guidance.heating_margin: Input should be less than or equal to 1, "
        "found 2")
    assert "Traceback" not in result.stderr
