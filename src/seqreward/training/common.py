"""What every training run shares: thread settings and what its ``config.json`` records."""

from __future__ import annotations

import dataclasses
import sys
from typing import Any


def configure_threads(threads: int) -> None:
    """Limit torch and numba to ``threads`` (small nets are fastest on one, runs reproducible)."""
    import numba
    import torch

    torch.set_num_threads(threads)
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def versions() -> dict[str, str]:
    """Versions of the packages a run's numbers depend on."""
    import gymnasium
    import numpy
    import stable_baselines3
    import torch

    import seqreward

    return {
        "seqreward": seqreward.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "torch": torch.__version__,
        "numpy": numpy.__version__,
        "python": sys.version.split()[0],
    }


def run_record(env: str, config: Any) -> dict[str, Any]:
    """The content of a run's ``config.json``.

    Args:
        env: the environment id (``nav``, ``humanoid``: a key of the report's env table).
        config: the run's resolved config dataclass.

    Returns:
        ``{"env", "env_module", "config", "argv", "versions"}``; ``env_module`` is the module
        that defines the config (and registers the env), so a later reader finds the env.
    """
    return {
        "env": env,
        "env_module": type(config).__module__,
        "config": dataclasses.asdict(config),
        "argv": sys.argv,
        "versions": versions(),
    }


OFF_POLICY_ALGOS = ("sac", "crossq")


def off_policy_class(algo: str) -> type:
    """SB3's SAC or SBX's CrossQ (CPU JAX; ``pip install sbx-rl``)."""
    from seqreward.errors import UsageError

    if algo == "crossq":
        try:
            from sbx import CrossQ
        except ImportError as error:
            raise UsageError("--algo crossq needs SBX: pip install sbx-rl") from error
        return CrossQ
    if algo != "sac":
        raise UsageError(f"algo must be one of {', '.join(OFF_POLICY_ALGOS)}, got {algo!r}.")
    from stable_baselines3 import SAC

    return SAC


def off_policy_model(
    config: Any,
    venv: Any,
    *,
    buffer_size: int,
    episode_length: int,
    gradient_steps: int,
    tensorboard_log: str,
) -> Any:
    """A SAC or CrossQ model on an :class:`~seqreward.integration.EpisodeRewardVecEnv`, trained
    ``gradient_steps`` times per rollout (one ``episode_length`` episode per env) with the
    sequence replay buffer.

    ``config`` needs ``algo``, ``learning_rate``, ``learning_starts``, ``batch_size``,
    ``gamma``, ``net_arch``, ``seed``, ``device``, ``crossq_critic_width`` (CrossQ: no target
    network, batch-normalised critic) and ``tau`` (SAC's target update).
    """
    from seqreward.integration import SequenceReplayBuffer

    c = config
    kwargs: dict[str, Any] = {
        "learning_rate": c.learning_rate,
        "buffer_size": buffer_size,
        "learning_starts": c.learning_starts,
        "batch_size": c.batch_size,
        "gamma": c.gamma,
        "train_freq": (episode_length, "step"),
        "gradient_steps": gradient_steps,
        "replay_buffer_class": SequenceReplayBuffer,
        "replay_buffer_kwargs": {"episode_rewards": venv.ledger},
        "tensorboard_log": tensorboard_log,
        "seed": c.seed,
        "device": c.device,
        "verbose": 0,
    }
    if c.algo == "crossq":
        width = c.crossq_critic_width
        kwargs["policy_kwargs"] = {"net_arch": {"pi": list(c.net_arch), "qf": [width, width]}}
    else:
        kwargs["tau"] = c.tau
        kwargs["policy_kwargs"] = {"net_arch": list(c.net_arch)}
    return off_policy_class(c.algo)("MlpPolicy", venv, **kwargs)
