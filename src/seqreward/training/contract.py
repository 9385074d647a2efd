"""What :class:`~seqreward.training.run.Run` checks of an env's hooks while it runs: the
metrics row ``evaluate`` returns, the vector env ``make_venv`` builds and the model ``new_model``
builds. Each check raises a TypeError naming the hook and the fix, before the run trains on
something that would fail later or silently."""

from __future__ import annotations

from typing import Any

from seqreward.errors import UsageError
from seqreward.training.common import ENV_REWARD

# seqreward.integration (Stable-Baselines3, torch) is imported where a check needs it: the
# registry imports this module, and `seqreward --help`, `report` or a sweep's driver train nothing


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
