"""Integrators: accuracy on a known ODE and clear failure on divergence."""

import numpy as np
import pytest

from helidyn.integrate.adaptive import adaptive
from helidyn.integrate.rk4 import rk4


def _osc(t, x, u):
    return np.array([x[1], -x[0]])


def test_rk4_fourth_order_convergence():
    errs = []
    for dt in (0.1, 0.05):
        r = rk4(_osc, [1.0, 0.0], 10.0, dt)
        errs.append(abs(r.x[-1, 0] - np.cos(10.0)))
    assert 12 < errs[0] / errs[1] < 20  # 2^4 = 16


def test_adaptive_accuracy():
    r = adaptive(_osc, [1.0, 0.0], 10.0)
    assert r.success and abs(r.x[-1, 0] - np.cos(10.0)) < 1e-7


def _blowup(t, x, u):
    return np.array([x[0] ** 2])


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_divergence_stops_with_message_and_keeps_history(integrator):
    names = ("y",)
    limits = np.array([1e6])
    # y' = y^2, y(0)=1 -> y = 1/(1-t): blows up at t = 1
    if integrator == "rk4":
        r = rk4(_blowup, [1.0], 2.0, 1e-3, names=names, limits=limits)
    else:
        r = adaptive(_blowup, [1.0], 2.0, names=names, limits=limits)
    assert not r.success
    assert "diverged" in r.message and "state y" in r.message and "last good state" in r.message
    assert 0.99 < r.t[-1] <= 1.001
    assert np.all(np.isfinite(r.x)) and np.all(np.abs(r.x) <= 1e6)
    early = r.t < 0.9  # away from the pole the solution is accurate
    assert np.allclose(r.x[early, 0], 1.0 / (1.0 - r.t[early]), rtol=1e-6)


def test_nan_is_reported_with_time_and_state():
    def f(t, x, u):
        return np.array([np.nan if t > 0.5 else 1.0, 0.0])

    r = rk4(f, [0.0, 0.0], 1.0, 0.1, names=("a", "b"))
    assert not r.success and "state a became nan" in r.message
    assert r.t[-1] == pytest.approx(0.5)
    assert r.x.shape[0] == r.u.shape[0] == len(r.t)


def test_bad_arguments():
    with pytest.raises(ValueError, match="dt"):
        rk4(_osc, [1.0, 0.0], 1.0, 0.0)
    with pytest.raises(ValueError, match="initial state"):
        rk4(_osc, [np.inf, 0.0], 1.0, 0.1)


def test_callback_can_stop_and_sees_each_step():
    seen = []
    r = rk4(_osc, [1.0, 0.0], 1.0, 0.1, callback=lambda k, t, x, u: seen.append(k) or k < 5)
    assert seen == [1, 2, 3, 4, 5] and len(r.t) == 6 and "stopped" in r.message
