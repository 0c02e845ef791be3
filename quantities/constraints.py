"""One message format for every input check: ``<name> must be <constraint> [<unit>], got <value>``.

Scalars are accepted as Python or numpy numbers (``bool`` is refused: ``True`` is not a stiffness);
arrays through `array`. A unit of ``""`` (dimensionless) drops the bracket.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np


class ParameterError(ValueError):
    """An input value breaks its declared constraint; the message names the value and its unit."""


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _fail(name: str, constraint: str, unit: str, value) -> ParameterError:
    return ParameterError(f"{name} must be {constraint}{_unit(unit)}, got {value!r}")


def number(
    name: str,
    value,
    unit: str = "",
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict_minimum: bool = False,
    strict_maximum: bool = False,
    allow_inf: bool = False,
) -> float:
    """`value` as a float, checked: a real number, not NaN, finite unless `allow_inf`, in the range.

    name : str  Parameter name used in the message. unit : str  Its unit ("" = dimensionless).
    minimum, maximum : float or None  Bounds; `strict_minimum` / `strict_maximum` exclude them.
    Returns the float; raises ParameterError naming the value otherwise.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise _fail(name, "a real number", unit, value)
    x = float(value)
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        raise _fail(name, "finite", unit, value)
    if minimum is not None:
        if strict_minimum and not x > minimum:
            raise _fail(name, f"> {minimum:g}", unit, value)
        if not strict_minimum and not x >= minimum:
            raise _fail(name, f">= {minimum:g}", unit, value)
    if maximum is not None:
        if strict_maximum and not x < maximum:
            raise _fail(name, f"< {maximum:g}", unit, value)
        if not strict_maximum and not x <= maximum:
            raise _fail(name, f"<= {maximum:g}", unit, value)
    return x


def finite(name: str, value, unit: str = "") -> float:
    """A finite real number."""
    return number(name, value, unit)


def positive(name: str, value, unit: str = "", *, allow_inf: bool = False) -> float:
    """A real number > 0 (finite unless `allow_inf`, e.g. a tangent track's radius)."""
    return number(name, value, unit, minimum=0.0, strict_minimum=True, allow_inf=allow_inf)


def nonnegative(name: str, value, unit: str = "", *, allow_inf: bool = False) -> float:
    """A real number >= 0."""
    return number(name, value, unit, minimum=0.0, allow_inf=allow_inf)


def integer(name: str, value, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """A Python or numpy integer (not bool, not a float) within the bounds."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise _fail(name, "an integer", "", value)
    n = int(value)
    if minimum is not None and n < minimum:
        raise _fail(name, f"an integer >= {minimum}", "", value)
    if maximum is not None and n > maximum:
        raise _fail(name, f"an integer <= {maximum}", "", value)
    return n


def choice(name: str, value, choices: Iterable[str]) -> str:
    """One of the named options."""
    options = tuple(choices)
    if value not in options:
        raise _fail(name, "one of " + ", ".join(repr(c) for c in options), "", value)
    return value


def array(
    name: str,
    value,
    unit: str = "",
    *,
    minimum: float | None = None,
    strict_minimum: bool = False,
    allow_inf: bool = False,
    ndim: int | None = None,
) -> np.ndarray:
    """`value` as a float array, every entry real, not NaN, finite unless `allow_inf`, above `minimum`.

    The message names the first offending entry. ndim : int or None  Required number of dimensions.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _fail(name, "a real number or array of real numbers", unit, value) from None
    if ndim is not None and arr.ndim != ndim:
        raise ParameterError(f"{name} must be a {ndim}-D array{_unit(unit)}, got shape {arr.shape}")
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if np.any(bad):
        raise _fail(name, "finite", unit, arr[bad].flat[0].item())
    if minimum is not None:
        low = ~(arr > minimum) if strict_minimum else ~(arr >= minimum)
        if np.any(low):
            sign = ">" if strict_minimum else ">="
            raise _fail(name, f"{sign} {minimum:g}", unit, arr[low].flat[0].item())
    return arr
