"""The numbers did not move: today's code against the golden file recorded before the redesign (issue 17).

``golden.npz`` was written by ``make_golden.py`` from the code before the house was rebuilt.  The same
quantities computed now must agree to round-off: trims and linear models to 1e-11 of each array's scale
(a round-off change in one derivative moves a trim root by about its condition number times 1e-16),
and the 10 s runs and the batch to 1e-10 of each state's range (RK4 of 1000 steps carries round-off
differences through the slowly unstable modes).  Measured after the redesign, on the machine that
recorded the file: trims 3.0e-15, App. I matrices 3.9e-14, full-order matrices 2.5e-14, eigenvalues
4.3e-15, runs 3.4e-14, batch 5.2e-14 (not bit for bit: the rigid-body sums are now evaluated in the
one shared function, and the compiler fuses multiply-adds in a different order).  The margins of about
three orders of magnitude leave room for another processor's rounding.  Bit-identity where the
arithmetic is unchanged is checked by the tests of the compiled and Python paths; this file guards the
physics.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def now():
    spec = importlib.util.spec_from_file_location("make_golden", HERE / "make_golden.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.compute()


@pytest.fixture(scope="module")
def golden():
    with np.load(HERE / "golden.npz") as f:
        return {k: f[k] for k in f.files}


def _tol(key):
    return 1e-10 if key.startswith(("run_", "batch_")) else 1e-11


def test_same_quantities(now, golden):
    assert sorted(now) == sorted(golden)


@pytest.mark.parametrize("group", ["trim", "lin6", "linf", "modes", "run", "batch"])
def test_numbers_agree_to_round_off(now, golden, group):
    keys = [k for k in golden if k.startswith(group + "_")]
    assert keys
    for k in keys:
        a, b = np.asarray(now[k]), golden[k]
        assert a.shape == b.shape, k
        if b.dtype == bool or k.endswith("_done"):
            assert np.array_equal(a, b), k
            continue
        if k.startswith(("run_", "batch_")):
            # per state (last axis): scale by the state's range over the run, at least 1
            flat_a, flat_b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
            scale = np.maximum(np.abs(flat_b).max(axis=0), 1.0)
            err = (np.abs(flat_a - flat_b) / scale).max()
        else:
            scale = max(float(np.abs(b).max()), 1.0)
            err = float(np.abs(a - b).max()) / scale
        assert err <= _tol(k), f"{k}: relative difference {err:.3g} > {_tol(k):g}"
