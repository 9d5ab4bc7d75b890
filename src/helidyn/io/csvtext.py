"""A compiled CSV text encoder for float64 blocks: :func:`encode_block`.

``encode_block(values)`` turns a 2-D array (rows x columns) into CSV text, returned as a 1-D
``uint8`` array of ASCII bytes: one line per row, the values separated by ``,``, every line ending
in ``\\n``, no header.  Every value is written exactly as Python's ``repr(float(v))`` writes it
(``0.1``, ``1.5``, ``-0.0``, ``100.0``, ``1e-05``, ``1.2345678901234567e+300``, ``5e-324``, ``nan``,
``inf``, ``-inf``), so ``float(field)`` gives back the same double bit for bit; a NaN reads back as
a NaN (like ``repr``, the text keeps neither the sign nor the payload of a NaN).
``numpy.loadtxt(..., delimiter=",")`` and pandas read the same spellings.

The digits: Schubfach (R. Giulietti, "The Schubfach way to render doubles", 2020), written here
from the paper.  A finite nonzero double is ``v = c 2^q`` (``c`` the integer significand).  The
reals that read back as ``v`` (round to nearest, ties to even) form its rounding interval
``R = [v - 2^(q-1), v + 2^(q-1)]``, or ``[v - 2^(q-2), v + 2^(q-1)]`` when ``v`` is a power of two
above the subnormals (its neighbour below is closer); the ends belong to ``R`` only for an even
``c``.  Let ``10^k <= width of R < 10^(k+1)`` and ``s = floor(v / 10^k)``.  Then ``R`` holds at most
one multiple of ``10^(k+1)`` (two are further apart than ``R`` is wide), and when it holds one,
that is the shortest decimal in ``R``.  Otherwise every decimal in ``R`` has a nonzero digit at
the ``10^k`` place or below, and the shortest are the multiples of ``10^k`` in ``R``, of which the
closest to ``v`` is ``s 10^k`` or ``(s+1) 10^k`` (they bracket ``v`` and are ``10^k``, at most the
width of ``R``, apart, so at least one of them is in ``R``): the one in ``R``, or when both are,
the closer, the even ``s`` on a tie.  That is the shortest digit string that reads back as ``v``
and, among those, the closest to ``v``: the digits of ``repr`` (David Gay's ``dtoa``, mode 0).
The round trip does not rest on the choice being the shortest: whatever is chosen lies in ``R``,
so it reads back as ``v``.

The arithmetic: the choice needs ``4 v / 10^k`` and the ends of ``R`` times ``4 / 10^k`` only
through their integer parts and whether they are integers.  Each is taken as ``c' g 2^-127``
rounded to odd (the integer part, its last bit set when a fraction was dropped), with
``c' = 4c, 4c - 2 (4c - 1 at a power of two), 4c + 2`` shifted left by ``h`` (2 to 5) bits and
``g = floor(10^-k 2^-r) + 1`` a 126-bit over-estimate of ``10^-k`` scaled into ``[2^125, 2^126)``.
The product is formed as in the paper, from the two 63-bit halves of ``g``, dropping the low 64
bits of ``g0 c'`` and the last bit of ``g1 c'``; the paper proves that, formed so, it gives every
comparison the outcome exact arithmetic would, for every double.  The 128-bit products come from
32-bit partial products (numba has no 128-bit integer); ``g c'`` is formed once and the ends follow
by adding or subtracting ``g`` shifted.  ``g`` and the exponent tables are computed when
:mod:`helidyn.io.csvtables` is imported, with Python's exact integers (nothing pasted in).  Two departures from the
paper's Java (``Double.toString``), which must write at least two digits: the shorter multiple of
``10^(k+1)`` is looked for at every ``s``, not only for ``s >= 100``, and the subnormals
``c = 1, 2`` are not rescaled by ten; ``repr`` writes ``5e-324`` where Java writes ``4.9E-324``.

The exact path: for the normal doubles of the binades ``q = -85 .. 0`` (``v`` from about
``1.2e-10`` to ``2^53``, nearly every number a simulation writes) that are not powers of two, the
same choice is made with exact integers instead.  With ``m = -k`` (here ``0 <= m <= 26``),
``v / 10^k = c 5^m / 2^z`` with ``z = -(q + m)``; ``10^k <= 2^q < 10^(k+1)`` gives
``2^z <= 5^m < 10 2^z``, and the binades are those with ``5^m < 2^63`` and ``z <= 59``.  The one
128-bit product ``N = c 5^m`` (below ``2^116``) gives ``s = N >> z`` and the fraction
``F = N mod 2^z`` of ``v / 10^k`` in units of ``2^-z``; the half width of ``R`` is ``5^m / 2`` of
those units.  So ``s + d`` (``d`` an integer, ``-9 <= d <= 10``) is in ``R`` exactly when
``2 |d 2^z - F| <= 5^m`` (``<`` for an odd ``c``), the closer of ``s`` and ``s + 1`` is told by
``2F`` against ``2^z``, and every quantity compared is an integer below ``2^64`` (``2^z <= 2^59``).
That is the rule above with no rounding anywhere, so it makes the same choice as the general path;
the tests compare both with ``repr`` in every one of these binades.  Everything else (subnormals,
powers of two, larger and smaller numbers) takes the general path.
The tests check the text against ``repr`` itself (a million random bit patterns, every power of
ten and two with their neighbours, the exact ties, the decimals halfway between two doubles, the
subnormals, every binade of the exact path).

The text: the digits ``d1 ... dn`` (trailing zeros removed) and the point position ``p``
(``v = 0.d1...dn 10^p``) are written as ``repr`` does: positional for ``-4 < p <= 16``
(``0.0001``, ``1234.5``, ``1000000000000000.0``: at least one digit after the point), otherwise
``d1.d2...dn`` and ``e``, a sign and at least two exponent digits (``1e-05``, ``1e+16``,
``1.7976931348623157e+308``).

The digits of the text are made eight at a time in a 64-bit word (lane arithmetic, no table) and
written with 8-byte stores at any byte offset (through a view of the buffer as uint64 words one byte
apart), the point inserted by storing the digits after it a second time one byte to the right;
which format, where the point goes and where the text ends are arithmetic on 0/1 flags rather than
branches, as the format of one number says little about the next one's and a mispredicted branch
costs about as much as the digits.

Speed: compiled with numba; the rows are cut into one block per numba thread, formatted in
parallel (``prange``) into a buffer with room for 25 bytes per value (the longest text,
``-1.2345678901234567e-308``, is 24 characters, then the separator), each block from its own place.
The word stores of a value may write up to 32 bytes from its start, past its text (the next value
overwrites those bytes, or they are cut off), so the values less than 32 bytes before the end of
their block are written byte by byte, as they were before the word path.  The blocks are then moved
together and the buffer cut to the text's length.  Within a block the
decimal of the next value is worked out before the current one is written: the two are
independent, and side by side the processor overlaps them.  No allocation per value.  With
``HELIDYN_NO_JIT=1`` the same code runs as Python: correct, about 0.1 ms per value.
"""

from __future__ import annotations

import sys

import numpy as np

from helidyn._jit import DISABLED, _numba, entry, njit
from helidyn.io.csvtables import (  # noqa: F401 (K_REG, G1, G0, K_MIN: the tests read them here)
    BE_EXACT_MAX,
    BE_EXACT_MIN,
    C_MIN,
    DIGIT_PAIRS,
    EXP_MASK,
    EXP_WORDS,
    G0,
    G1,
    H_IRR,
    H_REG,
    K_IRR,
    K_MIN,
    K_REG,
    LANES_0F,
    LANES_7F,
    M32,
    M63,
    M_EXACT,
    P5_EXACT,
    PREFIX0,
    Q_EXACT_MIN,
    Q_MIN,
    R1E4,
    T_MASK,
    TZ2,
    U0,
    U1,
    U1E4,
    U1E8,
    U1E9,
    U1E15,
    U1E16,
    U2,
    U8,
    U10,
    U16,
    U19,
    U32,
    U40,
    U52,
    U56,
    U63,
    U64,
    U100,
    U103,
    U5243,
    Z_EXACT,
    ZEROS8,
    P,
)

prange = range if _numba is None else _numba.prange
if _numba is None:
    from numpy.lib.stride_tricks import as_strided as _strided
else:  # numba's as_strided, without the function around it that needs the memory manager (nrt)
    from numba.np.arrayobj import reshape_unchecked as _strided

#: the word stores put the lowest byte of a uint64 first (elsewhere the byte-by-byte path writes all)
_LITTLE = sys.byteorder == "little"


#: the longest text of one value ("-1.2345678901234567e-308") and a slot with its separator
MAX_CHARS = 24
SLOT = MAX_CHARS + 1
#: how far from a value's start the word stores of :func:`_put_number_w` may write (past the text: the
#: next value overwrites those bytes, or they are cut off)
REACH = 32


#: positions are indices as uint64 (numba tests a signed index for a negative one at every access)
_u = np.uint64

# ASCII
_MINUS, _DOT, _ZERO, _COMMA, _NL, _E, _PLUS = (ord(ch) for ch in "-.0,\ne+")


# ---------------------------------------------------------------------------------------------
# the compiled core: the helpers are inlined into the row loop (a call per value would cost a third),
# and the data-dependent choices are mostly written as selections rather than branches
# (a mispredicted branch costs about as much as writing the digits)
# ---------------------------------------------------------------------------------------------
@njit(inline="always")
def _mul128(a, b):
    """(high, low) 64-bit halves of the 128-bit product of two uint64, from 32-bit partial products."""
    a0 = a & M32
    a1 = a >> U32
    b0 = b & M32
    b1 = b >> U32
    p00 = a0 * b0
    p01 = a0 * b1
    p10 = a1 * b0
    p11 = a1 * b1
    mid = (p00 >> U32) + (p01 & M32) + (p10 & M32)
    hi = p11 + (p01 >> U32) + (p10 >> U32) + (mid >> U32)
    lo = (mid << U32) | (p00 & M32)
    return hi, lo


@njit(inline="always")
def _rop(y1, y0, x1):
    """``cp g 2^-127`` rounded to odd from ``g1 cp = y1 2^64 + y0`` and ``x1 = floor(g0 cp 2^-64)``,
    g = g1 2^63 + g0 (dropping the low half of ``g0 cp`` and the last bit of ``y0``, as the paper does)."""
    z = (y0 >> U1) + x1
    vbp = y1 + (z >> U63)
    return vbp | (((z & M63) + M63) >> U63)


@njit(inline="always")
def _to_decimal(q, c):
    """The shortest decimal ``f 10^k`` (f uint64, maybe with trailing zeros) that rounds to ``c 2^q``
    (c > 0), the closest such one to it; returns ``(f, k)``.  Integer arithmetic wraps modulo 2^64."""
    out = c & U1  # an odd c: the ends of R round away from v
    i = q - Q_MIN
    if c != C_MIN or q == Q_MIN:  # regular spacing: R = [v - 2^(q-1), v + 2^(q-1)]
        k = K_REG[_u(i)]
        h = np.uint64(H_REG[_u(i)])
        jl = h + U1  # (4c - 2) << h = (4c << h) - 2^(h+1)
    else:  # a power of two: R = [v - 2^(q-2), v + 2^(q-1)]
        k = K_IRR[_u(i)]
        h = np.uint64(H_IRR[_u(i)])
        jl = h  # (4c - 1) << h
    jr = h + U1  # (4c + 2) << h
    g1 = G1[_u(k - K_MIN)]
    g0 = G0[_u(k - K_MIN)]
    cp = c << (h + U2)
    # g0 cp and g1 cp once; those of cp - 2^jl and cp + 2^jr by adding the shifted g0, g1 (128 bits)
    a1, a0 = _mul128(g0, cp)
    b1, b0 = _mul128(g1, cp)
    vb = _rop(b1, b0, a1)
    lo = g0 << jl
    x1 = a1 - (g0 >> (U64 - jl)) - np.uint64(a0 < lo)
    lo = g1 << jl
    y0 = b0 - lo
    y1 = b1 - (g1 >> (U64 - jl)) - np.uint64(b0 < lo)
    vbl = _rop(y1, y0, x1)
    lo = g0 << jr
    x1 = a1 + (g0 >> (U64 - jr)) + np.uint64(a0 + lo < lo)
    lo = g1 << jr
    y0 = b0 + lo
    y1 = b1 + (g1 >> (U64 - jr)) + np.uint64(y0 < lo)
    vbr = _rop(y1, y0, x1)
    # vb, vbl, vbr: v / 10^k and the ends of R over 10^k, times 4, rounded to odd
    s = vb >> U2
    t = s + U1
    # s or t: the closer one to v (the even one on a tie) unless only one of them is in R; but a
    # multiple of 10^(k+1) in R (at most one is) is shorter.  Written as selections, not branches.
    mid = (s << U2) + U2
    f = s + np.uint64(vb > mid) + np.uint64(vb == mid) * (s & U1)  # t if closer, or tied and s odd
    if vbl + out > (s << U2):
        f = t
    if (t << U2) + out > vbr:
        f = s
    sp10 = U10 * (s // U10)
    tp10 = sp10 + U10
    if (tp10 << U2) + out <= vbr:
        f = tp10
    if vbl + out <= (sp10 << U2):
        f = sp10
    return f, k


@njit(inline="always")
def _to_decimal_exact(i, c):
    """:func:`_to_decimal` for a normal double ``c 2^q`` that is not a power of two (c > 2^52), with
    q = Q_EXACT_MIN + i <= 0: the same choice, made with exact integers (one 128-bit product).

    With ``m = -k``, ``P = v / 10^k = c 5^m / 2^z`` exactly (the tables): ``N = c 5^m`` (< 2^116) as a
    128-bit product, ``s = floor(P) = N >> z``, ``F = N mod 2^z`` the fraction of P in units of 2^-z,
    ``U = 2^z`` one unit of P, and R's half width ``2^(q-1) / 10^k`` is ``5^m / 2`` of those units.  A
    number ``s + d`` (d an integer) is in R when ``2 |d U - F| <= 5^m`` (``<`` for an odd c).  Every
    quantity compared is below 2^64 (U <= 2^59, 5^m < 10 U, |d| <= 10)."""
    p5 = P5_EXACT[_u(i)]
    z = np.uint64(Z_EXACT[_u(i)])
    hi, lo = _mul128(c, p5)
    s = ((hi << U1) << (U63 - z)) | (lo >> z)
    one = U1 << z
    fr = lo & (one - U1)
    lim = p5 - (c & U1)  # x in R: 2 |distance| <= lim
    fr2 = fr << U1
    f = s + np.uint64(fr2 > one) + np.uint64(fr2 == one) * (s & U1)  # the closer, the even on a tie
    if fr2 > lim:  # s not in R
        f = s + U1
    if (one - fr) << U1 > lim:  # s + 1 not in R
        f = s
    r = s - U10 * (s // U10)
    sp10 = s - r
    if ((U10 - r) * one - fr) << U1 <= lim:  # the multiple of ten above s in R
        f = sp10 + U10
    if (r * one + fr) << U1 <= lim:  # the one at or below s
        f = sp10
    return f, -M_EXACT[_u(i)]


@njit(inline="always")
def _put_8digits(buf, j, x):
    """The 8 decimal digits of ``x`` (uint64 < 10^8, leading zeros written) into ``buf[j:j+8]``; returns
    the last two as a number."""
    a = x // U1E4
    b = x - a * U1E4
    a1 = a // U100
    a0 = a - a1 * U100
    b1 = b // U100
    b0 = b - b1 * U100
    buf[_u(j)] = DIGIT_PAIRS[U2 * a1]
    buf[_u(j + 1)] = DIGIT_PAIRS[U2 * a1 + U1]
    buf[_u(j + 2)] = DIGIT_PAIRS[U2 * a0]
    buf[_u(j + 3)] = DIGIT_PAIRS[U2 * a0 + U1]
    buf[_u(j + 4)] = DIGIT_PAIRS[U2 * b1]
    buf[_u(j + 5)] = DIGIT_PAIRS[U2 * b1 + U1]
    buf[_u(j + 6)] = DIGIT_PAIRS[U2 * b0]
    buf[_u(j + 7)] = DIGIT_PAIRS[U2 * b0 + U1]
    return b0


@njit(inline="always")
def _put_decimal(buf, p, f, e):
    """``f 10^e`` (uint64 f > 0) as repr writes it, from ``buf[p]``; returns the position after it."""
    while f < U1E15:  # subnormals only: make it 16 digits (the added zeros are trailing zeros)
        f = f * U10
        e -= 1
    n = 16 + np.int64(f >= U1E16)  # f < 10^17 always
    decpt = n + e  # v = 0.d1 d2 ... dn 10^decpt
    fixed = -4 < decpt <= 16
    # all 17 characters of f (a leading zero for 16 digits) are written, ending at d: the digits
    # start one place right of p, or after the "0." and the zeros of 0.000ddd
    d = p + 1 + n
    if fixed and decpt <= 0:
        d += 1 - decpt
    upper = f // U1E8
    top = upper // U1E8
    buf[_u(d - 17)] = _ZERO + top
    _put_8digits(buf, d - 16, upper - top * U1E8)
    last = _put_8digits(buf, d - 8, f - upper * U1E8)
    tz = TZ2[last]
    d -= tz
    if tz == 2:  # more trailing zeros (d1, the first digit, is not a zero)
        while buf[_u(d - 1)] == _ZERO:
            d -= 1
    if not fixed:  # d1.d2...dn e+XX (a single digit: no point)
        buf[_u(p)] = buf[_u(p + 1)]
        buf[_u(p + 1)] = _DOT
        d -= np.int64(d == p + 2)
        buf[_u(d)] = _E
        x = decpt - 1
        neg = np.int64(x < 0)
        buf[_u(d + 1)] = _PLUS + (_MINUS - _PLUS) * neg
        x = x - 2 * neg * x
        h = x // 100  # the hundreds (written, then overwritten if zero)
        x -= 100 * h
        buf[_u(d + 2)] = _ZERO + h
        d += 2 + np.int64(h > 0)
        buf[_u(d)] = DIGIT_PAIRS[_u(2 * x)]
        buf[_u(d + 1)] = DIGIT_PAIRS[_u(2 * x + 1)]
        return d + 2
    if decpt <= 0:  # 0.000ddd
        buf[_u(p)] = _ZERO
        buf[_u(p + 1)] = _DOT
        for j in range(3):
            c = buf[_u(p + 2 + j)]
            buf[_u(p + 2 + j)] = _ZERO if j < -decpt else c
        return d
    # ddd.ddd or ddd000.0: the integer part one place to the left (the zeros of ddd000 are there,
    # as at least 16 digits were written), then the point, and a zero after it if nothing else
    for j in range(p, p + decpt):
        buf[_u(j)] = buf[_u(j + 1)]
    buf[_u(p + decpt)] = _DOT
    e0 = p + decpt + 1
    c = buf[_u(e0)]
    buf[_u(e0)] = _ZERO if d <= e0 else c
    return max(d, e0 + 1)


@njit(inline="always")
def _put_value(buf, p, x):
    """The double with bit pattern ``x`` (uint64) as repr writes it; returns the position after it."""
    be = np.int64((x >> U52) & EXP_MASK)
    t = x & T_MASK
    if be == 0x7FF:
        if t != U0:  # nan
            buf[_u(p)] = 110
            buf[_u(p + 1)] = 97
            buf[_u(p + 2)] = 110
            return p + 3
        buf[_u(p)] = _MINUS
        p += np.int64(x >> U63)
        buf[_u(p)] = 105  # inf
        buf[_u(p + 1)] = 110
        buf[_u(p + 2)] = 102
        return p + 3
    buf[_u(p)] = _MINUS  # kept for a negative number, overwritten otherwise
    p += np.int64(x >> U63)
    if be == 0:
        if t == U0:
            buf[_u(p)] = _ZERO
            buf[_u(p + 1)] = _DOT
            buf[_u(p + 2)] = _ZERO
            return p + 3
        f, e = _to_decimal(Q_MIN, t)
    else:
        f, e = _to_decimal(be - 1075, t | C_MIN)
    return _put_decimal(buf, p, f, e)


# ---------------------------------------------------------------------------------------------
# the word path: the digits as ASCII in uint64 words, written with 8-byte stores at any byte offset
# (W[q] writes out[q:q+8]: a view of out with a stride of one byte)
# ---------------------------------------------------------------------------------------------
@njit(inline="always")
def _digits8(x):
    """The 8 decimal digits of ``x`` (uint64 < 10^8, leading zeros kept) as byte values 0..9 in a
    uint64, the first (most significant) digit in the lowest byte.

    Lane arithmetic in one register: ``x`` split into two 4-digit numbers (32-bit lanes), each into
    two 2-digit ones (16-bit lanes), each into two digits (bytes).  ``(x * 109951163) >> 40`` is
    ``x // 10^4`` for every ``x < 10^8``, ``(v * 5243) >> 19`` is
    ``v // 100`` for every ``v < 10^4`` and ``(v * 103) >> 10`` is ``v // 10`` for every ``v < 100``
    (both checked exhaustively by the tests); the products stay inside their lanes (``< 2^26`` in 32
    bits, ``< 2^14`` in 16), and the one shift of the whole word moves each lane's quotient to the
    bottom of its lane, the bits it brings down from the lane above being masked off."""
    hi = (x * R1E4) >> U40  # x // 10^4
    y = hi | ((x - hi * U1E4) << U32)
    q = ((y * U5243) >> U19) & LANES_7F
    y = q | ((y - q * U100) << U16)
    q = ((y * U103) >> U10) & LANES_0F
    return q | ((y - q * U10) << U8)


@njit(inline="always")
def _nbytes(x):
    """The number of bytes of ``x`` (uint64 > 0) up to its highest nonzero one (1..8)."""
    c = np.uint64(x >> U32 == U0)
    n = np.int64(8) - 4 * np.int64(c)
    x = x << (U32 * c)
    c = np.uint64(x >> np.uint64(48) == U0)
    n -= 2 * np.int64(c)
    x = x << (U16 * c)
    return n - np.int64(x >> U56 == U0)


@njit(inline="always")
def _put_decimal_w(W, buf, p, f, e):
    """:func:`_put_decimal` with word stores (``W`` the byte-strided uint64 view of ``buf``); writes
    nothing beyond ``buf[p + 29]``.  Returns the position after the text.

    The 17 digits ``S = d0 ... d16`` of ``f`` (scaled to 17 digits) are three words, ``L0 = S[0:8]``,
    ``L1 = S[8:16]``, ``L2 = S[16]``.  Every format is the digits ``S[0:dp]`` (stored unshifted from
    ``base``), then the digits ``S[dp:]`` one place to the right (two words cut from ``L0 L1 L2`` by
    shifts, stored over the first ones), the point at ``p + dp``: ``dp`` is the point position for
    ``123.45``, 1 for ``1.2345e-05``; ``0.00012345`` puts the prefix ``0.000`` first, then ``S`` from
    ``base = p + 2 - decpt``, and its second part unshifted.  The exponent word follows (for the
    positional formats it lands past the end).  Stores past the end of the text are overwritten by
    the next value's (or cut off); none reaches ``buf[p + 31]`` (p after the sign)."""
    while f < U1E15:  # subnormals only: make it 16 digits (the added zeros are trailing zeros)
        f = f * U10
        e -= 1
    # the choices below are arithmetic on 0/1 flags, not branches (numba's ``x if c else y``, ``and``
    # and chained comparisons are branches, which the format of random numbers mispredicts)
    short = np.int64(f < U1E16)  # f < 10^17 always: make it 17 digits
    f = f * np.uint64(1 + 9 * short)
    decpt = e + 17 - short  # v = 0.d0 d1 ... d16 10^decpt
    hi = f // U1E9  # d0 .. d7, 10^7 <= hi < 10^8 (hi and m8 side by side: a shorter chain)
    m8 = f // U1E8
    d8 = m8 - hi * U10
    lo = f - m8 * U1E8  # d9 .. d16
    a = _digits8(hi)
    b = _digits8(lo)
    # the significant digits (d0 is not zero): up to the last nonzero byte of b, or d8, or in a
    nb = _nbytes(b if b != U0 else a)
    nd = 9 + nb if b != U0 else (9 if d8 != U0 else nb)
    l0 = a + ZEROS8
    b = b + ZEROS8
    l1 = (d8 + np.uint64(_ZERO)) | (b << U8)
    l2 = b >> U56
    fplus = np.int64(decpt > 0) & np.int64(decpt <= 16)
    f0 = np.int64(decpt > -4) & np.int64(decpt <= 0)
    fixed = fplus | f0
    dp = 1 + fplus * (decpt - 1)
    j0 = min(dp, 15)  # the second part starts at S[j0] (stored at p + j0 + 1) and S[j1] (p + j1 + 1)
    j1 = min(dp + 8, 15)
    s0 = U8 * np.uint64(j0 & 7)
    x0 = l1 if j0 >= 8 else l0
    x1 = l2 if j0 >= 8 else l1
    w0 = (x0 >> s0) | ((x1 << U1) << (U63 - s0))  # S[j0:j0+8]
    s1 = U8 * np.uint64(j1 - 8)
    w1 = (l1 >> s1) | (l2 << (U64 - s1))  # S[j1:j1+8], 8 <= s1 <= 56
    base = p + f0 * (2 - decpt)
    sh = 1 - f0
    W[_u(p)] = PREFIX0
    W[_u(base)] = l0
    W[_u(base + 8)] = l1
    W[_u(base + j1 + sh)] = w1
    W[_u(base + j0 + sh)] = w0
    buf[_u(p + dp)] = _DOT
    # the end, and the exponent written after d0.d1...dn (a single digit: no point) or, for the
    # positional formats, past their end
    xw = EXP_WORDS[_u(decpt + 323)]
    end = base + nd + fplus * (p + max(nd, decpt + 1) + 1 - base - nd)
    d = p + nd + 1 - np.int64(nd == 1)
    d += fixed * (end - d)
    W[_u(d)] = xw
    return d + (1 - fixed) * np.int64(xw >> U56)


@njit
def _put_value_call(buf, p, x):
    """:func:`_put_value` as a call (for the few values at the ends of the blocks)."""
    return _put_value(buf, p, x)


@njit(inline="always")
def _decimal_of(x):
    """The double with bit pattern ``x`` as ``(f, e, kind)``: kind 0 a finite nonzero one, ``|v| = f 10^e``
    (:func:`_to_decimal_exact` where it applies, else :func:`_to_decimal`); 1 a zero, 2 an infinity,
    3 a NaN (f, e then meaningless)."""
    be = np.int64((x >> U52) & EXP_MASK)
    t = x & T_MASK
    if np.uint64(be - BE_EXACT_MIN) <= np.uint64(BE_EXACT_MAX - BE_EXACT_MIN) and t != U0:
        f, e = _to_decimal_exact(be - BE_EXACT_MIN, t | C_MIN)
        return f, e, 0
    return _decimal_rest(x)


@njit
def _decimal_rest(x):
    """:func:`_decimal_of` outside the exact path: a call, not inlined (rare, and the loop that
    inlines the common case keeps its registers)."""
    be = np.int64((x >> U52) & EXP_MASK)
    t = x & T_MASK
    if be == 0x7FF:
        return U1, 0, 2 + np.int64(t != U0)
    if be == 0:
        if t == U0:
            return U1, 0, 1
        f, e = _to_decimal(Q_MIN, t)
        return f, e, 0
    f, e = _to_decimal(be - 1075, t | C_MIN)
    return f, e, 0


@njit(inline="always")
def _put_number_w(W, buf, p, x, f, e, kind):
    """:func:`_put_value` with :func:`_put_decimal_w`, from ``(f, e, kind)`` of :func:`_decimal_of`;
    writes nothing beyond ``buf[p + REACH - 1]``."""
    if kind == 3:  # nan
        buf[_u(p)] = 110
        buf[_u(p + 1)] = 97
        buf[_u(p + 2)] = 110
        return p + 3
    buf[_u(p)] = _MINUS  # kept for a negative number, overwritten otherwise
    p += np.int64(x >> U63)
    if kind == 0:
        return _put_decimal_w(W, buf, p, f, e)
    if kind == 1:
        buf[_u(p)] = _ZERO
        buf[_u(p + 1)] = _DOT
        buf[_u(p + 2)] = _ZERO
    else:
        buf[_u(p)] = 105  # inf
        buf[_u(p + 1)] = 110
        buf[_u(p + 2)] = 102
    return p + 3


@entry("int64(uint64[:, ::1], uint8[::1], int64, int64[::1])", serial=True)
@njit(parallel=True, nogil=True)  # nogil: a history's writer thread encodes while the run computes
def _encode(bits, out, nblock, ends):
    """The rows of ``bits`` (the doubles' bit patterns, C-contiguous) as CSV lines into ``out``; returns
    their length.

    The rows are cut into ``nblock`` equal blocks, formatted in parallel, block ``b`` packed from
    ``r0 cap`` on (its first row times ``cap``, the most a line can take) to ``ends[b]``; then each
    block is moved down to follow the one before.  A value is written with word stores when the
    ``REACH`` bytes from its start lie inside its block (and inside the whole 8-byte words of
    ``out``), else byte by byte (writing nothing past its ``SLOT``)."""
    rows = bits.shape[0]
    ncol = bits.shape[1]
    cap = out.size // rows
    n8 = out.size // 8 * 8
    flat = bits.reshape(rows * ncol)  # C-contiguous: a view
    for b in prange(nblock):
        # W[q] is out[q:q+8] as a uint64 (made here, from out, so that numba knows they are one array)
        W = _strided(out[:n8].view(np.uint64), (max(n8 - 7, 0),), (1,))
        r0 = b * rows // nblock
        r1 = (b + 1) * rows // nblock
        p = r0 * cap
        lim = min(r1 * cap, n8) - REACH  # the last start of a value for the word path
        if ncol == 0:
            for _r in range(r0, r1):
                out[_u(p)] = _NL
                p += 1
        # the values in row order; the decimal of the next one is worked out before this one is
        # written (the two are independent, so the processor overlaps them)
        k1 = r1 * ncol
        nf, ne, nkind = U1, 0, 1
        if r0 * ncol < k1:
            nf, ne, nkind = _decimal_of(flat[_u(r0 * ncol)])
        j = 0
        for k in range(r0 * ncol, k1):
            x = flat[_u(k)]
            f, e, kind = nf, ne, nkind
            nf, ne, nkind = _decimal_of(flat[_u(min(k + 1, k1 - 1))])
            if _LITTLE and p <= lim:
                p = _put_number_w(W, out, p, x, f, e, kind)
            else:  # the block's last bytes (or a big-endian machine): byte by byte
                p = _put_value_call(out, p, x)
            j += 1
            last = j == ncol  # the separator: "\n" after the row's last value, else ","
            out[_u(p)] = _COMMA + (_NL - _COMMA) * np.int64(last)
            j *= 1 - np.int64(last)
            p += 1
        ends[b] = p
    n = ends[0]
    for b in range(1, nblock):
        start = b * rows // nblock * cap
        for j in range(ends[b] - start):  # forwards: the target is never after the source
            out[_u(n + j)] = out[_u(start + j)]
        n += ends[b] - start
    return n


# ---------------------------------------------------------------------------------------------
# the Python entry point
# ---------------------------------------------------------------------------------------------
def encode_block(values, out=None) -> np.ndarray:
    """The CSV text of a 2-D array (rows x columns), as a 1-D ``uint8`` array of ASCII bytes: each value
    as ``repr(float(v))`` writes it, ``,`` between values, ``\\n`` after every row (the last too), no
    header.  Write it to a binary file as it is (``f.write(text)``) or take ``text.tobytes()``.

    ``values`` is anything NumPy converts to a 2-D array of real numbers (bool, integer or float; it
    is converted to C-contiguous float64, so a float32 0.1 is written as the double it equals,
    ``0.10000000149011612``).  No rows give an empty array, a row of no columns ``"\\n"``.
    ``float()`` of every field gives back the double bit for bit (a NaN as a NaN).

    An array rather than ``bytes``: the text is formatted into a buffer of 25 bytes per value (the
    most it can take), which is then cut to the text's length in place; ``bytes`` would cost one more
    copy into memory the operating system hands out in small pages, a third of the formatting time.
    ``out``: a ``uint8`` buffer to format into when it is large enough (25 bytes per value); the text
    is then a view of its start, and fresh memory is not touched again block after block.
    """
    a = np.asarray(values)
    if a.ndim != 2:
        raise ValueError(f"encode_block takes a 2-D array (rows x columns), not a {a.ndim}-D one of shape {a.shape}")
    if a.dtype.kind not in "biuf":
        raise ValueError(f"encode_block takes an array of real numbers, not one of dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    rows, cols = a.shape
    if rows == 0:
        return np.empty(0, np.uint8)
    size = rows * max(cols * SLOT, 1)
    reuse = out is not None and out.dtype == np.uint8 and out.ndim == 1 and out.size >= size
    buf = out[:size] if reuse else np.empty(size, np.uint8)
    nblock = min(rows, 1 if _numba is None or DISABLED else _numba.get_num_threads())
    with np.errstate(over="ignore"):  # the uncompiled core wraps modulo 2^64 like the compiled one
        n = _encode(a.view(np.uint64), buf, nblock, np.empty(nblock, np.int64))
    if reuse:
        return buf[:n]
    buf.resize(n, refcheck=False)  # no view of it exists; gives the unused tail back
    return buf
