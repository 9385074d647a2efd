"""The package's own exception types."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")


class UsageError(ValueError):
    """Bad input from the user (an argument, a config field, a file, a reward option).

    The CLI prints it as one line; any other exception is a bug and shows its traceback.
    A ``ValueError``, so library callers that catch ``ValueError`` keep working.
    """


def user_input(build: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``build(*args, **kwargs)`` for something made from the user's input (a config, a sweep
    file): a ValueError it raises is a :class:`UsageError`, printed as one line."""
    try:
        return build(*args, **kwargs)
    except UsageError:
        raise
    except ValueError as error:
        raise UsageError(str(error)) from error


#: The notes a process has printed, passed on to the processes it starts after them (a sweep's
#: workers): one line each, so a note a sweep's driver printed is not printed by each worker.
NOTES_VARIABLE = "SEQREWARD_NOTES_SHOWN"


def note(message: str) -> None:
    """Print ``seqreward: note: <message>`` to stderr, once for each distinct message in this
    process and the processes it starts afterwards (a sweep of 16 runs with the same rounded
    budget says so once, not once per run or per worker)."""
    import os
    import sys

    shown = os.environ.get(NOTES_VARIABLE, "")
    if message in shown.split("\n"):
        return
    os.environ[NOTES_VARIABLE] = f"{shown}\n{message}" if shown else message
    print(f"seqreward: note: {message}", file=sys.stderr)
