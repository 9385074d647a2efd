"""``seqreward diagnose``: which reward for this demonstration, before any training.

Two forms::

    seqreward diagnose --demo DEMO.npy --episode-length T [--distance euclidean] --out D
    seqreward diagnose ENV --task T [--policy-runs RUN ...] --out D

The first needs nothing but an (M, D) array: the references are the demonstration replayed,
stopped, reversed, stalled (:mod:`seqreward.diagnosis.references`). The second asks the env's
registry entry for its own reference episodes (Meta-World: the scripted expert, stopped
experts, random actions, trained policies).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from seqreward.diagnosis.core import FACTORS
from seqreward.errors import UsageError

if TYPE_CHECKING:
    import numpy as np

    from seqreward.diagnosis.core import Diagnosis

DISTANCES = ("euclidean", "squared-euclidean", "cosine")
#: ``seqreward audit ENV``: the env's exhaustive detail, then this command's diagnosis.
AUDIT_HELP = (
    "diagnose ENV with the env's own detail first (every path of 2D-Navigation and its "
    "entropy-regularised optimum; Meta-World's reference policies per reward option), then the "
    "same diagnosis and recommendation as `seqreward diagnose ENV`"
)
DIAGNOSIS_HEADING = (
    "\nDiagnosis (`seqreward diagnose {env}`'s, on this command's task, seeds and rewards):"
)


@dataclass
class DemoDiagnosisConfig:
    """A demo-only diagnosis.

    Attributes:
        demo: path of the demonstration: an ``.npy`` array of (M, D) frames, M >= 2.
        episode_length: the learner's steps per episode, T.
        distance: ``euclidean``, ``squared-euclidean`` or ``cosine`` between frames.
        methods: the rewards to diagnose (default: every method).
        factors: temperatures, as multiples of the demo's cost scale.
        discount: the learner's discount of the returns.
        seed: draws the misaligned references and the near-demo references' noise.
    """

    demo: str
    episode_length: int
    distance: Literal["euclidean", "squared-euclidean", "cosine"] = "euclidean"
    methods: list[str] | None = None
    factors: list[float] = field(default_factory=lambda: list(FACTORS))
    discount: float = 0.99
    seed: int = 0

    def __post_init__(self) -> None:
        check_arguments(self.methods, self.factors, self.discount)
        if self.episode_length < 4:
            raise UsageError(
                f"episode_length must be >= 4 learner steps, got {self.episode_length}."
            )


def check_arguments(methods: list[str] | None, factors: list[float], discount: float) -> None:
    """A diagnosis's methods, temperature factors and discount, checked before any work."""
    import math

    from seqreward.rewards import METHODS
    from seqreward.training.common import check_reward_name

    for method in methods or []:
        check_reward_name(method, list(METHODS), field="--methods name")
    if not factors or any(not (f > 0 and math.isfinite(f)) for f in factors):
        raise UsageError(
            f"--factors must be finite positive multiples of the cost scale, got {factors}."
        )
    if not 0 < discount <= 1:
        raise UsageError(f"discount must be in (0, 1], got {discount}.")


def _distance(name: str):
    from seqreward.distance import cosine_distance, euclidean_distance, squared_euclidean_distance

    return {
        "euclidean": euclidean_distance,
        "squared-euclidean": squared_euclidean_distance,
        "cosine": cosine_distance,
    }[name]


def load_demo_array(path: str | Path) -> np.ndarray:
    """An (M, D) demonstration from an ``.npy`` file, checked (numbers, finite, M >= 2) and
    as float64: every distance of ``diagnose --demo`` compares (M, D) frames."""
    import numpy as np

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"--demo: no file {path}; give an .npy array of (M, D) frames.")
    from seqreward.io import not_npy_message

    what = not_npy_message(path)
    if what is not None:
        raise UsageError(f"--demo: {what}.")
    try:
        demo = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as error:
        raise UsageError(f"--demo: {path} is not a .npy array ({error}).") from None
    if demo.ndim != 2 or len(demo) < 2:
        hint = " (flatten each frame: demo.reshape(len(demo), -1))" if demo.ndim > 2 else ""
        raise UsageError(
            f"--demo: {path} holds shape {demo.shape}; a demo is (M, D) frames with M >= 2{hint}."
        )
    if not np.issubdtype(demo.dtype, np.number) and demo.dtype != bool:
        raise UsageError(f"--demo: {path} holds {demo.dtype} values; a demo holds numbers.")
    demo = demo.astype(np.float64)  # the distances here are continuous: no grid-cell mode
    bad = np.nonzero(~np.isfinite(demo.reshape(len(demo), -1)).all(axis=1))[0]
    if bad.size:
        raise UsageError(
            f"--demo: {path} has non-finite values in frame(s) {bad[:10].tolist()}; fix or "
            "drop those frames."
        )
    return demo


def _cmd_diagnose(args: argparse.Namespace) -> int:
    from seqreward.config_cli import config_from_args
    from seqreward.diagnosis.core import diagnose

    config = config_from_args(DemoDiagnosisConfig, args)
    demo = load_demo_array(config.demo)
    try:
        diagnosis = diagnose(
            demo,
            _distance(config.distance),
            episode_length=config.episode_length,
            methods=config.methods,
            factors=config.factors,
            discount=config.discount,
            seed=config.seed,
            progress=not args.no_progress,
        )
    except ValueError as error:
        raise UsageError(str(error)) from error
    title = (
        f"{Path(config.demo).name}: {len(demo)} frames, episodes of {config.episode_length} steps, "
        f"{config.distance} distance, discount {config.discount}"
    )
    print_diagnosis(diagnosis, title, args.out)
    return 0


def diagnose_env(
    env: str,
    config: Any,
    seeds: Sequence[int] = (1, 2, 3, 4, 5),
    policy_runs: Sequence[str | Path] = (),
    methods: list[str] | None = None,
    factors: Sequence[float] = FACTORS,
    discount: float = 0.99,
    progress: bool = False,
) -> tuple[Diagnosis, str]:
    """``seqreward diagnose ENV``'s work, shared with ``seqreward audit ENV``: the env's
    reference episodes (its registry entry's ``diagnosis`` hook) scored by the env's own
    rewards of ``config``, then every method at ``factors`` x the demo's cost scale. The
    config's ``reward`` field plays no part (every method is scored): it is set to the first
    method, so every caller's diagnosis is the same.

    Returns:
        ``(diagnosis, title)``: the :class:`~seqreward.diagnosis.Diagnosis` and a one-line
        description of what was scored.
    """
    from dataclasses import replace

    from seqreward.diagnosis.core import diagnose_env_setup
    from seqreward.registry import get_env
    from seqreward.rewards import METHODS

    config = replace(config, reward=next(iter(METHODS)), reward_options={})
    spec = get_env(env)
    if spec.diagnosis is None:
        raise UsageError(f"env {env!r} has no diagnosis hook; diagnose its demo with --demo.")
    check_arguments(methods, list(factors), discount)
    setup = spec.diagnosis(config, seeds, policy_runs, progress)
    diagnosis = diagnose_env_setup(setup, methods, factors, discount, progress)
    task = getattr(config, spec.task_field)
    episodes = len(setup.references[0].frames)
    title = (
        f"{env} {task}: {len(setup.demo)} demo frames, {episodes} episode(s) per "
        f"reference; the env's own rewards, then temperatures x the demo's cost scale"
    )
    return diagnosis, title


def print_diagnosis(
    diagnosis: Diagnosis, title: str, out: str | None, env: str | None = None
) -> None:
    """The ranked table and the recommendation, with the chance of training of the
    calibration shipped for ``env`` (None: a demo alone; the pooled one) where there is one;
    with ``out``, also ``diagnosis.csv``, ``summary.csv`` and ``diagnosis.png`` there."""
    from seqreward.diagnosis.calibration import load_calibration
    from seqreward.diagnosis.output import format_table, write_diagnosis

    print(title)
    print(format_table(diagnosis, load_calibration(env)))
    if out:
        paths = write_diagnosis(diagnosis, out, title=title)
        print("wrote " + ", ".join(str(p) for p in paths))


def _cmd_diagnose_env(args: argparse.Namespace) -> int:
    from seqreward.config_cli import config_from_args
    from seqreward.registry import get_env
    from seqreward.rewards import METHODS

    spec = get_env(args.env)
    config = config_from_args(spec.config_class, args, fixed={"reward": next(iter(METHODS))})
    diagnosis, title = diagnose_env(
        args.env,
        config,
        args.seeds,
        args.policy_runs,
        args.methods,
        args.factors,
        args.discount,
        progress=not args.no_progress,
    )
    print_diagnosis(diagnosis, title, args.out, args.env)
    return 0


def add_diagnose_command(sub) -> None:
    """``diagnose`` (demo only) and ``diagnose ENV`` for each env with a diagnosis hook."""
    from seqreward.config_cli import add_config_arguments
    from seqreward.registry import env_names, get_env

    description = (
        "Which reward, at which temperature, for a demonstration: score reference episodes "
        "(the demo replayed, stopped, reversed, stalled; or an env's policies) with every "
        "method x temperature, rank the one that does the task, flag pays-stopping, "
        "order-blind, pays-stalling, vanishing-return and pays-only-exact, and recommend a "
        "reward. No training."
    )
    p = sub.add_parser(
        "diagnose", help="which reward for this demo? (before training)", description=description
    )
    add_config_arguments(p, DemoDiagnosisConfig, group_title="demo-only diagnosis")
    _output_flags(p)
    p.set_defaults(func=_cmd_diagnose)
    envs = [name for name in env_names() if get_env(name).diagnosis is not None]
    if not envs:
        return
    env_sub = p.add_subparsers(dest="env", required=False, metavar="ENV")
    for name in envs:
        spec = get_env(name)
        q = env_sub.add_parser(
            name,
            help=f"{name}'s own reference episodes",
            description=f"{description} References: {name}'s own (the diagnosis hook of "
            "its registry entry).",
        )
        title = f"{spec.config_class.__name__} fields (the task and its demo)"
        # every method is scored, each at its own options; nothing is trained
        exclude = ("reward", "reward_options", *getattr(spec.config_class, "LEARNER_FIELDS", ()))
        add_config_arguments(q, spec.config_class, exclude=exclude, group_title=title)
        q.add_argument(
            "--seeds",
            type=int,
            nargs="+",
            default=[1, 2, 3, 4, 5],
            help="Meta-World: placement seeds, one episode of every reference policy each; the "
            "humanoid: the first draws the misaligned references; nav: unused (1 2 3 4 5)",
        )
        q.add_argument(
            "--policy-runs",
            nargs="+",
            default=[],
            metavar="RUN_DIR",
            help="Meta-World: finished runs whose final policies join the references (ranked "
            "as failing when they never succeed: is your learner's failure paid more than the "
            "expert?)",
        )
        q.add_argument("--methods", nargs="+", default=None, help="rewards (default: all)")
        q.add_argument(
            "--factors",
            type=float,
            nargs="+",
            default=list(FACTORS),
            help="temperatures as multiples of the demo's cost scale",
        )
        q.add_argument("--discount", type=float, default=0.99)
        _output_flags(q)
        q.set_defaults(func=_cmd_diagnose_env)


def _output_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out", default=None, help="also write OUT/diagnosis.csv, summary.csv and diagnosis.png"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
