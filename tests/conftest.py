"""Shared helpers: run the real CLI in a subprocess, make scratch environments."""

from __future__ import annotations

import os
import site
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent


def run_cli(*args: str, cwd: Path, python: str = sys.executable,
            timeout: float = 300) -> subprocess.CompletedProcess:
    """`python -m aga_studio ARGS` in cwd; returns the finished process (text output)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    return subprocess.run([python, "-m", "aga_studio", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=env)


def run_study(study: str, *overrides: str, run_dir: Path) -> dict:
    """`aga-studio run +study=STUDY OVERRIDES` in this process, through the Python API: the
    configuration composed and validated as the CLI does (aga_studio.api.compose), then run by
    the runner's own `execute` into run_dir (the same tables, provenance and lock as a CLI run).
    Returns the provenance. For tests about what a study computes, not about the CLI: a CLI
    subprocess spends 3-5 s of CPU importing before it does anything."""
    from aga_studio.api import compose
    from aga_studio.runner import execute

    run = compose(study, list(overrides))
    run_dir.mkdir(parents=True, exist_ok=True)
    return execute(run, run_dir, [f"+study={study}", *overrides])


def cli_in_process(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """`aga-studio ARGS` through the CLI's own `main` in this process, from cwd, its stdout and
    stderr captured: for a command line that the CLI refuses before Hydra starts (a bad value, a
    file that does not load, an unusable directory) and for `check`, `results` and `report`.
    The same code prints the same line and returns the same status as the subprocess, without
    its 3-5 s of imports. A `run` that reaches Hydra fails the test: Hydra configures logging
    and global state for a process, so a run that runs goes through run_cli or run_study."""
    import contextlib
    import io
    from unittest import mock

    from aga_studio import cli, runner

    def reached_hydra() -> None:
        raise AssertionError(f"cli_in_process: `{' '.join(args)}` got past the pre-flight; "
                             "run it with run_cli or run_study")

    stdout, stderr = io.StringIO(), io.StringIO()
    previous = Path.cwd()
    os.chdir(cwd)
    try:
        with mock.patch.object(runner, "hydra_task", reached_hydra), \
                contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            try:
                status = cli.main(list(args))
            except SystemExit as exit_:  # argparse's own refusals
                status = exit_.code if isinstance(exit_.code, int) else 2
    finally:
        os.chdir(previous)
    return subprocess.CompletedProcess(["aga-studio", *args], status, stdout.getvalue(),
                                       stderr.getvalue())


def make_venv(path: Path) -> Path:
    """A scratch environment layered on the one running the tests; returns its python.

    Not `system_site_packages`: that exposes the *base* interpreter's site-packages, which is not
    this environment when the tests run in a venv. Instead a .pth file adds this environment's
    own site directories (processing their .pth files, editable installs included) after the
    scratch environment's, so what is installed there comes first."""
    venv.EnvBuilder(system_site_packages=False, with_pip=False).create(path)
    python = path / "bin" / "python"
    scratch = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()"
                              "['purelib'])"], capture_output=True, text=True, check=True)
    ours = [p for p in dict.fromkeys([sysconfig.get_paths()["purelib"],
                                      sysconfig.get_paths()["platlib"], *site.getsitepackages()])
            if Path(p).is_dir()]
    lines = [f"import site; site.addsitedir({p!r})" for p in ours]
    (Path(scratch.stdout.strip()) / "_outer_environment.pth").write_text("\n".join(lines) + "\n")
    return python


def pip_install(python: Path, *targets: str) -> None:
    """A real `pip install` into the environment of `python` (no network: build backends and
    dependencies come from this environment); a failure shows pip's own error output."""
    result = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                             "--quiet", "--no-deps", "--no-build-isolation", *targets],
                            capture_output=True, text=True, timeout=300)
    if result.returncode != 0:
        pytest.fail(f"pip install {' '.join(targets)} failed (exit {result.returncode}):\n"
                    f"{result.stderr}{result.stdout}", pytrace=False)


def icosphere(subdivisions: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (on the unit sphere) and outward triangles of a subdivided icosahedron:
    20 * 4^k faces, watertight."""
    t = (1.0 + 5.0**0.5) / 2.0
    corners = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
               (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    points = [np.array(v, float) / np.linalg.norm(v) for v in corners]
    for _ in range(subdivisions):
        middles: dict[tuple[int, int], int] = {}

        def middle(a: int, b: int, middles: dict = middles) -> int:
            key = (min(a, b), max(a, b))
            if key not in middles:
                mid = points[a] + points[b]
                points.append(mid / np.linalg.norm(mid))
                middles[key] = len(points) - 1
            return middles[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return np.array(points), np.array(faces)


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    """An empty working directory outside the checkout."""
    path = tmp_path / "work"
    path.mkdir()
    return path
