"""Errors raised by the shallow-water package.

Every error a user can cause is a ``ValueError`` whose message starts with
the name of the offending parameter, so a command line can print it as one
clear line and exit with status 2.
"""


class ParameterError(ValueError):
    """An invalid or inconsistent input; the message names the parameter."""

    def __init__(self, parameter: str, message: str):
        self.parameter = parameter
        self.detail = message
        super().__init__(f"{parameter}: {message}")

    def __reduce__(self):
        # so the error crosses process boundaries (sweeps in worker processes)
        return (type(self), (self.parameter, self.detail))


class DomainTooShortError(ParameterError):
    """The front reached the outer boundary: the runout would be truncated."""


class UnstableRunError(RuntimeError):
    """A run produced non-finite values (a solver defect, never expected)."""


def require_finite(name: str, value, *, positive: bool = False,
                   nonnegative: bool = False, upper=None, lower=None,
                   integer: bool = False):
    """Validate a scalar parameter and return it as float (or int).

    Raises
    ------
    ParameterError
        Naming ``name`` if the value is of the wrong type, not finite, or
        outside the stated range.
    """
    if isinstance(value, bool):
        raise ParameterError(name, f"expected a number, got {value!r}")
    if integer:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int):
            try:
                import numpy as np
                if isinstance(value, np.integer):
                    value = int(value)
                else:
                    raise TypeError
            except TypeError:
                raise ParameterError(name, f"expected an integer, got {value!r}") from None
    else:
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterError(name, f"expected a number, got {value!r}") from None
        if value != value or value in (float("inf"), float("-inf")):
            raise ParameterError(name, f"must be finite, got {value!r}")
    if positive and not value > 0:
        raise ParameterError(name, f"must be > 0, got {value!r}")
    if nonnegative and not value >= 0:
        raise ParameterError(name, f"must be >= 0, got {value!r}")
    if lower is not None and value < lower:
        raise ParameterError(name, f"must be >= {lower}, got {value!r}")
    if upper is not None and value > upper:
        raise ParameterError(name, f"must be <= {upper}, got {value!r}")
    return value


def require_choice(name: str, value, choices):
    """Validate that ``value`` is one of ``choices`` (strings); return it."""
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(name, f"unknown {name} {value!r}; choose one of {sorted(choices)}")
    return value


def require_bool(name: str, value):
    """Validate a True/False flag."""
    if not isinstance(value, bool):
        raise ParameterError(name, f"must be True or False, got {value!r}")
    return value
