"""Plugin discovery by entry points, parameter validation, and the config search path.

Plugins are found by registered name only; nothing in a configuration can name a Python object.
A plugin that fails to import is recorded with a one-line error and stays harmless until a run
selects it.
"""

from __future__ import annotations

import importlib.machinery
import importlib.metadata as metadata
import importlib.util
import types
import typing
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aga_studio.contracts import PLUGIN_KINDS, kind_contract
from aga_studio.errors import UserInputError, did_you_mean

if TYPE_CHECKING:  # pydantic is imported where parameters are validated (not for a listing)
    from pydantic import ValidationError

    from aga_studio.contracts import Plugin, PluginParams

ENTRY_POINT_PREFIX = "aga_studio."
#: entry points in this group name a package whose directory holds Hydra config groups
CONFIG_ENTRY_POINT_GROUP = "aga_studio.configs"
KINDS = PLUGIN_KINDS
#: config groups whose option selects a plugin by its registered name (`plugin: NAME`)
MODEL_GROUPS = ("atmosphere", "geometry", "gas", "aerodynamics", "heating", "dynamics", "optimizer",
                "trajectory", "point_mass_aerodynamics", "point_mass_heating", "executor",
                "guidance")
#: config groups of aga-studio itself (plugins may add options to them, or new groups); here,
#: not in aga_studio.spec, so that `--help` lists them without importing pydantic
CONFIG_GROUPS = ("study", "planet", "material", *MODEL_GROUPS)


@dataclass(frozen=True)
class PluginInfo:
    kind: str
    name: str
    distribution: str
    version: str
    target: str  # "module:attribute" as registered
    error: str = ""  # one line; "" when the plugin loads and honours its contract
    summary: str = ""  # the plugin class's one-line description (Plugin.summary)


def _distribution(entry_point: metadata.EntryPoint) -> tuple[str, str]:
    dist = entry_point.dist
    if dist is None:
        return "?", "?"
    return dist.metadata["Name"], dist.version


@cache
def _plugin_entry_points() -> Any:
    """Every distribution's entry points, read once: a query by group reads them all again
    (~10 ms a kind in an environment of ~200 distributions). Any: Python 3.11 returns them as
    SelectableGroups, 3.12 as EntryPoints; both select(group=...)."""
    return metadata.entry_points()


@cache
def _entry_points(kind: str) -> tuple[metadata.EntryPoint, ...]:
    # Same name registered twice: keep both so that the conflict is reported, not hidden.
    return tuple(_plugin_entry_points().select(group=ENTRY_POINT_PREFIX + kind))


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise UserInputError(f"unknown plugin kind {kind!r}; allowed: {', '.join(KINDS)}")


def plugin_names(kind: str) -> list[str]:
    _check_kind(kind)
    return sorted({ep.name for ep in _entry_points(kind)})


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


@cache
def _load(kind: str, name: str) -> type[Plugin] | str:
    """The plugin class, or a one-line error string when it cannot be used."""
    matches = [ep for ep in _entry_points(kind) if ep.name == name]
    if len(matches) > 1:
        owners = ", ".join(f"{_distribution(ep)[0]} ({ep.value})" for ep in matches)
        return f"name registered more than once: {owners}"
    try:
        obj = matches[0].load()
    except Exception as error:  # a broken third-party plugin must not break anything else
        return _one_line(error)
    from aga_studio.params import PluginParams

    contract = kind_contract(kind)  # this kind's only: another's may import other physics
    if not (isinstance(obj, type) and issubclass(obj, contract)):
        return f"{matches[0].value} is not a subclass of aga_studio.contracts.{contract.__name__}"
    if not (isinstance(obj.Params, type) and issubclass(obj.Params, PluginParams)):
        return f"{matches[0].value}.Params is not a subclass of aga_studio.contracts.PluginParams"
    abstract = sorted(getattr(obj, "__abstractmethods__", ()))
    if abstract:
        return f"{matches[0].value} does not implement {', '.join(abstract)}"
    return obj


def list_plugins(kind: str | None = None) -> list[PluginInfo]:
    """Every installed plugin with its distribution, version and load error (if any)."""
    kinds = KINDS if kind is None else (kind,)
    rows = []
    for k in kinds:
        _check_kind(k)
        for ep in sorted(_entry_points(k), key=lambda e: e.name):
            dist, version = _distribution(ep)
            loaded = _load(k, ep.name)
            rows.append(PluginInfo(k, ep.name, dist, version, ep.value,
                                   loaded if isinstance(loaded, str) else "",
                                   "" if isinstance(loaded, str) else loaded.summary))
    return rows


def plugin_class(kind: str, name: str, key: str | None = None) -> type[Plugin]:
    """The class registered as `name` for `kind`; UserInputError naming `key` otherwise."""
    _check_kind(kind)
    where = f"{key}: " if key else ""
    names = plugin_names(kind)
    if name not in names:
        allowed = ", ".join(names) if names else "none installed"
        raise UserInputError(f"{where}unknown {kind} plugin {name!r}; available: {allowed}")
    loaded = _load(kind, name)
    if isinstance(loaded, str):
        owners = sorted({_distribution(ep)[0] for ep in _entry_points(kind) if ep.name == name})
        raise UserInputError(f"{where}{kind} plugin {name!r} (from distribution "
                             f"{', '.join(owners)}) cannot be loaded: {loaded}")
    return loaded


def _model_at(model: Any, loc: tuple[Any, ...]) -> Any:
    """The model that holds the last key of `loc`, following nested models and the items of
    lists and dicts of them (None where the path leaves the models)."""
    from pydantic import BaseModel

    for part in loc[:-1]:
        if isinstance(model, type) and issubclass(model, BaseModel):
            field = model.model_fields.get(str(part))
            model = field.annotation if field is not None else None
        else:  # a list index or dict key: the item type
            model = typing.get_args(model)[-1] if typing.get_args(model) else None
        while typing.get_origin(model) in (typing.Union, types.UnionType):  # X | None
            model = next(arg for arg in typing.get_args(model) if arg is not type(None))
    return model


def format_validation_error(error: ValidationError, key: str, model: Any = None) -> str:
    """One line per pydantic error joined by '; ', each naming its full key path."""
    from pydantic import BaseModel

    parts = []
    for item in error.errors():
        loc = tuple(part for part in item["loc"] if part != "[key]")  # a dict key's own check
        path = ".".join([key, *(str(part) for part in loc)]) if key else ".".join(
            str(part) for part in loc)
        kind = item["type"]
        if kind == "extra_forbidden":
            allowed, hint = "", " (misspelled?)"
            holder = _model_at(model, loc)
            if isinstance(holder, type) and issubclass(holder, BaseModel):
                allowed = f"; allowed keys: {', '.join(holder.model_fields)}"
                hint = did_you_mean(str(loc[-1]), holder.model_fields) or hint
            parts.append(f"{path}: unknown key{hint}{allowed}")
        elif kind == "missing":
            parts.append(f"{path}: required key is missing")
        elif not item["loc"] or kind == "value_error":  # a check across several keys
            parts.append(f"{path}: {item['msg'].removeprefix('Value error, ')}")
        else:
            parts.append(f"{path}: {item['msg']}, found {item.get('input')!r}")
    return "; ".join(parts)


def validate_params(cls: type[Plugin], params: dict[str, Any], key: str = "") -> PluginParams:
    from pydantic import ValidationError

    try:
        return cls.Params.model_validate(params)
    except ValidationError as error:
        raise UserInputError(format_validation_error(error, key, cls.Params)) from None


def load_plugin(kind: str, name: str, **params: Any) -> Plugin:
    """Load the plugin registered as `name` for `kind`, with validated parameters.

    >>> atmosphere = load_plugin("atmosphere", "exponential", surface_density_kg_m3=0.02,
    ...                          scale_height_m=11100.0, temperature_k=210.0)
    >>> float(atmosphere.state(0.0).density_kg_m3)
    0.02
    """
    cls = plugin_class(kind, name)
    return cls(validate_params(cls, params, key=kind))


def core_config_dir() -> Path:
    """The config root: packaged in the wheel as aga_studio/_conf, else the checkout's configs/."""
    packaged = Path(__file__).resolve().parent / "_conf"
    if packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parent.parent / "configs"
    if checkout.is_dir():
        return checkout
    raise RuntimeError(f"aga-studio's configs are missing: neither {packaged} nor {checkout}")


def _package_directory(module: str) -> Path | None:
    """The directory of package `module`, found without importing it (nor its parents), so that
    a distribution's configs stay listed and selectable when its code fails to import."""
    locations: list[str] | None = None
    spec = None
    for depth in range(1, module.count(".") + 2):
        spec = importlib.machinery.PathFinder.find_spec(".".join(module.split(".")[:depth]),
                                                        locations)
        if spec is None or not spec.submodule_search_locations:
            return None
        locations = list(spec.submodule_search_locations)
    return Path(locations[0]) if locations else None


def _config_package_error(module: str) -> str:
    """'' when `module` is a package directory Hydra can read configs from."""
    try:
        found = _package_directory(module)
    except Exception as error:  # a broken distribution must not break the search path
        return _one_line(error)
    if found is None or not found.is_dir():
        return f"no package {module!r} to read config files from"
    return ""


def config_contributions() -> list[PluginInfo]:
    """Config packages registered under aga_studio.configs, with an error for unusable ones."""
    rows = []
    for ep in sorted(metadata.entry_points(group=CONFIG_ENTRY_POINT_GROUP), key=lambda e: e.name):
        dist, version = _distribution(ep)
        rows.append(PluginInfo("configs", ep.name, dist, version, ep.value,
                               _config_package_error(ep.value)))
    return rows


def config_group_options() -> dict[str, list[str]]:
    """Each config group of the search path (aga-studio's configs, then every usable config
    package) with its options, sorted, read from the directories as Hydra's config loader reads
    them: a group is a directory, an option a .yaml file in it (Hydra's own `hydra` group left
    out). Hydra is not started, so that `aga-studio --help` costs no composition."""
    roots = [core_config_dir(), *(Path(entry.removeprefix("file://"))
                                  for entry in plugin_config_search_paths())]
    groups: dict[str, set[str]] = {}
    for root in roots:
        for group in sorted(root.iterdir()):
            if group.is_dir() and group.name not in ("__pycache__", "hydra"):
                groups.setdefault(group.name, set()).update(
                    option.stem for option in group.glob("*.yaml") if option.is_file())
    return {group: sorted(options) for group, options in groups.items()}


def plugin_config_search_paths() -> list[str]:
    """Hydra search-path entries contributed by installed distributions (file://DIR of each
    config package, found without importing it); unusable ones are left out (and listed with
    their error by `aga-studio plugins`)."""
    paths = []
    for row in config_contributions():
        directory = None if row.error else _package_directory(row.target)
        if directory is not None:
            paths.append(f"file://{directory}")
    return paths
