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
:func:`read_run` is the one reader of run directories.
"""

from __future__ import annotations

import abc
import json
import os
import pickle
import random
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from seqreward.errors import UsageError, note
from seqreward.io import read_csv_rows, remove_partial_writes, write_csv, write_json
from seqreward.training.common import (
    ENV_REWARD,
    configure_threads,
    gradient_updates,
    run_record,
    versions,
)


def evaluation_schedule(steps: int, eval_every: int, late_evals: int = 0) -> list[int]:
    """The env steps after which a run evaluates (each at the next rollout boundary): every
    ``eval_every``, ``late_evals`` more spread evenly over the last ``eval_every``, and the end."""
    regular = range(eval_every, steps + 1, eval_every)
    span = min(eval_every, steps)
    late = (steps - span * j // (late_evals + 1) for j in range(1, late_evals + 1))
    return sorted({*regular, *(s for s in late if s > 0), steps})


def rounding_note(config: Any) -> str | None:
    """What a run of ``config`` trains when its ``steps`` is not a whole number of rollouts
    (``learn`` collects whole rollouts), or None when it is."""
    rollout = config.rollout_steps
    rounded = -(-config.steps // rollout) * rollout
    if rounded == config.steps:
        return None
    near = " and ".join(str(b) for b in (rounded - rollout, rounded) if b > 0)
    return (
        f"steps={config.steps} is not a whole number of rollouts ({rollout} env steps each, "
        f"every env's episode); the run trains {rounded} steps (whole-rollout budgets near "
        f"it: {near})."
    )


def score_summary(
    rows: Sequence[dict[str, Any]], scores: Sequence[str], lower_is_better: Sequence[str] = ()
) -> dict[str, float]:
    """``final_<s>``, ``best_<s>`` and ``last3_<s>`` (the mean of the last three evaluations) of
    each score column ``s`` of a run's metrics rows; a column with no value is left out. The
    best of a column in ``lower_is_better`` (a final distance) is its minimum."""
    from seqreward.evaluation.ordered import LAST_EVALUATIONS, tail_mean

    summary = {}
    for name in scores:
        values = [float(r[name]) for r in rows if r.get(name, "") != ""]
        if values:
            summary[f"final_{name}"] = values[-1]
            summary[f"best_{name}"] = min(values) if name in lower_is_better else max(values)
            summary[f"last{LAST_EVALUATIONS}_{name}"] = tail_mean(values)
    return summary


def _rng_state(model) -> dict[str, Any]:
    import torch

    return {
        "numpy": np.random.get_state(),
        "python": random.getstate(),
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,  # warm-up actions
        # SBX keeps its JAX key on the model, and loading a model reseeds it from ``seed``
        "jax_key": np.asarray(model.key) if hasattr(model, "key") else None,
    }


def _set_rng_state(state: dict[str, Any], model) -> None:
    import torch

    np.random.set_state(state["numpy"])
    random.setstate(state["python"])
    torch.set_rng_state(state["torch"])
    if "action_space" in state:
        model.action_space.np_random.bit_generator.state = state["action_space"]
    if state.get("jax_key") is not None:
        import jax.numpy as jnp

        model.key = jnp.asarray(state["jax_key"])


def _pinned_budget(total: int):
    """An SB3 callback that makes the model's schedules (learning rate, DQN's exploration)
    run over the whole budget ``total`` although ``learn`` is called in chunks."""
    from stable_baselines3.common.callbacks import BaseCallback

    class PinnedBudget(BaseCallback):
        def _on_training_start(self) -> None:
            self.model._total_timesteps = total

        def _on_step(self) -> bool:
            return True

    return PinnedBudget()


REQUIRED_HOOKS = ("setup", "make_venv", "new_model", "algorithm", "evaluate")
# The config fields every run reads (``RunConfig`` has them); an env adds its task field.
CONFIG_FIELDS = ("reward", "seed", "steps", "eval_every", "checkpoint_every", "threads")


@dataclass
class RunConfig:
    """The fields every run's config needs; an env's config subclasses it (or has them itself)
    and adds its task field and its own settings. ``__post_init__`` is where a config checks
    itself (raise :class:`~seqreward.errors.UsageError` or ValueError naming the field).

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

    @property
    def rollout_steps(self) -> int:
        """Environment steps of one rollout (whole episodes of every env): a subclass defines
        it, e.g. ``n_envs * episode_length``."""
        raise NotImplementedError(f"{type(self).__name__} must define rollout_steps")


def check_metrics_row(run_class: type, row: Any) -> None:
    """Raise a TypeError naming ``run_class.evaluate`` when its row lacks ``step`` or
    ``success``, or has a key that is not in ``metric_fields``."""
    where = f"{run_class.__name__}.evaluate"
    if not isinstance(row, dict):
        raise TypeError(f"{where} must return a dict (a metrics row), got {type(row).__name__}.")
    missing = [k for k in ("step", "success") if k not in row]
    if missing:
        raise TypeError(
            f"{where} returned a row without {' and '.join(repr(k) for k in missing)}; a row "
            "holds the step it was given and the env's success (a float the report analyses)."
        )
    extra = sorted(set(row) - set(run_class.metric_fields))
    if extra:
        raise TypeError(
            f"{where} returned {', '.join(map(repr, extra))}, not in {run_class.__name__}"
            f".metric_fields {tuple(run_class.metric_fields)}; add them there (metrics.csv's "
            "columns)."
        )


def check_venv(run_class: type, venv: Any) -> None:
    """Raise a TypeError naming ``run_class.make_venv`` and the fix unless ``venv`` is an
    :class:`~seqreward.integration.EpisodeRewardVecEnv` (the run reads its ledger)."""
    from seqreward.integration import EpisodeRewardVecEnv

    if not isinstance(venv, EpisodeRewardVecEnv):
        raise TypeError(
            f"{run_class.__name__}.make_venv returned {type(venv).__name__}, not an "
            "EpisodeRewardVecEnv: wrap the training VecEnv, EpisodeRewardVecEnv(venv, "
            "self.reward_fn), so that each finished episode is scored and its rewards reach "
            "the buffer."
        )


def apply_env_reward(config: Any, venv: Any) -> None:
    """The env's own reward in the reward ``venv`` (an EpisodeRewardVecEnv) trains on, one rule
    for every env: ``reward="env"`` is that reward alone (no sequence reward, weight 1);
    otherwise it is added to the sequence reward at the config's ``env_reward_weight`` (a
    config without the field keeps the wrapper's weight)."""
    if config.reward == ENV_REWARD:
        venv.reward_fn, venv.env_reward_weight = None, 1.0
    elif hasattr(config, "env_reward_weight"):
        if not float(config.env_reward_weight) >= 0:
            raise UsageError(
                f"env_reward_weight must be >= 0 (0: pure imitation), got "
                f"{config.env_reward_weight!r}."
            )
        venv.env_reward_weight = float(config.env_reward_weight)


def check_model(run_class: type, model: Any) -> None:
    """Raise a TypeError naming ``run_class.new_model`` and the fix unless the model's buffer
    is a sequence buffer: any other trains on the env's reward alone and leaves every
    episode's sequence reward unclaimed in the ledger."""
    from seqreward.integration import SequenceReplayBuffer, SequenceRolloutBuffer

    buffer = getattr(model, "replay_buffer", None) or getattr(model, "rollout_buffer", None)
    if not isinstance(buffer, SequenceReplayBuffer | SequenceRolloutBuffer):
        raise TypeError(
            f"{run_class.__name__}.new_model built a model whose buffer is "
            f"{type(buffer).__name__}, not a sequence buffer, so it would train on the env's "
            "reward alone; pass replay_buffer_class=SequenceReplayBuffer (SAC, TD3, CrossQ) or "
            "rollout_buffer_class=SequenceRolloutBuffer (PPO) with "
            "{'episode_rewards': venv.ledger} as its kwargs."
        )


class Run(abc.ABC):
    """One training run, resumable: ``run()`` trains to ``config.steps`` and writes the run
    directory. The one place that says what an env's subclass defines.

    Class attributes:
        env: the env's name; :func:`~seqreward.registry.register` sets it from the
            :class:`~seqreward.registry.EnvSpec` (give the name once, there).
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
      ``venv.ledger``, ``tensorboard_log=self.out / "tb"``.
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
    metric_fields: ClassVar[Sequence[str]]
    summary_scores: ClassVar[Sequence[str]] = ("success",)
    lower_is_better: ClassVar[Sequence[str]] = ()

    def __init__(self, config: Any, out: str | Path, progress: bool = True) -> None:
        self.config = config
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
        from seqreward.registry import get_env

        return get_env(self.env).task_of(self.config)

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
            "rng": _rng_state(model),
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
        _set_rng_state(state["rng"], model)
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
        from stable_baselines3.common.utils import set_random_seed
        from tqdm.auto import tqdm

        c = self.config
        configure_threads(c.threads)
        self.out.mkdir(parents=True, exist_ok=True)
        remove_partial_writes(self.out)  # a killed process's half-written metrics.csv and such
        self.setup()
        venv = self.make_venv()
        check_venv(type(self), venv)
        apply_env_reward(c, venv)
        self.ledger = venv.ledger
        old = self.out / ".checkpoint.old"
        if resume and not self.checkpoint_dir.is_dir() and old.is_dir():
            old.rename(self.checkpoint_dir)  # killed between the swap's two renames: the last one
        if resume and self.checkpoint_dir.is_dir():
            check_resume_versions(self.out)
            model = self.load_checkpoint(venv)
            self._reseed(model, venv)
        else:
            set_random_seed(c.seed)
            venv.seed(c.seed)
            model = self.new_model(venv)
            check_model(type(self), model)
            write_json(self.out / "config.json", run_record(self.env, c))
        self.started = time.perf_counter()
        rollout = c.rollout_steps
        rounding = rounding_note(c)
        if rounding is not None:  # learn() collects whole rollouts: say what the run will train
            note(rounding)
        chunk = max(rollout, -(-c.checkpoint_every // rollout) * rollout)
        schedule = evaluation_schedule(c.steps, c.eval_every, getattr(c, "late_evals", 0))

        def after(step: int) -> int:  # the first scheduled evaluation past ``step``
            return next((s for s in schedule if s > step), c.steps + 1)

        next_eval = after(model.num_timesteps)
        bar = tqdm(
            total=c.steps,
            initial=model.num_timesteps,
            disable=not self.progress,
            desc=f"{self.task} {c.reward} s{c.seed}",
            unit="step",
        )
        callbacks = [_pinned_budget(c.steps), *self.callbacks()]
        switch = self.switch_step()
        while model.num_timesteps < c.steps:
            target = min(c.steps, model.num_timesteps + chunk)
            if switch is not None and model.num_timesteps < switch:
                target = min(target, switch)
            while model.num_timesteps < target:
                before = model.num_timesteps
                model.learn(
                    total_timesteps=min(target, next_eval) - model.num_timesteps,
                    reset_num_timesteps=model.num_timesteps == 0,  # tb/<algo>_1, then kept
                    tb_log_name=self.algo,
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
        bar.close()
        if not self.rows or self.rows[-1]["step"] != model.num_timesteps:
            self._record(self.evaluate(model, model.num_timesteps))
        model.save(self.out / "model.zip")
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
        venv.close()
        return summary

    def _reseed(self, model, venv) -> None:
        """A reseed point (after a checkpoint, on resume): envs seeded ``seed + steps done``;
        the next ``learn`` starts fresh episodes (the last ones ended at this boundary)."""
        venv.seed(self.config.seed + model.num_timesteps)
        model._last_obs = None

    @property
    def algo(self) -> str:
        from seqreward.registry import get_env

        return get_env(self.env).algo_of(self.config)


# -- reading run directories -------------------------------------------------------------------


@dataclass(frozen=True)
class RunFiles:
    """A run directory as read by :func:`read_run`.

    Attributes:
        path: the run directory.
        record: ``config.json`` (``env``, ``env_module``, ``config``, ``argv``, ``versions``).
        summary: ``summary.json`` (None while the run has not finished); records written
            before the one schema get ``task`` from their config.
        metrics: ``metrics.csv`` as rows of strings (empty without one).
    """

    path: Path
    record: dict[str, Any]
    summary: dict[str, Any] | None
    metrics: list[dict[str, str]]

    @property
    def config(self) -> dict[str, Any]:
        return self.record.get("config", {})

    def columns(self) -> dict[str, list[float]]:
        """The numeric columns of ``metrics.csv`` (``{name: values}``; others skipped)."""
        return metric_columns(self.metrics)


def metric_columns(rows: Sequence[dict[str, str]]) -> dict[str, list[float]]:
    """Numeric columns of metrics rows: ``{name: values}`` (non-numeric columns skipped)."""
    columns: dict[str, list[float]] = {}
    for key in rows[0] if rows else []:
        try:
            columns[key] = [float(row[key]) for row in rows]
        except (TypeError, ValueError):
            continue
    return columns


def read_metrics(run_dir: str | Path) -> dict[str, list[float]]:
    """The numeric columns of a run's ``metrics.csv``."""
    return metric_columns(read_csv_rows(Path(run_dir) / "metrics.csv"))


def read_run(path: str | Path) -> RunFiles:
    """Read a run directory (``config.json``, ``summary.json``, ``metrics.csv``).

    Raises:
        UsageError: ``path`` has no readable ``config.json``.
    """
    path = Path(path)
    config_path = path / "config.json"
    if not config_path.is_file():
        raise UsageError(
            f"{path} is not a run directory (no config.json); runs are written by "
            "`seqreward train ENV --out DIR` or `seqreward sweep`."
        )
    try:
        record = json.loads(config_path.read_text())
        if not isinstance(record["config"], dict):
            raise TypeError("its 'config' is not a mapping")
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise UsageError(f"{config_path} is not a run's config ({error}).") from error
    summary_path = path / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else None
    if summary is not None and "task" not in summary:
        from seqreward.registry import find_env_for_config

        spec = find_env_for_config(record)
        if spec is not None and spec.task_field in record["config"]:
            summary = {"task": record["config"][spec.task_field], **summary}
    metrics_path = path / "metrics.csv"
    metrics = read_csv_rows(metrics_path) if metrics_path.is_file() else []
    return RunFiles(path, record, summary, metrics)


#: Set to 1 to resume a checkpoint under other package versions than the run started with.
ALLOW_VERSION_CHANGE = "SEQREWARD_ALLOW_VERSION_CHANGE"


def check_resume_versions(run_dir: str | Path) -> None:
    """Refuse to resume ``run_dir`` under other versions of the packages its numbers depend on
    than its ``config.json`` records (seqreward's own commit aside: code changes are ours to
    judge). A resumed run is meant to equal an uninterrupted one; trained half under one
    MuJoCo and half under another it equals neither (MuJoCo 4.2.0 moves Meta-World's contacts).
    Packages a record predates, or that were not installed when the run started (it did not
    use them), are not compared. With ``SEQREWARD_ALLOW_VERSION_CHANGE=1`` (in the environment
    of the process that trains: a Ray cluster's workers need it in theirs) the run resumes and
    ``config.json`` gains a ``resumed_with`` entry naming the versions that differed.

    Raises:
        UsageError: naming each package that differs, both versions, and the ways out.
    """
    path = Path(run_dir) / "config.json"
    if not path.is_file():
        return
    record = json.loads(path.read_text())
    recorded = record.get("versions") or {}
    now = versions()
    changed = {
        name: (was, now[name])
        for name, was in recorded.items()
        if name not in ("seqreward", "seqreward_commit")
        and name in now
        and was is not None
        and now[name] != was
    }
    if not changed:
        return
    listed = ", ".join(
        f"{n} {a} (now {b or 'not installed'})" for n, (a, b) in sorted(changed.items())
    )
    if os.environ.get(ALLOW_VERSION_CHANGE) == "1":
        record.setdefault("resumed_with", []).append({n: b for n, (_, b) in changed.items()})
        write_json(path, record)
        note(f"resuming {run_dir} with {listed}")
        return
    # pip pins for packages (a local build tag such as torch's +cpu is dropped); Python by name
    pins = [f"{n.replace('_', '-')}=={a.split('+')[0]}" for n, (a, _) in sorted(changed.items())]
    pins = [pin for pin in pins if not pin.startswith("python==")]
    ways = [f"pip install {' '.join(pins)}"] if pins else []
    if "python" in changed:
        ways.append(f"use Python {changed['python'][0]}")
    raise UsageError(
        f"cannot resume {run_dir}: its checkpoint was trained with {listed}; a resumed run "
        f"would mix both and equal no uninterrupted one. Restore the recorded versions "
        f"({' and '.join(ways)}), or delete {run_dir} to train it again, or set "
        f"{ALLOW_VERSION_CHANGE}=1 to resume anyway (recorded in its config.json)."
    )


def resume_config(spec_name: str, run_dir: str | Path, steps: int | None = None) -> Any:
    """The config of the run in ``run_dir`` (its ``config.json``) with a new step budget
    (``None``: its own, e.g. to load its final model)."""
    import dataclasses

    from seqreward.registry import get_env

    spec = get_env(spec_name)
    path = Path(run_dir) / "config.json"
    if not path.is_file():
        raise UsageError(
            f"{run_dir} is not a {spec_name} run directory (no config.json); --resume takes a "
            f"directory written by `seqreward train {spec_name} --out DIR`."
        )
    try:
        record = json.loads(path.read_text())
        saved = record["config"]
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise UsageError(f"{path} is not a run's config ({error}); start a new run.") from error
    if record.get("env", spec_name) != spec_name:
        raise UsageError(
            f"{run_dir} is a {record['env']} run; resume it with `seqreward train "
            f"{record['env']} --resume {run_dir}`."
        )
    upgrade = getattr(spec.config_class, "upgrade_saved", None)
    if upgrade is not None:  # a record written before one of the config's fields was renamed
        saved = upgrade(saved)
    known = {f.name for f in dataclasses.fields(spec.config_class)}
    unknown = sorted(set(saved) - known)
    if unknown:
        raise UsageError(
            f"{path} has settings this version does not know ({', '.join(unknown)}); "
            "resume it with the seqreward version that started it."
        )
    return spec.config_class(**{**saved, "steps": saved["steps"] if steps is None else steps})
