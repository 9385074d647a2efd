"""The humanoid's own commands: ``replay`` (a finished run's videos), ``collect humanoid`` (a
play dataset) and ``encoder train|eval|fidelity`` (the visual encoder), added to the command
line by the humanoid env's registry entry."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from seqreward.errors import user_input


def _cmd_replay(args: argparse.Namespace) -> int:
    from seqreward.envs.humanoid.run import replay_final_policy

    out = replay_final_policy(args.run)
    names = "policy.gif, rollout.gif, rollout_geom_xpos.npy"
    if (out / "rollout_frames.npz").is_file():
        names += ", rollout_frames.npz (as the encoder reads frames)"
    print(f"wrote {out}/ ({names})")
    return 0


def _cmd_collect_humanoid(args: argparse.Namespace) -> int:
    from seqreward.envs.humanoid.collect import CollectConfig, collect

    config = user_input(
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
    from seqreward.config_cli import config_from_args
    from seqreward.visual.specs import EncoderTrainConfig
    from seqreward.visual.train import train_encoder

    config = config_from_args(EncoderTrainConfig, args)
    out = args.out or f"runs/encoders/{config.backbone}"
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
    from seqreward.envs.humanoid.fidelity import reward_fidelity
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


def add_commands(groups) -> None:
    """``replay``, ``collect humanoid`` and ``encoder ...`` (``groups``:
    :class:`seqreward.cli.CommandGroups`)."""
    p = groups.top.add_parser(
        "replay", help="rewrite a finished humanoid run's videos from its final policy"
    )
    p.add_argument("run", help="run directory (`seqreward train humanoid --out DIR`)")
    p.set_defaults(func=_cmd_replay)

    collect_sub = groups.group(
        "collect", "render a play dataset for the visual encoder", dest="env"
    )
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

    encoder_sub = groups.group("encoder", "train or evaluate the visual encoder", dest="action")
    p = encoder_sub.add_parser("train", help="joint predictor, then autoencoder, on a dataset")
    from seqreward.config_cli import add_config_arguments
    from seqreward.visual.specs import EncoderTrainConfig

    add_config_arguments(p, EncoderTrainConfig, group_title="EncoderTrainConfig fields")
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
