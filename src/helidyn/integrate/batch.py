"""Compiled fixed-step simulation: one vehicle or a batch of N on all cores.

:func:`run_compiled` is the RK4 loop of :func:`helidyn.integrate.rk4.rk4`
(built from the same kernels, rk4_stage and rk4_combine, so identical bits) compiled with
numba together with the model, over a precomputed control history; it
stores the state and the model outputs (``diag``) of every step and stops a
vehicle at the first state outside the flight envelope (:mod:`helidyn.integrate.envelope`) or
the first non-finite or runaway one.  :func:`batch_simulate`
runs N helicopters at once (each its own parameter vector, initial state and
control history: different trims, inputs, gust histories) with ``prange``;
every vehicle gets exactly the numbers of the single-vehicle path.  Arrays
reach the compiled code C-contiguous and writeable (:func:`~helidyn.model.assembly.as_core_array`): numba
specialises on the array types, and a read-only broadcast view once made the
batch compile the whole model a second time.

Nothing is allocated inside the step loop: the stage derivatives and the
model's scratch space are created once per vehicle
(tests/integration/test_batch.py checks the allocation count does not grow
with the number of steps).
"""

from __future__ import annotations

import numpy as np

from helidyn._jit import _numba, njit
from helidyn.integrate.envelope import INSIDE, Envelope, envelope_check
from helidyn.integrate.rk4 import rk4_combine, rk4_stage
from helidyn.model import state
from helidyn.model.assembly import as_core_array, derivatives_core, derivatives_state
from helidyn.model.indices import NDIAG, NDIAG_PUBLIC, NX

prange = range if _numba is None else _numba.prange


@njit(inline="always", fastmath=False)
def model_rk4(t, x, u, prm, dt, k1, k2, k3, k4, xt, diag, out):
    """One RK4 step of the compiled model from ``x`` with ``u`` held, stage 1 ``k1`` given (the caller
    evaluated it, with or without outputs): stages 2-4 by :func:`derivatives_state`, the state at
    ``t + dt`` into ``out`` (may be ``x``).  The step of every compiled loop (this module's and
    :mod:`helidyn.integrate.loop`), built from the kernels of :mod:`helidyn.integrate.rk4`."""
    rk4_stage(x, k1, 0.5 * dt, xt)
    derivatives_state(t + 0.5 * dt, xt, u, prm, k2, diag)
    rk4_stage(x, k2, 0.5 * dt, xt)
    derivatives_state(t + 0.5 * dt, xt, u, prm, k3, diag)
    rk4_stage(x, k3, dt, xt)
    derivatives_state(t + dt, xt, u, prm, k4, diag)
    rk4_combine(x, k1, k2, k3, k4, dt, out)


@njit(fastmath=False)  # the RK4 arithmetic exactly as numpy does it (helidyn.integrate.rk4.rk4)
def _rk4_loop(x0, us, prm, dt, n, limits, envlim, xs, diags, k1, k2, k3, k4, xt, diag, x, u):
    """Integrate n steps; returns ``(steps completed, envelope code)``: ``(n, 0)``, or the step k
    whose state left the envelope ``envlim`` (:func:`helidyn.integrate.envelope.envelope_check`,
    rows up to k valid, row k the state outside) with its code, or the step whose result diverged
    (code 0, rows up to k valid).

    The intermediate stages use :func:`derivatives_state` (the same ``xdot``
    without the outputs), and so does the first when ``diags`` has no
    columns (no outputs wanted).  ``x`` and ``u`` are work vectors holding
    the current state and controls (copies, not views of ``xs`` and ``us``: a
    view costs a reference-count update wherever NRT is on, and the views of N
    vehicles sharing one parent array would contend for one cache line).
    """
    nx = x0.size
    nu = us.shape[1]
    nd = diags.shape[1]
    for i in range(nx):
        xs[0, i] = x0[i]
        x[i] = x0[i]
    for k in range(n):
        for i in range(nu):
            u[i] = us[k, i]
        t = k * dt
        if nd > 0:
            derivatives_core(t, x, u, prm, k1, diag)
            for i in range(nd):
                diags[k, i] = diag[i]
        else:  # no outputs wanted: the first stage needs only xdot too
            derivatives_state(t, x, u, prm, k1, diag)
        code = envelope_check(x, diag, prm, envlim)
        if code != INSIDE:
            return k, code
        model_rk4(t, x, u, prm, dt, k1, k2, k3, k4, xt, diag, x)  # in place: x[i] is read before it is written
        ok = True
        for i in range(nx):  # no branch per state (& does not short-circuit): the check costs next to nothing
            v = x[i]
            ok &= np.isfinite(v) & (not abs(v) > limits[i])
            xs[k + 1, i] = v
        if not ok:
            return k, INSIDE
    for i in range(nu):  # the last state: its outputs, and the envelope (x holds it already)
        u[i] = us[n, i]
    if nd > 0:
        derivatives_core(n * dt, x, u, prm, k1, diag)
        for i in range(nd):
            diags[n, i] = diag[i]
    else:
        derivatives_state(n * dt, x, u, prm, k1, diag)
    return n, envelope_check(x, diag, prm, envlim)


def _work(nx, nu):
    """The per-vehicle work vectors of :func:`_rk4_loop` (k1..k4, the stage state, diag, x, u)."""
    return (
        np.empty(nx),
        np.empty(nx),
        np.empty(nx),
        np.empty(nx),
        np.empty(nx),
        np.empty(NDIAG),
        np.empty(nx),
        np.empty(nu),
    )


def run_compiled(prm, x0, controls, dt, limits=None, envelope=None):
    """One vehicle: ``controls`` is (n+1, NU) or (n+1, NU_GUST) (held over each step).

    Returns ``(xs, diags, n_done, code)``: states (n+1, NX), model outputs
    (n+1, NDIAG_PUBLIC, the names of helidyn.model.indices.OUTPUT_NAMES), the number of completed
    steps (n unless the run diverged or left the envelope, then rows after ``n_done`` are not
    valid) and the envelope code (0 inside; else the limit that ended the run at row ``n_done``,
    :mod:`helidyn.integrate.envelope`).  ``envelope``: an
    :class:`~helidyn.integrate.envelope.Envelope` (default: the default one, the terrain at the
    parameter vector's ground elevation).
    """
    us = as_core_array(controls)
    n = us.shape[0] - 1
    xs = np.zeros((n + 1, NX))
    diags = np.zeros((n + 1, NDIAG_PUBLIC))
    lim = state.RUNAWAY_LIMITS if limits is None else as_core_array(limits)
    done, code = _rk4_loop(
        as_core_array(x0),
        us,
        as_core_array(prm),
        float(dt),
        n,
        lim,
        _envelope_array(envelope),
        xs,
        diags,
        *_work(NX, us.shape[1]),
    )
    return xs, diags, int(done), int(code)


def _envelope_array(envelope):
    if envelope is None:
        envelope = Envelope()
    if not isinstance(envelope, Envelope):
        raise ValueError(f"envelope must be a helidyn.integrate.envelope.Envelope; got {envelope!r}")
    return envelope.array()


@njit(parallel=True, nrt=True, fastmath=False)
def _batch(x0s, us, prms, dt, n, limits, envlim, xs, diags, done, codes):
    """Each vehicle through :func:`_rk4_loop` (the single-vehicle loop, so every vehicle gets exactly its
    numbers), on all cores with ``prange``; ``diags`` of zero width stores no outputs."""
    nveh = x0s.shape[0]
    nx = x0s.shape[1]
    for j in prange(nveh):
        nu = us.shape[2]
        done[j], codes[j] = _rk4_loop(
            x0s[j],
            us[j],
            prms[j],
            dt,
            n,
            limits,
            envlim,
            xs[j],
            diags[j],
            np.empty(nx),
            np.empty(nx),
            np.empty(nx),
            np.empty(nx),
            np.empty(nx),
            np.empty(NDIAG),
            np.empty(nx),
            np.empty(nu),
        )


def batch_simulate(prms, x0s, controls, dt, outputs=True, limits=None, out=None, envelope=None):
    """N vehicles in parallel.

    ``prms`` (N, NP) parameter vectors (or one, broadcast), ``x0s`` (N, NX),
    ``controls`` (N, n+1, NU) or (N, n+1, NU_GUST).  Returns ``(xs, diags,
    done, codes)`` with states (N, n+1, NX), outputs (N, n+1, NDIAG) (None if
    ``outputs`` is false, which saves memory for large N), completed steps
    per vehicle and the envelope code of each (0: inside to the end or diverged; else the limit
    that ended it at row ``done``: :data:`helidyn.integrate.envelope.CODE_NAMES`).  ``envelope``:
    an :class:`~helidyn.integrate.envelope.Envelope` for all (default: the default one, with the
    terrain at each parameter vector's ground elevation).

    ``out``: an optional float64 C-contiguous array of shape (N, n+1, NX) for
    the states, returned as ``xs``.  A study that runs batch after batch can
    reuse one buffer instead of having the operating system provide (and zero)
    fresh memory each time, which costs a few per cent at N = 1000.
    """
    us = as_core_array(controls)
    if us.ndim != 3:
        raise ValueError(f"controls must be an (N, n+1, NU) array; got shape {us.shape}")
    nveh, n1 = us.shape[0], us.shape[1]
    x0s = as_core_array(x0s, (nveh, NX))
    prms = np.asarray(prms, dtype=float)
    prms = as_core_array(prms, (nveh, prms.shape[-1]))
    lim = state.RUNAWAY_LIMITS if limits is None else as_core_array(limits)
    if out is None:
        xs = np.zeros((nveh, n1, NX))
    else:
        want = (nveh, n1, NX)
        if not (
            isinstance(out, np.ndarray)
            and out.shape == want
            and out.dtype == np.float64
            and out.flags.c_contiguous
            and out.flags.writeable
        ):
            got = f"shape {out.shape}, dtype {out.dtype}" if isinstance(out, np.ndarray) else type(out).__name__
            raise ValueError(
                f"out must be a writeable C-contiguous float64 array of shape {want} "
                f"(vehicles, steps + 1, states); got {got}"
            )
        xs = out
    done = np.zeros(nveh, dtype=np.int64)
    codes = np.zeros(nveh, dtype=np.int64)
    diags = np.zeros((nveh, n1, NDIAG_PUBLIC)) if outputs else np.empty((nveh, n1, 0))  # zero width: no outputs
    _batch(x0s, us, prms, float(dt), n1 - 1, lim, _envelope_array(envelope), xs, diags, done, codes)
    return xs, (diags if outputs else None), done, codes
