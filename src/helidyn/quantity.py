"""Quantities as the Python API takes them: a number in the internal unit or a string with a unit.

Every physical argument of the public functions (``trim(airspeed=...)``, ``simulate(duration=...)``,
``sweep(values=...)``, ...) accepts either

* a number, read in the paper's internal unit (ft/s, ft, rad, rad/s, s, hp, lb), or
* a string with a unit, read by :func:`helidyn.units.parse_quantity`: ``"60kt"``, ``"500fpm"``,
  ``"3deg"``, ``"2000ft"``, ``"3deg/s"``, ``"10s"`` (a bare ``"60"`` is the internal unit).

A value that cannot be read raises one ``ValueError`` naming the argument and what it allows, e.g.
``airspeed = '60ft': unknown speed unit 'ft' in '60ft'; allowed: fps, ft/s, kt, ...``.
"""

from __future__ import annotations

import math
import numbers
from typing import TypeAlias

from helidyn.units import _QUANTITY_UNITS, parse_quantity

__all__ = ["INTERNAL_UNITS", "Quantity", "as_quantity", "as_optional_quantity"]

#: a number in the internal unit, or a string with a unit
Quantity: TypeAlias = float | str

#: the internal unit of each kind of quantity (what a bare number means)
INTERNAL_UNITS = {
    "speed": "ft/s",
    "angle": "rad",
    "angular_rate": "rad/s",
    "length": "ft",
    "power": "hp",
    "time": "s",
    "frequency": "Hz",
    "weight": "lb",
}


def _allowed(kind: str) -> str:
    return ", ".join(u for u in _QUANTITY_UNITS[kind] if u)


def as_quantity(value: object, kind: str, name: str, *, error: type[ValueError] = ValueError) -> float:
    """``value`` (a number in the internal unit of ``kind``, or a string with a unit) as a float in the
    internal unit.  Anything else, a non-finite number or an unknown unit raises ``error`` (a
    ValueError subclass) as ``"<name> = <value>: <what is wrong and what is allowed>"``."""
    shown = _shown(value)
    number = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if number and not isinstance(value, int) and not math.isfinite(value):  # type: ignore[arg-type]
        raise error(f"{name} = {shown}: must be a finite number ({INTERNAL_UNITS[kind]})")
    if isinstance(value, str) or number:
        try:
            return parse_quantity(value if isinstance(value, (str, int)) else float(value), kind)  # type: ignore[arg-type]
        except (ValueError, OverflowError) as e:
            raise error(f"{name} = {shown}: {e}") from None
    raise error(
        f"{name} = {shown}: give a number in {INTERNAL_UNITS[kind]} or a string with a unit "
        f"(e.g. {_example(kind)}; units: {_allowed(kind)})"
    )


def as_optional_quantity(value: object, kind: str, name: str, *, error: type[ValueError] = ValueError) -> float | None:
    """:func:`as_quantity`, with None passed through (an argument not given)."""
    return None if value is None else as_quantity(value, kind, name, error=error)


def _shown(value: object) -> str:
    """``repr(value)`` for a message, at most about 60 characters."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 160:
        return "an integer of more than 48 digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:45] + "..." + text[-10:]


def _example(kind: str) -> str:
    return {
        "speed": "'60kt'",
        "angle": "'3deg'",
        "angular_rate": "'3deg/s'",
        "length": "'2000ft'",
        "power": "'500hp'",
        "time": "'10s'",
        "frequency": "'50Hz'",
        "weight": "'8000lb'",
    }[kind]
