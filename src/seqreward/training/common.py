"""What every training run shares: thread settings, its config's shared checks, its logger and
what its ``config.json`` records."""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any


def configure_threads(threads: int) -> None:
    """Limit torch and numba to ``threads`` (small nets are fastest on one, runs reproducible)."""
    import numba
    import torch

    torch.set_num_threads(threads)
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def check_config_fields(config: Any) -> None:
    """The checks every run's config shares: each field its class's ``POSITIVE`` names >= 1 and
    each of its ``NON_NEGATIVE`` >= 0, and where the config has them ``learning_rate`` > 0,
    ``first_episode_scale`` None or > 0, and no ``reward_options`` for ``reward="auto"`` (it
    chooses them). Raises a UsageError naming the field."""
    from seqreward.errors import UsageError

    for name in config.POSITIVE:
        if int(getattr(config, name)) < 1:
            raise UsageError(f"{name} must be >= 1, got {getattr(config, name)}.")
    for name in config.NON_NEGATIVE:
        if not getattr(config, name) >= 0:
            raise UsageError(f"{name} must be >= 0, got {getattr(config, name)}.")
    if hasattr(config, "learning_rate") and not config.learning_rate > 0:
        raise UsageError(f"learning_rate must be > 0, got {config.learning_rate}.")
    check_auto_options(config)
    scale = getattr(config, "first_episode_scale", None)
    if scale is not None and not scale > 0:
        raise UsageError(
            "first_episode_scale must be None (off) or a positive target (10 in the "
            f"releases), got {scale!r}."
        )


def check_auto_options(config: Any) -> None:
    """Refuse ``reward_options`` on a ``reward="auto"`` config (auto chooses them; they would
    be dropped), naming the fix."""
    from seqreward.errors import UsageError

    if getattr(config, "reward", None) == AUTO_REWARD and getattr(config, "reward_options", None):
        raise UsageError(
            "--reward auto chooses the reward and its options (the temperature among them), so "
            f"reward_options {config.reward_options} would be dropped: remove them (a sweep: "
            "set them per_reward for the named rewards), or name the reward instead of auto."
        )


def run_logger(model: Any, tb_dir: Path, algo: str, resumed: bool) -> Any:
    """The one SB3 logger of a run, set on ``model`` (``learn`` builds a new one, with its own
    TensorBoard writer thread and event file, on every call that finds none set); the caller
    closes it. It writes ``tb_dir/<algo>_N``: N the latest there for a resumed run, the next
    for a new one, as SB3 numbers them; ``tb_dir`` is the run's directory now, not the one a
    checkpoint's model recorded."""
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import get_latest_run_id

    latest = get_latest_run_id(str(tb_dir), algo)
    number = max(latest, 1) if resumed else latest + 1
    formats = ["stdout", "tensorboard"] if model.verbose >= 1 else ["tensorboard"]
    logger = configure(str(tb_dir / f"{algo}_{number}"), formats)
    model.set_logger(logger)
    return logger


def source_commit() -> str | None:
    """The git commit seqreward runs from (``+dirty`` with uncommitted changes to tracked
    files), or None outside a git checkout: a record reproduces with the code that wrote it."""
    import subprocess
    from pathlib import Path

    here = Path(__file__).resolve().parent
    try:
        git = ["git", "-C", str(here)]
        tracked = subprocess.run(  # not an installed copy inside some other checkout
            [*git, "ls-files", "--error-unmatch", "__init__.py"], capture_output=True
        )
        head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True)
        if tracked.returncode or head.returncode:
            return None
        dirty = subprocess.run(
            [*git, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
        ).stdout.strip()
    except OSError:  # no git
        return None
    return head.stdout.strip() + ("+dirty" if dirty else "")


def versions() -> dict[str, str | None]:
    """Versions of the packages a run's numbers depend on, and seqreward's commit; the
    optional ones (MuJoCo, Meta-World, SBX and JAX) as None where not installed."""
    from importlib.metadata import PackageNotFoundError, version

    import gymnasium
    import numpy
    import stable_baselines3
    import torch

    import seqreward

    found: dict[str, str | None] = {
        "seqreward": seqreward.__version__,
        "seqreward_commit": source_commit(),
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "torch": torch.__version__,
        "numpy": numpy.__version__,
        "python": sys.version.split()[0],
    }
    for package in ("mujoco", "metaworld", "sbx-rl", "jax", "jaxlib"):
        try:
            found[package.replace("-", "_")] = version(package)
        except PackageNotFoundError:
            found[package.replace("-", "_")] = None
    return found


def config_module(config_class: type) -> str:
    """The module that defines ``config_class``, by the name it is imported with: a script run
    as ``python my_env.py`` defines it in ``__main__``, recorded as ``my_env`` (the name a later
    ``seqreward report`` imports, with the script's folder on ``PYTHONPATH``)."""
    module = config_class.__module__
    if module in ("__main__", "__mp_main__"):
        path = getattr(sys.modules.get(module), "__file__", None)
        if path:
            from pathlib import Path

            return Path(path).stem
    return module


def machine() -> dict[str, Any]:
    """The machine a run trains on: its CPU model (``/proc/cpuinfo``'s ``model name``, else
    :func:`platform.processor`), core count and OS. Recorded because a run repeats bit for bit
    on one machine only: floating-point order differs between CPUs, so the same seed can take
    another path elsewhere. Not compared on resume (a resume on another CPU still continues the
    same run, only not bit for bit)."""
    import os
    import platform

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(
                (line.split(":", 1)[1].strip() for line in info if line.startswith("model name")),
                cpu,
            )
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "platform": platform.platform()}


def run_record(env: str, config: Any, requested_reward: str | None = None) -> dict[str, Any]:
    """The content of a run's ``config.json``.

    Args:
        env: the registered env's name.
        config: the run's resolved config dataclass.
        requested_reward: the reward the run was asked for where it differs from the one it
            trains (``auto``: the config holds the reward the diagnosis chose).

    Returns:
        ``{"env", "env_module", "config", "argv", "versions", "machine"}``, and
        ``"requested_reward"`` when given; ``env_module`` is the module that defines the config
        (and registers the env), so a later reader finds the env.
    """
    record = {
        "env": env,
        "env_module": config_module(type(config)),
        "config": dataclasses.asdict(config),
        "argv": sys.argv,
        "versions": versions(),
        "machine": machine(),
    }
    if requested_reward is not None and requested_reward != config.reward:
        record["requested_reward"] = requested_reward
    return record


#: ``--reward env``: the env's own reward alone (no sequence reward), for an env whose
#: :class:`~seqreward.registry.EnvSpec` declares one (``env_reward``): the learner's ceiling.
ENV_REWARD = "env"
#: ``reward="auto"``: the run diagnoses its own demo first and trains the recommended reward at
#: the recommended temperature (:meth:`seqreward.training.run.Run.run`); an env with a
#: ``diagnosis`` hook accepts it.
AUTO_REWARD = "auto"


def check_reward_name(reward: Any, valid: Sequence[str], field: str = "reward") -> None:
    """Raise a UsageError naming ``field``, the valid names and the nearest one, unless
    ``reward`` is one of ``valid``."""
    import difflib

    from seqreward.errors import UsageError

    if reward in valid:
        return
    near = difflib.get_close_matches(str(reward), list(valid), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    raise UsageError(f"unknown {field} {reward!r}{hint}; valid rewards are {', '.join(valid)}.")


#: The off-policy runs' default update ratio: one gradient update per 8 agent steps (8 envs,
#: one update per vector step), the ratio every Meta-World and humanoid record before
#: ``updates_per_step`` existed was trained with.
DEFAULT_UPDATES_PER_STEP = 0.125


def check_updates_per_step(updates_per_step: float, rollout_steps: int) -> None:
    """Raise a UsageError unless ``updates_per_step`` is a finite number > 0 (0.125, 0.5, 1)."""
    import math

    from seqreward.errors import UsageError

    if isinstance(updates_per_step, bool) or not isinstance(updates_per_step, int | float):
        raise UsageError(
            f"updates_per_step must be a number (gradient updates per agent step, e.g. 0.125, "
            f"0.5 or 1), got {updates_per_step!r}."
        )
    if not (updates_per_step > 0 and math.isfinite(updates_per_step)):
        raise UsageError(
            f"updates_per_step must be a finite number > 0 (gradient updates per agent step), "
            f"got {updates_per_step!r}."
        )
    if updates_per_rollout(updates_per_step, rollout_steps) < 1:
        raise UsageError(
            f"updates_per_step={updates_per_step} makes no update in a rollout of "
            f"{rollout_steps} agent steps; use at least {1 / rollout_steps:.3g}."
        )


def updates_per_rollout(updates_per_step: float, rollout_steps: int) -> int:
    """Gradient updates after each rollout of ``rollout_steps`` agent steps (SB3's
    ``gradient_steps``): ``updates_per_step`` x ``rollout_steps``, rounded to the nearest
    whole update, halves up (0.5 x a 63-step rollout: 32, ORCA's update every other step)."""
    import math

    return math.floor(updates_per_step * rollout_steps + 0.5 + 1e-9)


def legacy_updates_per_step(saved: dict[str, Any], rollout_steps: int, n_envs: int) -> float:
    """The ``updates_per_step`` of a config saved before the field existed, from its
    ``gradient_steps`` (updates per rollout; None meant one per vector step, 1 / ``n_envs``)."""
    gradient_steps = saved.get("gradient_steps")
    if gradient_steps is None:
        return 1.0 / n_envs
    return float(gradient_steps) / rollout_steps


def field_default(field: dataclasses.Field) -> Any:
    """A dataclass field's default (its factory called), or ``dataclasses.MISSING``."""
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return field.default


def field_defaults(config_class: type) -> dict[str, Any]:
    """``{field: default}`` of a config dataclass (fields without a default left out)."""
    defaults = {f.name: field_default(f) for f in dataclasses.fields(config_class)}
    return {name: value for name, value in defaults.items() if value is not dataclasses.MISSING}


def with_reward_defaults(
    config: Any, reward: str, reward_defaults: Mapping[str, Mapping[str, Any]]
) -> Any:
    """``config`` (a config dataclass) set to train ``reward``, with that reward's entry of
    ``reward_defaults`` (an env spec's) for each field ``config`` leaves at its dataclass
    default, as ``seqreward train NAME --reward REWARD`` takes them where no flag sets them.
    The config's ``reward_options`` are its own reward's: another reward starts from none."""
    defaults = field_defaults(type(config))
    changes: dict[str, Any] = {"reward": reward}
    if reward != config.reward:
        changes["reward_options"] = {}
    for name, value in reward_defaults.get(reward, {}).items():
        if changes.get(name, getattr(config, name)) == defaults[name]:
            changes[name] = value
    return dataclasses.replace(config, **changes)


def planned_updates(
    steps: int,
    rollout_steps: int,
    learning_starts: int,
    per_rollout: int,
    switch: int | None = None,
    restart_steps: int = 0,
) -> int:
    """The gradient updates an off-policy run of ``steps`` agent steps makes: ``per_rollout``
    after each rollout that ends past ``learning_starts`` (SB3 trains when ``num_timesteps >
    learning_starts``); a reward switch at step ``switch`` moves ``learning_starts`` to
    ``switch + restart_steps``. For records written before ``summary.json`` counted them."""
    rollouts = -(-steps // rollout_steps)
    trained = 0
    for k in range(1, rollouts + 1):
        end = k * rollout_steps
        starts = learning_starts if switch is None or end <= switch else switch + restart_steps
        trained += end > starts
    return per_rollout * trained


def gradient_updates(model: Any) -> int:
    """Gradient updates ``model`` has made: SB3's ``_n_updates`` for off-policy learners (it
    counts every critic update); for PPO / A2C, whose counter counts epochs, epochs x the
    minibatches of a rollout."""
    import math

    count = int(getattr(model, "_n_updates", 0))
    if getattr(model, "rollout_buffer", None) is not None and hasattr(model, "n_epochs"):
        batch = getattr(model, "batch_size", None) or model.n_steps * model.n_envs
        return count * math.ceil(model.n_steps * model.n_envs / batch)
    return count


def linear_value(start: float, end: float, fraction: float) -> float:
    """``start`` + (``end`` - ``start``) x ``fraction``, ``fraction`` clipped to [0, 1]."""
    return start + (end - start) * min(max(fraction, 0.0), 1.0)


def exploration_schedule(start: float, end: float, phases: list[tuple[int, int]]):
    """An SB3 callback that sets the action noise's std before every rollout: linear from
    ``start`` to ``end`` over each ``(first step, steps)`` phase, restarting at each (a run
    that switches its reward restarts exploration). The std follows from ``num_timesteps``
    alone, so a resumed run explores as an uninterrupted one does."""
    import numpy as np
    from stable_baselines3.common.callbacks import BaseCallback

    class ExplorationSchedule(BaseCallback):
        def _on_rollout_start(self) -> None:
            step = self.model.num_timesteps
            first, length = max((p for p in phases if p[0] <= step), default=phases[0])
            std = linear_value(start, end, (step - first) / max(length, 1))
            noise = self.model.action_noise  # SB3 gives each env a copy with several envs
            for each in getattr(noise, "noises", [noise]):
                each._sigma = np.full_like(each._sigma, std)

        def _on_step(self) -> bool:
            return True

    return ExplorationSchedule()
