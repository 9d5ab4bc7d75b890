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


# the channel blocks (first state, size) of the block-diagonal discrete model: u, v, w, p
_BLOCK_START = (0, 1, 4, 7)
_BLOCK_SIZE = (1, 3, 3, 1)


@njit
def _block_matmul(a, b, m, out):
    """out[:m, :m] = a[:m, :m] @ b[:m, :m], skipping zero entries of ``a`` as :func:`_matmul` does."""
    for i in range(m):
        for j in range(m):
            out[i, j] = 0.0
        for k in range(m):
            aik = a[i, k]
            if aik != 0.0:
                for j in range(m):
                    out[i, j] += aik * b[k, j]


@njit(nrt=True)
def dryden_discrete_cholesky(V, L_u, L_v, L_w, b, dt, Phi, G):
    """Phi = e^{A dt} and G = chol(Q_d) into the given (8, 8) arrays: the work of
    :func:`dryden_discrete` and :func:`psd_cholesky` channel by channel.

    The discrete model is block diagonal over the four noise channels (u: 1 state, v: 3, w: 3,
    p: 1), so the 16 x 16 van Loan exponential of :func:`_van_loan_exact` splits into blocks of
    2, 6, 6 and 2.  The scaling (the 1-norm of the whole block matrix), the number of Taylor terms
    (the largest term over all blocks) and every product are those of the full computation, whose
    off-block terms are exact zeros, so the results are the same bits at about a tenth of the
    cost (tests/unit/test_turbulence.py compares the two).  It runs once per step of a simulation
    with turbulence, because the airspeed, and with it Phi, changes every step.
    """
    n = 8
    A, B = dryden_continuous(V, L_u, L_v, L_w, b)
    W = _matmul_bt(B, B)
    norm = 0.0  # the 1-norm of [[-A dt, W dt], [0, A^T dt]], summed as _van_loan_exact sums it
    for j in range(2 * n):
        col = 0.0
        for i in range(2 * n):
            if i < n and j < n:
                v = -A[i, j] * dt
            elif i < n:
                v = W[i, j - n] * dt
            elif j < n:
                v = 0.0
            else:
                v = A[j - n, i - n] * dt
            col += abs(v)
        norm = max(norm, col)
    s = 0
    if norm > 0.5:
        s = int(math.ceil(math.log2(norm / 0.5)))
    scale = 0.5**s
    nb = len(_BLOCK_START)
    M = np.zeros((nb, 6, 6))
    E = np.zeros((nb, 6, 6))
    T = np.zeros((nb, 6, 6))
    T2 = np.zeros((6, 6))
    for c in range(nb):
        o, m = _BLOCK_START[c], _BLOCK_SIZE[c]
        for i in range(m):
            E[c, i, i] = 1.0
            E[c, m + i, m + i] = 1.0
            T[c, i, i] = 1.0
            T[c, m + i, m + i] = 1.0
            for j in range(m):
                M[c, i, j] = (-A[o + i, o + j] * dt) * scale
                M[c, i, m + j] = (W[o + i, o + j] * dt) * scale
                M[c, m + i, m + j] = (A[o + j, o + i] * dt) * scale
    for k in range(1, 40):
        tmax = 0.0
        for c in range(nb):
            m2 = 2 * _BLOCK_SIZE[c]
            _block_matmul(T[c], M[c], m2, T2)
            for i in range(m2):
                for j in range(m2):
                    t = T2[i, j] / k
                    T[c, i, j] = t
                    E[c, i, j] += t
                    tmax = max(tmax, abs(t))
        if tmax < 1e-18:
            break
    P = np.zeros((6, 6))
    Q = np.zeros((6, 6))
    X = np.zeros((6, 6))
    Y = np.zeros((6, 6))
    for i in range(n):
        for j in range(n):
            Phi[i, j] = 0.0
            G[i, j] = 0.0
    for c in range(nb):
        o, m = _BLOCK_START[c], _BLOCK_SIZE[c]
        for i in range(m):
            for j in range(m):
                P[i, j] = E[c, m + j, m + i]
                X[i, j] = E[c, i, m + j]
        _block_matmul(P, X, m, Q)
        for _ in range(s):
            _block_matmul(P, Q, m, X)  # Phi Q
            for i in range(m):
                for j in range(m):
                    acc = 0.0
                    for kk in range(m):
                        acc += X[i, kk] * P[j, kk]
                    Y[i, j] = acc
            for i in range(m):
                for j in range(m):
                    Q[i, j] = Q[i, j] + Y[i, j]
            _block_matmul(P, P, m, X)
            for i in range(m):
                for j in range(m):
                    P[i, j] = X[i, j]
        for i in range(m):
            for j in range(i + 1, m):
                h = 0.5 * (Q[i, j] + Q[j, i])
                Q[i, j] = h
                Q[j, i] = h
        for i in range(m):
            for j in range(m):
                Phi[o + i, o + j] = P[i, j]
        # psd_cholesky of the block (its off-block entries are exact zeros)
        for j in range(m):
            d = Q[j, j]
            for kk in range(j):
                d -= G[o + j, o + kk] * G[o + j, o + kk]
            if d <= 1e-12 * Q[j, j]:
                continue
            g = math.sqrt(d)
            G[o + j, o + j] = g
            for i in range(j + 1, m):
                acc = Q[i, j]
                for kk in range(j):
                    acc -= G[o + i, o + kk] * G[o + j, o + kk]
                G[o + i, o + j] = acc / g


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
