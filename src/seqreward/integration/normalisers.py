"""Reward normalisers the episode-end reward cannot work under: a VecNormalize or gymnasium
wrapper that scales the env's reward would leave the sequence reward, added later in the buffer,
on another scale. Found and refused with the fix."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize

# The error for a reward normaliser; ``{name}`` is the normaliser found.
NORMALISER_FIX = (
    "{name} normalises only the env's own reward; the sequence reward is added later, in the "
    "buffer, so the two would be mixed on different scales. Use VecNormalize(norm_reward=False) "
    "(normalising observations is fine) and scale the sequence reward instead: "
    "SequenceReward(scale=...) or SequenceReward(first_episode_scale=10) (the releases' rule)."
)


def reward_normaliser_below(venv: VecEnv) -> str | None:
    """The name of a reward normaliser in ``venv`` or under it (a VecNormalize with
    ``norm_reward=True`` among its VecEnv wrappers, or gymnasium's NormalizeReward around one
    of its envs); None when there is none."""
    import gymnasium

    inner: Any = venv
    while isinstance(inner, VecEnvWrapper):
        if isinstance(inner, VecNormalize) and inner.norm_reward:
            return "VecNormalize(norm_reward=True)"
        inner = inner.venv
    if any(venv.env_is_wrapped(gymnasium.wrappers.NormalizeReward)):
        return "gymnasium.wrappers.NormalizeReward"
    return None


def refuse_reward_normaliser(env: Any) -> None:
    """Raise if ``env`` (a VecEnv, or None) normalises rewards it returns: it would see only the
    env's own reward, and the sequence reward added in the buffer would stay raw."""
    if isinstance(env, VecNormalize) and env.norm_reward:
        raise ValueError(NORMALISER_FIX.format(name="VecNormalize(norm_reward=True)"))
