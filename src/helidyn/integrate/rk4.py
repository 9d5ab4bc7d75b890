"""The one classical Runge-Kutta integrator (fixed step), over any ``derivatives(t, x, u)``.

The RK4 arithmetic is written once, in the two compiled kernels :func:`rk4_stage` (a stage state
``x + h k``) and :func:`rk4_combine` (the step ``x + dt/6 (k1 + 2 k2 + 2 k3 + k4)``).  Every RK4
path uses them: :func:`rk4_step` and :func:`rk4` (Python, for real time, replay and analysis),
the compiled single-vehicle loop and the compiled batch (:mod:`helidyn.integrate.batch`), and the
Python path of :func:`helidyn.sim.run.simulate`.  They are compiled without fast-math contraction,
so they give the same bits as the NumPy expressions they replace.  :mod:`helidyn.integrate.adaptive`
has the error-controlled ``solve_ivp`` path.

Both stop at the first non-finite or runaway state with a clear message that
says when, which state, and the last good values, and return the time history
up to there (never a silently wrong number).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from helidyn._jit import njit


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
            return (
                f"runaway: state {_name(names, i)} = {x[i]:.6g} exceeds the divergence limit "
                f"{limits[i]:.6g} at t = {t:.4f} s"
            )
    return None


def _controls(u, t, x):
    if u is None:
        return np.zeros(0)
    if callable(u):
        return np.asarray(u(t, x), dtype=float)
    return np.asarray(u, dtype=float)


def _last_good(names, x):
    return ", ".join(f"{_name(names, i)}={v:.6g}" for i, v in enumerate(x))


@njit(inline="always", fastmath=False)
def rk4_stage(x, k, h, out):
    """``out = x + h k``: the state at which a Runge-Kutta stage is evaluated."""
    for i in range(x.size):
        out[i] = x[i] + h * k[i]


@njit(inline="always", fastmath=False)
def rk4_combine(x, k1, k2, k3, k4, dt, out):
    """``out = x + dt/6 (k1 + 2 k2 + 2 k3 + k4)``: the classical fourth-order step (``out`` may be ``x``)."""
    c = dt / 6.0
    for i in range(x.size):
        out[i] = x[i] + c * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


def rk4_step(derivatives, t, x, u, dt, k1=None):
    """One classical Runge-Kutta step of ``dx/dt = derivatives(t, x, u)`` with ``u`` held.

    Returns the state at ``t + dt`` as a new array.  ``k1``: the derivative at ``(t, x)`` when the
    caller has it already (it is not evaluated again).  Built from :func:`rk4_stage` and
    :func:`rk4_combine`, the kernels of the compiled loops, so every path gives identical bits.
    """
    x = np.asarray(x, dtype=float)
    xt = np.empty_like(x)
    if k1 is None:
        k1 = derivatives(t, x, u)
    rk4_stage(x, k1, 0.5 * dt, xt)
    k2 = derivatives(t + 0.5 * dt, xt, u)
    rk4_stage(x, k2, 0.5 * dt, xt)
    k3 = derivatives(t + 0.5 * dt, xt, u)
    rk4_stage(x, k3, dt, xt)
    k4 = derivatives(t + dt, xt, u)
    out = np.empty_like(x)
    rk4_combine(
        x,
        np.asarray(k1, dtype=float),
        np.asarray(k2, dtype=float),
        np.asarray(k3, dtype=float),
        np.asarray(k4, dtype=float),
        dt,
        out,
    )
    return out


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
