"""Optimizer plugins: SMS-EMOA (the default of the pareto study), the paper's particle swarm
(MOPSO) and NSGA-II through optuna."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import Field

from aga_studio.contracts import Optimizer, PluginParams

if TYPE_CHECKING:  # each engine is imported when it is created (optuna's import is slow)
    from aga_studio.optim.mopso import MOPSO
    from aga_studio.optim.nsga2 import NSGA2
    from aga_studio.optim.smsemoa import SMSEMOA


class MopsoParams(PluginParams):
    particles: int = Field(50, ge=2, le=10000, description="swarm size = batch per iteration")
    archive_size: int = Field(100, ge=2, le=100000, description="bounded non-dominated archive")
    inertia: tuple[float, float] = Field((0.1, 0.5), description="w drawn in [min, max]")
    acceleration: tuple[float, float] = Field((1.5, 2.5), description="c1, c2 drawn in range")
    velocity_limit: float = Field(0.5, gt=0, le=1, description="|v| <= limit x bound width")
    mutation_fraction: float = Field(0.15, ge=0, le=1, description="turbulence share per step")
    mutation_eta: float = Field(20.0, gt=0, description="polynomial-mutation index")


class MopsoOptimizer(Optimizer):
    """Constrained multi-objective particle swarm (paper section IV)."""

    Params = MopsoParams
    params: MopsoParams
    summary = "constrained MOPSO: crowding-bounded archive, leaders from sparse regions"

    def create(self, lower, upper, n_objectives, seed, state_dir: Path) -> MOPSO:
        from aga_studio.optim.mopso import MOPSO, MOPSOConfig

        p = self.params
        return MOPSO(lower, upper, n_objectives, MOPSOConfig(
            n_particles=p.particles, archive_size=p.archive_size, seed=seed,
            w_min=p.inertia[0], w_max=p.inertia[1], c_min=p.acceleration[0],
            c_max=p.acceleration[1], velocity_limit=p.velocity_limit,
            mutation_fraction=p.mutation_fraction, mutation_eta=p.mutation_eta))


class Nsga2Params(PluginParams):
    population: int = Field(50, ge=2, le=10000, description="population = batch per generation")
    crossover: Literal["sbx", "uniform"] = "sbx"
    crossover_prob: float = Field(0.9, ge=0, le=1)
    mutation_eta: float = Field(20.0, gt=0, description="polynomial-mutation index")
    journal: bool = Field(False, description="also append every generation to an optuna "
                          "journal file, optimizer_state/optuna.log, for optuna's own tools "
                          "(optuna-dashboard); ~1 ms of CPU a trial. The run's checkpoint, "
                          "as the swarm's, is what resumes it either way")


class Nsga2Optimizer(Optimizer):
    """NSGA-II by optuna's NSGAIISampler, asked and told in whole generations on an in-memory
    study of the last generation and its parents (checkpointed per generation as the swarm is);
    with `journal` every told generation is also appended to an optuna journal file
    (optimizer_state/optuna.log) that optuna's own tools open."""

    Params = Nsga2Params
    params: Nsga2Params
    summary = "NSGA-II (optuna NSGAIISampler), ask-and-tell in batches, optuna journal file"

    def create(self, lower, upper, n_objectives, seed, state_dir: Path) -> NSGA2:
        from aga_studio.optim.nsga2 import NSGA2, NSGA2Config

        p = self.params
        return NSGA2(lower, upper, n_objectives, NSGA2Config(
            population_size=p.population, seed=seed, crossover=p.crossover,
            crossover_prob=p.crossover_prob, mutation_eta=p.mutation_eta),
            storage=Path(state_dir) / "optuna.log" if p.journal else None)


class SmsemoaParams(PluginParams):
    population: int = Field(50, ge=2, le=10000, description="designs kept for breeding")
    batch: int = Field(50, ge=2, le=10000, description="offspring evaluated per iteration")
    archive_size: int = Field(200, ge=2, le=100000, description="the front: non-dominated "
                              "designs found, reduced by hypervolume contribution")
    de_weight: float = Field(0.5, gt=0, le=2, description="DE's F (difference-vector scale)")
    de_crossover: float = Field(0.5, ge=0, le=1, description="DE's CR (share of variables "
                                "from the mutant)")
    mutation_eta: float = Field(20.0, gt=0, description="polynomial-mutation index")


class SmsemoaOptimizer(Optimizer):
    """SMS-EMOA in batches: survival by the hypervolume each design adds to its front,
    differential-evolution offspring."""

    Params = SmsemoaParams
    params: SmsemoaParams
    summary = "SMS-EMOA: (mu + lambda) survival by hypervolume contribution, DE offspring"

    def create(self, lower, upper, n_objectives, seed, state_dir: Path) -> SMSEMOA:
        from aga_studio.optim.smsemoa import SMSEMOA, SMSEMOAConfig

        p = self.params
        return SMSEMOA(lower, upper, n_objectives, SMSEMOAConfig(
            population_size=p.population, batch_size=p.batch, archive_size=p.archive_size,
            seed=seed, de_weight=p.de_weight, de_crossover=p.de_crossover,
            mutation_eta=p.mutation_eta))
