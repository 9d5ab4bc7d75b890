"""The four-quadrant arctangent of the model's flow angles, written out so that the compiler inlines it.

The state derivative takes four of them per evaluation (the rotor wake angle, App. C; the angles of
attack of the stabilizer and the fin, App. E; the fuselage angle of attack, App. F).  As a call into
the C library each costs a tenth of an evaluation: the call itself, and every floating-point value
live across it saved and restored (the calling convention keeps none in registers).  :func:`atan2`
is the classic algorithm of fdlibm (``s_atan.c``, ``e_atan2.c``: argument reduction to
``|t| < 7/16`` with tabulated ``atan`` of 1/2, 1, 3/2 and infinity in two parts, an odd polynomial of
degree 23), inlined into its caller.  Its error is below 1.5 units in the last place (the C library's
below 0.52; tests/unit/test_arctan.py), a round-off difference.  Zeros, infinities and NaN take
the library function, so every special case is the C99 one.
"""

from __future__ import annotations

import math

from helidyn._jit import njit

_INF = math.inf
# atan(1/2), atan(1), atan(3/2), atan(inf): leading parts and the rest (fdlibm s_atan.c)
_ATAN_HI = (
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e00,
)
_ATAN_LO = (
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
)
# the polynomial: atan(t) = t - t (z (A0 + A2 w + ...) + w (A1 + A3 w + ...)), z = t^2, w = z^2
_A = (
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
_PI = 3.14159265358979311600e00
_PI_LO = 1.2246467991473531772e-16  # pi - _PI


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
    """``atan(q)`` for ``q >= 0`` (inf included), fdlibm's reduction and polynomial."""
    if q < 0.4375:
        if q < 3.725290298461914e-09:  # 2^-28: atan(q) = q to the last bit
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
    elif q < 7.378697629483821e19:  # 39/16 <= q < 2^66: about atan(inf)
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
