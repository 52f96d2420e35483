"""The monte_carlo study and its dispersions (issue 24 items 1, 2 and 4).

What is asserted and against what:
- the sampling (aga_studio.physics.dispersions): the density perturbation's sample sigma at
  40 km against the configured sigma(40 km), within the sampling error of a standard deviation
  (derived below), and its correlation at one correlation length against exp(-1); the
  distributions' bounds and parameter checks; percentiles and the Wilson interval against
  values computed by hand (closed forms);
- the study through the real CLI on a refined Table 2 vehicle (soln3, the quick 30-node
  refinement): the rows bit-identical for executor=local with 1 and 2 workers, a dask
  LocalCluster of 2 workers and a real `dask scheduler` with two `dask worker` processes; a dask
  worker killed mid-run (its cases recomputed: every case once, the same rows); the parent
  killed (no orphan worker; the resumed tables equal the uninterrupted run's); every dispersion
  off -> every case is the flight study's own nominal flight, bit for bit; the draws in the
  rows are those of (seed, case) for the configured set; bad input is one line naming the key,
  exit 2; an unreachable scheduler fails within its 10 s connect timeout;
- the refinement's vehicles on the executor: 2 local workers and a dask LocalCluster give the
  rows of one process.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from test_executor import dask_cluster  # noqa: F401 (a fixture: a real scheduler, 2 workers)

from aga_studio.api import compose
from aga_studio.builtin.dispersions import DispersionsSpec
from aga_studio.errors import UserInputError
from aga_studio.physics.dispersions import (
    Distribution,
    NavigationError,
    case_rng,
    density_factors,
    sample_statistics,
    wilson_interval,
)
from conftest import REPO, run_cli

QUICK = ("trajectory.nodes=30", "run.progress=false")
CASES = 32  # a kill after the third finished case lands mid-run
TABLES = ("cases", "statistics", "fan")


def _mars_set() -> DispersionsSpec:
    return DispersionsSpec(**yaml.safe_load((REPO / "configs/dispersions/mars.yaml")
                                            .read_text()))


# ------------------------------------------------------------------------------ the sampling
def test_density_sigma_at_40_km_and_its_correlation_length():
    atmosphere = _mars_set().physics().atmosphere
    assert atmosphere is not None
    h = np.arange(0.0, 60001.0, 1000.0)
    n = 4000
    z = np.array([density_factors(h, np.asarray(atmosphere.sigma_altitude_m),
                                  np.asarray(atmosphere.sigma), atmosphere.correlation_length_m,
                                  case_rng(7, i, "density_profile")) for i in range(n)]) - 1.0
    at_40 = z[:, int(np.searchsorted(h, 40000.0))]
    sigma_40 = float(np.interp(40000.0, atmosphere.sigma_altitude_m, atmosphere.sigma))
    # the sample sigma s of n normal draws: Var(s^2) = 2 sigma^4 / (n - 1), so (delta method)
    # SE(s) = sigma / sqrt(2 (n - 1)); 4 SE: a false failure once in 1.6e4 seeds
    bound = 4 * sigma_40 / math.sqrt(2 * (n - 1))
    assert abs(float(np.std(at_40, ddof=1)) - sigma_40) < bound
    assert abs(float(np.mean(at_40))) < 4 * sigma_40 / math.sqrt(n)  # SE of a mean
    # correlation over one correlation length (10 km: rows 40 and 50 km): exp(-1); the sample
    # correlation's SE is (1 - rho^2) / sqrt(n) (Fisher 1915)
    lag = int(round(atmosphere.correlation_length_m / 1000.0))
    i40 = int(np.searchsorted(h, 40000.0))
    rho = float(np.corrcoef(z[:, i40], z[:, i40 + lag])[0, 1])
    assert abs(rho - math.exp(-1)) < 4 * (1 - math.exp(-2)) / math.sqrt(n)


def test_each_quantity_has_its_own_stream():
    """The density draws of a case are the same whether or not anything else is dispersed."""
    everything = _mars_set().physics()
    density_only = DispersionsSpec(atmosphere=_mars_set().atmosphere).physics()
    h = np.arange(0.0, 130001.0, 50.0)
    for index in (0, 5, 999):
        a, b = everything.draw(3, index, h), density_only.draw(3, index, h)
        assert np.array_equal(a.density_factors, b.density_factors)
        assert b.lift_scale == 1.0 and b.entry_gamma_offset_rad == 0.0
    assert everything.draw(3, 0, h).lift_scale != everything.draw(3, 1, h).lift_scale


def test_distributions_respect_their_bounds_and_refuse_bad_parameters():
    rng = np.random.default_rng(1)
    truncated = Distribution("truncated_normal", 1.0, 0.1, 0.95, 1.02)
    draws = np.array([truncated.sample(rng) for _ in range(2000)])
    assert draws.min() >= 0.95 and draws.max() <= 1.02
    # N(0, 1) on [-1, 2]: mean (phi(a) - phi(b)) / Z, variance 1 + (a phi(a) - b phi(b)) / Z
    # - mean^2, Z = Phi(b) - Phi(a) (Johnson, Kotz & Balakrishnan 1994, 13.10.1), by math.erf
    a, b = -1.0, 2.0
    pdf = [math.exp(-x * x / 2) / math.sqrt(2 * math.pi) for x in (a, b)]
    total = 0.5 * (math.erf(b / math.sqrt(2)) - math.erf(a / math.sqrt(2)))
    mean = (pdf[0] - pdf[1]) / total
    sd = math.sqrt(1 + (a * pdf[0] - b * pdf[1]) / total - mean * mean)
    unit = Distribution("truncated_normal", 0.0, 1.0, a, b)
    unit_draws = np.array([unit.sample(rng) for _ in range(4000)])
    assert unit_draws.min() >= a and unit_draws.max() <= b
    assert abs(unit_draws.mean() - mean) < 4 * sd / math.sqrt(4000)  # SE of a mean
    assert abs(unit_draws.std(ddof=1) - sd) < 4 * sd / math.sqrt(2 * 3999)  # normal SE of s: loose
    uniform = Distribution("uniform", low=2.0, high=3.0)
    assert all(2.0 <= uniform.sample(rng) < 3.0 for _ in range(100))
    assert Distribution("normal", 4.5, 0.0).sample(rng) == 4.5  # sigma 0: the mean, exactly
    for bad, key in (({"kind": "normal", "sigma": -1.0}, "sigma"),
                     ({"kind": "lognormal"}, "distribution"),
                     ({"kind": "uniform", "low": 1.0, "high": 1.0}, "low, high"),
                     ({"kind": "truncated_normal", "mean": 2.0, "sigma": 1.0, "low": 0.0,
                       "high": 1.0}, "mean")):
        with pytest.raises(ValueError, match=f"^{key}"):
            Distribution(**bad)


def test_navigation_error_dead_reckons_the_climb_rate_error():
    entry = np.array([3.5e6, 0.0, 0.0, 6000.0, math.radians(-10.0), 0.0])
    error = NavigationError.at_entry(entry, 100.0, 0.5, math.radians(0.01))
    # climb-rate error V cos(gamma) d_gamma + sin(gamma) dV, by hand
    climb = 6000.0 * math.cos(math.radians(-10)) * math.radians(0.01) + math.sin(
        math.radians(-10)) * 0.5
    navigated = error(200.0, entry)
    assert navigated[0] - entry[0] == pytest.approx(100.0 + 200.0 * climb, rel=1e-12)
    assert navigated[3] - entry[3] == pytest.approx(0.5, rel=1e-12)
    assert navigated[4] - entry[4] == pytest.approx(math.radians(0.01), rel=1e-9)


def test_percentiles_and_wilson_interval_by_hand():
    values = [3, 1, 4, 1, 5, 9, 2, 6, math.nan]  # the NaN (a case without the quantity) drops
    s = sample_statistics(values)
    # sorted 1 1 2 3 4 5 6 9; type 7: the order statistic at position (q / 100)(n - 1):
    # P1 at 0.07: 1; P5 at 0.35: 1; P50 at 3.5: 3.5; P95 at 6.65: 6 + 0.65 x 3 = 7.95;
    # P99 at 6.93: 6 + 0.93 x 3 = 8.79
    assert s["n"] == 8 and s["mean"] == pytest.approx(31 / 8, rel=1e-15)
    assert s["sigma"] == pytest.approx(math.sqrt(52.875 / 7), rel=1e-14)  # squared deviations
    assert [s[f"p{q}"] for q in (1, 5, 50, 95, 99)] == pytest.approx(
        [1.0, 1.0, 3.5, 7.95, 8.79], rel=1e-14)
    z = 1.959963984540054
    # closed forms: k = 0 -> (0, z^2 / (n + z^2)); k = n -> (n / (n + z^2), 1)
    assert wilson_interval(0, 10) == pytest.approx((0.0, z * z / (10 + z * z)), abs=1e-15)
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z * z), 1.0), rel=1e-14)
    # k = 6 of 8 by hand (Agresti & Coull 1998 eq. 2): centre (6 + z^2/2) / (8 + z^2),
    # half-width z sqrt(8) / (8 + z^2) sqrt(0.75 x 0.25 + z^2 / 32)
    centre = (6 + z * z / 2) / (8 + z * z)
    half = z * math.sqrt(8) / (8 + z * z) * math.sqrt(0.1875 + z * z / 32)
    assert wilson_interval(6, 8) == pytest.approx((centre - half, centre + half), rel=1e-13)


# ------------------------------------------------------------------------------ the study
@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("monte_carlo")


@pytest.fixture(scope="module")
def refined(work):
    """The min-heating vehicle (soln3) refined once for the module (the quick profile)."""
    result = run_cli("run", "+study=mars_refinement", "study.vehicles=[soln3]",
                     "study.node_doubling_check=false", *QUICK,
                     f"run.cache_dir={work / 'cache'}", "hydra.run.dir=refined", cwd=work,
                     timeout=900)
    assert result.returncode == 0, result.stderr
    return work / "refined"


def _args(work: Path, refined: Path, name: str, *overrides: str) -> list[str]:
    return ["run", "+study=mars_monte_carlo", f"study.refinement_run={refined}",
            f"study.cases={CASES}", *QUICK, f"run.cache_dir={work / 'cache'}",
            f"hydra.run.dir={name}", *overrides]


def monte_carlo(work: Path, refined: Path, name: str, *overrides: str) -> dict[str, pd.DataFrame]:
    result = run_cli(*_args(work, refined, name, *overrides), cwd=work, timeout=900)
    assert result.returncode == 0, result.stderr
    return tables(work / name)


def tables(run: Path) -> dict[str, pd.DataFrame]:
    return {name: pd.read_parquet(run / f"{name}.parquet") for name in TABLES}


def assert_same(tables_a: dict[str, pd.DataFrame], tables_b: dict[str, pd.DataFrame],
                what: str) -> None:
    for name in TABLES:
        pd.testing.assert_frame_equal(tables_a[name], tables_b[name], check_exact=True,
                                      obj=f"{what}/{name}")


@pytest.fixture(scope="module")
def reference(work, refined):
    """The Mars dispersion set, tracking, executor=local in the run's process."""
    return monte_carlo(work, refined, "local1", "run.workers=1")


@pytest.mark.slow
def test_the_reference_run_has_every_case_once_and_its_statistics(reference):
    cases, statistics = reference["cases"], reference["statistics"]
    assert cases["case"].tolist() == list(range(CASES))
    assert set(cases["outcome"]) <= {"exited", "heating_exceeded", "captured", "impact",
                                     "invalid_command", "failed"}
    by = statistics.set_index("quantity")
    for quantity in ("v_s_plus_m_s", "peak_q_w_cm2", "min_altitude_m"):
        values = np.sort(cases[quantity].dropna().to_numpy())
        # P50 and P95 by hand: type 7, position q (n - 1)
        for q in (50, 95):
            position = q / 100 * (values.size - 1)
            low = int(math.floor(position))
            expected = values[low] + (position - low) * (values[min(low + 1, values.size - 1)]
                                                         - values[low])
            assert by.loc[quantity, f"p{q}"] == pytest.approx(expected, rel=1e-14)
        assert by.loc[quantity, "n"] == values.size
    successes = int((cases["outcome"] == "exited").sum())
    assert by.loc["success_rate", "count"] == successes
    assert (by.loc["success_rate", "wilson_low"], by.loc["success_rate", "wilson_high"]) == \
        wilson_interval(successes, CASES)
    counts = {q[len("outcome_"):]: c for q, c in by["count"].items() if q.startswith("outcome_")}
    assert counts == cases["outcome"].value_counts().to_dict()
    # the cases fly the dispersed truth: the density spread at the equilibrium altitude is
    # sigma(h_eq) of the set (10-12 % near 60 km... here ~26 km: ~6.5 %), loosely (32 cases)
    h_eq = float(cases["equilibrium_altitude_m"].iloc[0])
    atmosphere = _mars_set().atmosphere
    assert atmosphere is not None
    sigma_eq = float(np.interp(h_eq, atmosphere.sigma_altitude_m, atmosphere.sigma))
    spread = float(np.std(cases["density_factor_at_equilibrium"], ddof=1))
    assert abs(spread - sigma_eq) < 4 * sigma_eq / math.sqrt(2 * (CASES - 1))
    assert cases["v_s_plus_m_s"].std() > 10.0  # the dispersions move the outcome


@pytest.mark.slow
def test_the_rows_hold_the_draws_of_seed_and_case(reference):
    """Each row's draws recomputed here from the configured set and (seed 0, case)."""
    dispersions = _mars_set().physics()
    cases = reference["cases"]
    h = np.arange(0.0, 150001.0, 50.0)
    for _, row in cases.iloc[[0, 7, CASES - 1]].iterrows():
        draw = dispersions.draw(0, int(row["case"]), h)
        assert row["draw_lift_scale"] == draw.lift_scale
        assert row["draw_v_inf_m_s"] == draw.v_inf_offset_m_s
        assert row["draw_entry_gamma_deg"] == math.degrees(draw.entry_gamma_offset_rad)
        assert row["cl_scale"] == draw.lift_scale  # the flight study's cl_scale is 1
        assert draw.density_factors is not None
        assert row["density_factor_at_equilibrium"] == pytest.approx(
            float(np.interp(row["equilibrium_altitude_m"], h, draw.density_factors)), rel=1e-12)


@pytest.mark.slow
def test_rows_are_bit_identical_with_2_local_workers_and_a_dask_local_cluster(work, refined,
                                                                              reference):
    assert_same(monte_carlo(work, refined, "local2", "run.workers=2"), reference, "local2")
    assert_same(monte_carlo(work, refined, "dask_local", "executor=dask", "run.workers=2"),
                reference, "dask_local")


REFINEMENT_TABLES = ("refinement", "trajectory")


def _refinement_tables(run: Path) -> dict[str, pd.DataFrame]:
    """A refinement run's tables without the solver's own clock (wall_time_s)."""
    refinement = pd.read_parquet(run / "refinement.parquet").drop(columns="wall_time_s")
    return {"refinement": refinement, "trajectory": pd.read_parquet(run / "trajectory.parquet")}


@pytest.mark.slow
def test_the_refinement_vehicles_run_on_the_executor_with_the_same_rows(work, refined):
    """Issue 24 item 3: the refinement's vehicles go through executor= (a vehicle an item).
    Two vehicles on 2 local workers and on a dask LocalCluster of 2 workers: the same rows,
    in the vehicles' order, and soln3's row and trajectory bit-identical to the module's
    one-vehicle refinement in the run's own process."""
    one = _refinement_tables(refined)
    runs = {}
    for name, overrides in (("refined_local2", ("run.workers=2",)),
                            ("refined_dask", ("executor=dask", "run.workers=2"))):
        result = run_cli("run", "+study=mars_refinement", "study.vehicles=[soln1,soln3]",
                         "study.node_doubling_check=false", *QUICK,
                         f"run.cache_dir={work / 'cache'}", f"hydra.run.dir={name}",
                         *overrides, cwd=work, timeout=900)
        assert result.returncode == 0, result.stderr
        executor = "dask" if "executor=dask" in overrides else "local"
        log = (work / name / "aga_studio.log").read_text()
        assert "refined 2 vehicles in" in log and f"on {executor} with 2 workers" in log
        runs[name] = _refinement_tables(work / name)
        rows = runs[name]["refinement"]
        assert rows["vehicle"].tolist() == ["soln1", "soln3"]
        for table in REFINEMENT_TABLES:
            soln3 = runs[name][table]
            soln3 = soln3[soln3["vehicle"] == "soln3"].reset_index(drop=True)
            pd.testing.assert_frame_equal(soln3, one[table], check_exact=True,
                                          obj=f"{name}/{table}")
    for table in REFINEMENT_TABLES:
        pd.testing.assert_frame_equal(runs["refined_local2"][table], runs["refined_dask"][table],
                                      check_exact=True, obj=table)


def _wait_for_cases(journal: Path, process: subprocess.Popen, cases: int,
                    timeout_s: float = 600) -> None:
    """Until the run's journal holds `cases` finished cases."""
    deadline = time.monotonic() + timeout_s

    def finished() -> int:
        return journal.read_bytes().count(b"\n") if journal.exists() else 0

    while finished() < cases and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert finished() >= cases, f"the run journaled {finished()} cases"


def _popen(work: Path, args: list[str]) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    return subprocess.Popen([sys.executable, "-m", "aga_studio", *args], cwd=work, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_a_real_dask_cluster_gives_the_same_rows_even_with_a_worker_killed(
        work, refined, reference, dask_cluster):  # noqa: F811
    """A `dask scheduler` with two `dask worker` processes, one of them killed mid-run: every
    case once, the same rows as the local reference (a run without the kill proves nothing
    more, and was dropped: it cost a Monte Carlo run on the cluster)."""
    from distributed import Client

    with Client(dask_cluster, timeout=30) as client:
        pids = client.run(os.getpid)  # the worker processes (each under its nanny)
    assert len(pids) == 2
    run = _popen(work, _args(work, refined, "dask_killed", "executor=dask",
                             f"executor.address={dask_cluster}", "run.workers=2"))
    _wait_for_cases(work / "dask_killed" / "monte_carlo_state" / "cases.jsonl", run, 3)
    os.kill(next(iter(pids.values())), signal.SIGKILL)  # mid-run: cases are in flight
    _, stderr = run.communicate(timeout=600)
    assert run.returncode == 0, stderr
    killed = tables(work / "dask_killed")
    assert killed["cases"]["case"].tolist() == list(range(CASES))  # none lost, none twice
    assert_same(killed, reference, "dask_killed")


def _children(pid: int) -> list[int]:
    children = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                children.append(int(entry.name))
    return children


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
def test_a_killed_run_leaves_no_orphans_and_resumes_to_the_same_tables(work, refined,
                                                                       reference):
    args = _args(work, refined, "killed", "run.workers=2")
    run = _popen(work, args)
    journal = work / "killed" / "monte_carlo_state" / "cases.jsonl"
    _wait_for_cases(journal, run, 3)
    workers = _children(run.pid)
    run.send_signal(signal.SIGKILL)
    run.wait()
    assert workers, "the run had no worker processes"
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in workers), "orphan workers outlived the killed run"
    assert not (work / "killed" / "cases.parquet").exists(), "killed after it finished"
    # case granularity: every case finished before the kill is kept (a line cut short by the
    # kill is not a case), and the resumed run flies only the others
    done = journal.read_bytes().count(b"\n")
    assert 3 <= done < CASES
    resumed = run_cli(*args, "run.resume=true", cwd=work, timeout=900)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resuming: {done} of {CASES} cases done" in resumed.stdout  # the log
    assert f"flew {CASES - done} cases in" in resumed.stdout
    assert_same(tables(work / "killed"), reference, "resumed")


@pytest.mark.slow
def test_with_every_dispersion_off_every_case_is_the_nominal_flight(work, refined):
    flight = run_cli("run", "+study=mars_flight", f"study.refinement_run={refined}", *QUICK,
                     f"run.cache_dir={work / 'cache'}", "hydra.run.dir=flight", cwd=work,
                     timeout=900)
    assert flight.returncode == 0, flight.stderr
    nominal = pd.read_parquet(work / "flight" / "flight_summary.parquet")
    off = run_cli(*_args(work, refined, "off", "dispersions@study.dispersions=none",
                         "study.cases=8"), cwd=work, timeout=900)
    assert off.returncode == 0, off.stderr
    cases = pd.read_parquet(work / "off" / "cases.parquet")
    shared = [c for c in nominal.columns if c in cases.columns]
    assert {"v_s_plus_m_s", "peak_q_w_cm2", "heat_load_j_m2", "min_altitude_m"} <= set(shared)
    for column in shared:
        expected = pd.Series([nominal[column].iloc[0]] * len(cases), name=column)
        pd.testing.assert_series_equal(cases[column], expected, check_exact=True,
                                       check_dtype=False)
    fan = pd.read_parquet(work / "off" / "fan.parquet")
    first = fan[fan.case == 0].drop(columns="case").reset_index(drop=True)
    pd.testing.assert_frame_equal(first, fan[fan.case == -1].drop(columns="case")
                                  .reset_index(drop=True), check_exact=True)


BAD_INPUT = [
    ("study.dispersions.entry.v_inf_m_s.sigma=-1",
     "study.dispersions.entry.v_inf_m_s.sigma: Input should be greater than or equal to 0"),
    ("study.dispersions.vehicle.mass_scale.distribution=lognormal",
     "study.dispersions.vehicle.mass_scale.distribution: Input should be 'normal', "
     "'truncated_normal' or 'uniform', found 'lognormal'"),
    ("study.cases=0", "study.cases: Input should be greater than 0, found 0"),
    ("seed=1.5", "seed: Input should be a valid integer"),
]


@pytest.mark.parametrize(("override", "line"), BAD_INPUT)
def test_bad_input_is_refused_naming_the_key(override, line):
    """Refused when the configuration is composed, before any model is built (no refinement
    run needed: the path is not read); the CLI's line is this message (the test below)."""
    with pytest.raises(UserInputError) as refused:
        compose("mars_monte_carlo", [override, *QUICK])
    assert str(refused.value).startswith(line)


@pytest.mark.slow  # one CLI run: its own start
def test_bad_input_is_one_line_exit_2_through_the_cli(work):
    override, line = BAD_INPUT[0]
    result = run_cli("run", "+study=mars_monte_carlo", override, *QUICK,
                     f"run.cache_dir={work / 'cache'}", "hydra.run.dir=bad", cwd=work)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines()[-1].startswith(f"aga-studio: error: {line}")
    assert "Traceback" not in result.stderr


def _free_port() -> int:
    import socket

    with socket.socket() as free:  # a loopback port nobody listens on
        free.bind(("127.0.0.1", 0))
        return int(free.getsockname()[1])


@pytest.mark.slow  # >= 3 s: the connect timeout itself
def test_an_unreachable_scheduler_says_so_within_its_timeout():
    """The pool the study opens (DaskExecutor.open), timed here from the ask to the error with
    a 1 s connect timeout (the default, 10 s, is the same code: waiting it out here cost 10 s
    of the suite), and the CLI's own start and exit are not the scheduler's time: the CLI test
    below checks the line."""
    import distributed  # noqa: F401 (imported before the clock starts, as a run has by then)

    from aga_studio.builtin.executors import DaskExecutor, DaskExecutorParams
    from aga_studio.contracts import PoolOptions
    from aga_studio.errors import UserInputError

    assert DaskExecutorParams().connect_timeout_s == 10.0  # the documented default
    port = _free_port()
    executor = DaskExecutor(DaskExecutorParams(address=f"tcp://127.0.0.1:{port}",
                                               connect_timeout_s=1.0))
    started = time.monotonic()
    with pytest.raises(UserInputError, match=r"^executor.address: no Dask scheduler answered "
                       rf"at 'tcp://127.0.0.1:{port}' within 1 s"):
        executor.open(None, PoolOptions(2))
    assert time.monotonic() - started < 1 + 2  # the timeout, and the client's own teardown


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_line_exit_2(work, refined):
    port = _free_port()
    # the 10 s default is timed above: a shorter timeout here, the same line
    result = run_cli(*_args(work, refined, "unreachable", "executor=dask",
                            f"executor.address=tcp://127.0.0.1:{port}",
                            "executor.connect_timeout_s=2"), cwd=work, timeout=900)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines()[-1].startswith(
        "aga-studio: error: executor.address: no Dask scheduler answered at "
        f"'tcp://127.0.0.1:{port}' within 2 s"), result.stderr
    assert "Traceback" not in result.stderr
