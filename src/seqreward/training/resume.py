"""Resuming a run: its config from ``config.json``, the package versions it must resume under,
and the RNG states a checkpoint carries (so a resumed run trains on exactly the transitions an
uninterrupted one does)."""

from __future__ import annotations

import dataclasses
import json
import os
import random
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError, note
from seqreward.io import write_json
from seqreward.training.common import versions


def checkpoint_to_resume(run_dir: str | Path) -> Path | None:
    """The checkpoint directory a resume of ``run_dir`` starts from: ``checkpoint/``, or the
    previous one a run killed between the checkpoint swap's two renames left in
    ``.checkpoint.old/`` (the run renames it back); None: nothing to resume."""
    checkpoint, old = Path(run_dir) / "checkpoint", Path(run_dir) / ".checkpoint.old"
    if (checkpoint / "state.pkl").is_file():
        return checkpoint
    if not checkpoint.is_dir() and (old / "state.pkl").is_file():
        return old
    return None


def rng_state(model) -> dict[str, Any]:
    import torch

    return {
        "numpy": np.random.get_state(),
        "python": random.getstate(),
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,  # warm-up actions
        # SBX keeps its JAX key on the model, and loading a model reseeds it from ``seed``
        "jax_key": np.asarray(model.key) if hasattr(model, "key") else None,
    }


def restore_rng_state(state: dict[str, Any], model) -> None:
    import torch

    np.random.set_state(state["numpy"])
    random.setstate(state["python"])
    torch.set_rng_state(state["torch"])
    if "action_space" in state:
        model.action_space.np_random.bit_generator.state = state["action_space"]
    if state.get("jax_key") is not None:
        import jax.numpy as jnp

        model.key = jnp.asarray(state["jax_key"])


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


def resume_config(run_class: type, run_dir: str | Path, steps: int | None = None) -> Any:
    """The config of the ``run_class`` run in ``run_dir`` (its ``config.json``) with a new step
    budget (``None``: its own, e.g. to load its final model). ``run_class`` is a registered
    :class:`~seqreward.training.run.Run` subclass (its ``spec`` names the env and its config)."""
    spec = getattr(run_class, "spec", None)
    if spec is None:
        raise TypeError(
            f"{run_class.__name__} is not registered; seqreward.registry.register(EnvSpec(..., "
            f"run_class={run_class.__name__})) before resuming its runs."
        )
    spec_name = spec.name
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
