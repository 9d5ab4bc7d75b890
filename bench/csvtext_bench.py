#!/usr/bin/env python3
"""CSV text speed: :func:`helidyn.io.csvtext.encode_block` against the ``repr`` path it replaces.

A benchmark, not a test: nothing here fails.  Run with ``.venv/bin/python bench/csvtext_bench.py``
(``--rows``, ``--cols``, ``--repeat``, ``--threads``, ``--repr-all``).  The block looks like a
simulation history: magnitudes 1e-6 .. 1e5, 40 % negative, 5 % exact zeros, a time column of
0.01 s steps.  The repetitions of the encoder, of the encoder followed by ``tobytes()``, and of the
``repr`` path (``",".join(repr(float(v)) for v in row)`` per row, on the first 1/50 of the block as
it is some twenty times slower, or on all of it with ``--repr-all``) are interleaved, so a change in
the machine's load hits all of them alike; each is reported as the median and the best repetition,
in values per second.  The load average is printed: other jobs on the machine slow every number.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))

from helidyn.io.csvtext import encode_block  # noqa: E402


def typical_block(rows: int, cols: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = np.where(rng.random((rows, cols)) < 0.4, -1.0, 1.0)
    x *= 10.0 ** rng.uniform(-6, 5, (rows, cols)) * rng.uniform(0.1, 1.0, (rows, cols))
    x[rng.random((rows, cols)) < 0.05] = 0.0
    x[:, 0] = np.arange(rows) * 0.01
    return x


def repr_path(x: np.ndarray) -> bytes:
    return "".join(",".join(repr(float(v)) for v in row) + "\n" for row in x).encode()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=20_000)
    ap.add_argument("--cols", type=int, default=132)
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--threads", type=int, default=0, help="numba threads (0: numba's default)")
    ap.add_argument("--repr-all", action="store_true", help="time the repr path on the whole block, not 1/50 of it")
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    load0 = os.getloadavg()[0]
    x = typical_block(args.rows, args.cols)
    part = x if args.repr_all else x[: max(1, args.rows // 50)]
    t0 = time.perf_counter()
    first = encode_block(x[:2])
    first_call = time.perf_counter() - t0
    assert encode_block(part).tobytes() == repr_path(part), "the encoder's text differs from repr's"
    times = {"encode_block": [], "encode_block + tobytes": [], "repr path": []}
    size = 0
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        text = encode_block(x)
        times["encode_block"].append(time.perf_counter() - t0)
        size = text.size
        del text
        t0 = time.perf_counter()
        b = encode_block(x).tobytes()
        times["encode_block + tobytes"].append(time.perf_counter() - t0)
        del b
        t0 = time.perf_counter()
        repr_path(part)
        times["repr path"].append(time.perf_counter() - t0)
    print(f"block {args.rows} x {args.cols} = {x.size:,} values, {size / x.size:.1f} bytes a value")
    print(f"first call (loading the compiled code): {first_call:.2f} s ({first.size} bytes)")
    print(f"1-minute load average before / after: {load0:.2f} / {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")
    for name, ts in times.items():
        n = part.size if name == "repr path" else x.size
        rates = n / statistics.median(ts) / 1e6, n / min(ts) / 1e6
        print(f"{name:24s} median {rates[0]:7.2f} M values/s   best {rates[1]:7.2f} M/s")


if __name__ == "__main__":
    main()
