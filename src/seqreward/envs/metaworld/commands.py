"""Meta-World's own command: ``audit metaworld`` (does each reward pay the scripted expert more
than stopping early?), added to the command line by the env's registry entry."""

from __future__ import annotations

import argparse
from typing import Any

from seqreward.config_cli import parse_pairs, parse_value
from seqreward.errors import UsageError, user_input
from seqreward.experiments.diagnose import (
    AUDIT_HELP,
    DIAGNOSIS_HEADING,
    FACTORS,
    check_arguments,
    diagnose_env,
    print_diagnosis,
)


def _cmd_audit_metaworld(args: argparse.Namespace) -> int:
    from seqreward.config_cli import config_from_args
    from seqreward.envs.metaworld.policy_audit import audit_metaworld, summary_rows, write_audit
    from seqreward.envs.metaworld.run import MetaWorldConfig
    from seqreward.rewards import METHODS

    seeds = parse_value(args.seeds, list[int], name="--seeds")  # every argument before any work
    holds = parse_value(args.holds, list[int], name="--holds") if args.holds else []
    if any(k < 0 for k in holds):
        raise UsageError(f"--holds must be agent steps >= 0, got {args.holds!r}.")
    options: dict[str, dict[str, list[Any]]] = {}
    for text in args.option:
        method, sep, pair = text.partition(":")
        key, eq, values = pair.partition("=")
        if not (sep and eq and key and values):
            raise UsageError(
                f"--option expects METHOD:KEY=VALUE[,VALUE...] (e.g. sdtw+:gamma=5,0.1), "
                f"got {text!r}."
            )
        parsed = [parse_pairs([f"{key}={v}"], name="--option")[key] for v in values.split(",")]
        options.setdefault(method, {})[key] = parsed
    methods = args.methods or [m for m in METHODS if m not in ("sdtw", "dtw+")]
    check_arguments(methods, list(FACTORS), args.discount)
    config = config_from_args(MetaWorldConfig, args, fixed={"reward": methods[0]})
    rows = user_input(
        audit_metaworld,
        config,
        methods,
        options,
        seeds=seeds,
        holds=holds,
        discount=args.discount,
        progress=not args.no_progress,
        policy_runs=args.policy_runs,
    )
    demo = f"{config.misalign} demo" if config.demo is None else f"demo {config.demo}"
    print(
        f"{config.task}, {demo}; {len(seeds)} placement(s); discounted return "
        f"(gamma {args.discount}), {config.transform} transform at tau {config.tau_reward}"
    )
    summary = summary_rows(rows)
    header = list(summary[0])
    widths = [max(len(h), *(len(str(r[h])) for r in summary)) for h in header]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
    for row in summary:
        print("  ".join(str(row[h]).ljust(w) for h, w in zip(header, widths, strict=True)))
    if args.out:
        paths = write_audit(rows, args.out, title=f"{config.task}, {demo}")
        print("wrote " + ", ".join(str(p) for p in paths))
    print(DIAGNOSIS_HEADING.format(env="metaworld"))
    diagnosis, title = diagnose_env(
        "metaworld",
        config,
        seeds,
        args.policy_runs,
        methods,
        discount=args.discount,
        progress=not args.no_progress,
    )
    print_diagnosis(diagnosis, title, args.out, "metaworld")
    return 0


def add_commands(groups) -> None:
    """``audit metaworld`` (``groups``: :class:`seqreward.cli.CommandGroups`)."""
    from seqreward.config_cli import add_config_arguments

    audit_sub = groups.group("audit", AUDIT_HELP, dest="env")
    from seqreward.envs.metaworld.run import MetaWorldConfig

    p = audit_sub.add_parser(
        "metaworld",
        help="does each reward pay Meta-World's scripted expert more than stopping early?",
        description="Score reference policies (the scripted expert, the expert holding still "
        "after k steps, a hand that never moves, random actions) with each reward on the "
        "learner's episodes, and rank them.",
    )
    add_config_arguments(
        p, MetaWorldConfig, exclude=("reward",), group_title="MetaWorldConfig fields"
    )
    p.add_argument(
        "--methods", nargs="+", default=None, help="rewards to audit (default: ORCA's comparison's)"
    )
    p.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="METHOD:KEY=VALUES",
        help="a method's sequence_reward option, comma-separated values each audited "
        "(repeat; e.g. sdtw+:gamma=5,0.1 orca:tau=0.03,0.3)",
    )
    p.add_argument("--seeds", default="1,2,3", help="placement seeds, one episode each")
    p.add_argument(
        "--holds", default="0,10,20", help="agent steps after which a stopped expert holds still"
    )
    p.add_argument("--discount", type=float, default=0.99)
    p.add_argument(
        "--policy-runs",
        nargs="+",
        default=[],
        metavar="RUN_DIR",
        help="finished runs of the task (with model.zip) whose final policies join the "
        "reference policies",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--out",
        default=None,
        help="also write OUT/audit.csv, audit_summary.csv, audit.png and the diagnosis's "
        "diagnosis.csv, summary.csv, diagnosis.png",
    )
    p.set_defaults(func=_cmd_audit_metaworld)
