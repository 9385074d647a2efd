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
