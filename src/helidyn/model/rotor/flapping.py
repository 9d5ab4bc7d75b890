"""Main-rotor flapping: the tip-path-plane flapping equation, TM-84281 App. C eq. (1) (docs/equations 2.3),
and the two-bladed teetering rotor of App. C (docs/equations 2.4).

:func:`flap_system` gives the damping, stiffness and forcing of eq. (1) in hub-wind axes,
:func:`flap_accelerations` the flapping accelerations it implies, and
:func:`flap_acceleration_increment` their change with the airframe angular accelerations and the
load factor.
"""

from __future__ import annotations

from helidyn._jit import njit
from helidyn.model.indices import RP_EPS, RP_K1, RP_KE, RP_MB_IB, RP_TEETER, RP_THETA_T
from helidyn.model.rotor.blade_constants import flap_frequency_sq


@njit(inline="always")
def flap_system(rp, gamma, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h, o=0):
    """Tip-path-plane flapping equation (TM-84281 App. C eq. (1); docs/equations 2.3), hub-wind axes.

    ``a_ddot + D a_dot + K a = f`` with identity mass matrix.  Returns the
    entries of ``D`` (1/s), ``K`` (1/s^2) and ``f`` (rad/s^2) as a flat tuple
    ``(D11..D33, K11..K33, f1, f2, f3)``.  ``pdw, qdw`` are the hub-wind
    angular accelerations (rad/s^2), ``n_h`` the normal load factor along the
    shaft.
    """
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    p2 = flap_frequency_sq(rp, gamma, omega, o)
    ke = rp[o + RP_KE]  # 1 + eps R M_beta / (g I_beta)
    c4 = 0.25 - 2.0 / 3.0 * eps + 0.5 * eps * eps
    c3 = 1.0 / 3.0 - eps + eps * eps
    h = 0.5 * (1.0 - eps) ** 2
    g2 = 0.5 * gamma
    mu2 = mu * mu
    w = omega
    w2 = omega * omega
    d11 = w * g2 * c4
    d12 = 0.0
    d13 = -w * gamma * mu / 4.0 * c3
    d21 = 0.0
    d22 = w * g2 * c4
    d23 = w * 2.0
    d31 = -w * gamma * mu / 2.0 * c3
    d32 = -w * 2.0
    d33 = w * g2 * c4
    k11 = w2 * (p2 + gamma * k1 * mu2 / 4.0 * h)
    k12 = -w2 * gamma * mu / 4.0 * (0.5 * eps - eps * eps)
    k13 = -w2 * gamma * k1 * mu / 4.0 * (2.0 / 3.0 - eps)
    k21 = -w2 * gamma * mu / 2.0 * (1.0 / 3.0 - 0.5 * eps)
    k22 = w2 * (p2 - 1.0 + gamma * k1 * mu2 / 8.0 * h)
    k23 = w2 * (g2 * c4 + gamma * mu2 / 8.0 * h)
    k31 = -w2 * gamma * k1 * mu / 2.0 * (2.0 / 3.0 - eps)
    k32 = w2 * (-g2 * c4 + gamma * mu2 / 8.0 * h)
    k33 = w2 * (p2 - 1.0 + 3.0 * gamma * k1 * mu2 / 8.0 * h)
    e4 = 0.25 - eps / 3.0
    e3 = 1.0 / 3.0 - 0.5 * eps
    f1 = (
        g2 * (e4 + 0.5 * mu2 * h) * theta0
        + g2 * ((0.2 - 0.25 * eps) + 0.5 * mu2 * e3) * tt
        - g2 * mu * e3 * b1c
        + gamma * mu / 8.0 * (2.0 / 3.0 - eps) * pb
        + g2 * e3 * lam
        - rp[o + RP_MB_IB] / w2 * n_h
    )
    f2 = g2 * (e4 + 0.25 * mu2 * h) * a1c - 2.0 * ke * pb - g2 * e4 * qb - ke * qdw / w2
    f3 = (
        -g2 * mu * (2.0 / 3.0 - eps) * theta0
        - g2 * mu * (0.5 - 2.0 / 3.0 * eps) * tt
        + g2 * (e4 + 0.75 * mu2 * h) * b1c
        - g2 * e4 * pb
        + 2.0 * ke * qb
        - ke * pdw / w2
        - g2 * mu * h * lam
    )
    return (
        d11,
        d12,
        d13,
        d21,
        d22,
        d23,
        d31,
        d32,
        d33,
        k11,
        k12,
        k13,
        k21,
        k22,
        k23,
        k31,
        k32,
        k33,
        w2 * f1,
        w2 * f2,
        w2 * f3,
    )


@njit(inline="always")
def flap_accelerations(
    rp, gamma, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h, a0, a1, b1, a0d, a1d, b1d, o=0
):
    """Second derivatives (a0dd, a1dd, b1dd) in hub-wind axes (rad/s^2).

    Teetering rotor (TM-84281 App. C; docs/equations 2.4): the coning row is dropped, ``a0`` is held at
    the precone (its derivatives zero) and enters rows 2-3 as a constant.
    """
    s = flap_system(rp, gamma, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h, o)
    a1dd = s[19] - (s[3] * a0d + s[4] * a1d + s[5] * b1d) - (s[12] * a0 + s[13] * a1 + s[14] * b1)
    b1dd = s[20] - (s[6] * a0d + s[7] * a1d + s[8] * b1d) - (s[15] * a0 + s[16] * a1 + s[17] * b1)
    if rp[o + RP_TEETER] > 0.5:
        a0dd = 0.0
    else:
        a0dd = s[18] - (s[0] * a0d + s[1] * a1d + s[2] * b1d) - (s[9] * a0 + s[10] * a1 + s[11] * b1)
    return a0dd, a1dd, b1dd


@njit
def flap_acceleration_increment(rp, dpd, dqd, drd, dn_h, ci, si, o=0):
    """Change of the hub-body flapping accelerations (a0dd, a1sdd, b1sdd) with the airframe accelerations.

    The flapping equation (TM-84281 App. C eq. (1); docs/equations 2.3) is linear in the
    hub-wind angular accelerations and the load factor: they enter the
    forcing only, as ``-k_e qdot_w`` (a1 row), ``-k_e pdot_w`` (b1 row) and
    ``-(M_beta/I_beta) n_H`` (coning row), with
    ``k_e = 1 + eps R M_beta / (g I_beta)``.  Rotated back to hub-body axes
    the sideslip drops out (cos^2 + sin^2), and the mirror sign of a
    clockwise rotor appears twice: ``d a1sdd = -k_e d qdot``,
    ``d b1sdd = -k_e (d pdot cos i_s + d rdot sin i_s)``.  As long as the
    inflow does not change, which holds when the loads do not depend on these
    inputs (teetering rotor: eps = 0, no coning freedom) or n_H is unchanged,
    this equals a re-evaluation of :func:`main_rotor` (tests/unit/test_rotor.py).
    """
    ke = rp[o + RP_KE]
    da0 = 0.0 if rp[o + RP_TEETER] > 0.5 else -rp[o + RP_MB_IB] * dn_h
    return da0, -ke * dqd, -ke * (dpd * ci + drd * si)
