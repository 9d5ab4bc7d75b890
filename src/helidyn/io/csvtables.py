"""The tables and constants of :mod:`helidyn.io.csvtext`, computed exactly when imported.

Python's exact integers build every table (nothing pasted in): for each binade ``q`` of the doubles
the decimal exponent ``k = floor(log10(2^q))`` (and that of the narrower interval at a power of
two), the shift ``h`` and the 126-bit ``g`` of the general path (Schubfach); for the binades of the
exact path ``m = -k``, ``5^m`` and ``z``; the exponent words of ``d.ddde+XX``; and the unsigned
constants the compiled code uses (numba types a bare integer literal as int64, and uint64 op int64
is not uint64).  Part of the compiled core (``helidyn._jit.CORE``): the compiled functions bake
these values in.
"""

from __future__ import annotations

import os

import numpy as np

P = 53  # significand bits of a double, the hidden one included
Q_MIN = -1074  # exponent of the subnormals (and of the smallest normal binade)
Q_MAX = 2046 - 1075  # exponent of the largest binade
C_MIN_INT = 1 << (P - 1)


def _floor_log10(num: int, den: int) -> int:
    """The largest integer k with 10^k <= num / den (num, den > 0), exactly."""
    k = (num.bit_length() - den.bit_length()) * 3 // 10 - 2  # below the answer

    def le(j):  # 10^j <= num / den
        return 10**j * den <= num if j >= 0 else den <= num * 10 ** (-j)

    while not le(k):
        k -= 1
    while le(k + 1):
        k += 1
    return k


def _pow2(q: int) -> tuple[int, int]:
    """2^q as a fraction (num, den)."""
    return (1 << q, 1) if q >= 0 else (1, 1 << -q)


def _build_tables():
    qs = range(Q_MIN, Q_MAX + 1)
    k_reg = [_floor_log10(*_pow2(q)) for q in qs]  # floor(log10(2^q)): width of R is 2^q
    k_irr = []  # floor(log10(3/4 2^q)): width of R is 3/4 2^q at a power of two
    for q in qs:
        num, den = _pow2(q)
        k_irr.append(_floor_log10(3 * num, 4 * den))
    k_min, k_max = min(k_reg + k_irr), max(k_reg + k_irr)
    g1, g0, r_of_k = [], [], []
    for k in range(k_min, k_max + 1):
        # 10^-k = beta 2^r with 2^125 <= beta < 2^126, g = floor(beta) + 1
        if k <= 0:
            m = 10 ** (-k)
            r = m.bit_length() - 126
            fl = m >> r if r >= 0 else m << -r
        else:
            m = 10**k
            r = -(125 + m.bit_length())
            fl = (1 << -r) // m
        assert 1 << 125 <= fl < 1 << 126
        g = fl + 1
        g1.append(g >> 63)
        g0.append(g & ((1 << 63) - 1))
        r_of_k.append(r)
    # h = q + floor(log2(10^-k)) + 2, and floor(log2(10^-k)) = r + 125
    h_reg = [q + r_of_k[k - k_min] + 127 for q, k in zip(qs, k_reg, strict=True)]
    h_irr = [q + r_of_k[k - k_min] + 127 for q, k in zip(qs, k_irr, strict=True)]
    # the shifted significands (4c + 2 < 2^55) stay below 2^63, as the product needs
    assert min(h_reg + h_irr) >= 1 and max(h_reg + h_irr) <= 63 - (P + 2)
    i64 = np.int64
    return (
        k_min,
        np.array(k_reg, i64),
        np.array(h_reg, i64),
        np.array(k_irr, i64),
        np.array(h_irr, i64),
        np.array(g1, np.uint64),
        np.array(g0, np.uint64),
    )


def _tables(name, build):
    """``build()`` (a tuple of integers and arrays), kept in the compiled core's cache directory once
    made: the exact arithmetic takes about 30 ms, more than the rest of a short command's imports,
    and the directory is named after the core's source, this file included (``helidyn._jit.CORE``),
    so a saved table is always this source's.  Without a cache directory (the compiler off) it is
    built every time.  tests/unit/test_csvtext.py checks the saved tables equal fresh ones."""
    from helidyn import _jit

    cache = _jit._cache_dir_now()
    path = os.path.join(cache, f"csvtables-{name}.npz") if cache else None
    if path is not None:
        try:
            with np.load(path) as f:
                return tuple(int(v) if v.ndim == 0 else v for v in (f[f"a{i}"] for i in range(len(f.files))))
        except (OSError, ValueError, KeyError):  # absent, or written by another NumPy: build it
            pass
    out = build()
    if path is not None:
        try:
            os.makedirs(cache, exist_ok=True)
            tmp = f"{path}.{os.getpid()}.tmp.npz"
            np.savez(tmp, **{f"a{i}": np.asarray(v) for i, v in enumerate(out)})
            os.replace(tmp, path)
        except OSError:  # pragma: no cover - a read-only cache: built every time
            pass
    return out


K_MIN, K_REG, H_REG, K_IRR, H_IRR, G1, G0 = _tables("general", _build_tables)


def _build_exact_tables():
    """For the binades q = Q_EXACT_MIN .. 0 (:func:`_to_decimal_exact`): m = -k = -floor(log10(2^q)),
    5^m and z = -(q + m), so that ``c 2^q / 10^k = c 5^m / 2^z``, with 5^m < 2^63 and z <= 59."""
    qs, ms, zs = [], [], []
    q = 0
    while True:
        m = -_floor_log10(*_pow2(q))
        z = -(q + m)
        if z > 59 or 5**m >= 1 << 63:
            break
        # 10^k <= 2^q < 10^(k+1), so 2^z <= 5^m < 10 2^z: one unit of c 2^q / 10^k is 2^z, and the
        # rounding interval's half width 2^(q-1) / 10^k is 5^m / 2 of the units 2^-z
        assert 1 << z <= 5**m < 10 << z
        qs.append(q)
        ms.append(m)
        zs.append(z)
        q -= 1
    qs, ms, zs = qs[::-1], ms[::-1], zs[::-1]
    return qs[0], np.array(ms, np.int64), np.array([5**m for m in ms], np.uint64), np.array(zs, np.int64)


Q_EXACT_MIN, M_EXACT, P5_EXACT, Z_EXACT = _tables("exact", _build_exact_tables)
#: the biased exponents (of the doubles' bit patterns) of the binades :func:`_to_decimal_exact` takes
BE_EXACT_MIN = Q_EXACT_MIN + 1075
BE_EXACT_MAX = 1075
#: "00", "01", ... "99" as 200 ASCII bytes
DIGIT_PAIRS = np.frombuffer("".join(f"{i:02d}" for i in range(100)).encode(), np.uint8).copy()

#: the exponent of ``d.ddde+XX``, x = -324 .. 308 at [x + 324]: "e", the sign, two or three digits, as a
#: word (lowest byte first), its length in the top byte
EXP_WORDS = np.array(
    [
        int.from_bytes(f"e{x:+03d}".encode().ljust(7, b"\0") + bytes([len(f"e{x:+03d}")]), "little")
        for x in range(-324, 309)
    ],
    np.uint64,
)

#: trailing zeros of a two-digit group "00" .. "99" (2: look further)
TZ2 = np.array([2 if i == 0 else (1 if i % 10 == 0 else 0) for i in range(100)], np.int64)

# unsigned constants (numba types a bare integer literal as int64, and uint64 op int64 is not uint64)
U0 = np.uint64(0)
U1 = np.uint64(1)
U2 = np.uint64(2)
U10 = np.uint64(10)
U32 = np.uint64(32)
U52 = np.uint64(52)
U63 = np.uint64(63)
U64 = np.uint64(64)
U100 = np.uint64(100)
U1E4 = np.uint64(10**4)
U1E8 = np.uint64(10**8)
U1E15 = np.uint64(10**15)
U1E16 = np.uint64(10**16)
U8 = np.uint64(8)
U40 = np.uint64(40)
R1E4 = np.uint64(109951163)  # ceil(2^40 / 10^4)
U16 = np.uint64(16)
U19 = np.uint64(19)
U56 = np.uint64(56)
U103 = np.uint64(103)
U5243 = np.uint64(5243)
U1E9 = np.uint64(10**9)
M32 = np.uint64((1 << 32) - 1)
M63 = np.uint64((1 << 63) - 1)
EXP_MASK = np.uint64(0x7FF)
T_MASK = np.uint64((1 << 52) - 1)
C_MIN = np.uint64(C_MIN_INT)

#: masks of the quotients in the two 32-bit and the four 16-bit lanes of :func:`_digits8`
LANES_7F = np.uint64(0x0000007F0000007F)
LANES_0F = np.uint64(0x000F000F000F000F)
#: "0" in every byte, and the word "0.000000" (lowest byte first)
ZEROS8 = np.uint64(0x3030303030303030)
PREFIX0 = np.uint64(int.from_bytes(b"0.000000", "little"))
