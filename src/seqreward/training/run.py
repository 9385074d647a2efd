"""One run lifecycle for every environment: :class:`Run`.

A run directory holds::

    config.json      the resolved config, the env id and its module, command line, versions
    metrics.csv      one row per evaluation, rewritten after every evaluation
    summary.json     one schema for every env: task, reward, algo, seed, steps,
                     final_<score>, best_<score>, last3_<score>, wall time, reward share
    checkpoint/      model, replay buffer (off-policy), RNG states, metrics rows; swapped in
                     atomically every ``checkpoint_every`` steps at a rollout boundary
    model.zip        the final model
    tb/              TensorBoard events
    ...              the env's media (policy.gif, ...)

``run(resume=True)`` continues from the last checkpoint with no lost or repeated environment
steps: every rollout is whole episodes, so a checkpoint never splits an episode. Every
checkpoint is also a reseed point: the envs are seeded ``seed + steps done`` and start fresh
episodes there, whether the run goes on or is resumed later, so a resumed run trains on exactly
the transitions an uninterrupted one does (the RNG states of numpy, Python, torch, the model's
action space and SBX's JAX key travel with the checkpoint). An env
subclasses :class:`Run` with what differs: its vector env, its model, its evaluation and media.
The checks of an env's hooks are in :mod:`seqreward.training.contract`, resuming in
:mod:`seqreward.training.resume`.
"""

from __future__ import annotations

import abc
import json
import pickle
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from seqreward.errors import note
from seqreward.io import atomic_write, remove_partial_writes, write_csv, write_json
from seqreward.training.auto_reward import chosen_reward
from seqreward.training.common import (
    AUTO_REWARD,
    check_config_fields,
    configure_threads,
    gradient_updates,
    run_logger,
    run_record,
)
from seqreward.training.contract import apply_env_reward, check_metrics_row, check_model, check_venv
from seqreward.training.resume import (
    check_resume_versions,
    checkpoint_to_resume,
    restore_rng_state,
    rng_state,
)
from seqreward.training.schedule import (
    evaluation_schedule,
    pinned_budget,
    rounding_note,
    score_summary,
)

REQUIRED_HOOKS = ("setup", "make_venv", "new_model", "algorithm", "evaluate")
# The config fields every run reads (``RunConfig`` has them); an env adds its task field.
CONFIG_FIELDS = ("reward", "seed", "steps", "eval_every", "checkpoint_every", "threads")


@dataclass
class RunConfig:
    """The fields every run's config needs; an env's config subclasses it (or has them itself)
    and adds its task field and its own settings. ``__post_init__`` is where a config checks
    itself (raise :class:`~seqreward.errors.UsageError` or ValueError naming the field); this
    one checks the fields :attr:`POSITIVE` and :attr:`NON_NEGATIVE` name (a subclass extends
    them and calls it).

    Attributes:
        reward: a :data:`seqreward.METHODS` name.
        seed: the RNG seed of the run.
        steps: environment steps to train (rounded up to whole rollouts).
        eval_every: environment steps between evaluations.
        checkpoint_every: environment steps between checkpoints (``--resume`` starts there).
        threads: torch and numba threads of the run.
        env_reward_weight: the env's own reward is added to the sequence reward at this
            weight (0: pure imitation; ``reward="env"``: the env's reward alone).
    """

    reward: str = "sdtw+"
    seed: int = 0
    steps: int = 10_000
    eval_every: int = 2_000
    checkpoint_every: int = 10_000
    threads: int = 1
    env_reward_weight: float = 0.0

    #: Fields that must be >= 1 (a subclass adds its own: ``(*RunConfig.POSITIVE, ...)``).
    POSITIVE: ClassVar[tuple[str, ...]] = ("steps", "eval_every", "checkpoint_every", "threads")
    #: Fields that must be >= 0 (a subclass adds its own).
    NON_NEGATIVE: ClassVar[tuple[str, ...]] = ("env_reward_weight",)

    def __post_init__(self) -> None:
        check_config_fields(self)

    @property
    def rollout_steps(self) -> int:
        """Environment steps of one rollout (whole episodes of every env): a subclass defines
        it, e.g. ``n_envs * episode_length``."""
        raise NotImplementedError(f"{type(self).__name__} must define rollout_steps")


class Run(abc.ABC):
    """One training run, resumable: ``run()`` trains to ``config.steps`` and writes the run
    directory. The one place that says what an env's subclass defines.

    Class attributes:
        env, spec: the env's name and its :class:`~seqreward.registry.EnvSpec`;
            :func:`~seqreward.registry.register` sets both (give the name once, there). The
            run reads its task and algorithm through the spec (``EnvSpec.train`` hands it its
            spec too), so a run never looks itself up by name.
        metric_fields: the columns of ``metrics.csv``, the keys :meth:`evaluate` may return;
            they include ``step`` and ``success``.
        summary_scores: the ``metrics.csv`` columns ``summary.json`` summarises as
            ``final_<s>``, ``best_<s>`` and ``last3_<s>`` (default ``("success",)``); the
            report analyses them (an env that declares no ``ReportSpec.scores``).
        lower_is_better: the ``summary_scores`` that are better when lower (a final
            distance): their ``best_`` is the minimum, and the report's probability of
            improvement counts a lower value as better.

    Hooks a subclass must define (abstract: :func:`~seqreward.registry.register` refuses a
    run class that lacks one, naming it):

    * :meth:`setup`: build what the env needs, at least ``self.reward_fn`` (a
      :class:`~seqreward.integration.SequenceReward`); called once per process, before
      :meth:`make_venv`, on a new run and on a resumed one.
    * :meth:`make_venv`: the training VecEnv wrapped in an
      :class:`~seqreward.integration.EpisodeRewardVecEnv` around ``self.reward_fn``: it records
      the frames and scores each finished episode; the run reads its ``ledger``.
    * :meth:`new_model`: a fresh SB3 / SBX model on that venv, seeded with ``config.seed``,
      with the sequence buffer (``SequenceReplayBuffer`` or ``SequenceRolloutBuffer``) on
      ``venv.ledger``, ``tensorboard_log=self.out / "tb"`` (the run sets one logger there for
      all its ``learn`` calls: :func:`~seqreward.training.common.run_logger`).
    * :meth:`algorithm`: the model's class, to load checkpoints with (``SAC``, ``PPO``, ...).
    * :meth:`evaluate`: one evaluation of the current policy, a metrics row: a dict with
      ``step`` (the given step) and ``success`` (a float, the env's own success measure that
      the report analyses), plus any other ``metric_fields``; no wall-clock columns.

    Optional hooks: :meth:`load_kwargs`, :meth:`callbacks`, :meth:`summary_extra`,
    :meth:`write_media`, :meth:`replay_capacity`, and a reward switch (:meth:`switch_step`,
    :meth:`final_reward_fn`, :meth:`restart_steps`).

    The config needs the fields of :data:`CONFIG_FIELDS` (``reward``, ``seed``, ``steps``,
    ``eval_every``, ``checkpoint_every``, ``threads``: :class:`RunConfig` has them), the env's
    task field (``EnvSpec.task_field``, ``task`` by default), its algorithm field
    (``EnvSpec.algo_field``, ``algo`` by default; None for an env with one algorithm) and a
    ``rollout_steps`` property (env steps of one rollout of whole episodes); ``late_evals``,
    ``device`` and ``env_reward_weight`` are optional. :func:`~seqreward.registry.register`
    checks all of it and names what is missing.
    """

    env: ClassVar[str]
    spec: ClassVar[Any] = None
    metric_fields: ClassVar[Sequence[str]]
    summary_scores: ClassVar[Sequence[str]] = ("success",)
    lower_is_better: ClassVar[Sequence[str]] = ()

    def __init__(
        self, config: Any, out: str | Path, progress: bool = True, spec: Any = None
    ) -> None:
        self.spec = spec or type(self).spec  # None: unregistered (task and algo unknown)
        self.config = config
        self.requested_reward: str = config.reward  # "auto" stays here; config gets the choice
        self.out = Path(out)
        self.progress = progress
        self.rows: list[dict[str, Any]] = []
        self.started = time.perf_counter()
        self.elapsed_before = 0.0
        self.reward_fn: Any = None
        self.ledger: Any = None

    # -- what an env defines --------------------------------------------------------------------

    @property
    def task(self) -> str:
        return self._spec().task_of(self.config)

    @abc.abstractmethod
    def setup(self) -> None:
        """Build what the run needs before its env: at least ``self.reward_fn``."""

    @abc.abstractmethod
    def make_venv(self) -> Any:
        """The training VecEnv: an :class:`~seqreward.integration.EpisodeRewardVecEnv`."""

    @abc.abstractmethod
    def new_model(self, venv: Any) -> Any:
        """A fresh SB3 / SBX model on ``venv``, seeded with ``config.seed``."""

    @abc.abstractmethod
    def algorithm(self) -> type:
        """The model class (for loading checkpoints)."""

    @abc.abstractmethod
    def evaluate(self, model: Any, step: int) -> dict[str, Any]:
        """One evaluation: a metrics row (``step``, ``success``, ...; no wall-clock columns)."""

    def load_kwargs(self, venv) -> dict[str, Any]:
        """Further ``algorithm().load`` arguments (e.g. a rollout buffer's ledger)."""
        return {}

    def callbacks(self) -> list:
        """SB3 callbacks for every ``learn`` call."""
        return []

    def summary_extra(self, model) -> dict[str, Any]:
        """Env-specific summary entries."""
        return {}

    def write_media(self, model) -> None:  # noqa: B027 - optional: no media by default
        """Videos and figures of the final policy."""

    def switch_step(self) -> int | None:
        """The env step at which training switches from ``self.reward_fn`` to
        :meth:`final_reward_fn` (a pretraining reward, then the run's own), or None (one
        reward). A whole number of rollouts, so that no episode is running across it."""
        return None

    def final_reward_fn(self):
        """The reward after :meth:`switch_step`."""
        raise NotImplementedError

    def restart_steps(self) -> int:
        """Steps of uniform random actions after the switch (exploration restarted)."""
        return 0

    def _use_final_reward(self, venv) -> None:
        self.reward_fn = self.final_reward_fn()
        venv.reward_fn = self.reward_fn

    def _switch_reward(self, model, venv) -> None:
        """At :meth:`switch_step`: the final reward, an empty replay buffer (its transitions
        carry the old reward), and random actions for :meth:`restart_steps` before updates."""
        self._use_final_reward(venv)
        if getattr(model, "replay_buffer", None) is not None:
            model.replay_buffer.empty(venv.ledger)
        if hasattr(model, "learning_starts"):
            model.learning_starts = model.num_timesteps + self.restart_steps()

    # -- checkpoints ----------------------------------------------------------------------------

    @property
    def checkpoint_dir(self) -> Path:
        return self.out / "checkpoint"

    def _write_metrics(self) -> None:
        fields = [*self.metric_fields, "wall_seconds", "steps_per_second"]
        write_csv(self.out / "metrics.csv", self.rows, fields)

    def save_checkpoint(self, model) -> None:
        """Model, replay buffer, RNG states and metrics, swapped in as one directory."""
        tmp = self.out / ".checkpoint.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        model.save(tmp / "model.zip")
        if getattr(model, "replay_buffer", None) is not None:
            model.save_replay_buffer(tmp / "replay_buffer.pkl")
        state = {
            "rng": rng_state(model),
            "rows": self.rows,
            "elapsed": self.elapsed_before + time.perf_counter() - self.started,
            "reward_seconds": self.ledger.seconds,
            "num_timesteps": model.num_timesteps,
            "episode_scale": getattr(self.reward_fn, "episode_scale", None),  # first-episode rule
        }
        (tmp / "state.pkl").write_bytes(pickle.dumps(state))
        old = self.out / ".checkpoint.old"
        shutil.rmtree(old, ignore_errors=True)
        if self.checkpoint_dir.exists():
            self.checkpoint_dir.rename(old)
        tmp.rename(self.checkpoint_dir)
        shutil.rmtree(old, ignore_errors=True)
        self._write_metrics()

    def replay_capacity(self) -> int | None:
        """The replay buffer size a resumed run grows its buffer to (None: no replay buffer)."""
        return None

    def load_checkpoint(self, venv):
        device = getattr(self.config, "device", "cpu")
        model = self.algorithm().load(
            self.checkpoint_dir / "model.zip", env=venv, device=device, **self.load_kwargs(venv)
        )
        if (self.checkpoint_dir / "replay_buffer.pkl").is_file():
            model.load_replay_buffer(self.checkpoint_dir / "replay_buffer.pkl")
            model.replay_buffer.attach(venv.ledger)
            capacity = self.replay_capacity()
            if capacity is not None:  # the rule for the new budget
                model.replay_buffer.grow(capacity)
                model.buffer_size = model.replay_buffer.buffer_size * model.replay_buffer.n_envs
        state = pickle.loads((self.checkpoint_dir / "state.pkl").read_bytes())
        switch = self.switch_step()
        if switch is not None and state["num_timesteps"] >= switch:  # past the switch already
            self._use_final_reward(venv)
        restore_rng_state(state["rng"], model)
        self.rows = state["rows"]
        self.elapsed_before = state["elapsed"]
        venv.ledger.seconds = state["reward_seconds"]
        if state.get("episode_scale") is not None:  # the factor fixed by the first run's episode
            self.reward_fn.episode_scale = state["episode_scale"]
        return model

    # -- the run --------------------------------------------------------------------------------

    def _record(self, row: dict[str, Any]) -> dict[str, Any]:
        check_metrics_row(type(self), row)
        wall = self.elapsed_before + time.perf_counter() - self.started
        row["wall_seconds"] = round(wall, 2)
        row["steps_per_second"] = round(row["step"] / wall, 1) if wall > 0 else 0.0
        self.rows.append(row)
        self._write_metrics()
        return row

    def run(self, resume: bool = False) -> dict[str, Any]:
        """Train to ``config.steps`` (``resume``: from the last checkpoint, when there is one)
        and write the run directory; returns the summary."""
        configure_threads(self.config.threads)
        self.out.mkdir(parents=True, exist_ok=True)
        remove_partial_writes(self.out)  # a killed process's half-written metrics.csv and such
        if self.config.reward == AUTO_REWARD:
            self.config = chosen_reward(self, resume)
        self.setup()
        venv = self.make_venv()
        try:  # a run that fails leaves no env processes behind (a sweep may train on after it)
            return self._train(venv, resume)
        finally:
            venv.close()

    def _train(self, venv, resume: bool) -> dict[str, Any]:
        """:meth:`run`'s work on ``venv``: start or resume the model, train it to the budget
        (evaluations and checkpoints on the way), then write the final records."""
        check_venv(type(self), venv)
        apply_env_reward(self.config, venv)
        self.ledger = venv.ledger
        model, resumed = self._start_or_resume(venv, resume)
        self.started = time.perf_counter()
        rounding = rounding_note(self.config)
        if rounding is not None:  # learn() collects whole rollouts: say what the run will train
            note(rounding)
        self._train_to_budget(model, venv, resumed)
        return self._finish(model, venv)

    def _start_or_resume(self, venv, resume: bool) -> tuple[Any, bool]:
        """``(model, resumed)``: the last checkpoint's model when ``resume`` finds one, else a
        new one, seeded, with ``config.json`` written."""
        from stable_baselines3.common.utils import set_random_seed

        c = self.config
        found = checkpoint_to_resume(self.out) if resume else None
        if found is not None and found != self.checkpoint_dir:
            found.rename(self.checkpoint_dir)  # killed between the swap's two renames: the last one
        if found is not None:
            check_resume_versions(self.out)
            model = self.load_checkpoint(venv)
            self._reseed(model, venv)
            return model, True
        if resume:  # stopped before its first checkpoint: nothing trained is lost
            note(f"{self.out} has no checkpoint to resume from yet: training from step 0.")
            saved = self.out / "config.json"
            if saved.is_file():  # an auto run resumed by its chosen reward stays an auto run
                requested = json.loads(saved.read_text()).get("requested_reward")
                self.requested_reward = requested or self.requested_reward
        set_random_seed(c.seed)
        venv.seed(c.seed)
        model = self.new_model(venv)
        check_model(type(self), model)
        write_json(self.out / "config.json", run_record(self.env, c, self.requested_reward))
        return model, False

    def _train_to_budget(self, model: Any, venv, resumed: bool) -> None:
        """``learn`` in chunks to ``config.steps``: an evaluation at each scheduled step (a
        metrics row and its TensorBoard scalars), the reward switch where there is one, and a
        checkpoint after each chunk; one TensorBoard logger and one progress bar throughout."""
        from tqdm.auto import tqdm

        c = self.config
        rollout = c.rollout_steps
        chunk = max(rollout, -(-c.checkpoint_every // rollout) * rollout)
        schedule = evaluation_schedule(c.steps, c.eval_every, getattr(c, "late_evals", 0))

        def after(step: int) -> int:  # the first scheduled evaluation past ``step``
            return next((s for s in schedule if s > step), c.steps + 1)

        next_eval = after(model.num_timesteps)
        logger = run_logger(model, self.out / "tb", self.algo, resumed)  # every learn()'s
        bar = tqdm(
            total=c.steps,
            initial=model.num_timesteps,
            disable=not self.progress,
            desc=f"{self.task} {c.reward} s{c.seed}",
            unit="step",
            leave=None,  # kept alone (train), gone when nested under a sweep's bar
        )
        try:
            callbacks = [pinned_budget(c.steps), *self.callbacks()]
            switch = self.switch_step()
            while model.num_timesteps < c.steps:
                target = min(c.steps, model.num_timesteps + chunk)
                if switch is not None and model.num_timesteps < switch:
                    target = min(target, switch)
                while model.num_timesteps < target:
                    before = model.num_timesteps
                    model.learn(
                        total_timesteps=min(target, next_eval) - model.num_timesteps,
                        reset_num_timesteps=model.num_timesteps == 0,  # episode counters
                        callback=callbacks,
                    )
                    bar.update(model.num_timesteps - before)
                    if model.num_timesteps >= next_eval:
                        row = self._record(self.evaluate(model, model.num_timesteps))
                        for key in ("success", *self.summary_scores):
                            if row.get(key, "") != "":
                                model.logger.record(f"eval/{key}", row[key])
                        model.logger.dump(model.num_timesteps)
                        bar.set_postfix(success=f"{row['success']:.2f}")
                        next_eval = after(model.num_timesteps)
                if model.num_timesteps == switch:
                    self._switch_reward(model, venv)  # before the checkpoint: a resume starts there
                self.save_checkpoint(model)
                self._reseed(model, venv)  # as a resumed run does: the two go on identically
        finally:  # a failed run leaves no progress bar or TensorBoard writer behind
            bar.close()
            logger.close()

    def _finish(self, model: Any, venv) -> dict[str, Any]:
        """The final evaluation (unless the last scheduled one was it), ``model.zip``, the
        media and ``summary.json``; returns the summary."""
        c = self.config
        if not self.rows or self.rows[-1]["step"] != model.num_timesteps:
            self._record(self.evaluate(model, model.num_timesteps))
        atomic_write(self.out / "model.zip", model.save)  # a killed save leaves no half zip
        wall = self.elapsed_before + time.perf_counter() - self.started
        self.write_media(model)
        summary = {
            "env": self.env,
            "task": self.task,
            "reward": c.reward,
            "algo": self.algo,
            "seed": c.seed,
            "steps": int(model.num_timesteps),
            "updates": gradient_updates(model),
            **score_summary(self.rows, self.summary_scores, self.lower_is_better),
            **self.summary_extra(model),
            "wall_seconds": round(wall, 1),
            "steps_per_second": round(model.num_timesteps / wall, 1),
            "reward_seconds": round(venv.ledger.seconds, 2),
            "reward_share": round(venv.ledger.seconds / wall, 4),
        }
        write_json(self.out / "summary.json", summary)
        return summary

    def _reseed(self, model, venv) -> None:
        """A reseed point (after a checkpoint, on resume): envs seeded ``seed + steps done``;
        the next ``learn`` starts fresh episodes (the last ones ended at this boundary)."""
        venv.seed(self.config.seed + model.num_timesteps)
        model._last_obs = None

    @property
    def algo(self) -> str:
        return self._spec().algo_of(self.config)

    def _spec(self) -> Any:
        if self.spec is None:
            raise TypeError(
                f"{type(self).__name__} is not registered: seqreward.registry.register("
                f"EnvSpec(..., run_class={type(self).__name__})) first, or pass spec=."
            )
        return self.spec
