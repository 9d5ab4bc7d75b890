"""Atmospheric turbulence and mean wind: the Dryden model of MIL-F-8785 (model-notes sec. 9.2).

NASA TM-84281 drives its turbulence with the Dryden model of MIL-F-8785B; its inputs are the
velocity relative to the air mass, the scale lengths and the rms gust levels, and the scale
lengths, wind and rms levels may depend on altitude.  The seed's own equations are not legible,
so everything here follows the MIL-F-8785 series as collected in model-notes sec. 9.2 and the
ecosystem reference sec. 2.  Units throughout: ft, ft/s, s, rad.

Which issue each part follows
-----------------------------
* Shaping filters (u first order; v, w second order; p, q, r with a rotor-size length b):
  the MIL-F-8785C Dryden forms.  As far as could be checked these spectral shapes are those of
  8785B as well [U, model-notes 9.2].  They are *not* the MIL-HDBK-1797 forms, which use halved
  v/w scale lengths with modified filters; never mix the two.
* Low-altitude scale lengths and intensities (h < 1000 ft AGL): the MIL-F-8785C law
  (L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20,
  sigma_u = sigma_v = sigma_w/(0.177 + 0.000823 h)^0.4, h clipped at 10 ft).
  [U] The 1969 issue 8785B that TM-84281 cites used a different low-altitude law
  (L_w = h, L_u = 2 L_v = 145 h^(1/3)); model-notes quotes it from memory only, so it is not
  offered here.  The 8785C law is the one checked against several public implementations.
* Medium/high altitude (h > 2000 ft): isotropic, L = 1750 ft (8785C sec. 3.7.2.1), sigma from
  the probability-of-exceedance chart (8785C Fig. 7) as tabulated by JSBSim; between 1000 and
  2000 ft both L and sigma are interpolated linearly between the two laws.  [U] That rows 3/4/6
  are the light/moderate/severe curves follows JSBSim's labels, not a check of the chart.
* Mean-wind log profile: MIL-F-8785C wind shear, u_w = W20 ln(h/z0)/ln(20/z0) for
  3 ft < h < 1000 ft, z0 = 0.15 ft (Category C flight phases) or 2.0 ft (others).

State-space realization and noise normalisation
-----------------------------------------------
The filters are realised as one 8-state linear system driven by four independent white noises
of *unit* intensity, E[eta(t) eta(t')^T] = I delta(t - t') (two-sided PSD 1).  The pi-form gains
of the spec, e.g. sigma sqrt(2L/(pi V)), give variance sigma^2 only for noise of intensity pi
(the "pi trap", ecosystem 2.4); here the sqrt(pi) is absorbed so that every state has unit
stationary variance and sigma sits in the output matrix::

    state  0   x_u        u shaping filter          u_g = sigma_u x_u
    states 1,2 v1, v2     v shaping filter (cascade of two lags, unit-variance v_hat)
    state  3   z_r        lag of v_hat, tau_r = 3b/(pi V); r_g = sigma_v (pi/3b)(v_hat - z_r)
    states 4,5 w1, w2     w shaping filter
    state  6   z_q        lag of w_hat, tau_q = 4b/(pi V); q_g = -sigma_w (pi/4b)(w_hat - z_q)
    state  7   x_p        p shaping filter,      tau_p = 4b/(pi V); p_g = sigma_p x_p

    v_hat = (sqrt(3) v1 + (1 - sqrt(3)) v2)/sqrt(2), and likewise w_hat.

The partial fractions (1 + sqrt3 T s)/(1 + T s)^2 = sqrt3/(1 + T s) + (1 - sqrt3)/(1 + T s)^2
give the cascade; (s/V)/(1 + tau s) = (1/(V tau)) (1 - 1/(1 + tau s)) gives the rate outputs
without a direct white-noise feed-through.  Because the states are spatial quantities of the
frozen field, their stationary covariance does not depend on V: when V changes the state is
simply carried over.

Discretisation is exact: Phi = e^{A dt} and Q_d = int_0^dt e^{A s} B B^T e^{A^T s} ds (van Loan),
computed by Taylor series on a step small enough for the series to converge in a few terms and
then doubled back up (Phi(2h) = Phi(h)^2, Q(2h) = Q(h) + Phi(h) Q(h) Phi(h)^T, sums of positive
semidefinite terms, so no cancellation for any dt/tau).  The step is
x_{k+1} = Phi x_k + G nu_k with G G^T = Q_d (Cholesky) and nu_k ~ N(0, I_8).  The sampled gusts
therefore have exactly the statistics of the continuous process at the sample instants, whatever
dt is.

Sign of the rate gusts
----------------------
All six gust components describe the motion of the air, in turbulence axes (aligned with the
body axes): (u_g, v_g, w_g) is the air velocity, (p_g, q_g, r_g) the air's angular velocity with
Etkin's definitions p_g = dw_g/dy, q_g = -dw_g/dx, r_g = dv_g/dx (frozen field: d/dx = (1/V) d/dt).
So every component is combined with the aircraft motion the same way::

    velocity of point P relative to the air = (V_B - V_g) + (omega_B - omega_g) x r_P
    air-relative rates fed to rotor / tail / fuselage = (p_B - p_g, q_B - q_g, r_B - r_g)

The Dryden model carries only these gradients (of w along x and y, of v along x); applying them
as a rigid rotation through the omega x r transfer of model-notes 0.3 is the usual approximation.
With a frozen ramp w_g = k x the tail then sees exactly the field's k * (tail arm), which the
test suite checks.  This makes H_q = -(s/V)/(1 + 4bs/(pi V)) H_w and
H_r = +(s/V)/(1 + 3bs/(pi V)) H_v (model-notes 9.2 leaves the sign open as -/+).  A caller who
wants the "equivalent body rate" convention (gust rates *added* to the body rates) negates
(p_g, q_g, r_g).  JSBSim uses + for both q and r, i.e. a different convention (ecosystem 2.5).

Hover and low speed
-------------------
The frozen-field (Taylor) hypothesis needs an airspeed large compared with the gust rms and the
mean wind; it fails at hover (model-notes 9.2, ecosystem 2.5 item 4).  Here the filters are
evaluated at V_eff = max(V, v_min) with a floor v_min (default 10 ft/s): near hover the field is
swept past the aircraft at v_min, which keeps the intensities at their specified values with very
slow (long correlation time) gusts.  This is a convention, not physics; switch the model off
(``enabled = False``) or use a hover-specific model (CETI, rotating-frame turbulence) if hover
turbulence matters.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from helidyn._jit import njit
from helidyn.units import FPS_PER_KT, rad

__all__ = [
    "SEVERITIES",
    "POE_ALTITUDES_FT",
    "POE_SIGMA_FPS",
    "Z0_CATEGORY_C_FT",
    "Z0_OTHER_FT",
    "DEFAULT_V_MIN_FPS",
    "N_STATES",
    "N_INPUTS",
    "N_OUTPUTS",
    "STATE_NAMES",
    "INPUT_NAMES",
    "GUST_NAMES",
    "CHANNEL_STATES",
    "DrydenParameters",
    "dryden_parameters",
    "wind_speed_log_profile",
    "mean_wind_ned",
    "dryden_continuous",
    "dryden_output_matrix",
    "dryden_discrete",
    "psd_cholesky",
    "dryden_stationary_covariance",
    "dryden_discretize",
    "dryden_run",
    "DrydenTurbulence",
]

# Probability-of-exceedance chart, MIL-F-8785C Fig. 7, as carried by JSBSim (ecosystem 2.2):
# rows 1..7, sigma in ft/s against altitude in ft.
POE_ALTITUDES_FT = np.array(
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0,
     75000.0, 80000.0])
POE_SIGMA_FPS = np.array([
    [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
])

# name -> (W20 in ft/s, POE row).  W20 = 15/30/45 kt; rows follow JSBSim's labels [U].
SEVERITIES = {
    "light": (15.0 * FPS_PER_KT, 3),
    "moderate": (30.0 * FPS_PER_KT, 4),
    "severe": (45.0 * FPS_PER_KT, 6),
}

Z0_CATEGORY_C_FT = 0.15  # terminal flight phases (take-off, approach, landing), 8785C
Z0_OTHER_FT = 2.0  # all other flight phases
DEFAULT_V_MIN_FPS = 10.0

_H_CLIP_FT = 10.0  # the low-altitude law is clipped at 10 ft (model-notes 9.2)
_H_LOW_FT = 1000.0
_H_HIGH_FT = 2000.0
_L_HIGH_FT = 1750.0

N_STATES = 8
N_INPUTS = 4
N_OUTPUTS = 6
STATE_NAMES = ("x_u", "v1", "v2", "z_r", "w1", "w2", "z_q", "x_p")
INPUT_NAMES = ("eta_u", "eta_v", "eta_w", "eta_p")
GUST_NAMES = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")
# Which states each independent noise channel owns (the discrete noise is block diagonal).
CHANNEL_STATES = {"u": (0,), "v": (1, 2, 3), "w": (4, 5, 6), "p": (7,)}

_SQ3 = math.sqrt(3.0)
_C1 = _SQ3 / math.sqrt(2.0)  # v_hat = _C1 v1 + _C2 v2 (unit variance)
_C2 = (1.0 - _SQ3) / math.sqrt(2.0)


# --------------------------------------------------------------------------- validation
def _invalid(name, value, allowed):
    return ValueError(f"{name}={value!r} is not allowed: {allowed}")


def _real(name, value, allowed):
    """``float(value)`` if it is a finite real number, else the one ValueError."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise _invalid(name, value, allowed) from None
    if isinstance(value, bool) or not math.isfinite(x):
        raise _invalid(name, value, allowed)
    return x


def _nonneg(name, value, what="a finite number >= 0"):
    x = _real(name, value, what)
    if x < 0.0:
        raise _invalid(name, value, what)
    return x


def _positive(name, value, what="a finite number > 0"):
    x = _real(name, value, what)
    if x <= 0.0:
        raise _invalid(name, value, what)
    return x


def _triple(name, value, check, what):
    try:
        items = tuple(value)
    except TypeError:
        raise _invalid(name, value, f"a sequence of three values, each {what}") from None
    if len(items) != 3:
        raise _invalid(name, value, f"a sequence of three values, each {what}")
    labels = ("u", "v", "w")
    return tuple(check(f"{name}[{i}] ({labels[i]})", v, what) for i, v in enumerate(items))


# --------------------------------------------------------------------------- parameters
class DrydenParameters(NamedTuple):
    """Scale lengths (ft) and intensities (ft/s) of the three velocity components."""

    L_u: float
    L_v: float
    L_w: float
    sigma_u: float
    sigma_v: float
    sigma_w: float


def _resolve_severity(severity):
    """(W20 default or None, POE row or None) for a severity name or a POE row number."""
    if severity is None:
        return None, None
    if isinstance(severity, str):
        key = severity.strip().lower()
        if key not in SEVERITIES:
            raise _invalid("severity", severity,
                           "one of 'light', 'moderate', 'severe', or a POE row number 1..7")
        return SEVERITIES[key]
    if isinstance(severity, (int, np.integer)) and not isinstance(severity, bool) \
            and 1 <= int(severity) <= POE_SIGMA_FPS.shape[0]:
        return None, int(severity)
    raise _invalid("severity", severity,
                   "one of 'light', 'moderate', 'severe', or a POE row number 1..7")


def _low_altitude(h, w20):
    # MIL-F-8785C low-altitude law (model-notes 9.2); h in ft AGL, already clipped >= 10 ft.
    f = 0.177 + 0.000823 * h
    L_uv = h / f ** 1.2
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / f ** 0.4
    return DrydenParameters(L_uv, L_uv, h, sigma_uv, sigma_uv, sigma_w)


def _high_altitude(h, row):
    s = float(np.interp(h, POE_ALTITUDES_FT, POE_SIGMA_FPS[row - 1]))
    return DrydenParameters(_L_HIGH_FT, _L_HIGH_FT, _L_HIGH_FT, s, s, s)


def dryden_parameters(h_agl_ft, w20_fps=None, severity=None) -> DrydenParameters:
    """Scale lengths and intensities (L_u, L_v, L_w, sigma_u, sigma_v, sigma_w) at a height.

    Parameters
    ----------
    h_agl_ft : height above ground level, ft.  Clipped to >= 10 ft (the low-altitude law has
        L_w = h).  Use AGL, not ASL (ecosystem 2.5 item 5).
    w20_fps : wind speed at 20 ft AGL, ft/s; sets the low-altitude intensities
        (sigma_w = 0.1 W20).  Overrides the default of a named severity.
    severity : 'light' | 'moderate' | 'severe' (W20 = 15/30/45 kt and POE rows 3/4/6), or a POE
        row number 1..7 (then ``w20_fps`` is needed below 2000 ft).

    Below 1000 ft the MIL-F-8785C low-altitude law applies, above 2000 ft L = 1750 ft and sigma
    from the probability-of-exceedance chart (8785C Fig. 7), and in between every value is
    interpolated linearly between the two laws at 1000 and 2000 ft.  The POE row is needed
    above 1000 ft, W20 below 2000 ft.  See the module docstring for the 8785B/8785C question.
    """
    h = _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
    w20_default, row = _resolve_severity(severity)
    w20 = w20_default if w20_fps is None else _nonneg(
        "w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
    if w20 is None and row is None:
        raise _invalid("severity", severity,
                       "give a severity ('light', 'moderate', 'severe' or a POE row 1..7) "
                       "or w20_fps")
    h = max(h, _H_CLIP_FT)
    if h < _H_HIGH_FT and w20 is None:
        raise _invalid("w20_fps", w20_fps,
                       f"a wind speed at 20 ft (ft/s) is required below {_H_HIGH_FT:g} ft AGL "
                       f"(h_agl_ft={h:g}) when severity is a POE row number")
    if h > _H_LOW_FT and row is None:
        raise _invalid("severity", severity,
                       f"a POE row (a named severity or 1..7) is required above {_H_LOW_FT:g} ft "
                       f"AGL (h_agl_ft={h:g})")
    if h <= _H_LOW_FT:
        return _low_altitude(h, w20)
    if h >= _H_HIGH_FT:
        return _high_altitude(h, row)
    lo = _low_altitude(_H_LOW_FT, w20)
    hi = _high_altitude(_H_HIGH_FT, row)
    t = (h - _H_LOW_FT) / (_H_HIGH_FT - _H_LOW_FT)
    return DrydenParameters(*((1.0 - t) * a + t * b for a, b in zip(lo, hi)))


# --------------------------------------------------------------------------- mean wind
def wind_speed_log_profile(h_agl_ft, w20_fps, z0_ft=Z0_OTHER_FT, h_min_ft=3.0,
                           h_max_ft=1000.0) -> float:
    """Mean wind speed at height h from W20 by the MIL-F-8785C logarithmic profile, ft/s.

    u_w = W20 ln(h/z0)/ln(20/z0), stated for 3 ft < h < 1000 ft; outside that band the height is
    clipped to [h_min_ft, h_max_ft] (holding the edge value is our choice [R]).  z0 is the
    surface-roughness length: 0.15 ft for Category C (terminal) flight phases, 2.0 ft otherwise.
    """
    h = _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
    w20 = _nonneg("w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
    z0 = _positive("z0_ft", z0_ft, "a finite roughness length > 0 and < h_min_ft and < 20 ft")
    h_min = _positive("h_min_ft", h_min_ft, "a finite height > z0_ft")
    h_max = _positive("h_max_ft", h_max_ft, "a finite height >= h_min_ft")
    if not z0 < min(h_min, 20.0):
        raise _invalid("z0_ft", z0_ft, f"a roughness length > 0 and < min(h_min_ft, 20 ft) "
                                       f"(h_min_ft={h_min:g})")
    if h_max < h_min:
        raise _invalid("h_max_ft", h_max_ft, f"a height >= h_min_ft={h_min:g}")
    h = min(max(h, h_min), h_max)
    return w20 * math.log(h / z0) / math.log(20.0 / z0)


def mean_wind_ned(h_agl_ft, speed_fps, from_deg, *, log_profile=False,
                  z0_ft=Z0_OTHER_FT) -> np.ndarray:
    """Mean-wind velocity of the air in NED axes (ft/s) at height h.

    ``from_deg`` is the direction the wind blows *from*, degrees true (0 = a north wind, which
    moves the air south: (-W, 0, 0)).  With ``log_profile`` the speed is taken as W20 and scaled
    with :func:`wind_speed_log_profile`; otherwise it is used at every height.  The mean wind is
    horizontal.  Subtract it (rotated to body axes) from the inertial velocity to get the
    airspeed that drives the Dryden filters.
    """
    psi = _real("from_deg", from_deg, "a finite wind direction in degrees true")
    if log_profile:
        w = wind_speed_log_profile(h_agl_ft, speed_fps, z0_ft)
    else:
        _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
        w = _nonneg("speed_fps", speed_fps, "a finite wind speed >= 0 (ft/s)")
    a = rad(psi)
    return np.array([-w * math.cos(a), -w * math.sin(a), 0.0])


# --------------------------------------------------------------------------- numeric core
@njit(nrt=True)
def _matmul(a, b):
    n, m = a.shape
    p = b.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            aik = a[i, k]
            if aik != 0.0:
                for j in range(p):
                    out[i, j] += aik * b[k, j]
    return out


@njit(nrt=True)
def _matmul_bt(a, b):
    """a @ b.T without forming the transpose."""
    n, m = a.shape
    p = b.shape[0]
    out = np.zeros((n, p))
    for i in range(n):
        for j in range(p):
            s = 0.0
            for k in range(m):
                s += a[i, k] * b[j, k]
            out[i, j] = s
    return out


@njit(nrt=True)
def dryden_continuous(V, L_u, L_v, L_w, b):
    """Continuous-time Dryden disturbance model (A, B): dx/dt = A x + B eta.

    eta is unit-intensity white noise, E[eta(t) eta(t')^T] = I delta(t - t'), one column per
    independent channel (u, v, w, p).  The MIL-F-8785C filters of model-notes 9.2, realised with
    unit-variance states (state list in the module docstring).  V > 0 (ft/s, already floored),
    L and b > 0 (ft).  Gusts follow as C x with :func:`dryden_output_matrix`.
    """
    tu = L_u / V
    tv = L_v / V
    tw = L_w / V
    tq = 4.0 * b / (math.pi * V)  # also tau_p
    tr = 3.0 * b / (math.pi * V)
    A = np.zeros((8, 8))
    B = np.zeros((8, 4))
    A[0, 0] = -1.0 / tu
    B[0, 0] = math.sqrt(2.0 / tu)
    # v: cascade of two equal lags; z_r lags v_hat by tau_r
    A[1, 1] = -1.0 / tv
    A[2, 1] = 1.0 / tv
    A[2, 2] = -1.0 / tv
    A[3, 1] = _C1 / tr
    A[3, 2] = _C2 / tr
    A[3, 3] = -1.0 / tr
    B[1, 1] = math.sqrt(2.0 / tv)
    # w: the same with tau_w; z_q lags w_hat by tau_q
    A[4, 4] = -1.0 / tw
    A[5, 4] = 1.0 / tw
    A[5, 5] = -1.0 / tw
    A[6, 4] = _C1 / tq
    A[6, 5] = _C2 / tq
    A[6, 6] = -1.0 / tq
    B[4, 2] = math.sqrt(2.0 / tw)
    # p: first order with tau_p = 4b/(pi V)
    A[7, 7] = -1.0 / tq
    B[7, 3] = math.sqrt(2.0 / tq)
    return A, B


@njit(nrt=True)
def dryden_output_matrix(sigma_u, sigma_v, sigma_w, L_w, b):
    """Output matrix C: (u_g, v_g, w_g, p_g, q_g, r_g) = C x.  Independent of V.

    sigma_p^2 = sigma_w^2 * 0.1 pi^2 (pi/(4b))^(1/3) / (b L_w^(2/3)) is the variance of the
    8785C p_g filter (the integral of Phi_p).  The minus sign on q_g and plus on r_g are the
    air-rotation convention of the module docstring.
    """
    C = np.zeros((6, 8))
    sigma_p = sigma_w * math.sqrt(0.1 * math.pi ** 2 * (math.pi / (4.0 * b)) ** (1.0 / 3.0)
                                  / (b * L_w ** (2.0 / 3.0)))
    kq = math.pi / (4.0 * b)  # 1/(V tau_q)
    kr = math.pi / (3.0 * b)  # 1/(V tau_r)
    C[0, 0] = sigma_u
    C[1, 1] = sigma_v * _C1
    C[1, 2] = sigma_v * _C2
    C[2, 4] = sigma_w * _C1
    C[2, 5] = sigma_w * _C2
    C[3, 7] = sigma_p
    C[4, 4] = -sigma_w * kq * _C1
    C[4, 5] = -sigma_w * kq * _C2
    C[4, 6] = sigma_w * kq
    C[5, 1] = sigma_v * kr * _C1
    C[5, 2] = sigma_v * kr * _C2
    C[5, 3] = -sigma_v * kr
    return C


@njit(nrt=True)
def _van_loan_exact(A, B, dt):
    """Exact Phi = e^{A dt} and Q = int_0^dt e^{As} B B^T e^{A^T s} ds.

    Van Loan's block exponential exp([[-A, BB^T], [0, A^T]] h) on h = dt/2^s with the 1-norm of
    the block <= 0.5 (Taylor series, stopped at round-off), then s doublings.  Doubling adds
    positive semidefinite terms, so it stays accurate for dt much larger than the time constants,
    where the growing e^{-A dt} block of the plain van Loan form would cost precision.
    """
    n = A.shape[0]
    W = _matmul_bt(B, B)
    M = np.zeros((2 * n, 2 * n))
    for i in range(n):
        for j in range(n):
            M[i, j] = -A[i, j] * dt
            M[i, n + j] = W[i, j] * dt
            M[n + i, n + j] = A[j, i] * dt
    norm = 0.0
    for j in range(2 * n):
        col = 0.0
        for i in range(2 * n):
            col += abs(M[i, j])
        norm = max(norm, col)
    s = 0
    if norm > 0.5:
        s = int(math.ceil(math.log2(norm / 0.5)))
    scale = 0.5 ** s
    for i in range(2 * n):
        for j in range(2 * n):
            M[i, j] *= scale
    E = np.eye(2 * n)
    T = np.eye(2 * n)
    for k in range(1, 40):
        T = _matmul(T, M) / k
        tmax = 0.0
        for i in range(2 * n):
            for j in range(2 * n):
                E[i, j] += T[i, j]
                tmax = max(tmax, abs(T[i, j]))
        if tmax < 1e-18:
            break
    Phi = np.ascontiguousarray(E[n:, n:].T)
    Q = _matmul(Phi, np.ascontiguousarray(E[:n, n:]))
    for _ in range(s):
        Q = Q + _matmul_bt(_matmul(Phi, Q), Phi)
        Phi = _matmul(Phi, Phi)
    for i in range(n):  # symmetric by construction; remove round-off asymmetry
        for j in range(i + 1, n):
            m = 0.5 * (Q[i, j] + Q[j, i])
            Q[i, j] = m
            Q[j, i] = m
    return Phi, Q


@njit(nrt=True)
def dryden_discrete(V, L_u, L_v, L_w, b, dt):
    """Exact discrete model for a step dt: (Phi, Q_d) with x_{k+1} = Phi x_k + w_k, w_k ~ N(0, Q_d).

    Phi = e^{A dt}; Q_d is the covariance of the continuous unit white noise integrated through
    the filters over one step (not a zero-order hold of sampled noise), so the sample statistics
    do not depend on dt.  Q_d is block diagonal over the channels u, v, w, p.
    """
    A, B = dryden_continuous(V, L_u, L_v, L_w, b)
    return _van_loan_exact(A, B, dt)


@njit(nrt=True)
def psd_cholesky(Q):
    """Lower-triangular G with G G^T = Q for a symmetric positive semidefinite Q.

    For small dt the per-channel blocks of Q_d have eigenvalues spread like dt, dt^3, dt^5, so a
    pivot can sink below round-off (or go slightly negative); such a pivot is set to zero with
    its column, which changes G G^T only at round-off level.  A block-diagonal Q gives a
    block-diagonal G, which keeps the noise channels independent.
    """
    n = Q.shape[0]
    G = np.zeros((n, n))
    for j in range(n):
        d = Q[j, j]
        for k in range(j):
            d -= G[j, k] * G[j, k]
        # the pivot is a difference of terms of size Q_jj: below ~1e4 eps of that it is noise
        if d <= 1e-12 * Q[j, j]:
            continue
        g = math.sqrt(d)
        G[j, j] = g
        for i in range(j + 1, n):
            s = Q[i, j]
            for k in range(j):
                s -= G[i, k] * G[j, k]
            G[i, j] = s / g
    return G


@njit(nrt=True)
def dryden_stationary_covariance(L_u, L_v, L_w, b):
    """Stationary covariance P of the 8 states (A P + P A^T + B B^T = 0).

    Independent of V (the states are spatial quantities), so it is evaluated at V = 1 as the
    noise covariance of one step of 64 slowest time constants, where e^{A dt} < 1e-24.
    """
    tmax = max(max(L_u, L_v), max(L_w, 4.0 * b / math.pi))
    A, B = dryden_continuous(1.0, L_u, L_v, L_w, b)
    _, P = _van_loan_exact(A, B, 64.0 * tmax)
    return P


@njit(nrt=True)
def dryden_discretize(V, L_u, L_v, L_w, sigma_u, sigma_v, sigma_w, b, dt, v_min):
    """(Phi, G, C) for one step: x_{k+1} = Phi x_k + G nu_k, gust_k = C x_k, nu_k ~ N(0, I_8).

    V is the airspeed relative to the air mass (ft/s); it is floored at v_min > 0 (frozen-field
    limit, module docstring).  All lengths in ft, sigmas in ft/s, dt in s.
    """
    Ve = max(V, v_min)
    Phi, Q = dryden_discrete(Ve, L_u, L_v, L_w, b, dt)
    G = psd_cholesky(Q)
    C = dryden_output_matrix(sigma_u, sigma_v, sigma_w, L_w, b)
    return Phi, G, C


@njit(nrt=True)
def dryden_run(x, Phi, G, C, nu):
    """Advance the state over len(nu) steps; returns the gusts after each step, shape (n, 6).

    ``x`` (8,) is updated in place; ``nu`` (n, 8) holds standard-normal samples.  Row k of the
    output is C x_{k+1}.  Adding 0.0 turns a -0.0 from a zero intensity into +0.0.
    """
    n = nu.shape[0]
    ns = x.shape[0]
    no = C.shape[0]
    y = np.empty((n, no))
    xn = np.empty(ns)
    for k in range(n):
        for i in range(ns):
            s = 0.0
            for j in range(ns):
                s += Phi[i, j] * x[j]
            for j in range(i + 1):  # G is lower triangular
                s += G[i, j] * nu[k, j]
            xn[i] = s
        for i in range(ns):
            x[i] = xn[i]
        for i in range(no):
            s = 0.0
            for j in range(ns):
                s += C[i, j] * x[j]
            y[k, i] = s + 0.0
    return y


# --------------------------------------------------------------------------- convenience class
class DrydenTurbulence:
    """Seeded Dryden turbulence generator (MIL-F-8785C filters, model-notes 9.2).

    Parameters
    ----------
    dt : time step, s (> 0).  The discretisation is exact, so dt only sets the sampling.
    seed : int, ``numpy.random.SeedSequence`` or None (fresh entropy, kept in
        ``seed_sequence`` so the run can be repeated).  Four generators, one per noise channel
        (u, v, w, p), are spawned from one SeedSequence, so a seed value gives bit-identical
        gusts and the channels are independent.  (A SeedSequence *object* spawns new children
        each time it is used, as numpy intends; pass the seed value to repeat a run.)
        The turbulence seed is separate from any other random input of a simulation.
    severity, w20_fps : altitude-dependent intensities through :func:`dryden_parameters`.
    sigmas : (sigma_u, sigma_v, sigma_w) in ft/s; fixes the intensities (overrides severity).
    scale_lengths : (L_u, L_v, L_w) in ft; fixes the scale lengths (otherwise from altitude).
    h_agl_ft : default height above ground for :meth:`step` when it is given none.
    b_ft : rotor-size length b of the p/q/r filters, ft; default 2 * rotor_radius_ft [R].
    rotor_radius_ft : main-rotor radius, ft; default the built-in AH-1G's (Table J-1, 22 ft).
        :meth:`for_aircraft` takes it from a loaded configuration.
    v_min_fps : airspeed floor of the frozen-field filters (default 10 ft/s), see module docstring.
    enabled : off gives exact zeros, freezes the state and consumes no random numbers.
    stationary_start : draw the initial state from the stationary distribution (default), so the
        statistics hold from the first step; False starts from rest.

    Gusts are in turbulence axes, taken aligned with the body axes (customary when the Dryden
    model is driven by the airspeed V; the 8785C low-altitude model strictly uses mean-wind axes).
    Combine them as: air-relative velocity = body velocity - (u_g, v_g, w_g), air-relative rates
    = body rates - (p_g, q_g, r_g) (module docstring, "Sign of the rate gusts").
    """

    gust_names = GUST_NAMES
    state_names = STATE_NAMES
    input_names = INPUT_NAMES
    _CHUNK = 1024  # rows of noise drawn per refill; fixed, so the stream never depends on use

    def __init__(self, dt, *, seed=None, severity=None, w20_fps=None, sigmas=None,
                 scale_lengths=None, h_agl_ft=None, b_ft=None, rotor_radius_ft=None,
                 v_min_fps=DEFAULT_V_MIN_FPS, enabled=True, stationary_start=True):
        self.dt = _positive("dt", dt, "a finite time step > 0 (s)")
        self.v_min_fps = _positive("v_min_fps", v_min_fps, "a finite airspeed floor > 0 (ft/s)")
        if b_ft is None:
            if rotor_radius_ft is None:
                from helidyn.config.loader import load_aircraft  # only when needed
                rotor_radius_ft = load_aircraft().main_rotor.radius
            self.b_ft = 2.0 * _positive("rotor_radius_ft", rotor_radius_ft,
                                        "a finite rotor radius > 0 (ft)")
        else:
            self.b_ft = _positive("b_ft", b_ft, "a finite rotor-size length > 0 (ft)")
        self._sigmas = None if sigmas is None else _triple(
            "sigmas", sigmas, _nonneg, "a finite intensity >= 0 (ft/s)")
        self._lengths = None if scale_lengths is None else _triple(
            "scale_lengths", scale_lengths, _positive, "a finite scale length > 0 (ft)")
        self._h_default = None if h_agl_ft is None else _real(
            "h_agl_ft", h_agl_ft, "a finite height above ground in ft")
        self._severity = severity
        self._w20 = w20_fps
        _resolve_severity(severity)  # fail early on an unknown name
        if w20_fps is not None:
            _nonneg("w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
        if self._sigmas is None or self._lengths is None:
            if severity is None and w20_fps is None:
                raise _invalid("severity", severity,
                               "give sigmas and scale_lengths, or a severity / w20_fps for "
                               "the altitude-dependent values")
            if self._h_default is not None:
                self._resolve(self._h_default)  # fail early, e.g. a POE row missing aloft
        self.enabled = bool(enabled)
        self.stationary_start = bool(stationary_start)
        if isinstance(seed, np.random.SeedSequence):
            self.seed_sequence = seed
        else:
            self.seed_sequence = np.random.SeedSequence(seed)
        self._children = self.seed_sequence.spawn(4)
        self._cache_key = None
        self._cache_c_key = None
        self.reset()

    @classmethod
    def for_aircraft(cls, aircraft, dt, **kwargs) -> "DrydenTurbulence":
        """Generator with b = 2R of a loaded configuration (``aircraft.main_rotor.radius``)."""
        kwargs.setdefault("rotor_radius_ft", aircraft.main_rotor.radius)
        return cls(dt, **kwargs)

    # ---- parameters
    def _resolve(self, h_agl_ft) -> DrydenParameters:
        if self._sigmas is not None and self._lengths is not None:
            return DrydenParameters(*self._lengths, *self._sigmas)
        h = self._h_default if h_agl_ft is None else h_agl_ft
        if h is None:
            raise _invalid("h_agl_ft", h_agl_ft, "a finite height above ground in ft (needed "
                                                 "for altitude-dependent turbulence)")
        p = dryden_parameters(h, self._w20, self._severity)
        L = p[:3] if self._lengths is None else self._lengths
        s = p[3:] if self._sigmas is None else self._sigmas
        return DrydenParameters(*L, *s)

    def parameters(self, h_agl_ft=None) -> DrydenParameters:
        """Scale lengths and intensities in use at h_agl_ft (ft AGL)."""
        return self._resolve(h_agl_ft)

    def _matrices(self, V, p):
        Ve = max(V, self.v_min_fps)
        key = (Ve, p.L_u, p.L_v, p.L_w, self.b_ft, self.dt)
        if key != self._cache_key:
            Phi, Q = dryden_discrete(Ve, p.L_u, p.L_v, p.L_w, self.b_ft, self.dt)
            self._Phi, self._G = Phi, psd_cholesky(Q)
            self._cache_key = key
        ckey = (p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
        if ckey != self._cache_c_key:
            self._C = dryden_output_matrix(p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
            self._cache_c_key = ckey
        return self._Phi, self._G, self._C

    # ---- noise stream
    def reset(self, seed=None):
        """Back to the initial state and the start of the noise streams (or a new seed)."""
        if seed is not None:
            self.seed_sequence = (seed if isinstance(seed, np.random.SeedSequence)
                                  else np.random.SeedSequence(seed))
            self._children = self.seed_sequence.spawn(4)
        # generate_state is pure, so rebuilding from the same children restarts each stream
        self._rngs = [np.random.Generator(np.random.PCG64(c)) for c in self._children]
        self._buf = np.empty((0, N_STATES))
        self._pos = 0
        self._x = np.zeros(N_STATES)
        self._need_init = self.stationary_start
        self.n_steps = 0

    def _noise(self, n):
        """n rows of N(0, I_8): columns 0 / 1-3 / 4-6 / 7 from the u / v / w / p generators."""
        out = np.empty((n, N_STATES))
        filled = 0
        while filled < n:
            if self._pos == self._buf.shape[0]:
                buf = np.empty((self._CHUNK, N_STATES))
                for rng, cols in zip(self._rngs, CHANNEL_STATES.values()):
                    buf[:, cols[0]:cols[-1] + 1] = rng.standard_normal((self._CHUNK, len(cols)))
                self._buf, self._pos = buf, 0
            take = min(n - filled, self._buf.shape[0] - self._pos)
            out[filled:filled + take] = self._buf[self._pos:self._pos + take]
            self._pos += take
            filled += take
        return out

    def _initialise(self, p):
        # One noise row sets the state from the stationary distribution (V-independent).
        P = dryden_stationary_covariance(p.L_u, p.L_v, p.L_w, self.b_ft)
        self._x = psd_cholesky(P) @ self._noise(1)[0]
        self._need_init = False

    # ---- stepping
    def _check_v(self, V):
        return _nonneg("V", V, "a finite airspeed magnitude >= 0 (ft/s), relative to the "
                               "(mean) air mass")

    def step(self, V, h_agl=None) -> np.ndarray:
        """Advance one step dt at airspeed V (ft/s) and height h_agl (ft AGL); return the gusts.

        Returns (u_g, v_g, w_g, p_g, q_g, r_g) in ft/s and rad/s at the end of the step.  V is the
        speed relative to the mean air mass, without the gust (avoids an algebraic loop);
        below ``v_min_fps`` the floor is used.
        """
        V = self._check_v(V)
        if not self.enabled:
            return np.zeros(N_OUTPUTS)
        p = self._resolve(h_agl)
        Phi, G, C = self._matrices(V, p)
        if self._need_init:
            self._initialise(p)
        y = dryden_run(self._x, Phi, G, C, self._noise(1))
        self.n_steps += 1
        return y[0]

    def run(self, n_steps, V, h_agl=None) -> np.ndarray:
        """``n_steps`` steps at constant V and h; bit-identical to as many :meth:`step` calls."""
        n = int(n_steps)
        if n != n_steps or n < 0:
            raise _invalid("n_steps", n_steps, "an integer >= 0")
        V = self._check_v(V)
        if not self.enabled:
            return np.zeros((n, N_OUTPUTS))
        p = self._resolve(h_agl)
        Phi, G, C = self._matrices(V, p)
        if self._need_init and n > 0:
            self._initialise(p)
        y = dryden_run(self._x, Phi, G, C, self._noise(n))
        self.n_steps += n
        return y

    @property
    def state(self) -> np.ndarray:
        """Copy of the 8 filter states (order ``state_names``)."""
        return self._x.copy()

    # ---- linearisation
    def state_space(self, V, h_agl=None):
        """Continuous-time disturbance model (A, B, C) at airspeed V (ft/s), height h (ft AGL).

        dx/dt = A x + B eta, gust = C x (D = 0), eta unit-intensity white noise (4 channels,
        ``input_names``), gust order ``gust_names``.  In a linear aircraft model the gust enters
        as a perturbation of the air-relative state: u_air = u - u_g, ..., q_air = q - q_g, so
        the aircraft's disturbance matrix is minus its velocity/rate derivative columns times C.
        V is floored at ``v_min_fps`` as in :meth:`step`.
        """
        V = self._check_v(V)
        p = self._resolve(h_agl)
        A, B = dryden_continuous(max(V, self.v_min_fps), p.L_u, p.L_v, p.L_w, self.b_ft)
        C = dryden_output_matrix(p.sigma_u, p.sigma_v, p.sigma_w, p.L_w, self.b_ft)
        return A, B, C
