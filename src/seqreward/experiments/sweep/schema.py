"""The sweep file's schema: :class:`Sweep` (validated against the env's config fields) and the
:class:`RunSpec` s it expands to; :func:`sweep_from_mapping` and :func:`load_sweep` read one."""

from __future__ import annotations

import copy
import dataclasses
import difflib
import itertools
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError
from seqreward.experiments.sweep.paths import run_path, slug
from seqreward.registry import get_env

# Keys of a sweep file besides the config fields of its env.
SWEEP_KEYS = (
    "env",
    "tasks",
    "rewards",
    "seeds",
    "steps",
    "algo",
    "cpus_per_run",
    "gpus_per_run",
    "grid",
    "per_reward",
    "description",
)
REQUIRED_KEYS = ("env", "tasks", "rewards", "seeds", "steps")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its validated config and its run directory."""

    env: str
    task: str
    reward: str
    algo: str
    seed: int
    config: Any
    path: Path

    @property
    def label(self) -> str:
        return f"{self.task} {self.reward} {self.algo} s{self.seed}"


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: the cross product of ``seeds x tasks x rewards x algos``.

    Attributes:
        env: a registered env (:func:`seqreward.registry.get_env`).
        tasks: the env's task ids (nav demos, humanoid task ids or demo directories).
        rewards: :data:`seqreward.METHODS` names.
        seeds: RNG seeds.
        steps: environment steps of every run.
        algos: algorithms among the env's (default: its first).
        options: further config fields, the same for every run.
        grid: config fields and the values each takes, crossed with the rest (a run's
            directory name gets ``-field=value`` for each).
        per_reward: ``{reward: {field: value}}``, config fields set for one reward's runs only
            (over ``options``; e.g. each reward's tuned temperature). Run directories do not
            change, and ``seqreward report`` reads such a field as part of the method, not as a
            setting of its own.
        cpus_per_run, gpus_per_run: resources one run needs (declared to Ray; the local
            backend runs ``cores // cpus_per_run`` at once).
        description: free text.
        source: where the sweep was read from (its errors name it; not part of the sweep).
    """

    env: str
    tasks: tuple[str, ...]
    rewards: tuple[str, ...]
    seeds: tuple[int, ...]
    steps: int
    algos: tuple[str, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    grid: Mapping[str, Sequence[Any]] = field(default_factory=dict)
    per_reward: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    cpus_per_run: float = 1.0
    gpus_per_run: float = 0.0
    description: str = ""
    source: str = field(default="sweep", compare=False)

    def __post_init__(self) -> None:
        kind = get_env(self.env)
        if not self.algos:
            object.__setattr__(self, "algos", kind.algos[:1])
        for name in ("tasks", "rewards", "seeds", "algos"):
            values = getattr(self, name)
            if isinstance(values, str | int) or not values:
                raise ValueError(f"{name} must be a non-empty list, got {values!r}.")
            object.__setattr__(self, name, tuple(values))
            if len(set(values)) != len(values):
                raise ValueError(f"{name} lists a value twice: {list(values)}.")
        for task in self.tasks:
            if not isinstance(task, str):
                raise ValueError(f"tasks must be strings, got {task!r}.")
        for seed in self.seeds:
            if not isinstance(seed, int) or isinstance(seed, bool):
                raise ValueError(f"seeds must be integers, got {seed!r}.")
        for algo in self.algos:
            if algo not in kind.algos:
                fields = {f.name for f in dataclasses.fields(kind.config_class)}
                option = kind.algo_field is None and "algo" in fields  # nav: DQN is an option
                hint = f" (other learners are its config's algo: grid: {{algo: [{algo}]}})"
                raise ValueError(
                    f"algo {algo!r} is not available for env {self.env}; "
                    f"valid algos are {', '.join(kind.algos)}{hint if option else ''}."
                )
        if not isinstance(self.steps, int) or isinstance(self.steps, bool) or self.steps < 1:
            raise ValueError(f"steps must be a positive integer, got {self.steps!r}.")
        for name in ("cpus_per_run", "gpus_per_run"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(
                    f"{name} must be a number (the {name[:3].upper()}s one run needs, e.g. "
                    f"{name}: 1 or 0.5), got {value!r}."
                )
            object.__setattr__(self, name, float(value))
        if self.cpus_per_run <= 0 or self.gpus_per_run < 0:
            raise ValueError(
                f"cpus_per_run must be > 0 and gpus_per_run >= 0, got {self.cpus_per_run} "
                f"and {self.gpus_per_run}."
            )
        valid = kind.option_fields()
        for key, values in self.grid.items():
            if key in self.options:
                raise ValueError(f"{key!r} is both a sweep option and a grid field; keep one.")
            if isinstance(values, str | bytes) or not isinstance(values, Sequence) or not values:
                raise ValueError(f"grid field {key!r} needs a non-empty list of values.")
            if key not in valid:
                raise ValueError(_unknown_key_message(key, self.env))
            for value in values:
                _check_type(key, value, valid[key])
        for key, value in self.options.items():
            if key not in valid:
                raise ValueError(_unknown_key_message(key, self.env))
            _check_type(key, value, valid[key])
        for reward, fields in self.per_reward.items():
            if reward not in self.rewards:
                raise ValueError(
                    f"per_reward names reward {reward!r}, which is not in rewards "
                    f"{list(self.rewards)}; add it there or remove its entry."
                )
            if not isinstance(fields, Mapping) or not fields:
                raise ValueError(
                    f"per_reward[{reward!r}] must map config fields to values, got {fields!r}."
                )
            for key, value in fields.items():
                if key in self.grid:
                    raise ValueError(
                        f"{key!r} is both a grid field and a per_reward field; keep one."
                    )
                if key not in valid:
                    raise ValueError(
                        f"per_reward[{reward!r}]: {_unknown_key_message(key, self.env)}"
                    )
                _check_type(key, value, valid[key])

    def runs(self, out: str | Path) -> list[RunSpec]:
        """Every run, seeds outermost (a half-done sweep has whole seeds), configs validated."""
        kind = get_env(self.env)
        config_class = kind.config_class
        for task in self.tasks:
            if kind.check_task is not None:
                kind.check_task(task)  # a task naming no demo fails before anything starts
        runs, labels = [], []
        names = list(self.grid)
        points = list(itertools.product(*(self.grid[n] for n in names)))
        combos = itertools.product(self.seeds, self.tasks, self.rewards, self.algos, points)
        for seed, task, reward, algo, point in combos:
            fields = {
                kind.task_field: task,
                "reward": reward,
                "seed": seed,
                "steps": self.steps,
                **copy.deepcopy(dict(self.options)),  # no dict shared by runs
                **copy.deepcopy(dict(self.per_reward.get(reward, {}))),
                **copy.deepcopy(dict(zip(names, point, strict=True))),
            }
            if kind.algo_field:
                fields[kind.algo_field] = algo
            try:
                config = config_class(**fields)
            except ValueError as error:  # which run of which file: its fields come from several
                where = f"task={task}, reward={reward}, seed={seed}"
                where += f", algo={algo}" if len(self.algos) > 1 else ""
                where += "".join(f", {n}={v}" for n, v in zip(names, point, strict=True))
                kind_of = UsageError if isinstance(error, UsageError) else ValueError
                raise kind_of(f"{self.source}: run ({where}): {error}") from None
            path = run_path(out, self.env, task, reward, algo, seed)
            label = "-".join(f"{n}={v}" for n, v in zip(names, point, strict=True))
            if names:
                path = path.with_name(f"{path.name}-{slug(label)}")
            runs.append(RunSpec(self.env, task, reward, algo, seed, config, path))
            labels.append(label)
        seen: dict[Path, RunSpec] = {}
        for run, label in zip(runs, labels, strict=True):
            other = seen.setdefault(run.path, run)
            if other is run:
                continue
            if other.task != run.task:
                raise ValueError(
                    f"two tasks share a run directory name ({other.task!r} and {run.task!r}, "
                    f"both {slug(run.task)}); rename one of them."
                )
            raise ValueError(  # the same task: two grid points with one slug
                f"two grid points share a run directory name ({run.path.name}): "
                f"{labels[runs.index(other)]} and {label}; drop a repeated value or make the "
                "values differ in more than punctuation."
            )
        return runs

    def to_dict(self) -> dict[str, Any]:
        """The sweep as a sweep file would write it (``algo`` a list, options inlined)."""
        data = {
            "env": self.env,
            "tasks": list(self.tasks),
            "rewards": list(self.rewards),
            "seeds": list(self.seeds),
            "steps": self.steps,
            "algo": list(self.algos),
            "cpus_per_run": self.cpus_per_run,
            "gpus_per_run": self.gpus_per_run,
            **dict(self.options),
        }
        if self.grid:
            data["grid"] = {k: list(v) for k, v in self.grid.items()}
        if self.per_reward:
            data["per_reward"] = {r: dict(f) for r, f in self.per_reward.items()}
        if self.description:
            data["description"] = self.description
        return data


def _unknown_key_message(key: str, env: str) -> str:
    kind = get_env(env)
    if key == "steps":  # a grid or per_reward field: the top-level key is the only one
        return (
            "sweep key 'steps' is set by the sweep itself, one budget for every run: set the "
            "top-level 'steps' key (several budgets: one sweep file each, each its own --out)."
        )
    if key == kind.algo_field:
        return (
            f"sweep key {key!r} is set by the sweep itself: list the algorithms in the top-level "
            "'algo' key (e.g. algo: [sac, crossq]), crossed with the rest."
        )
    if key in kind.fixed_fields:
        plural = {kind.task_field: "tasks", "reward": "rewards", "seed": "seeds"}[key]
        return f"sweep key {key!r} is set by the sweep itself; use {plural!r} instead."
    valid = [*SWEEP_KEYS, *sorted(kind.option_fields())]
    hint = difflib.get_close_matches(key.replace("-", "_"), valid, n=1)
    return (
        f"unknown sweep key {key!r}"
        + (f" (did you mean {hint[0]!r}?)" if hint else "")
        + f"; valid keys for env {env!r} are: {', '.join(valid)}."
    )


def _check_type(name: str, value: Any, hint: Any) -> None:
    """Raise ValueError unless ``value`` fits the config field's type ``hint``."""
    if not _fits(value, hint):
        shown = getattr(hint, "__name__", None) or str(hint).replace("typing.", "")
        raise ValueError(f"sweep option {name}={value!r} has the wrong type; expected {shown}.")


def _fits(value: Any, hint: Any) -> bool:
    origin = typing.get_origin(hint)
    if hint is Any:
        return True
    if origin in (typing.Union, types.UnionType):
        return any(_fits(value, arg) for arg in typing.get_args(hint))
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if origin in (list, tuple):
        args = typing.get_args(hint)
        return isinstance(value, list | tuple) and all(_fits(v, args[0]) for v in value)
    if origin is dict:
        return isinstance(value, dict)
    return isinstance(value, hint) if isinstance(hint, type) else True


def sweep_from_mapping(data: Mapping[str, Any], source: str = "sweep") -> Sweep:
    """A :class:`Sweep` from a parsed sweep file; unknown or missing keys raise ValueError."""
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{source}: a sweep file must be a YAML mapping, got {type(data).__name__}."
        )
    env = data.get("env")
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise ValueError(
            f"{source}: missing sweep key(s) {', '.join(missing)}; a sweep needs "
            f"{', '.join(REQUIRED_KEYS)}."
        )
    try:
        options_allowed = get_env(str(env)).option_fields()
    except UsageError as error:
        raise ValueError(f"{source}: {error}") from None
    options = {}
    for key, value in data.items():
        if key in SWEEP_KEYS:
            continue
        if key not in options_allowed:
            raise ValueError(f"{source}: {_unknown_key_message(str(key), env)}")
        options[key] = value
    algos = data.get("algo") or ()
    try:
        return Sweep(
            env=env,
            tasks=_as_list(data["tasks"]),
            rewards=_as_list(data["rewards"]),
            seeds=_as_list(data["seeds"]),
            steps=data["steps"],
            algos=tuple(_as_list(algos)),
            options=options,
            grid=_mapping(data.get("grid"), "grid", "config fields to lists of values"),
            per_reward=_mapping(
                data.get("per_reward"), "per_reward", "rewards to {field: value} mappings"
            ),
            cpus_per_run=data.get("cpus_per_run", 1),
            gpus_per_run=data.get("gpus_per_run", 0),
            description=str(data.get("description", "")),
            source=source,
        )
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None


def _mapping(value: Any, key: str, maps: str) -> dict[str, Any]:
    """The sweep file's ``key`` (None: absent) as a dict with string keys; ``maps`` says what
    it must map, for the error."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"{key} must map {maps}, got {value!r}.")
    return {str(k): v for k, v in value.items()}


def _as_list(value: Any) -> Any:
    return [value] if isinstance(value, str | int) and not isinstance(value, bool) else value


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file (YAML)."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"sweep file {str(path)!r} does not exist.")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        message = " ".join(str(error).split())  # one line
        raise UsageError(f"{path}: not valid YAML: {message}") from None
    return sweep_from_mapping(data, source=str(path))
