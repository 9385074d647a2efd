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

Modules: :mod:`~seqreward.experiments.sweep.schema` (the sweep file, :class:`Sweep`, the
:class:`RunSpec` s), :mod:`~seqreward.experiments.sweep.paths` (run directories),
:mod:`~seqreward.experiments.sweep.status` (done, resume or new),
:mod:`~seqreward.experiments.sweep.locking`, :mod:`~seqreward.experiments.sweep.worker` (what
a worker process runs), :mod:`~seqreward.experiments.sweep.backends` and
:mod:`~seqreward.experiments.sweep.driver` (:func:`run_sweep`).
"""

from seqreward.experiments.sweep.backends import BACKENDS
from seqreward.experiments.sweep.driver import FAILED_FILE, RunResult, SweepFailed, run_sweep
from seqreward.experiments.sweep.paths import (
    nearest_sweep_file,
    records_folder,
    run_name,
    run_path,
    slug,
)
from seqreward.experiments.sweep.schema import (
    REQUIRED_KEYS,
    SWEEP_KEYS,
    RunSpec,
    Sweep,
    load_sweep,
    sweep_from_mapping,
)
from seqreward.experiments.sweep.status import describe_plan, plan_sweep, run_status
from seqreward.experiments.sweep.worker import execute_run

__all__ = [
    "BACKENDS",
    "FAILED_FILE",
    "REQUIRED_KEYS",
    "SWEEP_KEYS",
    "RunResult",
    "RunSpec",
    "Sweep",
    "SweepFailed",
    "describe_plan",
    "execute_run",
    "load_sweep",
    "nearest_sweep_file",
    "plan_sweep",
    "records_folder",
    "run_name",
    "run_path",
    "run_status",
    "run_sweep",
    "slug",
    "sweep_from_mapping",
]
