"""The ``seqreward`` command line. Each subcommand maps to one function; heavy imports are lazy."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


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


def _cmd_methods(args: argparse.Namespace) -> int:
    from seqreward import METHODS

    for name, method in METHODS.items():
        options = ", ".join(f"{k}={v}" for k, v in method.params.items()) or "-"
        print(f"{name:<13}{method.summary:<50}{options}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="seqreward",
        description="Dense, temporally consistent rewards from a single demonstration.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    for name, help_text in (
        ("main", "the README's main job (currently: the reward-library showcase)"),
        ("showcase", "score in-order, reversed and lingering learners with every method"),
    ):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("--out", default="runs/showcase", help="output directory")
        p.add_argument("--frames", type=int, default=24, help="learner frames per trajectory")
        p.set_defaults(func=_cmd_showcase)

    p = sub.add_parser("methods", help="list the reward methods and their options")
    p.set_defaults(func=_cmd_methods)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "frames", 2) < 2:
        parser.error("--frames must be >= 2")
    try:
        return int(args.func(args))
    except ValueError as error:  # invalid input: one clear line, no traceback
        print(f"seqreward: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
