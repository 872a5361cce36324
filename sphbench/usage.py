"""The error of bad input that no other module names (an output path, an unknown probe name, a bad option
value): raised anywhere, printed by the command line in one line (exit 2), re-exported by ``sphbench.api``."""


class UsageError(ValueError):
    """Bad input that no other module names: an output path, an unknown probe name, a bad option value."""
