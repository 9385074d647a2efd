"""Sweeps: every (seed, task, reward, algorithm) run of an experiment file, resumable.

``seqreward sweep experiments/nav.yaml --out DIR`` reads a YAML file such as::

    env: nav                      # a registered env (`seqreward.registry`): nav, humanoid, ...
    tasks: [constant-pace, variable-pace]   # the env's task ids (nav demos, humanoid tasks)
    rewards: [sdtw+, ot]          # `seqreward methods`
    seeds: [9, 1, 2]
    steps: 100000
    algo: sac                     # optional: one name or a list (humanoid: sac, crossq)
    ent_coef: 0.25                # optional: any other field of the env's config
    grid: {tau_reward: [0.05, 0.1]}   # optional: config fields whose values are crossed too
    per_reward: {ot: {tau_reward: 0.3}}  # optional: fields set for one reward's runs only
    cpus_per_run: 1               # optional: resources one run needs (the Ray backend
    gpus_per_run: 0               #   declares them; the local one runs cores // cpus at once)
    description: free text        # optional, ignored

and trains the cross product into ordinary run directories::

    DIR/sweep.json                         the resolved sweep (read by `seqreward report`)
    DIR/runs/<task>/<reward>/seed<k>/          an env with one algorithm field (nav)
    DIR/runs/<task>/<reward>/<algo>-seed<k>/   an env whose config names its algorithm

Every config is built (and so validated) before anything starts. A run whose ``summary.json``
reaches ``steps`` is skipped; a run with a checkpoint is resumed from it (no lost or repeated
steps: :class:`~seqreward.training.run.Run`). So a sweep can be stopped at any moment and the
same command continues it. A run directory trained with a different config is never touched: the
sweep stops with an error naming the field.

Backends: ``local`` (a spawn-started process pool; fork breaks MuJoCo's EGL context) and ``ray``
(one Ray task per run with its CPUs/GPUs declared, on a new local instance or an existing cluster
given by ``address``; a cluster needs seqreward installed on every node and DIR on a filesystem
all nodes share).
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import fcntl
import itertools
import json
import os
import re
import shutil
import signal
import sys
import types
import typing
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError
from seqreward.io import remove_partial_writes, write_json, write_text
from seqreward.registry import get_env

BACKENDS = ("local", "ray")
# A failed run's directory holds its error here until a rerun finishes it.
FAILED_FILE = "failed.txt"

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
class RunResult:
    """What a sweep did with one run: ``skipped`` (already finished), ``trained``, ``resumed``
    (continued from a checkpoint) or ``failed`` (``error`` says why)."""

    run: RunSpec
    status: str
    summary: dict[str, Any] | None = None
    error: str = ""


class SweepFailed(RuntimeError):
    """Some runs of a sweep failed; the others finished. ``results`` holds every run's result."""

    def __init__(self, results: list[RunResult]) -> None:
        self.results = results
        failed = [r for r in results if r.status == "failed"]
        lines = [f"  {r.run.path}: {r.error.strip().splitlines()[-1]}" for r in failed]
        super().__init__(
            f"{len(failed)} of {len(results)} runs failed:\n"
            + "\n".join(lines)
            + "\nFix the cause and rerun the same command: finished runs are skipped."
        )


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
                raise ValueError(
                    f"algo {algo!r} is not available for env {self.env}; "
                    f"valid algos are {', '.join(kind.algos)}."
                )
        if not isinstance(self.steps, int) or isinstance(self.steps, bool) or self.steps < 1:
            raise ValueError(f"steps must be a positive integer, got {self.steps!r}.")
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
            config = config_class(**fields)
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
    if key in kind.fixed_fields:
        plural = {kind.task_field: "tasks", "reward": "rewards", "seed": "seeds"}.get(key, key)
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
            grid=_grid(data.get("grid")),
            per_reward=_per_reward(data.get("per_reward")),
            cpus_per_run=float(data.get("cpus_per_run", 1)),
            gpus_per_run=float(data.get("gpus_per_run", 0)),
            description=str(data.get("description", "")),
        )
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None


def _grid(value: Any) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"grid must map config fields to lists of values, got {value!r}.")
    return {str(k): v for k, v in value.items()}


def _per_reward(value: Any) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(
            f"per_reward must map rewards to {{field: value}} mappings, got {value!r}."
        )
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


def slug(text: str) -> str:
    """A file-name-safe form of ``text`` (task ids, setting labels)."""
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", text).strip("_.") or "task"


def run_name(env: str, task: str, reward: str, algo: str, seed: int) -> Path:
    """A run's directory below its root, the same for ``train`` and ``sweep``:
    ``<task>/<reward>/<algo>-seed<k>``, or ``.../seed<k>`` for an env whose algorithm is not a
    config field (nav) when the run uses its default algorithm."""
    spec = get_env(env)
    plain = spec.algo_field is None and algo == spec.algos[0]
    return Path(slug(task)) / reward / (f"seed{seed}" if plain else f"{algo}-seed{seed}")


def run_path(out: str | Path, env: str, task: str, reward: str, algo: str, seed: int) -> Path:
    """``out/runs/`` + :func:`run_name`: where a sweep puts a run."""
    return Path(out) / "runs" / run_name(env, task, reward, algo, seed)


# -- status of a run directory ---------------------------------------------------------------


def records_folder(sweep_file: str | Path) -> str | None:
    """The folder a sweep file's records go to, where its header names the command that makes
    them (``#   seqreward sweep FILE --out DIR``): that ``DIR``, relative to where the command
    runs; None when the file names no ``--out``."""
    words = Path(sweep_file).read_text().split()
    return next((b for a, b in itertools.pairwise(words) if a == "--out"), None)


def nearest_sweep_file(run: str | Path, root: str | Path) -> Path | None:
    """The ``sweep.json`` nearest above the run directory ``run``, looking no higher than
    ``root``: the sweep that wrote the run, or the sweep whose folder holds it (None: none)."""
    root = Path(root)
    for folder in Path(run).parents:
        if (folder / "sweep.json").is_file():
            return folder / "sweep.json"
        if folder == root:
            break
    return None


def _load_json(path: Path) -> dict[str, Any] | None:
    return json.loads(path.read_text()) if path.is_file() else None


def run_status(run: RunSpec) -> str:
    """``done`` (summary reaches the steps), ``resume`` (a checkpoint to continue from) or
    ``new`` (train from scratch). Raises ValueError when the directory holds another config."""
    saved = _load_json(run.path / "config.json")
    if saved is not None:
        wanted = json.loads(json.dumps(dataclasses.asdict(run.config), default=str))
        for key, value in wanted.items():
            if key != "steps" and key in saved["config"] and saved["config"][key] != value:
                raise UsageError(
                    f"{run.path} holds a run with {key}={saved['config'][key]!r}, but the sweep "
                    f"asks for {key}={value!r}; give the sweep another --out or delete that run."
                )
    summary = _load_json(run.path / "summary.json")
    if summary is not None and summary.get("steps", 0) >= run.config.steps:
        return "done"
    if (run.path / "checkpoint" / "state.pkl").is_file():
        return "resume"
    return "new"


def execute_run(run: RunSpec) -> dict[str, Any]:
    """Train, continue or (already finished) just read one run in this process; returns its
    summary. The status is taken again here, so a retried task (Ray retries a task whose worker
    died) continues from the checkpoint its first attempt wrote.

    The run's directory is locked while it trains (``.run.lock``): a worker that outlived its
    sweep's driver (a killed Ray driver leaves its cluster's tasks running for a while) keeps
    training its run, and a restarted sweep waits for it, then finds the run done or resumes
    it -- never two writers in one run directory.

    Top-level so that spawned pool workers and Ray workers can import it.
    """
    run.path.mkdir(parents=True, exist_ok=True)
    with (run.path / ".run.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released by the OS when its holder dies
        status = run_status(run)
        if status == "done":
            return json.loads((run.path / "summary.json").read_text())
        if status == "new":
            shutil.rmtree(run.path / "tb", ignore_errors=True)  # a killed attempt's events
        spec = get_env(run.env, module=type(run.config).__module__)
        return spec.train(run.config, run.path, resume=status == "resume", progress=False)


# -- backends --------------------------------------------------------------------------------

Submit = Callable[[list[tuple[RunSpec, str]]], Iterator[tuple[RunSpec, str, Any]]]


def _die_with_driver(driver: int) -> None:
    """Pool-worker initializer: the worker is killed when the sweep that started it dies (a
    SIGKILL or SIGTERM to the driver alone would otherwise leave it training, unseen). Linux's
    PR_SET_PDEATHSIG; elsewhere the worker outlives a killed driver until its run ends (its run
    lock keeps a restarted sweep from writing beside it)."""
    import ctypes
    import ctypes.util

    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    pr_set_pdeathsig = 1
    libc.prctl(pr_set_pdeathsig, signal.SIGKILL)
    if os.getppid() != driver:  # the driver died before the call above
        os._exit(1)


def _local_backend(workers: int) -> Submit:
    def submit(todo: list[tuple[RunSpec, str]]) -> Iterator[tuple[RunSpec, str, Any]]:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(todo)),
            mp_context=context,
            initializer=_die_with_driver,
            initargs=(os.getpid(),),
        )
        try:
            futures = {pool.submit(execute_run, run): (run, status) for run, status in todo}
            for future in as_completed(futures):
                run, status = futures[future]
                error = future.exception()
                yield run, status, error if error is not None else future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    return submit


def _ray_backend(address: str | None, workers: int | None, cpus: float, gpus: float) -> Submit:
    def submit(todo: list[tuple[RunSpec, str]]) -> Iterator[tuple[RunSpec, str, Any]]:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        try:
            import ray
        except ImportError as error:
            raise UsageError(
                "--backend ray needs Ray: pip install 'seqreward[cluster]' (or pip install ray)."
            ) from error

        from seqreward.training.resume import ALLOW_VERSION_CHANGE

        started = not ray.is_initialized()
        if started and address:  # a cluster's workers get only what the driver passes on
            passed = {k: os.environ[k] for k in (ALLOW_VERSION_CHANGE,) if k in os.environ}
            env = {"runtime_env": {"env_vars": passed}} if passed else {}
            ray.init(address=address, log_to_driver=False, **env)
        elif started:
            num_cpus = int(workers * cpus) if workers else os.cpu_count()
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        try:
            remote = ray.remote(execute_run).options(num_cpus=cpus, num_gpus=gpus, max_retries=2)
            pending = {remote.remote(run): (run, status) for run, status in todo}
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                run, status = pending.pop(ready[0])
                try:
                    yield run, status, ray.get(ready[0])
                except Exception as error:  # a RayTaskError wraps the run's exception
                    yield run, status, error
        finally:
            if started:
                ray.shutdown()

    return submit


@contextmanager
def _sweep_lock(out: Path) -> Iterator[None]:
    """One sweep at a time per output directory (two would train the same runs twice)."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / ".sweep.lock").open("w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise UsageError(
                f"another sweep is writing to {out} (it holds {out / '.sweep.lock'}); "
                "wait for it to finish or give this one another --out."
            ) from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def plan_sweep(sweep: Sweep, out: str | Path) -> list[tuple[RunSpec, str]]:
    """Every run with its status (``done``, ``resume``, ``new``); validates everything first."""
    return [(run, run_status(run)) for run in sweep.runs(out)]


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
) -> list[RunResult]:
    """Train every unfinished run of ``sweep`` into ``out``; returns one result per run.

    Args:
        sweep: the validated sweep.
        out: the sweep directory (created); ``out/sweep.json`` records the sweep.
        backend: ``local`` (spawn process pool) or ``ray``.
        workers: runs at once on the local backend (default ``cores // cpus_per_run``); with a
            new local Ray instance, its CPU count is ``workers * cpus_per_run``.
        address: an existing Ray cluster (``ray``: ``auto`` or ``HOST:PORT``); None starts a
            local instance.
        progress: a tqdm bar over runs.

    Raises:
        ValueError: an invalid config, a run directory holding another config, or another sweep
            running on ``out`` -- before anything is trained.
        SweepFailed: after every other run finished, when some runs failed (each failed run's
            error is also in its directory's ``failed.txt``, removed when a rerun finishes it).
    """
    from tqdm.auto import tqdm

    if backend not in BACKENDS:
        raise UsageError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}.")
    if workers is not None and workers < 1:
        raise UsageError(f"workers must be >= 1, got {workers}.")
    if address and backend != "ray":
        raise UsageError("--address is for --backend ray; add --backend ray or drop --address.")
    out = Path(out)
    plan = plan_sweep(sweep, out)
    with _sweep_lock(out):
        remove_partial_writes(out)  # a killed sweep's half-written sweep.json (runs: their own)
        write_json(out / "sweep.json", sweep.to_dict())
        results = {
            run.path: RunResult(run, "skipped", summary=_load_json(run.path / "summary.json"))
            for run, status in plan
            if status == "done"
        }
        todo = [(run, status) for run, status in plan if status != "done"]
        from seqreward.errors import note
        from seqreward.training.run import rounding_note

        for message in dict.fromkeys(rounding_note(run.config) for run, _ in todo):
            if message is not None:  # here once, not in each worker
                note(message)
        if todo:
            cores = os.cpu_count() or 1
            n_workers = workers or max(1, int(cores // sweep.cpus_per_run))
            if backend == "local":
                submit = _local_backend(n_workers)
            else:
                submit = _ray_backend(address, workers, sweep.cpus_per_run, sweep.gpus_per_run)
            bar = tqdm(
                total=len(plan),
                initial=len(plan) - len(todo),
                desc=f"sweep {out.name}",
                unit="run",
                disable=not progress,
            )
            for run, status, value in submit(todo):
                if isinstance(value, BaseException):
                    message = f"{type(value).__name__}: {value}"
                    results[run.path] = RunResult(run, "failed", error=message)
                    run.path.mkdir(parents=True, exist_ok=True)
                    write_text(run.path / FAILED_FILE, message + "\n")  # the run's own record
                    bar.set_postfix_str(f"{run.label}: FAILED")
                else:
                    (run.path / FAILED_FILE).unlink(missing_ok=True)
                    done = "resumed" if status == "resume" else "trained"
                    results[run.path] = RunResult(run, done, summary=value)
                    bar.set_postfix_str(f"{run.label}: {value['final_success']:.2f}")
                bar.update()
            bar.close()
    ordered = [results[run.path] for run, _ in plan]
    if any(r.status == "failed" for r in ordered):
        raise SweepFailed(ordered)
    return ordered


def describe_plan(plan: Sequence[tuple[RunSpec, str]]) -> str:
    """One line per status: how many runs are done, to resume, to train."""
    counts = {s: sum(1 for _, status in plan if status == s) for s in ("done", "resume", "new")}
    return (
        f"{len(plan)} runs: {counts['done']} finished (skipped), {counts['resume']} to resume "
        f"from a checkpoint, {counts['new']} to train"
    )
