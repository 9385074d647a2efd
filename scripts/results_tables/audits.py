"""Row builders of reward audits: the scripted expert's rank among reference policies, each
policy's returns, the kind of each miss of the diagnosis, and whether a learned reward ranks
final policies as the state reward does."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

from .reported import Row


def policy_audit_rows(audit: str | Path, tasks: Sequence[str]) -> list[Row]:
    """One row per audited reward, one column per task: the scripted expert's rank among the
    reference policies and its margin over the best other one (``seqreward audit metaworld
    --out`` summaries; ``audit`` is a path in which ``{task}`` stands for the task). Tasks
    without an audit are left out; rewards come in the first audit's order."""
    found = {}
    for task in tasks:
        path = Path(str(audit).replace("{task}", task)) / "audit_summary.csv"
        if path.is_file():
            found[task] = {r["reward"]: r for r in read_csv_rows(path)}
    if not found:
        return []
    rewards = list(dict.fromkeys(k for by_reward in found.values() for k in by_reward))
    rows = []
    for reward in rewards:
        row = {"reward": reward}
        for task, by_reward in found.items():
            cell = by_reward.get(reward)
            row[task] = (
                f"{cell['expert rank'].split(' of ')[0]} ({cell['expert margin']})" if cell else "-"
            )
        rows.append(row)
    return rows


def policy_return_rows(audit: str | Path) -> list[Row]:
    """One row per reference policy of one ``seqreward audit metaworld --out`` folder, one
    column per reward: the policy's rank under that reward and, in brackets, its return scaled
    to the reward's range over the policies (1: the best-paid policy, 0: the worst); the
    policy's success steps beside its name. Policies in the first reward's rank order; none
    before the audit is written."""
    from seqreward.envs.metaworld.policy_audit import scaled_returns

    path = Path(audit) / "audit.csv"
    if not path.is_file():
        return []
    rows_in = read_csv_rows(path)
    rewards = list(dict.fromkeys(r["reward"] for r in rows_in))
    by_reward = {
        reward: {r["policy"]: r for r in rows_in if r["reward"] == reward} for reward in rewards
    }
    scaled = {
        reward: scaled_returns({p: float(r["mean_return"]) for p, r in policies.items()})
        for reward, policies in by_reward.items()
    }
    rows = []
    for policy in by_reward[rewards[0]]:
        row = {
            "policy": policy,
            "success steps": f"{float(by_reward[rewards[0]][policy]['success']):.1f}",
        }
        for reward, policies in by_reward.items():
            row[reward] = f"{policies[policy]['rank']} ({scaled[reward][policy]:.2f})"
        rows.append(row)
    return rows


def miss_kind_rows(
    validation: str | Path,
    audits: Sequence[Mapping[str, Any]],
    validation_sweep: str = "metaworld-cpu",
    study: Sequence[Mapping[str, Any]] | None = None,
) -> list[Row]:
    """Which kind each of the diagnosis's "predicted learnable, not learned" misses is, where
    an audit with learned policies exists: one row per such miss of ``validation_sweep`` in the
    validation CSV (``scripts/validate-diagnosis.py validate``) whose task has an audit folder
    in ``audits`` (``{"task": ..., "audit": folder}`` each: a ``seqreward audit metaworld
    --policy-runs`` output, scored with the sweep's rewards and temperatures).

    Read under the missed reward, returns scaled to its range over the audit's policies: when
    a learned policy that fails (0 success steps at the audit's placements) is paid as much as
    the scripted expert or more, *the diagnosis was wrong*: its references miss a failing
    policy its reward prefers to the task. Otherwise, when the reward's own learned policy
    (``learned: <reward> ... seed N``) is paid less than the expert, *the learner missed* an
    optimum the diagnosis saw. Neither (the audit has no learned policy of the reward's own):
    "not audited", instead of a guess.

    ``study``: the learner-budget study's sources (as :func:`budget_study_rows` takes them).
    Each row then also says how the missed reward did on its task with more updates and how
    the task's own reward (``env``) did at each ratio, and a "learner missed" is replaced by
    what was measured (:func:`measured_kind`; the audit's kind kept in a column of its own).
    """
    from seqreward.envs.metaworld.policy_audit import scaled_returns

    folders = {entry["task"]: Path(entry["audit"]) for entry in audits}
    rows = []
    for cell in read_csv_rows(Path(validation)):
        if (
            cell["sweep"] != validation_sweep
            or cell["verdict"] != "miss: predicted learnable, not learned"
        ):
            continue
        folder = folders.get(cell["task"])
        if folder is None or not (folder / "audit.csv").is_file():
            continue
        method = cell["method"]
        # a reward's label in the audit is its name and the options it sets: "orca (tau=0.3)"
        audit = [
            r for r in read_csv_rows(folder / "audit.csv") if r["reward"].split(" (")[0] == method
        ]
        if not audit:
            raise ValueError(
                f"{folder}/audit.csv scores no {method} reward; re-run `seqreward audit "
                f"metaworld --task {cell['task']}` with {method} in --methods."
            )
        scaled = scaled_returns({r["policy"]: float(r["mean_return"]) for r in audit})
        success = {r["policy"]: float(r["success"]) for r in audit}
        expert = scaled["scripted expert"]
        # and a learned policy's its run's: "learned: orca seed 1", "learned: sdtw+ (gamma=0.1)
        # seed 1"
        own = next(
            (
                p
                for p in scaled
                if p.startswith((f"learned: {method} seed", f"learned: {method} ("))
            ),
            None,
        )
        failing = [p for p in scaled if p.startswith("learned: ") and success[p] == 0]
        best_failing = max(failing, key=scaled.__getitem__, default=None)
        row = {
            "task": cell["task"],
            "method": method,
            "diagnosis margin": cell["margin"],
            "outcome": cell["outcome"],
            "expert (scaled)": f"{expert:.2f}",
            "own learned policy (scaled, success steps)": (
                f"{own.removeprefix('learned: ')}: {scaled[own]:.2f}, {success[own]:.1f}"
                if own
                else "-"
            ),
            "best-paid failing learned policy (scaled)": (
                f"{best_failing.removeprefix('learned: ')}: {scaled[best_failing]:.2f}"
                if best_failing
                else "-"
            ),
        }
        if best_failing is not None and scaled[best_failing] >= expert:
            row["kind"] = "diagnosis wrong: a failing policy is paid as much as the expert or more"
        elif own is not None and scaled[own] < expert:
            row["kind"] = LEARNER_MISSED
        else:
            row["kind"] = "not audited (no learned policy of this reward's in the audit)"
        rows.append(row)
    if study is None:
        return rows
    cells = _study_cells(study)
    for row in rows:
        more = {r: v for r, v in cells.get((row["task"], row["method"]), {}).items() if r != BASE}
        env = cells.get((row["task"], "env"), {})
        row["with more updates"] = _cell_text(more)
        row["env reward"] = _cell_text(env)
        row["audit's kind"] = row["kind"]
        if row["kind"] == LEARNER_MISSED:
            row["kind"] = measured_kind(more, env)
    return rows


LEARNER_MISSED = "learner missed: the expert is paid more than the learner's policy"
BASE = "0.125"  # the comparison's updates per agent step: the ratio the misses were made at


def _study_cells(study: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], dict[str, Row]]:
    """The study's misaligned-demo cells: ``{(task, reward): {ratio: its budget-study row}}``.
    A source's ``plan`` (its sweep file) names the cells it will hold: one without a record
    yet is ``pending``."""
    import yaml

    from .budget import budget_study_rows

    cells: dict[tuple[str, str], dict[str, Row]] = {}
    for source in study:
        ratio = str(source["ratio"])
        if "plan" in source:
            plan = yaml.safe_load(Path(source["plan"]).read_text())
            for task in plan["tasks"]:
                for reward in plan["rewards"]:
                    pending = {"learns": "pending", "seeds above 0": "0 of 0"}
                    cells.setdefault((task, reward), {})[ratio] = pending
        for cell in budget_study_rows([source]):
            if cell["demo"] == "medium":
                cells.setdefault((cell["task"], cell["reward"]), {})[ratio] = cell
    return cells


def _cell_text(by_ratio: Mapping[str, Row]) -> str:
    """``0.5: no (0 of 3); 1.0: pending (1 of 2)``; ``-`` where the study ran none."""
    if not by_ratio:
        return "-"
    return "; ".join(
        f"{ratio}: {cell['learns']} ({cell['seeds above 0']})"
        for ratio, cell in sorted(by_ratio.items(), key=lambda item: float(item[0]))
    )


def measured_kind(more: Mapping[str, Row], env: Mapping[str, Row]) -> str:
    """What a "learner missed" is, by the rule written before the study
    (docs/metaworld/budget-study.md), from the missed reward's cells at ratios above 0.125
    (``more``) and the ``env`` reward's cells at every ratio (``{ratio: row}``, ``learns``
    ``yes``, ``no`` or ``pending``): *starved learner* when the reward learns the task with more
    updates; else *the reward fails* when ``env`` learns it at some ratio; else *beyond this
    learner at this budget*. Undecided while a cell the answer depends on is pending. Where the
    study did not run the reward with more updates: *the reward fails at 0.125* when ``env``
    learns the task at the miss's own ratio (the learner solves it at that budget), else the
    audit's class, kept and said so."""
    learns = {ratio: cell["learns"] for ratio, cell in more.items()}
    env_learns = {ratio: cell["learns"] for ratio, cell in env.items()}
    if not learns and env_learns.get(BASE) == "yes":
        return (
            f"the reward fails at {BASE}: env learns the task at this budget "
            "(the study did not run this reward with more updates)"
        )
    if not learns:
        return f"{LEARNER_MISSED} (kept: the study did not run this reward with more updates)"
    if "yes" in learns.values():
        ratios = ", ".join(r for r, v in learns.items() if v == "yes")
        return f"starved learner: the reward learns the task at {ratios} updates per step"
    if "pending" in learns.values():
        return "pending: the reward's runs with more updates are not all recorded"
    if "yes" in env_learns.values():
        ratios = ", ".join(r for r, v in env_learns.items() if v == "yes")
        return f"the reward fails: env learns the task (at {ratios}), the reward at no ratio"
    if "pending" in env_learns.values() or not env_learns:
        return "pending: the env reward's runs on the task are not all recorded"
    return "the task is beyond this learner at this budget: neither the reward nor env learns it"


def inspect_return_rows(
    sweep: str | Path,
    inspect: str | Path,
    task: str,
    methods: Sequence[str] = ("sdtw+",),
    prefix: str = "",
    reward: str = "sdtw+",
) -> list[Row]:
    """Does a learned reward rank final policies as the state reward does? One row per final
    policy of ``sweep`` on ``task`` trained with one of ``methods``: its success and the
    ``reward`` return of its final rollout through both distances, the sums of the per-step
    rewards ``seqreward inspect`` wrote, found in ``inspect`` as
    ``<prefix><task>_<method>_seed<k>_{visual,state}.csv``. The policy's run is the sweep's run
    of that task, method and seed (``summary.csv``); its ``summary.json`` gives the success.
    With more than one method a column names the reward each policy was trained with. Best
    final success first.
    """
    sweep, inspect = Path(sweep), Path(inspect)
    runs = {
        (r["task"], r["reward"], r["seed"]): r["path"]
        for r in (read_csv_rows(sweep / "summary.csv") if (sweep / "summary.csv").is_file() else [])
    }
    rows = []
    for method in methods:
        for visual in sorted(inspect.glob(f"{prefix}{task}_{method}_seed*_visual.csv")):
            seed = visual.name.split("_seed")[1].split("_")[0]
            state = inspect / visual.name.replace("_visual.csv", "_state.csv")
            run = runs.get((task, method, seed))
            summary = sweep / run / "summary.json" if run else None
            if not state.is_file() or summary is None or not summary.is_file():
                continue
            result = json.loads(summary.read_text())
            visual_return = sum(float(r[reward]) for r in read_csv_rows(visual))
            state_return = sum(float(r[reward]) for r in read_csv_rows(state))
            rows.append(
                {
                    **({"trained with": method} if len(methods) > 1 else {}),
                    "seed": seed,
                    "final success": f"{result['final_success']:.2f}",
                    "last-3 success": f"{result['last3_success']:.2f}",
                    f"{reward.upper()} return, visual": f"{visual_return:.0f}",
                    f"{reward.upper()} return, state": f"{state_return:.0f}",
                }
            )
    return sorted(rows, key=lambda r: -float(r["final success"]))


__all__ = [
    "inspect_return_rows",
    "measured_kind",
    "miss_kind_rows",
    "policy_audit_rows",
    "policy_return_rows",
]
