"""Axis shaping: a joystick axis reading (-1..1) to a stick command or a lever position.

:func:`shape_axis` serves the centred controls (cyclic, pedals): clamp, invert, dead zone,
expo.  :func:`lever_axis` serves the levers (collective, throttle): 0..1 with a dead band
at each end.
"""

from __future__ import annotations

import math

__all__ = ["shape_axis", "lever_axis"]


# ---------------------------------------------------------------------------------------
# Axis shaping
# ---------------------------------------------------------------------------------------


def shape_axis(value: float, *, invert: bool = False, dead_zone: float = 0.0, expo: float = 0.0) -> float:
    """Shape a centred axis reading (-1..1) into a stick command (-1..1).

    Steps, in order:

    1. clamp to [-1, 1] (SDL reports -32768 / 32767 = -1.00003 at one end);
    2. invert the sign if asked;
    3. dead zone: ``|v| <= dead_zone`` gives 0, and the rest is rescaled so that full
       deflection still gives 1 (no jump at the edge of the dead zone);
    4. expo: ``(1 - expo) v + expo v**3``, which flattens the response near centre
       for fine control (expo 0 = linear, 1 = pure cubic) and keeps full deflection at 1.
    """
    v = min(max(float(value), -1.0), 1.0)
    if invert:
        v = -v
    a = abs(v)
    if a <= dead_zone:
        return 0.0
    a = (a - dead_zone) / (1.0 - dead_zone)
    a = (1.0 - expo) * a + expo * a * a * a
    return math.copysign(min(a, 1.0), v)


def lever_axis(value: float, *, invert: bool = False, dead_zone: float = 0.0) -> float:
    """Map a lever axis reading (-1..1) to a position 0..1 (0 = reading -1 after inversion).

    ``dead_zone`` is a band at *each end*: within it the lever reads exactly 0 or 1,
    so full down and full up are reached reliably despite sensor noise.
    """
    v = min(max(float(value), -1.0), 1.0)
    if invert:
        v = -v
    s = 0.5 * (v + 1.0)
    if dead_zone > 0.0:
        s = (s - dead_zone) / (1.0 - 2.0 * dead_zone)
    return min(max(s, 0.0), 1.0)
