"""The study runner: Hydra's application, one validated job at a time, results with provenance."""

from __future__ import annotations

import argparse
import faulthandler
import logging
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import hydra
import platformdirs
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aga_studio import __version__
from aga_studio.composition import (
    PRIMARY_CONFIG,
    ConfigSources,
    OutputDir,
    preflight,
    register_search_path,
)
from aga_studio.errors import PluginFailed, RunFailed, UserInputError, os_error_line
from aga_studio.provenance import git_commit, host_info, package_versions, physics_hash
from aga_studio.registry import core_config_dir, list_plugins, plugin_names
from aga_studio.rundir import RunDirLock, check_writable_dir, is_locked, remove_temporaries

if TYPE_CHECKING:
    import pandas as pd

    from aga_studio.contracts import AtmosphereModel, Plugin, PluginT
    from aga_studio.spec import MaterialSpec, PlanetSpec, RunOptions, ValidatedRun

# The study's modules, the contracts of its kinds and the results store (pandas, pyarrow) are
# imported where a run needs them, not with this module: a config error, found by the pre-flight
# before any of them is needed, then costs Hydra's composition only (tests/test_startup.py).

log = logging.getLogger("aga_studio")
#: the run's log file when Hydra's file logging is off (Hydra's is <hydra.job.name>.log)
RUN_LOG = "aga_studio.log"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def _plugin_distributions(run: ValidatedRun) -> dict[str, dict[str, str]]:
    installed = {(p.kind, p.name): p for p in list_plugins()}
    used = {"study": run.study, **run.models}
    out = {}
    for kind, choice in used.items():
        info = installed[(kind, choice.name)]
        out[kind] = {"name": choice.name, "distribution": info.distribution,
                     "version": info.version}
    return out


@dataclass
class RunContext:
    """The services a study gets (see aga_studio.contracts.StudyContext)."""

    run_dir: Path
    validated: ValidatedRun
    provenance: dict[str, Any]
    written: list[str] = field(default_factory=list)
    #: sha256 of each table file as written; `aga-studio check` verifies them
    table_sha256: dict[str, str] = field(default_factory=dict)
    _models: dict[str, Plugin] = field(default_factory=dict, repr=False)

    @property
    def seed(self) -> int:
        return self.validated.spec.seed

    @property
    def config(self) -> dict[str, Any]:
        return self.validated.config

    @property
    def planet(self) -> PlanetSpec:
        return self.validated.spec.planet

    @property
    def material(self) -> MaterialSpec:
        return self.validated.spec.material

    @property
    def run_options(self) -> RunOptions:
        return self.validated.spec.run

    def model_name(self, kind: str) -> str:
        choice = self.validated.models.get(kind)
        return choice.name if choice is not None else "?"

    @property
    def cache_dir(self) -> Path:
        configured = self.validated.spec.run.cache_dir
        if configured:
            return Path(configured).expanduser()
        return Path(platformdirs.user_cache_dir("aga-studio")) / "gas_tables"

    @property
    def atmosphere(self) -> AtmosphereModel:
        from aga_studio.contracts import AtmosphereModel

        return self.load_model(AtmosphereModel)

    def load_model(self, contract: type[PluginT]) -> PluginT:
        from aga_studio.contracts import Study, kind_of

        kind = kind_of(contract)
        study = self.validated.study.cls
        declared = {kind_of(c) for c in ((*study.needs, *study.optional_needs)
                                         if issubclass(study, Study) else ())}
        # the planet's atmosphere and the run's executor: always
        if kind not in ("atmosphere", "executor") and kind not in declared:
            raise TypeError(f"study {self.validated.spec.study.runner!r} loads a {kind} model "
                            f"but does not declare {contract.__name__} in its `needs`")
        choice = self.validated.models.get(kind)
        if choice is None:
            available = ", ".join(plugin_names(kind)) or "none installed"
            raise UserInputError(f"{kind}: study {self.validated.spec.study.name!r} needs a {kind}"
                                 f" model; add +{kind}=OPTION (plugins: {available})")
        if kind not in self._models:  # one instance per run: profiles load once, caches live on
            self._models[kind] = choice.instantiate()
        model = self._models[kind]
        if not isinstance(model, contract):  # a refinement of the kind's contract
            raise UserInputError(f"{kind}: study {self.validated.spec.study.name!r} needs a "
                                 f"{contract.__name__}; plugin {choice.name!r} is a "
                                 f"{type(model).__name__}")
        return model

    def write_table(self, name: str, table: pd.DataFrame, units=None) -> Path:
        from aga_studio.store import file_sha256, write_table

        path = self.run_dir / f"{name}.parquet"
        write_table(path, table, {**self.provenance, "table": name, "written_at": _now()}, units)
        self.written.append(name)
        self.table_sha256[name] = file_sha256(path)
        log.info("wrote %s (%d rows)", path, len(table))
        return path


def _one_line(error: BaseException) -> str:
    """The reason a run failed, in one line: the error's own message, the path for OS errors."""
    if isinstance(error, OSError) and error.strerror:
        return os_error_line(error)
    text = " ".join(str(error).split())
    if isinstance(error, (UserInputError, RunFailed, PluginFailed)):
        return text or type(error).__name__
    if isinstance(error, SystemExit):
        return f"sys.exit({error.code!r}) was called during the run (by a plugin?)"
    if isinstance(error, Terminated):
        return f"terminated by {signal.Signals(error.signum).name}"
    if isinstance(error, KeyboardInterrupt):
        return "interrupted (Ctrl-C)"
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


class Terminated(BaseException):
    """SIGTERM (or SIGHUP) reached the run: it ends as failed, with its reason."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, frame: object) -> None:
    raise Terminated(signum)


@contextmanager
def _ending_signals() -> Iterator[None]:
    """SIGTERM and SIGHUP raise Terminated in the run (so that it is marked failed, with a line),
    and a fatal signal (SIGSEGV, ...) writes the Python traceback of every thread to the run's
    log file (Hydra's), in the main thread only; the handlers before are restored after."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {signum: signal.signal(signum, _terminate) for signum in (signal.SIGTERM,
                                                                         signal.SIGHUP)}
    enabled = faulthandler.is_enabled()
    streams = [h.stream for h in logging.getLogger().handlers
               if isinstance(h, logging.FileHandler) and h.stream is not None]
    if streams:
        faulthandler.enable(file=streams[0])
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if streams and not enabled:
            faulthandler.disable()


def _close_progress_bars() -> None:
    """End the progress bars a failed study left open, so that the failure line starts a line
    of its own (a bar ends in a carriage return, not a newline) and no bar is drawn after it."""
    from tqdm import tqdm

    for bar in list(getattr(tqdm, "_instances", ())):
        bar.close()


def _log_traceback(run_dir: Path, error: BaseException) -> Path:
    """The traceback goes to the run's log file only; the console gets the one-line reason."""
    record = logging.LogRecord(log.name, logging.ERROR, __file__, 0, "run failed", None,
                               (type(error), error, error.__traceback__))
    files = [h for h in logging.getLogger().handlers if isinstance(h, logging.FileHandler)]
    for handler in files:
        handler.handle(record)
    if files:
        return Path(files[0].baseFilename)
    path = run_dir / RUN_LOG
    try:
        with open(path, "a") as stream:
            stream.write(logging.Formatter().format(record) + "\n")
    except OSError:  # a full or read-only disk: the one-line reason on stderr still reports it
        pass
    return path


def _start_over(run_dir: Path, old: dict[str, Any]) -> None:
    """A failed run's tables go before a rerun starts, so that none is taken for a result."""
    for name in old.get("tables", []):
        (run_dir / f"{name}.parquet").unlink(missing_ok=True)


def refuse_previous_run(run_dir: Path, old: dict[str, Any], digest: str,
                        what: str = "this run") -> None:
    """UserInputError if run_dir's earlier run may not be taken over by a run of physics hash
    `digest`: results of another configuration, or a complete run whose tables are no longer
    the ones it wrote (a rerun would otherwise say "nothing to do" over a changed table). A
    failed run is started over and a killed one continued, so neither is refused."""
    from aga_studio.store import table_problem

    if old.get("status") == "failed":
        return
    if old.get("physics_hash") != digest:
        raise UserInputError(f"{run_dir}: holds results of another configuration than {what} "
                             f"(physics hash {str(old.get('physics_hash', '?'))[:12]}); choose "
                             "another hydra.run.dir")
    if old.get("status") == "complete":
        for name in old.get("tables") or []:
            problem = table_problem(run_dir, name, old)
            if problem is not None:
                raise UserInputError(f"{run_dir}: holds a complete run of this configuration, "
                                     f"but {problem}; move the directory away to run it again")


def execute(run: ValidatedRun, run_dir: Path, overrides: list[str]) -> dict[str, Any]:
    """Run one validated job in run_dir; returns its provenance.

    The run holds the run directory's lock for its life. A directory that already holds a
    complete run of the same physics is left as it is (reruns skip finished work); one holding
    another configuration's results is refused; a failed run's is started over. Any error
    after the directory was made marks the provenance `failed` with a one-line reason and puts
    the traceback in the run's log file.
    """
    from aga_studio.contracts import Study
    from aga_studio.store import (
        PROVENANCE_FILE,
        PROVENANCE_RESERVE_BYTES,
        figure_hashes,
        read_provenance,
        write_end_record,
        write_json,
    )

    check_writable_dir(run_dir)
    with RunDirLock(run_dir):
        for leftover in remove_temporaries(run_dir):
            log.info("removed %s, left by a killed run", leftover)
        digest = physics_hash(run.config)
        previous = run_dir / PROVENANCE_FILE
        if previous.is_file():
            old = read_provenance(run_dir)
            refuse_previous_run(run_dir, old, digest)
            if old.get("status") == "failed":
                log.info("%s holds a failed run (%s); starting over", run_dir, old.get("reason"))
                _start_over(run_dir, old)
            elif old.get("status") == "complete":
                log.info("%s already holds this complete run; nothing to do", run_dir)
                return old
        provenance: dict[str, Any] = {
            "aga_studio_version": __version__,
            "study": run.spec.study.name,
            "config": run.config,
            "physics_hash": digest,
            "overrides": overrides,
            "seed": run.spec.seed,
            "git_commit": git_commit(),
            "plugins": _plugin_distributions(run),
            "host": host_info(),
            "run_dir": str(run_dir),
            "start_time": _now(),
        }
        provenance["versions"] = package_versions(
            sorted({p["distribution"] for p in provenance["plugins"].values()}))
        write_json(previous, {**provenance, "status": "running"}, reserve=PROVENANCE_RESERVE_BYTES)
        context = RunContext(run_dir, run, provenance)
        try:
            study = run.study.instantiate()
            assert isinstance(study, Study)  # the registry checked the contract
            with _ending_signals():
                study.run(context)
            missing = [name for name in type(study).tables if name not in context.written]
            if missing:  # Study.tables is the study's promise: a run that breaks it is no result
                raise RunFailed(f"study {run.spec.study.name!r} did not write the tables it "
                                f"declares: {', '.join(missing)}")
        except BaseException as error:
            reason = _one_line(error)
            log_path = _log_traceback(run_dir, error)
            failed = {**provenance, "status": "failed", "reason": reason, "end_time": _now(),
                      "tables": context.written, "table_sha256": context.table_sha256,
                      "log": str(log_path)}
            try:
                write_end_record(previous, failed)
            except OSError:  # a full disk: the failure itself is still reported on stderr
                pass
            if isinstance(error, (UserInputError, RunFailed, KeyboardInterrupt)):
                raise  # Ctrl-C: the CLI says so (exit 130); the run can resume
            raise RunFailed(f"{reason} (traceback in {log_path})"
                            if not isinstance(error, OSError) else reason) from error
        final = {**provenance, "status": "complete", "end_time": _now(),
                 "tables": context.written, "table_sha256": context.table_sha256,
                 "figure_sha256": figure_hashes(run_dir)}  # `aga-studio check` verifies them
        try:
            write_json(previous, final)
        except OSError as error:  # a disk that filled up with the last table: not complete
            reason = f"recording the complete run: {_one_line(error)}"
            write_end_record(previous, {**final, "status": "failed", "reason": reason})
            raise
        return final


@hydra.main(version_base="1.3", config_path=str(core_config_dir()), config_name=PRIMARY_CONFIG)
def hydra_task(cfg: DictConfig) -> None:
    # a log file on a full disk must not print logging's own tracebacks on the console (the
    # run's one-line reason says the disk is full); the standard switch for applications
    logging.raiseExceptions = False
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    overrides = list(hydra_cfg.overrides.task)
    try:
        container = OmegaConf.to_container(cfg, resolve=True)
        assert isinstance(container, dict)  # the primary config is a mapping
        from aga_studio.contracts import Pipeline  # loaded with the study's class
        from aga_studio.spec import validate_config

        run = validate_config({str(key): value for key, value in container.items()})

        if issubclass(run.study.cls, Pipeline):  # stages, each run by execute
            from aga_studio.pipeline import run_pipeline

            run_pipeline(run, run_dir, overrides, execute,
                         RunContext(run_dir, run, {}).cache_dir)
        else:
            execute(run, run_dir, overrides)
    except UserInputError as error:
        _close_progress_bars()
        print(f"aga-studio: error: {error}", file=sys.stderr)
        sys.exit(2)
    except RunFailed as error:
        _close_progress_bars()
        print(f"aga-studio: run failed: {error}", file=sys.stderr)
        sys.exit(1)
    except OSError as error:  # writing the provenance itself (a disk that filled up, say)
        _close_progress_bars()
        print(f"aga-studio: run failed: {_one_line(error)}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        print(f"aga-studio: interrupted; continue with run.resume=true hydra.run.dir={run_dir}",
              file=sys.stderr)
        sys.exit(130)
    print(f"aga-studio: results in {run_dir}")


def _claim_output_dir(output: OutputDir, multirun: bool,
                      validated: list[ValidatedRun]) -> str | None:
    """Before Hydra writes anything: the run (or sweep) directory must be usable and free.

    The directory is locked now, for this process's life, so that a concurrent run into it is
    refused before it touches a file; a directory (or a sweep's job directory) holding another
    configuration's results is refused before Hydra writes .hydra/ or multirun.yaml. A
    directory named by the time (${now:...}, the default) is resolved here and returned as the
    override (hydra.run.dir=... or hydra.sweep.dir=...) that pins Hydra to it: two runs started
    in the same second then get one lock, not one directory's files written by both."""
    from aga_studio.contracts import Pipeline
    from aga_studio.store import PROVENANCE_FILE, read_provenance

    path, time_dependent = output.path, output.time_dependent
    what = "sweep directory" if multirun else "run directory"
    check_writable_dir(path, what, create=not time_dependent)
    if is_locked(path):  # in use: say by whom, before judging what it holds
        RunDirLock(path).acquire()
    if multirun and output.numbered_jobs:
        for number, run in enumerate(validated):
            job_dir = path / str(number)
            if (job_dir / PROVENANCE_FILE).is_file():
                refuse_previous_run(job_dir, read_provenance(job_dir),
                                    physics_hash(run.config), f"job {number} of this sweep")
    elif not multirun and (path / PROVENANCE_FILE).is_file() \
            and not issubclass(validated[0].study.cls, Pipeline):  # before Hydra writes .hydra/
        # a pipeline's directory is the same for every configuration of it (so that the same
        # command finds it): its stages are judged one by one, a changed one started over
        refuse_previous_run(path, read_provenance(path), physics_hash(validated[0].config))
    RunDirLock(path).acquire()
    if not time_dependent:
        return None
    quoted = str(path).replace("'", "\\'")  # a quote in a quoted Hydra string
    return f"hydra.{'sweep' if multirun else 'run'}.dir='{quoted}'"


def _command_line(argv: list[str]) -> argparse.Namespace:
    """What aga-studio must know of a Hydra command line before Hydra runs it: the overrides and
    the flags that change what a run does (Hydra's own flag names; Hydra parses the line itself)."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("overrides", nargs="*")
    for flags in (("--help", "-h"), ("--hydra-help",), ("--version",), ("--resolve",),
                  ("--run", "-r"), ("--multirun", "-m"), ("--shell-completion", "-sc")):
        parser.add_argument(*flags, action="store_true")
    for flags in (("--cfg", "-c"), ("--package", "-p"), ("--config-path", "-cp"),
                  ("--config-name", "-cn"), ("--config-dir", "-cd"), ("--experimental-rerun",)):
        parser.add_argument(*flags)
    parser.add_argument("--info", "-i", nargs="?", const="all")
    args, _ = parser.parse_known_args(argv)
    return args


def main() -> int:
    """`aga-studio run ARGS` with sys.argv[1:] set to ARGS by the CLI (Hydra reads its command
    line from sys.argv only): pre-flight every job, claim the output directory, then hand the
    command line to Hydra."""
    args = _command_line(sys.argv[1:])
    informational = (args.help or args.hydra_help or args.version or args.info
                     or args.shell_completion)
    if not informational:
        validate = args.cfg is None
        overrides = list(args.overrides)
        try:
            sources = ConfigSources.of(overrides, args.config_dir)
            checked = preflight(overrides, multirun=args.multirun, validate=validate,
                                sources=sources)
            if checked.output is not None:  # validated
                pinned = _claim_output_dir(checked.output, args.multirun, checked.runs)
                if pinned is not None:
                    sys.argv.append(pinned)  # Hydra reads its command line from sys.argv
        except UserInputError as error:
            print(f"aga-studio: error: {error}", file=sys.stderr)
            return 2
    register_search_path()
    hydra_task()
    return 0


__all__ = ["execute", "hydra_task", "main"]
