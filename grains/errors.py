"""Exception types of the grains package.

All are subclasses of :class:`ValueError` or :class:`RuntimeError` so that the
command line can turn them into one line on stderr and an exit code.
"""


class GrainsInputError(ValueError):
    """Bad input (parameter, path, file); the CLI exits with code 2."""


class CheckpointError(GrainsInputError):
    """A checkpoint file is missing, truncated, corrupted or does not match the run."""


class InstabilityError(RuntimeError):
    """The simulation went unstable (energy growth, grains below the floor or escaping).

    The run is stopped and no result file is written; the CLI exits with code 3.
    """
