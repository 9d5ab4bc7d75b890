"""Rotor constants of TM-84281 App. C, shared by the tail rotor of App. D (docs/equations 2.2).

One rotor's constants travel as one float array, the rotor parameter vector (index constants
``RP_*``, length ``NRP``, of :mod:`helidyn.model.indices`), built once by :func:`rotor_parameters`;
the same layout serves the main and the tail rotor.  :func:`lock_number` and
:func:`flap_frequency_sq` are the shorthand gamma and p^2 of App. C used by the flapping equation
and the loads.
"""

from __future__ import annotations

import numpy as np

from helidyn._jit import njit
from helidyn.constants import G0
from helidyn.model.indices import (
    NRP,
    RP_A,
    RP_CHORD,
    RP_CORIOLIS,
    RP_EPS,
    RP_G,
    RP_IBETA,
    RP_K1,
    RP_KBETA,
    RP_MBETA,
    RP_MBLADE,
    RP_NB,
    RP_PRECONE,
    RP_R,
    RP_SIGMA,
    RP_TEETER,
    RP_THETA_T,
)


def rotor_parameters(
    radius,
    lift_slope,
    solidity,
    blades,
    chord,
    hinge_offset,
    flap_inertia,
    weight_moment,
    flap_spring,
    pitch_flap_coupling,
    twist,
    precone,
    teetering,
    blade_mass=0.0,
    coriolis=False,
    g=G0,
):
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


@njit(inline="always")
def lock_number(rp, rho, o=0):
    """gamma = rho a c R^4 / I_beta at the current density (TM-84281 App. C; docs/equations 2.2)."""
    r2 = rp[o + RP_R] * rp[o + RP_R]
    return rho * rp[o + RP_A] * rp[o + RP_CHORD] * (r2 * r2) / rp[o + RP_IBETA]


@njit(inline="always")
def flap_frequency_sq(rp, gamma, omega, o=0):
    """Squared flapping frequency ratio (TM-84281 App. C; docs/equations 2.2):
    p^2 = 1 + K_beta/(I_beta Omega^2) + eps R M_beta/(g I_beta) + gamma K1/8 (1 - 4 eps/3)."""
    eps = rp[o + RP_EPS]
    ib = rp[o + RP_IBETA]
    return (
        1.0
        + rp[o + RP_KBETA] / (ib * omega * omega)
        + eps * rp[o + RP_R] * rp[o + RP_MBETA] / (rp[o + RP_G] * ib)
        + gamma * rp[o + RP_K1] / 8.0 * (1.0 - 4.0 / 3.0 * eps)
    )
