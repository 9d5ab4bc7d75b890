"""Main rotor (Appendix C) and the shared rotor closed forms used by the tail rotor (Appendix D).

Everything here is a plain numeric function (numba-compiled through
:func:`helidyn._jit.njit`).  Notation follows the paper and
``model-notes.md`` sec. 2:

* hub-wind axes: ``x_W`` along the in-plane air-relative hub velocity,
  ``z_W`` down the shaft; blade azimuth ``psi`` from downwind, counter-clockwise
  seen from above; flapping ``beta = a0 - a1 cos psi - b1 sin psi``;
* ``mu`` advance ratio, ``lam`` inflow ratio (positive *up* through the disk),
  ``pb = p_W/Omega``, ``qb = q_W/Omega``; primes are ``(1/Omega) d/dt``;
* ``Theta = theta0 - K1 a0``, ``A = A1c - K1 a1``, ``B = B1c - K1 b1``,
  ``X1 = b1' - a1``, ``X2 = a1' + b1``;
* forces: thrust ``T`` (up the shaft), ``H`` (in-plane, downwind), ``Y``
  (in-plane, toward the advancing side), torque ``Q`` (required), hub moments
  ``L_w`` (about +x_W) and ``M_w`` (about +y_W).

The closed forms keep every term to O(eps^2) in the hinge offset and have
no truncation in ``mu`` (model-notes 2.5, 2.9); the n_b-per-rev harmonics are
dropped as the paper does.  They are checked against an independent numerical
blade-element integration in ``tests/test_rotor_oracle.py``.

Rotor parameter vector
----------------------
Rotor constants travel as one float array (index constants below), built once
by :func:`rotor_parameters`.  The same layout serves the main and the tail
rotor.
"""
from __future__ import annotations

import math

import numpy as np

from helidyn._jit import njit

# ---- rotor parameter vector layout
RP_R, RP_A, RP_SIGMA, RP_NB, RP_CHORD, RP_EPS, RP_IBETA, RP_MBETA, RP_KBETA, RP_K1, RP_THETA_T, \
    RP_PRECONE, RP_TEETER, RP_MBLADE, RP_CORIOLIS, RP_G = range(16)
NRP = 16

G_FTS2 = 32.17405

# ---- empirical vortex-ring-state inflow (Johnson, Helicopter Theory, 1980, sec. 4.1.1):
# v/v_h = kappa + k1 x + k2 x^2 + k3 x^3 + k4 x^4 for climb ratio -2 <= x = V_c/v_h <= 0.
# Used divided by kappa so that it equals momentum theory (1) in hover; see solve_inflow.
VRS_K = (1.15, -1.125, -1.372, -1.718, -0.655)


def rotor_parameters(radius, lift_slope, solidity, blades, chord, hinge_offset, flap_inertia,
                     weight_moment, flap_spring, pitch_flap_coupling, twist, precone, teetering,
                     blade_mass=0.0, coriolis=False, g=G_FTS2):
    """Pack one rotor's constants into the rotor parameter vector (internal units)."""
    rp = np.zeros(NRP)
    rp[RP_R] = radius
    rp[RP_A] = lift_slope
    rp[RP_SIGMA] = solidity
    rp[RP_NB] = blades
    rp[RP_CHORD] = chord
    rp[RP_EPS] = hinge_offset
    rp[RP_IBETA] = flap_inertia
    rp[RP_MBETA] = weight_moment
    rp[RP_KBETA] = flap_spring
    rp[RP_K1] = pitch_flap_coupling
    rp[RP_THETA_T] = twist
    rp[RP_PRECONE] = precone
    rp[RP_TEETER] = 1.0 if teetering else 0.0
    rp[RP_MBLADE] = blade_mass
    rp[RP_CORIOLIS] = 1.0 if coriolis else 0.0
    rp[RP_G] = g
    return rp


@njit(inline='always')
def lock_number(rp, rho, o=0):
    """gamma = rho a c R^4 / I_beta at the current density (model-notes 2.2)."""
    r2 = rp[o + RP_R] * rp[o + RP_R]
    return rho * rp[o + RP_A] * rp[o + RP_CHORD] * (r2 * r2) / rp[o + RP_IBETA]


@njit(inline='always')
def flap_frequency_sq(rp, gamma, omega, o=0):
    """p^2 = 1 + K_beta/(I_beta Omega^2) + eps R M_beta/(g I_beta) + gamma K1/8 (1 - 4 eps/3)  (model-notes 2.2)."""
    eps = rp[o + RP_EPS]
    ib = rp[o + RP_IBETA]
    return (1.0 + rp[o + RP_KBETA] / (ib * omega * omega) + eps * rp[o + RP_R] * rp[o + RP_MBETA] / (rp[o + RP_G] * ib)
            + gamma * rp[o + RP_K1] / 8.0 * (1.0 - 4.0 / 3.0 * eps))


@njit(inline='always')
def flap_system(rp, gamma, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h, o=0):
    """Tip-path-plane flapping equation (seed eq. 1, model-notes 2.3), hub-wind axes.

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
    ke = 1.0 + eps * rp[o + RP_R] * rp[o + RP_MBETA] / (rp[o + RP_G] * rp[o + RP_IBETA])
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
    f1 = (g2 * (e4 + 0.5 * mu2 * h) * theta0 + g2 * ((0.2 - 0.25 * eps) + 0.5 * mu2 * e3) * tt
          - g2 * mu * e3 * b1c
          + gamma * mu / 8.0 * (2.0 / 3.0 - eps) * pb
          + g2 * e3 * lam
          - rp[o + RP_MBETA] / (rp[o + RP_IBETA] * w2) * n_h)
    f2 = (g2 * (e4 + 0.25 * mu2 * h) * a1c
          - 2.0 * ke * pb - g2 * e4 * qb - ke * qdw / w2)
    f3 = (-g2 * mu * (2.0 / 3.0 - eps) * theta0 - g2 * mu * (0.5 - 2.0 / 3.0 * eps) * tt
          + g2 * (e4 + 0.75 * mu2 * h) * b1c
          - g2 * e4 * pb + 2.0 * ke * qb - ke * pdw / w2
          - g2 * mu * h * lam)
    return (d11, d12, d13, d21, d22, d23, d31, d32, d33,
            k11, k12, k13, k21, k22, k23, k31, k32, k33,
            w2 * f1, w2 * f2, w2 * f3)


@njit(inline='always')
def flap_accelerations(rp, gamma, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h,
                       a0, a1, b1, a0d, a1d, b1d, o=0):
    """Second derivatives (a0dd, a1dd, b1dd) in hub-wind axes (rad/s^2).

    Teetering rotor (seed App. C): the coning row is dropped, ``a0`` is held at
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


@njit(inline='always')
def thrust_coefficient_over_f0(rp, mu, lam, pb, theta0, b1c, a0, a1, b1, a0p, b1p, o=0):
    """T/F0 without the blade-inertia term (model-notes 2.5, thrust)."""
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    mu2 = mu * mu
    bb = b1c - k1 * b1
    return (0.5 * lam * (1.0 - eps * eps)
            + theta0 * (1.0 / 3.0 + 0.5 * mu2 * (1.0 - eps))
            + tt * (0.25 + 0.25 * mu2 * (1.0 - eps * eps))
            - 0.5 * mu * (1.0 - eps * eps) * bb
            - k1 * a0 * (1.0 / 3.0 + 0.5 * mu2 * (1.0 - eps))
            + 0.5 * mu * eps * (1.0 - eps) * a1
            - (1.0 / 3.0 - 0.5 * eps) * a0p
            + 0.25 * mu * (1.0 - eps) ** 2 * b1p
            + 0.25 * mu * (1.0 - eps * eps) * pb)


@njit
def profile_drag_coefficient(ct, sigma, a):
    """delta = 0.009 + 0.3 (6 C_T/(sigma a))^2  (App. C, model-notes 2.7)."""
    x = 6.0 * ct / (sigma * a)
    return 0.009 + 0.3 * x * x


@njit(inline='always')
def hub_wind_forces(rp, mu, lam, pb, qb, theta0, a1c, b1c, delta, a0, a1, b1, a0p, a1p, b1p, o=0):
    """H/F0, Y/F0 and Q/(F0 R) in hub-wind axes (model-notes 2.5, verified forms)."""
    eps = rp[o + RP_EPS]
    k1 = rp[o + RP_K1]
    tt = rp[o + RP_THETA_T]
    a = rp[o + RP_A]
    e2 = 1.0 - eps * eps
    em2 = (1.0 - eps) ** 2
    e1 = 1.0 - eps
    c3 = 1.0 / 3.0 - eps + eps * eps
    c4 = 0.25 - 2.0 / 3.0 * eps + 0.5 * eps * eps
    tw = 2.0 / 3.0 - eps
    th = 1.0 / 3.0 - 0.5 * eps
    big_t = theta0 - k1 * a0
    aa = a1c - k1 * a1
    bb = b1c - k1 * b1
    x1 = b1p - a1
    x2 = a1p + b1
    mu2 = mu * mu

    h = (delta * mu / (2.0 * a) * e2
         - big_t / 4.0 * (2.0 * lam * mu * e1 - mu * em2 * a0p + tw * x1 - 2.0 / 3.0 * a1 + 2.0 / 3.0 * pb)
         - tt / 4.0 * (mu * lam * e2 - mu * tw * a0p + (0.5 - 2.0 / 3.0 * eps) * x1 - 0.5 * a1 + 0.5 * pb)
         + aa / 4.0 * (-mu / 4.0 * e2 * b1 + mu / 4.0 * em2 * x2 + 2.0 / 3.0 * a0 + mu / 4.0 * e2 * qb)
         + bb / 4.0 * (0.75 * mu * em2 * x1 + e2 * (lam - mu / 4.0 * a1) - tw * a0p + 0.75 * mu * e2 * pb)
         + 0.25 * (4.0 * eps * e1 * lam * x1 - e2 * lam * (2.0 * x1 - a1) - tw * (a1 * a0p + a0 * x2)
                   - 2.0 / 3.0 * a0 * qb - (2.0 * e2 * lam - 4.0 * th * a0p) * pb + 4.0 * c3 * a0p * x1)
         + mu / 4.0 * ((eps * e1 + 0.25 * em2) * (a1 * x1 + b1 * x2)
                       - 0.5 * e2 * (a1 * x1 + b1 * x2 - 2.0 * a0 * a0 - 0.5 * b1 * b1 - 1.5 * a1 * a1)
                       - 0.25 * e2 * (a1 * pb + b1 * qb)))

    y = (-big_t / 4.0 * (-tw * x2 - 2.0 / 3.0 * b1 + 3.0 * mu * e2 * a0 - 2.0 * mu2 * e1 * b1 - 2.0 / 3.0 * qb)
         - tt / 4.0 * (-(0.5 - 2.0 / 3.0 * eps) * x2 - 0.5 * b1 + 2.0 * mu * a0 - mu2 * e2 * b1 - 0.5 * qb)
         - aa / 4.0 * (-tw * a0p + e2 * lam + mu * (1.25 * e2 * a1 + 0.25 * em2 * x1) + mu / 4.0 * e2 * pb)
         - bb / 4.0 * (-2.0 / 3.0 * a0 + mu * (1.75 * e2 * b1 + 0.25 * em2 * x2 + 0.25 * e2 * qb)
                       - 2.0 * mu2 * e1 * a0)
         - 0.25 * (4.0 * c3 * a0p * x2 - 2.0 * em2 * lam * x2 + 2.0 / 3.0 * a0 * pb + 2.0 * th * a0 * x1
                   - 2.0 * b1 * (0.5 * e2 * lam - th * a0p) + (4.0 * th * a0p - 2.0 * e2 * lam) * qb)
         - mu / 4.0 * (6.0 * e1 * lam * a0 - 0.5 * e2 * a1 * b1 - 3.0 * em2 * a0 * a0p - 1.75 * em2 * a1 * x2
                       - 1.25 * e2 * b1 * pb - 1.75 * e2 * a1 * qb - 1.25 * em2 * b1 * x1)
         - mu2 * e1 * a0 * a1)

    e4 = 0.25 - eps / 3.0
    q = (delta / (4.0 * a) * (1.0 + e2 * mu2)
         - big_t * (lam / 3.0 - e4 * a0p + mu / 6.0 * b1p - mu * eps / 4.0 * x1 + mu / 6.0 * pb)
         + aa * ((0.125 - eps / 6.0) * x2 - mu / 6.0 * a0 + mu2 / 16.0 * e2 * b1 + 0.125 * qb)
         + bb * ((0.125 - eps / 6.0) * x1 - (1.0 / 6.0 - 0.25 * eps) * mu * a0p
                 + 0.5 * e2 * (0.5 * mu * lam + mu2 / 8.0 * a1) + 0.125 * pb)
         - tt * (0.25 * lam - (0.2 - 0.25 * eps) * a0p + mu / 8.0 * b1p - mu * eps / 6.0 * x1 + mu / 8.0 * pb)
         - 0.5 * e2 * (lam * lam + mu * lam * a1 + 2.0 * eps * lam * a0p + mu * eps * (a1 * a0p + a0 * x2)
                       + mu2 * (0.5 * a0 * a0 + 0.375 * a1 * a1 + 0.125 * b1 * b1))
         + mu / 3.0 * (a1 * a0p + a0 * x2) + 2.0 / 3.0 * lam * a0p + (mu / 3.0 * a0 - e4 * x2) * qb
         - e4 * x1 * pb
         - 0.125 * (pb * pb + qb * qb) - c4 * (a0p * a0p + 0.5 * (x1 * x1 + x2 * x2)))
    return h, y, q


@njit(inline='always')
def hub_wind_moments(rp, rho, omega, mu, lam, pb, qb, theta0, a1c, b1c, a0, a1, b1, a0p, a1p, b1p,
                     a1d, b1d, a1dd, b1dd, pw, qw, o=0):
    """Hub moments L_w, M_w (lb ft) from the flap spring and the hinge shear (model-notes 2.5).

    Zero for a teetering rotor (eps = K_beta = 0).  With ``rp[o + RP_CORIOLIS]`` set,
    adds the optional Coriolis completion of the hinge shear (model-notes 2.5,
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
    big_t = theta0 - k1 * a0
    aa = a1c - k1 * a1
    bb = b1c - k1 * b1
    x1 = b1p - a1
    x2 = a1p + b1
    sb = rp[o + RP_MBETA] / rp[o + RP_G]        # first mass moment of the blade about the hinge, slug ft
    er = eps * r
    w2 = omega * omega
    aero = eps * rho * rp[o + RP_A] * rp[o + RP_CHORD] * r ** 4 * w2
    mw = (0.5 * nb * (rp[o + RP_KBETA] * a1 - er * sb * (a1dd + 2.0 * omega * b1d - w2 * a1))
          - 0.5 * nb * aero * (-(1.0 / 6.0 + mu2 / 8.0 * e1) * aa - mu / 4.0 * e2 * a0 + mu2 / 8.0 * e1 * b1
                               + (1.0 / 6.0 - 0.25 * eps) * x2 + qb / 6.0))
    lw = (0.5 * nb * (rp[o + RP_KBETA] * b1 - er * sb * (b1dd - 2.0 * omega * a1d - w2 * b1))
          - 0.5 * nb * aero * (0.5 * mu * e2 * big_t - (1.0 / 6.0 + 0.375 * mu2 * e1) * bb + mu / 3.0 * tt
                               + 0.5 * mu * e1 * lam + mu2 / 8.0 * e1 * a1 - 0.25 * mu * e1 * e1 * a0p
                               + (1.0 / 6.0 - 0.25 * eps) * x1 + pb / 6.0))
    if rp[o + RP_CORIOLIS] > 0.5:
        c = nb * omega * er * (er * rp[o + RP_MBLADE] + sb)
        mw -= c * pw
        lw += c * qw
    return lw, mw


@njit
def _vrs_poly(x):
    k = VRS_K
    return (k[0] + x * (k[1] + x * (k[2] + x * (k[3] + x * k[4])))) / k[0]


@njit
def _vrs_poly_slope(x):
    k = VRS_K
    return (k[1] + x * (2.0 * k[2] + x * (3.0 * k[3] + x * 4.0 * k[4]))) / k[0]


@njit
def _momentum_nu(ct, ctl, mu, lam_m, dlam_m):
    """nu = C_T / (2 sqrt(mu^2 + lam_m^2)) with its slope and (for dlam_m = 1) curvature, and the clamp flag."""
    s = math.sqrt(mu * mu + lam_m * lam_m)
    clamped = s < 1e-9
    if clamped:
        s = 1e-9
        ds = 0.0
    else:
        ds = lam_m * dlam_m / s
    inv_s = 1.0 / s
    nu = 0.5 * ct * inv_s
    dnu = (0.5 * ctl - nu * ds) * inv_s
    d2nu = 0.0 if clamped else inv_s * inv_s * inv_s * (-ctl * lam_m - 0.5 * ct
                                                         + 1.5 * ct * lam_m * lam_m * inv_s * inv_s)
    return nu, dnu, d2nu, clamped


@njit
def _momentum_residual(lam, mu, mu_z, ct0, ctl):
    """:func:`_inflow_residual` for plain momentum theory (out of ground effect, no VRS blend).

    Kept small so that the compiler inlines it into the iteration, the case of
    nearly every evaluation.
    """
    ct = ct0 + ctl * lam
    nu, dnu, d2nu, clamped = _momentum_nu(ct, ctl, mu, lam, 1.0)
    return lam - mu_z + nu, 1.0 + dnu, d2nu, not clamped


@njit
def _inflow_residual(lam, mu, mu_z, ct0, ctl, vrs_w, ge):
    """g(lam) = lam - mu_z + nu(lam) with its slope and curvature; returns ``(g, dg, d2g, exact)``.

    nu is momentum theory blended toward the VRS curve by vrs_w.  Ground
    effect (``ge = (R/4z)^2 > 0``): Cheeseman-Bennett scale the induced
    velocity *itself*, nu = k nu_OGE with k = 1 - ge / (1 + (mu/lam)^2), so the
    momentum relation is evaluated with the out-of-ground-effect inflow
    ``lam_OGE = mu_z - nu / k`` (in hover nu = k sqrt(C_T/2) exactly).  The
    slope is differentiated term by term, always; the curvature only for
    plain momentum theory (``exact`` true), else it is returned as 0
    (tests/test_rotor.py checks both against central differences).
    """
    if ge <= 0.0 and vrs_w <= 0.0:
        return _momentum_residual(lam, mu, mu_z, ct0, ctl)
    ct = ct0 + ctl * lam
    kg = 1.0
    dkg = 0.0
    lam_m = lam
    dlam_m = 1.0
    if ge > 0.0:
        mu2e = mu * mu + 1e-30
        den = lam * lam + mu2e
        kg = 1.0 - ge * lam * lam / den
        dkg = -2.0 * ge * lam * mu2e / (den * den)
        lam_m = mu_z - (mu_z - lam) / kg
        dlam_m = (kg + (mu_z - lam) * dkg) / (kg * kg)
    nu, dnu, d2nu, clamped = _momentum_nu(ct, ctl, mu, lam_m, dlam_m)
    exact = ge <= 0.0 and not clamped
    if not exact:
        d2nu = 0.0
    if vrs_w > 0.0 and ct > 0.0:
        lh = math.sqrt(0.5 * ct)
        x = -mu_z / lh
        if -2.0 < x < 0.0:
            dlh = 0.25 * ctl / lh
            dx = mu_z * dlh / (lh * lh)
            pv = _vrs_poly(x)
            nu = vrs_w * lh * pv + (1.0 - vrs_w) * nu
            dnu = vrs_w * (dlh * pv + lh * _vrs_poly_slope(x) * dx) + (1.0 - vrs_w) * dnu
            exact = False
            d2nu = 0.0
    return lam - mu_z + kg * nu, 1.0 + dkg * nu + kg * dnu, d2nu, exact


@njit
def _iteration_step(lam, g, dg, d2g, exact):
    """One damped Halley (exact curvature) or Newton step: ``(new lam, status)``, status 1 converged,
    -1 not finite, 0 go on.  See :func:`_newton_inflow`."""
    den = 2.0 * dg * dg - g * d2g
    if exact and den > 0.0 and dg > 0.0:
        step = 2.0 * g * dg / den
        tol = 1e-6
    else:
        if abs(dg) < 1e-6:
            dg = 1e-6 if dg >= 0.0 else -1e-6
        step = g / dg
        tol = 1e-10
    if step > 0.05:
        step = 0.05
    elif step < -0.05:
        step = -0.05
    lam -= step
    if not math.isfinite(lam):
        return lam, -1
    if abs(step) < tol * max(1.0, abs(lam)) or abs(g) < 1e-15:
        return lam, 1
    return lam, 0


@njit
def _newton_inflow(lam, mu, mu_z, ct0, ctl, vrs_w, ge):
    """Damped Halley/Newton iteration for the inflow (step limited to 0.05); returns (lam, ok).

    With the exact curvature (plain momentum theory) Halley's step
    ``2 g g' / (2 g'^2 - g g'')`` converges cubically: from the starting
    value of :func:`solve_inflow` it needs about 2.2 instead of 3.4 steps,
    and it also converges near hover in descent where Newton oscillates.
    Converged when a step is below 1e-6 (Halley: the error left is about
    K step^3 with K = O(1/(mu^2 + lam^2)) <= ~400, so <= 4e-16) or 1e-10
    (Newton, order the step squared), relative to max(1, |lam|).
    """
    plain = ge <= 0.0 and vrs_w <= 0.0
    for _ in range(80):
        if plain:
            g, dg, d2g, exact = _momentum_residual(lam, mu, mu_z, ct0, ctl)
        else:
            g, dg, d2g, exact = _inflow_residual(lam, mu, mu_z, ct0, ctl, vrs_w, ge)
        lam, status = _iteration_step(lam, g, dg, d2g, exact)
        if status != 0:
            return lam, status > 0
    return lam, abs(_inflow_residual(lam, mu, mu_z, ct0, ctl, vrs_w, ge)[0]) < 1e-10


@njit
def _bisect_inflow(mu, mu_z, ct0, ctl, vrs_w, ge):
    lo = mu_z - 2.0
    glo = _inflow_residual(lo, mu, mu_z, ct0, ctl, vrs_w, ge)[0]
    hi = mu_z + 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        gm = _inflow_residual(mid, mu, mu_z, ct0, ctl, vrs_w, ge)[0]
        if (gm > 0.0) == (glo > 0.0):
            lo, glo = mid, gm
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit
def solve_inflow(mu, mu_z, ct0, ctl, ge=0.0):
    """Uniform inflow ratio from momentum theory by Newton-Raphson (App. C, model-notes 2.6).

    The iteration takes Halley's step where the curvature is exact (plain
    momentum theory) and Newton's otherwise (:func:`_newton_inflow`, docs
    deviation D22).

    Solves ``lam = mu_z - C_T(lam) / (2 sqrt(mu^2 + lam^2))`` with the thrust
    coefficient linear in ``lam``: ``C_T = ct0 + ctl*lam``.  Returns
    ``(lam, nu, ct, flag)`` with ``nu`` the induced-velocity ratio (positive
    down through the disk) and ``flag``: 0 momentum theory, 1 vortex-ring
    region (empirical treatment applied), 2 the iteration failed and bisection was used.

    Vortex-ring treatment (the seed is silent; docs deviation D4): with
    ``lam_h = sqrt(C_T/2)``, ``Vz = mu_z/lam_h`` (descent positive) and
    ``Vx = mu/lam_h``, inside ``0 < Vz < 2, Vx < 1`` the induced velocity is
    blended, with weight ``(1 - Vx)^2 * smoothstep(Vz / 0.5)``, toward
    Johnson's empirical axial curve (normalised to momentum theory in hover);
    at ``Vz >= 2`` and low ``Vx`` the windmill-brake root is taken.  The
    blend is continuously differentiable at hover, so hover derivatives are
    those of momentum theory.  Bounded, never NaN.

    Ground effect (an extension, not in the paper; docs deviation D18):
    ``ge = (R / 4 z)^2`` with z the hub height above ground scales the induced
    velocity by ``1 - ge / (1 + (mu/lam)^2)`` (Cheeseman and Bennett, ARC R&M
    3021, 1955); ``ge = 0`` is out of ground effect.
    """
    lam, ok = _newton_inflow(_inflow_start(mu, mu_z, ct0, ctl), mu, mu_z, ct0, ctl, 0.0, ge)
    return _inflow_finish(lam, ok, mu, mu_z, ct0, ctl, ge)


@njit
def solve_inflow_pair(mu1, mu_z1, ct01, ctl1, mu2, mu_z2, ct02, ctl2):
    """Two independent inflow problems out of ground effect (the main and the tail rotor) at once.

    The results are those of two :func:`solve_inflow` calls (the same steps
    from the same starts; each problem stops when it has converged); the
    iterations run side by side, so the processor overlaps the two chains of
    square roots and divisions, each of which would otherwise wait for its
    own results.  Returns ``(lam1, nu1, ct1, flag1, lam2, nu2, ct2, flag2)``.
    """
    lam1 = _inflow_start(mu1, mu_z1, ct01, ctl1)
    lam2 = _inflow_start(mu2, mu_z2, ct02, ctl2)
    st1 = 0
    st2 = 0
    for _ in range(80):
        if st1 == 0:
            g, dg, d2g, exact = _momentum_residual(lam1, mu1, mu_z1, ct01, ctl1)
            lam1, st1 = _iteration_step(lam1, g, dg, d2g, exact)
        if st2 == 0:
            g, dg, d2g, exact = _momentum_residual(lam2, mu2, mu_z2, ct02, ctl2)
            lam2, st2 = _iteration_step(lam2, g, dg, d2g, exact)
        if st1 != 0 and st2 != 0:
            break
    ok1 = st1 > 0 or (st1 == 0 and abs(_inflow_residual(lam1, mu1, mu_z1, ct01, ctl1, 0.0, 0.0)[0]) < 1e-10)
    ok2 = st2 > 0 or (st2 == 0 and abs(_inflow_residual(lam2, mu2, mu_z2, ct02, ctl2, 0.0, 0.0)[0]) < 1e-10)
    l1, n1, c1, f1 = _inflow_finish(lam1, ok1, mu1, mu_z1, ct01, ctl1, 0.0)
    l2, n2, c2, f2 = _inflow_finish(lam2, ok2, mu2, mu_z2, ct02, ctl2, 0.0)
    return l1, n1, c1, f1, l2, n2, c2, f2


@njit
def _inflow_start(mu, mu_z, ct0, ctl):
    """Starting value of the inflow iteration."""
    ct_est = ct0 + ctl * mu_z
    lh_est = math.sqrt(0.5 * abs(ct_est) + 1e-14)
    if ct_est > 0.0 and mu_z >= 2.0 * lh_est and mu < lh_est:
        return mu_z                       # windmill-brake side
    # helicopter branch: momentum theory with the hover inflow in the root, which is the
    # hover answer at mu = 0 and tends to Glauert's C_T/(2 mu) in fast forward flight
    return mu_z - 0.5 * ct_est / math.sqrt(mu * mu + lh_est * lh_est)


@njit
def _inflow_finish(lam, ok, mu, mu_z, ct0, ctl, ge):
    """After the momentum-theory iteration: bisection if it failed, the vortex-ring blend, the outputs."""
    flag = 0
    if not ok:
        lam = _bisect_inflow(mu, mu_z, ct0, ctl, 0.0, ge)
        flag = 2
    ct = ct0 + ctl * lam
    if ct > 0.0:
        lh = math.sqrt(0.5 * ct)
        vz = mu_z / lh
        vx = mu / lh
        if 0.0 < vz < 2.0 and vx < 1.0:
            # weight: (1 - Vx)^2 fades the empirical curve out with edgewise speed; the
            # smoothstep in Vz over [0, 0.5] makes the induced velocity C1 at hover (the
            # empirical curve's slope at Vz = 0 differs from momentum theory's)
            tz = vz / 0.5 if vz < 0.5 else 1.0
            w = (1.0 - vx) * (1.0 - vx) * tz * tz * (3.0 - 2.0 * tz)
            lam2, ok2 = _newton_inflow(lam, mu, mu_z, ct0, ctl, w, ge)
            if not ok2:
                lam2 = _bisect_inflow(mu, mu_z, ct0, ctl, w, ge)
            lam = lam2
            flag = 1
    ct = ct0 + ctl * lam
    return lam, mu_z - lam, ct, flag


@njit
def hub_wind_direction(u, v, vr):
    """In-plane air velocity (u, v) in hub-body axes -> (mu, cos beta, sin beta).

    beta is the hub sideslip (the angle of the hub-wind x axis from hub-body x,
    four-quadrant: ``atan2(sin beta, cos beta)``), defined zero when the
    in-plane velocity vanishes (App. C, T1; model-notes 2.1).
    """
    vin = math.sqrt(u * u + v * v)
    if vin > 1e-9:
        return vin / vr, u / vin, v / vin
    return vin / vr, 1.0, 0.0


# Number of values returned by main_rotor / tail_rotor (see their docstrings).
NMR_OUT = 25
(MR_X, MR_Y, MR_Z, MR_L, MR_M, MR_N, MR_A0DD, MR_A1SDD, MR_B1SDD, MR_T, MR_H, MR_YW, MR_Q, MR_LAM,
 MR_VI, MR_MU, MR_COS_BW, MR_SIN_BW, MR_CT, MR_FLAG, MR_A1W, MR_B1W, MR_WH, MR_CHI, MR_DELTA) = range(NMR_OUT)


@njit
def main_rotor(rp, rho, omega, ci, si, u_hub, v_hub, w_hub, p, q, r, pd, qd, rd, n_h,
               theta0, a1s_cyc, b1s_cyc, a0, a1s, b1s, a0d, a1sd, b1sd, cw, out, ge=0.0, o=0, oo=0):
    """Main-rotor loads and flapping accelerations (App. C with T1 and T2).

    Inputs (body axes): hub velocity relative to the local air ``u_hub..w_hub``
    (ft/s; the caller adds omega x r_H and any gust), body rates ``p, q, r`` and
    angular accelerations ``pd, qd, rd``, normal load factor ``n_h``; cosine
    and sine of the shaft tilt ``i_s`` (forward positive); blade controls ``theta0`` (root
    collective), ``a1s_cyc``/``b1s_cyc`` = A1s/B1s (swashplate cyclic in hub-body
    axes); flapping states in hub-body axes.  ``cw``: clockwise rotor
    (evaluated on the mirror image, model-notes 2.10).

    Writes into ``out`` (length NMR_OUT): body-axis force and moment *about
    the hub* (lb, lb ft; the caller transfers them to the c.g.), the
    hub-body flapping accelerations, and diagnostics: T, H, Y (lb), Q (lb ft),
    lam, v_i (ft/s, positive down), mu, cos and sin of the hub sideslip beta_w,
    C_T, inflow flag, hub-wind a1, b1, w_H (ft/s), wake angle chi (rad),
    profile drag delta.

    In two halves, :func:`main_rotor_inflow_problem` and
    :func:`main_rotor_loads`, with the inflow solved between them, so the
    assembly can solve the main and the tail rotor's inflow side by side
    (:func:`solve_inflow_pair`).
    """
    st = main_rotor_inflow_problem(rp, rho, omega, ci, si, u_hub, v_hub, w_hub, p, q, r, pd, qd, rd, n_h,
                                   theta0, a1s_cyc, b1s_cyc, a0, a1s, b1s, a0d, a1sd, b1sd, cw, o)
    lam, nu, ct, flag = solve_inflow(st[0], st[1], st[2], st[3], ge)
    main_rotor_loads(rp, rho, omega, ci, si, theta0, n_h, st, lam, nu, ct, flag, out, o, oo)


@njit
def main_rotor_inflow_problem(rp, rho, omega, ci, si, u_hub, v_hub, w_hub, p, q, r, pd, qd, rd, n_h,
                              theta0, a1s_cyc, b1s_cyc, a0, a1s, b1s, a0d, a1sd, b1sd, cw, o=0):
    """First half of :func:`main_rotor` (same inputs): T1, the hub-wind quantities and the inflow problem.

    Returns a tuple whose first four entries are the inflow problem
    ``(mu, mu_z, ct0, ctl)`` of :func:`solve_inflow`; the rest carries the
    hub-wind quantities to :func:`main_rotor_loads`.
    """
    sgn = -1.0 if cw else 1.0
    v_hub = sgn * v_hub
    p = sgn * p
    r = sgn * r
    pd = sgn * pd
    rd = sgn * rd
    a1s_cyc = sgn * a1s_cyc
    b1s = sgn * b1s
    b1sd = sgn * b1sd
    R = rp[o + RP_R]
    # T1: body -> hub-body (model-notes 2.1)
    u_h = u_hub * ci + w_hub * si
    v_h = v_hub
    w_h = -u_hub * si + w_hub * ci
    p_h = p * ci + r * si
    q_h = q
    pd_h = pd * ci + rd * si
    qd_h = qd
    vr = omega * R
    mu, cb, sb = hub_wind_direction(u_h, v_h, vr)
    mu_z = w_h / vr
    # hub-body -> hub-wind: rates, accelerations, cyclic, flapping
    pw = p_h * cb + q_h * sb
    qw = -p_h * sb + q_h * cb
    pdw = pd_h * cb + qd_h * sb
    qdw = -pd_h * sb + qd_h * cb
    a1c = a1s_cyc * cb - b1s_cyc * sb
    b1c = a1s_cyc * sb + b1s_cyc * cb
    if rp[o + RP_TEETER] > 0.5:
        a0 = rp[o + RP_PRECONE]
        a0d = 0.0
    a1 = a1s * cb - b1s * sb
    b1 = a1s * sb + b1s * cb
    a1d = a1sd * cb - b1sd * sb
    b1d = a1sd * sb + b1sd * cb
    pb, qb = pw / omega, qw / omega
    a0p, a1p, b1p = a0d / omega, a1d / omega, b1d / omega
    gam = lock_number(rp, rho, o)
    area = math.pi * R * R
    f0 = rho * area * vr * vr * rp[o + RP_SIGMA] * rp[o + RP_A] * 0.5
    nb_sb = rp[o + RP_NB] * rp[o + RP_MBETA] / rp[o + RP_G]
    # Thrust is linear in lam, including the coning-acceleration term -n_b S_beta a0dd
    # (a0dd is itself linear in lam): value at lam = 0 and the lam coefficients, which are
    # (1 - eps^2)/2 for T/F0 and Omega^2 gamma/2 (1/3 - eps/2) for a0dd (model-notes 2.3, 2.5).
    eps = rp[o + RP_EPS]
    tc0 = thrust_coefficient_over_f0(rp, mu, 0.0, pb, theta0, b1c, a0, a1, b1, a0p, b1p, o)
    tc1 = 0.5 * (1.0 - eps * eps)
    if rp[o + RP_TEETER] > 0.5:
        dd0 = 0.0                      # the teetering rotor has no coning degree of freedom
        dd1 = 0.0
    else:
        dd0 = flap_accelerations(rp, gam, omega, mu, 0.0, pb, qb, pdw, qdw, theta0, a1c, b1c, n_h,
                                 a0, a1, b1, a0d, a1d, b1d, o)[0]
        dd1 = omega * omega * 0.5 * gam * (1.0 / 3.0 - 0.5 * eps)
    rho_a = rho * area * vr * vr
    ct0 = (f0 * tc0 - nb_sb * dd0) / rho_a
    ctl = (f0 * tc1 - nb_sb * dd1) / rho_a
    return (mu, mu_z, ct0, ctl, sgn, w_h, cb, sb, pw, qw, pdw, qdw, a1c, b1c, a0, a1, b1, a0d, a1d, b1d,
            a0p, a1p, b1p, pb, qb, gam, f0, rho_a, vr)


@njit
def main_rotor_loads(rp, rho, omega, ci, si, theta0, n_h, st, lam, nu, ct, flag, out, o=0, oo=0):
    """Second half of :func:`main_rotor`: flapping accelerations, loads (T2) and outputs from the inflow.

    ``st`` is the tuple of :func:`main_rotor_inflow_problem`; ``lam, nu, ct,
    flag`` the solution of its inflow problem.
    """
    (mu, mu_z, ct0, ctl, sgn, w_h, cb, sb, pw, qw, pdw, qdw, a1c, b1c, a0, a1, b1, a0d, a1d, b1d,
     a0p, a1p, b1p, pb, qb, gam, f0, rho_a, vr) = st
    R = rp[o + RP_R]
    a0dd, a1dd, b1dd = flap_accelerations(rp, gam, omega, mu, lam, pb, qb, pdw, qdw, theta0, a1c, b1c,
                                          n_h, a0, a1, b1, a0d, a1d, b1d, o)
    thrust = ct * rho_a
    delta = profile_drag_coefficient(ct, rp[o + RP_SIGMA], rp[o + RP_A])
    hh, yy, qq = hub_wind_forces(rp, mu, lam, pb, qb, theta0, a1c, b1c, delta, a0, a1, b1, a0p, a1p, b1p, o)
    h_w = f0 * hh
    y_w = f0 * yy
    torque = f0 * R * qq
    lw = mw = 0.0                      # exactly zero without hinge offset and flap spring (teetering)
    if rp[o + RP_EPS] != 0.0 or rp[o + RP_KBETA] != 0.0:
        lw, mw = hub_wind_moments(rp, rho, omega, mu, lam, pb, qb, theta0, a1c, b1c, a0, a1, b1, a0p, a1p, b1p,
                                  a1d, b1d, a1dd, b1dd, pw, qw, o)
    # T2: hub-wind -> hub-body -> body (model-notes 2.8)
    h_h = h_w * cb + y_w * sb
    y_h = -h_w * sb + y_w * cb
    l_h = lw * cb - mw * sb
    m_h = lw * sb + mw * cb
    out[oo + MR_X] = thrust * si - h_h * ci
    out[oo + MR_Y] = sgn * y_h
    out[oo + MR_Z] = -thrust * ci - h_h * si
    out[oo + MR_L] = sgn * (l_h * ci - torque * si)
    out[oo + MR_M] = m_h
    out[oo + MR_N] = sgn * (torque * ci + l_h * si)
    # flapping accelerations back to hub-body axes
    out[oo + MR_A0DD] = a0dd
    out[oo + MR_A1SDD] = a1dd * cb + b1dd * sb
    out[oo + MR_B1SDD] = sgn * (-a1dd * sb + b1dd * cb)
    out[oo + MR_T] = thrust
    out[oo + MR_H] = h_w
    out[oo + MR_YW] = sgn * y_w
    out[oo + MR_Q] = torque
    out[oo + MR_LAM] = lam
    out[oo + MR_VI] = nu * vr
    out[oo + MR_MU] = mu
    out[oo + MR_COS_BW] = cb
    out[oo + MR_SIN_BW] = sgn * sb
    out[oo + MR_CT] = ct
    out[oo + MR_FLAG] = flag
    out[oo + MR_A1W] = a1
    out[oo + MR_B1W] = sgn * b1
    out[oo + MR_WH] = w_h
    # wake angle in hub-body axes: chi = atan2(mu, -lam), 0 in hover, 90 deg edgewise
    out[oo + MR_CHI] = math.atan2(mu, -lam) if (mu > 0.0 or lam != 0.0) else 0.0
    out[oo + MR_DELTA] = delta


@njit
def flap_acceleration_increment(rp, dpd, dqd, drd, dn_h, ci, si, o=0):
    """Change of the hub-body flapping accelerations (a0dd, a1sdd, b1sdd) with the airframe accelerations.

    The flapping equation (seed eq. 1, model-notes 2.3) is linear in the
    hub-wind angular accelerations and the load factor: they enter the
    forcing only, as ``-k_e qdot_w`` (a1 row), ``-k_e pdot_w`` (b1 row) and
    ``-(M_beta/I_beta) n_H`` (coning row), with
    ``k_e = 1 + eps R M_beta / (g I_beta)``.  Rotated back to hub-body axes
    the sideslip drops out (cos^2 + sin^2), and the mirror sign of a
    clockwise rotor appears twice: ``d a1sdd = -k_e d qdot``,
    ``d b1sdd = -k_e (d pdot cos i_s + d rdot sin i_s)``.  As long as the
    inflow does not change, which holds when the loads do not depend on these
    inputs (teetering rotor: eps = 0, no coning freedom) or n_H is unchanged,
    this equals a re-evaluation of :func:`main_rotor` (tests/test_rotor.py).
    """
    ke = 1.0 + rp[o + RP_EPS] * rp[o + RP_R] * rp[o + RP_MBETA] / (rp[o + RP_G] * rp[o + RP_IBETA])
    da0 = 0.0 if rp[o + RP_TEETER] > 0.5 else -rp[o + RP_MBETA] / rp[o + RP_IBETA] * dn_h
    return da0, -ke * dqd, -ke * (dpd * ci + drd * si)


@njit
def tail_rotor_flapping(gamma, k1, mu, a0, theta0, theta_t, lam, pb, qb):
    """Quasi-static tail-rotor flapping a1, b1 (App. D, model-notes 3.2)."""
    a1_0, b1_0, da1, db1 = tail_rotor_flapping_in_lambda(gamma, k1, mu, a0, theta0, theta_t, pb, qb)
    return a1_0 + lam * da1, b1_0 + lam * db1


@njit(inline='always')
def tail_rotor_flapping_in_lambda(gamma, k1, mu, a0, theta0, theta_t, pb, qb):
    """The quasi-static flapping as linear functions of the inflow: ``(a1(0), b1(0), da1/dlam, db1/dlam)``.

    Model-notes 3.2: lam enters only f2, as ``-2 mu lam``, so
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


@njit(inline='always')
def tail_rotor_forces(mu, lam, pb, qb, theta0, theta_t, k1, a0, a1, b1, d):
    """T/F0, H/F0, Y/F0 and Q/(F0 R) of the tail rotor in its hub-wind axes (App. D; model-notes 3.3).

    The reduced forms of App. D: the main-rotor expressions (sec. 2.5) with
    no cyclic, eps = K_beta = 0 and all flapping derivatives zero, written
    out so that the vanishing terms cost nothing.  ``d = delta / a``.
    tests/test_rotor.py checks them against :func:`thrust_coefficient_over_f0`
    and :func:`hub_wind_forces` in that limit.
    """
    m2 = mu * mu
    t = (0.5 * lam + theta0 * (1.0 / 3.0 + 0.5 * m2) + theta_t * (0.25 + 0.25 * m2)
         + k1 * (0.5 * mu * b1 - a0 * (1.0 / 3.0 + 0.5 * m2)) + 0.25 * mu * pb)
    h = (0.5 * d * mu + theta0 * (a1 / 3.0 - 0.5 * mu * lam - pb / 6.0)
         + theta_t * (0.25 * a1 - 0.25 * mu * lam - 0.125 * pb)
         + lam * (0.75 * a1 - 0.5 * pb + k1 * (0.5 * mu * a0 - 0.25 * b1))
         + 0.25 * mu * (a0 * a0 + a1 * a1) - a0 * b1 / 6.0 - mu / 16.0 * a1 * pb - a0 / 6.0 * qb
         - mu / 16.0 * b1 * qb
         + k1 * (-0.5 * a0 * a1 + a0 * pb / 6.0 + 0.25 * mu * a1 * b1 - mu / 16.0 * a1 * qb
                 - 3.0 * mu / 16.0 * b1 * pb))
    y = (theta0 * (b1 / 3.0 + 0.5 * m2 * b1 - 0.75 * mu * a0 + qb / 6.0)
         + theta_t * (0.25 * b1 + 0.25 * m2 * b1 - 0.5 * mu * a0 + 0.125 * qb)
         + lam * (0.75 * b1 - 1.5 * mu * a0 + 0.5 * qb + 0.25 * k1 * a1)
         + a0 * a1 / 6.0 - m2 * a0 * a1 + 0.25 * mu * a1 * b1 + 7.0 * mu / 16.0 * a1 * qb - a0 / 6.0 * pb
         + 5.0 * mu / 16.0 * b1 * pb
         + k1 * (0.75 * mu * a0 * a0 - m2 * a0 * b1 - 0.5 * a0 * b1 - a0 * qb / 6.0 + 0.25 * mu * a1 * a1
                 + 0.5 * mu * b1 * b1 + mu / 16.0 * a1 * pb + mu / 16.0 * b1 * qb))
    q = (0.25 * d * (1.0 + m2) - theta0 * (lam / 3.0 + mu / 6.0 * pb) - theta_t * (0.25 * lam + 0.125 * mu * pb)
         - 0.5 * lam * lam + lam * (k1 * (a0 / 3.0 - 0.25 * mu * b1) - 0.5 * mu * a1)
         - 0.25 * m2 * a0 * a0 + mu / 3.0 * a0 * b1 - (0.125 + 3.0 / 16.0 * m2) * a1 * a1
         - (0.125 + m2 / 16.0) * b1 * b1 + 0.25 * a1 * pb + (mu / 3.0 * a0 - 0.25 * b1) * qb
         - 0.125 * (pb * pb + qb * qb)
         + k1 * (mu / 6.0 * a0 * a1 + mu / 6.0 * a0 * pb - 0.125 * m2 * a1 * b1 - 0.125 * a1 * qb
                 - 0.125 * b1 * pb))
    return t, h, y, q


NTR_OUT = 13
(TR_X, TR_Y, TR_Z, TR_L, TR_M, TR_N, TR_T, TR_Q, TR_LAM, TR_VI, TR_MU, TR_CT, TR_FLAG) = range(NTR_OUT)


@njit(inline='always')
def tail_rotor(rp, rho, omega_tr, u_tr, v_tr, w_tr, p, r, theta0, top_forward, out, o=0, oo=0):
    """Tail-rotor loads about its hub in body axes (App. D with T3 and T4).

    The main-rotor closed forms in their quasi-static limit (no cyclic,
    eps = K_beta = 0, constant coning = precone, all flapping derivatives
    zero: :func:`tail_rotor_forces`), in TR hub-body axes ``x_T = x, y_T = z, z_T = -y`` (thrust along
    +y body) for a rotor turning bottom-blade-forward (model-notes 3.1).
    ``u_tr..w_tr``: TR hub velocity relative to the local air (body axes,
    main-rotor downwash already added by the caller).  ``top_forward``
    evaluates the opposite sense by mirroring in the body x-y plane.

    In two halves like :func:`main_rotor`: :func:`tail_rotor_inflow_problem`
    and :func:`tail_rotor_loads`.
    """
    st = tail_rotor_inflow_problem(rp, rho, omega_tr, u_tr, v_tr, w_tr, p, r, theta0, top_forward, o)
    lam, nu, ct, flag = solve_inflow(st[0], st[1], st[2], st[3])
    tail_rotor_loads(rp, theta0, st, lam, nu, ct, flag, out, o, oo)


@njit(inline='always')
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
    area = math.pi * R * R
    rho_a = rho * area * vr * vr
    f0 = rho_a * rp[o + RP_SIGMA] * rp[o + RP_A] * 0.5
    # a1, b1 are linear in lam; thrust is linear in lam directly (1/2) and through b1 (K1 mu/2)
    a1_0, b1_0, da1, db1 = tail_rotor_flapping_in_lambda(gam, k1, mu, a0, theta0, tt, pb, qb)
    tc0 = tail_rotor_forces(mu, 0.0, pb, qb, theta0, tt, k1, a0, a1_0, b1_0, 0.0)[0]
    tc1 = 0.5 + 0.5 * k1 * mu * db1
    return (mu, mu_z, f0 * tc0 / rho_a, f0 * tc1 / rho_a, sgn, cb, sb, pb, qb, a1_0, b1_0, da1, db1, f0, rho_a,
            vr, k1, tt, a0, R)


@njit(inline='always')
def tail_rotor_loads(rp, theta0, st, lam, nu, ct, flag, out, o=0, oo=0):
    """Second half of :func:`tail_rotor`: flapping, forces (App. D) and T4 from the inflow solution."""
    mu, _mu_z, _ct0, _ctl, sgn, cb, sb, pb, qb, a1_0, b1_0, da1, db1, f0, rho_a, vr, k1, tt, a0, R = st
    a1 = a1_0 + lam * da1
    b1 = b1_0 + lam * db1
    thrust = ct * rho_a
    delta = profile_drag_coefficient(ct, rp[o + RP_SIGMA], rp[o + RP_A])
    _tc, hh, yy, qq = tail_rotor_forces(mu, lam, pb, qb, theta0, tt, k1, a0, a1, b1, delta / rp[o + RP_A])
    h_w = f0 * hh
    y_w = f0 * yy
    torque = f0 * R * qq
    # T4 (model-notes 3.5); the torque reaction acts about z_T = -y body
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
