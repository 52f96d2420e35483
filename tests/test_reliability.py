"""Fault injection through the real CLI: killed parents, concurrent runs, bad values, broken
environments (read-only and full disks), corrupted caches, tampered results, broken mesh files.

Every fault is injected into `python -m aga_studio` in a subprocess on real files: real signals,
real file-size limits, real read-only mounts or permissions, real concurrent processes. What only
sets a test up (the runs that `check` then judges, the waverider's mesh files) runs in this process
(conftest.run_study), and so do the refusals made before Hydra starts and the `check` and
`results` commands (conftest.cli_in_process: the CLI's own main, the same line and status).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import cli_in_process, run_cli, run_study

REDUCED_PARETO = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
                  "study.alpha_deg=[0,3,6,10,16,30]", "run.progress=false",
                  "optimizer=mopso", "optimizer.particles=12", "optimizer.archive_size=30",
                  "study.polish_evaluations=60"]
GRAVITY_ASSIST = ["+study=mars_gravity_assist"]


def _env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}


def _popen(*args: str, cwd: Path, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "aga_studio", *args], cwd=cwd, env=_env(),
                            **kwargs)


def _children(pid: int) -> list[int]:
    """Pids whose parent is `pid` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            found.append(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("cache")


# ------------------------------------------------------------------------------ 11.2 workers
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads process parents from /proc")
def test_workers_exit_when_the_parent_is_killed(workdir, cache):
    victim = _popen("run", *REDUCED_PARETO, "study.iterations=200", "run.workers=2",
                    f"run.cache_dir={cache}", "hydra.run.dir=run", cwd=workdir,
                    stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    workers: list[int] = []
    while time.monotonic() < deadline and victim.poll() is None and len(workers) < 2:
        time.sleep(0.2)
        workers = _children(victim.pid)
    assert victim.poll() is None and len(workers) >= 2, "no worker processes appeared"
    time.sleep(1.0)  # well into the evaluation
    victim.send_signal(signal.SIGKILL)
    started = time.monotonic()
    # the caller's pipes reach EOF only when every process holding them has exited
    victim.communicate(timeout=20)
    waited = time.monotonic() - started
    assert waited < 20
    # a dying process closes its files before it becomes a zombie: on a loaded machine the pipes
    # can reach EOF a moment before the last worker's exit completes
    deadline = time.monotonic() + 5.0
    leftover = [pid for pid in workers if _alive(pid)]
    while leftover and time.monotonic() < deadline:
        time.sleep(0.1)
        leftover = [pid for pid in leftover if _alive(pid)]
    assert not leftover, f"workers {leftover} outlived their parent"


@pytest.mark.slow
def test_ctrl_c_ends_the_run_in_one_line_with_exit_130_and_it_resumes_to_the_same_front(
        workdir, cache):
    """Ctrl-C reaches the terminal's whole process group (here: the run's own session): the
    workers ignore it, the run ends them, marks itself failed and says how to resume; the
    resumed run ends with the uninterrupted run's tables, bit for bit."""
    from aga_studio.optim.state import load_state

    # 60 iterations, interrupted after the second: the rest (~2 s of swarm on an idle machine,
    # then the polish and the tables) leaves the signal time to land while the run works (with
    # 6, and then with 20, it finished first on a loaded machine, whose scheduler starved this
    # process's polling of the checkpoint)
    args = [*REDUCED_PARETO, "study.iterations=60", "run.workers=2", f"run.cache_dir={cache}"]
    whole = run_cli("run", *args, "hydra.run.dir=whole", cwd=workdir)
    assert whole.returncode == 0, whole.stderr
    # the run as a terminal's foreground job: SIGINT at its default disposition. A suite started
    # in the background by a shell without job control (`cmd &` in a script) inherits SIGINT
    # ignored, and Python keeps an ignored SIGINT ignored: the run then rightly goes on
    # (measured: exit 0, twice, on clean clones started that way)
    victim = _popen("run", *args, "hydra.run.dir=run", cwd=workdir, stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE, text=True, start_new_session=True,
                    preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    checkpoint = workdir / "run" / "optimizer_state" / "checkpoint.npz"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and victim.poll() is None:
        try:
            if int(load_state(checkpoint)["iteration"]) >= 2:
                break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    assert victim.poll() is None, "the run finished before it could be interrupted"
    workers = _children(victim.pid)
    os.killpg(victim.pid, signal.SIGINT)
    _, stderr = victim.communicate(timeout=60)
    assert victim.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    assert "Traceback" not in stderr
    assert lines[-1].startswith("aga-studio: interrupted; continue with run.resume=true "
                                f"hydra.run.dir={workdir / 'run'}"), stderr
    provenance = json.loads((workdir / "run" / "provenance.json").read_text())
    assert provenance["status"] == "failed" and provenance["reason"] == "interrupted (Ctrl-C)"
    assert not [pid for pid in workers if _alive(pid)]
    resumed = run_cli("run", *args, "run.resume=true", "hydra.run.dir=run", cwd=workdir)
    assert resumed.returncode == 0, resumed.stderr
    for table in ("pareto", "history", "selected"):
        pd.testing.assert_frame_equal(pd.read_parquet(workdir / "run" / f"{table}.parquet"),
                                      pd.read_parquet(workdir / "whole" / f"{table}.parquet"),
                                      check_exact=True)


# ------------------------------------------------------------- disk full, failed runs (10.5)
def no_bytecode_env() -> dict[str, str]:
    """The environment of a child under a file-size limit: it must not write bytecode. Python's
    .pyc writer does not check for a short write, which RLIMIT_FSIZE causes: it would leave a
    truncated .pyc of the package in place ("EOFError: marshal data too short" for every later
    interpreter that imports that module)."""
    return {**_env(), "PYTHONDONTWRITEBYTECODE": "1"}


def _file_size_limit(limit_bytes: int):
    def apply() -> None:  # in the child: writes past the limit fail with EFBIG (Python ignores
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))  # SIGXFSZ)
    return apply


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_full_disk_is_one_line_and_the_run_says_failed_then_reruns_cleanly(workdir):
    # 8 kB: Hydra's files and provenance.json (~3 kB) fit, the 12 kB flyby table does not
    full = subprocess.run([sys.executable, "-m", "aga_studio", "run", *GRAVITY_ASSIST,
                           "hydra.run.dir=run"], cwd=workdir, env=no_bytecode_env(),
                          capture_output=True, text=True, timeout=120,
                          preexec_fn=_file_size_limit(8192))
    assert full.returncode == 1, full.stderr
    error_lines = [line for line in full.stderr.splitlines() if "aga-studio" in line]
    assert len(error_lines) == 1 and "Traceback" not in full.stderr, full.stderr
    assert "File too large" in error_lines[0] and "flyby.parquet" in error_lines[0]
    provenance = json.loads((workdir / "run" / "provenance.json").read_text())
    assert provenance["status"] == "failed"
    assert "File too large" in provenance["reason"]
    assert "Traceback" in Path(provenance["log"]).read_text()  # the traceback is in the log
    assert not list((workdir / "run").glob("*.tmp")) and not list((workdir / "run").glob(".*tmp"))

    check = cli_in_process("check", "run", cwd=workdir)
    assert check.returncode == 1
    assert "failed: " in check.stdout and "File too large" in check.stdout

    again = run_cli("run", *GRAVITY_ASSIST, "hydra.run.dir=run", cwd=workdir)
    assert again.returncode == 0, again.stderr
    assert json.loads((workdir / "run" / "provenance.json").read_text())["status"] == "complete"
    assert cli_in_process("check", "run", cwd=workdir).returncode == 0


# ---------------------------------------------------------------------- 11.4 run-dir lock
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_second_run_into_a_locked_directory_is_refused_naming_the_holder(workdir, cache):
    first = _popen("run", *REDUCED_PARETO, "study.iterations=200", f"run.cache_dir={cache}",
                   "hydra.run.dir=shared", cwd=workdir, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    try:
        lock = workdir / "shared" / ".aga_studio.lock"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (lock.is_file() and lock.stat().st_size):
            time.sleep(0.05)
        second = cli_in_process("run", *GRAVITY_ASSIST, "hydra.run.dir=shared", cwd=workdir)
        assert first.poll() is None, "the first run ended before the second started"
    finally:
        first.kill()
        first.wait()
    assert second.returncode == 2
    assert len(second.stderr.strip().splitlines()) == 1, second.stderr
    assert "another run is using this directory" in second.stderr
    assert f"pid {first.pid}" in second.stderr
    assert not (workdir / "shared" / "flyby.parquet").exists()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_the_lock_of_a_killed_holder_is_not_stale(workdir):
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\n"
                               "from aga_studio.rundir import RunDirLock\n"
                               "RunDirLock(sys.argv[1]).acquire(); print('held', flush=True)\n"
                               "time.sleep(120)", str(workdir / "run")],
                              stdout=subprocess.PIPE, text=True, env=_env())
    assert holder.stdout.readline().strip() == "held"
    refused = cli_in_process("run", *GRAVITY_ASSIST, "hydra.run.dir=run", cwd=workdir)
    assert refused.returncode == 2 and f"pid {holder.pid}" in refused.stderr
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    after = run_cli("run", *GRAVITY_ASSIST, "hydra.run.dir=run", cwd=workdir)
    assert after.returncode == 0, after.stderr


# ----------------------------------------------------------------------- 11.3 check
@pytest.fixture(scope="module")
def ga_runs(tmp_path_factory) -> Path:
    """Two gravity-assist runs of different configurations."""
    root = tmp_path_factory.mktemp("ga")
    for name, extra in (("a", []), ("b", ["study.v_inf_minus_m_s=9000"])):
        run_study("mars_gravity_assist", *extra, run_dir=root / name)
    return root


def _copy_run(source: Path, target: Path) -> Path:
    target.mkdir()
    for path in source.iterdir():
        if path.is_file():
            (target / path.name).write_bytes(path.read_bytes())
    return target


def _check(run: Path) -> subprocess.CompletedProcess:
    result = cli_in_process("check", str(run), cwd=run.parent)
    assert "Traceback" not in result.stderr, result.stderr
    return result


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_check_passes_an_untouched_run(ga_runs, tmp_path):
    result = _check(_copy_run(ga_runs / "a", tmp_path / "copy"))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "4 passed, 0 failed" in result.stdout


@pytest.mark.slow  # >= 3 s measured (fast tier, this 2-core machine, 2026-12-21)
@pytest.mark.parametrize("tamper", ["edit", "truncate", "delete", "foreign", "garbage"])
def test_check_fails_a_tampered_table(ga_runs, tmp_path, tamper):
    run = _copy_run(ga_runs / "a", tmp_path / "run")
    table = run / "flyby.parquet"
    if tamper == "edit":  # a valid Parquet file with the run's provenance, one value changed
        from aga_studio.store import table_provenance, write_table
        frame = pd.read_parquet(table)
        frame["v_s_plus_m_s"] += 1.0  # still inside Table 3's +-10 m/s
        write_table(table, frame, table_provenance(table))
    elif tamper == "truncate":
        table.write_bytes(table.read_bytes()[:500])
    elif tamper == "delete":
        table.unlink()
    elif tamper == "foreign":
        table.write_bytes((ga_runs / "b" / "flyby.parquet").read_bytes())
    else:
        table.write_bytes(b"not parquet")
    result = _check(run)
    assert result.returncode == 1, result.stdout
    assert "flyby.parquet" in result.stdout and "FAIL" in result.stdout


def test_check_takes_references_from_the_installed_study_not_from_provenance(ga_runs, tmp_path):
    run = _copy_run(ga_runs / "a", tmp_path / "run")
    from aga_studio.store import file_sha256, table_provenance, write_table
    frame = pd.read_parquet(run / "flyby.parquet")
    frame["v_s_plus_m_s"] = 25454.0 + 50.0  # far outside Table 3's +-10 m/s
    write_table(run / "flyby.parquet", frame, table_provenance(run / "flyby.parquet"))
    provenance = json.loads((run / "provenance.json").read_text())
    provenance["table_sha256"]["flyby"] = file_sha256(run / "flyby.parquet")  # a forger's hash
    for ref in provenance["config"]["references"]:
        ref["abs_tol"] = 1e9  # loosened tolerances in the run's own provenance
    (run / "provenance.json").write_text(json.dumps(provenance))
    result = _check(run)
    assert result.returncode == 1, result.stdout
    # V_s+ fails against the installed study's +-10 m/s; the table fails too: provenance.json's
    # configuration is not the one the table was written with
    assert "±10 " in result.stdout and "3 passed, 2 failed" in result.stdout
    assert "provenance.json differs from the provenance the table was written with (config)" \
        in " ".join(result.stdout.split())  # the reason of a failure is wrapped at 100


def test_check_says_a_killed_run_never_finished(ga_runs, tmp_path):
    run = _copy_run(ga_runs / "a", tmp_path / "run")
    provenance = json.loads((run / "provenance.json").read_text())
    (run / "provenance.json").write_text(json.dumps({**provenance, "status": "running"}))
    result = _check(run)
    assert result.returncode == 1 and "killed or crashed" in result.stdout


# -------------------------------------------------------------------- 11.10 leftovers
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_resume_removes_the_temporaries_a_killed_run_left(workdir):
    run = workdir / "run"
    run_study("mars_gravity_assist", run_dir=run)  # the run a kill interrupts, set up here
    provenance = json.loads((run / "provenance.json").read_text())
    (run / "provenance.json").write_text(json.dumps({**provenance, "status": "running"}))
    leftovers = [run / ".flyby.parquet.12345.abcd1234.tmp",
                 run / "optimizer_state" / ".checkpoint.npz.x1y2z3.tmp"]
    users_file = run / "notes.tmp"  # not a temporary of aga-studio's: kept
    users_file.write_text("mine")
    for path in leftovers:
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(b"half a file")
    again = run_cli("run", *GRAVITY_ASSIST, "hydra.run.dir=run", cwd=workdir)
    assert again.returncode == 0, again.stderr
    assert not any(path.exists() for path in leftovers)
    assert users_file.read_text() == "mine"


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_refused_sweep_writes_nothing(workdir):
    first = run_cli("run", "-m", *GRAVITY_ASSIST, "study.v_inf_minus_m_s=9000,9500",
                    "hydra.sweep.dir=sweep", cwd=workdir)
    assert first.returncode == 0, first.stderr
    before = {p: p.read_bytes() for p in (workdir / "sweep").rglob("*") if p.is_file()}
    refused = cli_in_process("run", "-m", *GRAVITY_ASSIST, "study.v_inf_minus_m_s=8000,8500",
                             "hydra.sweep.dir=sweep", cwd=workdir)
    assert refused.returncode == 2
    assert "holds results of another configuration" in refused.stderr
    after = {p: p.read_bytes() for p in (workdir / "sweep").rglob("*") if p.is_file()}
    assert after == before  # multirun.yaml included


# ------------------------------------------------------------------ 11.5 values at validation
@pytest.mark.parametrize("study, override, key", [
    (GRAVITY_ASSIST, "study.v_inf_minus_m_s=inf", "study.v_inf_minus_m_s"),
    (GRAVITY_ASSIST, "planet.mu_m3_s2=inf", "planet.mu_m3_s2"),
    (GRAVITY_ASSIST, "planet.radius_m=inf", "planet.radius_m"),
    (GRAVITY_ASSIST, "planet.radius_m=2e9", "planet.radius_m"),
    (GRAVITY_ASSIST, "study.v_inf_minus_m_s=nan", "study.v_inf_minus_m_s"),
    (GRAVITY_ASSIST, "study.v_inf_minus_m_s=true", "study.v_inf_minus_m_s"),
    (GRAVITY_ASSIST, "study.v_inf_minus_m_s=4e8", "study.v_inf_minus_m_s"),
    (GRAVITY_ASSIST, "study.periapsis_altitude_m=-4e6", "study.periapsis_altitude_m"),
    (GRAVITY_ASSIST, "seed=true", "seed"),
    (["+study=aero_polar"], "study.v_inf_m_s=inf", "study.v_inf_m_s"),
    (["+study=gas_tables"], "study.speed_m_s=1e9", "study.speed_m_s"),
    (["+study=mars_pareto"], "study.bounds.width_m=[4,inf]", "study.bounds.width_m"),
    (["+study=mars_pareto"], "study.bounds.width_m=[true,10]", "study.bounds"),
    (["+study=mars_pareto"], "study.hypervolume_reference.q_stag_w_cm2=nan",
     "study.hypervolume_reference.q_stag_w_cm2"),
])
def test_non_finite_bool_and_absurd_values_are_refused_at_validation(workdir, study, override,
                                                                      key):
    result = cli_in_process("run", *study, override, "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], result.stderr
    assert not (workdir / "run").exists()


# --------------------------------------------------------------- 11.6 environment faults
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_run_dir_that_is_a_file_or_under_a_file_is_one_line(workdir):
    (workdir / "taken").write_text("a file")
    for run_dir in ("taken", "taken/below"):
        result = cli_in_process("run", *GRAVITY_ASSIST, f"hydra.run.dir={run_dir}",
                                cwd=workdir)
        assert result.returncode == 2, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "taken" in result.stderr and "is a file" in result.stderr
    assert (workdir / "taken").read_text() == "a file"


@pytest.fixture
def read_only_dir(tmp_path):
    """A directory nobody can write to: chmod for a normal user; a read-only tmpfs for root
    (who ignores permissions)."""
    path = tmp_path / "read_only"
    path.mkdir()
    if os.geteuid() != 0:
        path.chmod(0o555)
        yield path
        path.chmod(0o755)
        return
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(path)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("root without mount: cannot make a read-only directory")
    yield path
    subprocess.run(["umount", str(path)], check=False)


def test_a_read_only_run_dir_is_one_line(workdir, read_only_dir):
    result = cli_in_process("run", *GRAVITY_ASSIST, f"hydra.run.dir={read_only_dir / 'run'}",
                            cwd=workdir)
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert str(read_only_dir) in result.stderr and "not writable" in result.stderr


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("kind", ["file", "read_only"])
def test_an_unusable_cache_dir_computes_without_saving_with_one_warning(workdir, kind,
                                                                        read_only_dir):
    if kind == "file":
        cache_dir = workdir / "cache_file"
        cache_dir.write_text("a file")
    else:
        cache_dir = read_only_dir / "cache"
    result = run_cli("run", "+study=gas_tables", "study.speed_m_s=5000",
                     f"run.cache_dir={cache_dir}",
                     "run.progress=false", "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 0, result.stderr
    output = result.stdout + result.stderr  # Hydra's console log handler writes to stdout
    warnings = [line for line in output.splitlines() if "WARNING" in line]
    assert len(warnings) == 1 and "computing without saving" in warnings[0], output
    assert "Traceback" not in result.stderr


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_cea_non_convergence_is_one_line_and_marks_the_run_failed(workdir):
    result = run_cli("run", "+study=gas_tables", "study.speed_m_s=1e6", "run.progress=false",
                     "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 1, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("aga-studio")]
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert "did not converge" in lines[0] and "u1 = 1e+06 m/s" in lines[0]
    provenance = json.loads((workdir / "run" / "provenance.json").read_text())
    assert provenance["status"] == "failed" and "did not converge" in provenance["reason"]


# ------------------------------------------------------------- 11.9 results of a sweep
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_results_leaves_out_failed_jobs_and_says_which_jobs_it_holds(workdir):
    sweep = run_cli("run", "-m", "+study=gas_tables", "study.speed_m_s=5000,1e6",
                    "run.progress=false", "hydra.sweep.dir=sweep", cwd=workdir)
    assert sweep.returncode == 1  # job 1: CEA does not converge at 1000 km/s
    gathered = cli_in_process("results", "sweep", "normal_shock", "--out", "all.parquet",
                              cwd=workdir)
    assert gathered.returncode == 0, gathered.stderr
    assert "gathered jobs: 0" in gathered.stderr
    assert "left out job 1: failed: " in gathered.stderr and "converge" in gathered.stderr
    table = pd.read_parquet(workdir / "all.parquet")
    assert set(table.job) == {"0"} and set(table.status) == {"complete"}
    from aga_studio.store import table_provenance
    assert table_provenance(workdir / "all.parquet")["jobs"] == ["0"]

    with_incomplete = cli_in_process("results", "sweep", "normal_shock",
                                     "--include-incomplete", cwd=workdir)
    assert with_incomplete.returncode == 0  # job 1 failed before writing any table
    assert "left out job 1: failed, no normal_shock.parquet" in with_incomplete.stderr


# ------------------------------------------------------------------------ 11.8 mesh files
@pytest.fixture(scope="module")
def shape_files(tmp_path_factory) -> Path:
    """A waverider's shape.stl (binary), shape_ascii.stl and shape.wgs from the study."""
    work = tmp_path_factory.mktemp("shape")
    run_study("waverider_shape", "study.mesh_formats=[lawgs,stl,stl_ascii]", run_dir=work / "run")
    return work / "run"


def _ascii_facets(text: str) -> tuple[list[str], list[list[str]]]:
    """An ASCII STL as (header and footer lines, each facet's 7 lines)."""
    lines = text.splitlines()
    body = lines[1:-1]
    return [lines[0], lines[-1]], [body[i:i + 7] for i in range(0, len(body), 7)]


def _mesh_run(workdir: Path, path: Path) -> subprocess.CompletedProcess:
    return cli_in_process("run", "+study=waverider_shape", "geometry=mesh_file",
                   f"geometry.path={path}", "hydra.run.dir=run", cwd=workdir)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("defect, message", [
    ("removed", "not closed"),
    ("flipped", "ordered against its neighbour"),
    ("degenerate", "degenerate facet"),
    ("nan", "non-finite"),
])
def test_broken_ascii_stl_bodies_are_refused_naming_the_line(shape_files, workdir, defect,
                                                             message):
    (head, tail), facets = _ascii_facets((shape_files / "shape_ascii.stl").read_text())
    k = 100  # the facet that is broken; its 'facet normal' is on line 2 + 7 k
    facet = list(facets[k])
    if defect == "removed":
        del facets[k]
    elif defect == "flipped":
        facet[3], facet[4] = facet[4], facet[3]
        facets[k] = facet
    elif defect == "degenerate":  # third vertex on the line through the first two (not welded)
        a = np.array(facet[2].split()[1:], float)
        b = np.array(facet[3].split()[1:], float)
        facet[4] = "   vertex {:.12e} {:.12e} {:.12e}".format(*(a + 0.5 * (b - a)))
        facets[k] = facet
    else:
        facet[2] = "   vertex nan 0 0"
        facets[k] = facet
    path = workdir / "broken.stl"
    path.write_text("\n".join([head, *[line for f in facets for line in f], tail]) + "\n")
    result = _mesh_run(workdir, path)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert str(path) in lines[0] and ", line " in lines[0]
    if defect != "removed":  # the line named is the broken facet's (or its vertex's)
        number = int(lines[0].split(", line ")[1].split(":")[0])
        assert 2 + 7 * k <= number <= 2 + 7 * k + 6
    assert not (workdir / "run").exists()


@pytest.mark.slow  # >= 3 s measured (fast tier, this 2-core machine, 2026-12-21)
def test_a_binary_stl_with_facets_removed_is_refused_naming_the_record(shape_files, workdir):
    raw = (shape_files / "shape.stl").read_bytes()
    count = int(np.frombuffer(raw, "<u4", 1, 80)[0])
    records = raw[84:]
    kept = records[:50 * 10] + records[50 * 12:]  # records 11 and 12 removed
    path = workdir / "holed.stl"
    path.write_bytes(raw[:80] + np.uint32(count - 2).tobytes() + kept)
    result = _mesh_run(workdir, path)
    assert result.returncode == 2
    assert "record " in result.stderr and "not closed" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_an_open_lawgs_body_is_refused_naming_the_object(shape_files, workdir):
    lines = (shape_files / "shape.wgs").read_text().splitlines()
    # the first object's ISYML 1 -> 0: its mirror image is gone, the body is open at y = 0
    header = lines[2].split()
    header[3] = "0"
    lines[2] = " " + " ".join(header)
    path = workdir / "open.wgs"
    path.write_text("\n".join(lines) + "\n")
    result = _mesh_run(workdir, path)
    assert result.returncode == 2, result.stderr
    assert "not closed" in result.stderr and "at object" in result.stderr


def test_mesh_file_without_a_path_says_so(workdir):
    result = cli_in_process("run", "+study=waverider_shape", "geometry=mesh_file", cwd=workdir)
    assert result.returncode == 2
    assert result.stderr.strip() == ("aga-studio: error: geometry.path: required value is not "
                                     "set; add geometry.path=VALUE")


def test_a_designs_csv_that_is_not_utf8_names_file_and_line(workdir):
    path = workdir / "designs.csv"
    path.write_bytes(b"length_m,width_m\n17,5\n17,\xff\n")
    result = cli_in_process("run", "+study=mars_design", f"study.designs_csv={path}",
                            cwd=workdir)
    assert result.returncode == 2
    assert f"{path}:3: designs file is not UTF-8" in result.stderr


# ---------------------------------------------------------------------------- 11.12 STL interop
@pytest.mark.parametrize("name", ["shape.stl", "shape_ascii.stl"])
def test_numpy_stl_and_trimesh_read_the_whole_body(shape_files, name):
    import trimesh
    from stl import mesh as numpy_stl

    from aga_studio.physics.mesh_io import import_stl
    ours = import_stl(shape_files / name)
    theirs = numpy_stl.Mesh.from_file(str(shape_files / name))
    assert len(theirs.vectors) == ours.n_panels  # every facet, not the first solid's
    volume, _, _ = theirs.get_mass_properties()
    # float32 coordinates (binary) against ours: 1e-5 relative
    assert volume == pytest.approx(ours.volume_m3, rel=1e-5)
    body = trimesh.load(shape_files / name, process=True)
    assert len(body.faces) == ours.n_panels
    assert body.is_watertight and body.is_winding_consistent
    assert body.volume == pytest.approx(ours.volume_m3, rel=1e-5)


def test_binary_stl_keeps_the_regions(shape_files):
    from aga_studio.physics.mesh_io import import_lawgs, import_stl
    assert (import_stl(shape_files / "shape.stl").region_counts()
            == import_lawgs(shape_files / "shape.wgs").region_counts())


# ------------------------------------------------------------- 10.9 no hidden global state
@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_results_honour_the_callers_umask_and_import_leaves_it_alone(workdir):
    def restrictive() -> None:
        os.umask(0o027)
    result = subprocess.run([sys.executable, "-m", "aga_studio", "run", *GRAVITY_ASSIST,
                             "hydra.run.dir=run"], cwd=workdir, env=_env(), capture_output=True,
                            text=True, timeout=120, preexec_fn=restrictive)
    assert result.returncode == 0, result.stderr
    for name in ("flyby.parquet", "provenance.json"):
        assert (workdir / "run" / name).stat().st_mode & 0o777 == 0o640
    probe = subprocess.run([sys.executable, "-c", "import os; os.umask(0o027)\n"
                            "import aga_studio.runner, aga_studio.store, aga_studio.check\n"
                            "print(oct(os.umask(0)))"], capture_output=True, text=True,
                           env=_env(), check=True)
    assert probe.stdout.strip() == "0o27"


@pytest.fixture
def small_disk(tmp_path, request):
    """A 256 kB tmpfs, or as large as the test's parameter says (needs root and mount;
    skipped otherwise)."""
    size = getattr(request, "param", "256k")
    path = tmp_path / "small_disk"
    path.mkdir()
    if os.geteuid() != 0 or subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
            capture_output=True).returncode != 0:
        pytest.skip("needs root and mount for a small tmpfs")
    yield path
    subprocess.run(["umount", str(path)], check=False)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("small_disk", ["24k", "40k"], indirect=True)
def test_a_disk_full_to_the_last_byte_leaves_the_run_failed_not_running(workdir, small_disk):
    """24 kB: Hydra's files, the running provenance and the log fill the disk before the 12 kB
    flyby table; 40 kB: the table fits and the complete provenance does not. Both used to
    leave the run `running` (the failed record found no space either)."""
    result = run_cli("run", *GRAVITY_ASSIST, f"hydra.run.dir={small_disk / 'run'}",
                     cwd=workdir)
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "No space left on device" in lines[0], result.stderr
    provenance = json.loads((small_disk / "run" / "provenance.json").read_text())
    assert provenance["status"] == "failed" and "No space left" in provenance["reason"]


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_full_tmpfs_is_one_line_and_the_run_says_failed(workdir, small_disk):
    # the waverider's mesh files (about 3 MB) do not fit in 256 kB
    result = run_cli("run", "+study=waverider_shape", f"hydra.run.dir={small_disk / 'run'}",
                     cwd=workdir)
    assert result.returncode == 1, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("aga-studio")]
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert "No space left on device" in lines[0] and str(small_disk) in lines[0]
    provenance = json.loads((small_disk / "run" / "provenance.json").read_text())
    assert provenance["status"] == "failed" and "No space left" in provenance["reason"]
    assert not [p for p in (small_disk / "run").iterdir() if p.name.endswith(".tmp")]
