"""Declared constraints on physical inputs: the project's one validation helper (ground floor).

Every model in ``contact``, ``track_models``, ``vehicle_models`` and ``cosim`` checks its inputs with
these functions, so a bad value always gets the same one-line message naming the parameter, the
constraint, the unit and the offending value::

    kz must be > 0 [N/m], got -40000000.0
    sleeper_spacing must be finite [m], got nan
    flexibility must be one of 'blended', 'kalker', got 'linear'

The errors are ``ParameterError``, a ``ValueError`` subclass, so callers that catch ``ValueError``
keep working. This package imports nothing from the project (and only ``math``/``numpy``).
"""

from quantities.constraints import (
    ParameterError,
    array,
    choice,
    finite,
    integer,
    nonnegative,
    number,
    positive,
)

__all__ = ["ParameterError", "number", "finite", "positive", "nonnegative", "integer", "choice", "array"]
