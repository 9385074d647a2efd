"""The package's own exception types."""


class UsageError(ValueError):
    """Bad input from the user (an argument, a config field, a file, a reward option).

    The CLI prints it as one line; any other exception is a bug and shows its traceback.
    A ``ValueError``, so library callers that catch ``ValueError`` keep working.
    """
