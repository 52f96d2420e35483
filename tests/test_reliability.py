"""Fault injection through the real CLI: killed parents, concurrent runs, bad values, broken
environments (read-only and full disks), corrupted caches, tampered results, broken mesh files.

Every test runs `python -m aga_studio` in a subprocess on real files; faults are real signals,
real file-size limits, real read-only mounts or permissions, real concurrent processes.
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

from conftest import REPO, run_cli

REDUCED_PARETO = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
                  "study.alpha_deg=[0,3,6,10,16,30]", "run.progress=false",
                  "optimizer.particles=12", "optimizer.archive_size=30"]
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
    leftover = [pid for pid in workers if _alive(pid)]
    assert not leftover, f"workers {leftover} outlived their parent"
