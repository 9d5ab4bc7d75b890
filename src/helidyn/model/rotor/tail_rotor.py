"""The tail rotor of TM-84281 App. D: quasi-static flapping, the reduced T, H, Y and Q forms, T3 and T4.

The main-rotor closed forms of App. C in their quasi-static limit: flapping
(:func:`tail_rotor_flapping`, docs/equations 3.2), thrust, H, Y and torque
(:func:`tail_rotor_forces`, docs/equations 3.3), in the tail-rotor axes of T3 (docs/equations 3.1)
and back to body axes by T4 (docs/equations 3.5).  :func:`tail_rotor` does it in one call;
:func:`tail_rotor_inflow_problem` and :func:`tail_rotor_loads` are its two halves, like those of
:mod:`helidyn.model.rotor.main_rotor`.
"""

from __future__ import annotations

from helidyn._jit import njit
from helidyn.model.indices import (
    RP_A,
    RP_AREA,
    RP_INV_A,
    RP_INV_SA,
    RP_K1,
    RP_PRECONE,
    RP_R,
    RP_SIGMA,
    RP_THETA_T,
    TR_CT,
    TR_FLAG,
    TR_L,
    TR_LAM,
    TR_M,
    TR_MU,
    TR_N,
    TR_Q,
    TR_T,
    TR_VI,
    TR_X,
    TR_Y,
    TR_Z,
)
from helidyn.model.rotor.blade_constants import lock_number
from helidyn.model.rotor.hub_loads import profile_drag_from
from helidyn.model.rotor.inflow import solve_inflow
from helidyn.model.rotor.main_rotor import hub_wind_direction


@njit
def tail_rotor_flapping(gamma, k1, mu, a0, theta0, theta_t, lam, pb, qb):
    """Quasi-static tail-rotor flapping a1, b1 (TM-84281 App. D; docs/equations 3.2)."""
    a1_0, b1_0, da1, db1 = tail_rotor_flapping_in_lambda(gamma, k1, mu, a0, theta0, theta_t, pb, qb)
    return a1_0 + lam * da1, b1_0 + lam * db1


@njit(inline="always")
def tail_rotor_flapping_in_lambda(gamma, k1, mu, a0, theta0, theta_t, pb, qb):
    """The quasi-static flapping as linear functions of the inflow: ``(a1(0), b1(0), da1/dlam, db1/dlam)``.

    TM-84281 App. D; docs/equations 3.2: lam enters only f2, as ``-2 mu lam``, so
    ``da1/dlam = 2 mu (1 + mu^2/2) / Delta`` and
    ``db1/dlam = -2 K1 mu (1 + mu^2/2) / Delta``.
    """
    m2 = mu * mu
    f1 = 4.0 / 3.0 * mu * a0 - 16.0 / gamma * pb - qb
    f2 = 8.0 / 3.0 * k1 * mu * a0 + 16.0 / gamma * qb - mu * (8.0 / 3.0 * theta0 + 2.0 * theta_t) - pb
    inv_det = 1.0 / (1.0 - m2 * m2 / 4.0 + k1 * k1 * (1.0 + 0.5 * m2) * (1.0 + 1.5 * m2))
    a1 = (k1 * (1.0 + 1.5 * m2) * f1 - (1.0 + 0.5 * m2) * f2) * inv_det
    b1 = ((1.0 - 0.5 * m2) * f1 + k1 * (1.0 + 0.5 * m2) * f2) * inv_det
    c = 2.0 * mu * (1.0 + 0.5 * m2) * inv_det
    return a1, b1, c, -k1 * c


@njit(inline="always")
def tail_rotor_forces(mu, lam, pb, qb, theta0, theta_t, k1, a0, a1, b1, d):
    """T/F0, H/F0, Y/F0 and Q/(F0 R) of the tail rotor in its hub-wind axes (TM-84281 App. D; docs/equations 3.3).

    The reduced forms of TM-84281 App. D: the main-rotor expressions (docs/equations 2.5) with
    no cyclic, eps = K_beta = 0 and all flapping derivatives zero, written
    out so that the vanishing terms cost nothing.  ``d = delta / a``.
    tests/unit/test_rotor.py checks them against :func:`thrust_coefficient_over_f0`
    and :func:`hub_wind_forces` in that limit.
    """
    m2 = mu * mu
    t = (
        0.5 * lam
        + theta0 * (1.0 / 3.0 + 0.5 * m2)
        + theta_t * (0.25 + 0.25 * m2)
        + k1 * (0.5 * mu * b1 - a0 * (1.0 / 3.0 + 0.5 * m2))
        + 0.25 * mu * pb
    )
    h = (
        0.5 * d * mu
        + theta0 * (a1 / 3.0 - 0.5 * mu * lam - pb / 6.0)
        + theta_t * (0.25 * a1 - 0.25 * mu * lam - 0.125 * pb)
        + lam * (0.75 * a1 - 0.5 * pb + k1 * (0.5 * mu * a0 - 0.25 * b1))
        + 0.25 * mu * (a0 * a0 + a1 * a1)
        - a0 * b1 / 6.0
        - mu / 16.0 * a1 * pb
        - a0 / 6.0 * qb
        - mu / 16.0 * b1 * qb
        + k1 * (-0.5 * a0 * a1 + a0 * pb / 6.0 + 0.25 * mu * a1 * b1 - mu / 16.0 * a1 * qb - 3.0 * mu / 16.0 * b1 * pb)
    )
    y = (
        theta0 * (b1 / 3.0 + 0.5 * m2 * b1 - 0.75 * mu * a0 + qb / 6.0)
        + theta_t * (0.25 * b1 + 0.25 * m2 * b1 - 0.5 * mu * a0 + 0.125 * qb)
        + lam * (0.75 * b1 - 1.5 * mu * a0 + 0.5 * qb + 0.25 * k1 * a1)
        + a0 * a1 / 6.0
        - m2 * a0 * a1
        + 0.25 * mu * a1 * b1
        + 7.0 * mu / 16.0 * a1 * qb
        - a0 / 6.0 * pb
        + 5.0 * mu / 16.0 * b1 * pb
        + k1
        * (
            0.75 * mu * a0 * a0
            - m2 * a0 * b1
            - 0.5 * a0 * b1
            - a0 * qb / 6.0
            + 0.25 * mu * a1 * a1
            + 0.5 * mu * b1 * b1
            + mu / 16.0 * a1 * pb
            + mu / 16.0 * b1 * qb
        )
    )
    q = (
        0.25 * d * (1.0 + m2)
        - theta0 * (lam / 3.0 + mu / 6.0 * pb)
        - theta_t * (0.25 * lam + 0.125 * mu * pb)
        - 0.5 * lam * lam
        + lam * (k1 * (a0 / 3.0 - 0.25 * mu * b1) - 0.5 * mu * a1)
        - 0.25 * m2 * a0 * a0
        + mu / 3.0 * a0 * b1
        - (0.125 + 3.0 / 16.0 * m2) * a1 * a1
        - (0.125 + m2 / 16.0) * b1 * b1
        + 0.25 * a1 * pb
        + (mu / 3.0 * a0 - 0.25 * b1) * qb
        - 0.125 * (pb * pb + qb * qb)
        + k1 * (mu / 6.0 * a0 * a1 + mu / 6.0 * a0 * pb - 0.125 * m2 * a1 * b1 - 0.125 * a1 * qb - 0.125 * b1 * pb)
    )
    return t, h, y, q


@njit(inline="always")
def tail_rotor(rp, rho, omega_tr, u_tr, v_tr, w_tr, p, r, theta0, top_forward, out, o=0, oo=0):
    """Tail-rotor loads about its hub in body axes (TM-84281 App. D with T3 and T4).

    The main-rotor closed forms in their quasi-static limit (no cyclic,
    eps = K_beta = 0, constant coning = precone, all flapping derivatives
    zero: :func:`tail_rotor_forces`), in TR hub-body axes ``x_T = x, y_T = z, z_T = -y`` (thrust along
    +y body) for a rotor turning bottom-blade-forward (TM-84281 App. D; docs/equations 3.1).
    ``u_tr..w_tr``: TR hub velocity relative to the local air (body axes,
    main-rotor downwash already added by the caller).  ``top_forward``
    evaluates the opposite sense by mirroring in the body x-y plane.

    In two halves like :func:`main_rotor`: :func:`tail_rotor_inflow_problem`
    and :func:`tail_rotor_loads`.
    """
    st = tail_rotor_inflow_problem(rp, rho, omega_tr, u_tr, v_tr, w_tr, p, r, theta0, top_forward, o)
    lam, nu, ct, flag = solve_inflow(st[0], st[1], st[2], st[3])
    tail_rotor_loads(rp, theta0, st, lam, nu, ct, flag, out, o, oo)


@njit(inline="always")
def tail_rotor_inflow_problem(rp, rho, omega_tr, u_tr, v_tr, w_tr, p, r, theta0, top_forward, o=0):
    """First half of :func:`tail_rotor`: T3 to TR hub-wind axes, quasi-static flapping, the inflow problem.

    Returns a tuple whose first four entries are ``(mu, mu_z, ct0, ctl)`` for
    :func:`solve_inflow`.
    """
    sgn = -1.0 if top_forward else 1.0
    w_tr = sgn * w_tr
    p = sgn * p
    R = rp[o + RP_R]
    vr = omega_tr * R
    # TR hub-body velocity: (u_T, v_T, w_T) = (u, w, -v)
    mu, cb, sb = hub_wind_direction(u_tr, w_tr, vr)
    mu_z = -v_tr / vr
    # rates in TR hub-body: p_T = p, q_T = r; then hub-wind
    pw = p * cb + r * sb
    qw = -p * sb + r * cb
    pb, qb = pw / omega_tr, qw / omega_tr
    gam = lock_number(rp, rho, o)
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    a0 = rp[o + RP_PRECONE]
    area = rp[o + RP_AREA]  # pi R^2
    rho_a = rho * area * vr * vr
    f0_rho_a = rp[o + RP_SIGMA] * rp[o + RP_A] * 0.5  # F0 / (rho A (Omega R)^2): C_T = f0_rho_a T/F0
    f0 = rho_a * f0_rho_a
    # a1, b1 are linear in lam; thrust is linear in lam directly (1/2) and through b1 (K1 mu/2)
    a1_0, b1_0, da1, db1 = tail_rotor_flapping_in_lambda(gam, k1, mu, a0, theta0, tt, pb, qb)
    tc0 = tail_rotor_forces(mu, 0.0, pb, qb, theta0, tt, k1, a0, a1_0, b1_0, 0.0)[0]
    tc1 = 0.5 + 0.5 * k1 * mu * db1
    return (
        mu,
        mu_z,
        f0_rho_a * tc0,
        f0_rho_a * tc1,
        sgn,
        cb,
        sb,
        pb,
        qb,
        a1_0,
        b1_0,
        da1,
        db1,
        f0,
        rho_a,
        vr,
        k1,
        tt,
        a0,
        R,
    )


@njit(inline="always")
def tail_rotor_loads(rp, theta0, st, lam, nu, ct, flag, out, o=0, oo=0):
    """Second half of :func:`tail_rotor`: flapping, forces (TM-84281 App. D) and T4 from the inflow solution."""
    mu, _mu_z, _ct0, _ctl, sgn, cb, sb, pb, qb, a1_0, b1_0, da1, db1, f0, rho_a, vr, k1, tt, a0, R = st
    a1 = a1_0 + lam * da1
    b1 = b1_0 + lam * db1
    thrust = ct * rho_a
    delta = profile_drag_from(ct, rp[o + RP_INV_SA])
    _tc, hh, yy, qq = tail_rotor_forces(mu, lam, pb, qb, theta0, tt, k1, a0, a1, b1, delta * rp[o + RP_INV_A])
    h_w = f0 * hh
    y_w = f0 * yy
    torque = f0 * R * qq
    # T4 (TM-84281 App. D; docs/equations 3.5); the torque reaction acts about z_T = -y body
    out[oo + TR_X] = -h_w * cb - y_w * sb
    out[oo + TR_Y] = thrust
    out[oo + TR_Z] = sgn * (-h_w * sb + y_w * cb)
    out[oo + TR_L] = 0.0
    out[oo + TR_M] = -sgn * torque
    out[oo + TR_N] = 0.0
    out[oo + TR_T] = thrust
    out[oo + TR_Q] = torque
    out[oo + TR_LAM] = lam
    out[oo + TR_VI] = nu * vr
    out[oo + TR_MU] = mu
    out[oo + TR_CT] = ct
    out[oo + TR_FLAG] = flag
