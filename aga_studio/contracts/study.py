"""The study kind: what a study declares, and what the runner hands it."""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from aga_studio.contracts.atmosphere import AtmosphereModel
from aga_studio.contracts.base import Plugin, PluginT
from aga_studio.contracts.heating import Material

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd


class Planet(Protocol):
    """The validated planet block."""

    @property
    def name(self) -> str: ...
    @property
    def mu_m3_s2(self) -> float:
        """Gravitational parameter."""
        ...
    @property
    def radius_m(self) -> float:
        """Reference radius of altitudes."""
        ...
    @property
    def rotation_rate_rad_s(self) -> float:
        """Sidereal rotation rate about the pole; negative: retrograde."""
        ...
    @property
    def j2(self) -> float:
        """Second zonal harmonic of gravity, normalized to radius_m."""
        ...
    @property
    def has_atmosphere(self) -> bool:
        """False: a gravity-assist-only body."""
        ...
    @property
    def atmosphere_interface_altitude_m(self) -> float:
        """Top of the atmosphere (without one: the periapsis floor of a gravity assist)."""
        ...
    @property
    def convective_heating(self) -> str | None:
        """The heating plugin's convective correlation for this planet's gas (None: Eq. 7)."""
        ...
    @property
    def radiative_heating(self) -> str | None:
        """The heating plugin's radiative correlation for this planet's gas, 'none': not
        modelled (None: the paper's Earth-air constants)."""
        ...
    @property
    def heliocentric_speed_m_s(self) -> float:
        """Default V_p of flyby studies."""
        ...


class RunOptions(Protocol):
    """The validated run block."""

    @property
    def workers(self) -> int:
        """Worker processes for batch evaluations (1: in this process)."""
        ...
    @property
    def progress(self) -> bool:
        """Show progress bars."""
        ...
    @property
    def resume(self) -> bool:
        """Continue a killed run from its checkpoint."""
        ...
    @property
    def start_method(self) -> str:
        """Multiprocessing start method of the workers: fork, spawn, forkserver."""
        ...
    @property
    def evaluation_timeout_s(self) -> float:
        """Seconds one item of a batch (a design evaluation) may take before its worker is
        killed and the item fails."""
        ...


class StudyContext(Protocol):
    """What the runner hands a study: its validated configuration and the run's services."""

    @property
    def run_dir(self) -> Path: ...
    @property
    def seed(self) -> int: ...
    @property
    def config(self) -> Mapping[str, Any]:
        """The resolved, validated configuration as plain data."""
        ...
    @property
    def planet(self) -> Planet: ...
    @property
    def material(self) -> Material: ...
    @property
    def run_options(self) -> RunOptions: ...
    @property
    def atmosphere(self) -> AtmosphereModel: ...
    @property
    def cache_dir(self) -> Path:
        """Where expensive physics (gas tables) is cached by content hash."""
        ...

    def load_model(self, contract: type[PluginT]) -> PluginT:
        """The plugin the configuration selects for the kind whose contract is `contract` (or a
        subclass of it, e.g. MixtureAtmosphere for the atmosphere kind), with its validated
        params: checked to fulfil `contract`, so the caller needs no isinstance."""

    def model_name(self, kind: str) -> str:
        """The registered name of the plugin selected for a kind (for messages)."""

    def write_table(self, name: str, table: pd.DataFrame,
                    units: Mapping[str, str] | None = None) -> Path:
        """Write RUN_DIR/<name>.parquet atomically with units and provenance."""


class StudyPlugin(Plugin):
    """The contract of the `study` kind: a single study (Study) or a pipeline of studies
    (Pipeline). `aga-studio run +study=NAME` runs either; the runner tells them apart by class."""

    #: names of the tables this study writes (RUN_DIR/<name>.parquet); a pipeline writes none
    tables: ClassVar[tuple[str, ...]] = ()


class Study(StudyPlugin):
    """A study: reads its Params (the ``study`` block of the config) and writes result tables."""
    #: True: the study evaluates points of the design problem and takes a `design` block
    takes_design: ClassVar[bool] = False
    #: the contracts of the models it loads (context.load_model): each kind must be configured
    #: before the run starts, and load_model refuses a kind the study does not declare
    needs: ClassVar[tuple[type[Plugin], ...]] = ()
    #: the planet's atmosphere is loaded without a declaration; False: the study flies through
    #: none (a gravity assist) and runs at a planet without one (planet.has_atmosphere: false),
    #: True: such a planet is refused
    needs_atmosphere: ClassVar[bool] = True
    #: contracts of kinds it may load when configured (a choice of the configuration, e.g. the
    #: refinement's point-mass vehicle): not required before the run, but load_model allows them
    optional_needs: ClassVar[tuple[type[Plugin], ...]] = ()

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        """Checks across blocks before anything runs (the design block against the geometry's
        design variables, bounds against what the models can serve): raise ValueError with a
        message that starts with the key ("design.length_m: ..."). Default: nothing to check."""

    @abstractmethod
    def run(self, context: StudyContext) -> None:
        """Compute and write every table through context.write_table."""
