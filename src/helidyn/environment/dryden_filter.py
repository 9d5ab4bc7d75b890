"""Dryden shaping filters of MIL-F-8785C as one state-space model, and their exact discretisation.

The compiled numeric core of the Dryden turbulence model (docs/equations 9.2); the scale lengths
and intensities it takes come from :mod:`helidyn.environment.dryden_spec`, the seeded stepper is
:class:`helidyn.environment.turbulence.DrydenTurbulence`.  Units throughout: ft, ft/s, s, rad.

Shaping filters
---------------
u first order; v, w second order; p, q, r with a rotor-size length b: the MIL-F-8785C Dryden
forms.  8785B, which TM-84281 cites, appears to share these spectral shapes (docs/equations 9.2).
They are *not* the MIL-HDBK-1797 forms, which use halved v/w scale lengths with modified
filters; never mix the two.

State-space realization and noise normalisation
-----------------------------------------------
The filters are realised as one 8-state linear system driven by four independent white noises
of *unit* intensity, E[eta(t) eta(t')^T] = I delta(t - t') (two-sided PSD 1).  The pi-form gains
of the spec, e.g. sigma sqrt(2L/(pi V)), give variance sigma^2 only for noise of intensity pi
(the "pi trap"); here the sqrt(pi) is absorbed so that every state has unit stationary variance
and sigma sits in the output matrix::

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
dt is.  That general computation (:func:`dryden_discrete`) is the reference; the simulation's, every
step (:func:`dryden_discrete_cholesky`), gives the same Phi and G to round-off per channel: closed
forms, and for Q_d of v and w the Taylor series of its Lyapunov equation on a short step, doubled up.

Sign of the rate gusts
----------------------
All six gust components describe the motion of the air, in turbulence axes (aligned with the
body axes): (u_g, v_g, w_g) is the air velocity, (p_g, q_g, r_g) the air's angular velocity with
Etkin's definitions p_g = dw_g/dy, q_g = -dw_g/dx, r_g = dv_g/dx (frozen field: d/dx = (1/V) d/dt).
So every component is combined with the aircraft motion the same way::

    velocity of point P relative to the air = (V_B - V_g) + (omega_B - omega_g) x r_P
    air-relative rates fed to rotor / tail / fuselage = (p_B - p_g, q_B - q_g, r_B - r_g)

The Dryden model carries only these gradients (of w along x and y, of v along x); applying them
as a rigid rotation through the omega x r transfer of docs/equations 0.3 is the usual
approximation.  With a frozen ramp w_g = k x the tail then sees exactly the field's
k * (tail arm), which the test suite checks.  This makes H_q = -(s/V)/(1 + 4bs/(pi V)) H_w and
H_r = +(s/V)/(1 + 3bs/(pi V)) H_v (the general form in docs/equations 9.2 carries -/+).  A caller who
wants the "equivalent body rate" convention (gust rates *added* to the body rates) negates
(p_g, q_g, r_g).  JSBSim uses + for both q and r, i.e. a different convention.
"""

from __future__ import annotations

import math

import numpy as np

from helidyn._jit import njit

__all__ = [
    "N_STATES",
    "N_INPUTS",
    "N_OUTPUTS",
    "STATE_NAMES",
    "INPUT_NAMES",
    "GUST_NAMES",
    "CHANNEL_STATES",
    "dryden_continuous",
    "dryden_output_matrix",
    "dryden_discrete",
    "psd_cholesky",
    "dryden_stationary_covariance",
    "dryden_discretize",
    "dryden_run",
    "dryden_discrete_cholesky",
    "dryden_initial_state",
    "dryden_step",
]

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
    independent channel (u, v, w, p).  The MIL-F-8785C filters of docs/equations 9.2, realised with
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
    sigma_p = sigma_w * math.sqrt(0.1 * math.pi**2 * (math.pi / (4.0 * b)) ** (1.0 / 3.0) / (b * L_w ** (2.0 / 3.0)))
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
    scale = 0.5**s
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
    limit, :mod:`helidyn.environment.turbulence`).  All lengths in ft, sigmas in ft/s, dt in s.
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
    output is C x_{k+1} (:func:`dryden_step`).  Adding 0.0 turns a -0.0 from a zero intensity into +0.0.
    """
    n = nu.shape[0]
    y = np.empty((n, C.shape[0]))
    xn = np.empty(x.shape[0])
    for k in range(n):
        dryden_step(x, Phi, G, C, nu[k], xn, y[k])
    return y


# ------------------------------------------------------------------ the per-step discretisation
# (dryden_discrete_cholesky).  Notation of the 3-state channels (v, w): a = V/L the rate of the two
# cascaded lags, c = 1/tau the rate of the z lag, A = [[-a, 0, 0], [a, -a, 0], [c C1, c C2, -c]],
# noise gain B = sqrt(2a) e_1.  The impulse response of the block is g(s) = e^{As} B.

#: below this argument _psi1 sums its Taylor series instead of the closed form
_PSI1_SERIES_BELOW = 1.0
#: the covariance series of _lag_cascade_q_series runs on a step with |A|_1 h at most this
_Q_SERIES_RHO = 0.5


@njit
def _phi1n(x):
    """int_0^1 e^{-x u} du = (1 - e^{-x})/x for x >= 0 (1 at x = 0).

    -expm1(-x) is accurate to an ulp or two for every x and the quotient adds one rounding, so the
    function is accurate to a few ulps from 0 to infinity without a series near 0.
    """
    if x == 0.0:
        return 1.0
    return -math.expm1(-x) / x


@njit
def _psi1(x):
    """int_0^1 u e^{-x u} du = (1 - (1 + x) e^{-x})/x^2 for x >= 0 (1/2 at x = 0).

    The closed form subtracts (1 + x) e^{-x} from 1, which costs (1 + x) e^{-x} / (1 - (1 + x) e^{-x})
    ulps: 2.8 at x = 1, but 2/x^2 as x -> 0.  Below x = 1 the Taylor series
    sum_n (-x)^n / (n! (n + 2)) is summed instead: alternating, its terms fall at least by the
    factor x/(n + 1), so it loses nothing to cancellation and has converged to 1e-17 of the sum
    after at most 19 terms (at x = 1; 8 at x = 0.02).
    """
    if x >= _PSI1_SERIES_BELOW:
        return (-math.expm1(-x) - x * math.exp(-x)) / (x * x)
    s = 0.5
    t = 1.0
    n = 0
    while n < 40:
        n += 1
        t *= -x / n
        d = t / (n + 2)
        s += d
        if abs(d) <= 1e-17 * s:
            break
    return s


@njit
def _lag_cascade_phi(a, c, h):
    """The nonzero entries (f11 = f22, f21, f33, f31, f32) of e^{A h} for a 3-state channel.

    The cascade of two equal lags gives e^{-ah} on the diagonal and a h e^{-ah} below it.  The z lag
    is driven by c (C1 x1 + C2 x2) with x1 = e^{-ar}, x2 = a r e^{-ar} (response to x1(0) = 1) or
    x2 = e^{-ar} (to x2(0) = 1), so f31 = c (C1 I0 + C2 a I1) and f32 = c C2 I0 with the convolutions
    I0 = int_0^h e^{-c(h-r)} e^{-ar} dr and I1 = int_0^h e^{-c(h-r)} r e^{-ar} dr.  Factoring out
    the slower of the two exponentials leaves functions of x = |c - a| h >= 0 only:
    a <= c: I0 = h e^{-ah} phi1(x), I1 = h^2 e^{-ah} (phi1(x) - psi1(x));
    a > c:  I0 = h e^{-ch} phi1(x), I1 = h^2 e^{-ch} psi1(x)
    (phi1 = :func:`_phi1n`, psi1 = :func:`_psi1`; phi1 - psi1 = int_0^1 (1 - u) e^{-xu} du, a
    difference of at most a factor 2 cancellation).  x = 0 (c == a) is the confluent case
    h e^{-ah}, h^2 e^{-ah}/2 without a special branch, and nothing overflows for any h.
    """
    ea = math.exp(-a * h)
    ec = math.exp(-c * h)
    if a <= c:
        x = (c - a) * h
        p1 = _phi1n(x)
        i0 = h * ea * p1
        i1 = h * ea * h * (p1 - _psi1(x))  # (h e^{-ah}) first: no inf * 0 for a huge h
    else:
        x = (a - c) * h
        i0 = h * ec * _phi1n(x)
        i1 = h * ec * h * _psi1(x)
    return ea, a * h * ea, ec, c * (_C1 * i0 + _C2 * a * i1), c * _C2 * i0


@njit
def _lag_cascade_q_series(a, c, h):
    """Q(h) = int_0^h g g^T ds of a 3-state channel by its Taylor series, for |A|_1 h <= 1/2.

    Q solves dQ/dh = A Q + Q A^T + B B^T with Q(0) = 0, so Q(h) = sum_k T_k with T_1 = h B B^T and
    T_{k+1} = h (A T_k + T_k A^T)/(k + 1); the six entries (q11, q21, q22, q31, q32, q33) of the
    symmetric T_k follow from the lower-triangular A in a few operations.  The operator norm of
    X -> A X + X A^T is at most 2 |A|_1, so term k+1 is at most 1/(k + 1) of term k, and every
    entry's terms carry the couplings it needs (q33 two factors of c), so each entry converges
    relative to itself; the sum stops when every entry's term is below 1e-17 of its sum (at most
    about 20 terms at |A|_1 h = 1/2, 12 at the usual 0.01 s step).
    """
    p = c * _C1
    q = c * _C2
    ac = a + c
    t11 = 2.0 * a * h
    t21 = t22 = t31 = t32 = t33 = 0.0
    q11, q21, q22, q31, q32, q33 = t11, 0.0, 0.0, 0.0, 0.0, 0.0
    k = 1
    while k < 60:
        k += 1
        f = h / k
        n11 = f * (-2.0 * a * t11)
        n21 = f * (a * t11 - 2.0 * a * t21)
        n22 = f * (2.0 * a * (t21 - t22))
        n31 = f * (p * t11 + q * t21 - ac * t31)
        n32 = f * (p * t21 + q * t22 + a * t31 - ac * t32)
        n33 = f * (2.0 * (p * t31 + q * t32 - c * t33))
        t11, t21, t22, t31, t32, t33 = n11, n21, n22, n31, n32, n33
        q11, q21, q22, q31, q32, q33 = q11 + t11, q21 + t21, q22 + t22, q31 + t31, q32 + t32, q33 + t33
        done = abs(t11) <= 1e-17 * abs(q11) and abs(t21) <= 1e-17 * abs(q21) and abs(t22) <= 1e-17 * abs(q22)
        done = done and abs(t31) <= 1e-17 * abs(q31) and abs(t32) <= 1e-17 * abs(q32)
        if k >= 4 and done and abs(t33) <= 1e-17 * abs(q33):
            break
    return q11, q21, q22, q31, q32, q33


@njit
def _lag_cascade(a, c, h, o, Phi, G):
    """Phi = e^{A h} and G = chol(Q_d) of one 3-state channel into rows/columns o..o+2 of Phi, G.

    Q_d is summed by :func:`_lag_cascade_q_series` on h0 = h/2^s with |A|_1 h0 <= 1/2 and doubled
    back up, Q(2t) = Q(t) + Phi(t) Q(t) Phi(t)^T (a sum of positive semidefinite terms: no
    cancellation however long the step), with Phi(t) in closed form (:func:`_lag_cascade_phi`) on
    every level.  The 3 x 3 Cholesky factor is written out, with the pivot rule of
    :func:`psd_cholesky`.
    """
    h0 = h
    s = 0
    rho = 2.0 * a + _C1 * c  # |A|_1, the first column's sum
    while rho * h0 > _Q_SERIES_RHO and s < 1100:  # the bound: an infinite step gives NaN, not a hang
        h0 *= 0.5
        s += 1
    q11, q21, q22, q31, q32, q33 = _lag_cascade_q_series(a, c, h0)
    t = h0
    for _ in range(s):
        e, f21, f33, f31, f32 = _lag_cascade_phi(a, c, t)
        # the lower triangle of M = Phi Q (all that Phi Q Phi^T needs), then Q += M Phi^T
        m11 = e * q11
        m21 = f21 * q11 + e * q21
        m22 = f21 * q21 + e * q22
        m31 = f31 * q11 + f32 * q21 + f33 * q31
        m32 = f31 * q21 + f32 * q22 + f33 * q32
        m33 = f31 * q31 + f32 * q32 + f33 * q33
        q11 += m11 * e
        q21 += m21 * e
        q22 += m21 * f21 + m22 * e
        q31 += m31 * e
        q32 += m31 * f21 + m32 * e
        q33 += m31 * f31 + m32 * f32 + m33 * f33
        t += t
    e, f21, f33, f31, f32 = _lag_cascade_phi(a, c, h)
    Phi[o, o] = e
    Phi[o + 1, o] = f21
    Phi[o + 1, o + 1] = e
    Phi[o + 2, o] = f31
    Phi[o + 2, o + 1] = f32
    Phi[o + 2, o + 2] = f33
    # psd_cholesky of the block, written out
    g11 = g21 = g31 = g22 = g32 = 0.0
    if q11 > 1e-12 * q11:
        g11 = math.sqrt(q11)
        g21 = q21 / g11
        g31 = q31 / g11
    d = q22 - g21 * g21
    if d > 1e-12 * q22:
        g22 = math.sqrt(d)
        g32 = (q32 - g31 * g21) / g22
    d = q33 - g31 * g31 - g32 * g32
    G[o, o] = g11
    G[o + 1, o] = g21
    G[o + 2, o] = g31
    G[o + 1, o + 1] = g22
    G[o + 2, o + 1] = g32
    G[o + 2, o + 2] = math.sqrt(d) if d > 1e-12 * q33 else 0.0


@njit
def _first_order(a, h, o, Phi, G):
    """Phi = e^{-ah} and G = sqrt(1 - e^{-2ah}) of a 1-state channel (dx = -a x dt + sqrt(2a) deta).

    Q_d = 2a int_0^h e^{-2as} ds = -expm1(-2ah), accurate to an ulp for small and large a h alike.
    """
    Phi[o, o] = math.exp(-a * h)
    qd = -math.expm1(-2.0 * a * h)
    G[o, o] = math.sqrt(qd) if qd > 0.0 else 0.0


@njit
def dryden_discrete_cholesky(V, L_u, L_v, L_w, b, dt, Phi, G):
    """Phi = e^{A dt} and G = chol(Q_d) into the given (8, 8) arrays: what :func:`dryden_discrete`
    and :func:`psd_cholesky` give, channel by channel and without allocating.

    It runs once per step of a simulation with turbulence (the airspeed, and with it Phi, changes
    every step), so it solves each noise channel of the block-diagonal model (A, B of
    :func:`dryden_continuous`, the MIL-F-8785C filters of docs/equations 9.2) from its own structure
    rather than through the 16 x 16 van Loan exponential of :func:`_van_loan_exact`:

    * u and p (one state, dx = -a x dt + sqrt(2a) deta): Phi = e^{-a dt}, Q_d = 1 - e^{-2a dt}
      (expm1), G = sqrt(Q_d).
    * v and w (two equal lags a = V/L in cascade and the z lag c = 1/tau_r or 1/tau_q fed by
      C1 x1 + C2 x2): Phi in closed form from the convolution integrals of the lower-triangular
      A, written in (1 - e^{-x})/x and int_0^1 u e^{-xu} du of x = |c - a| dt so that it stays
      exact for c == a and c close to a and for small and large a dt (:func:`_lag_cascade_phi`);
      Q_d by the Taylor series of its Lyapunov equation dQ/dt = A Q + Q A^T + B B^T on a step with
      |A|_1 h <= 1/2, doubled back up with the closed-form Phi (:func:`_lag_cascade`), and its
      3 x 3 Cholesky factor written out.

    Both are exact up to round-off: Phi and G G^T agree with :func:`_van_loan_exact` (the reference)
    to 1e-14 of each channel block's largest entry over the speeds, lengths, spans and steps of use,
    at c == a and close to it, and G with psd_cholesky of its Q_d to the conditioning of the Cholesky
    factor (tests/unit/test_turbulence.py).  Pivots of Q_d below 1e-12 of the diagonal entry give a
    zero column, as in :func:`psd_cholesky`.  About a tenth of the cost of the blockwise van Loan
    computation it replaces.
    """
    for i in range(N_STATES):
        for j in range(N_STATES):
            Phi[i, j] = 0.0
            G[i, j] = 0.0
    # the rates as dryden_continuous forms them (1/tau)
    a_u = 1.0 / (L_u / V)
    a_v = 1.0 / (L_v / V)
    a_w = 1.0 / (L_w / V)
    c_q = 1.0 / (4.0 * b / (math.pi * V))  # 1/tau_q = 1/tau_p
    c_r = 1.0 / (3.0 * b / (math.pi * V))
    _first_order(a_u, dt, 0, Phi, G)
    _lag_cascade(a_v, c_r, dt, 1, Phi, G)
    _lag_cascade(a_w, c_q, dt, 4, Phi, G)
    _first_order(c_q, dt, 7, Phi, G)


@njit(nrt=True)
def dryden_initial_state(L_u, L_v, L_w, b, nu, x):
    """x = chol(P) nu: a draw of the 8 states from their stationary distribution (P from
    :func:`dryden_stationary_covariance`, V-independent); ``nu`` holds 8 standard-normal samples."""
    L = psd_cholesky(dryden_stationary_covariance(L_u, L_v, L_w, b))
    for i in range(x.shape[0]):
        acc = 0.0
        for j in range(i + 1):
            acc += L[i, j] * nu[j]
        x[i] = acc


@njit
def dryden_step(x, Phi, G, C, nu, xn, y):
    """One step in place: x <- Phi x + G nu, y = C x (the gusts after the step); ``xn`` is work space.

    The step of :func:`dryden_run`, allocation-free, for the compiled simulation loop.
    """
    ns = x.shape[0]
    for i in range(ns):
        s = 0.0
        for j in range(ns):
            s += Phi[i, j] * x[j]
        for j in range(i + 1):
            s += G[i, j] * nu[j]
        xn[i] = s
    for i in range(ns):
        x[i] = xn[i]
    for i in range(C.shape[0]):
        s = 0.0
        for j in range(ns):
            s += C[i, j] * x[j]
        y[i] = s + 0.0
