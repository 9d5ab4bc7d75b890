"""The CSV text encoder (helidyn.io.csvtext): every double as ``repr`` writes it, read back bit for bit.

Each check compares the text of every value with ``repr(float(v))`` (the module claims identical text)
and reads it back with ``float()``, which must give the same 64 bits (a NaN: a NaN).
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from helidyn import _jit
from helidyn.io import csvtext
from helidyn.io.csvtext import encode_block

U64 = np.uint64


def _n(count: int) -> int:
    """``count`` values compiled; uncompiled (HELIDYN_NO_JIT=1, about 0.1 ms a value) a few thousand."""
    return count if not _jit.DISABLED else min(count, 3000)


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def _fields(text: bytes, rows: int, cols: int) -> list[bytes]:
    """The fields of ``text`` in row order, after checking its line and column structure."""
    assert text.endswith(b"\n") and text.count(b"\n") == rows
    fields = text.replace(b"\n", b",").split(b",")[:-1]
    assert len(fields) == rows * cols
    assert text.count(b",") == rows * (cols - 1)
    return fields


def _check(values, cols: int = 1) -> None:
    """``values`` (any shape, as float64) written as a block of ``cols`` columns: repr's text for every
    value, and ``float()`` of every field gives its bits back."""
    x = np.ascontiguousarray(values, dtype=np.float64).ravel()
    x = x[: x.size - x.size % cols]
    rows = x.size // cols
    text = encode_block(x.reshape(rows, cols))
    assert text.dtype == np.uint8 and text.ndim == 1
    fields = _fields(text.tobytes(), rows, cols)
    expected = [repr(v).encode() for v in x.tolist()]
    if fields != expected:
        bad = [(hex(int(b)), e, f) for b, e, f in zip(x.view(U64), expected, fields, strict=True) if e != f]
        pytest.fail(f"{len(bad)} of {x.size} values not written as repr writes them, e.g. {bad[:5]}")
    back = np.array([float(f) for f in fields], dtype=np.float64)
    same = (back.view(U64) == x.view(U64)) | (np.isnan(back) & np.isnan(x))
    assert same.all(), [(float(v), f) for v, f, s in zip(x, fields, same, strict=True) if not s][:5]


def _double(c: int, q: int) -> float:
    """``c 2^q`` as a float (exact for c < 2^53 and a representable result)."""
    return math.ldexp(float(c), q)


def test_random_bit_patterns():
    """A million random 64-bit patterns: every exponent (subnormals, NaN, inf) and both signs."""
    bits = _rng(1).integers(0, 2**64, _n(1_000_000), dtype=U64, endpoint=False)
    _check(bits.view(np.float64), cols=8)


def test_typical_simulation_numbers():
    """Magnitudes 1e-6 .. 1e5, many negative, some exact zeros, a time column of 0.01 s steps."""
    rng = _rng(2)
    cols = 50
    rows = _n(100_000) // cols
    x = rng.uniform(-1, 1, (rows, cols)) * 10.0 ** rng.uniform(-6, 5, (rows, cols))
    x[rng.random((rows, cols)) < 0.05] = 0.0
    x[rng.random((rows, cols)) < 0.01] = -0.0
    x[:, 0] = np.arange(rows) * 0.01
    x[:, 1] = np.round(x[:, 1], 3)
    _check(x, cols=cols)


EDGES = [
    (0.0, "0.0"),
    (-0.0, "-0.0"),
    (math.inf, "inf"),
    (-math.inf, "-inf"),
    (5e-324, "5e-324"),
    (-5e-324, "-5e-324"),
    (1e-323, "1e-323"),
    (1.5e-323, "1.5e-323"),
    (2.225073858507201e-308, "2.225073858507201e-308"),  # the largest subnormal
    (2.2250738585072014e-308, "2.2250738585072014e-308"),  # the smallest normal
    (1.7976931348623157e308, "1.7976931348623157e+308"),
    (-1.7976931348623157e308, "-1.7976931348623157e+308"),
    (0.1, "0.1"),
    (0.3, "0.3"),
    (0.1 + 0.2, "0.30000000000000004"),
    (1.5, "1.5"),
    (-2.5e-7, "-2.5e-07"),
    (100.0, "100.0"),
    (1e-05, "1e-05"),
    (0.0001, "0.0001"),
    (0.00012345, "0.00012345"),
    (1.2345e-05, "1.2345e-05"),
    (123.456, "123.456"),
    (1e15, "1000000000000000.0"),
    (1234567890123456.8, "1234567890123456.8"),
    (1e16, "1e+16"),
    (1.2345678901234567e16, "1.2345678901234568e+16"),
    (1e22, "1e+22"),
    (1e23, "1e+23"),  # exactly halfway between two doubles: the even one reads it
    (9007199254740992.0, "9007199254740992.0"),
    (9007199254740993.0, "9007199254740992.0"),  # 2^53 + 1 reads as 2^53
    (1.2345678901234567e300, "1.2345678901234567e+300"),
    (1e-300, "1e-300"),
    (1e100, "1e+100"),
    (2.0**-1022, "2.2250738585072014e-308"),
    (2.0**1023, "8.98846567431158e+307"),
    (1 / 3, "0.3333333333333333"),
    (-2 / 3, "-0.6666666666666666"),
]


def test_edge_cases_written_as_expected():
    values = [v for v, _ in EDGES]
    text = encode_block(np.array([values])).tobytes()
    assert text == (",".join(t for _, t in EDGES) + "\n").encode()
    _check(np.array(values), cols=len(values))


def test_nan_of_any_sign_and_payload_is_nan():
    nans = np.array([0x7FF8000000000000, 0xFFF8000000000000, 0x7FF0000000000001, 0xFFFFFFFFFFFFFFFF], U64)
    assert encode_block(nans.view(np.float64)[None, :]).tobytes() == b"nan,nan,nan,nan\n"
    _check(nans.view(np.float64))


def test_powers_of_ten_and_their_neighbours():
    """Every power of ten 1e-323 .. 1e308 (both signs), and the doubles 1 and 2 steps below and above."""
    p = np.array([float(f"1e{k}") for k in range(-323, 309)])
    x = [p]
    for toward in (np.inf, 0.0):
        y = p
        for _ in range(2):
            y = np.nextafter(y, toward)
            x.append(y)
    x = np.concatenate(x)
    _check(np.concatenate([x, -x]), cols=4)


def test_powers_of_two_and_their_neighbours():
    """At a power of two the neighbour below is half as far (the irregular rounding interval)."""
    p = np.ldexp(1.0, np.arange(-1074, 1024))
    x = np.concatenate([p, np.nextafter(p, np.inf), np.nextafter(p, 0.0)])
    _check(x[np.isfinite(x)], cols=3)


def test_integers():
    """Small integers, random ones up to 2^53, 2^53 and its neighbours, the switch to e+16."""
    rng = _rng(3)
    small = np.arange(-1000, _n(20_000), dtype=np.float64)
    big = rng.integers(0, 2**53, _n(50_000), endpoint=True).astype(np.float64)
    near = np.array([2.0**53 + d for d in range(-20, 21)] + [10.0**15 + d for d in range(-5, 6)])
    near = np.concatenate([near, np.array([10.0**16 + d for d in range(-10, 11, 2)]), np.ldexp(1.0, np.arange(54, 64))])
    _check(np.concatenate([small, big, -big, near]), cols=5)


def test_subnormals():
    """The smallest subnormals one by one, the largest, and random ones."""
    count = _n(20_000)
    t = np.concatenate(
        [
            np.arange(1, count, dtype=U64),
            np.arange(2**52 - count, 2**52, dtype=U64),
            _rng(4).integers(1, 2**52, count, dtype=U64),
        ]
    )
    x = t.view(np.float64)
    _check(np.concatenate([x, -x]), cols=2)


def _le(k: int, q: int) -> bool:
    """10^k <= 2^q, exactly, for any signs."""
    num = (10**k if k >= 0 else 1) * (2**-q if q < 0 else 1)
    den = (10**-k if k < 0 else 1) * (2**q if q >= 0 else 1)
    return num <= den


def _floor_log10_pow2(q: int) -> int:
    """floor(log10(2^q)), exactly."""
    k = math.floor(q * math.log10(2)) - 2
    while _le(k + 1, q):
        k += 1
    return k


def test_exact_ties_between_two_shortest_candidates():
    """Doubles exactly halfway between two decimals of their shortest length (v / 10^k = s + 1/2,
    possible for exponents q = -2 .. -76): the even last digit, as repr writes it."""
    rng = _rng(5)
    x = []
    for q in range(-80, -1):
        z = _floor_log10_pow2(q) - q - 1  # v 10^-k = c 2^(q-k) 5^-k has a half when c has z trailing zero bits
        if 0 <= z <= 51:
            odd = rng.integers(2 ** (52 - z - 1), 2 ** (53 - z - 1), 40) * 2 + 1
            x += [_double(int(o) << z, q) for o in odd if 2**52 <= int(o) << z < 2**53]
    assert len(x) > 1000
    _check(np.array(x))


def test_decimals_exactly_halfway_between_two_doubles():
    """d 10^k exactly halfway between two doubles (as 1e23 is): the even one reads as d 10^k, so the
    shortest text of that one is d 10^k; the other one's is longer."""
    lows, highs = [], []
    for k in range(0, 30):
        for d in range(1, 1000):
            n = d * 10**k
            e = n.bit_length() - 53
            if e > 0 and n - (n >> e << e) == 1 << (e - 1):
                lows.append(float(n >> e << e))
                highs.append(float((n >> e << e) + (1 << e)))
    assert 1e23 in lows + highs and len(lows) > 50
    _check(np.array(lows + highs))


def test_block_structure_and_numpy_reads_it_back():
    rng = _rng(6)
    rows, cols = 257, 13
    x = rng.standard_normal((rows, cols)) * 10.0 ** rng.integers(-30, 30, (rows, cols))
    x[0, :4] = [np.nan, np.inf, -np.inf, -0.0]
    text = encode_block(x).tobytes()
    lines = text.decode("ascii").split("\n")
    assert lines[-1] == "" and len(lines) == rows + 1
    assert all(len(line.split(",")) == cols for line in lines[:-1])
    back = np.loadtxt(io.StringIO(text.decode()), delimiter=",")
    assert back.shape == (rows, cols)
    assert ((back.view(U64) == x.view(U64)) | (np.isnan(back) & np.isnan(x))).all()
    assert text == "".join(",".join(repr(float(v)) for v in row) + "\n" for row in x).encode()


def test_pandas_reads_it_back():
    pd = pytest.importorskip("pandas")
    x = _rng(7).standard_normal((50, 6)) * 1e-5
    x[3, :3] = [np.nan, np.inf, -np.inf]
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    back = pd.read_csv(io.BytesIO(encode_block(x).tobytes()), header=None, **exact).to_numpy()
    assert ((back.view(U64) == x.view(U64)) | (np.isnan(back) & np.isnan(x))).all()


def test_any_2d_layout_and_real_dtype():
    x = _rng(8).standard_normal((40, 30))
    want = encode_block(x).tobytes()
    assert encode_block(np.asfortranarray(x)).tobytes() == want
    assert encode_block(x.T.copy().T).tobytes() == want
    assert encode_block(x[::2, 1::3]).tobytes() == encode_block(x[::2, 1::3].copy()).tobytes()
    assert encode_block(x.tolist()).tobytes() == want
    assert encode_block(np.array([[1, -2], [3, 4]], np.int32)).tobytes() == b"1.0,-2.0\n3.0,4.0\n"
    assert encode_block(np.array([[True, False]])).tobytes() == b"1.0,0.0\n"
    assert encode_block(np.array([[0.1]], np.float32)).tobytes() == b"0.10000000149011612\n"


def test_empty_and_degenerate_shapes():
    assert encode_block(np.zeros((0, 5))).size == 0
    assert encode_block(np.zeros((3, 0))).tobytes() == b"\n\n\n"
    assert encode_block(np.array([[-0.0]])).tobytes() == b"-0.0\n"
    text = encode_block(np.zeros((4, 3)))
    assert text.flags.owndata and text.tobytes() == b"0.0,0.0,0.0\n" * 4


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((2, 2, 2)), np.float64(1.0), [1.0, 2.0]])
def test_not_two_dimensional_is_refused(bad):
    with pytest.raises(ValueError, match="2-D array"):
        encode_block(bad)


@pytest.mark.parametrize("bad", [np.zeros((2, 2), complex), np.array([["1.0"]]), np.array([[None]])])
def test_not_real_numbers_is_refused(bad):
    with pytest.raises(ValueError, match="real numbers"):
        encode_block(bad)


@pytest.mark.parametrize("nblock", [1, 2, 3, 7, 50])
def test_blocks_are_joined_in_order(nblock):
    """The rows cut into any number of blocks (one per thread in encode_block) give the same text."""
    x = _rng(9).standard_normal((50, 7)) * 1e3
    out = np.empty(x.size * csvtext.SLOT, np.uint8)
    ends = np.empty(nblock, np.int64)
    with np.errstate(over="ignore"):
        n = csvtext._encode(x.view(U64), out, nblock, ends)
    assert out[:n].tobytes() == "".join(",".join(repr(float(v)) for v in row) + "\n" for row in x).encode()


def test_tables_match_their_definitions():
    """10^k <= 2^q < 10^(k+1) for the table's k; its g has 126 bits."""
    for q in (-1074, -1000, -77, -2, -1, 0, 1, 3, 4, 100, 971):
        k = csvtext.K_REG[q - csvtext.Q_MIN]
        assert _le(int(k), q) and not _le(int(k) + 1, q)
        assert k == _floor_log10_pow2(q)
        g = (int(csvtext.G1[k - csvtext.K_MIN]) << 63) + int(csvtext.G0[k - csvtext.K_MIN])
        assert 2**125 < g <= 2**126


def test_digit_lanes():
    """csvtext._digits8's divisions, exhaustively: (x * 109951163) >> 40 is x // 10^4 for every x < 10^8,
    (v * 5243) >> 19 is v // 100 for every v < 10^4,
    (v * 103) >> 10 is v // 10 for every v < 100; and its digits of edge and random numbers."""
    for start in range(0, 10**8, 10**7):  # (x * 109951163) >> 40 is x // 10^4 for every x < 10^8
        x = np.arange(start, start + 10**7, dtype=U64)
        assert ((x * U64(109951163)) >> U64(40) == x // U64(10**4)).all()
    v = np.arange(10**4, dtype=U64)
    assert ((v * U64(5243)) >> U64(19) == v // U64(100)).all()
    v = np.arange(100, dtype=U64)
    assert ((v * U64(103)) >> U64(10) == v // U64(10)).all()
    digits8 = _jit.python(csvtext._digits8)
    xs = [0, 1, 9, 10, 99, 100, 9999, 10**4, 10**7, 12345678, 90000009, 10**8 - 1]
    xs += _rng(10).integers(0, 10**8, _n(2000)).tolist()
    for x in xs:
        w = int(digits8(U64(x)))
        assert w.to_bytes(8, "little") == bytes(int(ch) for ch in f"{x:08d}"), x


def test_every_binade_of_the_exact_path():
    """The binades csvtext._to_decimal_exact takes (2^-85 .. 2^0 times the significand, not the powers
    of two) and the ones around them: random significands, the smallest and largest ones."""
    rng = _rng(11)
    qs = np.arange(csvtext.Q_EXACT_MIN - 3, 4)
    per = max(2, _n(400_000) // qs.size)
    c = rng.integers(2**52, 2**53, (qs.size, per))
    c[:, :4] = [2**52 + 1, 2**52 + 2, 2**53 - 1, 2**53 - 2]
    x = np.ldexp(c.astype(np.float64), qs[:, None])
    _check(np.concatenate([x.ravel(), -x.ravel()]), cols=8)


@pytest.mark.parametrize("nblock", [1, 3])
def test_a_tight_buffer_ends_each_block_byte_by_byte(nblock):
    """A buffer of only MAX_CHARS + 1 bytes a value (not a whole number of 8-byte words): the values
    too near the end of their block for the word stores are written byte by byte, the text the same."""
    x = -_rng(12).uniform(1, 10, 1000) * 1e-300
    x = x[[len(repr(v)) == csvtext.MAX_CHARS for v in x.tolist()]][:120].reshape(30, 4)  # the longest texts
    out = np.empty(x.size * (csvtext.MAX_CHARS + 1) + 3, np.uint8)
    ends = np.empty(nblock, np.int64)
    with np.errstate(over="ignore"):
        n = csvtext._encode(x.view(U64), out, nblock, ends)
    want = "".join(",".join(repr(float(v)) for v in row) + "\n" for row in x).encode()
    assert n == x.size * (csvtext.MAX_CHARS + 1) and out[:n].tobytes() == want


def test_the_saved_tables_are_the_ones_the_exact_arithmetic_builds():
    """csvtables keeps its tables in the core's cache directory; what is loaded equals a fresh build."""
    import os

    from helidyn import _jit
    from helidyn.io import csvtables

    for name, build in (("general", csvtables._build_tables), ("exact", csvtables._build_exact_tables)):
        csvtables._tables(name, build)  # saved (by the import already, or now)
        if _jit._cache_dir_now() is not None:
            assert os.path.exists(os.path.join(_jit._cache_dir_now(), f"csvtables-{name}.npz"))
        loaded, fresh = csvtables._tables(name, build), build()  # the second from the file
        assert len(loaded) == len(fresh)
        for a, b in zip(loaded, fresh, strict=True):
            if isinstance(b, int):
                assert type(a) is int and a == b
            else:
                assert a.dtype == b.dtype and np.array_equal(a, b)
