"""The four-quadrant arctangent of the model's flow angles, written out so that the compiler inlines it.

The state derivative takes four of them per evaluation (the rotor wake angle, App. C; the angles of
attack of the stabilizer and the fin, App. E; the fuselage angle of attack, App. F).  As a call into
the C library each costs a tenth of an evaluation: the call itself, and every floating-point value
live across it saved and restored (the calling convention keeps none in registers).  :func:`atan2`
follows the classic scheme of the portable math libraries: the ratio is reduced by the addition
formula atan(q) = atan(c) + atan((q - c)/(1 + c q)) to ``|t| < 7/16`` about c = 0, 1/2, 1, 3/2 or
infinity (atan(c) held in two parts), then an odd polynomial of degree 23 in t.  The constants are
this module's own, computed at import (:func:`_tables`, exact decimal arithmetic and a least-squares
fit), not copied from a library.  It is inlined into its caller.  Its error is below 1.5 units in
the last place (the C library's below 0.52; tests/unit/test_arctan.py), a round-off difference.
Zeros, infinities and NaN take the library function, so every special case is the C99 one.
"""

from __future__ import annotations

import math
from decimal import Decimal, localcontext

import numpy as np

from helidyn._jit import njit

_INF = math.inf
_TINY = 2.0**-28  # below it atan(q) = q to the last bit
_HIGH = 2.0**66  # above it atan(q) = pi/2 to the last bit


def _atan_decimal(x: Decimal) -> Decimal:
    """atan(x) for |x| <= 1 to about 45 digits: two half-angle steps, atan(y) = 2 atan(y / (1 +
    sqrt(1 + y^2))), bring |x| below 0.2, where the Taylor series converges fast."""
    y = x
    for _ in range(2):
        y = y / (1 + (1 + y * y).sqrt())
    total, term, k, y2 = Decimal(0), y, 0, y * y
    while abs(term) > Decimal(10) ** -49:
        total += term / (2 * k + 1) if k % 2 == 0 else -term / (2 * k + 1)
        term *= y2
        k += 1
    return 4 * total


def _tables(ncoef=11, nodes=48):
    """The constants of :func:`atan_positive`, computed here at import in 50-digit decimal arithmetic.

    * ``atan(1/2)``, ``atan(1)``, ``atan(3/2)`` and ``atan(inf) = pi/2`` and ``pi``, each as the nearest
      double and the rest (the second part keeps the sum exact to about 2^-106).
    * The polynomial of the reduced argument: atan(t) = t - t * sum_k A_k z^(k+1), z = t^2, on
      |t| <= 7/16, a least-squares fit of degree 10 in z at 48 Chebyshev points of exact values of
      (t - atan t) / (t z).  Its error is about 1e-16 of a term that is at most 6 % of atan(t):
      below a unit in the last place of the result (tests/unit/test_arctan.py).
    """
    with localcontext() as ctx:
        ctx.prec = 50
        one = Decimal(1)
        quarter_pi = _atan_decimal(one)
        values = (_atan_decimal(one / 2), quarter_pi, 2 * quarter_pi - _atan_decimal(Decimal(2) / 3), 2 * quarter_pi)
        hi = tuple(float(v) for v in values)
        lo = tuple(float(v - Decimal(h)) for v, h in zip(values, hi, strict=True))
        pi_hi = float(4 * quarter_pi)
        pi_lo = float(4 * quarter_pi - Decimal(pi_hi))
        zmax = (7.0 / 16.0) ** 2
        s = 0.5 * (1.0 - np.cos(np.pi * (np.arange(nodes) + 0.5) / nodes))  # Chebyshev points on [0, 1]
        g = []
        for si in s:
            z = Decimal(float(si * zmax))
            t = z.sqrt()
            g.append(float((t - _atan_decimal(t)) / (t * z)))
    coef = np.linalg.lstsq(np.vander(s, ncoef, increasing=True), np.array(g), rcond=None)[0]
    return hi, lo, pi_hi, pi_lo, tuple(float(c / zmax**k) for k, c in enumerate(coef))


# atan(1/2), atan(1), atan(3/2), atan(inf): leading parts and the rest; the polynomial's coefficients
_ATAN_HI, _ATAN_LO, _PI, _PI_LO, _A = _tables()


@njit(inline="always")
def _poly(t):
    """``t (z (A0 + A2 w + ...) + w (A1 + A3 w + ...))`` with z = t^2, w = z^2 (two independent chains)."""
    z = t * t
    w = z * z
    s1 = z * (_A[0] + w * (_A[2] + w * (_A[4] + w * (_A[6] + w * (_A[8] + w * _A[10])))))
    s2 = w * (_A[1] + w * (_A[3] + w * (_A[5] + w * (_A[7] + w * _A[9]))))
    return t * (s1 + s2)


@njit(inline="always")
def atan_positive(q):
    """``atan(q)`` for ``q >= 0`` (inf included): reduced by the addition formula to |t| < 7/16 about
    0, 1/2, 1, 3/2 or infinity, then the polynomial."""
    if q < 0.4375:
        if q < _TINY:
            return q
        return q - _poly(q)
    if q < 1.1875:
        if q < 0.6875:  # 7/16 <= q < 11/16: about atan(1/2)
            i = 0
            t = (2.0 * q - 1.0) / (2.0 + q)
        else:  # 11/16 <= q < 19/16: about atan(1)
            i = 1
            t = (q - 1.0) / (q + 1.0)
    elif q < 2.4375:  # 19/16 <= q < 39/16: about atan(3/2)
        i = 2
        t = (q - 1.5) / (1.0 + 1.5 * q)
    elif q < _HIGH:  # 39/16 <= q < 2^66: about atan(inf)
        i = 3
        t = -1.0 / q
    else:
        return _ATAN_HI[3] + _ATAN_LO[3]
    return _ATAN_HI[i] - ((_poly(t) - _ATAN_LO[i]) - t)


@njit(inline="always")
def atan2(y, x):
    """``math.atan2(y, x)`` to round-off (angle of the point (x, y), in [-pi, pi]); see the module doc."""
    ax = abs(x)
    ay = abs(y)
    if not (0.0 < ax < _INF and ay < _INF):  # x zero, x or y infinite, or NaN: the library's special cases
        return math.atan2(y, x)
    z = atan_positive(ay / ax)  # y / x overflowing to inf gives pi/2, underflowing to 0 gives 0
    if x > 0.0:
        return math.copysign(z, y)
    return math.copysign(_PI - (z - _PI_LO), y)
