"""NSGA-II through optuna's ``NSGAIISampler``, behind the same batch ask/tell contract as MOPSO.

- One generation = ``population_size`` trials asked at once (``study.ask`` with fixed float
  distributions ``x0 .. x{D-1}``), evaluated as one batch, then told one by one.
- Constraints use the supported optuna >= 5 way: ``trial.set_constraint("violation", v)`` before
  ``study.tell`` (the sampler's ``constraints_func`` argument is deprecated in optuna 5). optuna's
  constrained dominance then ranks feasible before infeasible and infeasible by violation.
  Infeasible rows whose objectives are NaN are told as +inf (optuna refuses NaN; their
  objectives never matter, constrained dominance compares their violations).
- The sampler works on an in-memory study (optuna's RDB storage costs ~10 ms of SQLAlchemy per
  trial access, and the sampler rereads the trials on every ask). With ``storage=path`` every
  told generation is also copied (``add_trials``) into an optuna RDB sqlite study, which optuna's
  own tools open (``optuna.load_study``, optuna-dashboard); reopening that file resumes the run.
- Determinism: optuna's sampler keeps its random state in memory only, so a sampler freshly
  seeded from ``(seed, generation)`` is installed before each generation is asked. The next batch
  then depends only on the completed trials, which are the state: ``state_dict()`` holds them as
  arrays, the sqlite file holds them as trials (user attributes ``generation`` and ``slot``).
"""

from __future__ import annotations

import dataclasses
import json
import os
import sqlite3
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.distributions import FloatDistribution
from optuna.samplers import NSGAIISampler
from optuna.samplers.nsgaii import PolynomialMutation, SBXCrossover, UniformCrossover
from optuna.trial import TrialState

from aga_studio.optim.metrics import nondominated_mask, unique_rows
from aga_studio.optim.state import check_batch, check_bounds

_GENERATION_ATTR = "generation"
_SLOT_ATTR = "slot"
_CONSTRAINT_KEY = "violation"
_META_ATTR = "aga_optim"


@dataclass(frozen=True)
class NSGA2Config:
    population_size: int = 50
    seed: int = 0
    crossover: str = "sbx"  # "sbx" (simulated binary) or "uniform" (optuna's default)
    crossover_prob: float = 0.9
    sbx_eta: float | None = None  # None: optuna's default, 20 for multi-objective studies
    mutation_eta: float | None = 20.0  # polynomial mutation; None: optuna's random resampling
    mutation_prob: float | None = None  # per variable; None: 1 / D
    study_name: str = "nsga2"

    def __post_init__(self) -> None:
        if self.population_size < 2:
            raise ValueError("population_size must be >= 2")
        if self.crossover not in ("sbx", "uniform"):
            raise ValueError(f"crossover must be 'sbx' or 'uniform', not {self.crossover!r}")


class FixedSpaceNSGAIISampler(NSGAIISampler):
    """NSGAIISampler told the search space instead of inferring it from every stored trial.

    All trials share the same fixed distributions, and a fresh sampler per generation would
    otherwise rescan (and deep-copy) the whole history on its first ask. (optuna keys the
    generation system attribute by class name: "FixedSpaceNSGAIISampler:generation".)
    """

    def __init__(self, search_space: dict[str, FloatDistribution], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._fixed_search_space = search_space

    def infer_relative_search_space(
        self, study: optuna.Study, trial: optuna.trial.FrozenTrial
    ) -> dict[str, FloatDistribution]:
        return dict(self._fixed_search_space)


def generation_seed(seed: int, generation: int) -> int:
    """A 32-bit seed for one generation's sampler, independent across generations."""
    return int(np.random.SeedSequence([seed, generation]).generate_state(1)[0])


class NSGA2:
    """optuna NSGA-II with the batch ask/tell contract of :mod:`aga_studio.optim.state`."""

    kind = "nsga2"

    def __init__(
        self,
        lower: np.ndarray,
        upper: np.ndarray,
        n_objectives: int,
        config: NSGA2Config | None = None,
        storage: str | os.PathLike[str] | None = None,
        sync_every: int = 1,
    ) -> None:
        """``storage``: path of an sqlite file, created or reopened (then the run resumes from
        its trials); None keeps everything in memory. ``sync_every``: copy the told trials into
        it every that many generations (0: only when ``sync_storage()`` is called); optuna's RDB
        storage takes ~12 ms per trial of 8 variables, so a long run may prefer to sync less
        often, or once at the end, and resume from ``state_dict()`` checkpoints."""
        self.lower, self.upper = check_bounds(lower, upper)
        self.n_objectives = int(n_objectives)
        self.config = config or NSGA2Config()
        self.storage_path = None if storage is None else str(Path(storage).resolve())
        self.sync_every = int(sync_every)
        self.names = [f"x{j}" for j in range(len(self.lower))]
        self.distributions = {
            name: FloatDistribution(float(lo), float(hi))
            for name, lo, hi in zip(self.names, self.lower, self.upper, strict=True)
        }
        self._pending: list[optuna.trial.Trial] | None = None
        self._pending_x: np.ndarray | None = None
        self.storage_study = self._open_storage_study()
        if self.storage_study is not None:
            self._rebuild(*self._trial_arrays(self.storage_study, whole_generations=True))
        else:
            self._rebuild(*self._empty_arrays())

    @property
    def storage_url(self) -> str | None:
        return None if self.storage_path is None else f"sqlite:///{self.storage_path}"

    # -- ask / tell -------------------------------------------------------------------------

    def ask(self) -> np.ndarray:
        """The next generation's designs, (population_size, D). Repeated calls before tell()
        return the same batch."""
        if self._pending_x is None:
            self.study.sampler = self._make_sampler(self.iteration)
            trials = []
            for slot in range(self.config.population_size):
                trial = self.study.ask(self.distributions)
                trial.set_user_attr(_GENERATION_ATTR, self.iteration)
                trial.set_user_attr(_SLOT_ATTR, slot)
                trials.append(trial)
            self._pending = trials
            self._pending_x = np.array([[t.params[n] for n in self.names] for t in trials])
        return self._pending_x.copy()

    def tell(self, X: np.ndarray, F: np.ndarray, violation: np.ndarray) -> None:
        """Record the evaluated batch returned by the last ask()."""
        if self._pending_x is None or self._pending is None:
            raise RuntimeError("tell() without a pending ask()")
        X, F, violation = check_batch(X, F, violation, self.n_objectives)
        if not np.array_equal(X, self._pending_x):
            raise ValueError("tell() got a batch other than the one ask() returned")
        F = np.where(violation[:, None] > 0.0, np.where(np.isnan(F), np.inf, F), F)
        for trial, f, v in zip(self._pending, F, violation, strict=True):
            trial.set_constraint(_CONSTRAINT_KEY, float(v))
            self.study.tell(trial, [float(x) for x in f])
        self._merge_front(X, F, violation)
        self._pending = self._pending_x = None
        self.iteration += 1
        self.n_evaluations += len(X)
        if self.sync_every > 0 and self.iteration % self.sync_every == 0:
            self.sync_storage()

    def front(self) -> tuple[np.ndarray, np.ndarray]:
        """Feasible non-dominated (X, F) among all evaluated trials, duplicates removed,
        sorted by the objectives (lexicographic)."""
        order = np.lexsort(self._front_f.T[::-1]) if len(self._front_f) else []
        return self._front_x[order].copy(), self._front_f[order].copy()

    def sync_storage(self) -> None:
        """Copy the told trials the sqlite study lacks into it (no-op in memory)."""
        if self.storage_study is None:
            return
        missing = [
            t for t in self.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            if (t.user_attrs[_GENERATION_ATTR], t.user_attrs[_SLOT_ATTR]) not in self._stored
        ]
        self.storage_study.add_trials(missing)
        self._stored.update(
            (t.user_attrs[_GENERATION_ATTR], t.user_attrs[_SLOT_ATTR]) for t in missing
        )

    # -- internals --------------------------------------------------------------------------

    def _make_sampler(self, generation: int) -> NSGAIISampler:
        cfg = self.config
        with warnings.catch_warnings():
            # SBXCrossover / PolynomialMutation are flagged experimental by optuna.
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            if cfg.crossover == "sbx":
                crossover = SBXCrossover(eta=cfg.sbx_eta)
            else:
                crossover = UniformCrossover()
            mutation = None if cfg.mutation_eta is None else PolynomialMutation(cfg.mutation_eta)
            return FixedSpaceNSGAIISampler(
                self.distributions,
                population_size=cfg.population_size,
                seed=generation_seed(cfg.seed, generation),
                crossover=crossover,
                crossover_prob=cfg.crossover_prob,
                mutation=mutation,
                mutation_prob=cfg.mutation_prob,
            )

    def _meta(self) -> dict[str, Any]:
        return {
            "config": json.loads(json.dumps(dataclasses.asdict(self.config))),
            "lower": self.lower.tolist(),
            "upper": self.upper.tolist(),
            "n_objectives": self.n_objectives,
        }

    def _open_storage_study(self) -> optuna.Study | None:
        if self.storage_path is None:
            self._stored: set[tuple[int, int]] = set()
            return None
        path = self.storage_path
        Path(path).parent.mkdir(parents=True, exist_ok=True)

        def connect() -> sqlite3.Connection:
            # WAL + synchronous=NORMAL: a commit no longer waits for fsync; a killed process
            # still loses nothing committed (only a power cut could lose the last ones).
            connection = sqlite3.connect(path, check_same_thread=False)
            connection.execute("PRAGMA journal_mode=WAL")
            connection.execute("PRAGMA synchronous=NORMAL")
            return connection

        rdb = optuna.storages.RDBStorage(f"sqlite:///{path}", engine_kwargs={"creator": connect})
        study = optuna.create_study(
            storage=rdb,
            study_name=self.config.study_name,
            directions=["minimize"] * self.n_objectives,
            load_if_exists=True,
        )
        # The configuration lives in the storage too, so reopening it with another one fails
        # loudly instead of silently mixing runs.
        stored = study.user_attrs.get(_META_ATTR)
        if stored is None:
            study.set_user_attr(_META_ATTR, self._meta())
        elif stored != self._meta():
            raise ValueError(f"{path} holds a study made with {stored}, not {self._meta()}")
        self._stored = {
            (t.user_attrs[_GENERATION_ATTR], t.user_attrs[_SLOT_ATTR])
            for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
        }
        return study

    def _empty_arrays(self) -> tuple[np.ndarray, ...]:
        d, k = len(self.names), self.n_objectives
        return np.zeros((0, d)), np.zeros((0, k)), np.zeros(0), np.zeros(0, dtype=np.int64)

    def _trial_arrays(
        self, study: optuna.Study, whole_generations: bool
    ) -> tuple[np.ndarray, ...]:
        """(X, F, violation, generation) of the completed trials, ordered by (generation, slot);
        with ``whole_generations``, only the leading generations that are complete."""
        trials = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
        trials = sorted(trials, key=lambda t: (t.user_attrs[_GENERATION_ATTR],
                                               t.user_attrs[_SLOT_ATTR]))
        if whole_generations:
            n = self.config.population_size
            counts: dict[int, int] = {}
            for t in trials:
                g = t.user_attrs[_GENERATION_ATTR]
                counts[g] = counts.get(g, 0) + 1
            g = 0
            while counts.get(g, 0) == n:
                g += 1
            trials = [t for t in trials if t.user_attrs[_GENERATION_ATTR] < g]
        if not trials:
            return self._empty_arrays()
        X = np.array([[t.params[n] for n in self.names] for t in trials])
        F = np.array([t.values for t in trials], dtype=float)
        violation = np.array([t.constraints[_CONSTRAINT_KEY] for t in trials], dtype=float)
        generation = np.array([t.user_attrs[_GENERATION_ATTR] for t in trials], dtype=np.int64)
        return X, F, violation, generation

    def _rebuild(
        self, X: np.ndarray, F: np.ndarray, violation: np.ndarray, generation: np.ndarray
    ) -> None:
        """A fresh in-memory working study holding exactly these completed trials."""
        n = self.config.population_size
        if len(generation) % n or not np.array_equal(generation, np.arange(len(generation)) // n):
            raise ValueError("trials must make up whole generations 0, 1, ... in order")
        self.study = optuna.create_study(
            directions=["minimize"] * self.n_objectives,
            study_name=self.config.study_name,
            sampler=self._make_sampler(0),
        )
        key = FixedSpaceNSGAIISampler._get_generation_key()  # what the sampler groups by
        trials = []
        for i, (x, f, v, g) in enumerate(zip(X, F, violation, generation, strict=True)):
            trials.append(optuna.trial.create_trial(
                params={name: float(xi) for name, xi in zip(self.names, x, strict=True)},
                distributions=self.distributions,
                values=[float(fi) for fi in f],
                constraints={_CONSTRAINT_KEY: float(v)},
                user_attrs={_GENERATION_ATTR: int(g), _SLOT_ATTR: i % n},
                system_attrs={key: int(g)},
            ))
        self.study.add_trials(trials)
        self.iteration = len(generation) // n
        # optuna caches each generation's parents in the study when that generation is first
        # asked, and hands the first trial the selection order but later ones trial order.
        # Caching them again in the same sequence makes the next selection see the same
        # ordering as in the uninterrupted run (else its first child can differ).
        for g in range(1, self.iteration):
            self.study.sampler.get_parent_population(self.study, g)
        self.n_evaluations = len(generation)
        self._pending = self._pending_x = None
        self._front_x = np.zeros((0, len(self.names)))
        self._front_f = np.zeros((0, self.n_objectives))
        self._merge_front(X, F, violation)

    def _merge_front(self, X: np.ndarray, F: np.ndarray, violation: np.ndarray) -> None:
        # Kept incrementally (front first, so the earliest of equal objective vectors stays),
        # which gives the same set as filtering every completed trial at once.
        feasible = violation <= 0.0
        pool_x = np.vstack([self._front_x, X[feasible]])
        pool_f = np.vstack([self._front_f, F[feasible]])
        keep = np.flatnonzero(nondominated_mask(pool_f))
        keep = keep[unique_rows(pool_f[keep])]
        self._front_x, self._front_f = pool_x[keep], pool_f[keep]

    # -- checkpoint -------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        """Config, progress and every completed trial as arrays (X, F with +inf for NaN
        objectives of infeasible rows, violation, generation)."""
        X, F, violation, generation = self._trial_arrays(self.study, whole_generations=False)
        return {
            "kind": self.kind,
            **self._meta(),
            "lower": self.lower.copy(),
            "upper": self.upper.copy(),
            "iteration": self.iteration,
            "n_evaluations": self.n_evaluations,
            "storage": self.storage_path,
            "trials_x": X,
            "trials_f": F,
            "trials_violation": violation,
            "trials_generation": generation,
        }

    def load_state(self, state: dict[str, Any]) -> None:
        """Continue from a state_dict(); the sqlite study, if any, is topped up to match."""
        if state.get("kind") != self.kind:
            raise ValueError(f"not a {self.kind} state: kind={state.get('kind')!r}")
        saved = {
            "config": json.loads(json.dumps(state["config"])),
            "lower": np.asarray(state["lower"], dtype=float).tolist(),
            "upper": np.asarray(state["upper"], dtype=float).tolist(),
            "n_objectives": int(state["n_objectives"]),
        }
        if saved != self._meta():
            raise ValueError(f"checkpoint made with {saved}, not {self._meta()}")
        self._rebuild(
            np.asarray(state["trials_x"], dtype=float).reshape(-1, len(self.names)),
            np.asarray(state["trials_f"], dtype=float).reshape(-1, self.n_objectives),
            np.asarray(state["trials_violation"], dtype=float),
            np.asarray(state["trials_generation"], dtype=np.int64),
        )
        if self.iteration != int(state["iteration"]):
            raise ValueError("checkpoint trials do not make up its number of generations")
        self.sync_storage()

    @classmethod
    def from_state(
        cls, state: dict[str, Any], storage: str | os.PathLike[str] | None = None,
        sync_every: int = 1,
    ) -> NSGA2:
        """A new optimizer continuing from ``state`` (storage: the sqlite file to keep in sync,
        by default the one the state was made with)."""
        storage = state["storage"] if storage is None else storage
        opt = cls(state["lower"], state["upper"], int(state["n_objectives"]),
                  NSGA2Config(**state["config"]), storage=storage,
                  sync_every=sync_every)
        opt.load_state(state)
        return opt
