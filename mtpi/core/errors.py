"""The one exception type for bad input: entry points print it as ``error: ...`` and exit 2."""


class UserError(Exception):
    """Bad input from the user (a config value, a path, a file): one line that says what to do."""
