"""Tests of the Dryden turbulence model (helidyn.environment.turbulence, dryden_filter,
dryden_spec and wind; docs/equations 9.2).

The reference for every statistical check is the closed-form MIL-F-8785C spectra written out
below, independently of the state-space realisation.  One-sided spectra per rad/s are used,
Phi(omega) with int_0^inf Phi d omega = variance, omega = Omega V.

Statistical sizing: a stationary Gaussian record of length T has, for the zero-mean variance
estimate s^2 = mean(y^2), Var(s^2) = (2/T) int R(t)^2 dt = 2 sigma^4 / N_eff with
N_eff = T sigma^4 / (pi int_0^inf Phi^2 d omega) (Parseval).  For u this is T/tau_u.
Intervals are +-Z_SIGMA standard deviations of the estimator (Z_SIGMA = 4.5: with a few hundred
comparisons the chance of a false failure for an arbitrary seed is below 1e-3; the seeds are
fixed, so the tests are deterministic).  The runs start from the stationary distribution
(stationary_start), so no warm-up is discarded.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate as si
import scipy.linalg as sl
import scipy.signal as ss

from helidyn.environment import dryden_filter as filt
from helidyn.environment import dryden_spec as spec
from helidyn.environment import wind
from helidyn.environment.dryden_spec import dryden_parameters
from helidyn.environment.turbulence import DrydenTurbulence
from helidyn.units import FPS_PER_KT

Z_SIGMA = 4.5
V = 100.0  # ft/s
LEN = (300.0, 200.0, 100.0)  # L_u, L_v, L_w (ft): distinct, so a mix-up shows
SIG = (5.0, 4.0, 3.0)  # sigma_u, sigma_v, sigma_w (ft/s)
B_FT = 44.0  # 2R of the AH-1G
DT = 0.05
N_STEPS = 2**20  # 52 429 s: about 17 000 correlation times of u
SEED = 20240611
IDX = {name: i for i, name in enumerate(filt.GUST_NAMES)}


# ----------------------------------------------------------------- closed-form 8785C spectra
def phi_u(w, s=SIG[0], L=LEN[0], v=V):
    return s**2 * 2 * L / (math.pi * v) / (1 + (L * w / v) ** 2)


def phi_vw(w, s, L, v=V):
    x = (L * w / v) ** 2
    return s**2 * L / (math.pi * v) * (1 + 3 * x) / (1 + x) ** 2


def phi_p(w, sw=SIG[2], Lw=LEN[2], b=B_FT, v=V):
    return sw**2 * 0.8 / v * (math.pi / (4 * b)) ** (1 / 3) / Lw ** (2 / 3) / (1 + (4 * b * w / (math.pi * v)) ** 2)


def phi_q(w, b=B_FT, v=V):
    return (w / v) ** 2 / (1 + (4 * b * w / (math.pi * v)) ** 2) * phi_vw(w, SIG[2], LEN[2], v)


def phi_r(w, b=B_FT, v=V):
    return (w / v) ** 2 / (1 + (3 * b * w / (math.pi * v)) ** 2) * phi_vw(w, SIG[1], LEN[1], v)


SPECTRA = {
    "u_g": phi_u,
    "v_g": lambda w: phi_vw(w, SIG[1], LEN[1]),
    "w_g": lambda w: phi_vw(w, SIG[2], LEN[2]),
    "p_g": phi_p,
    "q_g": phi_q,
    "r_g": phi_r,
}


def _quad(f):
    return si.quad(f, 0.0, np.inf, limit=400, epsabs=0.0, epsrel=1e-10)[0]


VARIANCE = {k: _quad(f) for k, f in SPECTRA.items()}
PHI2 = {k: _quad(lambda w, f=f: f(w) ** 2) for k, f in SPECTRA.items()}


def n_eff(name, T):
    return T * VARIANCE[name] ** 2 / (math.pi * PHI2[name])


def h_pi(name, s, v=V):
    """The pi-form transfer functions of docs/equations 9.2 with the air-rotation signs."""
    su, sv, sw = SIG
    Lu, Lv, Lw = LEN

    def hvw(sig, L):
        T = L / v
        return sig * np.sqrt(L / (math.pi * v)) * (1 + math.sqrt(3) * T * s) / (1 + T * s) ** 2

    if name == "u_g":
        return su * np.sqrt(2 * Lu / (math.pi * v)) / (1 + Lu / v * s)
    if name == "v_g":
        return hvw(sv, Lv)
    if name == "w_g":
        return hvw(sw, Lw)
    if name == "p_g":
        return (
            sw
            * np.sqrt(0.8 / v)
            * (math.pi / (4 * B_FT)) ** (1 / 6)
            / (Lw ** (1 / 3) * (1 + 4 * B_FT / (math.pi * v) * s))
        )
    if name == "q_g":
        return -(s / v) / (1 + 4 * B_FT / (math.pi * v) * s) * hvw(sw, Lw)
    return (s / v) / (1 + 3 * B_FT / (math.pi * v) * s) * hvw(sv, Lv)


# channel (noise input) that drives each gust
DRIVER = {"u_g": 0, "v_g": 1, "w_g": 2, "p_g": 3, "q_g": 2, "r_g": 1}


def make(dt=DT, seed=SEED, **kw):
    kw.setdefault("sigmas", SIG)
    kw.setdefault("scale_lengths", LEN)
    kw.setdefault("b_ft", B_FT)
    return DrydenTurbulence(dt, seed=seed, **kw)


@pytest.fixture(scope="module")
def runs():
    """Long runs of the same duration at dt and dt/2 (about 1 s of CPU in all)."""
    return {
        DT: make(DT).run(N_STEPS, V),
        DT / 2: make(DT / 2, seed=SEED + 1).run(2 * N_STEPS, V),
    }


# ----------------------------------------------------------------- deterministic checks
CASES = [
    # V, L_u, L_v, L_w, b, dt
    (100.0, 300.0, 200.0, 100.0, 44.0, 0.05),
    (250.0, 1750.0, 1750.0, 1750.0, 44.0, 0.01),
    (10.0, 12.0, 12.0, 10.0, 44.0, 0.02),  # hover floor, L << tau_q V
    (80.0, 150.0, 3 * 30.0 / math.pi, 4 * 30.0 / math.pi, 30.0, 0.1),  # repeated poles
    (150.0, 40.0, 30.0, 20.0, 2.0, 2.0),  # dt far larger than every time constant
    (60.0, 900.0, 700.0, 500.0, 44.0, 1e-4),  # dt far smaller than every time constant
    (10.0, 1750.0, 1750.0, 1750.0, 44.0, 1e-5),  # Q_d so flat that numpy's Cholesky rejects it
]


def _van_loan_scipy(A, B, dt):
    n = A.shape[0]
    M = np.block([[-A, B @ B.T], [np.zeros((n, n)), A.T]]) * dt
    E = sl.expm(M)
    return E[n:, n:].T, E[n:, n:].T @ E[:n, n:]


@pytest.mark.parametrize("case", CASES)
def test_exact_discretisation_matches_expm_and_van_loan(case):
    v, Lu, Lv, Lw, b, dt = case
    A, B = filt.dryden_continuous(v, Lu, Lv, Lw, b)
    Phi, Q = filt.dryden_discrete(v, Lu, Lv, Lw, b, dt)
    np.testing.assert_allclose(Phi, sl.expm(A * dt), rtol=0, atol=1e-12)
    # The plain van Loan block contains e^{-A dt}, which overflows the reference itself once
    # dt is many time constants (e^{118} in case 4); there the Lyapunov identity is the check.
    if np.abs(np.diag(A)).max() * dt < 20.0:
        _, Qv = _van_loan_scipy(A, B, dt)
        np.testing.assert_allclose(Q, Qv, rtol=0, atol=1e-11 * np.abs(Qv).max())
    # Lyapunov identity Q_d = P - Phi P Phi^T (P: stationary covariance)
    P = sl.solve_continuous_lyapunov(A, -B @ B.T)
    if dt > 1e-3:  # at tiny dt the identity itself loses digits to cancellation
        np.testing.assert_allclose(Q, P - Phi @ P @ Phi.T, rtol=0, atol=1e-10 * np.abs(P).max())
    np.testing.assert_allclose(filt.dryden_stationary_covariance(Lu, Lv, Lw, b), P, rtol=0, atol=1e-10)
    # the noise factor reproduces Q_d, is lower triangular and keeps the channels separate
    G = filt.psd_cholesky(Q)
    np.testing.assert_allclose(G @ G.T, Q, rtol=0, atol=1e-13 * np.abs(Q).max())
    assert np.array_equal(G, np.tril(G))
    blocks = np.zeros((8, 8), dtype=bool)
    for cols in filt.CHANNEL_STATES.values():
        blocks[np.ix_(cols, cols)] = True
    assert np.all(G[~blocks] == 0.0) and np.all(Q[~blocks] == 0.0)


def test_discretisation_is_step_size_consistent():
    """Two half steps are exactly one full step (semigroup property of the exact realisation)."""
    Phi, Q = filt.dryden_discrete(V, *LEN, B_FT, DT)
    Ph, Qh = filt.dryden_discrete(V, *LEN, B_FT, DT / 2)
    np.testing.assert_allclose(Ph @ Ph, Phi, rtol=0, atol=1e-14)
    np.testing.assert_allclose(Qh + Ph @ Qh @ Ph.T, Q, rtol=0, atol=1e-15)


@pytest.mark.parametrize("omega", [0.01, 0.3, 1.0, 7.0, 60.0])
def test_realisation_reproduces_8785C_transfer_functions(omega):
    """C (j omega I - A)^-1 B equals sqrt(pi) times the pi-form H of docs/equations 9.2.

    The state space is driven by unit-intensity noise; the spec's pi-form gains need intensity
    pi, hence the sqrt(pi).  The signs of q_g and r_g (air rotation) are part of the check.
    """
    A, B, C = make().state_space(V)
    s = 1j * omega
    H = C @ np.linalg.solve(s * np.eye(8) - A, B)
    for name, i in IDX.items():
        for j in range(4):
            expect = math.sqrt(math.pi) * h_pi(name, s) if j == DRIVER[name] else 0.0
            assert abs(H[i, j] - expect) <= 1e-10 * abs(h_pi(name, s)) + 1e-300, (name, j)


def test_stationary_variances_equal_the_spectrum_integrals():
    """C P C^T: sigma_u^2, sigma_v^2, sigma_w^2 exactly, p/q/r equal to int Phi d omega."""
    P = filt.dryden_stationary_covariance(*LEN, B_FT)
    C = filt.dryden_output_matrix(*SIG, LEN[2], B_FT)
    var = np.diag(C @ P @ C.T)
    for name, i in IDX.items():
        assert var[i] == pytest.approx(VARIANCE[name], rel=1e-8), name
    assert var[:3] == pytest.approx([s**2 for s in SIG], rel=1e-12)


def test_rate_gust_sign_follows_frozen_field_ramp():
    """A frozen ramp w_g = k x (or v_g = k x) must change the tail's air-relative velocity
    exactly as the rate gust, combined as (body rate - gust rate), says it does.

    The aircraft flies at V along +x with no rotation.  At the c.g. the ramp gives
    w_g(t) = k V t, so the steady response of the q_g filter is k V lim_{s->0} G_q(s)/s with
    G_q = (transfer w_g -> q_g) taken from the implementation.  The tail sits at r_x = -l_t.
    """
    k, l_t = 0.02, 25.0  # ramp gradient (1/s), tail arm (ft)
    A, B, C = make().state_space(V)
    s = 1e-6j
    H = C @ np.linalg.solve(s * np.eye(8) - A, B)
    q_g = (k * V * H[IDX["q_g"], 2] / H[IDX["w_g"], 2] / s).real
    r_g = (k * V * H[IDX["r_g"], 1] / H[IDX["v_g"], 1] / s).real
    # direct: relative velocity = body velocity - air velocity at the tail, minus that at the cg
    dw_direct = -(k * (-l_t) - 0.0)
    dv_direct = -(k * (-l_t) - 0.0)
    # model (docs/equations 0.3): w_P = w - q_air r_x, v_P = v + r_air r_x with rates minus gusts
    q_air, r_air = 0.0 - q_g, 0.0 - r_g
    dw_model = -q_air * (-l_t)
    dv_model = r_air * (-l_t)
    assert dw_model == pytest.approx(dw_direct, rel=1e-5)
    assert dv_model == pytest.approx(dv_direct, rel=1e-5)


# ----------------------------------------------------------------- statistics of long runs
@pytest.mark.parametrize("dt", [DT, DT / 2])
def test_sample_variances_within_confidence_interval(runs, dt):
    """mean(y^2) within sigma^2 (1 +- Z_SIGMA sqrt(2/N_eff)) for all six components.

    N_eff is about 17 000 for u (interval +-4.8 %), 42 000 / 84 000 for v / w (+-3.1 / 2.2 %).
    """
    y = runs[dt]
    T = y.shape[0] * dt
    for name, i in IDX.items():
        ratio = np.mean(y[:, i] ** 2) / VARIANCE[name]
        half = Z_SIGMA * math.sqrt(2.0 / n_eff(name, T))
        assert abs(ratio - 1.0) < half, (name, ratio, half)


def test_halving_the_step_leaves_statistics_unchanged(runs):
    """Variance and autocorrelation at fixed physical lags agree between dt and dt/2.

    Autocorrelation references: u: e^{-t/tau}, v and w: (1 - t/(2 tau)) e^{-t/tau}
    (Dryden correlation functions, tau = L/V).  The estimator's standard deviation is bounded
    by sqrt(2/N_eff) (Bartlett's formula with |rho| <= 1); the variance difference between the
    two runs uses both intervals.
    """
    ya, yb = runs[DT], runs[DT / 2]
    T = ya.shape[0] * DT
    for name in ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g"):
        i = IDX[name]
        va, vb = np.mean(ya[:, i] ** 2), np.mean(yb[:, i] ** 2)
        tol = Z_SIGMA * math.sqrt(2 * 2.0 / n_eff(name, T)) * VARIANCE[name]
        assert abs(va - vb) < tol, name

    def rho_long(t, tau):
        return math.exp(-t / tau)

    def rho_transverse(t, tau):
        return (1 - t / (2 * tau)) * math.exp(-t / tau)

    for name, rho_fn, tau in (
        ("u_g", rho_long, LEN[0] / V),
        ("v_g", rho_transverse, LEN[1] / V),
        ("w_g", rho_transverse, LEN[2] / V),
    ):
        i = IDX[name]
        tol = Z_SIGMA * math.sqrt(2.0 / n_eff(name, T))
        for lag_s in (0.5, 2.0, 4.0):
            for y, dt in ((ya, DT), (yb, DT / 2)):
                k = int(round(lag_s / dt))
                x = y[:, i]
                rho = np.mean(x[:-k] * x[k:]) / np.mean(x * x)
                assert abs(rho - rho_fn(lag_s, tau)) < tol, (name, lag_s, dt, rho)


def _welch_bands(x, dt, nperseg):
    f, pxx = ss.welch(x, fs=1.0 / dt, window="hann", nperseg=nperseg, detrend=False)
    df = f[1]
    edges = [4 * df]
    while edges[-1] * 2 < 0.9 * 0.5 / dt:
        edges.append(edges[-1] * 2)
    edges.append(0.9 * 0.5 / dt)
    return f, pxx, edges


def _aliased_one_sided_per_hz(phi, f, fs, kmax=400):
    """PSD of the sampled process: sum_k G(|f + k fs|) with G(f) = 2 pi Phi(2 pi f).

    The exact discretisation samples the continuous process, so its spectrum is the aliased
    continuous spectrum; this is what Welch must reproduce, right up to the Nyquist frequency.
    The spectra fall as 1/f^2, so stopping at |k| = 400 leaves out 0.4/400 = 0.1 % at most.
    """
    k = np.arange(-kmax, kmax + 1)[:, None]
    fk = np.abs(f[None, :] + k * fs)
    return (2 * np.pi * phi(2 * np.pi * fk)).sum(axis=0)


@pytest.mark.parametrize("dt", [DT, DT / 2])
def test_welch_psd_matches_dryden_spectra(runs, dt):
    """Octave-band averages of the Welch PSD against the (aliased) Dryden spectra.

    Band: 4 frequency bins (below that the Hann window's main lobe, 2 bins wide, mixes in the
    zero-frequency bin) up to 0.9 x Nyquist.  Tolerance per band: Z_SIGMA times
    1.43 / sqrt(K m) + 1 %, with K = number of Welch segments (512) and m bins in the band:
    a Hann / 50 %-overlap Welch bin has variance 1.056 P^2 / K, adjacent bins are correlated
    (power correlation 4/9, next 1/36), so a mean over m bins has variance 1.94 x 1.056 / (K m);
    the 1 % covers the window's smoothing bias.  The lowest octave (4 bins) gets +-15 %, the
    upper ones are limited by the 1 %.
    """
    y = runs[dt]
    nperseg = int(round(4096 * DT / dt))  # same frequency resolution for both steps
    n_seg = 2 * y.shape[0] // nperseg - 1
    for name, phi in SPECTRA.items():
        f, pxx, edges = _welch_bands(y[:, IDX[name]], dt, nperseg)
        theory = _aliased_one_sided_per_hz(phi, f, 1.0 / dt)
        for lo, hi in zip(edges[:-1], edges[1:], strict=False):
            sel = (f >= lo) & (f < hi)
            m = int(sel.sum())
            ratio = pxx[sel].mean() / theory[sel].mean()
            tol = Z_SIGMA * 1.43 / math.sqrt(n_seg * m) + 0.01
            assert abs(ratio - 1.0) < tol, (name, lo, hi, ratio, tol)


def test_cross_correlations_near_zero_except_rates_with_their_source(runs):
    """Independent components have |rho_xy(lag)| < Z_SIGMA (N_x N_y)^(-1/4) (N = N_eff).

    For Gaussian processes Var(rho_xy) = (1/T) int (R_xx R_yy + R_xy R_yx) dt / (s_x^2 s_y^2);
    with R_xy = 0 and Cauchy-Schwarz this is at most 1/sqrt(N_x N_y).  q_g is built from w_g and
    r_g from v_g, so those two pairs must be correlated, with the value the frozen-field
    filters predict (int Re G Phi d omega); the same bound, doubled for the R_xy term, applies.
    """
    y = runs[DT]
    T = y.shape[0] * DT
    lags = (0, 10, 40, -10, -40)

    def corr(a, b, k):
        xa, xb = y[:, IDX[a]], y[:, IDX[b]]
        if k > 0:
            xa, xb = xa[:-k], xb[k:]
        elif k < 0:
            xa, xb = xa[-k:], xb[:k]
        return np.mean(xa * xb) / math.sqrt(VARIANCE[a] * VARIANCE[b])

    independent = [
        ("u_g", "v_g"),
        ("u_g", "w_g"),
        ("v_g", "w_g"),
        ("p_g", "u_g"),
        ("p_g", "v_g"),
        ("p_g", "w_g"),
        ("q_g", "u_g"),
        ("q_g", "v_g"),
        ("r_g", "u_g"),
        ("r_g", "w_g"),
        ("q_g", "r_g"),
        ("p_g", "q_g"),
        ("p_g", "r_g"),
    ]
    for a, b in independent:
        bound = Z_SIGMA * (n_eff(a, T) * n_eff(b, T)) ** -0.25
        for k in lags:
            assert abs(corr(a, b, k)) < bound, (a, b, k)

    tq, tr = 4 * B_FT / (math.pi * V), 3 * B_FT / (math.pi * V)
    expect_qw = _quad(lambda w: -(w * w * tq / V) / (1 + (w * tq) ** 2) * SPECTRA["w_g"](w)) / math.sqrt(
        VARIANCE["q_g"] * VARIANCE["w_g"]
    )
    expect_rv = _quad(lambda w: (w * w * tr / V) / (1 + (w * tr) ** 2) * SPECTRA["v_g"](w)) / math.sqrt(
        VARIANCE["r_g"] * VARIANCE["v_g"]
    )
    assert expect_qw < -0.5 and expect_rv > 0.4  # strongly correlated, opposite signs
    for a, b, expect in (("q_g", "w_g", expect_qw), ("r_g", "v_g", expect_rv)):
        bound = Z_SIGMA * math.sqrt(2.0) * (n_eff(a, T) * n_eff(b, T)) ** -0.25
        assert abs(corr(a, b, 0) - expect) < bound, (a, b)


# ----------------------------------------------------------------- behaviour of the class
def test_same_seed_identical_and_run_equals_steps():
    a, b = make(seed=7), make(seed=np.random.SeedSequence(7))
    ya = np.array([a.step(V) for _ in range(2500)])  # crosses two noise-buffer refills
    yb = b.run(2500, V)
    assert np.array_equal(ya, yb)
    a.reset()
    assert np.array_equal(a.run(1000, V), ya[:1000])
    assert np.array_equal(a.run(1500, V), ya[1000:])
    c = make(seed=8).run(2500, V)
    assert not np.any(c == ya)


def test_varying_airspeed_and_intensity_scaling():
    """V may change every step; the sequence is still reproducible and linear in sigma."""
    vs = 60.0 + 40.0 * np.sin(np.linspace(0.0, 6.0, 400))
    a, b = make(seed=3), make(seed=3, sigmas=tuple(2 * s for s in SIG))
    ya = np.array([a.step(v) for v in vs])
    yb = np.array([b.step(v) for v in vs])
    assert np.array_equal(yb, 2.0 * ya)  # scaling by 2 is exact in binary floating point
    a.reset()
    assert np.array_equal(np.array([a.step(v) for v in vs]), ya)


def test_speed_floor_below_v_min():
    ref = make(seed=5, v_min_fps=12.0).run(300, 12.0)
    for v in (0.0, 4.0):
        assert np.array_equal(make(seed=5, v_min_fps=12.0).run(300, v), ref)
    A0, _, _ = make(v_min_fps=12.0).state_space(0.0)
    A1, _, C1 = make(v_min_fps=12.0).state_space(12.0)
    assert np.array_equal(A0, A1)
    # the all-in-one core function applies the same floor
    Phi, G, C = filt.dryden_discretize(3.0, *LEN, *SIG, B_FT, DT, 12.0)
    Phi1, Q1 = filt.dryden_discrete(12.0, *LEN, B_FT, DT)
    assert np.array_equal(Phi, Phi1) and np.array_equal(G, filt.psd_cholesky(Q1))
    assert np.array_equal(C, C1)


def test_zero_intensity_gives_exact_zeros():
    t = make(sigmas=(0.0, 0.0, 0.0))
    y = np.vstack([t.run(500, V), t.step(V)[None, :]])
    assert np.array_equal(y, np.zeros_like(y)) and not np.any(np.signbit(y))
    y = make(sigmas=(0.0, SIG[1], SIG[2])).run(500, V)
    assert np.all(y[:, IDX["u_g"]] == 0.0) and np.all(y[:, 1:] != 0.0)


def test_disabled_gives_zeros_and_does_not_shift_the_stream():
    ref = make(seed=11).run(300, V)
    t = make(seed=11)
    first = t.run(100, V)
    x = t.state
    t.enabled = False
    assert np.array_equal(t.run(50, V), np.zeros((50, 6)))
    assert np.array_equal(t.step(V), np.zeros(6))
    assert np.array_equal(t.state, x) and t.n_steps == 100
    t.enabled = True
    assert np.array_equal(np.vstack([first, t.run(200, V)]), ref)
    assert np.array_equal(make(enabled=False).run(10, V), np.zeros((10, 6)))


def test_altitude_dependent_turbulence_uses_dryden_parameters():
    t = DrydenTurbulence(0.02, seed=1, severity="moderate", b_ft=B_FT)
    for h in (50.0, 600.0, 1500.0, 8000.0):
        p = dryden_parameters(h, severity="moderate")
        assert t.parameters(h) == p
        _, _, C = t.state_space(V, h)
        assert C[0, 0] == p.sigma_u and C[2, 4] == pytest.approx(p.sigma_w * filt._C1)
        assert np.all(np.isfinite(t.step(V, h)))
    with pytest.raises(ValueError, match="h_agl_ft"):
        t.step(V)  # neither a default nor a step height


def test_rotor_size_length_defaults_to_rotor_diameter():
    from helidyn.config.loader import load_aircraft

    ac = load_aircraft()
    assert DrydenTurbulence.for_aircraft(ac, 0.01, sigmas=SIG, scale_lengths=LEN).b_ft == 2 * ac.main_rotor.radius
    with pytest.raises(ValueError, match="rotor_radius_ft"):
        DrydenTurbulence(0.01, sigmas=SIG, scale_lengths=LEN)  # no hidden default aircraft
    assert DrydenTurbulence(0.01, sigmas=SIG, scale_lengths=LEN, rotor_radius_ft=30.0).b_ft == 60.0


# The per-step discretisation (dryden_discrete_cholesky: closed forms per channel, the loop's) against
# the 16 x 16 van Loan exponential _van_loan_exact and psd_cholesky, kept as the oracle.  Tolerances,
# relative to the largest entry of each channel's block (Phi and Q_d are block diagonal):
# * Phi and Q_d = G G^T: 1e-14 (45 ulps) over the range of use.  Both sides are exact up to
#   round-off: the closed forms to a few ulps, the oracle's Taylor series and s squarings to about
#   2^s ulps, s <= 4 here (measured over the grid and the c ~ a cases: Phi 5.4e-15, Q_d 3.1e-15).
#   Beyond it (steps of up to hundreds of time constants) the oracle's 2^s grows, so there the
#   tolerance is 1e-14 + 8 2^s eps (measured in a 3000-case sample: 6e-13 at s = 11, bound 3.6e-12;
#   there the closed form, math.exp(-a dt) itself, is the accurate side).
# * G entrywise: the Cholesky factor of a block with correlation matrix R = D^-1 Q_d D^-1
#   (D = diag(sqrt(Q_jj))) moves by about eps cond(R) sqrt(Q_ii) in row i when Q_d moves by its
#   round-off.  At small steps the 3-state blocks are badly conditioned (their pivots fall like
#   dt, dt^3, dt^5), which is the factor's conditioning, not the method's; the bound checked is
#   16 eps cond(R) sqrt(Q_ii) (measured at most 3.0 over the range of use), and beyond the range
#   (16 + 8 2^s) eps cond(R) sqrt(Q_ii).  It also covers a pivot at the zero-pivot threshold of
#   psd_cholesky (1e-12 Q_jj), which one side may zero and the other not: cond(R) > 1e12 there.
_CHANNELS = ((0, 1), (1, 4), (4, 7), (7, 8))


def _oracle_levels(A, B, dt):
    """The number s of squarings _van_loan_exact does (the 1-norm of its block matrix over 1/2)."""
    n = A.shape[0]
    M = np.block([[-A, B @ B.T], [np.zeros((n, n)), A.T]]) * dt
    norm = np.abs(M).sum(axis=0).max()
    return int(math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0


def _check_against_oracle(V, Lu, Lv, Lw, b, dt, tol=1e-14, g_ulps=16.0):
    """dryden_discrete_cholesky against dryden_discrete + psd_cholesky (tolerances above)."""
    Phi, G = np.full((8, 8), np.nan), np.full((8, 8), np.nan)
    filt.dryden_discrete_cholesky(V, Lu, Lv, Lw, b, dt, Phi, G)
    Phi_ref, Q_ref = filt.dryden_discrete(V, Lu, Lv, Lw, b, dt)
    G_ref = filt.psd_cholesky(Q_ref)
    case = (V, Lu, Lv, Lw, b, dt)
    blocks = np.zeros((8, 8), dtype=bool)
    for i0, i1 in _CHANNELS:
        blocks[i0:i1, i0:i1] = True
    assert np.all(Phi[~blocks] == 0.0) and np.all(G[~blocks] == 0.0), case
    assert np.array_equal(G, np.tril(G)), case
    Q = G @ G.T
    for i0, i1 in _CHANNELS:
        s = slice(i0, i1)
        for name, x, ref in (("Phi", Phi, Phi_ref), ("Q_d", Q, Q_ref)):
            e = np.abs(x[s, s] - ref[s, s]).max() / np.abs(ref[s, s]).max()
            assert e <= tol, f"{name} of states {i0}..{i1 - 1}: {e:.3g} > {tol:.3g} at {case}"
        d = np.sqrt(np.diag(Q_ref[s, s]))
        cond = np.linalg.cond(Q_ref[s, s] / np.outer(d, d))
        bound = g_ulps * np.finfo(float).eps * cond * d[:, None]
        assert np.all(np.abs(G[s, s] - G_ref[s, s]) <= bound), (i0, case)


def test_per_step_discretisation_matches_van_loan_over_the_range_of_use():
    """Airspeeds from the floor to 400 ft/s, scale lengths 10-2500 ft, spans 10-60 ft, steps 1-50 ms."""
    from helidyn.environment.turbulence import DEFAULT_V_MIN_FPS

    lengths = (10.0, 47.0, 330.0, 2500.0)
    for v in (DEFAULT_V_MIN_FPS, 27.0, 100.0, 400.0):
        for Lu, Lv, Lw in [(x, y, z) for x in lengths for y in lengths for z in lengths]:
            for b in (10.0, 44.0, 60.0):
                for dt in (0.001, 0.01, 0.05):
                    _check_against_oracle(v, Lu, Lv, Lw, b, dt)


@pytest.mark.parametrize("rel", [0.0, 1e-12, 1e-8, -1e-8, 1e-4, -1e-4, 1e-2, -1e-2, 0.3, -0.3])
def test_per_step_discretisation_when_the_z_lag_rate_is_close_to_the_cascade_rate(rel):
    """c = 1/tau_r (v) and c = 1/tau_q (w) equal to, or within rel of, a = V/L: the divided
    differences of the closed form must not lose digits there."""
    for v in (10.0, 100.0, 400.0):
        for b in (10.0, 44.0, 60.0):
            for dt in (0.001, 0.01, 0.05):
                # a_v = c_r at L_v = 3b/pi, a_w = c_q at L_w = 4b/pi
                _check_against_oracle(v, 200.0, 3 * b / math.pi * (1 + rel), 4 * b / math.pi * (1 + rel), b, dt)


@pytest.mark.parametrize("rel", [0.0, 1e-14, 1e-8, 1e-4, 1e-2])
def test_three_state_channel_at_equal_rates(rel):
    """One 3-state channel with c == a to the bit (the full model forms a and c by different
    expressions, so equal rates are set here directly) against van Loan on its 3 x 3 block."""
    for a in (0.004, 0.3, 7.0, 40.0):
        c = a * (1.0 + rel)
        A = np.array([[-a, 0.0, 0.0], [a, -a, 0.0], [c * filt._C1, c * filt._C2, -c]])
        B = np.array([[math.sqrt(2.0 * a)], [0.0], [0.0]])
        for h in (1e-3, 0.01, 0.05, 0.5):
            Phi, G = np.zeros((8, 8)), np.zeros((8, 8))
            filt._lag_cascade(a, c, h, 1, Phi, G)
            Phi_ref, Q_ref = filt._van_loan_exact(A, B, h)
            Phi, G = Phi[1:4, 1:4], G[1:4, 1:4]
            tol = 1e-14 + 8.0 * 2.0 ** _oracle_levels(A, B, h) * np.finfo(float).eps  # a h up to 20
            np.testing.assert_allclose(Phi, Phi_ref, rtol=0, atol=tol * np.abs(Phi_ref).max())
            np.testing.assert_allclose(G @ G.T, Q_ref, rtol=0, atol=tol * np.abs(Q_ref).max())


def test_per_step_discretisation_beyond_the_range_of_use():
    """Random speeds, lengths, spans and steps from 1e-5 s to 5 s (hundreds of time constants):
    the tolerance grows with the oracle's 2^s squarings (module comment above)."""
    rng = np.random.default_rng(11)
    cases = [(V, *LEN, B_FT, DT), (0.5, 50.0, 40.0, 10.0, 44.0, 2.0), (300.0, 1750.0, 1750.0, 1750.0, 10.0, 0.001)]
    for _ in range(300):
        cases.append(
            (
                10 ** rng.uniform(0.0, 2.7),
                *10 ** rng.uniform(0.5, 3.5, 3),
                rng.uniform(2.0, 100.0),
                10 ** rng.uniform(-5.0, 0.7),
            )
        )
    for c in cases:
        A, B = filt.dryden_continuous(*c[:5])
        s = _oracle_levels(A, B, c[5])
        _check_against_oracle(*c, 1e-14 + 8.0 * 2.0**s * np.finfo(float).eps, 16.0 + 8.0 * 2.0**s)


def _decimal(x, f):
    """f(x) of the Decimal x at 60 digits; the closed forms lose 2 log10(1/x) digits to cancellation,
    so the series is used below x = 0.1."""
    import decimal

    with decimal.localcontext() as ctx:
        ctx.prec = 60
        return float(f(decimal.Decimal(float(x))))


def _phi1_exact(x):
    if x < 0.1:  # sum_n (-x)^n / (n + 1)!
        s, t = x * 0 + 1, x * 0 + 1
        for n in range(1, 40):
            t *= -x / (n + 1)
            s += t
        return s
    return (1 - (-x).exp()) / x


def _psi1_exact(x):
    if x < 0.1:  # sum_n (-x)^n / (n! (n + 2))
        s, t = x * 0 + 1 / (x * 0 + 2), x * 0 + 1
        for n in range(1, 40):
            t *= -x / n
            s += t / (n + 2)
        return s
    return (1 - (1 + x) * (-x).exp()) / (x * x)


def test_closed_form_helpers_against_high_precision():
    """(1 - e^{-x})/x and int_0^1 u e^{-xu} du against 60-digit decimal arithmetic, on both sides of
    the switch of _psi1 from its series to the closed form (x = 1): a few ulps everywhere."""
    xs = np.concatenate(
        [[0.0, 1e-300, 1e-12, 1e-6], np.linspace(0.001, 3.0, 600), [0.999999, 1.0, 1.000001, 30.0, 700.0]]
    )
    for x in xs:
        assert filt._phi1n(x) == pytest.approx(_decimal(x, _phi1_exact), rel=4.5e-16, abs=0), x
        assert filt._psi1(x) == pytest.approx(_decimal(x, _psi1_exact), rel=6.7e-16, abs=0), x


def test_the_compiled_parameter_law_interpolates_the_chart_as_numpy():
    for name, row in (("light", 3), ("moderate", 4), ("severe", 6)):
        for h in np.r_[np.linspace(2000.0, 90000.0, 301), spec.POE_ALTITUDES_FT[spec.POE_ALTITUDES_FT >= 2000.0]]:
            ref = np.interp(h, spec.POE_ALTITUDES_FT, spec.POE_SIGMA_FPS[row - 1])
            assert dryden_parameters(h, severity=name).sigma_u == pytest.approx(ref, rel=1e-15, abs=1e-15)


# ----------------------------------------------------------------- parameters and mean wind
def test_low_altitude_law_and_interpolation():
    w20 = 30.0 * FPS_PER_KT
    p = dryden_parameters(500.0, severity="moderate")
    f = 0.177 + 0.000823 * 500.0
    assert p == pytest.approx((500 / f**1.2, 500 / f**1.2, 500.0, 0.1 * w20 / f**0.4, 0.1 * w20 / f**0.4, 0.1 * w20))
    assert dryden_parameters(3.0, severity="moderate") == dryden_parameters(10.0, severity="moderate")
    # continuous at 1000 and 2000 ft, linear in between
    lo = dryden_parameters(1000.0, severity=4, w20_fps=w20)
    hi = dryden_parameters(2000.0, severity=4)
    assert lo == pytest.approx((1000.0,) * 3 + (0.1 * w20,) * 3)
    poe_2000 = 9.6 + (2000 - 1750) / (3750 - 1750) * (10.6 - 9.6)
    assert hi == pytest.approx((1750.0,) * 3 + (poe_2000,) * 3)
    mid = dryden_parameters(1500.0, severity="moderate")
    assert mid == pytest.approx(tuple(0.5 * (a + b) for a, b in zip(lo, hi, strict=False)))
    assert dryden_parameters(1000.0 + 1e-9, severity="moderate") == pytest.approx(lo)
    assert dryden_parameters(2000.0 - 1e-9, severity="moderate") == pytest.approx(hi)
    # aloft: POE rows 3/4/6 for light/moderate/severe
    for name, row in (("light", 3), ("moderate", 4), ("severe", 6)):
        s = np.interp(5000.0, spec.POE_ALTITUDES_FT, spec.POE_SIGMA_FPS[row - 1])
        assert dryden_parameters(5000.0, severity=name)[3:] == pytest.approx((s,) * 3)
    assert dryden_parameters(300.0, w20_fps=20.0).sigma_w == pytest.approx(2.0)
    assert dryden_parameters(300.0, w20_fps=20.0, severity="severe").sigma_w == pytest.approx(2.0)


def test_mean_wind_direction_and_log_profile():
    np.testing.assert_allclose(wind.mean_wind_ned(100.0, 20.0, 0.0), [-20.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(wind.mean_wind_ned(100.0, 20.0, 90.0), [0.0, -20.0, 0.0], atol=1e-12)
    s = 20.0 / math.sqrt(2.0)
    np.testing.assert_allclose(wind.mean_wind_ned(100.0, 20.0, 225.0), [s, s, 0.0], atol=1e-12)
    assert wind.wind_speed_log_profile(20.0, 30.0) == pytest.approx(30.0)
    assert wind.wind_speed_log_profile(200.0, 30.0, z0_ft=2.0) == pytest.approx(60.0)  # ln100/ln10
    c = wind.wind_speed_log_profile(200.0, 30.0, z0_ft=wind.Z0_CATEGORY_C_FT)
    assert c == pytest.approx(30.0 * math.log(200 / 0.15) / math.log(20 / 0.15))
    assert wind.wind_speed_log_profile(5000.0, 30.0) == wind.wind_speed_log_profile(1000.0, 30.0)
    assert wind.wind_speed_log_profile(0.0, 30.0) == wind.wind_speed_log_profile(3.0, 30.0) > 0
    w = wind.mean_wind_ned(200.0, 30.0, 0.0, log_profile=True)
    np.testing.assert_allclose(w, [-60.0, 0.0, 0.0], atol=1e-12)


# ----------------------------------------------------------------- input validation
BAD = [
    (lambda: make(sigmas=(5.0, -1.0, 3.0)), r"sigmas\[1\] \(v\)=-1\.0 .*>= 0"),
    (lambda: make(sigmas=(5.0, 4.0, float("nan"))), r"sigmas\[2\] \(w\)=nan .*finite"),
    (lambda: make(scale_lengths=(300.0, 0.0, 100.0)), r"scale_lengths\[1\] \(v\)=0\.0 .*> 0"),
    (lambda: make(scale_lengths=(-5.0, 200.0, 100.0)), r"scale_lengths\[0\] \(u\)=-5\.0 .*> 0"),
    (lambda: make(scale_lengths=(300.0, 200.0)), r"scale_lengths=\(300\.0, 200\.0\) .*three"),
    (lambda: make(dt=0.0), r"dt=0\.0 .*> 0"),
    (lambda: make(dt=-0.01), r"dt=-0\.01 .*> 0"),
    (lambda: make(dt=float("inf")), r"dt=inf .*finite"),
    (lambda: make(b_ft=0.0), r"b_ft=0\.0 .*> 0"),
    (lambda: make(b_ft=-44.0), r"b_ft=-44\.0 .*> 0"),
    (lambda: make(b_ft=None, rotor_radius_ft=-1.0), r"rotor_radius_ft=-1\.0 .*> 0"),
    (lambda: make(v_min_fps=0.0), r"v_min_fps=0\.0 .*> 0"),
    (lambda: make(sigmas=None, severity="extreme"), r"severity='extreme' .*'light', 'moderate'"),
    (lambda: make(sigmas=None), r"severity=None .*sigmas"),
    (lambda: make().step(-1.0), r"V=-1\.0 .*>= 0"),
    (lambda: make().step(float("nan")), r"V=nan .*finite"),
    (lambda: dryden_parameters(100.0, severity="medium"), r"severity='medium' .*'light'"),
    (lambda: dryden_parameters(100.0, severity=9), r"severity=9 .*1\.\.7"),
    (lambda: dryden_parameters(float("nan"), severity="light"), r"h_agl_ft=nan .*finite"),
    (lambda: dryden_parameters(100.0, w20_fps=-3.0), r"w20_fps=-3\.0 .*>= 0"),
    (lambda: dryden_parameters(100.0), r"severity=None .*w20_fps"),
    (lambda: dryden_parameters(5000.0, w20_fps=30.0), r"severity=None .*above 1000 ft"),
    (lambda: dryden_parameters(500.0, severity=4), r"w20_fps=None .*below 2000 ft"),
    (lambda: wind.wind_speed_log_profile(50.0, 30.0, z0_ft=0.0), r"z0_ft=0\.0 .*> 0"),
    (lambda: wind.wind_speed_log_profile(50.0, 30.0, z0_ft=5.0), r"z0_ft=5\.0 .*< min"),
    (lambda: wind.mean_wind_ned(50.0, -2.0, 0.0), r"speed_fps=-2\.0 .*>= 0"),
    (lambda: wind.mean_wind_ned(50.0, 2.0, float("inf")), r"from_deg=inf .*finite"),
]


@pytest.mark.parametrize("call, message", BAD)
def test_invalid_parameters_raise_clear_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()
