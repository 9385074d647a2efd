"""2D-Navigation, the paper's grid world: one package, written as a user's env is.

``env`` is the gymnasium env (``seqreward/GridNav-v0``) and its demonstrations, ``run`` the
config and :class:`~seqreward.training.run.Run` of ``seqreward train nav``, ``commands`` its
own commands, ``report`` its report blocks and ``figure6`` the paper's figure. Importing the
package registers the env (the ``seqreward.envs`` entry point names it).
"""

import gymnasium as gym

from seqreward.envs.nav.env import DEMOS, GridNavEnv, parse_demo, visited_in_order
from seqreward.envs.nav.run import PAPER_SETTINGS, NavConfig, NavRun, diagnosis_setup
from seqreward.registry import EnvSpec, ReportSpec, register

__all__ = ["DEMOS", "GridNavEnv", "NavConfig", "NavRun", "parse_demo", "visited_in_order"]

if "seqreward/GridNav-v0" not in gym.registry:
    gym.register(id="seqreward/GridNav-v0", entry_point="seqreward.envs.nav.env:GridNavEnv")

register(
    EnvSpec(
        name="nav",
        summary="PPO (or DQN) on 2D-Navigation",
        config_class=NavConfig,
        run_class=NavRun,
        task_field="demo",
        algos=("ppo",),  # a sweep trains PPO; DQN is the config's ``algo`` option
        algo_field=None,
        check_task=parse_demo,
        diagnosis=diagnosis_setup,
        presets={"paper": PAPER_SETTINGS},
        commands="seqreward.envs.nav.commands:add_commands",
        report=ReportSpec(
            metric="ordered success: the demo's cells visited in order",
            scores={
                "final_success": ("success", "ordered success (final evaluation)"),
                "last3_success": (
                    "success, last 3",
                    "ordered success (mean of the last 3 evaluations)",
                ),
            },
            curves={"success": "ordered success"},
            curve_title="Learning curves (Fig. 6)",
            parts="seqreward.envs.nav.report:nav_report_parts",
        ),
    )
)
