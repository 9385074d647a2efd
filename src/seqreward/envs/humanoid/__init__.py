"""Humanoid sequence following (the paper's Sec. 5.2): one package, written as a user's env is.

``env`` is the gymnasium env and its renderer, ``demos`` the shipped demonstrations, ``run`` the
config and :class:`~seqreward.training.run.Run` of ``seqreward train humanoid``, ``commands`` its
own commands and ``fidelity`` the visual distance's fidelity study. Importing the package
registers the env (the ``seqreward.envs`` entry point names it).
"""

from seqreward.distance import pose_distance
from seqreward.envs.humanoid.demos import HumanoidDemoConfig, write_demo_from_config
from seqreward.envs.humanoid.run import (
    ALGOS,
    HumanoidConfig,
    HumanoidRun,
    diagnosis_setup,
    inspect_demo,
    load_demo_geoms,
)
from seqreward.registry import DemoSpec, EnvSpec, InspectSpec, ReportSpec, register

__all__ = ["HumanoidConfig", "HumanoidRun"]

register(
    EnvSpec(
        name="humanoid",
        summary="SAC / CrossQ on humanoid sequence following (state or visual distance)",
        config_class=HumanoidConfig,
        run_class=HumanoidRun,
        task_field="task",
        algos=ALGOS,
        algo_field="algo",
        check_task=load_demo_geoms,
        demo=DemoSpec(HumanoidDemoConfig, write_demo_from_config),
        inspect=InspectSpec(  # geom positions
            frame_shape=(18, 3), cost=pose_distance, task_demo=inspect_demo
        ),
        commands="seqreward.envs.humanoid.commands:add_commands",
        diagnosis=diagnosis_setup,
        report=ReportSpec(
            metric="ordered success (Sec. 5.2): demo frames matched in order while standing",
            # the standing-aware scores count the ordered success only for episodes that
            # end with the torso above STANDING_HEIGHT; the varied ones come from episodes
            # with varied initial states
            scores={
                "final_success": ("success", "ordered success (final evaluation)"),
                "last3_success": (
                    "success, last 3",
                    "ordered success (mean of the last 3 evaluations)",
                ),
                "final_standing_success": (
                    "standing",
                    "standing ordered success (final evaluation)",
                ),
                "last3_standing_success": (
                    "standing, last 3",
                    "standing ordered success (mean of the last 3 evaluations)",
                ),
                "final_varied_success": (
                    "varied",
                    "ordered success from varied starts (final evaluation)",
                ),
                "final_varied_standing_success": (
                    "varied standing",
                    "standing ordered success from varied starts (final evaluation)",
                ),
                "final_standing_fraction": (
                    "steps standing",
                    "fraction of evaluation steps with the torso above 1.1 (final evaluation)",
                ),
                "final_ends_standing": (
                    "ends standing",
                    "evaluation episodes that end with the torso above 1.1 (final evaluation)",
                ),
            },
            curves={
                "success": "ordered success",
                "standing_success": "standing ordered success",
                "varied_success": "ordered success, varied starts",
            },
            curve_title="Learning curves (Fig. 8)",
            floor=("still_standing_floor", "the still-standing floor"),
        ),
    )
)
