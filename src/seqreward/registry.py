"""The environment registry: one :class:`EnvSpec` per environment, registered once.

Everything generic goes through it: ``seqreward train ENV`` and ``seqreward demo ENV``, sweeps
(``env:`` of a sweep file), ``seqreward report`` (which env a run directory belongs to, its
scores' names, curves and extra figures) and ``seqreward inspect``. An environment is one
module that defines its config dataclass and its :class:`~seqreward.training.run.Run`
subclass and calls :func:`register` (``examples/custom_env.py`` is a complete one)::

    from seqreward.registry import EnvSpec, register

    register(EnvSpec(name="toy", summary="...", config_class=ToyConfig, run_class=ToyRun))

Every env is found the same way. A package names its env modules in the ``seqreward.envs``
entry-point group (``name = "pkg.module"``; seqreward's own nav, humanoid and Meta-World are
found so, from its ``pyproject.toml``), a script imports its module, and the command line also
imports the modules named in ``SEQREWARD_ENV_MODULES`` (comma-separated). Run directories
record the registering module (``config.json``'s ``env_module``), so a spawned sweep worker or
a later ``seqreward report`` finds the env again; an env that an entry point registers is found
by name, whatever module an older record names.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError
from seqreward.training.run import CONFIG_FIELDS, REQUIRED_HOOKS, Run


class RegistrationError(TypeError):
    """An env's :class:`EnvSpec`, config or run class lacks what every env defines; the
    message names the env, what is missing and where the list of what is needed lives."""


ENTRY_POINT_GROUP = "seqreward.envs"
# Comma-separated modules that register envs, imported with the built-ins (for the CLI).
ENV_MODULES_VARIABLE = "SEQREWARD_ENV_MODULES"


@dataclass(frozen=True)
class ReportSpec:
    """How ``seqreward report`` presents an env's runs (every part optional).

    Attributes:
        metric: what the env's ``success`` column measures, in one line.
        scores: ``{summary.json key: (table column, label)}``: the env's own names for the
            shared ``final_success`` / ``last3_success`` (applied to its runs only), and
            further scores the report analyses beside them (e.g. Meta-World's success steps).
        curves: ``{metrics.csv column: axis label}``: the env's name for the ``success`` curve
            and further columns drawn as learning curves.
        curve_title: the learning-curve heading.
        floor: ``(summary.json key, what it is)`` of a per-task reference score shown beside
            the scores and on the curves (a score a trivial policy reaches); None: no floor
            column.
        parts: extra report blocks of one setting,
            ``(out_dir, setting, records, tasks, methods) -> blocks`` (nav: the final paths),
            or its ``"module:function"`` name, imported when a report needs it (an env's
            training module then imports nothing of the report's).
    """

    metric: str = "success"
    scores: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    curves: Mapping[str, str] = field(default_factory=dict)
    curve_title: str = "Learning curves"
    floor: tuple[str, str] | None = None
    parts: Callable[..., list] | str | None = None


@dataclass(frozen=True)
class DemoSpec:
    """``seqreward demo NAME``: writes a demonstration.

    Attributes:
        config: the dataclass of the command's options (a flag per field).
        write: ``(config instance, out_dir) -> written directory``.
    """

    config: type
    write: Callable[[Any, Path], Path]


@dataclass(frozen=True)
class InspectSpec:
    """How ``seqreward inspect`` recognises and compares an env's state frames.

    Attributes:
        frame_shape: the shape of one learner frame the env's reward compares; a rollout of
            frames of this shape is the env's.
        cost: ``(learner (T, ...), demo (M, ...)) -> cost (T, M)``, the env's distance.
        task_demo: ``(task id, video, render) -> demo`` for ``inspect --demo TASK``: the
            task's demo as states, or as frames with ``video`` (rendered as ``render`` says);
            raises ValueError for a task it does not know. None: demos are files only.
    """

    frame_shape: tuple[int, ...]
    cost: Callable[..., Any]
    task_demo: Callable[..., Any] | None = None


@dataclass(frozen=True)
class EnvSpec:
    """How seqreward trains, sweeps, reports and inspects one environment: a small core, and
    the optional parts grouped by the command they serve.

    Attributes:
        name: the env's id (``seqreward train NAME``, ``env: NAME`` in a sweep file), given
            once: :func:`register` sets the run class's ``env`` from it.
        summary: one line for ``--help``.
        config_class: the run's config dataclass, with the fields of
            :class:`~seqreward.training.run.RunConfig`, the task field and a ``rollout_steps``
            property; its ``__post_init__`` validates a config (raising
            :class:`~seqreward.errors.UsageError`); its docstring's ``Attributes:`` section is
            the CLI help of its fields; an optional class tuple ``LEARNER_FIELDS`` names the
            fields that set the learner only (``seqreward diagnose NAME`` has no flag for them).
        run_class: the :class:`~seqreward.training.run.Run` subclass that trains a config.
        task_field: the config field a task id goes to (``task``; nav: ``demo``).
        algos: the algorithms the env trains with; the first is the default.
        algo_field: the config field the algorithm goes to (None: the env has one algorithm).
        check_task: raises ValueError when a task id names no demonstration (called before a
            sweep starts); None: the config's own validation is the check.
        presets: named groups of config values (``seqreward train NAME --preset KEY``).
        reward_defaults: per reward, the config values ``seqreward train NAME --reward R``
            takes where neither the command line nor a preset sets them: each reward's tuned
            temperature, so the CLI's default is never a value the tuning ruled out. A dict
            field (``reward_options``) is merged key by key. Sweep files state their own
            (``per_reward``), so a committed sweep means what it meant.
        report: how ``seqreward report`` presents the runs (:class:`ReportSpec`).
        demo: ``seqreward demo NAME`` (:class:`DemoSpec`; None: no such command).
        inspect: ``seqreward inspect``'s frame shape and distance (:class:`InspectSpec`; None:
            rollouts of the env are compared with the Euclidean distance).
        diagnosis: ``(config, seeds, policy_runs, progress) ->``
            :class:`~seqreward.diagnosis.EnvDiagnosis`: the env's reference episodes for
            ``seqreward diagnose NAME`` (None: the env has none; the demo-only diagnosis
            still works on its demo).
        commands: the env's own subcommands: ``add(groups)``, or its ``"module:function"``
            name, called with a :class:`seqreward.cli.CommandGroups` while the command line is
            built (nav: ``main`` and ``audit nav``).
    """

    name: str
    summary: str
    config_class: type
    run_class: type
    task_field: str = "task"
    algos: tuple[str, ...] = ("sac",)
    algo_field: str | None = "algo"
    check_task: Callable[[str], Any] | None = None
    presets: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    reward_defaults: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    report: ReportSpec = field(default_factory=ReportSpec)
    demo: DemoSpec | None = None
    inspect: InspectSpec | None = None
    diagnosis: Callable[..., Any] | None = None
    commands: Callable[[Any], None] | str | None = None

    def __post_init__(self) -> None:
        if not dataclasses.is_dataclass(self.config_class):
            raise RegistrationError(f"EnvSpec {self.name!r}: config_class must be a dataclass.")
        names = {f.name for f in dataclasses.fields(self.config_class)}
        needed = {*CONFIG_FIELDS, self.task_field, *([self.algo_field] if self.algo_field else [])}
        missing = sorted(needed - names)
        if missing:
            algo = (
                f", the algorithm field {self.algo_field!r} (EnvSpec.algo_field; None for an env "
                "with one algorithm)"
                if self.algo_field
                else ""
            )
            raise RegistrationError(
                f"env {self.name!r}: {self.config_class.__name__} lacks the field(s) "
                f"{', '.join(missing)}; a run's config needs seqreward.training.run.CONFIG_FIELDS "
                f"({', '.join(CONFIG_FIELDS)}; subclass RunConfig to have them), the task field "
                f"{self.task_field!r}{algo}."
            )
        if not self.algos:
            raise RegistrationError(f"env {self.name!r}: algos must name at least one algorithm.")
        for reward, values in self.reward_defaults.items():
            if unknown := sorted(set(values) - names):
                raise RegistrationError(
                    f"env {self.name!r}: reward_defaults[{reward!r}] sets {', '.join(unknown)}, "
                    f"which {self.config_class.__name__} does not have."
                )

    @property
    def module(self) -> str:
        """The module that defines the config (and registers the env on import)."""
        return self.config_class.__module__

    @property
    def fixed_fields(self) -> tuple[str, ...]:
        """Config fields a sweep sets itself (not allowed as pass-through options)."""
        return tuple(f for f in (self.task_field, "reward", "seed", "steps", self.algo_field) if f)

    def option_fields(self) -> dict[str, Any]:
        """``{field name: type hint}`` of the config fields a sweep file may pass through."""
        hints = typing.get_type_hints(self.config_class)
        return {
            f.name: hints[f.name]
            for f in dataclasses.fields(self.config_class)
            if f.name not in self.fixed_fields
        }

    def train_defaults(
        self, reward: str | None, preset: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        """The defaults of ``seqreward train NAME --reward REWARD [--preset KEY]`` under its
        flags: ``preset``'s values, else the reward's :attr:`reward_defaults` (``reward``
        None: the preset's, else the config's default reward)."""
        preset = dict(preset or {})
        if reward is None:
            reward = preset.get("reward", self.config_defaults().get("reward"))
        return {**self.reward_defaults.get(reward, {}), **preset}

    def reward_defaults_help(self) -> str | None:
        """One line for ``train NAME --help``: each reward's own defaults (None: there are none)."""
        if not self.reward_defaults:
            return None

        def shown(values: Mapping[str, Any]) -> str:
            return ", ".join(
                ", ".join(f"{k}={v}" for k, v in value.items())
                if isinstance(value, Mapping)
                else f"{name}={value}"
                for name, value in values.items()
            )

        rewards = "; ".join(f"{r}: {shown(v)}" for r, v in self.reward_defaults.items())
        return f"Each reward's tuned defaults, used where no flag sets them: {rewards}."

    def config_defaults(self) -> dict[str, Any]:
        """``{field: default}`` of the config (as JSON would hold them)."""
        import json

        from seqreward.training.common import field_defaults

        return json.loads(json.dumps(field_defaults(self.config_class), default=str))

    def algo_of(self, config: Any) -> str:
        """The algorithm of a config (or of a ``config.json`` mapping): its ``algo_field``, else
        an ``algo`` field it has, else the env's first algorithm."""
        field = self.algo_field or "algo"
        if isinstance(config, dict):
            return str(config.get(field, self.algos[0]))
        return str(getattr(config, field, self.algos[0]))

    def task_of(self, config: Any) -> str:
        """The task of a config (or of a ``config.json`` mapping)."""
        if isinstance(config, dict):
            return str(config[self.task_field])
        return str(getattr(config, self.task_field))

    def train(
        self, config: Any, out: str | Path, resume: bool = False, progress: bool = True
    ) -> dict[str, Any]:
        """Train (``resume``: continue from the last checkpoint in ``out``) one run."""
        return self.run_class(config, out, progress=progress, spec=self).run(resume=resume)


_REGISTRY: dict[str, EnvSpec] = {}
_loaded_envs = False


def resolve_hook(hook: Callable[..., Any] | str | None) -> Callable[..., Any] | None:
    """An :class:`EnvSpec` or :class:`ReportSpec` hook: the callable itself, or a
    ``"module:function"`` name imported now (so an env's module need not import the code its
    commands and report blocks use until they are asked for)."""
    if not isinstance(hook, str):
        return hook
    module, _, name = hook.partition(":")
    return getattr(importlib.import_module(module), name)


def check_contract(spec: EnvSpec) -> None:
    """Raise a TypeError naming what ``spec``'s config or run class lacks: the
    :class:`~seqreward.training.run.RunConfig` fields and ``rollout_steps``, the
    :class:`~seqreward.training.run.Run` hooks, ``metric_fields`` with ``step`` and
    ``success``, ``summary_scores`` among them, and ``Run.env`` (set here from ``spec.name``
    when the class leaves it out)."""
    where = f"env {spec.name!r}"
    config, run = spec.config_class, spec.run_class
    rollout = getattr(config, "rollout_steps", None)
    if not isinstance(rollout, property) or getattr(rollout.fget, "__qualname__", "").startswith(
        "RunConfig."
    ):
        raise RegistrationError(
            f"{where}: {config.__name__} needs a rollout_steps property (env steps of one "
            "rollout of whole episodes, e.g. n_envs * episode_length)."
        )
    if not (isinstance(run, type) and issubclass(run, Run)):
        raise RegistrationError(f"{where}: run_class must subclass seqreward.training.run.Run.")
    lacking = [h for h in REQUIRED_HOOKS if h in getattr(run, "__abstractmethods__", ())]
    if lacking:
        raise RegistrationError(
            f"{where}: {run.__name__} does not define {', '.join(lacking)} (every Run "
            f"defines {', '.join(REQUIRED_HOOKS)}: seqreward.training.run.REQUIRED_HOOKS)."
        )
    fields = getattr(run, "metric_fields", None)
    if fields is None or not {"step", "success"} <= set(fields):
        raise RegistrationError(
            f"{where}: {run.__name__}.metric_fields must list the metrics.csv columns, "
            f"'step' and 'success' among them; got {fields!r}."
        )
    if unlisted := [s for s in run.summary_scores if s not in fields]:
        raise RegistrationError(
            f"{where}: {run.__name__}.summary_scores {unlisted} are not in metric_fields."
        )
    named = run.__dict__.get("env")
    if named is None:
        run.env = spec.name
    elif named != spec.name:
        raise RegistrationError(
            f"{where}: {run.__name__}.env is {named!r}; leave it out, register sets it."
        )


def register(spec: EnvSpec, *, replace: bool = False) -> EnvSpec:
    """Add ``spec`` to the registry (``replace``: overwrite an env of the same name). Returns it.

    Registering the same spec again (a module imported twice) is a no-op. The spec's config and
    run class are checked first (:func:`check_contract`): what they lack is named here, not
    inside a run."""
    old = _REGISTRY.get(spec.name)
    if old is not None and not replace and old.module != spec.module:
        raise ValueError(
            f"env {spec.name!r} is already registered by {old.module}; pick another name or "
            "pass replace=True."
        )
    check_contract(spec)
    spec.run_class.spec = spec  # the run reads its task and algorithm through it
    _REGISTRY[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove an env (tests register temporary ones)."""
    _REGISTRY.pop(name, None)


# Modules of SEQREWARD_ENV_MODULES that failed to import: {module: the import error's text}.
_BROKEN: dict[str, str] = {}
# Modules of SEQREWARD_ENV_MODULES whose env the registry refused: {module: what it lacks}.
_REFUSED: dict[str, str] = {}


@functools.cache
def installed_env_modules() -> tuple[str, ...]:
    """The modules of the ``seqreward.envs`` entry points, in their distributions' order.
    Read once per process, as the envs are loaded once (the scan reads every installed
    distribution's metadata: ~30 ms, and a report asks once per run record)."""
    from importlib.metadata import entry_points

    return tuple(point.value for point in entry_points(group=ENTRY_POINT_GROUP))


def _load_envs() -> None:
    global _loaded_envs
    if _loaded_envs:
        return
    _loaded_envs = True
    import os

    for module in installed_env_modules():
        try:
            importlib.import_module(module)
        except Exception as error:  # a broken plugin must not break the other envs
            import warnings

            message = f"seqreward env module {module!r} (an entry point) failed to load: {error}"
            warnings.warn(message, stacklevel=2)
    extra = [m.strip() for m in os.environ.get(ENV_MODULES_VARIABLE, "").split(",") if m.strip()]
    for module in extra:  # a broken one is named when its env is asked for (env_error)
        try:
            importlib.import_module(module)
        except ImportError as error:
            _BROKEN[module] = f"{type(error).__name__}: {error}"
        except RegistrationError as error:  # named by the command that asks for its env
            _REFUSED[module] = str(error)


def _import_fix(module: str) -> str:
    top = module.split(".")[0]
    return (
        f"put the folder that holds {top} (its .py file or package) on PYTHONPATH, e.g. "
        f"`PYTHONPATH=. {ENV_MODULES_VARIABLE}={module} seqreward ...` from that folder, or "
        "pip install the package that provides it"
    )


def unknown_env_message(name: str) -> str:
    """Why env ``name`` is not registered, and the fix: a module of
    ``SEQREWARD_ENV_MODULES`` that failed to import (named with its import error), else the
    registered envs and how a new one registers."""
    _load_envs()
    if _REFUSED:
        module, why = next(iter(_REFUSED.items()))
        return f"env {name!r} is not registered: {ENV_MODULES_VARIABLE}'s {module!r} failed: {why}"
    if _BROKEN:
        broken = "; ".join(f"{m!r} ({error})" for m, error in _BROKEN.items())
        first = next(iter(_BROKEN))
        return (
            f"env {name!r} is not registered: {ENV_MODULES_VARIABLE} names {broken}, which "
            f"cannot be imported; {_import_fix(first)}."
        )
    return (
        f"unknown env {name!r}; registered envs are {', '.join(_REGISTRY)}. An env of your own "
        f"registers in its module (seqreward.registry.register); name the module in "
        f"{ENV_MODULES_VARIABLE} (e.g. `PYTHONPATH=. {ENV_MODULES_VARIABLE}=my_env seqreward "
        f"train {name}`) or import it before calling seqreward."
    )


def _installed_rank(spec: EnvSpec) -> int:
    """An env's place among the entry points' modules (after them: not installed so)."""
    modules = installed_env_modules()
    package = spec.module.rsplit(".", 1)[0]
    for k, module in enumerate(modules):
        if spec.module == module or package == module or spec.module.startswith(module + "."):
            return k
    return len(modules)


def env_names() -> list[str]:
    """The registered env names: the installed ones (entry points) first, in their order."""
    _load_envs()
    return sorted(_REGISTRY, key=lambda name: _installed_rank(_REGISTRY[name]))


def get_env(name: str, module: str | None = None) -> EnvSpec:
    """The spec of env ``name``; ``module`` (a run directory's ``env_module``) is imported
    first when the env is not registered yet.

    Raises:
        UsageError: one line naming the env, the module that cannot be imported with its import
            error and the fix, or (no such module) the registered envs and how to add one.
    """
    if name not in _REGISTRY:
        _load_envs()
    if name not in _REGISTRY and module and module not in ("__main__", "__mp_main__"):
        try:
            importlib.import_module(module)
        except ImportError as error:
            raise UsageError(
                f"env {name!r} is registered by module {module!r}, which cannot be imported "
                f"({type(error).__name__}: {error}); {_import_fix(module)}."
            ) from error
        if name not in _REGISTRY:
            raise UsageError(
                f"module {module!r} was imported but registers no env {name!r}; registered "
                f"envs are {', '.join(_REGISTRY)}."
            )
    if name not in _REGISTRY:
        raise UsageError(unknown_env_message(name))
    return _REGISTRY[name]


def find_env_for_config(record: dict[str, Any]) -> EnvSpec | None:
    """The env of a run's ``config.json`` record: its ``env`` (and ``env_module``; a
    UsageError names the module when it cannot be imported), or, for records that predate the
    field, the first env whose task field the config has (None: no env has it)."""
    if "env" in record:  # an env that cannot be found is an error naming the module
        return get_env(record["env"], record.get("env_module"))
    _load_envs()
    config = record.get("config", {})

    # such records predate the registry: nav and humanoid wrote them, so the installed envs come
    # first in their own order, whatever was registered (or imported) before them
    candidates = sorted(_REGISTRY.values(), key=_installed_rank)
    return next((s for s in candidates if s.task_field in config), None)


def envs_by_frame_shape(shape: Sequence[int]) -> list[EnvSpec]:
    """Registered envs whose learner frames have ``shape`` (for ``seqreward inspect``).

    Raises:
        UsageError: a module of ``SEQREWARD_ENV_MODULES`` cannot be imported (its env could be
            the one that compares such frames), naming it, its import error and the fix.
    """
    _load_envs()
    if _BROKEN:
        module, error = next(iter(_BROKEN.items()))
        raise UsageError(
            f"{ENV_MODULES_VARIABLE} names {module!r}, which cannot be imported ({error}), so "
            f"the env that compares frames of shape {tuple(shape)} may be missing; "
            f"{_import_fix(module)}."
        )
    return [s for s in _REGISTRY.values() if s.inspect and s.inspect.frame_shape == tuple(shape)]
