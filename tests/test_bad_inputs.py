"""The bad inputs of issue 27's fault-injection trial, through the CLI's own main: each is one
line on stderr with the expected exit status and no traceback, and a refused run leaves nothing
behind. They are refused before Hydra starts, so they run in this process
(conftest.cli_in_process, without a subprocess's 3-5 s of imports each); one case also runs as
a subprocess of `python -m aga_studio` and must say the same line. Then the tamperings and
races that must be noticed (results, rerun, a disk that fills up: tests/test_reliability.py; two
runs in one second), which run a study for real.

A case is a function that writes its files into the working directory and returns the
command line; the table gives the exit status and fragments the one line must hold.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import REPO, cli_in_process, icosphere, run_cli, run_study

GRAVITY_ASSIST = "+study=mars_gravity_assist"
DESIGN = "+study=mars_design"
REFINEMENT = "+study=mars_refinement"
LONG = "a" * 300  # a path component over NAME_MAX (255 on Linux file systems)
VEHICLES = REPO / "aga_studio" / "data" / "mars_refinement_vehicles.csv"
DESIGN_COLUMNS = ["length_m", "width_m", "theta_deg", "delta_deg", "m", "n", "nose_radius_m",
                  "altitude_m"]


def _vehicle_rows() -> list[dict[str, str]]:
    with VEHICLES.open(newline="") as handle:
        return list(csv.DictReader(line for line in handle if not line.startswith("#")))


def _write_csv(path: Path, header: list[str], rows: list[list[str]]) -> str:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return str(path)


def _designs_with(workdir: Path, extra: str) -> str:
    """Table 2's vehicles as designs, plus a column `extra` (1.0 in every row)."""
    rows = [[row[c] for c in DESIGN_COLUMNS] + ["1.0"] for row in _vehicle_rows()]
    return _write_csv(workdir / "designs.csv", [*DESIGN_COLUMNS, extra], rows)


def _vehicles_with_a_repeated_column(workdir: Path) -> str:
    rows = _vehicle_rows()
    header = [*rows[0], "length_m"]
    return _write_csv(workdir / "vehicles.csv", header,
                      [[*row.values(), row["length_m"]] for row in rows])


def _sphere_stl(workdir: Path, binary: bool = True) -> Path:
    from aga_studio.physics.mesh import PanelMesh
    from aga_studio.physics.mesh_io import write_stl

    vertices, faces = icosphere(1)
    path = workdir / ("sphere.stl" if binary else "sphere_ascii.stl")
    write_stl(path, PanelMesh(vertices, faces, np.zeros(len(faces), dtype=np.int8)),
              binary=binary)
    return path


def _truncated_binary_stl(workdir: Path) -> str:
    raw = _sphere_stl(workdir).read_bytes()  # 80 triangles; its header is text, padded
    path = workdir / "truncated.stl"
    path.write_bytes(raw[:90])  # the header, the count and 6 bytes of the first triangle
    return str(path)


def _solid_headed_truncated_stl(workdir: Path) -> str:
    raw = _sphere_stl(workdir).read_bytes()  # some exporters start binary headers with 'solid'
    path = workdir / "solid_header.stl"
    path.write_bytes(b"solid exported by a CAD tool".ljust(80) + raw[80:300])
    return str(path)


def _stl_with_a_collapsed_facet(workdir: Path) -> str:
    """A closed sphere plus one facet whose first two vertices coincide (zero area)."""
    lines = _sphere_stl(workdir, binary=False).read_text().splitlines()
    facet = [" facet normal 0 0 0", "  outer loop", "   vertex 0 0 1", "   vertex 0 0 1",
             "   vertex 1 0 0", "  endloop", " endfacet"]
    path = workdir / "collapsed.stl"
    path.write_text("\n".join([*lines[:-1], *facet, lines[-1]]) + "\n")
    return str(path)


def _mesh(path: str) -> list[str]:
    return [DESIGN, "geometry=mesh_file", f"geometry.path={path}", "geometry.nose_radius_m=0.1"]


def _user_planet_dir(workdir: Path) -> Path:
    """A user config directory with planet/mars2.yaml: the shipped Mars under another name."""
    (workdir / "conf" / "planet").mkdir(parents=True)
    text = (REPO / "configs" / "planet" / "mars.yaml").read_text()
    (workdir / "conf" / "planet" / "mars2.yaml").write_text(text.replace("name: mars",
                                                                         "name: mars2"))
    return workdir / "conf"


def _list_provenance(workdir: Path) -> str:
    (workdir / "listed").mkdir()
    (workdir / "listed" / "provenance.json").write_text("[1, 2]\n")
    return "listed"


Case = tuple[Callable[[Path], list[str]], int, list[str]]

RUN = ["hydra.run.dir=out", "hydra.sweep.dir=sweep"]
CASES: dict[str, Case] = {
    "path component over 255 characters (run dir)": (
        lambda w: ["run", GRAVITY_ASSIST, f"hydra.run.dir={LONG}"], 2,
        ["run directory", "File name too long", "(ENAMETOOLONG)", " characters)"]),
    "path component over 255 characters (sweep dir)": (
        lambda w: ["run", "-m", GRAVITY_ASSIST, f"hydra.sweep.dir={LONG}"], 2,
        ["sweep directory", "File name too long"]),
    "path component over 255 characters (check)": (
        lambda w: ["check", LONG], 2, ["File name too long", "(300 characters)"]),
    "path component over 255 characters (report)": (
        lambda w: ["report", f"{LONG}/run"], 2, ["File name too long"]),
    "path component over 255 characters (results)": (
        lambda w: ["results", LONG, "flyby"], 2, ["File name too long"]),
    "provenance.json that is a JSON list (check)": (
        lambda w: ["check", _list_provenance(w)], 2,
        ["listed/provenance.json", "found a JSON list", "expected an object"]),
    "provenance.json that is a JSON list (report)": (
        lambda w: ["report", _list_provenance(w)], 2,
        ["listed/provenance.json", "found a JSON list"]),
    "unknown option with a --config-dir": (
        lambda w: ["run", GRAVITY_ASSIST, "planet=mars3", *RUN, "--config-dir",
                   str(_user_planet_dir(w))], 2,
        ["planet=mars3", "did you mean 'mars'",
         "earth, jupiter, mars, mars2, neptune, saturn, titan,"]),
    "unknown option with hydra.searchpath": (
        lambda w: ["run", GRAVITY_ASSIST, "planet=mars3",
                   f"hydra.searchpath=[file://{_user_planet_dir(w)}]", *RUN], 2,
        ["planet=mars3", "earth, jupiter, mars, mars2, neptune, saturn, titan,"]),
    "missing --config-dir": (
        lambda w: ["run", GRAVITY_ASSIST, *RUN, "--config-dir", "nowhere"], 2,
        ["--config-dir nowhere", "no such directory"]),
    "designs CSV with a repeated column": (
        lambda w: ["run", DESIGN, f"study.designs_csv={_designs_with(w, 'width_m')}", *RUN], 2,
        ["designs.csv:1", "column 9 'width_m' repeats column 2", "once"]),
    "designs CSV with a column nothing reads": (
        lambda w: ["run", DESIGN, f"study.designs_csv={_designs_with(w, 'widht_m')}", *RUN], 2,
        ["designs.csv:1", "column 9 'widht_m' is not read", "did you mean 'width_m'",
         "allowed columns: length_m, width_m"]),
    "designs CSV that is a directory": (
        lambda w: ["run", DESIGN, f"study.designs_csv={w}", *RUN], 2,
        ["is a directory", "expected a designs file"]),
    "vehicles CSV with a repeated column": (
        lambda w: ["run", REFINEMENT,
                   f"study.vehicles_csv={_vehicles_with_a_repeated_column(w)}", *RUN], 2,
        ["vehicles.csv:1", "column 12 'length_m' repeats column 2"]),
    "vehicles CSV that is a directory": (
        lambda w: ["run", REFINEMENT, f"study.vehicles_csv={w}", *RUN], 2,
        ["vehicles_csv", "is a directory; expected a CSV file"]),
    "mesh that is a directory": (
        lambda w: ["run", *_mesh(str(w)), *RUN], 2,
        ["found a directory", "expected a mesh file (.wgs, .lawgs, .lwgs or .stl)"]),
    "truncated binary STL with a text header": (
        lambda w: ["run", *_mesh(_truncated_binary_stl(w)), *RUN], 2,
        ["truncated.stl, record 1", "90 bytes for 80 triangles", "truncated"]),
    "truncated binary STL whose header starts with 'solid'": (
        lambda w: ["run", *_mesh(_solid_headed_truncated_stl(w)), *RUN], 2,
        ["solid_header.stl, record 5", "300 bytes for 80 triangles", "truncated"]),
    "STL facet of zero area (two coincident vertices)": (
        lambda w: ["run", *_mesh(_stl_with_a_collapsed_facet(w)), *RUN], 2,
        ["collapsed.stl, line 562", "degenerate facet", "facet 81", "non-zero area"]),
    "negative wall temperature": (
        lambda w: ["run", DESIGN, "aerodynamics.wall_temperature_k.lower=-5", *RUN], 2,
        ["aerodynamics.wall_temperature_k.lower", "greater than 0", "-5"]),
    "zero wall temperature": (
        lambda w: ["run", DESIGN, "aerodynamics.wall_temperature_k.nose=0", *RUN], 2,
        ["aerodynamics.wall_temperature_k.nose", "greater than 0"]),
    "misspelt study": (
        lambda w: ["run", "+study=mars_gravity_asist", *RUN], 2,
        ["unknown study 'mars_gravity_asist'", "did you mean 'mars_gravity_assist'"]),
    "misspelt key": (
        lambda w: ["run", GRAVITY_ASSIST, "study.v_inf_minus_ms=3", *RUN], 2,
        ["unknown key 'study.v_inf_minus_ms'", "did you mean 'study.v_inf_minus_m_s'",
         "allowed keys: approach_angle_deg"]),
    "misspelt key of the run block": (
        lambda w: ["run", GRAVITY_ASSIST, "run.worker=2", *RUN], 2,
        ["unknown key 'run.worker'", "did you mean 'run.workers'"]),
    "misspelt key added with +": (
        lambda w: ["run", DESIGN, "+aerodynamics.kernl=numpy", *RUN], 2,
        ["aerodynamics.kernl", "did you mean 'kernel'"]),
}


@pytest.mark.slow  # the fast tier as it was (in this process now: ~1 s each)
@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_is_one_line_with_its_exit_status(case, workdir):
    setup, status, fragments = CASES[case]
    argv = setup(workdir)
    before = sorted(workdir.rglob("*"))
    result = cli_in_process(*argv, cwd=workdir)
    assert result.returncode == status, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("aga-studio: error: ")
    assert "Traceback" not in result.stderr + result.stdout
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert sorted(workdir.rglob("*")) == before, "bad input must leave nothing behind"


@pytest.mark.slow  # >= 3 s measured (a CLI start)
@pytest.mark.parametrize("case", ["misspelt key", "STL facet of zero area (two coincident "
                                  "vertices)"])
def test_the_subprocess_says_the_same_line_as_the_cli_in_process(case, workdir):
    # what the in-process cases above cannot see: the interpreter's start and the package's
    # imports add nothing to stderr and keep the status (a key refused by the composition and a
    # file refused by its loader)
    setup, status, _ = CASES[case]
    argv = setup(workdir)
    in_process = cli_in_process(*argv, cwd=workdir)
    subprocess_ = run_cli(*argv, cwd=workdir)
    assert (subprocess_.returncode, subprocess_.stdout, subprocess_.stderr) == (
        in_process.returncode, in_process.stdout, in_process.stderr) and status == 2


def test_a_misspelling_is_never_hinted_as_a_plus_key():
    """The +KEY hint only for a key the block's model accepts, and following it composes and
    validates (it used to be given for any unknown key, and then failed a second time)."""
    from aga_studio.composition import preflight
    from aga_studio.errors import UserInputError

    with pytest.raises(UserInputError) as absent:
        preflight([DESIGN, "aerodynamics.kernel=numpy"], multirun=False, validate=False)
    assert "to add it use +aerodynamics.kernel=numpy" in str(absent.value)
    (run,) = preflight([DESIGN, "+aerodynamics.kernel=numpy", "+design.altitude_m=30000"],
                       multirun=False).runs
    assert run.config["aerodynamics"]["kernel"] == "numpy"
    with pytest.raises(UserInputError) as misspelt:
        preflight([GRAVITY_ASSIST, "study.v_inf=3"], multirun=False, validate=False)
    assert "+study" not in str(misspelt.value) and "allowed keys" in str(misspelt.value)


@pytest.mark.parametrize(("override", "line"), [
    # a block the study's config does not have: the line is about that block
    ("design.altitude_m=30000", "design.altitude_m=30000: key 'design' is not set in the "
     "composed config; to add it use +design.altitude_m=30000"),
    ("desing.altitude_m=30000", "desing.altitude_m=30000: unknown key 'desing' (did you mean "
     "'design'?); allowed keys: "),
    # a model block the study does not compose is chosen from its group, not typed in
    ("optimizer.particles=3", "optimizer.particles=3: this study composes no optimizer; select "
     "one first with +optimizer=NAME (available: mopso, nsga2, smsemoa)"),
    ("optimizer=mopso", "optimizer=mopso: this study composes no optimizer; to add one use "
     "+optimizer=mopso"),
])
def test_a_key_of_a_block_the_study_lacks_names_the_block(override, line):
    """These were `unknown key 'design.altitude_m' (misspelled?)` with nothing listed."""
    from aga_studio.composition import preflight
    from aga_studio.errors import UserInputError

    with pytest.raises(UserInputError) as refused:
        preflight([DESIGN, override], multirun=False, validate=False)
    assert str(refused.value).startswith(line)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("how", ["--config-dir", "hydra.searchpath"])
def test_user_config_directories_are_honoured_by_the_preflight(how, workdir):
    conf = _user_planet_dir(workdir)
    extra = (["--config-dir", str(conf)] if how == "--config-dir"
             else [f"hydra.searchpath=[file://{conf}]"])
    result = run_cli("run", GRAVITY_ASSIST, "planet=mars2", "hydra.run.dir=run", *extra,
                     cwd=workdir)
    assert result.returncode == 0, result.stderr
    provenance = json.loads((workdir / "run" / "provenance.json").read_text())
    assert provenance["config"]["planet"]["name"] == "mars2"


# ------------------------------------------------------------------ results, rerun, tampering
@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A complete mars_gravity_assist run (in this process), copied by the tests that alter it."""
    where = tmp_path_factory.mktemp("finished")
    run_study(GRAVITY_ASSIST.removeprefix("+study="), run_dir=where / "run")
    return where / "run"


def _copy(run: Path, to: Path) -> Path:
    to.mkdir(parents=True)
    for path in run.iterdir():
        if path.is_file():
            (to / path.name).write_bytes(path.read_bytes())
    return to


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_results_leaves_out_corrupt_and_swapped_tables_with_a_line(finished, workdir):
    _copy(finished, workdir / "sweep" / "0")
    truncated = _copy(finished, workdir / "sweep" / "1")
    (truncated / "flyby.parquet").write_bytes((finished / "flyby.parquet").read_bytes()[:500])
    swapped = _copy(finished, workdir / "sweep" / "2")  # another run's table, a valid Parquet
    frame = pd.read_parquet(finished / "flyby.parquet")
    frame["bending_deg"] += 1.0
    frame.to_parquet(swapped / "flyby.parquet")
    result = cli_in_process("results", "sweep", "flyby", cwd=workdir)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "gathered jobs: 0" in result.stderr
    for job in ("1", "2"):
        line = next(x for x in result.stderr.splitlines() if x.startswith(f"left out job {job}"))
        assert "flyby.parquet is not the table its run wrote" in line and "sha256" in line
    (workdir / "sweep" / "0" / "flyby.parquet").unlink()
    nothing = cli_in_process("results", "sweep", "flyby", cwd=workdir)
    assert nothing.returncode == 2 and len(nothing.stderr.strip().splitlines()) == 1
    assert "no complete job holds flyby.parquet" in nothing.stderr


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_rerun_over_a_changed_table_says_so(finished, workdir):
    run = _copy(finished, workdir / "run")
    frame = pd.read_parquet(run / "flyby.parquet")
    frame["bending_deg"] = 99.0
    frame.to_parquet(run / "flyby.parquet")
    result = cli_in_process("run", GRAVITY_ASSIST, "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "flyby.parquet is not the table its run wrote" in lines[0]
    assert not (run / ".hydra").exists(), "refused before Hydra wrote into it"
    other = cli_in_process("run", GRAVITY_ASSIST, "study.approach_angle_deg=100",
                           "hydra.run.dir=run", cwd=workdir)
    assert other.returncode == 2 and "another configuration" in other.stderr
    assert not (run / ".hydra").exists()


@pytest.mark.slow
def test_two_runs_in_one_second_into_the_default_directory_do_not_mix(workdir):
    """Both name outputs/mars_gravity_assist/<second>: started together, the first holds its
    directory and the other is refused before it writes anything there (or, a second later,
    gets a directory of its own); every directory's .hydra config is its own run's."""
    command = [sys.executable, "-m", "aga_studio", "run", GRAVITY_ASSIST]
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    runs = [subprocess.Popen([*command, *extra], cwd=workdir, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
            for extra in ([], ["study.approach_angle_deg=100"])]
    outputs = [run.communicate(timeout=120) for run in runs]
    codes = [run.returncode for run in runs]
    assert sorted(codes) in ([0, 0], [0, 2]), outputs
    for code, (_, err) in zip(codes, outputs, strict=True):
        if code == 2:
            assert len(err.strip().splitlines()) == 1 and "another run is using" in err
    for run_dir in (workdir / "outputs" / "mars_gravity_assist").iterdir():
        angle = json.loads((run_dir / "provenance.json").read_text())["config"]["study"][
            "approach_angle_deg"]
        assert f"approach_angle_deg: {angle}" in (run_dir / ".hydra" / "config.yaml").read_text()


@pytest.mark.slow
def test_the_failure_line_starts_a_line_of_its_own(workdir, tmp_path):
    """A mars_pareto run whose checkpoint (it grows with the archive, to 16 kB here) outgrows
    a 14 kB file-size limit fails mid-way through its progress bar (about iteration 21 of 30;
    the provenance, 12 kB with its reserve, fits); the failure line must not be glued to the
    bar's end."""
    import resource

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (14 * 1024, 14 * 1024))

    args = [sys.executable, "-m", "aga_studio", "run", "+study=mars_pareto",
            "study.table_altitude_step_m=1000", "study.alpha_deg=[0,3,6,10,16,30]",
            "optimizer=mopso", "optimizer.particles=24", "optimizer.archive_size=100",
            "study.polish_evaluations=60",
            "study.iterations=30", f"run.cache_dir={tmp_path / 'cache'}", "hydra.run.dir=run"]
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # see no_bytecode_env in tests/test_reliability.py
    result = subprocess.run(args, cwd=workdir, env=env, capture_output=True, text=True,
                            timeout=300, preexec_fn=limit)
    assert result.returncode == 1, result.stderr
    assert "%|" in result.stderr, "the run failed before its progress bar started"
    failure = [line for line in result.stderr.split("\n") if "aga-studio: run failed" in line]
    assert len(failure) == 1 and failure[0].startswith("aga-studio: run failed: "), failure
    assert "checkpoint.npz: File too large" in failure[0]
    assert result.stderr.rstrip("\n").endswith(failure[0]), "nothing is drawn after it"


def test_checkpoints_follow_the_umask(tmp_path):
    """Like every other file of a run (they were 0600, from mkstemp)."""
    program = ("import os, numpy as np; os.umask(0o027)\n"
               "from aga_studio.optim.state import save_state\n"
               f"save_state({str(tmp_path / 'checkpoint.npz')!r}, {{'x': np.zeros(3)}})")
    subprocess.run([sys.executable, "-c", program], check=True)
    assert (tmp_path / "checkpoint.npz").stat().st_mode & 0o777 == 0o640


def test_the_terminal_check_table_fits_100_characters(finished, workdir):
    run = _copy(finished, workdir / "run")
    result = cli_in_process("check", str(run), cwd=workdir)
    assert result.returncode == 0, result.stdout
    assert max(len(line) for line in result.stdout.splitlines()) <= 100
