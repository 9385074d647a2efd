"""What the command line checks before argparse reads it, so that a mistake is answered with
the argument it is about and its fix: no abbreviated flags, a path where an env name goes, a
flag the command does not have (with its nearest flag)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError


class CommandParser(argparse.ArgumentParser):
    """argparse's parser with no abbreviated flags: ``--episode-len`` is an error, not a silent
    ``--episode-length`` (subcommands' parsers are of this class too)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)


def check_env_argument(argv: list[str]) -> None:
    """``train ENV`` / ``demo ENV`` with an ENV no module registered: a UsageError saying why
    (argparse would list the choices only, silent on envs of one's own); ``diagnose PATH``: a
    demo file given where an env name goes."""
    if len(argv) < 2 or argv[1].startswith("-"):
        return
    from seqreward.registry import env_names, unknown_env_message

    if argv[0] == "diagnose" and argv[1] not in env_names():
        raise UsageError(
            f"diagnose: {argv[1]!r} is not an env ({', '.join(env_names())}); did you mean "
            f"`seqreward diagnose --demo {argv[1]}`?"
        )
    if argv[0] in ("train", "demo") and argv[1] not in env_names():
        raise UsageError(unknown_env_message(argv[1]))


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommand parsers of ``parser`` by name (empty without subcommands)."""
    found: dict[str, argparse.ArgumentParser] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found.update(action.choices)
    return found


def check_flags(parser: argparse.ArgumentParser, argv: list[str]) -> None:
    """Refuse a flag the command does not have before argparse reads the command line (it
    would answer with the top-level usage, or take the flag's value for a positional such as
    ENV), naming the flag, the command and its nearest flag."""
    import difflib

    command = [parser.prog]
    tokens = iter(argv)
    given: list[str] = []  # the flags given to the current command
    for token in tokens:
        if token == "--":
            return
        children = subcommands(parser)
        if not token.startswith("-") or token[1:2].isdigit():
            if token in children:
                if given and len(command) > 1:  # `diagnose --factors 1 nav`: not nav's flags
                    raise UsageError(
                        f"{', '.join(given)} given before {token} belong to `{' '.join(command)}` "
                        f"itself, not to `{' '.join(command)} {token}`: put them after {token}."
                    )
                parser = children[token]
                command.append(token)
                given = []
            continue
        flag = token.split("=", 1)[0]
        if flag not in ("-h", "--help"):  # `train -h nav` prints train's help, as argparse does
            given.append(flag)
        action = parser._option_string_actions.get(flag)
        if action is None:
            known = [f for f in parser._option_string_actions if f.startswith("--")]
            near = difflib.get_close_matches(flag, known, n=1, cutoff=0.5)
            hint = f"; did you mean {near[0]}?" if near else ""
            raise UsageError(
                f"`{' '.join(command)}` has no flag {flag}{hint} (`{' '.join(command)} --help` "
                "lists them)"
            )
        if action.nargs == 0 or "=" in token:
            continue
        if action.nargs in (None, 1):
            next(tokens, None)


def check_run_dir(out: str | Path, resuming: bool) -> None:
    """Refuse to train a new run into ``out`` when it holds a run already (a summary or a
    checkpoint): rerunning a command would overwrite what it trained. ``resuming``: refuse a
    finished record that has no checkpoint to continue from (committed records have none), as
    it would be trained again from step 0 over itself."""
    out = Path(out)
    held = [n for n in ("summary.json", "checkpoint", ".checkpoint.old") if (out / n).exists()]
    if resuming and held == ["summary.json"]:
        raise UsageError(
            f"{out} is a finished run with no checkpoint to continue from (a copied or committed "
            "record keeps none): --resume would train it again from step 0 over itself; train "
            "a new run into another --out."
        )
    if held and not resuming:
        raise UsageError(
            f"{out} holds a run already ({', '.join(held)}): continue it with --resume {out}, "
            "train into another --out, or delete the directory to start it over."
        )
