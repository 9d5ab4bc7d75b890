"""Integrators over one ``derivatives(t, x, u)`` function.

* :func:`rk4` — fixed-step classical Runge-Kutta, for real time and for
  reproducible runs (the same step sequence every time).
* :func:`adaptive` — ``scipy.integrate.solve_ivp`` with error control, for
  analysis.

Both stop at the first non-finite or runaway state with a clear message that
says when, which state, and the last good values, and return the time history
up to there (never a silently wrong number).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp


@dataclass
class SimResult:
    """Time history of a run. ``x[k]`` is the state at ``t[k]``; ``u[k]`` the controls used there."""
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    success: bool
    message: str
    state_names: tuple = ()
    nfev: int = 0
    extra: dict = field(default_factory=dict)


def _name(names, i):
    return names[i] if names and i < len(names) else f"x[{i}]"


def check_state(t, x, names=(), limits=None):
    """Return ``None`` if the state is finite and within ``limits``, else a message."""
    bad = ~np.isfinite(x)
    if bad.any():
        i = int(np.argmax(bad))
        return f"state {_name(names, i)} became {x[i]} at t = {t:.4f} s"
    if limits is not None:
        over = np.abs(x) > limits
        if over.any():
            i = int(np.argmax(over))
            return (f"runaway: state {_name(names, i)} = {x[i]:.6g} exceeds the divergence limit "
                    f"{limits[i]:.6g} at t = {t:.4f} s")
    return None


def _controls(u, t, x):
    if u is None:
        return np.zeros(0)
    if callable(u):
        return np.asarray(u(t, x), dtype=float)
    return np.asarray(u, dtype=float)


def _last_good(names, x):
    return ", ".join(f"{_name(names, i)}={v:.6g}" for i, v in enumerate(x))


def rk4_step(derivatives, t, x, u, dt):
    """One classical Runge-Kutta step of ``dx/dt = derivatives(t, x, u)`` with ``u`` held.

    Returns the state at ``t + dt`` as a new array.  :func:`rk4`, the real-time
    loop and the replay of recordings all use this one function, so they give
    identical bits.
    """
    k1 = derivatives(t, x, u)
    k2 = derivatives(t + 0.5 * dt, x + 0.5 * dt * k1, u)
    k3 = derivatives(t + 0.5 * dt, x + 0.5 * dt * k2, u)
    k4 = derivatives(t + dt, x + dt * k3, u)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4(derivatives, x0, t_end, dt, u=None, t0=0.0, names=(), limits=None, callback=None):
    """Fixed-step RK4 from ``t0`` to ``t_end``.

    ``u`` is a constant control vector or ``u(t, x)``; the controls are held
    over each step (sampled at its start), as a real-time loop does.
    ``callback(k, t, x, u)`` is called after each accepted step (for
    incremental output); if it returns ``False`` the run stops there.
    """
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"step dt = {dt!r} s must be a finite number > 0")
    if not (t_end >= t0):
        raise ValueError(f"end time {t_end!r} s must not be before the start time {t0!r} s")
    n = int(round((t_end - t0) / dt))
    x = np.array(x0, dtype=float)
    msg = check_state(t0, x, names, limits)
    if msg:
        raise ValueError("initial state is not valid: " + msg)
    uk = _controls(u, t0, x)
    ts = np.empty(n + 1)
    xs = np.empty((n + 1, x.size))
    us = np.empty((n + 1, uk.size))
    ts[0], xs[0], us[0] = t0, x, uk
    k_done, success, message = n, True, "completed"
    for k in range(n):
        t = t0 + k * dt
        uk = _controls(u, t, x)
        us[k] = uk
        xn = rk4_step(derivatives, t, x, uk, dt)
        tn = t0 + (k + 1) * dt
        msg = check_state(tn, xn, names, limits)
        if msg:
            k_done, success = k, False
            message = f"simulation diverged: {msg}; last good state at t = {t:.4f} s: {_last_good(names, x)}"
            break
        x = xn
        ts[k + 1], xs[k + 1] = tn, x
        if callback is not None and callback(k + 1, tn, x, uk) is False:
            k_done, message = k + 1, f"stopped by the caller at t = {tn:.4f} s"
            us[k + 1] = uk
            break
    else:
        us[n] = _controls(u, t0 + n * dt, x)
    m = k_done + 1
    return SimResult(ts[:m], xs[:m], us[:m], success, message, tuple(names), nfev=4 * k_done)


def adaptive(derivatives, x0, t_end, u=None, t0=0.0, names=(), limits=None, method="RK45",
             rtol=1e-8, atol=1e-10, max_step=np.inf, t_eval=None):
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
    sol = solve_ivp(f, (t0, t_end), x0, method=method, rtol=rtol, atol=atol, max_step=max_step,
                    t_eval=t_eval, events=runaway)
    xs = sol.y.T
    ts = sol.t
    ok = sol.status == 0 and box["bad"] is None
    if sol.status == 1 or box["bad"] is not None:
        bad_msg = box["bad"] or check_state(sol.t_events[0][0], sol.y_events[0][0], names, limits) \
            or "state left the valid range"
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
    us = np.array([_controls(u, t, x) for t, x in zip(ts, xs)]) if len(ts) else np.zeros((0, 0))
    return SimResult(ts, xs, us, ok, message, tuple(names), nfev=sol.nfev)
