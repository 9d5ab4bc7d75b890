"""The inlined arctangent of the model core (helidyn.model.arctan) against the C library's."""

import math

import numpy as np
import pytest

from helidyn.model.arctan import atan2


def _ulps(a, b):
    return abs(a - b) / math.ulp(abs(b)) if b != 0.0 else abs(a - b)


def test_agrees_with_the_library_to_round_off():
    """Random points over 20 decades of magnitude in both coordinates, every quadrant: within
    1.5 units in the last place of math.atan2 (whose own error is about half a unit)."""
    rng = np.random.default_rng(4)
    ys = rng.normal(size=20000) * 10.0 ** rng.uniform(-10, 10, 20000)
    xs = rng.normal(size=20000) * 10.0 ** rng.uniform(-10, 10, 20000)
    worst = max(_ulps(atan2(float(y), float(x)), math.atan2(y, x)) for y, x in zip(ys, xs, strict=True))
    assert worst <= 1.5


def test_every_branch_of_the_reduction():
    """Ratios |y/x| at and around each breakpoint of the argument reduction (7/16, 11/16, 19/16, 39/16,
    2^66) and the tiny-ratio shortcut, in the four quadrants."""
    qs = (1e-300, 3.7e-9, 3.8e-9, 0.1, 0.4375, 0.5, 0.6875, 0.9, 1.0, 1.1875, 2.0, 2.4375, 10.0, 7.3e19, 7.4e19, 1e300)
    for q in qs:
        for q1 in (q, math.nextafter(q, 0.0), math.nextafter(q, math.inf)):
            for sy, sx in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                y, x = sy * q1, sx * 1.0
                assert _ulps(atan2(y, x), math.atan2(y, x)) <= 1.5, (y, x)


@pytest.mark.parametrize(
    "y, x",
    [
        (0.0, 1.0),
        (-0.0, 1.0),
        (0.0, -1.0),
        (-0.0, -1.0),
        (0.0, 0.0),
        (-0.0, 0.0),
        (0.0, -0.0),
        (-0.0, -0.0),
        (1.0, 0.0),
        (-1.0, -0.0),
        (math.inf, 1.0),
        (-math.inf, -1.0),
        (1.0, math.inf),
        (-1.0, math.inf),
        (1.0, -math.inf),
        (-1.0, -math.inf),
        (math.inf, math.inf),
        (math.inf, -math.inf),
        (1e308, 1e-308),
        (1e-308, 1e308),
        (1e-308, -1e308),
    ],
)
def test_special_values_are_the_libraries(y, x):
    """Signed zeros, infinities and overflowing or underflowing ratios: exactly the C99 results."""
    a, b = atan2(y, x), math.atan2(y, x)
    assert a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def test_nan():
    assert math.isnan(atan2(math.nan, 1.0)) and math.isnan(atan2(1.0, math.nan))
