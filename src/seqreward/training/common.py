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
