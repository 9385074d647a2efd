"""The ``seqreward`` command line. Each subcommand maps to one function; heavy imports are lazy."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seqreward.cli_checks import CommandParser, check_env_argument, check_flags, check_run_dir
from seqreward.errors import UsageError, user_input


def _cmd_showcase(args: argparse.Namespace) -> int:
    from seqreward import showcase

    totals = showcase.run(args.out, n_frames=args.frames)
    learners = list(next(iter(totals.values())))
    print(f"Episode return of each learner ({args.frames} frames) against a 4-frame demo:")
    print(f"{'method':<13}" + "".join(f"{name:>12}" for name in learners) + "   in order first?")
    for method, by_learner in totals.items():
        values = [by_learner[name] for name in learners]
        best = max(by_learner, key=by_learner.get)
        flag = "yes" if best == "in-order" and values[0] > values[1] + 1e-9 else "no"
        print(f"{method:<13}" + "".join(f"{v:12.3f}" for v in values) + f"   {flag}")
    print(f"wrote {args.out}/rewards.csv, totals.json, showcase.png")
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    """``seqreward train ENV``: a config from the flags (or ``--resume RUN_DIR``), one run."""
    from seqreward.config_cli import given_fields
    from seqreward.registry import get_env
    from seqreward.training.resume import resume_config

    spec = get_env(args.env)
    if args.resume:
        given = given_fields(spec.config_class, args)
        steps = given.pop("steps", None)  # None: the budget the run was started with
        flags = [f"--{name.replace('_', '-')}" for name in given] + ["--preset"] * bool(args.preset)
        if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
            flags.append("--out")
        if flags:
            raise UsageError(
                f"a resumed run keeps its config and directory; these flags were given: "
                f"{', '.join(flags)}. Resume with --steps alone, or train a new run with them "
                "(--out NEW_DIR)."
            )
        check_run_dir(args.resume, resuming=True)
        config = resume_config(spec.run_class, args.resume, steps)
        out = args.resume
    else:
        config = _train_config(spec, args)
        from seqreward.experiments.sweep import run_name

        task, algo = spec.task_of(config), spec.algo_of(config)
        name = run_name(spec.name, task, config.reward, algo, config.seed)
        out = args.out or str(Path("runs") / spec.name / name)  # a sweep's layout, root runs/ENV
        check_run_dir(out, resuming=False)
    summary = spec.train(config, out, resume=bool(args.resume), progress=not args.no_progress)
    print(
        f"{summary['reward']} on {summary['task']} ({summary['algo']}), seed {summary['seed']}: "
        f"final success {summary['final_success']:.2f} (best {summary['best_success']:.2f}, "
        f"last three {summary['last3_success']:.2f}) after {summary['steps']} steps "
        f"({summary['steps_per_second']:.0f} steps/s, rewards {100 * summary['reward_share']:.1f}%)"
    )
    written = sorted(p.name + ("/" if p.is_dir() else "") for p in Path(out).iterdir())
    print(f"wrote {out}/ ({', '.join(written)})")
    return 0


def _train_config(spec: Any, args: argparse.Namespace) -> Any:
    """``train ENV``'s config: the flags, else ``--preset``, else the reward's tuned defaults."""
    from seqreward.config_cli import config_from_args, given_fields

    preset = spec.presets.get(args.preset, {}) if args.preset else {}
    defaults = spec.train_defaults(given_fields(spec.config_class, args).get("reward"), preset)
    return config_from_args(spec.config_class, args, defaults=defaults)


def _cmd_demo(args: argparse.Namespace) -> int:
    """``seqreward demo ENV``: the env's demonstration writer."""
    from seqreward.config_cli import config_from_args
    from seqreward.registry import get_env

    spec = get_env(args.env)
    config = config_from_args(spec.demo.config, args)
    out = spec.demo.write(config, args.out)
    written = sorted(p.name for p in Path(out).iterdir())
    print(f"wrote {out}/ ({', '.join(written)})")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from seqreward.experiments.inspect import inspect_rewards, is_video, load_demo, load_sequence

    rollout = user_input(load_sequence, args.rollout)
    distance = args.distance or ("visual" if is_video(rollout) else "state")
    render = None
    if distance == "visual":  # a shipped task's demo is rendered as the encoder reads frames
        from seqreward.visual.encoder import load_spec

        render = user_input(load_spec, args.encoder).render_spec()
    demo = user_input(load_demo, args.demo, video=distance == "visual", render=render)
    cost = None
    if distance == "visual":
        from seqreward.experiments.inspect import visual_cost
        from seqreward.visual.encoder import VisualEncoder

        encoder = VisualEncoder.load(args.encoder)
        cost = visual_cost(rollout, demo, encoder, uncertainty=not args.no_uncertainty)
    elif is_video(rollout) or is_video(demo):
        raise UsageError("videos are compared with --distance visual (state needs .npy states).")
    from seqreward.config_cli import parse_pairs

    options = parse_pairs(args.reward_option, name="--reward-option")
    rewards = inspect_rewards(demo, rollout, args.out, args.methods, cost=cost, **options)
    for method, r in rewards.items():
        print(f"{method:<13} return {r.sum():9.3f}   min {r.min():7.3f}   max {r.max():7.3f}")
    print(f"wrote {args.out}/inspect.png and rewards.csv ({distance} distance)")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from seqreward.experiments.sweep import (
        SweepFailed,
        describe_plan,
        load_sweep,
        plan_sweep,
        run_sweep,
    )

    sweep = user_input(load_sweep, args.file)
    plan = user_input(plan_sweep, sweep, args.out)  # validates every config before anything starts
    print(f"{args.file} ({sweep.env}): {describe_plan(plan)}")
    if args.dry_run:
        for run, status in plan:
            print(f"{status:<7}{run.path}")
        return 0
    try:
        results = run_sweep(
            sweep,
            args.out,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            progress=not args.no_progress,
        )
    except SweepFailed as error:
        print(f"seqreward: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            f"interrupted; `seqreward sweep {args.file} --out {args.out}` continues",
            file=sys.stderr,
        )
        return 130
    counts = {s: sum(r.status == s for r in results) for s in ("skipped", "trained", "resumed")}
    print(", ".join(f"{n} {s}" for s, n in counts.items()))
    print(f"wrote {args.out}/runs/; next: seqreward report {args.out}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from seqreward.experiments.report import write_report

    written = write_report(
        args.dir, out=args.out, reps=args.reps, seed=args.seed, reference=args.reference
    )
    print("wrote " + ", ".join(str(path) for path in written.values()))
    return 0


def _cmd_methods(args: argparse.Namespace) -> int:
    from seqreward import METHODS

    unknown = [m for m in args.names if m not in METHODS]
    if unknown:
        raise UsageError(f"unknown method {unknown[0]!r}; methods are {', '.join(METHODS)}.")
    from seqreward.rewards.describe import describe_methods

    print(describe_methods(args.names or list(METHODS)))
    return 0


def _add_env_commands(sub) -> None:
    """``train ENV`` and ``demo ENV`` for every registered env, flags from its configs."""
    from seqreward.config_cli import add_config_arguments
    from seqreward.registry import env_names, get_env

    train = sub.add_parser("train", help="train a policy with a sequence reward")
    train_sub = train.add_subparsers(dest="env", required=True, metavar="ENV")
    demo = sub.add_parser("demo", help="generate a demonstration")
    demo_sub = demo.add_subparsers(dest="env", required=True, metavar="ENV")
    for name in env_names():
        spec = get_env(name)
        p = train_sub.add_parser(
            name, help=spec.summary, description=spec.summary, epilog=spec.reward_defaults_help()
        )
        title = f"{spec.config_class.__name__} fields (default: the dataclass's)"
        add_config_arguments(p, spec.config_class, group_title=title)
        if spec.presets:
            p.add_argument(
                "--preset",
                choices=sorted(spec.presets),
                default=None,
                help="start from a named group of settings; flags given explicitly still win",
            )
        p.add_argument(
            "--out", default=None, help="run directory (default runs/ENV/TASK/REWARD/[ALGO-]seedK)"
        )
        p.add_argument(
            "--resume", default=None, metavar="RUN_DIR", help="continue RUN_DIR to --steps"
        )
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
        p.set_defaults(func=_cmd_train, preset=None)
        if spec.demo is not None:
            p = demo_sub.add_parser(name, help=f"a demonstration for {name}")
            add_config_arguments(p, spec.demo.config)
            p.add_argument("--out", required=True, help="output directory")
            p.set_defaults(func=_cmd_demo)


class CommandGroups:
    """What an env's ``EnvSpec.commands`` adds its subcommands to: :attr:`top` (the
    ``seqreward`` subcommands) and :meth:`group` (a shared command such as ``audit ENV``)."""

    def __init__(self, top: Any) -> None:
        self.top = top
        self._groups: dict[str, Any] = {}

    def group(self, name: str, help: str, dest: str) -> Any:
        """The subparsers of command ``name`` (made on first use; ``dest``: the attribute its
        subcommand's name goes to)."""
        if name not in self._groups:
            parser = self.top.add_parser(name, help=help, description=help)
            self._groups[name] = parser.add_subparsers(dest=dest, required=True, metavar="WHICH")
        return self._groups[name]


def _add_owned_commands(sub) -> None:
    """Each registered env's own commands (``EnvSpec.commands``)."""
    from seqreward.registry import env_names, get_env, resolve_hook

    groups = CommandGroups(sub)
    for name in env_names():
        add = resolve_hook(get_env(name).commands)
        if add is not None:
            add(groups)


def _add_sweep_commands(sub) -> None:
    """``sweep`` and ``report``."""
    p = sub.add_parser(
        "sweep",
        help="train every run of an experiment file (tasks x rewards x seeds x algos); resumable",
        description="Train the cross product of a sweep file's tasks, rewards, seeds and "
        "algorithms into DIR/runs/. Finished runs are skipped and interrupted ones resumed, so "
        "the same command continues a stopped sweep.",
    )
    p.add_argument("file", help="sweep file (YAML), e.g. experiments/nav.yaml")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep directory")
    p.add_argument("--backend", default="local", choices=["local", "ray"])
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (auto or HOST:PORT); default: start a local Ray instance",
    )
    workers = "runs at once (default: cores / cpus_per_run); 1 trains them in this process"
    p.add_argument("--workers", type=int, default=None, help=workers)
    p.add_argument("--dry-run", action="store_true", help="validate and list the runs only")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "report",
        help="tables, IQM / probability of improvement, learning curves, HTML page of runs",
        description="Find every run under DIR and write DIR/summary.csv, report.md and a "
        "self-contained report.html.",
    )
    p.add_argument("dir", metavar="DIR", help="a sweep directory (or any tree of run dirs)")
    p.add_argument("--out", default=None, help="where to write the report (default: DIR)")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap resamples per CI")
    p.add_argument("--seed", type=int, default=0, help="bootstrap RNG seed")
    p.add_argument(
        "--reference", default="sdtw+", help="method compared with each other (P of improvement)"
    )
    p.set_defaults(func=_cmd_report)


def _add_inspect_command(sub) -> None:
    """``inspect``: every method's coupling and rewards for one rollout."""
    p = sub.add_parser("inspect", help="plot every method's coupling and rewards for one rollout")
    p.add_argument(
        "--demo", required=True, help="demo: .npy states, a video (MP4/GIF/.npz), or a task id"
    )
    p.add_argument("--rollout", required=True, help="rollout: .npy states or a video")
    p.add_argument(
        "--distance",
        default=None,
        choices=["state", "visual"],
        help="default: visual for videos, state for .npy states",
    )
    p.add_argument(
        "--encoder",
        default=None,
        help="visual encoder: a model directory or a shipped one, front+top (default) or front",
    )
    p.add_argument(
        "--no-uncertainty", action="store_true", help="visual: plain joint distance (no eq. 5)"
    )
    p.add_argument("--methods", nargs="+", default=None, help="methods (default: all)")
    p.add_argument(
        "--reward-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="sequence_reward option for every method, e.g. transform=linear",
    )
    p.add_argument("--out", default="runs/inspect", help="output directory")
    p.set_defaults(func=_cmd_inspect)


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(
        prog="seqreward",
        description="Dense, temporally consistent rewards from a single demonstration.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    help_text = "score in-order, reversed and lingering learners with every method"
    p = sub.add_parser("showcase", help=help_text, description=help_text)
    p.add_argument("--out", default="runs/showcase", help="output directory")
    p.add_argument("--frames", type=int, default=24, help="learner frames per trajectory")
    p.set_defaults(func=_cmd_showcase)

    _add_env_commands(sub)
    _add_owned_commands(sub)
    from seqreward.experiments.diagnose import add_diagnose_command

    add_diagnose_command(sub)

    _add_inspect_command(sub)

    _add_sweep_commands(sub)

    p = sub.add_parser(
        "methods",
        help="list the reward methods, every option each accepts, its default and meaning",
        description="Every reward method with each option it accepts, its default and what it "
        "does. Options go to seqreward.sequence_reward(cost, METHOD, **options), "
        "SequenceReward(demo, distance, METHOD, **options), `inspect --reward-option KEY=VALUE` "
        "and a run config's reward_options.",
    )
    p.add_argument("names", nargs="*", metavar="METHOD", help="methods to show (default: all)")
    p.set_defaults(func=_cmd_methods)

    return parser


# POT registers a backend, at its import, for every array library it finds: JAX and torch cost
# seconds each in a process that would not import them otherwise (diagnose, report, a sweep's
# driver). seqreward hands POT numpy arrays only.
POT_BACKENDS_OFF = tuple(
    f"POT_BACKEND_DISABLE_{lib}" for lib in ("JAX", "PYTORCH", "TENSORFLOW", "CUPY")
)


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; ``argv`` None: the process's own arguments (``seqreward ...``).

    As a command (``argv`` None) it also turns POT's JAX, PyTorch, TensorFlow and CuPy backends
    off for itself and the workers it starts (:data:`POT_BACKENDS_OFF`; a value the user set is
    kept): ~4 s less per process that computes OT without training. Called with ``argv`` from
    Python it changes no environment variable.
    """
    if argv is None:
        for key in POT_BACKENDS_OFF:
            os.environ.setdefault(key, "1")
    try:
        parser = build_parser()  # imports the env modules (SEQREWARD_ENV_MODULES included)
        given = sys.argv[1:] if argv is None else list(argv)
        check_env_argument(given)
        check_flags(parser, given)
        args = parser.parse_args(argv)
        if getattr(args, "frames", 2) < 2:
            parser.error("--frames must be >= 2")
        return int(args.func(args))
    except UsageError as error:  # invalid input: one clear line; anything else: a traceback
        print(f"seqreward: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
