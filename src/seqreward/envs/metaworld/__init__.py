"""Meta-World v3 MT1 tasks (ORCA's benchmark): one package, written as a user's env is.

``env`` is the task table, the gymnasium wrapper, the scripted demonstrations and ORCA's
misalignments, ``run`` the config and :class:`~seqreward.training.run.Run` of ``seqreward train
metaworld``, ``commands`` its own commands and ``policy_audit`` the trained policies' audit.
Importing the package registers the env (the ``seqreward.envs`` entry point names it).
"""

from seqreward.envs.metaworld.demos import MetaWorldDemoConfig, write_demo
from seqreward.envs.metaworld.env import check_task
from seqreward.envs.metaworld.run import (
    ALGOS,
    TUNED_REWARD_DEFAULTS,
    MetaWorldConfig,
    MetaWorldRun,
    diagnosis_setup,
)
from seqreward.registry import DemoSpec, EnvSpec, ReportSpec, register

__all__ = ["MetaWorldConfig", "MetaWorldRun"]

register(
    EnvSpec(
        name="metaworld",
        summary="CrossQ / SAC / DDPG on Meta-World v3 (MT1 tasks, state distance)",
        config_class=MetaWorldConfig,
        run_class=MetaWorldRun,
        task_field="task",
        algos=ALGOS,
        algo_field="algo",
        check_task=check_task,
        reward_defaults=TUNED_REWARD_DEFAULTS,
        demo=DemoSpec(MetaWorldDemoConfig, write_demo),
        diagnosis=diagnosis_setup,
        commands="seqreward.envs.metaworld.commands:add_commands",
        report=ReportSpec(
            metric="episodes successful at some step; success steps per episode (ORCA's metric)",
            scores={
                "final_success": ("success", "episodes with a success at some step (final)"),
                "last3_success": (
                    "success, last 3",
                    "episodes with a success at some step (mean of the last 3 evaluations)",
                ),
                "final_success_steps": ("success steps", "success steps per episode (final)"),
                "last3_success_steps": (
                    "success steps, last 3",
                    "success steps per episode (mean of the last 3 evaluations)",
                ),
                "final_last_success": (
                    "at the end",
                    "episodes successful at their last step",
                ),
            },
            curves={
                "success": "episodes with a success at some step",
                "success_steps": "success steps per episode",
            },
        ),
    )
)
