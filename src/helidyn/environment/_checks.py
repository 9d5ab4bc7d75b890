"""Argument checks shared by the turbulence and wind modules: one-line ValueErrors.

Every check raises ``ValueError("<name>=<value!r> is not allowed: <what is allowed>")``, naming
the argument, the value given and what would be accepted.
"""

from __future__ import annotations

import math


def _invalid(name, value, allowed):
    return ValueError(f"{name}={value!r} is not allowed: {allowed}")


def _real(name, value, allowed):
    """``float(value)`` if it is a finite real number, else the one ValueError."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise _invalid(name, value, allowed) from None
    if isinstance(value, bool) or not math.isfinite(x):
        raise _invalid(name, value, allowed)
    return x


def _nonneg(name, value, what="a finite number >= 0"):
    x = _real(name, value, what)
    if x < 0.0:
        raise _invalid(name, value, what)
    return x


def _positive(name, value, what="a finite number > 0"):
    x = _real(name, value, what)
    if x <= 0.0:
        raise _invalid(name, value, what)
    return x


def _triple(name, value, check, what):
    try:
        items = tuple(value)
    except TypeError:
        raise _invalid(name, value, f"a sequence of three values, each {what}") from None
    if len(items) != 3:
        raise _invalid(name, value, f"a sequence of three values, each {what}")
    labels = ("u", "v", "w")
    return tuple(check(f"{name}[{i}] ({labels[i]})", v, what) for i, v in enumerate(items))
