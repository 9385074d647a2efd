"""2D-Navigation's own commands: ``main`` (the paper's Figure 6) and ``audit nav`` (what each
reward makes optimal over every path), added to the command line by the nav env's registry
entry (``EnvSpec.commands``)."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from seqreward.config_cli import parse_value
from seqreward.errors import UsageError
from seqreward.experiments.diagnose import (
    AUDIT_HELP,
    DIAGNOSIS_HEADING,
    FACTORS,
    check_arguments,
    diagnose_env,
    print_diagnosis,
)
from seqreward.training.common import check_reward_name


def _cmd_audit_nav(args: argparse.Namespace) -> int:
    from seqreward import METHODS
    from seqreward.config_cli import config_from_args
    from seqreward.envs.nav.audit import audit, soft_optimal_audit
    from seqreward.envs.nav.env import ACTION_NAMES, ACTIONS, parse_demo
    from seqreward.envs.nav.run import PAPER_SETTINGS, NavConfig, sequence_reward_fn
    from seqreward.io import write_csv

    # every argument before any work
    alphas = tuple(parse_value(args.alphas, list[float], name="--alphas"))
    if any(a < 0 for a in alphas):
        raise UsageError(f"--alphas must be >= 0, got {args.alphas!r}.")
    methods = args.methods or list(METHODS)
    for method in methods:
        check_reward_name(method, list(METHODS))
    check_arguments(methods, list(FACTORS), args.discount)
    preset = PAPER_SETTINGS if args.preset == "paper" else None
    base = config_from_args(NavConfig, args, defaults=preset)

    def reward_fn(method: str):
        return sequence_reward_fn(replace(base, reward=method))

    n_paths, rows = audit(
        reward_fn,
        parse_demo(base.demo),
        methods,
        episode_length=base.episode_length,
        discount=args.discount,
        block_revisits=base.block_revisits,
    )
    print(
        f"{n_paths} distinct paths of {base.episode_length} steps; demo {base.demo} "
        f"{parse_demo(base.demo)}; discounted return (gamma {args.discount}), {base.transform} "
        "transform (orca, temporal-ot: their releases' rewards)"
    )
    print(
        f"{'method':<13}{'best return':>12}{'#tied':>7}{'success of best':>17}"
        f"{'correct ranks':>15}  a best path"
    )
    for r in rows:
        success = (
            f"{r.best_success_min:.2f}"
            if r.best_success_min == r.best_success_max
            else f"{r.best_success_min:.2f}-{r.best_success_max:.2f}"
        )
        print(
            f"{r.method:<13}{r.best_return:>12.3f}{r.n_best:>7}{success:>17}"
            f"{r.correct_path_rank:>15}  {r.example_path}"
        )
    soft = soft_optimal_audit(
        reward_fn,
        parse_demo(base.demo),
        methods,
        alphas,
        episode_length=base.episode_length,
        discount=args.discount,
        block_revisits=base.block_revisits,
    )
    up = ACTIONS.index((-1, 0))
    print(
        f"\nEntropy-regularised optimum over all {len(ACTIONS)}^{base.episode_length} action "
        "sequences: ordered success of the greedy soft-optimal path, P(first move up)"
    )
    print(f"{'method':<13}" + "".join(f"{'alpha ' + format(a, 'g'):>15}" for a in alphas))
    for method in methods:
        mine = [r for r in soft if r.method == method]
        print(
            f"{method:<13}"
            + "".join(f"{r.greedy_success:>8.2f} ({r.first_move[up]:.2f})" for r in mine)
        )
    if args.out:
        from dataclasses import asdict

        from seqreward.envs.nav.plots import plot_soft_optimal

        write_csv(f"{args.out}/audit.csv", [asdict(r) for r in rows], list(asdict(rows[0])))
        soft_rows = []
        for r in soft:
            row = asdict(r)
            first = row.pop("first_move")
            row.update({f"p_first_{name}": p for name, p in zip(ACTION_NAMES, first, strict=True)})
            soft_rows.append(row)
        write_csv(f"{args.out}/soft_optimal.csv", soft_rows, list(soft_rows[0]))
        pivot = [  # the printed table: greedy success (P(first move up)) per alpha
            {
                "method": method,
                **{
                    f"alpha {r.alpha:g}": f"{r.greedy_success:.2f} ({r.first_move[up]:.2f})"
                    for r in soft
                    if r.method == method
                },
            }
            for method in methods
        ]
        write_csv(f"{args.out}/soft_optimal_table.csv", pivot, list(pivot[0]))
        plot_soft_optimal(
            soft, f"{args.out}/soft_optimal.png", title=f"2D-Navigation, {base.demo} demo"
        )
        print(
            f"wrote {args.out}/audit.csv, soft_optimal.csv, soft_optimal_table.csv, "
            "soft_optimal.png"
        )
    print(DIAGNOSIS_HEADING.format(env="nav"))
    diagnosis, title = diagnose_env("nav", base, methods=methods, discount=args.discount)
    print_diagnosis(diagnosis, title, args.out, "nav")
    return 0


def _cmd_main(args: argparse.Namespace) -> int:
    from seqreward.envs.nav.figure6 import run_figure6

    seeds = parse_value(args.seeds, list[int], name="--seeds")
    run_figure6(
        args.out,
        methods=args.methods,
        seeds=seeds,
        steps=args.steps,
        workers=args.workers,
        paper_methods=args.paper_methods,
    )
    print((Path(args.out) / "results.md").read_text())
    print(f"wrote {args.out}/ (learning_curves.png, trajectories.png, results.csv, results.md)")
    return 0


def add_commands(groups) -> None:
    """``main`` and ``audit nav`` (``groups``: :class:`seqreward.cli.CommandGroups`)."""
    from seqreward.config_cli import add_config_arguments
    from seqreward.envs.nav.run import NavConfig

    p = groups.top.add_parser(
        "main",
        help="the README's main job: the paper's Figure 6 (both demos x its seven rewards)",
        description="Train PPO on both 2D-navigation demos with each of the paper's seven "
        "rewards; resumable.",
    )
    p.add_argument("--out", default="runs/figure6", help="output directory")
    p.add_argument("--seeds", default="9", help="comma-separated seeds (paper: 9)")
    p.add_argument("--steps", type=int, default=100_000, help="environment steps per run")
    p.add_argument("--workers", type=int, default=2, help="runs trained in parallel")
    p.add_argument("--methods", nargs="+", default=None, help="reward methods (default: all)")
    p.add_argument(
        "--paper-methods",
        nargs="*",
        default=None,
        help="methods also run with the paper's literal settings (default: sdtw+; none: empty)",
    )
    p.set_defaults(func=_cmd_main)

    audit_sub = groups.group("audit", AUDIT_HELP, dest="env")
    p = audit_sub.add_parser("nav", help="every path of 2D-Navigation, every method")
    add_config_arguments(p, NavConfig, exclude=("reward",), group_title="NavConfig fields")
    p.add_argument("--preset", choices=["paper"], default=None, help="the paper's settings")
    p.add_argument("--methods", nargs="+", default=None, help="methods to audit (default: all)")
    p.add_argument("--discount", type=float, default=0.99)
    p.add_argument(
        "--alphas",
        default="1,0.5,0.25,0.1,0.05,0.01",
        help="temperatures of the entropy-regularised optimum (comma-separated)",
    )
    p.add_argument(
        "--out",
        default=None,
        help="also write OUT/audit.csv, soft_optimal.csv, soft_optimal.png and the diagnosis's "
        "diagnosis.csv, summary.csv, diagnosis.png",
    )
    p.set_defaults(func=_cmd_audit_nav)
