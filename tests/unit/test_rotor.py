"""Main- and tail-rotor checks against physics that does not use the closed forms.

(The term-by-term check against an independent blade-element integration is
in test_rotor_oracle.py.)
"""

import math

import numpy as np
import pytest

from helidyn.config.loader import load_aircraft
from helidyn.model import rotor
from helidyn.model.indices import (
    MR_A0DD,
    MR_A1SDD,
    MR_B1SDD,
    MR_FLAG,
    MR_L,
    MR_M,
    MR_MU,
    MR_N,
    MR_Q,
    MR_T,
    MR_VI,
    MR_X,
    MR_Y,
    MR_Z,
    NMR_OUT,
    NRP,
    P_TR,
    RP_A,
    RP_G,
    RP_IBETA,
    RP_K1,
    RP_MBETA,
    RP_PRECONE,
    RP_R,
    RP_THETA_T,
)
from helidyn.model.params import build_parameters

AC = load_aircraft()
RHO0 = 0.0023769


def _rp(eps=0.0, kbeta=0.0, k1=0.0, teeter=True, mbeta=3308.9):
    mr = AC.main_rotor
    return rotor.rotor_parameters(
        mr.radius,
        mr.lift_slope,
        mr.solidity,
        mr.blades,
        mr.chord,
        eps,
        mr.flap_inertia,
        mbeta,
        kbeta,
        k1,
        mr.twist,
        mr.precone,
        teeter,
    )


def _mr(
    rp,
    u,
    v,
    w,
    p=0.0,
    q=0.0,
    r=0.0,
    theta0=0.25,
    a1s_c=0.0,
    b1s_c=0.0,
    a0=0.048,
    a1s=0.0,
    b1s=0.0,
    a1sd=0.0,
    b1sd=0.0,
    a0d=0.0,
    cw=False,
    omega=32.88,
    tilt=0.0,
):
    out = np.zeros(NMR_OUT)
    rotor.main_rotor(
        rp,
        RHO0,
        omega,
        math.cos(tilt),
        math.sin(tilt),
        u,
        v,
        w,
        p,
        q,
        r,
        0.0,
        0.0,
        0.0,
        1.0,
        theta0,
        a1s_c,
        b1s_c,
        a0,
        a1s,
        b1s,
        a0d,
        a1sd,
        b1sd,
        cw,
        out,
    )
    return out


def test_hover_induced_velocity_is_momentum_theory():
    out = _mr(_rp(), 0.0, 0.0, 0.0, theta0=0.2)
    T = out[MR_T]
    A = math.pi * AC.main_rotor.radius**2
    assert out[MR_VI] == pytest.approx(math.sqrt(T / (2 * RHO0 * A)), rel=1e-10)
    assert out[MR_FLAG] == 0


def test_climb_induced_velocity_is_momentum_theory():
    vc = 20.0  # climb: air comes down through the disk, w_hub = -vc
    out = _mr(_rp(), 0.0, 0.0, -vc, theta0=0.25)
    T = out[MR_T]
    vh2 = T / (2 * RHO0 * math.pi * 22**2)
    vi = -vc / 2 + math.sqrt((vc / 2) ** 2 + vh2)  # classical axial-climb momentum result
    assert out[MR_VI] == pytest.approx(vi, rel=1e-9)


def test_flap_mode_decay_is_16_over_gamma_omega():
    """Hover, eps = 0: every flapping mode decays with time constant 16/(gamma Omega)."""
    for teeter in (True, False):
        rp = _rp(teeter=teeter)
        gam = rotor.lock_number(rp, RHO0)
        s = rotor.flap_system(rp, gam, 32.88, 0.0, -0.05, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0)
        D = np.array(s[0:9]).reshape(3, 3)
        K = np.array(s[9:18]).reshape(3, 3)
        idx = [1, 2] if teeter else [0, 1, 2]
        n = len(idx)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K[np.ix_(idx, idx)], -D[np.ix_(idx, idx)]]])
        ev = np.linalg.eigvals(A)
        assert np.allclose(ev.real, -gam * 32.88 / 16, rtol=1e-12)


def test_flap_frequency_matches_blade_dynamics_without_aerodynamics():
    """gamma -> 0: coning natural frequency^2 = K_beta/I_beta + Omega^2 (1 + e S_beta/I_beta)
    (spring plus centrifugal stiffness of a blade hinged at e; derived here, not from the notes)."""
    eps, kb, om = 0.05, 2.0e5, 30.0
    rp = _rp(eps=eps, kbeta=kb, teeter=False)
    s = rotor.flap_system(rp, 0.0, om, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ib, sb, e = rp[RP_IBETA], rp[RP_MBETA] / rp[RP_G], eps * rp[RP_R]
    assert s[9] == pytest.approx(kb / ib + om**2 * (1 + e * sb / ib), rel=1e-12)
    # lateral/longitudinal rows: the rotating natural frequency seen in the non-rotating frame is (p - 1) Omega
    assert s[13] == pytest.approx(s[9] - om**2, rel=1e-12)


@pytest.mark.parametrize("psi", [0.3, 1.2, 2.5, -2.0])
def test_invariance_under_rotation_of_the_flight_direction(psi):
    """Flying along azimuth psi with cyclic and flapping rotated by psi gives the loads rotated by psi."""
    rp = _rp(eps=0.05, kbeta=2e4, teeter=False)
    V, w = 120.0, 8.0
    ref = _mr(rp, V, 0.0, w, p=0.1, q=-0.05, a1s_c=0.02, b1s_c=-0.04, a1s=0.03, b1s=-0.01, a1sd=0.1, b1sd=0.2)
    c, s = math.cos(psi), math.sin(psi)

    def rot(x, y):  # vectors (velocity, rates, forces) rotate with the frame
        return x * c - y * s, x * s + y * c

    def flap(a, b):  # flapping/cyclic pairs: hub-wind values unchanged, a = a_s cos - b_s sin
        return a * c + b * s, -a * s + b * c

    pr, qr = rot(0.1, -0.05)
    ac_, bc_ = flap(0.02, -0.04)
    a_, b_ = flap(0.03, -0.01)
    ad_, bd_ = flap(0.1, 0.2)
    out = _mr(rp, V * c, V * s, w, p=pr, q=qr, a1s_c=ac_, b1s_c=bc_, a1s=a_, b1s=b_, a1sd=ad_, b1sd=bd_)
    assert out[MR_T] == pytest.approx(ref[MR_T], rel=1e-12)
    assert out[MR_Q] == pytest.approx(ref[MR_Q], rel=1e-12)
    assert out[MR_MU] == pytest.approx(ref[MR_MU], rel=1e-12)
    fx, fy = rot(ref[MR_X], ref[MR_Y])
    assert out[MR_X] == pytest.approx(fx, abs=1e-8 * ref[MR_T])
    assert out[MR_Y] == pytest.approx(fy, abs=1e-8 * ref[MR_T])
    assert out[MR_Z] == pytest.approx(ref[MR_Z], rel=1e-12)
    ml, mm = rot(ref[MR_L], ref[MR_M])
    assert out[MR_L] == pytest.approx(ml, abs=1e-8 * ref[MR_Q])
    assert out[MR_M] == pytest.approx(mm, abs=1e-8 * ref[MR_Q])
    assert out[MR_N] == pytest.approx(ref[MR_N], rel=1e-12)
    assert math.hypot(out[MR_A1SDD], out[MR_B1SDD]) == pytest.approx(
        math.hypot(ref[MR_A1SDD], ref[MR_B1SDD]), rel=1e-10
    )


def test_mirror_symmetry_clockwise_rotor():
    """A clockwise rotor is the mirror image (in the body x-z plane) of the counter-clockwise one."""
    rp = _rp(eps=0.04, kbeta=1e4, teeter=False)
    a = _mr(rp, 100.0, 10.0, 5.0, p=0.1, q=0.05, r=-0.2, a1s_c=0.02, b1s_c=-0.03, a1s=0.01, b1s=0.02, cw=False)
    b = _mr(rp, 100.0, -10.0, 5.0, p=-0.1, q=0.05, r=0.2, a1s_c=-0.02, b1s_c=-0.03, a1s=0.01, b1s=-0.02, cw=True)
    for k, sgn in (
        (MR_X, 1),
        (MR_Y, -1),
        (MR_Z, 1),
        (MR_L, -1),
        (MR_M, 1),
        (MR_N, -1),
        (MR_A1SDD, 1),
        (MR_B1SDD, -1),
        (MR_T, 1),
        (MR_Q, 1),
    ):
        assert b[k] == pytest.approx(sgn * a[k], rel=1e-12, abs=1e-12)


def test_tail_rotor_delta3_and_quasi_static_flapping():
    """AH-1G tail rotor: K1 = tan(30 deg) = 0.5773 (seed); the quasi-static flapping solves rows 2-3
    of the flapping equation with all derivatives zero."""
    assert AC.tail_rotor.pitch_flap_coupling == pytest.approx(math.tan(math.radians(30.0)), abs=1e-4)
    p = build_parameters(AC)
    rp = p[P_TR : P_TR + NRP]
    gam = rotor.lock_number(rp, RHO0)
    for mu, lam, pb, qb in ((0.0, -0.04, 0.0, 0.0), (0.2, -0.01, 0.002, -0.003), (0.3, 0.01, -0.004, 0.001)):
        a1, b1 = rotor.tail_rotor_flapping(gam, rp[RP_K1], mu, rp[RP_PRECONE], 0.2, 0.0, lam, pb, qb)
        dd = rotor.flap_accelerations(
            rp, gam, 1.0, mu, lam, pb, qb, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0, rp[RP_PRECONE], a1, b1, 0.0, 0.0, 0.0
        )
        assert abs(dd[1]) < 1e-12 and abs(dd[2]) < 1e-12


def test_inflow_never_nan_and_bounded_over_all_conditions():
    """Hover, climb, vortex ring, windmill and edgewise flight: a root, finite and flagged."""
    flags = set()
    for ct in (-0.004, 0.0, 0.002, 0.0042, 0.008):
        for mu in (0.0, 0.005, 0.02, 0.05, 0.1, 0.3):
            for mu_z in np.linspace(-0.3, 0.3, 61):
                lam, nu, c, flag = rotor.solve_inflow(mu, mu_z, ct, 0.004)
                assert math.isfinite(lam) and abs(nu) < 0.5
                flags.add(flag)
                if flag == 0:  # pure momentum theory: the equation holds
                    assert abs(lam - mu_z + c / (2 * math.hypot(mu, lam) + 1e-300)) < 1e-9
    assert 1 in flags


def test_vortex_ring_curve_is_continuous_with_momentum_theory_at_its_ends():
    ct = 0.0042
    lh = math.sqrt(ct / 2)
    nu_hover = rotor.solve_inflow(0.0, 0.0, ct, 0.0)[1]
    nu_vrs0 = rotor.solve_inflow(0.0, 1e-6, ct, 0.0)[1]
    assert nu_vrs0 == pytest.approx(nu_hover, rel=1e-3)
    # descent at 1.5 v_h: empirical curve gives about 1.94 v_h (Johnson's curve normalised by 1.15)
    nu = rotor.solve_inflow(0.0, 1.5 * lh, ct, 0.0)[1]
    assert nu / lh == pytest.approx(2.232 / 1.15, rel=1e-3)
    # beyond 2 v_h: windmill-brake momentum root  nu = (Vz - sqrt(Vz^2 - 4))/2 v_h
    vz = 3.0
    nu = rotor.solve_inflow(0.0, vz * lh, ct, 0.0)[1]
    assert nu / lh == pytest.approx((vz - math.sqrt(vz**2 - 4)) / 2, rel=1e-6)


def test_inflow_residual_slope_is_its_derivative():
    """The analytic slope and curvature the iteration uses agree with central differences.

    Over plain momentum theory, ground effect and the vortex-ring blend (both
    sides of the ground-effect and VRS branches).  Central differences with
    h = 1e-6 carry an O(h^2 g''') truncation plus 1e-16/h round-off, about
    1e-8 of the slope here; 1e-5 relative (on a slope of order 1) leaves
    room and would still catch any wrong term (each is of order 0.01-1).
    """
    rng = np.random.default_rng(7)
    worst = worst2 = 0.0
    n_exact = 0
    for _ in range(3000):
        mu = rng.choice([0.0, rng.uniform(0.0, 0.4)])
        mu_z = rng.uniform(-0.1, 0.15)
        ct0 = rng.uniform(-0.002, 0.016)
        ctl = rng.uniform(0.0, 0.17)
        vrs_w = rng.choice([0.0, rng.uniform(0.0, 1.0)])
        ge = rng.choice([0.0, rng.uniform(0.0, 0.5)])
        lam = rng.uniform(-0.15, 0.1)
        if abs(lam) < 2e-4 or math.hypot(mu, lam) < 1e-3:
            continue  # the 1e-9 clamp of sqrt(mu^2 + lam^2) and the ge kink at lam = 0
        h = 1e-6
        g, dg, d2g, exact = rotor._inflow_residual(lam, mu, mu_z, ct0, ctl, vrs_w, ge)
        _gp, dgp, _, _ = rotor._inflow_residual(lam + h, mu, mu_z, ct0, ctl, vrs_w, ge)
        _gm, dgm, _, _ = rotor._inflow_residual(lam - h, mu, mu_z, ct0, ctl, vrs_w, ge)
        fd = (_gp - _gm) / (2 * h)
        worst = max(worst, abs(dg - fd) / max(1.0, abs(fd)))
        if exact:
            n_exact += 1
            fd2 = (dgp - dgm) / (2 * h)
            worst2 = max(worst2, abs(d2g - fd2) / max(1.0, abs(fd2)))
        else:
            assert d2g == 0.0
    assert worst < 1e-5, worst
    # the curvature (Halley's step) where it is exact: plain momentum theory, including with vrs_w
    # given but outside the vortex-ring range; curvatures reach ~1e3 near hover, so relative 1e-4
    assert n_exact > 500 and worst2 < 1e-4, (n_exact, worst2)


@pytest.mark.parametrize(
    "teeter, cw, tilt", [(True, False, 0.0), (True, True, 0.05), (False, False, 0.08), (False, True, -0.03)]
)
def test_flap_acceleration_increment_equals_a_reevaluation(teeter, cw, tilt):
    """The closed-form second pass: the change of the flapping accelerations with the airframe
    angular accelerations (and, for the teetering rotor, the load factor) equals evaluating the
    rotor again, in hub-body axes, mirrored rotor and tilted shaft included.

    A sideslipping, rolling and pitching condition with flapping rates, so every
    rotation of the derivation matters.  Round-off of two evaluations of
    accelerations about 10-100 rad/s^2: 1e-10 absolute is far below the
    increments (about 0.3-2 rad/s^2) and far above round-off.
    """
    rp = _rp(eps=0.0 if teeter else 0.05, kbeta=0.0 if teeter else 3000.0, k1=0.3, teeter=teeter)
    base = dict(
        u=150.0,
        v=-20.0,
        w=12.0,
        p=0.2,
        q=-0.1,
        r=0.15,
        theta0=0.22,
        a1s_c=0.03,
        b1s_c=-0.02,
        a1s=0.02,
        b1s=-0.01,
        a1sd=0.05,
        b1sd=-0.04,
        cw=cw,
        tilt=tilt,
    )
    ci, si = math.cos(tilt), math.sin(tilt)
    pd, qd, rd = 0.7, -0.4, 0.3
    dnh = 0.2 if teeter else 0.0  # with coning, the load factor also moves the inflow
    out0 = np.zeros(NMR_OUT)
    out1 = np.zeros(NMR_OUT)
    args = lambda b, pd_, qd_, rd_, nh: (
        rp,
        RHO0,
        32.88,
        ci,
        si,
        b["u"],
        b["v"],
        b["w"],
        b["p"],
        b["q"],
        b["r"],  # noqa: E731
        pd_,
        qd_,
        rd_,
        nh,
        b["theta0"],
        b["a1s_c"],
        b["b1s_c"],
        0.048,
        b["a1s"],
        b["b1s"],
        0.01,
        b["a1sd"],
        b["b1sd"],
        b["cw"],
    )
    rotor.main_rotor(*args(base, 0.0, 0.0, 0.0, 1.0), out0)
    rotor.main_rotor(*args(base, pd, qd, rd, 1.0 + dnh), out1)
    da0, da1, db1 = rotor.flap_acceleration_increment(rp, pd, qd, rd, dnh, ci, si)
    assert abs(out1[MR_A1SDD] - out0[MR_A1SDD]) > 0.1 and abs(out1[MR_B1SDD] - out0[MR_B1SDD]) > 0.1
    assert out1[MR_A1SDD] == pytest.approx(out0[MR_A1SDD] + da1, abs=1e-10)
    assert out1[MR_B1SDD] == pytest.approx(out0[MR_B1SDD] + db1, abs=1e-10)
    assert out1[MR_A0DD] == pytest.approx(out0[MR_A0DD] + da0, abs=1e-10)


def test_tail_rotor_reduced_forms_equal_the_main_rotor_forms_in_their_limit():
    """App. D's reduced tail-rotor forces (docs/equations 3.3, written out) equal the general closed
    forms (sec. 2.5, oracle-verified) with no cyclic, eps = K_beta = 0 and zero flapping derivatives,
    and the flapping written as linear in the inflow solves the flapping equation.

    Random conditions over the whole range (mu to 0.5, climb and descent inflow, rates, K1 up to
    tan 45 deg, coning, twist).  The two evaluations differ only by round-off in sums of terms of
    order 0.1: 1e-14 absolute.
    """
    rng = np.random.default_rng(11)
    for _ in range(500):
        k1 = rng.uniform(0.0, 1.0)
        rp = _rp(eps=0.0, kbeta=0.0, k1=k1, teeter=True)
        rp[RP_THETA_T] = rng.uniform(-0.15, 0.05)
        mu, lam, pb, qb = rng.uniform(0.0, 0.5), rng.uniform(-0.15, 0.1), rng.normal(0, 0.01), rng.normal(0, 0.01)
        theta0, a0, gam = rng.uniform(-0.1, 0.4), rng.uniform(-0.02, 0.06), rng.uniform(2.0, 8.0)
        a1, b1 = rotor.tail_rotor_flapping(gam, k1, mu, a0, theta0, rp[RP_THETA_T], lam, pb, qb)
        delta = rng.uniform(0.008, 0.02)
        t, h, y, q = rotor.tail_rotor_forces(mu, lam, pb, qb, theta0, rp[RP_THETA_T], k1, a0, a1, b1, delta / rp[RP_A])
        tg = rotor.thrust_coefficient_over_f0(rp, mu, lam, pb, theta0, 0.0, a0, a1, b1, 0.0, 0.0)
        hg, yg, qg = rotor.hub_wind_forces(rp, mu, lam, pb, qb, theta0, 0.0, 0.0, delta, a0, a1, b1, 0.0, 0.0, 0.0)
        assert (t, h, y, q) == pytest.approx((tg, hg, yg, qg), abs=1e-14)
        # the flapping from its inflow-linear form solves rows 2-3 of the flapping equation
        # (accelerations of order 10 with the unit rotor speed used here: 1e-12 is round-off)
        dd = rotor.flap_accelerations(
            rp, gam, 1.0, mu, lam, pb, qb, 0.0, 0.0, theta0, 0.0, 0.0, 0.0, a0, a1, b1, 0.0, 0.0, 0.0
        )
        assert abs(dd[1]) < 1e-12 and abs(dd[2]) < 1e-12


def test_inflow_pair_equals_two_single_solves():
    """solve_inflow_pair (main and tail rotor side by side) gives what two solve_inflow calls give,
    over hover, climb, descent through the vortex ring, windmill brake, negative thrust and edgewise
    flight (so every branch after the iteration, bisection included, is exercised)."""
    rng = np.random.default_rng(2)
    cases = [
        (
            rng.choice([0.0, rng.uniform(0.0, 0.4)]),
            rng.uniform(-0.15, 0.15),
            rng.uniform(-0.004, 0.016),
            rng.uniform(0.0, 0.17),
        )
        for _ in range(400)
    ]
    flags = set()
    for a, b in zip(cases[::2], cases[1::2], strict=False):
        got = rotor.solve_inflow_pair(*a, *b)
        want = rotor.solve_inflow(*a) + rotor.solve_inflow(*b)
        assert got == pytest.approx(want, rel=1e-14, abs=1e-16)
        flags.update((got[3], got[7]))
    assert {0, 1} <= flags
