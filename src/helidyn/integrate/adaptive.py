"""Error-controlled integration (``scipy.integrate.solve_ivp``) over any ``derivatives(t, x, u)``, for analysis.

Stops at the first non-finite or runaway state with a message that says when, which state and the
last good values, and returns the history up to there (never a silently wrong number).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from helidyn.integrate.rk4 import SimResult, _controls, _last_good, check_state


def adaptive(
    derivatives,
    x0,
    t_end,
    u=None,
    t0=0.0,
    names=(),
    limits=None,
    method="RK45",
    rtol=1e-8,
    atol=1e-10,
    max_step=np.inf,
    t_eval=None,
):
    """Error-controlled integration with :func:`scipy.integrate.solve_ivp`.

    Controls ``u`` (constant or ``u(t, x)``) are evaluated at every stage.
    A terminal event stops the run at a non-finite or runaway state.
    """
    x0 = np.array(x0, dtype=float)
    msg = check_state(t0, x0, names, limits)
    if msg:
        raise ValueError("initial state is not valid: " + msg)
    box = {"bad": None, "last": (t0, x0.copy())}

    def f(t, x):
        if not np.all(np.isfinite(x)):
            box["bad"] = check_state(t, x, names, None)
            return np.zeros_like(x)
        box["last"] = (t, x.copy())
        return derivatives(t, x, _controls(u, t, x))

    def runaway(t, x):
        if not np.all(np.isfinite(x)):
            return -1.0
        if limits is None:
            return 1.0
        return float(np.min(limits - np.abs(x)))

    runaway.terminal = True
    runaway.direction = -1
    sol = solve_ivp(
        f, (t0, t_end), x0, method=method, rtol=rtol, atol=atol, max_step=max_step, t_eval=t_eval, events=runaway
    )
    xs = sol.y.T
    ts = sol.t
    ok = sol.status == 0 and box["bad"] is None
    if sol.status == 1 or box["bad"] is not None:
        bad_msg = (
            box["bad"]
            or check_state(sol.t_events[0][0], sol.y_events[0][0], names, limits)
            or "state left the valid range"
        )
        good = np.all(np.isfinite(xs), axis=1)
        if limits is not None:
            good &= np.all(np.abs(xs) <= limits, axis=1)
        ts, xs = ts[good], xs[good]
        tl, xl = box["last"]
        message = f"simulation diverged: {bad_msg}; last good state at t = {tl:.4f} s: {_last_good(names, xl)}"
        ok = False
    elif sol.status != 0:
        message = f"integration failed: {sol.message}"
    else:
        message = "completed"
    us = np.array([_controls(u, t, x) for t, x in zip(ts, xs, strict=False)]) if len(ts) else np.zeros((0, 0))
    return SimResult(ts, xs, us, ok, message, tuple(names), nfev=sol.nfev)
