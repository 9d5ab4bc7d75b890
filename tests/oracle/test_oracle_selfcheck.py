"""Self-checks of the blade-element oracle (helidyn/verification/blade_element.py).

Only classical, independently known results and exact identities are used
here (nothing from the closed-form rotor model):

* hover thrust and torque of uniform inflow strip theory (Glauert/Gessow-Myers),
* hover flap damping and time constant 16/(gamma Omega) (eps = 0),
* classical steady coning and first-harmonic flapping (Glauert-Lock,
  Gessow-Myers) including the blade-weight term, hover cyclic equivalence
  a1 = -B1c, b1 = A1c and the gyroscopic hover rate response,
* vacuum flap frequencies with hinge offset (uniform blade:
  nu^2 = 1 + 3 eps / (2 (1 - eps)) + K_beta/(I_beta Omega^2), non-rotating
  frame nu, nu +- 1),
* steady periodic blade motion: rotating-frame time integration of one blade
  versus harmonic balance,
* the energy balance Q Omega = profile power - mu Omega R H - lam Omega R T
  + p L + q M + flap power (exact identity of strip theory with exact
  kinematics, since the lift is perpendicular to the section velocity),
* frame-rotation equivariance in hover and the mu -> -mu (180 deg) symmetry,
* small-angle mode = limit of exact trig, quadrature convergence.
Tolerances are stated with the reason for each.
"""

import math

import numpy as np
import pytest

from helidyn.verification.blade_element import (
    RotorCase,
    flap_accelerations,
    loads,
    periodic_flapping,
    single_blade_time_history,
    steady_flapping,
    tpp_matrices,
)

BASE = RotorCase()  # AH-1G-like, eps = 0, K_beta = 0, K1 = 0
LOAD_KEYS = ("T", "H", "Y", "Q", "L_w", "M_w")


def _f0(c):
    """rho pi R^2 (Omega R)^2: thrust-coefficient normaliser."""
    return c.rho * math.pi * c.R**2 * (c.Omega * c.R) ** 2


def _uniform_blade(eps, **kw):
    """Case with a uniform blade of length L = R (1 - eps) outboard of the hinge
    (I = m L^3/3, S = m L^2/2, mass m chosen to keep the AH-1G I_beta, so that
    gamma = 5.216 is unchanged)."""
    L = BASE.R * (1.0 - eps)
    mass = 3.0 * BASE.I_beta / L**3
    return BASE.replace(eps=eps, m_b=mass, M_beta=BASE.g * mass * L**2 / 2.0, **kw)


def _random_state(rng, base, mu):
    u = lambda s: float(rng.uniform(-s, s))  # noqa: E731
    return base.replace(
        mu=mu,
        lam=u(0.06),
        p_w=u(0.8),
        q_w=u(0.8),
        pdot_w=u(3.0),
        qdot_w=u(3.0),
        theta0=float(rng.uniform(0.05, 0.3)),
        A1c=u(0.08),
        B1c=u(0.08),
        n_H=float(rng.uniform(0.5, 2.0)),
        a0=float(rng.uniform(0.0, 0.1)),
        a1=u(0.08),
        b1=u(0.08),
        a0d=u(1.5),
        a1d=u(1.5),
        b1d=u(1.5),
        a0dd=u(40.0),
        a1dd=u(40.0),
        b1dd=u(40.0),
    )


# ----------------------------------------------------------------------------
# hover thrust and torque
# ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "n_b,theta0,theta_t,lam,a0,a1,b1,A1c,B1c",
    [
        (2, 0.26, -0.17453, -0.046, 0.048, 0.0, 0.0, 0.0, 0.0),
        (4, 0.15, 0.0, 0.02, 0.0, 0.03, -0.02, 0.04, -0.05),
        (3, 0.35, -0.3, -0.08, 0.09, -0.05, 0.06, -0.02, 0.03),
    ],
)
def test_hover_thrust_and_torque_coefficients(n_b, theta0, theta_t, lam, a0, a1, b1, A1c, B1c):
    # eps = 0, mu = 0, quasi-steady flapping: C_T/sigma = a/2 (theta0/3 + theta_t/4
    # + lam/2) whatever the coning, the tip-path-plane tilt and cyclic (these only
    # add first harmonics of the strip lift at mu = 0); C_Q = sigma delta/8 - lam C_T
    # (profile + induced/climb power of uniform inflow).  Both exact in the model.
    c = BASE.replace(
        n_b=n_b, theta0=theta0, theta_t=theta_t, lam=lam, a0=a0, a1=a1, b1=b1, A1c=A1c, B1c=B1c, delta=0.011
    )
    out = loads(c)
    ct = out["T"] / _f0(c)
    expected = c.a / 2.0 * (theta0 / 3.0 + theta_t / 4.0 + lam / 2.0)
    assert ct / c.sigma == pytest.approx(expected, rel=1e-12)
    assert out["C_T"] == pytest.approx(ct, rel=1e-14)
    # The torque result needs the flap equation satisfied (the 1/rev flapping then
    # absorbs no aerodynamic work); in hover at eps = 0 that is the flapping
    # equivalence a1 = -B1c, b1 = A1c.  An arbitrary tilt adds flap work.
    c = c.replace(a1=-B1c, b1=A1c)
    out = loads(c)
    ct = out["T"] / _f0(c)
    cq = out["Q"] / (_f0(c) * c.R)
    assert cq == pytest.approx(c.sigma * c.delta / 8.0 - lam * ct, rel=1e-12)
    if not any((a1, b1, A1c, B1c)):
        # axisymmetric hover flow: no in-plane force, no hub moment
        for k in ("H", "Y", "L_w", "M_w"):
            assert abs(out[k]) < 1e-10 * out["T"]


def test_hover_thrust_sees_coning_acceleration():
    # Vertical hinge shear = aerodynamic lift - blade inertia: the blade centre of
    # mass rises at S_beta*a0dd/m per blade, so T drops by n_b S_beta a0dd.
    c = BASE.replace(n_b=4, eps=0.04)
    t0 = loads(c)["T"]
    t1 = loads(c.replace(a0dd=25.0))["T"]
    assert (t1 - t0) == pytest.approx(-c.n_b * c.M_beta / c.g * 25.0, rel=1e-12)


# ----------------------------------------------------------------------------
# flap dynamics: damping, time constant, frequencies
# ----------------------------------------------------------------------------
def _system_matrix(c, **kw):
    D, K, _ = tpp_matrices(c, **kw)
    return np.block([[np.zeros((3, 3)), np.eye(3)], [-K, -D]])


def test_hover_flap_damping_and_time_constant():
    # eps = 0, mu = 0, K_beta = K1 = 0: coning a0dd + (gamma Omega/8) a0d + Omega^2 a0 = f
    # (aerodynamic damping from U_P = -x R beta_dot, moment arm x R), so every
    # flap mode decays like exp(-gamma Omega t/16): time constant 16/(gamma Omega),
    # 0.0933 s for the AH-1G.
    c = BASE
    D, K, _ = tpp_matrices(c)
    g, Om = c.gamma, c.Omega
    assert D[0, 0] == pytest.approx(g * Om / 8.0, rel=1e-12)
    assert K[0, 0] == pytest.approx(Om**2, rel=1e-12)
    eig = np.linalg.eigvals(_system_matrix(c))
    tau = 16.0 / (g * Om)
    assert tau == pytest.approx(0.0933, abs=5e-5)
    np.testing.assert_allclose(-1.0 / eig.real, tau, rtol=1e-10)
    # the flap modes of the non-rotating frame: coning at omega_d, cyclic at Omega +- omega_d
    wd = Om * math.sqrt(1.0 - (g / 16.0) ** 2)
    im = np.sort(np.abs(eig.imag))
    np.testing.assert_allclose(im, np.sort([wd, wd, Om - wd, Om - wd, Om + wd, Om + wd]), rtol=1e-10)


def test_coning_step_response_time_domain():
    # Linearised coning response to a collective step, integrated in time with the
    # projected equations: a0(t) - a0_ss = -a0_ss e^{-t/tau} (cos wd t + sin wd t/(tau wd))
    # with tau = 16/(gamma Omega).
    from scipy.integrate import solve_ivp

    c = BASE.replace(n_H=0.0, lam=0.0, theta_t=0.0, theta0=0.1, a0=0.0)
    a0_ss = steady_flapping(c)[0]

    def rhs(t, y):
        a0dd = flap_accelerations(c.replace(a0=y[0], a0d=y[1]))[0]
        return [y[1], a0dd]

    t = np.linspace(0.0, 0.3, 31)
    sol = solve_ivp(rhs, (0.0, 0.3), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-14)
    tau = 16.0 / (c.gamma * c.Omega)
    wd = c.Omega * math.sqrt(1.0 - (c.gamma / 16.0) ** 2)
    exact = a0_ss * (1.0 - np.exp(-t / tau) * (np.cos(wd * t) + np.sin(wd * t) / (tau * wd)))
    np.testing.assert_allclose(sol.y[0], exact, atol=1e-9 * a0_ss)


@pytest.mark.parametrize("eps,K_beta", [(0.0, 0.0), (0.05, 0.0), (0.1, 3.0e4)])
def test_vacuum_flap_frequencies_with_hinge_offset(eps, K_beta):
    # rho = 0 (gamma = 0): a uniform blade hinged at e flaps at
    # nu^2 = 1 + (3/2) eps/(1 - eps) + K_beta/(I_beta Omega^2) per rev; in the
    # non-rotating tip-path-plane coordinates the modes sit at nu and |nu +- 1|.
    c = _uniform_blade(eps, rho=0.0, K_beta=K_beta)
    nu = math.sqrt(1.0 + 1.5 * eps / (1.0 - eps) + K_beta / (c.I_beta * c.Omega**2))
    eig = np.linalg.eigvals(_system_matrix(c))
    np.testing.assert_allclose(eig.real, 0.0, atol=1e-9 * c.Omega)
    im = np.sort(np.abs(eig.imag)) / c.Omega
    np.testing.assert_allclose(im, np.sort([nu, nu, nu - 1, nu - 1, nu + 1, nu + 1]), rtol=1e-10, atol=1e-10)


# ----------------------------------------------------------------------------
# classical steady flapping (eps = 0)
# ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "theta0,theta_t,lam,n_H,K1",
    [
        (0.26, -0.17453, -0.046, 1.0, 0.0),
        (0.1, 0.0, 0.03, 1.0, 0.0),
        (0.3, -0.25, -0.07, 2.5, 0.0),
        (0.26, -0.17453, -0.046, 1.0, 0.5773),
    ],
)
def test_hover_steady_coning_with_weight(theta0, theta_t, lam, n_H, K1):
    # Mean flap moment balance, eps = 0, hover:
    #   I Omega^2 a0 = (rho a c R^4 Omega^2/2)(theta0/4 + theta_t/5 + lam/3 - K1 a0/4)
    #                  - n_H M_beta
    # => a0 = [gamma/8 (theta0 + 4/5 theta_t + 4/3 lam) - n_H M_beta/(I_beta Omega^2)]
    #         / (1 + gamma K1/8)
    # (pitch-flap coupling is an aerodynamic flap spring gamma K1/8).
    c = BASE.replace(theta0=theta0, theta_t=theta_t, lam=lam, n_H=n_H, K1=K1)
    a0, a1, b1 = steady_flapping(c)
    g = c.gamma
    expected = (g / 8.0 * (theta0 + 0.8 * theta_t + 4.0 / 3.0 * lam) - n_H * c.M_beta / (c.I_beta * c.Omega**2)) / (
        1.0 + g * K1 / 8.0
    )
    assert a0 == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert abs(a1) < 1e-14 and abs(b1) < 1e-14
    # the coning mode frequency carries the same aerodynamic spring
    _, K, _ = tpp_matrices(c)
    assert K[0, 0] == pytest.approx(c.Omega**2 * (1.0 + g * K1 / 8.0), rel=1e-12)


@pytest.mark.parametrize("mu", [0.1, 0.2, 0.3])
def test_forward_flight_classical_flapping(mu):
    # Glauert-Lock / Gessow-Myers first-harmonic flapping, eps = K1 = K_beta = 0,
    # no cyclic, no rates (lam positive up):
    #   a0 = gamma/8 [theta0 (1 + mu^2) + theta_t (4/5 + 2/3 mu^2) + 4/3 lam] - M_beta n_H/(I Omega^2)
    #   a1 = 2 mu (4/3 theta0 + theta_t + lam)/(1 - mu^2/2)
    #   b1 = 4/3 mu a0/(1 + mu^2/2)
    c = BASE.replace(mu=mu, lam=-0.03)
    a0, a1, b1 = steady_flapping(c)
    th0, tt, lam, g = c.theta0, c.theta_t, c.lam, c.gamma
    a0_cl = g / 8.0 * (th0 * (1 + mu**2) + tt * (0.8 + 2.0 / 3.0 * mu**2) + 4.0 / 3.0 * lam) - c.n_H * c.M_beta / (
        c.I_beta * c.Omega**2
    )
    a1_cl = 2.0 * mu * (4.0 / 3.0 * th0 + tt + lam) / (1.0 - mu**2 / 2.0)
    b1_cl = 4.0 / 3.0 * mu * a0_cl / (1.0 + mu**2 / 2.0)
    assert a0 == pytest.approx(a0_cl, rel=1e-11)
    assert a1 == pytest.approx(a1_cl, rel=1e-11)
    assert b1 == pytest.approx(b1_cl, rel=1e-11)
    # teetering / tail-rotor variant: coning preset (precone), only a1, b1 solved;
    # the same classical a1, b1 with the preset a0, and the coning row left unbalanced
    a0p = 0.048
    a0f, a1f, b1f = steady_flapping(c.replace(a0=a0p), fix_a0=True)
    assert a0f == a0p
    assert a1f == pytest.approx(a1_cl, rel=1e-11)
    assert b1f == pytest.approx(4.0 / 3.0 * mu * a0p / (1.0 + mu**2 / 2.0), rel=1e-11)
    acc = flap_accelerations(c.replace(a0=a0p, a1=a1f, b1=b1f))
    assert abs(acc[1]) < 1e-10 and abs(acc[2]) < 1e-10
    assert abs(acc[0]) > 1.0


def test_hover_cyclic_and_rate_response():
    # Hover, eps = K1 = K_beta = 0: flapping equivalence a1 = -B1c, b1 = A1c
    # (forward cyclic tilts the disk forward), and the gyroscopic/aerodynamic
    # response to hub rates (disk lags the shaft):
    #   a1 = p_bar - (16/gamma)(q_bar - pdot/(2 Omega^2)),
    #   b1 = -q_bar - (16/gamma)(p_bar + qdot/(2 Omega^2)).
    c = BASE.replace(A1c=0.04, B1c=-0.03)
    _, a1, b1 = steady_flapping(c)
    assert a1 == pytest.approx(0.03, rel=1e-12)
    assert b1 == pytest.approx(0.04, rel=1e-12)
    c = BASE.replace(p_w=0.4, q_w=-0.25, pdot_w=1.5, qdot_w=-2.0)
    _, a1, b1 = steady_flapping(c)
    Om, g = c.Omega, c.gamma
    pb, qb = c.p_w / Om, c.q_w / Om
    assert a1 == pytest.approx(pb - 16.0 / g * (qb - c.pdot_w / (2 * Om**2)), rel=1e-11)
    assert b1 == pytest.approx(-qb - 16.0 / g * (pb + c.qdot_w / (2 * Om**2)), rel=1e-11)


def test_hub_moments_of_spring_and_offset():
    # eps = 0: only the spring reaction reaches the hub, M_w = n_b K_beta a1/2,
    # L_w = n_b K_beta b1/2 (aft tilt -> nose-up moment, tilt to psi = 90 deg ->
    # advancing side down), at any mu and whatever the aerodynamics.
    c = BASE.replace(n_b=4, K_beta=4.0e4, mu=0.2, a1=0.03, b1=-0.02, a1d=0.3, b1d=-0.5, a1dd=20.0, b1dd=-10.0)
    out = loads(c)
    assert out["M_w"] == pytest.approx(2 * 4.0e4 * 0.03, rel=1e-12)
    assert out["L_w"] == pytest.approx(2 * 4.0e4 * -0.02, rel=1e-12)
    # eps > 0, hover, steady flapping under cyclic: the classical offset-hinge hub
    # moment n_b/2 e S_beta Omega^2 (a1, b1); the aerodynamic part of the 1/rev hinge
    # shear adds a relative O(eps) correction (here ~1.4 eps).
    for eps in (0.02, 0.05):
        c = _uniform_blade(eps, n_b=4, B1c=0.05, A1c=0.03)
        a = steady_flapping(c)
        c = c.replace(a0=a[0], a1=a[1], b1=a[2])
        out = loads(c)
        k = c.n_b / 2.0 * c.e * c.S_beta * c.Omega**2
        assert out["M_w"] / (k * a[1]) == pytest.approx(1.0, abs=2.0 * eps)
        assert out["L_w"] / (k * a[2]) == pytest.approx(1.0, abs=2.0 * eps)
        assert out["M_w"] / (k * a[1]) > 1.0


def test_hub_rate_coriolis_completion():
    # The Coriolis acceleration 2 omega x (Omega r e_t) of the blade mass, carried by
    # the hinge shear at radius e: Delta M_w = -n_b Omega e (e m_b + S_beta) p,
    # Delta L_w = +n_b Omega e (e m_b + S_beta) q; no steady thrust change.
    c = _uniform_blade(0.05, n_b=3, mu=0.2, p_w=0.3, q_w=-0.2, a1=0.03, b1=0.01)
    l0, l1 = loads(c), loads(c, hub_rate_inertia=True)
    k = c.n_b * c.Omega * c.e * (c.e * c.blade_mass + c.S_beta)
    assert l1["M_w"] - l0["M_w"] == pytest.approx(-k * c.p_w, rel=1e-12)
    assert l1["L_w"] - l0["L_w"] == pytest.approx(k * c.q_w, rel=1e-12)
    assert abs(l1["T"] - l0["T"]) < 1e-12 * l0["T"]


# ----------------------------------------------------------------------------
# rotating-frame single blade versus tip-path-plane steady solution
# ----------------------------------------------------------------------------
_SB_CASE = _uniform_blade(0.05, K_beta=1.5e4, K1=0.2, lam=-0.02, p_w=0.1, q_w=-0.05, B1c=0.02, A1c=-0.01)


@pytest.mark.parametrize("mu", [0.0, 0.15, 0.3])
def test_single_blade_time_history_matches_steady_flapping(mu):
    c = _SB_CASE.replace(mu=mu)
    (a0, a1, b1), info = single_blade_time_history(c, full_output=True)
    assert info["periodicity"] < 1e-12
    s = steady_flapping(c)
    scale = max(abs(a1), abs(b1))
    if mu == 0.0:
        # constant coefficients: the exact periodic motion is purely first harmonic,
        # so the time history and the tip-path-plane solution coincide
        np.testing.assert_allclose([a0, a1, b1], s, rtol=0, atol=1e-11)
        ak, bk = info["harmonics"]
        assert np.max(np.abs(ak[1:])) < 1e-12 and np.max(np.abs(bk[1:])) < 1e-12
    else:
        # periodic coefficients (mu sin psi ...): the true motion has higher
        # harmonics that feed back into the first; harmonic balance with enough
        # harmonics reproduces the time history to integration accuracy ...
        h0, ha, hb = periodic_flapping(c, n_harmonics=10)
        np.testing.assert_allclose([a0, a1, b1], [h0, ha[0], hb[0]], rtol=0, atol=1e-10)
        # ... and the first-harmonic (tip-path-plane) truncation differs from it by
        # the feedback of the 2/rev motion through the mu terms, err ~ (0.5-0.9) mu
        # |beta_2| (1e-4 rad at mu = 0.15, 1e-3 rad at mu = 0.3: 0.4-1 % of the
        # 1/rev amplitude)
        ak, bk = info["harmonics"]
        beta2 = max(abs(ak[1]), abs(bk[1]))
        err = np.max(np.abs(np.array(s) - [a0, a1, b1]))
        assert err < 1.5 * mu * beta2
        assert err < 0.02 * scale
        # the n_harmonics = 1 balance is the first-harmonic problem itself
        g0, ga, gb = periodic_flapping(c, n_harmonics=1)
        np.testing.assert_allclose([g0, ga[0], gb[0]], s, rtol=0, atol=1e-13)


def test_single_blade_exact_trig_and_start_independence():
    # The nonlinear (exact trig) blade equation: the periodic orbit found from rest
    # equals the harmonic-balance orbit; starting from the steady guess gives the same.
    c = _SB_CASE.replace(mu=0.3)
    th_zero = single_blade_time_history(c, exact_trig=True, start="zero")
    th_steady = single_blade_time_history(c, exact_trig=True, start="steady")
    h0, ha, hb = periodic_flapping(c, n_harmonics=10, exact_trig=True)
    np.testing.assert_allclose(th_zero, th_steady, rtol=0, atol=1e-11)
    np.testing.assert_allclose(th_zero, [h0, ha[0], hb[0]], rtol=0, atol=1e-10)


# ----------------------------------------------------------------------------
# conservation and symmetry
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("eps,mu", [(0.0, 0.0), (0.05, 0.15), (0.08, 0.3)])
def test_energy_balance_exact_kinematics(eps, mu):
    # Per strip F.U = D' U_T (lift is perpendicular to the section velocity), and
    # U = V_air - omega_h x rho - v_rel, hence exactly
    #   Q Omega = P_profile - mu Omega R H - lam Omega R T_aero + p L_aero + q M_aero + P_flap,
    # the classical rotor energy balance (profile + parasite + induced/climb power),
    # with the hub-rate and flapping work added.  Holds for exact kinematics.
    rng = np.random.default_rng(11 + int(100 * mu))
    base = BASE.replace(n_b=3, eps=eps, K1=0.3, delta=0.012)
    for _ in range(3):
        c = _random_state(rng, base, mu)
        o = loads(c, exact_trig=True)
        V = c.Omega * c.R
        rhs = (
            o["P_profile"]
            - mu * V * o["H"]
            - c.lam * V * o["T_aero"]
            + c.p_w * o["L_aero"]
            + c.q_w * o["M_aero"]
            + o["flap_power"]
        )
        scale = abs(o["P_profile"]) + abs(o["Q"] * c.Omega)
        assert o["Q"] * c.Omega == pytest.approx(rhs, abs=1e-12 * scale)


def _rotate_frame(c, chi):
    """The same physical state seen from hub-wind axes rotated by chi about z_W
    (x -> y).  Blade azimuths shift by +chi; cos/sin pairs written as
    -c cos psi - s sin psi, and (x, y) vector components, transform as below."""
    co, si = math.cos(chi), math.sin(chi)

    def pair(cc, ss):  # (a1, b1), (A1c, B1c) and their rates
        return cc * co - ss * si, cc * si + ss * co

    def vec(x, y):  # (p, q), (pdot, qdot)
        return x * co + y * si, -x * si + y * co

    a1, b1 = pair(c.a1, c.b1)
    a1d, b1d = pair(c.a1d, c.b1d)
    a1dd, b1dd = pair(c.a1dd, c.b1dd)
    A1c, B1c = pair(c.A1c, c.B1c)
    p, q = vec(c.p_w, c.q_w)
    pd, qd = vec(c.pdot_w, c.qdot_w)
    return c.replace(
        a1=a1, b1=b1, a1d=a1d, b1d=b1d, a1dd=a1dd, b1dd=b1dd, A1c=A1c, B1c=B1c, p_w=p, q_w=q, pdot_w=pd, qdot_w=qd
    )


@pytest.mark.parametrize("exact_trig", [False, True])
def test_hover_frame_rotation_equivariance(exact_trig):
    # In hover the choice of x_W is arbitrary: rotating the frame by chi must rotate
    # (H, Y) as the force (-H, Y), (L_w, M_w) as a vector and (a1dd, b1dd) like
    # (a1, b1), and leave T, Q, a0dd unchanged.  This ties the cos and sin members
    # of every pair (cyclic, flapping, rates, accelerations, Coriolis) together.
    rng = np.random.default_rng(7)
    base = BASE.replace(n_b=3, eps=0.06, K_beta=2.0e4, K1=0.4)
    for chi in (0.7, 2.5, -1.9):
        c = _random_state(rng, base, 0.0)
        r = _rotate_frame(c, chi)
        lo, lr = loads(c, exact_trig=exact_trig), loads(r, exact_trig=exact_trig)
        fo = flap_accelerations(c, exact_trig=exact_trig)
        fr = flap_accelerations(r, exact_trig=exact_trig)
        co, si = math.cos(chi), math.sin(chi)
        fs, ms = abs(lo["T"]), abs(lo["Q"])
        assert lr["T"] == pytest.approx(lo["T"], abs=1e-12 * fs)
        assert lr["Q"] == pytest.approx(lo["Q"], abs=1e-12 * ms)
        assert lr["H"] == pytest.approx(lo["H"] * co - lo["Y"] * si, abs=1e-12 * fs)
        assert lr["Y"] == pytest.approx(lo["H"] * si + lo["Y"] * co, abs=1e-12 * fs)
        assert lr["L_w"] == pytest.approx(lo["L_w"] * co + lo["M_w"] * si, abs=1e-12 * ms)
        assert lr["M_w"] == pytest.approx(-lo["L_w"] * si + lo["M_w"] * co, abs=1e-12 * ms)
        sa = c.Omega**2
        assert fr[0] == pytest.approx(fo[0], abs=1e-12 * sa)
        assert fr[1] == pytest.approx(fo[1] * co - fo[2] * si, abs=1e-12 * sa)
        assert fr[2] == pytest.approx(fo[1] * si + fo[2] * co, abs=1e-12 * sa)


@pytest.mark.parametrize("exact_trig", [False, True])
def test_reversed_advance_ratio_symmetry(exact_trig):
    # mu -> -mu is the frame rotated by 180 deg: with every cos/sin pair and the
    # rates negated, T, Q and a0dd are unchanged and H, Y, L_w, M_w, a1dd, b1dd
    # change sign.
    rng = np.random.default_rng(3)
    base = BASE.replace(n_b=4, eps=0.05, K_beta=1.0e4, K1=0.25)
    c = _random_state(rng, base, 0.27)
    r = _rotate_frame(c, math.pi).replace(mu=-c.mu)
    lo, lr = loads(c, exact_trig=exact_trig), loads(r, exact_trig=exact_trig)
    fs, ms = abs(lo["T"]), abs(lo["Q"])
    for k, sgn, sc in (("T", 1, fs), ("Q", 1, ms), ("H", -1, fs), ("Y", -1, fs), ("L_w", -1, ms), ("M_w", -1, ms)):
        assert lr[k] == pytest.approx(sgn * lo[k], abs=1e-12 * sc), k
    fo = np.array(flap_accelerations(c, exact_trig=exact_trig))
    fr = np.array(flap_accelerations(r, exact_trig=exact_trig))
    np.testing.assert_allclose(fr, fo * [1, -1, -1], rtol=0, atol=1e-12 * c.Omega**2)


def test_small_angle_mode_is_the_limit_of_exact_trig():
    # Scaling every small quantity (flapping and its rates, inflow, pitch, hub
    # rates and accelerations, weight term, drag coefficient) by kappa, the
    # exact-trig and small-angle results must converge: the first-order outputs
    # (T, hub moments, flap accelerations) differ by O(kappa^2) relative (halving
    # kappa divides the difference by 4); the second-order in-plane outputs H, Y, Q
    # at least by O(kappa) (the drag of the exact U_T term -s beta (q sin psi -
    # p cos psi) is third order there; with delta = 0 they too go like kappa^2).
    base = RotorCase(eps=0.05, mu=0.25, K_beta=2.0e4, K1=0.3, n_b=3)

    def scaled(k):
        return base.replace(
            lam=-0.5 * k,
            p_w=3 * k,
            q_w=-2 * k,
            pdot_w=10 * k,
            qdot_w=-8 * k,
            theta0=2.5 * k,
            theta_t=-1.5 * k,
            A1c=0.5 * k,
            B1c=0.8 * k,
            n_H=5 * k,
            delta=0.1 * k,
            a0=0.8 * k,
            a1=0.6 * k,
            b1=-0.4 * k,
            a0d=20 * k,
            a1d=-15 * k,
            b1d=10 * k,
            a0dd=100 * k,
            a1dd=-200 * k,
            b1dd=300 * k,
        )

    def rel_diff(k):
        c = scaled(k)
        ls, le = loads(c), loads(c, exact_trig=True)
        fs = np.array(flap_accelerations(c))
        fe = np.array(flap_accelerations(c, exact_trig=True))
        return np.array([abs(le[n] - ls[n]) / abs(ls[n]) for n in LOAD_KEYS] + list(np.abs(fe - fs) / np.abs(fs)))

    d1, d2 = rel_diff(0.01), rel_diff(0.005)
    assert np.all(d1 < 3e-3)
    ratio = d2 / d1
    first_order = [0, 4, 5, 6, 7, 8]  # T, L_w, M_w, a0dd, a1dd, b1dd
    np.testing.assert_allclose(ratio[first_order], 0.25, atol=0.02)
    assert np.all(ratio[[1, 2, 3]] < 0.55)  # H, Y, Q


# ----------------------------------------------------------------------------
# quadrature convergence
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("exact_trig", [False, True])
def test_quadrature_convergence(exact_trig):
    # Small-angle integrands are polynomials in x (degree <= 6) and trigonometric
    # polynomials in psi of low degree; with exact trig they are analytic.  Doubling
    # n_r and n_psi from the defaults must change nothing beyond round-off.
    rng = np.random.default_rng(5)
    c = _random_state(rng, BASE.replace(n_b=3, eps=0.05, K_beta=1e4, K1=0.3), 0.3)
    lo, lh = loads(c, exact_trig=exact_trig), loads(c, 32, 128, exact_trig=exact_trig)
    for k in LOAD_KEYS:
        sc = abs(lo["T"]) if k in ("T", "H", "Y") else abs(lo["Q"])
        assert abs(lh[k] - lo[k]) <= 1e-10 * max(abs(lo[k]), 1e-3 * sc), k
    fo = np.array(flap_accelerations(c, exact_trig=exact_trig))
    fh = np.array(flap_accelerations(c, 32, 128, exact_trig=exact_trig))
    assert np.all(np.abs(fh - fo) <= 1e-10 * np.maximum(np.abs(fo), 1e-3 * c.Omega**2))
    # and the defaults are far from under-resolved: half the points still agree
    ll = loads(c, 8, 32, exact_trig=exact_trig)
    for k in LOAD_KEYS:
        sc = abs(lo["T"]) if k in ("T", "H", "Y") else abs(lo["Q"])
        assert abs(ll[k] - lo[k]) <= 1e-8 * max(abs(lo[k]), 1e-3 * sc), k
