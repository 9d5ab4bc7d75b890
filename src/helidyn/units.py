"""Unit conversions between the paper's internal units and familiar ones.

Internally helidyn uses the units of NASA TM-84281: ft, slug, lb, s, rad.
Component locations (station STA, buttline BL, waterline WL) are given in
inches, as in Table J-1, and converted to ft where positions are built.
Only this module holds conversion factors.
"""

from __future__ import annotations

import math
import re

from helidyn.constants import FTLBS_PER_HP, G0  # noqa: F401 (conversions in hp and g)

FT_PER_M = 1.0 / 0.3048
M_PER_FT = 0.3048
FPS_PER_KT = 1852.0 / 3600.0 / 0.3048  # 1.68781 ft/s per knot (exact definitions)
KT_PER_FPS = 1.0 / FPS_PER_KT
IN_PER_FT = 12.0
FPM_PER_FPS = 60.0
RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi
RPM_PER_RADS = 60.0 / (2.0 * math.pi)


def kt_to_fps(v):
    """knots -> ft/s"""
    return v * FPS_PER_KT


def fps_to_kt(v):
    """ft/s -> knots"""
    return v * KT_PER_FPS


def deg(x):
    """rad -> deg"""
    return x * DEG_PER_RAD


def rad(x):
    """deg -> rad"""
    return x * RAD_PER_DEG


def hp_to_ftlbs(p):
    """horsepower -> ft*lb/s"""
    return p * FTLBS_PER_HP


def ftlbs_to_hp(p):
    """ft*lb/s -> horsepower"""
    return p / FTLBS_PER_HP


def in_to_ft(x):
    """inches (station, buttline, waterline) -> ft"""
    return x / IN_PER_FT


def fpm_to_fps(v):
    """ft/min -> ft/s"""
    return v / FPM_PER_FPS


def fps_to_fpm(v):
    """ft/s -> ft/min"""
    return v * FPM_PER_FPS


# Quantities with a unit suffix, as typed on the command line ("60kt", "5deg").
# Each kind lists the accepted suffixes and the factor to the internal unit.
_QUANTITY_UNITS = {
    "speed": {
        "": 1.0,
        "fps": 1.0,
        "ft/s": 1.0,
        "kt": FPS_PER_KT,
        "kts": FPS_PER_KT,
        "knots": FPS_PER_KT,
        "fpm": 1.0 / 60.0,
        "ft/min": 1.0 / 60.0,
        "m/s": FT_PER_M,
    },
    "angle": {"": 1.0, "rad": 1.0, "deg": RAD_PER_DEG},
    "angular_rate": {"": 1.0, "rad/s": 1.0, "deg/s": RAD_PER_DEG},
    "length": {"": 1.0, "ft": 1.0, "in": 1.0 / IN_PER_FT, "m": FT_PER_M},
    "power": {"": 1.0, "hp": 1.0},
    "time": {"": 1.0, "s": 1.0},
    "frequency": {"": 1.0, "Hz": 1.0, "hz": 1.0},
    "weight": {"": 1.0, "lb": 1.0},
}

#: the largest magnitude of a quantity (internal unit): nothing the model computes comes near it
MAX_MAGNITUDE = 1e12

_NUM_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/]*)\s*$")


def _shown(text, limit=40):
    """``repr(text)`` for an error message, at most about ``limit`` characters."""
    r = repr(text) if not isinstance(text, int) or abs(text) < 10**limit else "a number of more than 40 digits"
    return r if len(r) <= limit else f"{r[: limit - 12]}...{r[-8:]}"


def parse_quantity(text, kind, default_unit=""):
    """Parse ``"60kt"``, ``"-5 deg"``, ``"500fpm"`` into the internal unit.

    ``kind`` is one of the keys of the unit table (speed, angle, ...).  A bare
    number takes ``default_unit``.  Raises ``ValueError`` with the accepted
    units when the text cannot be read.
    """
    if not isinstance(kind, str) or kind not in _QUANTITY_UNITS:
        raise ValueError(f"unknown kind of quantity {_shown(kind)}; kinds: {', '.join(_QUANTITY_UNITS)}")
    units = _QUANTITY_UNITS[kind]
    if isinstance(text, bool):
        raise ValueError(f"{_shown(text)} is not a {kind}; write a number with an optional unit")
    if isinstance(text, (int, float)):
        value, unit = (float(text) if abs(text) < 1e300 else math.inf), default_unit
    else:
        m = _NUM_RE.match(str(text))
        if not m:
            raise ValueError(
                f"cannot read {_shown(text)} as a {kind}; write a number with an "
                f"optional unit, one of: {', '.join(u for u in units if u)}"
            )
        value, unit = float(m.group(1)), (m.group(2) or default_unit)
    if unit not in units:
        raise ValueError(
            f"unknown {kind} unit {_shown(unit)} in {_shown(text)}; allowed: {', '.join(u for u in units if u)}"
        )
    value *= units[unit]
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise ValueError(f"{_shown(text)} is not a finite {kind} of at most {MAX_MAGNITUDE:g} in magnitude")
    return value
