"""Rotor constants of TM-84281 App. C, shared by the tail rotor of App. D (docs/equations 2.2).

One rotor's constants travel as one float array, the rotor parameter vector (index constants
``RP_*``, length ``NRP``, of :mod:`helidyn.model.indices`), built once by :func:`rotor_parameters`;
the same layout serves the main and the tail rotor.  :func:`lock_number` and
:func:`flap_frequency_sq` are the shorthand gamma and p^2 of App. C used by the flapping equation
and the loads.
"""

from __future__ import annotations

import math

import numpy as np

from helidyn._jit import njit
from helidyn.constants import G0
from helidyn.model.indices import (
    NRP,
    RP_A,
    RP_AREA,
    RP_CHORD,
    RP_CORIOLIS,
    RP_EPS,
    RP_G,
    RP_IBETA,
    RP_INV_A,
    RP_INV_SA,
    RP_K1,
    RP_KB_IB,
    RP_KBETA,
    RP_KE,
    RP_LOCK,
    RP_MB_IB,
    RP_MBETA,
    RP_MBLADE,
    RP_NB,
    RP_NB_SB,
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
    # derived constants, formed once here (docs/equations 2.2, 2.3, 2.7)
    rp[RP_LOCK] = lift_slope * chord * radius**4 / flap_inertia
    rp[RP_AREA] = math.pi * radius * radius
    rp[RP_NB_SB] = blades * weight_moment / g
    rp[RP_KE] = 1.0 + hinge_offset * radius * weight_moment / (g * flap_inertia)
    rp[RP_MB_IB] = weight_moment / flap_inertia
    rp[RP_KB_IB] = flap_spring / flap_inertia
    rp[RP_INV_SA] = 1.0 / (solidity * lift_slope)
    rp[RP_INV_A] = 1.0 / lift_slope
    return rp


@njit(inline="always")
def lock_number(rp, rho, o=0):
    """gamma = rho a c R^4 / I_beta at the current density (TM-84281 App. C; docs/equations 2.2)."""
    return rho * rp[o + RP_LOCK]


@njit(inline="always")
def flap_frequency_sq(rp, gamma, omega, o=0):
    """Squared flapping frequency ratio (TM-84281 App. C; docs/equations 2.2):
    p^2 = 1 + K_beta/(I_beta Omega^2) + eps R M_beta/(g I_beta) + gamma K1/8 (1 - 4 eps/3)."""
    # 1 + eps R M_beta/(g I_beta) is k_e of the flapping equation (RP_KE)
    return (
        rp[o + RP_KE]
        + rp[o + RP_KB_IB] / (omega * omega)
        + gamma * rp[o + RP_K1] / 8.0 * (1.0 - 4.0 / 3.0 * rp[o + RP_EPS])
    )
