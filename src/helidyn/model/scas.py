"""Generalized stability and control augmentation system (the paper's Fig. 4).

Pilot inputs ``d_P`` (lon, col, lat, ped, in) pass through cross-feed and
feed-forward gains; any element of ``x = (u, w, q, theta, v, p, phi, r)``
(deviation from the reference ``x0``, usually the trim) is fed back to each
of the four controls; the sum drives the controls ahead of the cyclic
phasing, gearing and rigging (App. H)::

    c     = K_FF(s) d_P + K_FB(s) y,       y_i = washout_i(x_i - x0_i)
    a     = actuator(clip(c, -authority, +authority))
    d     = d_P + a                         -> App. H gearing

Gains are tabulated against a schedule variable ``s`` (airspeed relative to
the air, kt in the file) and interpolated linearly, clamped at the ends.
Beyond the figure, as users of real SCAS expect: per-axis authority limits
(the SCAS actuator's share of travel), a first-order washout per fed-back
state (``s tau / (1 + s tau)``) and a first-order actuator lag per axis; both
are states of the model (``act_*``, ``wo_*`` in :mod:`helidyn.model.state`),
so they integrate, trim and linearize like everything else.  A time constant
of 0 removes the filter (pass-through).  Engage flags (all, and per axis)
switch the SCAS at run time; disengaged, the SCAS states are frozen and the
aircraft is exactly the bare one.

Configuration file (TOML), gains in inches of control per unit of state
deviation (ft/s, rad/s, rad)::

    [scas]
    name = "..."
    breakpoints_kt = [0.0, 60.0, 120.0]
    authority_in = { lon = 1.0, lat = 1.0, ped = 0.75 }
    actuator_tau_s = { lon = 0.05, lat = 0.05, ped = 0.05 }
    washout_tau_s = { r = 2.0 }
    [scas.feedback.lon]
    q = [-6.0, -6.0, -5.0]          # one value per breakpoint (or one for all)
    [scas.feedforward.ped]
    col = [0.2]                     # collective-to-pedal cross-feed

The configuration file is read and validated by :mod:`helidyn.config.scas` (:class:`~helidyn.config.scas.ScasConfig`);
:func:`helidyn.model.params.apply_scas` writes it into the parameter vector.
"""

from __future__ import annotations

from helidyn._jit import njit
from helidyn.model.indices import (
    P_SCAS_AUTH,
    P_SCAS_AXIS,
    P_SCAS_KFB,
    P_SCAS_KFF,
    P_SCAS_NSCHED,
    P_SCAS_ON,
    P_SCAS_SX,
    P_SCAS_TAU_ACT,
    P_SCAS_TAU_WO,
    P_SCAS_XREF,
    X_ACT0,
    X_P,
    X_Q,
    X_R,
    X_U,
    X_V,
    X_W,
    X_WO0,
)


@njit
def _interp_index(prm, s):
    """Segment index and weight of s in the breakpoint table (clamped)."""
    n = int(prm[P_SCAS_NSCHED])
    if n <= 1 or s <= prm[P_SCAS_SX]:
        return 0, 0, 0.0
    for k in range(n - 1):
        x0 = prm[P_SCAS_SX + k]
        x1 = prm[P_SCAS_SX + k + 1]
        if s <= x1:
            return k, k + 1, (s - x0) / (x1 - x0)
    return n - 1, n - 1, 0.0


@njit(inline="always")
def scas_controls(x, u, prm, airspeed, theta, phi, xdot, work, w0=0):
    """Effective cockpit controls (lon, col, lat, ped) and the SCAS state derivatives.

    Writes ``xdot[ACT0:ACT0+4]`` and ``xdot[WO0:WO0+8]``; returns the four
    controls that go to the App. H gearing.  ``work[w0:w0+12]``: scratch
    space supplied by the caller (no allocation per call; an offset rather
    than a slice, which would cost a reference count in the compiled code).
    """
    d0, d1, d2, d3 = u[0], u[1], u[2], u[3]
    for i in range(12):
        xdot[X_ACT0 + i] = 0.0
    if prm[P_SCAS_ON] < 0.5:
        return d0, d1, d2, d3
    # deviations from the reference, through the washout filters: work[e + 0..7]
    e = w0
    work[e] = x[X_U] - prm[P_SCAS_XREF]
    work[e + 1] = x[X_W] - prm[P_SCAS_XREF + 1]
    work[e + 2] = x[X_Q] - prm[P_SCAS_XREF + 2]
    work[e + 3] = theta - prm[P_SCAS_XREF + 3]
    work[e + 4] = x[X_V] - prm[P_SCAS_XREF + 4]
    work[e + 5] = x[X_P] - prm[P_SCAS_XREF + 5]
    work[e + 6] = phi - prm[P_SCAS_XREF + 6]
    work[e + 7] = x[X_R] - prm[P_SCAS_XREF + 7]
    for i in range(8):
        tau = prm[P_SCAS_TAU_WO + i]
        if tau > 0.0:
            y = work[e + i] - x[X_WO0 + i]
            xdot[X_WO0 + i] = y / tau
            work[e + i] = y
    k0, k1, w = _interp_index(prm, airspeed)
    dp = (d0, d1, d2, d3)
    out = w0 + 8  # the four SCAS outputs: work[out + 0..3]
    for j in range(4):
        c = 0.0
        if prm[P_SCAS_AXIS + j] > 0.5:
            for m in range(4):
                a = prm[P_SCAS_KFF + 16 * k0 + 4 * j + m]
                b = prm[P_SCAS_KFF + 16 * k1 + 4 * j + m]
                c += ((1.0 - w) * a + w * b) * dp[m]
            for m in range(8):
                a = prm[P_SCAS_KFB + 32 * k0 + 8 * j + m]
                b = prm[P_SCAS_KFB + 32 * k1 + 8 * j + m]
                c += ((1.0 - w) * a + w * b) * work[e + m]
        lim = prm[P_SCAS_AUTH + j]
        if c > lim:
            c = lim
        elif c < -lim:
            c = -lim
        tau = prm[P_SCAS_TAU_ACT + j]
        if tau > 0.0:
            xdot[X_ACT0 + j] = (c - x[X_ACT0 + j]) / tau
            work[out + j] = x[X_ACT0 + j]
        else:
            work[out + j] = c
    return d0 + work[out], d1 + work[out + 1], d2 + work[out + 2], d3 + work[out + 3]
