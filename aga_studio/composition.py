"""Hydra composition: the search path, config-group listings and the pre-flight check.

The pre-flight composes every job a command line would run (each point of a sweep) and validates
it before Hydra creates any directory, so that bad input exits with status 2 and leaves nothing
behind.
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hydra import compose, initialize_config_dir
from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_config_search_path
from hydra.core.config_search_path import ConfigSearchPath, SearchPathQuery
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override, OverrideType
from hydra.core.plugins import Plugins
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from hydra.plugins.search_path_plugin import SearchPathPlugin
from omegaconf import DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from aga_studio.errors import UserInputError, did_you_mean
from aga_studio.registry import (
    MODEL_GROUPS,
    config_group_options,
    core_config_dir,
    plugin_class,
    plugin_config_search_paths,
)

if TYPE_CHECKING:  # the validation (pydantic) is imported once a config composed
    from aga_studio.spec import ValidatedRun

PRIMARY_CONFIG = "config"


class PluginConfigSearchPath(SearchPathPlugin):
    """Adds the config packages that installed distributions register under aga_studio.configs.

    Registered programmatically rather than through the hydra_plugins namespace package, which
    editable installs can hide.
    """

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        for entry in plugin_config_search_paths():
            search_path.append(provider="aga-studio-plugin", path=entry)


def register_search_path() -> None:
    Plugins.instance().register(PluginConfigSearchPath)


@dataclass(frozen=True)
class ConfigSources:
    """Where a command line's configs come from besides aga-studio's and the plugins': Hydra's
    `--config-dir DIR` and a `hydra.searchpath=[...]` override (the pre-flight must see what
    the run will see, or a valid option there is called unknown)."""

    config_dir: str | None = None
    searchpath: tuple[str, ...] = ()

    @classmethod
    def of(cls, overrides: list[str], config_dir: str | None = None) -> ConfigSources:
        searchpath: tuple[str, ...] = ()
        for override in parse_overrides(overrides):
            if override.get_key_element() == "hydra.searchpath":
                value = override.value()
                if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                    raise UserInputError(f"{override.input_line}: expected a list of config "
                                         "directories, e.g. hydra.searchpath=[file:///DIR]")
                searchpath = tuple(value)
        if config_dir is not None and not Path(config_dir).is_dir():
            raise UserInputError(f"--config-dir {config_dir}: no such directory")
        return cls(config_dir, searchpath)


@contextmanager
def hydra_context(sources: ConfigSources | None = None) -> Iterator[Any]:
    """An initialized Hydra (for compose and listings) outside a hydra.main application, with
    the search path Hydra's own application builds from the same command line."""
    sources = sources or ConfigSources()
    register_search_path()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(core_config_dir()), version_base="1.3"):
        if sources.config_dir is not None or sources.searchpath:
            search_path = create_config_search_path(str(core_config_dir()))
            before_schema = SearchPathQuery(provider="schema")
            if sources.config_dir is not None:  # as hydra._internal.utils.run_hydra adds it
                search_path.prepend("command-line", f"file://{os.path.abspath(sources.config_dir)}",
                                    anchor=before_schema)
            for entry in sources.searchpath:  # as the config loader adds hydra.searchpath
                search_path.prepend("hydra.searchpath in command-line", entry,
                                    anchor=before_schema)
            GlobalHydra.instance().clear()
            Hydra.create_main_hydra2(task_name="app", config_search_path=search_path)
        yield GlobalHydra.instance().config_loader()


def group_options(group: str) -> list[str]:
    with hydra_context() as loader:
        return sorted(loader.get_group_options(group))


_PREFIX = {OverrideType.CHANGE: "", OverrideType.ADD: "+", OverrideType.FORCE_ADD: "++",
           OverrideType.DEL: "~"}


def parse_overrides(overrides: list[str]) -> list[Override]:
    try:
        return OverridesParser.create().parse_overrides(overrides)
    except OverrideParseException as error:
        detail = " ".join(str(error).split())
        raise UserInputError(f"malformed override: {detail}") from None


def expand_sweeps(parsed: list[Override], multirun: bool) -> list[list[str]]:
    """Every job's list of overrides: the cartesian product of the sweep values."""
    choices = []
    for override in parsed:
        if override.is_sweep_override():
            if not multirun:
                raise UserInputError(f"{override.input_line}: a sweep needs --multirun (-m)")
            if override.is_interval_sweep():
                raise UserInputError(f"{override.input_line}: interval sweeps need a sweeper "
                                     "plugin; use a list or range()")
            key = _PREFIX[override.type] + override.get_key_element()
            choices.append([f"{key}={value}" for value in override.sweep_string_iterator()])
        else:
            choices.append([str(override.input_line)])
    return [list(job) for job in itertools.product(*choices)]


def _check_group_choice(loader: Any, override: Override) -> None:
    """Unknown option of a known config group: name the group's options."""
    key = override.key_or_group
    if override.is_delete() or "." in key or "@" in key or key.startswith("hydra"):
        return
    if key not in loader.list_groups(""):
        return
    value = override.value()
    if not isinstance(value, str):
        return
    options = sorted(loader.get_group_options(key))
    if value not in options:
        raise UserInputError(f"{override.input_line}: unknown {key} {value!r}"
                             f"{did_you_mean(value, options)}; available: "
                             f"{', '.join(options) or 'none'}")


def _keys_a_block_takes(path: list[str], node: Any) -> tuple[list[str], set[str]]:
    """The keys the composed block `node` at `path` ([] for the config's top level) has, and
    those its model accepts (the top-level blocks, a plugin's parameters, the fields of the
    planet, material and run blocks); the latter may be added with +KEY=VALUE, anything else
    would be refused by the validation."""
    if not isinstance(node, DictConfig):
        return [], set()
    present = [str(key) for key in node if key != "hydra"]
    if len(path) > 1:
        return present, set()
    block = path[0] if path else None
    accepted: set[str] = set()
    try:
        if block == "study":
            accepted = set(plugin_class("study", str(node.get("runner"))).Params.model_fields)
        elif block in MODEL_GROUPS:
            accepted = set(plugin_class(block, str(node.get("plugin"))).Params.model_fields)
        else:  # the top level, the planet, material and run blocks: the validation's models
            from pydantic import BaseModel

            from aga_studio.spec import RootSpec

            if block is None:
                accepted = set(RootSpec.model_fields)
            else:
                field = RootSpec.model_fields.get(block)
                model = field.annotation if field is not None else None
                if isinstance(model, type) and issubclass(model, BaseModel):
                    accepted = set(model.model_fields)
    except UserInputError:  # an unknown plugin is reported by the validation
        pass
    return present, accepted


def _unknown_key_line(key: str, job: list[str], error: OmegaConfBaseException | None) -> str:
    """`KEY=VALUE: unknown key` with what the block takes: a close match (difflib), or the +KEY
    form when the key is one the block's model accepts but its config file does not set.

    The block is the composed node OmegaConf's error names as its parent (`parent_node`, with
    the failing key's full path in `full_key`), so no second composition is needed to list it.
    Where a block on the way is missing (`design.altitude_m` with no design block), the error
    is about that block, and so is the line."""
    override = next((o for o in job if o.split("=", 1)[0] == key), key)
    if error is not None and (key + ".").startswith(str(error.full_key) + "."):
        key, node = str(error.full_key), error.parent_node  # the first key that is missing
    else:
        node = None
    *parent, name = key.split(".")
    if not parent and name in MODEL_GROUPS:  # a model block this study does not compose
        if key == override.split("=", 1)[0]:  # optimizer=NAME: not in the defaults list
            return f"{override}: this study composes no {name}; to add one use +{override}"
        options = config_group_options().get(name, [])  # chosen from its group, not typed
        return (f"{override}: this study composes no {name}; select one first with "
                f"+{name}=NAME (available: {', '.join(options) or 'none'})")
    present, accepted = _keys_a_block_takes(parent, node)
    prefix = ".".join(parent) + "." if parent else ""
    if name in accepted:
        return (f"{override}: key {key!r} is not set in the composed config; to add it use "
                f"+{override}")
    choices = sorted(set(present) | accepted)
    suggestion = did_you_mean(name, choices).replace("'", "'" + prefix, 1) if choices else ""
    allowed = f"; allowed keys: {', '.join(choices)}" if choices else ""
    return f"{override}: unknown key {key!r}{suggestion or ' (misspelled?)'}{allowed}"


def _hydra_error_line(error: Exception, job: list[str]) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    text = " ".join(lines[:3])
    missing_key = re.search(r"Could not override '([^']+)'", text)
    if missing_key:
        cause = error.__cause__
        return _unknown_key_line(missing_key.group(1), job,
                                 cause if isinstance(cause, OmegaConfBaseException) else None)
    if "hydra/launcher" in text:
        text += " (the joblib and submitit launchers come with: pip install 'aga-studio[cluster]')"
    return text


def compose_job(loader: Any, job: list[str]) -> DictConfig:
    """One job's composed configuration with Hydra's own node (`hydra`, which says where the
    run writes): one composition serves the validation and the output directory."""
    try:
        return compose(config_name=PRIMARY_CONFIG, overrides=job, return_hydra_config=True)
    except (HydraException, OmegaConfBaseException) as error:
        if isinstance(error, MissingConfigException):  # listed only then: it costs a search
            for override in parse_overrides(job):
                _check_group_choice(loader, override)
        raise UserInputError(_hydra_error_line(error, job)) from None


def _job_data(cfg: DictConfig, job: list[str]) -> dict[str, Any]:
    """A composed job without Hydra's node, resolved to plain data (as compose() without
    return_hydra_config gives it)."""
    with open_dict(cfg):
        del cfg["hydra"]
    try:
        container = OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as error:
        raise UserInputError(_hydra_error_line(error, job)) from None
    assert isinstance(container, dict)  # the primary config is a mapping
    return {str(key): value for key, value in container.items()}


def compose_config(overrides: list[str], sources: ConfigSources | None = None) -> dict[str, Any]:
    """The resolved configuration of one job's overrides, as `aga-studio run` would compose it."""
    with hydra_context(sources) as loader:
        job = list(overrides)
        return _job_data(compose_job(loader, job), job)


@dataclass(frozen=True)
class OutputDir:
    """Where Hydra will write a command line's results."""

    path: Path  #: hydra.run.dir, or hydra.sweep.dir of a multirun
    time_dependent: bool  #: a ${now:...} in it: Hydra's own value may differ by a second
    numbered_jobs: bool  #: a multirun's job directories are SWEEP_DIR/<job number> (default)


def _output_dir(cfg: DictConfig, job: list[str], multirun: bool) -> OutputDir:
    """The output directory of the first job's composed configuration (Hydra's node in it)."""
    try:
        node = cfg.hydra.sweep if multirun else cfg.hydra.run
        raw = OmegaConf.to_container(node, resolve=False)
        subdir = OmegaConf.to_container(cfg.hydra.sweep, resolve=False)
        assert isinstance(raw, dict) and isinstance(subdir, dict)  # mappings in Hydra's schema
        resolved = node.dir  # this key only: a sweep's subdir needs the job number
    except (HydraException, OmegaConfBaseException) as error:
        raise UserInputError(_hydra_error_line(error, job)) from None
    return OutputDir(Path(str(resolved)), "${now:" in str(raw["dir"]),
                     str(subdir["subdir"]).replace(" ", "") == "${hydra.job.num}")


@dataclass(frozen=True)
class Preflight:
    """Every job of a command line composed and validated, and where the run will write."""

    runs: list[ValidatedRun]  #: empty unless validated
    output: OutputDir | None  #: None unless validated (Hydra's --cfg shows a config as it is)


def preflight(overrides: list[str], multirun: bool, validate: bool = True,
              sources: ConfigSources | None = None) -> Preflight:
    """Compose and validate every job of a command line; UserInputError on the first bad one."""
    jobs = expand_sweeps(parse_overrides(overrides), multirun)
    validated = []
    output: OutputDir | None = None
    with hydra_context(sources) as loader:
        for job in jobs:
            cfg = compose_job(loader, job)
            if validate and output is None:
                output = _output_dir(cfg, job, multirun)
            config = _job_data(cfg, job)
            if not validate:
                continue
            if config.get("study") is None:
                studies = ", ".join(sorted(loader.get_group_options("study")))
                raise UserInputError(f"study: no study selected; add +study=NAME (available: "
                                     f"{studies})")
            from aga_studio.spec import validate_config  # pydantic: once a job composed

            run = validate_config(config)
            models = {}
            for kind, choice in run.models.items():
                try:
                    models[kind] = choice.instantiate()  # files named by a config load now
                except ValueError as error:
                    raise UserInputError(f"{choice.kind}: {error}") from None
            from aga_studio.contracts import Study  # loaded with the study's class

            try:  # checks across blocks: the design against the geometry, bounds, altitudes
                study = run.study.instantiate()
                if isinstance(study, Study):  # a pipeline's stages are checked as they compose
                    study.check(models, run.spec.planet, run.spec.design)
            except ValueError as error:
                raise UserInputError(" ".join(str(error).split())) from None
            validated.append(run)
    return Preflight(validated, output)
