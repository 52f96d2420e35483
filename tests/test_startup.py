"""Start-up: `aga-studio --help`, `plugins` and a config error import none of the heavy libraries.

Their CPU cost is measured in benchmarks/bench_startup.py (issue 28: <= 0.5 s); what a test can
check without timing anything is the cause of that cost: which modules the commands import.
scipy, pandas, pyarrow and numba come with the physics, the results store and the kernels, none
of which --help, a listing of the plugins or a config error needs: the plugin modules import
them where a model is built, a table written or a figure drawn.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from aga_studio.composition import hydra_context
from aga_studio.registry import config_group_options

HEAVY = ("scipy", "pandas", "pyarrow", "numba", "casadi", "matplotlib", "cvxpy", "optuna", "cea")

#: the CLI's commands in one fresh interpreter, in turn: exit status, the heavy modules then
#: imported, and stderr's last line (the one-line error) of each
PROGRAM = """
import contextlib, io, json, sys
from aga_studio.cli import main
rows = []
for argv in json.loads(sys.argv[1]):
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        status = main(argv)
    heavy = sorted(m for m in sys.modules if m.split(".")[0] in json.loads(sys.argv[2]))
    rows.append([status, sorted({m.split(".")[0] for m in heavy}), err.getvalue().strip()])
print(json.dumps(rows))
"""


@pytest.mark.slow  # 12 s measured (load average 17 on this 2-core machine; ~2 s of CPU)
def test_help_and_config_errors_import_no_physics_nor_store(tmp_path):
    commands = [["--help"], ["run", "+study=nope"],
                ["run", "+study=mars_design", "geometry.bogus=1"], ["plugins"]]
    result = subprocess.run([sys.executable, "-c", PROGRAM, json.dumps(commands),
                             json.dumps(HEAVY)], cwd=tmp_path, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    (help_status, help_heavy, _), (study_status, study_heavy, study_error), \
        (key_status, key_heavy, key_error), (plugins_status, plugins_heavy, _) = json.loads(
            result.stdout)
    assert help_status == 0 and help_heavy == []
    # the errors are the real ones (the pre-flight ran), in one line, with exit status 2
    assert study_status == 2 and study_heavy == []
    assert study_error.startswith("aga-studio: error: +study=nope: unknown study 'nope'")
    assert key_status == 2 and key_heavy == []
    assert "unknown key 'geometry.bogus'" in key_error and "allowed keys:" in key_error
    # every plugin module (the studies' included) is imported by the listing, which loads
    # each one to report its summary or its error
    assert plugins_status == 0 and plugins_heavy == []
    assert list(tmp_path.iterdir()) == []  # and nothing was written


def test_config_groups_read_from_the_files_are_hydras():
    """--help lists the groups from the config directories (no Hydra started): the same groups
    and options as Hydra's own config loader lists on the same search path."""
    listed = config_group_options()
    with hydra_context() as loader:
        groups = sorted(g for g in loader.list_groups("") if g != "hydra")
        hydra = {group: sorted(loader.get_group_options(group)) for group in groups}
    assert listed == hydra
    assert {"study", "planet", "optimizer"} <= set(listed) and "mars_pareto" in listed["study"]


def test_help_imports_neither_pydantic_nor_hydra_nor_numpy(tmp_path):
    """--help reads the config groups from the files and the group names from the registry:
    pydantic (~0.45 G instructions with its schema machinery), Hydra and numpy are not needed,
    so a fresh interpreter must not have them after it (issue 28: --help <= 0.5 s of CPU)."""
    program = ("import contextlib, io, sys\nfrom aga_studio.cli import main\n"
               "with contextlib.redirect_stdout(io.StringIO()):\n    status = main(['--help'])\n"
               "print(status, sorted({m.split('.')[0] for m in sys.modules} & "
               "{'pydantic', 'hydra', 'omegaconf', 'numpy'}))")
    result = subprocess.run([sys.executable, "-c", program], cwd=tmp_path, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["0", "[]"]
