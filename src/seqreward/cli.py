"""The ``seqreward`` command line. Each subcommand maps to one function; heavy imports are lazy."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from seqreward.errors import UsageError

T = TypeVar("T")


def _user_input(build: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``build(*args, **kwargs)`` for something made from the user's input (a config, a sweep
    file): a ValueError it raises is a :class:`UsageError`, printed as one line."""
    try:
        return build(*args, **kwargs)
    except ValueError as error:
        raise UsageError(str(error)) from error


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


def _reward_options(pairs: list[str]) -> dict:
    options = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            raise UsageError(f"--reward-option expects KEY=VALUE, got {pair!r}.")
        try:
            options[key] = float(value)
        except ValueError:
            options[key] = {"true": True, "false": False}.get(value.lower(), value)
    return options


def _numbers(flag: str, text: str, kind: Callable[[str], Any]) -> list[Any]:
    """Comma-separated numbers of a flag, or a one-line error naming the flag."""
    try:
        return [kind(part) for part in text.split(",")]
    except ValueError:
        raise UsageError(
            f"{flag} expects comma-separated {kind.__name__}s such as 9,1,2; got {text!r}."
        ) from None


def _cmd_audit_nav(args: argparse.Namespace) -> int:
    from seqreward import METHODS
    from seqreward.config_cli import config_from_args
    from seqreward.envs.gridnav import ACTION_NAMES, ACTIONS, parse_demo
    from seqreward.evaluation.audit import audit, soft_optimal_audit
    from seqreward.io import write_csv
    from seqreward.training.nav import PAPER_SETTINGS, NavConfig, sequence_reward_fn

    alphas = tuple(_numbers("--alphas", args.alphas, float))  # every argument before any work
    if any(a < 0 for a in alphas):
        raise UsageError(f"--alphas must be >= 0, got {args.alphas!r}.")
    methods = args.methods or list(METHODS)
    for method in methods:
        if method not in METHODS:
            raise UsageError(f"unknown reward {method!r}; valid rewards are {', '.join(METHODS)}.")
    preset = PAPER_SETTINGS if args.preset == "paper" else None
    base = config_from_args(NavConfig, args, defaults=preset)

    def reward_fn(method: str):
        from dataclasses import replace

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

        from seqreward.experiments.plots import plot_soft_optimal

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
    return 0


def _cmd_main(args: argparse.Namespace) -> int:
    from seqreward.experiments.figure6 import run_figure6

    seeds = _numbers("--seeds", args.seeds, int)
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


def _cmd_train(args: argparse.Namespace) -> int:
    """``seqreward train ENV``: a config from the flags (or ``--resume RUN_DIR``), one run."""
    from seqreward.config_cli import config_from_args, given_fields
    from seqreward.registry import get_env
    from seqreward.training.run import resume_config

    spec = get_env(args.env)
    if args.resume:
        steps = given_fields(spec.config_class, args).get("steps")
        if steps is None:  # continue to the budget the run was started with
            steps = _saved_steps(args.resume)
        config = resume_config(spec.name, args.resume, steps)
        out = args.resume
    else:
        preset = spec.presets.get(args.preset) if args.preset else None
        config = config_from_args(spec.config_class, args, defaults=preset)
        from seqreward.experiments.sweep import run_name

        task, algo = spec.task_of(config), spec.algo_of(config)
        name = run_name(spec.name, task, config.reward, algo, config.seed)
        out = args.out or str(Path("runs") / spec.name / name)  # a sweep's layout, root runs/ENV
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


def _saved_steps(run_dir: str) -> int:
    """The step budget a run directory was started with (``--resume`` without ``--steps``)."""
    from seqreward.training.run import read_run

    return int(read_run(run_dir).config.get("steps", 0))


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


def _cmd_replay(args: argparse.Namespace) -> int:
    from seqreward.training.humanoid import replay_final_policy

    out = replay_final_policy(args.run)
    names = "policy.gif, rollout.gif, rollout_geom_xpos.npy"
    if (out / "rollout_frames.npz").is_file():
        names += ", rollout_frames.npz (as the encoder reads frames)"
    print(f"wrote {out}/ ({names})")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from seqreward.experiments.inspect import inspect_rewards, is_video, load_demo, load_sequence

    rollout = _user_input(load_sequence, args.rollout)
    distance = args.distance or ("visual" if is_video(rollout) else "state")
    render = None
    if distance == "visual":  # a shipped task's demo is rendered as the encoder reads frames
        from seqreward.visual.encoder import load_spec

        render = _user_input(load_spec, args.encoder).render_spec()
    demo = _user_input(load_demo, args.demo, video=distance == "visual", render=render)
    cost = None
    if distance == "visual":
        from seqreward.experiments.inspect import visual_cost
        from seqreward.visual.encoder import VisualEncoder

        encoder = VisualEncoder.load(args.encoder)
        cost = visual_cost(rollout, demo, encoder, uncertainty=not args.no_uncertainty)
    elif is_video(rollout) or is_video(demo):
        raise UsageError("videos are compared with --distance visual (state needs .npy states).")
    options = _reward_options(args.reward_option)
    rewards = inspect_rewards(demo, rollout, args.out, args.methods, cost=cost, **options)
    for method, r in rewards.items():
        print(f"{method:<13} return {r.sum():9.3f}   min {r.min():7.3f}   max {r.max():7.3f}")
    print(f"wrote {args.out}/inspect.png and rewards.csv ({distance} distance)")
    return 0


def _cmd_collect_humanoid(args: argparse.Namespace) -> int:
    from seqreward.visual.dataset import CollectConfig, collect

    config = _user_input(
        CollectConfig,
        samples=args.samples,
        seed=args.seed,
        **_render_given(args),
        **({"kind_weights": tuple(args.kind_weights)} if args.kind_weights else {}),
    )
    manifest = collect(config, args.out, workers=args.workers, progress=not args.no_progress)
    splits = ", ".join(f"{k} {v}" for k, v in manifest["splits"].items())
    print(f"{manifest['samples']} frames in {len(manifest['shards'])} shards ({splits})")
    print(f"wrote {args.out}/ (shard-*.npz, manifest.json)")
    return 0


def _cmd_encoder_train(args: argparse.Namespace) -> int:
    from seqreward.visual.train import EncoderTrainConfig, train_encoder

    config = _user_input(
        EncoderTrainConfig,
        data=args.data,
        backbone=args.backbone,
        input_size=args.input_size,
        crop=args.crop,
        epochs=args.epochs,
        ae_epochs=args.ae_epochs,
        batch_size=args.batch_size,
        learning_rate=args.learning_rate,
        momentum=args.momentum,
        pretrained=args.pretrained,
        shift=args.shift,
        arm_weight=args.arm_weight,
        seed=args.seed,
        threads=args.threads,
    )
    out = args.out or f"runs/encoders/{args.backbone}"
    summary = train_encoder(config, out, progress=not args.no_progress)
    print(
        f"{summary['backbone']} ({summary['input_size']} px): best validation error "
        f"{summary['val_error_cm']:.2f} cm at epoch {summary['best_epoch']}, "
        f"{summary['train_seconds']:.0f} s"
    )
    print(f"wrote {out}/ (model.pt, encoder.json, metrics.csv, tb/, checkpoint.pt)")
    return 0


def _cmd_encoder_eval(args: argparse.Namespace) -> int:
    from seqreward.io import write_json
    from seqreward.visual.encoder import DEFAULT_ENCODER, VisualEncoder, is_shipped
    from seqreward.visual.train import evaluate_encoder

    encoder = VisualEncoder.load(args.model, threads=args.threads)
    result = evaluate_encoder(encoder, args.data)
    for key, value in result.items():
        print(f"{key:<30}{value}")
    model = args.model or DEFAULT_ENCODER
    if args.out:
        out = Path(args.out)
    elif is_shipped(model):  # not into the package
        out = Path("runs/encoders") / model.replace("+", "-") / "eval.json"
    else:
        out = Path(model) / "eval.json"
    write_json(out, result)
    print(f"wrote {out}")
    return 0


def _cmd_encoder_fidelity(args: argparse.Namespace) -> int:
    from seqreward.experiments.fidelity import reward_fidelity
    from seqreward.visual.encoder import VisualEncoder

    encoder = VisualEncoder.load(args.model, threads=args.threads)
    summary = reward_fidelity(
        encoder, args.out, args.tasks, args.rollouts, seed=args.seed, oracle=args.oracle
    )
    for key, value in summary.items():
        if key.startswith("spearman"):
            print(f"{key:<42}{value}")
    print(f"wrote {args.out}/ (fidelity.csv, fidelity.json, fidelity.png)")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from seqreward.experiments.sweep import (
        SweepFailed,
        describe_plan,
        load_sweep,
        plan_sweep,
        run_sweep,
    )

    sweep = _user_input(load_sweep, args.file)
    plan = _user_input(plan_sweep, sweep, args.out)  # validates every config before anything starts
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
    print(describe_methods(args.names or list(METHODS)))
    return 0


def describe_methods(names: Sequence[str]) -> str:
    """Each method of :data:`seqreward.METHODS` with every option it accepts, its default and
    one line of meaning, read from the registry itself (so the listing cannot drift)."""
    from seqreward import METHODS

    lines = []
    for name in names:
        method = METHODS[name]
        release = f" [defaults: {method.release}]" if method.release else ""
        lines.append(f"{name}: {method.summary}{release}")
        for option, default in method.options.items():
            text = f"{option}={default}"
            lines.append(f"    {text:<24}{method.option_doc(option) or '(undocumented)'}")
    return "\n".join(lines)


def render_options(p: argparse.ArgumentParser) -> None:
    """How frames are rendered (``RenderSpec``); left out: its defaults, the shipped encoder's."""
    p.add_argument("--size", type=int, default=None, help="frame side in pixels (64)")
    p.add_argument(
        "--view", type=float, default=None, help="field of view, fraction of the default (0.75)"
    )
    p.add_argument("--scene", default=None, choices=["fast", "reflective"], help="(fast)")
    p.add_argument(
        "--cameras",
        default=None,
        metavar="NAMES",
        help="views of a frame, side by side: front (the release's), top, or both (front+top)",
    )


def _render_given(args: argparse.Namespace) -> dict[str, Any]:
    """The render options the user gave (``size``, ``view``, ``scene``, ``cameras``)."""
    given = {"size": args.size, "view": args.view, "scene": args.scene, "cameras": args.cameras}
    return {k: v for k, v in given.items() if v is not None}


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
        p = train_sub.add_parser(name, help=spec.summary, description=spec.summary)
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
            "--out", default=None, help="run directory (default runs/ENV/TASK/REWARD/ALGO-seedK)"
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


def _add_visual_commands(sub) -> None:
    """``collect`` and ``encoder train|eval|fidelity``: the visual encoder's commands."""
    collect = sub.add_parser("collect", help="render a play dataset for the visual encoder")
    collect_sub = collect.add_subparsers(dest="env", required=True, metavar="ENV")
    p = collect_sub.add_parser("humanoid", help="humanoid frames with their geom positions")
    p.add_argument("--samples", type=int, default=9000, help="frames to collect (paper: 9,038)")
    render_options(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--kind-weights",
        type=float,
        nargs="+",
        default=None,
        metavar="W",
        help="rollout kinds pose, reach, random[, posture] (crouch/kneel/lean); 0.5 0.2 0.1 0.2",
    )
    p.add_argument("--workers", type=int, default=1, help="rendering processes")
    p.add_argument("--out", default="data/humanoid-poses", help="dataset directory")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_collect_humanoid)

    encoder = sub.add_parser("encoder", help="train or evaluate the visual encoder")
    encoder_sub = encoder.add_subparsers(dest="action", required=True, metavar="ACTION")
    p = encoder_sub.add_parser("train", help="joint predictor, then autoencoder, on a dataset")
    p.add_argument("--data", required=True, help="dataset directory (`seqreward collect`)")
    p.add_argument(
        "--backbone", default="cnn", choices=["cnn", "cnn-keypoints", "resnet18", "resnet50"]
    )
    p.add_argument("--input-size", type=int, default=None, help="network input side (pixels)")
    p.add_argument("--crop", type=float, default=1.0, help="centre-crop fraction (1: none)")
    p.add_argument("--shift", type=int, default=0, help="random-shift augmentation (pixels)")
    p.add_argument("--arm-weight", type=float, default=1.0, help="loss weight of the arm geoms")
    p.add_argument("--epochs", type=int, default=30, help="joint-predictor epochs")
    p.add_argument("--ae-epochs", type=int, default=20, help="autoencoder epochs")
    p.add_argument("--batch-size", type=int, default=16)
    p.add_argument("--learning-rate", type=float, default=0.008)
    p.add_argument("--momentum", type=float, default=0.875)
    p.add_argument("--pretrained", default=None, metavar="PATH", help="torchvision state dict")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=None, help="model directory (default runs/encoders/BACKBONE)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_encoder_train)
    p = encoder_sub.add_parser("eval", help="held-out error, OOD AUROC and speed")
    p.add_argument("--data", required=True, help="dataset directory")
    p.add_argument(
        "--model", default=None, help="model directory or shipped encoder (default: front+top)"
    )
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=None, help="JSON path (default MODEL/eval.json)")
    p.set_defaults(func=_cmd_encoder_eval)
    p = encoder_sub.add_parser(
        "fidelity", help="Spearman of visual vs state SDTW+ rewards on held-out rollouts"
    )
    p.add_argument(
        "--model", default=None, help="model directory or shipped encoder (default: front+top)"
    )
    p.add_argument("--tasks", nargs="+", default=None, help="tasks (default: all six)")
    p.add_argument("--rollouts", type=int, default=24, help="held-out rollouts")
    p.add_argument("--seed", type=int, default=10_000, help="rollout seed (unseen by the data)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument(
        "--oracle",
        choices=("depth", "image-plane"),
        default=None,
        help="take this part of the position error out of the predictions (the true value): "
        "the fidelity an encoder without it would give",
    )
    p.add_argument("--out", default="runs/fidelity", help="output directory")
    p.set_defaults(func=_cmd_encoder_fidelity)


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
    p.add_argument(
        "--workers", type=int, default=None, help="runs at once (default: cores / cpus_per_run)"
    )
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


def _cmd_audit_metaworld(args: argparse.Namespace) -> int:
    from seqreward.config_cli import config_from_args
    from seqreward.experiments.policy_audit import audit_metaworld, summary_rows, write_audit
    from seqreward.rewards import METHODS
    from seqreward.training.metaworld import MetaWorldConfig

    seeds = _numbers("--seeds", args.seeds, int)  # every argument before any work
    holds = _numbers("--holds", args.holds, int) if args.holds else []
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
        parsed = [_reward_options([f"{key}={v}"])[key] for v in values.split(",")]
        options.setdefault(method, {})[key] = parsed
    methods = args.methods or [m for m in METHODS if m not in ("sdtw", "dtw+")]
    config = config_from_args(MetaWorldConfig, args, fixed={"reward": methods[0]})
    rows = _user_input(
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
    return 0


def _add_audit_command(sub) -> None:
    """``audit nav`` (exhaustive) and ``audit metaworld`` (reference policies): what each
    reward makes optimal."""
    audit = sub.add_parser("audit", help="what each reward makes optimal (nav, metaworld)")
    audit_sub = audit.add_subparsers(dest="env", required=True, metavar="ENV")
    p = audit_sub.add_parser("nav", help="every path of 2D-Navigation, every method")
    from seqreward.config_cli import add_config_arguments
    from seqreward.training.nav import NavConfig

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
        "--out", default=None, help="also write OUT/audit.csv, soft_optimal.csv, soft_optimal.png"
    )
    p.set_defaults(func=_cmd_audit_nav)
    from seqreward.training.metaworld import MetaWorldConfig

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
        "--out", default=None, help="also write OUT/audit.csv, audit_summary.csv, audit.png"
    )
    p.set_defaults(func=_cmd_audit_metaworld)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="seqreward",
        description="Dense, temporally consistent rewards from a single demonstration.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "main",
        help="the README's main job: the paper's Figure 6 (both demos x all methods)",
        description="Train PPO on both 2D-navigation demos with every reward; resumable.",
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

    help_text = "score in-order, reversed and lingering learners with every method"
    p = sub.add_parser("showcase", help=help_text, description=help_text)
    p.add_argument("--out", default="runs/showcase", help="output directory")
    p.add_argument("--frames", type=int, default=24, help="learner frames per trajectory")
    p.set_defaults(func=_cmd_showcase)

    _add_env_commands(sub)

    _add_audit_command(sub)

    from seqreward.diagnosis.command import add_diagnose_command

    add_diagnose_command(sub)

    p = sub.add_parser(
        "replay", help="rewrite a finished humanoid run's videos from its final policy"
    )
    p.add_argument("run", help="run directory (`seqreward train humanoid --out DIR`)")
    p.set_defaults(func=_cmd_replay)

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

    _add_visual_commands(sub)

    return parser


# POT registers a backend, at its import, for every array library it finds; JAX alone costs
# seconds in each process. seqreward hands POT numpy arrays only.
POT_BACKENDS_OFF = (
    "POT_BACKEND_DISABLE_JAX",
    "POT_BACKEND_DISABLE_TENSORFLOW",
    "POT_BACKEND_DISABLE_CUPY",
)


def _check_env_argument(argv: list[str]) -> None:
    """``train ENV`` / ``demo ENV`` with an ENV no module registered: a UsageError saying why
    (argparse would list the choices only, silent on envs of one's own)."""
    if len(argv) < 2 or argv[0] not in ("train", "demo") or argv[1].startswith("-"):
        return
    from seqreward.registry import env_names, unknown_env_message

    if argv[1] not in env_names():
        raise UsageError(unknown_env_message(argv[1]))


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; ``argv`` None: the process's own arguments (``seqreward ...``).

    As a command (``argv`` None) it also turns POT's JAX, TensorFlow and CuPy backends off for
    itself and the workers it starts (:data:`POT_BACKENDS_OFF`; a value the user set is kept):
    ~4 s less per process that computes OT. Called with ``argv`` from Python it changes no
    environment variable.
    """
    if argv is None:
        for key in POT_BACKENDS_OFF:
            os.environ.setdefault(key, "1")
    try:
        parser = build_parser()  # imports the env modules (SEQREWARD_ENV_MODULES included)
        _check_env_argument(sys.argv[1:] if argv is None else list(argv))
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
