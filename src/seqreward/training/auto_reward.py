"""``reward="auto"``: a run that diagnoses its own demo and trains the recommended reward."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

from seqreward.errors import UsageError, note
from seqreward.io import write_json


def chosen_reward(run: Any, resume: bool) -> Any:
    """``reward="auto"`` for ``run`` (a :class:`~seqreward.training.run.Run`): its config with
    the reward the env's diagnosis recommends for its demo, at the recommended options
    (temperature included, in ``reward_options``). The diagnosis (``summary.csv``,
    ``diagnosis.csv``, the heatmap) and the choice (``choice.json``) go to ``diagnosis/`` in
    the run directory; a resumed run reads the choice back from its ``config.json``.

    What ``seqreward diagnose`` prints under its table (the recommendation, a weak margin, the
    shipped calibration's chance, the demo's warnings) is said as notes before training, and the
    warnings are kept in ``choice.json``. The diagnosis discounts returns by the run's own
    ``gamma`` where its config has one.

    Raises:
        UsageError: options given with ``auto`` (the config refuses them too), the env has no
            diagnosis hook, or no reward is recommended.
    """
    from seqreward.training.common import check_auto_options

    check_auto_options(run.config)  # a config class whose own checks skip it
    saved = run.out / "config.json"
    if resume and saved.is_file():
        chosen = json.loads(saved.read_text())["config"]
        return dataclasses.replace(
            run.config, reward=chosen["reward"], reward_options=chosen["reward_options"]
        )
    from seqreward.diagnosis.calibration import load_calibration
    from seqreward.diagnosis.core import diagnose_env_setup, recommended_variant
    from seqreward.diagnosis.output import verdict_lines, write_diagnosis
    from seqreward.rewards import METHODS

    spec = run._spec()
    if spec.diagnosis is None:
        raise UsageError(
            f"--reward auto needs the env's diagnosis hook; env {spec.name!r} has none: "
            "name a reward, or diagnose the demo with `seqreward diagnose --demo`."
        )
    scored = dataclasses.replace(run.config, reward=next(iter(METHODS)), reward_options={})
    setup = spec.diagnosis(scored, (1, 2, 3, 4, 5), (), run.progress)
    discount = getattr(run.config, "gamma", 0.99)  # the learner's, as `diagnose --discount`
    diagnosis = diagnose_env_setup(setup, discount=discount, progress=run.progress)
    folder = run.out / "diagnosis"
    write_diagnosis(diagnosis, folder, title=f"--reward auto: {run.task}")
    for line in verdict_lines(diagnosis, load_calibration(spec.name)):
        note(f"--reward auto: {line}")
    variant = recommended_variant(diagnosis)
    if variant is None:
        raise UsageError(
            f"--reward auto: the diagnosis of {run.task}'s demo recommends no reward (each "
            f"ranks a failing episode first or is flagged; {folder / 'summary.csv'}); name "
            "a reward yourself."
        )
    best = diagnosis.recommendation
    choice = {"reward": variant.method, "options": dict(variant.options)}
    choice.update({k: best[k] for k in ("temperature", "margin", "near_share")})
    choice["warnings"] = list(diagnosis.warnings)
    write_json(folder / "choice.json", choice)
    note(f"--reward auto: {variant.method} ({variant.described_options}) for {run.task}")
    return dataclasses.replace(
        run.config, reward=variant.method, reward_options=dict(variant.options)
    )
