"""Main-rotor forces and moments in hub-wind axes, TM-84281 App. C (docs/equations 2.5, 2.7).

Thrust (:func:`thrust_coefficient_over_f0`), H force, Y force and torque (:func:`hub_wind_forces`),
the hub moments from the flap spring and the hinge shear (:func:`hub_wind_moments`), and the
profile drag coefficient (:func:`profile_drag_coefficient`, used by the tail rotor of App. D as
well).
"""

from __future__ import annotations

from helidyn._jit import njit
from helidyn.model.indices import (
    RP_A,
    RP_CHORD,
    RP_CORIOLIS,
    RP_EPS,
    RP_G,
    RP_INV_A,
    RP_K1,
    RP_KBETA,
    RP_MBETA,
    RP_MBLADE,
    RP_NB,
    RP_R,
    RP_THETA_T,
)


@njit(inline="always")
def thrust_coefficient_over_f0(rp, mu, lam, pb, theta0, b1c, a0, a1, b1, a0p, b1p, o=0):
    """T/F0 without the blade-inertia term (TM-84281 App. C, thrust; docs/equations 2.5)."""
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    mu2 = mu * mu
    bb = b1c - k1 * b1
    return (
        0.5 * lam * (1.0 - eps * eps)
        + theta0 * (1.0 / 3.0 + 0.5 * mu2 * (1.0 - eps))
        + tt * (0.25 + 0.25 * mu2 * (1.0 - eps * eps))
        - 0.5 * mu * (1.0 - eps * eps) * bb
        - k1 * a0 * (1.0 / 3.0 + 0.5 * mu2 * (1.0 - eps))
        + 0.5 * mu * eps * (1.0 - eps) * a1
        - (1.0 / 3.0 - 0.5 * eps) * a0p
        + 0.25 * mu * (1.0 - eps) ** 2 * b1p
        + 0.25 * mu * (1.0 - eps * eps) * pb
    )


@njit
def profile_drag_coefficient(ct, sigma, a):
    """delta = 0.009 + 0.3 (6 C_T/(sigma a))^2  (TM-84281 App. C, profile drag coefficient; docs/equations 2.7)."""
    return profile_drag_from(ct, 1.0 / (sigma * a))


@njit(inline="always")
def profile_drag_from(ct, inv_sigma_a):
    """:func:`profile_drag_coefficient` with ``1/(sigma a)`` given (the rotor block's ``RP_INV_SA``)."""
    x = 6.0 * ct * inv_sigma_a
    return 0.009 + 0.3 * x * x


@njit(inline="always")
def pitch_flap_terms(theta0, a1c, b1c, k1, a0, a1, b1, a1p, b1p):
    """The combinations the closed forms of the H and Y forces, the torque, the hub moments and the
    lift moments share (TM-84281 App. C; docs/equations 2.5): the pitch with the pitch-flap coupling,
    ``T = theta0 - K1 a0``, ``A' = A1c - K1 a1``, ``B' = B1c - K1 b1``, and the flapping rates with
    the cross flapping, ``x1 = b1' - a1``, ``x2 = a1' + b1``."""
    return theta0 - k1 * a0, a1c - k1 * a1, b1c - k1 * b1, b1p - a1, a1p + b1


@njit(inline="always")
def hub_wind_forces(rp, mu, lam, pb, qb, theta0, a1c, b1c, delta, a0, a1, b1, a0p, a1p, b1p, o=0):
    """H/F0, Y/F0 and Q/(F0 R) in hub-wind axes (TM-84281 App. C; docs/equations 2.5, verified forms)."""
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    inv_a = rp[o + RP_INV_A]  # 1 / a
    e2 = 1.0 - eps * eps
    em2 = (1.0 - eps) ** 2
    e1 = 1.0 - eps
    c3 = 1.0 / 3.0 - eps + eps * eps
    c4 = 0.25 - 2.0 / 3.0 * eps + 0.5 * eps * eps
    tw = 2.0 / 3.0 - eps
    th = 1.0 / 3.0 - 0.5 * eps
    big_t, aa, bb, x1, x2 = pitch_flap_terms(theta0, a1c, b1c, k1, a0, a1, b1, a1p, b1p)
    mu2 = mu * mu

    h = (
        0.5 * delta * inv_a * mu * e2
        - big_t / 4.0 * (2.0 * lam * mu * e1 - mu * em2 * a0p + tw * x1 - 2.0 / 3.0 * a1 + 2.0 / 3.0 * pb)
        - tt / 4.0 * (mu * lam * e2 - mu * tw * a0p + (0.5 - 2.0 / 3.0 * eps) * x1 - 0.5 * a1 + 0.5 * pb)
        + aa / 4.0 * (-mu / 4.0 * e2 * b1 + mu / 4.0 * em2 * x2 + 2.0 / 3.0 * a0 + mu / 4.0 * e2 * qb)
        + bb / 4.0 * (0.75 * mu * em2 * x1 + e2 * (lam - mu / 4.0 * a1) - tw * a0p + 0.75 * mu * e2 * pb)
        + 0.25
        * (
            4.0 * eps * e1 * lam * x1
            - e2 * lam * (2.0 * x1 - a1)
            - tw * (a1 * a0p + a0 * x2)
            - 2.0 / 3.0 * a0 * qb
            - (2.0 * e2 * lam - 4.0 * th * a0p) * pb
            + 4.0 * c3 * a0p * x1
        )
        + mu
        / 4.0
        * (
            (eps * e1 + 0.25 * em2) * (a1 * x1 + b1 * x2)
            - 0.5 * e2 * (a1 * x1 + b1 * x2 - 2.0 * a0 * a0 - 0.5 * b1 * b1 - 1.5 * a1 * a1)
            - 0.25 * e2 * (a1 * pb + b1 * qb)
        )
    )

    y = (
        -big_t / 4.0 * (-tw * x2 - 2.0 / 3.0 * b1 + 3.0 * mu * e2 * a0 - 2.0 * mu2 * e1 * b1 - 2.0 / 3.0 * qb)
        - tt / 4.0 * (-(0.5 - 2.0 / 3.0 * eps) * x2 - 0.5 * b1 + 2.0 * mu * a0 - mu2 * e2 * b1 - 0.5 * qb)
        - aa / 4.0 * (-tw * a0p + e2 * lam + mu * (1.25 * e2 * a1 + 0.25 * em2 * x1) + mu / 4.0 * e2 * pb)
        - bb / 4.0 * (-2.0 / 3.0 * a0 + mu * (1.75 * e2 * b1 + 0.25 * em2 * x2 + 0.25 * e2 * qb) - 2.0 * mu2 * e1 * a0)
        - 0.25
        * (
            4.0 * c3 * a0p * x2
            - 2.0 * em2 * lam * x2
            + 2.0 / 3.0 * a0 * pb
            + 2.0 * th * a0 * x1
            - 2.0 * b1 * (0.5 * e2 * lam - th * a0p)
            + (4.0 * th * a0p - 2.0 * e2 * lam) * qb
        )
        - mu
        / 4.0
        * (
            6.0 * e1 * lam * a0
            - 0.5 * e2 * a1 * b1
            - 3.0 * em2 * a0 * a0p
            - 1.75 * em2 * a1 * x2
            - 1.25 * e2 * b1 * pb
            - 1.75 * e2 * a1 * qb
            - 1.25 * em2 * b1 * x1
        )
        - mu2 * e1 * a0 * a1
    )

    e4 = 0.25 - eps / 3.0
    q = (
        0.25 * delta * inv_a * (1.0 + e2 * mu2)
        - big_t * (lam / 3.0 - e4 * a0p + mu / 6.0 * b1p - mu * eps / 4.0 * x1 + mu / 6.0 * pb)
        + aa * ((0.125 - eps / 6.0) * x2 - mu / 6.0 * a0 + mu2 / 16.0 * e2 * b1 + 0.125 * qb)
        + bb
        * (
            (0.125 - eps / 6.0) * x1
            - (1.0 / 6.0 - 0.25 * eps) * mu * a0p
            + 0.5 * e2 * (0.5 * mu * lam + mu2 / 8.0 * a1)
            + 0.125 * pb
        )
        - tt * (0.25 * lam - (0.2 - 0.25 * eps) * a0p + mu / 8.0 * b1p - mu * eps / 6.0 * x1 + mu / 8.0 * pb)
        - 0.5
        * e2
        * (
            lam * lam
            + mu * lam * a1
            + 2.0 * eps * lam * a0p
            + mu * eps * (a1 * a0p + a0 * x2)
            + mu2 * (0.5 * a0 * a0 + 0.375 * a1 * a1 + 0.125 * b1 * b1)
        )
        + mu / 3.0 * (a1 * a0p + a0 * x2)
        + 2.0 / 3.0 * lam * a0p
        + (mu / 3.0 * a0 - e4 * x2) * qb
        - e4 * x1 * pb
        - 0.125 * (pb * pb + qb * qb)
        - c4 * (a0p * a0p + 0.5 * (x1 * x1 + x2 * x2))
    )
    return h, y, q


@njit(inline="always")
def hub_wind_moments(
    rp, rho, omega, mu, lam, pb, qb, theta0, a1c, b1c, a0, a1, b1, a0p, a1p, b1p, a1d, b1d, a1dd, b1dd, pw, qw, o=0
):
    """Hub moments L_w, M_w (lb ft) from the flap spring and the hinge shear (TM-84281 App. C; docs/equations 2.5).

    Zero for a teetering rotor (eps = K_beta = 0).  With ``rp[o + RP_CORIOLIS]`` set,
    adds the optional Coriolis completion of the hinge shear (docs/equations 2.5,
    deviation D3 of the docs).
    """
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    nb = rp[o + RP_NB]
    r = rp[o + RP_R]
    e2 = 1.0 - eps * eps
    e1 = 1.0 - eps
    mu2 = mu * mu
    big_t, aa, bb, x1, x2 = pitch_flap_terms(theta0, a1c, b1c, k1, a0, a1, b1, a1p, b1p)
    sb = rp[o + RP_MBETA] / rp[o + RP_G]  # first mass moment of the blade about the hinge, slug ft
    er = eps * r
    w2 = omega * omega
    aero = eps * rho * rp[o + RP_A] * rp[o + RP_CHORD] * r**4 * w2
    mw = 0.5 * nb * (rp[o + RP_KBETA] * a1 - er * sb * (a1dd + 2.0 * omega * b1d - w2 * a1)) - 0.5 * nb * aero * (
        -(1.0 / 6.0 + mu2 / 8.0 * e1) * aa
        - mu / 4.0 * e2 * a0
        + mu2 / 8.0 * e1 * b1
        + (1.0 / 6.0 - 0.25 * eps) * x2
        + qb / 6.0
    )
    lw = 0.5 * nb * (rp[o + RP_KBETA] * b1 - er * sb * (b1dd - 2.0 * omega * a1d - w2 * b1)) - 0.5 * nb * aero * (
        0.5 * mu * e2 * big_t
        - (1.0 / 6.0 + 0.375 * mu2 * e1) * bb
        + mu / 3.0 * tt
        + 0.5 * mu * e1 * lam
        + mu2 / 8.0 * e1 * a1
        - 0.25 * mu * e1 * e1 * a0p
        + (1.0 / 6.0 - 0.25 * eps) * x1
        + pb / 6.0
    )
    if rp[o + RP_CORIOLIS] > 0.5:
        c = nb * omega * er * (er * rp[o + RP_MBLADE] + sb)
        mw -= c * pw
        lw += c * qw
    return lw, mw


@njit(inline="always")
def lift_moments_over_f0(rp, mu, lam, pba, qba, theta0, a1c, b1c, a0, a1, b1, a0p, a1p, b1p, o=0, one=1.0):
    """First azimuthal moments of the blade lift, ``(C_s, C_c) / (sigma a / 2)`` (docs/equations 2.11).

    ``C_s = b <integral r L' sin psi dr> / (rho A (Omega R)^2 R)`` and the same with ``cos psi``: the
    lift moment toward the advancing side (psi = 90 deg) and toward the tail (psi = 0), both
    positive for more lift there; they are the rolling and pitching moment forcing of the
    Pitt-Peters inflow (Peters & HaQuang 1988, the moment coefficients ``C_L``, ``C_M`` up to their
    sign conventions: ``C_s = -L_aero``, ``C_c = -M_aero`` in hub-wind axes).  Derived here from the strip theory of
    the closed forms (TM-84281 App. C; the small-angle ordering of helidyn.verification.blade_element):
    ``L' = 0.5 rho a c (Omega R)^2 (u_T^2 theta + u_T u_P)`` with ``u_T = x + mu sin psi``,
    ``theta = theta0 - K1 a0 + theta_t x - (A1c - K1 a1) cos psi - (B1c - K1 b1) sin psi`` and
    ``u_P = lam - mu beta cos psi + x (pba sin psi + qba cos psi) - (x - eps) beta'``; averaged over
    azimuth and integrated over ``x`` in ``[eps, 1]`` with ``J_n = (1 - eps^(n+1)) / (n + 1)``::

        C_s/(sigma a/2) = -B' J3/2 + mu T J2 + mu theta_t J3 - 3 mu^2 B' J1/8 + (pba J3 + x1 (J3 - eps J2))/2
                          + mu (lam J1 - a0' (J2 - eps J1))/2 + mu^2 a1 J1/8
        C_c/(sigma a/2) = -A' J3/2 - mu^2 A' J1/8 + (qba J3 - mu a0 J2 + x2 (J3 - eps J2))/2 + mu^2 b1 J1/8

    (``T = theta0 - K1 a0``, ``A' = A1c - K1 a1``, ``B' = B1c - K1 b1``, ``x1 = b1' - a1``,
    ``x2 = a1' + b1``).  ``pba, qba``: the hub rates over Omega plus the harmonic inflow (their
    aerodynamic part, :func:`helidyn.model.rotor.main_rotor.harmonic_inflow_rates`).  Checked against the
    numerical blade-element integration in tests/oracle/test_dynamic_inflow_oracle.py.  ``one``: 1.0,
    the caller's opaque unit for the rotor constants (helidyn.model.rotor.main_rotor.main_rotor_dynamic_inflow).
    """
    eps = rp[o + RP_EPS] * one
    k1 = rp[o + RP_K1] * one
    tt = rp[o + RP_THETA_T] * one
    j1 = 0.5 * (1.0 - eps * eps)
    j2 = (1.0 - eps * eps * eps) / 3.0
    j3 = 0.25 * (1.0 - eps * eps * eps * eps)
    big_t, aa, bb, x1, x2 = pitch_flap_terms(theta0, a1c, b1c, k1, a0, a1, b1, a1p, b1p)
    mu2 = mu * mu
    cs = (
        -0.5 * bb * j3
        + mu * big_t * j2
        + mu * tt * j3
        - 0.375 * mu2 * bb * j1
        + 0.5 * (pba * j3 + x1 * (j3 - eps * j2))
        + 0.5 * mu * (lam * j1 - a0p * (j2 - eps * j1))
        + 0.125 * mu2 * a1 * j1
    )
    cc = (
        -0.5 * aa * j3
        - 0.125 * mu2 * aa * j1
        + 0.5 * (qba * j3 - mu * a0 * j2 + x2 * (j3 - eps * j2))
        + 0.125 * mu2 * b1 * j1
    )
    return cs, cc
