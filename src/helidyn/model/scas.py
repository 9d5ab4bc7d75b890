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

:class:`ScasConfig` validates a file with one clear error naming the file,
key and value.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from helidyn._jit import njit
from helidyn.units import FPS_PER_KT
from helidyn.model import params as P
from helidyn.model import state as S

CONTROLS = ("lon", "col", "lat", "ped")
FEEDBACK = S.FEEDBACK_STATES
BUILTIN = {"ah1g_example": "ah1g_scas_example.toml"}


class ScasError(ValueError):
    pass


@njit
def _interp_index(p, s):
    """Segment index and weight of s in the breakpoint table (clamped)."""
    n = int(p[P.P_SCAS_NSCHED])
    if n <= 1 or s <= p[P.P_SCAS_SX]:
        return 0, 0, 0.0
    for k in range(n - 1):
        x0 = p[P.P_SCAS_SX + k]
        x1 = p[P.P_SCAS_SX + k + 1]
        if s <= x1:
            return k, k + 1, (s - x0) / (x1 - x0)
    return n - 1, n - 1, 0.0


@njit(inline='always')
def scas_controls(x, u, p, airspeed, theta, phi, xdot, work, w0=0):
    """Effective cockpit controls (lon, col, lat, ped) and the SCAS state derivatives.

    Writes ``xdot[ACT0:ACT0+4]`` and ``xdot[WO0:WO0+8]``; returns the four
    controls that go to the App. H gearing.  ``work[w0:w0+12]``: scratch
    space supplied by the caller (no allocation per call; an offset rather
    than a slice, which would cost a reference count in the compiled code).
    """
    d0, d1, d2, d3 = u[0], u[1], u[2], u[3]
    for i in range(12):
        xdot[S.ACT0 + i] = 0.0
    if p[P.P_SCAS_ON] < 0.5:
        return d0, d1, d2, d3
    # deviations from the reference, through the washout filters: work[e + 0..7]
    e = w0
    work[e] = x[S.U] - p[P.P_SCAS_XREF]
    work[e + 1] = x[S.W] - p[P.P_SCAS_XREF + 1]
    work[e + 2] = x[S.Q] - p[P.P_SCAS_XREF + 2]
    work[e + 3] = theta - p[P.P_SCAS_XREF + 3]
    work[e + 4] = x[S.V] - p[P.P_SCAS_XREF + 4]
    work[e + 5] = x[S.P] - p[P.P_SCAS_XREF + 5]
    work[e + 6] = phi - p[P.P_SCAS_XREF + 6]
    work[e + 7] = x[S.R] - p[P.P_SCAS_XREF + 7]
    for i in range(8):
        tau = p[P.P_SCAS_TAU_WO + i]
        if tau > 0.0:
            y = work[e + i] - x[S.WO0 + i]
            xdot[S.WO0 + i] = y / tau
            work[e + i] = y
    k0, k1, w = _interp_index(p, airspeed)
    dp = (d0, d1, d2, d3)
    out = w0 + 8                       # the four SCAS outputs: work[out + 0..3]
    for j in range(4):
        c = 0.0
        if p[P.P_SCAS_AXIS + j] > 0.5:
            for m in range(4):
                a = p[P.P_SCAS_KFF + 16 * k0 + 4 * j + m]
                b = p[P.P_SCAS_KFF + 16 * k1 + 4 * j + m]
                c += ((1.0 - w) * a + w * b) * dp[m]
            for m in range(8):
                a = p[P.P_SCAS_KFB + 32 * k0 + 8 * j + m]
                b = p[P.P_SCAS_KFB + 32 * k1 + 8 * j + m]
                c += ((1.0 - w) * a + w * b) * work[e + m]
        lim = p[P.P_SCAS_AUTH + j]
        if c > lim:
            c = lim
        elif c < -lim:
            c = -lim
        tau = p[P.P_SCAS_TAU_ACT + j]
        if tau > 0.0:
            xdot[S.ACT0 + j] = (c - x[S.ACT0 + j]) / tau
            work[out + j] = x[S.ACT0 + j]
        else:
            work[out + j] = c
    return d0 + work[out], d1 + work[out + 1], d2 + work[out + 2], d3 + work[out + 3]


@dataclass(frozen=True)
class ScasConfig:
    """A validated SCAS description (gains in in per state unit, breakpoints in ft/s)."""
    name: str
    breakpoints: tuple                    # schedule variable: airspeed, ft/s
    kff: np.ndarray                       # (n, 4, 4) row = control commanded, column = pilot control
    kfb: np.ndarray                       # (n, 4, 8) row = control, column = FEEDBACK state
    authority: tuple = (math.inf,) * 4    # in
    actuator_tau: tuple = (0.0,) * 4      # s
    washout_tau: tuple = (0.0,) * 8       # s
    source: str = ""
    axes: tuple = (True, True, True, True)
    extra: dict = field(default_factory=dict)

    @property
    def has_filters(self):
        return any(t > 0 for t in self.actuator_tau) or any(t > 0 for t in self.washout_tau)

    def gains_at(self, airspeed):
        """(K_FF, K_FB) interpolated at an airspeed (ft/s), clamped at the table ends."""
        x = np.asarray(self.breakpoints)
        if len(x) == 1:
            return self.kff[0].copy(), self.kfb[0].copy()
        s = min(max(airspeed, x[0]), x[-1])
        k = min(int(np.searchsorted(x, s, side="right")) - 1, len(x) - 2)
        w = (s - x[k]) / (x[k + 1] - x[k])
        return (1 - w) * self.kff[k] + w * self.kff[k + 1], (1 - w) * self.kfb[k] + w * self.kfb[k + 1]

    def apply(self, p, engaged=True, x_ref=None):
        """Write this SCAS into a parameter vector (a copy is returned)."""
        p = np.array(p, dtype=float)
        n = len(self.breakpoints)
        p[P.P_SCAS_ON] = 1.0 if engaged else 0.0
        p[P.P_SCAS_AXIS:P.P_SCAS_AXIS + 4] = [1.0 if a else 0.0 for a in self.axes]
        p[P.P_SCAS_NSCHED] = n
        p[P.P_SCAS_SX:P.P_SCAS_SX + P.SCAS_MAX_BREAKPOINTS] = 0.0
        p[P.P_SCAS_SX:P.P_SCAS_SX + n] = self.breakpoints
        p[P.P_SCAS_KFF:P.P_SCAS_KFF + 16 * n] = self.kff.reshape(-1)
        p[P.P_SCAS_KFB:P.P_SCAS_KFB + 32 * n] = self.kfb.reshape(-1)
        p[P.P_SCAS_AUTH:P.P_SCAS_AUTH + 4] = self.authority
        p[P.P_SCAS_TAU_ACT:P.P_SCAS_TAU_ACT + 4] = self.actuator_tau
        p[P.P_SCAS_TAU_WO:P.P_SCAS_TAU_WO + 8] = self.washout_tau
        if x_ref is not None:
            p[P.P_SCAS_XREF:P.P_SCAS_XREF + 8] = x_ref
        return p


def _err(file, key, value, allowed):
    return ScasError(f"{file}: {key} = {value!r}: {allowed}")


def _num(file, key, v, positive=False, allow_inf=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(file, key, v, "must be a number")
    v = float(v)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise _err(file, key, v, "must be a finite number")
    if positive and v < 0:
        raise _err(file, key, v, "must be >= 0")
    return v


def scas_from_dict(d, file="<dict>"):
    """Validate the ``[scas]`` table of a SCAS file."""
    if "scas" not in d or not isinstance(d["scas"], dict):
        raise _err(file, "scas", d.get("scas"), "the file needs a [scas] table")
    sc = d["scas"]
    known = {"name", "breakpoints_kt", "authority_in", "actuator_tau_s", "washout_tau_s", "feedback", "feedforward",
             "axes", "source"}
    for k in sc:
        if k not in known:
            raise _err(file, f"scas.{k}", sc[k], "unknown key; allowed: " + ", ".join(sorted(known)))
    bp = sc.get("breakpoints_kt", [0.0])
    if not isinstance(bp, list) or not bp or len(bp) > P.SCAS_MAX_BREAKPOINTS:
        raise _err(file, "scas.breakpoints_kt", bp, f"a list of 1 to {P.SCAS_MAX_BREAKPOINTS} airspeeds in kt")
    bp = [_num(file, "scas.breakpoints_kt", v) for v in bp]
    if any(b2 <= b1 for b1, b2 in zip(bp, bp[1:])):
        raise _err(file, "scas.breakpoints_kt", bp, "must be strictly increasing")
    n = len(bp)

    def per(table, names, default, key, positive=True, allow_inf=False):
        t = sc.get(table, {})
        if not isinstance(t, dict):
            raise _err(file, f"scas.{table}", t, "must be a table of " + ", ".join(names))
        out = []
        for k in t:
            if k not in names:
                raise _err(file, f"scas.{table}.{k}", t[k], "unknown name; allowed: " + ", ".join(names))
        for nme in names:
            out.append(_num(file, f"scas.{table}.{nme}", t[nme], positive, allow_inf) if nme in t else default)
        return tuple(out)

    authority = per("authority_in", CONTROLS, math.inf, "authority", allow_inf=True)
    act_tau = per("actuator_tau_s", CONTROLS, 0.0, "actuator")
    wo_tau = per("washout_tau_s", FEEDBACK, 0.0, "washout")

    def matrix(table, cols, width):
        m = np.zeros((n, 4, width))
        t = sc.get(table, {})
        if not isinstance(t, dict):
            raise _err(file, f"scas.{table}", t, "must be a table with one sub-table per control (lon, col, lat, ped)")
        for row, entries in t.items():
            if row not in CONTROLS:
                raise _err(file, f"scas.{table}.{row}", entries, "unknown control; allowed: " + ", ".join(CONTROLS))
            if not isinstance(entries, dict):
                raise _err(file, f"scas.{table}.{row}", entries, "must be a table of gains by name")
            for col, vals in entries.items():
                if col not in cols:
                    raise _err(file, f"scas.{table}.{row}.{col}", vals, "unknown name; allowed: " + ", ".join(cols))
                v = vals if isinstance(vals, list) else [vals]
                if len(v) not in (1, n):
                    raise _err(file, f"scas.{table}.{row}.{col}", vals,
                               f"needs 1 value or one per breakpoint ({n})")
                v = [_num(file, f"scas.{table}.{row}.{col}", x) for x in v]
                m[:, CONTROLS.index(row), cols.index(col)] = v if len(v) == n else v * n
        return m

    kff = matrix("feedforward", CONTROLS, 4)
    kfb = matrix("feedback", FEEDBACK, 8)
    axes = sc.get("axes", {})
    if not isinstance(axes, dict) or any(k not in CONTROLS or not isinstance(v, bool) for k, v in axes.items()):
        raise _err(file, "scas.axes", axes, "a table of true/false per control (lon, col, lat, ped)")
    return ScasConfig(name=str(sc.get("name", "")), breakpoints=tuple(b * FPS_PER_KT for b in bp), kff=kff, kfb=kfb,
                      authority=authority, actuator_tau=act_tau, washout_tau=wo_tau, source=file,
                      axes=tuple(axes.get(c, True) for c in CONTROLS))


def load_scas(path):
    """Load a SCAS file (path or built-in name, e.g. ``"ah1g_example"``)."""
    if str(path) in BUILTIN:
        text = resources.files("helidyn.config").joinpath("data", BUILTIN[str(path)]).read_text()
        label = f"<built-in {BUILTIN[str(path)]}>"
    else:
        pth = Path(path)
        if not pth.is_file():
            raise ScasError(f"{pth}: file: no such file (built-in SCAS: {', '.join(BUILTIN)})")
        text, label = pth.read_text(), str(pth)
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScasError(f"{label}: TOML: not valid TOML: {exc}") from None
    return scas_from_dict(d, label)
