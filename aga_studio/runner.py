"""The study runner: Hydra's application, one validated job at a time, results with provenance."""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import hydra
import pandas as pd
import platformdirs
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aga_studio import __version__
from aga_studio.composition import PRIMARY_CONFIG, preflight, register_search_path
from aga_studio.contracts import AtmosphereModel, Plugin, Study
from aga_studio.errors import RunFailed, UserInputError
from aga_studio.provenance import git_commit, host_info, package_versions, physics_hash
from aga_studio.registry import core_config_dir, list_plugins, plugin_names
from aga_studio.spec import MaterialSpec, PlanetSpec, RunOptions, ValidatedRun, validate_config
from aga_studio.store import PROVENANCE_FILE, read_provenance, write_json, write_table

log = logging.getLogger("aga_studio")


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
        model = self.load_model("atmosphere")
        assert isinstance(model, AtmosphereModel)  # the registry checked the contract
        return model

    def load_model(self, kind: str) -> Plugin:
        choice = self.validated.models.get(kind)
        if choice is None:
            available = ", ".join(plugin_names(kind)) or "none installed"
            raise UserInputError(f"{kind}: study {self.validated.spec.study.name!r} needs a {kind}"
                                 f" model; add +{kind}=OPTION (plugins: {available})")
        if kind not in self._models:  # one instance per run: profiles load once, caches live on
            self._models[kind] = choice.instantiate()
        return self._models[kind]

    def write_table(self, name: str, table: pd.DataFrame, units=None) -> Path:
        path = self.run_dir / f"{name}.parquet"
        write_table(path, table, {**self.provenance, "table": name, "written_at": _now()}, units)
        self.written.append(name)
        log.info("wrote %s (%d rows)", path, len(table))
        return path


def execute(run: ValidatedRun, run_dir: Path, overrides: list[str]) -> dict[str, Any]:
    """Run one validated job in run_dir; returns its provenance.

    A run dir that already holds a complete run of the same physics is left as it is (reruns skip
    finished work); one holding another configuration's results is refused.
    """
    run_dir.mkdir(parents=True, exist_ok=True)
    digest = physics_hash(run.config)
    previous = run_dir / PROVENANCE_FILE
    if previous.is_file():
        old = read_provenance(run_dir)
        if old.get("physics_hash") == digest and old.get("status") == "complete":
            log.info("%s already holds this complete run; nothing to do", run_dir)
            return old
        if old.get("physics_hash") != digest:
            raise UserInputError(f"{run_dir}: holds results of another configuration (physics "
                                 f"hash {old.get('physics_hash', '?')[:12]}); choose another "
                                 "hydra.run.dir")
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
    write_json(previous, {**provenance, "status": "running"})
    context = RunContext(run_dir, run, provenance)
    study = run.study.instantiate()
    assert isinstance(study, Study)  # the registry checked the contract
    study.run(context)
    missing = [name for name in type(study).tables if name not in context.written]
    if missing:  # Study.tables is the study's promise: a run that breaks it is no result
        raise RunFailed(f"study {run.spec.study.name!r} did not write the tables it declares: "
                        f"{', '.join(missing)}")
    final = {**provenance, "status": "complete", "end_time": _now(), "tables": context.written}
    write_json(previous, final)
    return final


@hydra.main(version_base="1.3", config_path=str(core_config_dir()), config_name=PRIMARY_CONFIG)
def hydra_task(cfg: DictConfig) -> None:
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    overrides = list(hydra_cfg.overrides.task)
    try:
        container = OmegaConf.to_container(cfg, resolve=True)
        assert isinstance(container, dict)  # the primary config is a mapping
        run = validate_config({str(key): value for key, value in container.items()})
        execute(run, run_dir, overrides)
    except UserInputError as error:
        print(f"aga-studio: error: {error}", file=sys.stderr)
        sys.exit(2)
    except RunFailed as error:
        print(f"aga-studio: run failed: {error}", file=sys.stderr)
        sys.exit(1)
    print(f"aga-studio: results in {run_dir}")


def run_command(argv: list[str]) -> int:
    """`aga-studio run ARGS`: pre-flight every job, then hand the command line to Hydra."""
    from hydra._internal.utils import get_args_parser

    args, _ = get_args_parser().parse_known_args(argv)
    informational = args.help or args.hydra_help or args.info or args.shell_completion
    if not informational:
        preflight(list(args.overrides), multirun=args.multirun, validate=args.cfg is None)
    register_search_path()
    saved = sys.argv
    sys.argv = ["aga-studio run", *argv]
    try:
        hydra_task()
    finally:
        sys.argv = saved
    return 0


__all__ = ["execute", "hydra_task", "run_command"]
