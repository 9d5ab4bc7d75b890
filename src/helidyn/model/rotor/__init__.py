"""Main rotor (TM-84281 App. C) and the shared rotor closed forms used by the tail rotor (App. D).

Everything here is a plain numeric function (numba-compiled through
:func:`helidyn._jit.njit`).  Notation follows the paper and docs/equations
sec. 2:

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
no truncation in ``mu`` (TM-84281 App. C; docs/equations 2.5, 2.9); the
n_b-per-rev harmonics are dropped as the paper does.  They are checked against
an independent numerical blade-element integration in
``tests/oracle/test_rotor_oracle.py``.

Modules, in the order of the appendices
---------------------------------------
* :mod:`~helidyn.model.rotor.blade_constants`: the rotor parameter vector, the
  Lock number, the flapping frequency (App. C; docs/equations 2.2);
* :mod:`~helidyn.model.rotor.flapping`: the tip-path-plane flapping equation
  (App. C eq. (1); docs/equations 2.3, 2.4);
* :mod:`~helidyn.model.rotor.hub_loads`: thrust, H, Y, torque, hub moments and
  profile drag in hub-wind axes (App. C; docs/equations 2.5, 2.7);
* :mod:`~helidyn.model.rotor.inflow`: the uniform inflow by momentum theory,
  with the vortex-ring and ground-effect extensions (App. C; docs/equations 2.6);
* :mod:`~helidyn.model.rotor.main_rotor`: T1, the assembled main rotor, T2
  (App. C; docs/equations 2.1, 2.8);
* :mod:`~helidyn.model.rotor.tail_rotor`: the tail rotor with T3 and T4 (App. D;
  docs/equations 3).

Rotor parameter vector
----------------------
Rotor constants travel as one float array (index constants ``RP_*`` of
:mod:`helidyn.model.indices`), built once by :func:`rotor_parameters`.  The
same layout serves the main and the tail rotor.
"""

from __future__ import annotations

from helidyn.model.rotor.blade_constants import flap_frequency_sq, lock_number, rotor_parameters
from helidyn.model.rotor.flapping import flap_acceleration_increment, flap_accelerations, flap_system
from helidyn.model.rotor.hub_loads import (
    hub_wind_forces,
    hub_wind_moments,
    profile_drag_coefficient,
    thrust_coefficient_over_f0,
)
from helidyn.model.rotor.inflow import (
    _inflow_residual,  # noqa: F401  (used by tests/unit/test_rotor.py)
    solve_inflow,
    solve_inflow_pair,
)
from helidyn.model.rotor.main_rotor import (
    hub_wind_direction,
    main_rotor,
    main_rotor_inflow_problem,
    main_rotor_loads,
    main_rotor_wake,
)
from helidyn.model.rotor.tail_rotor import (
    tail_rotor,
    tail_rotor_flapping,
    tail_rotor_flapping_in_lambda,
    tail_rotor_forces,
    tail_rotor_inflow_problem,
    tail_rotor_loads,
)

__all__ = [
    "flap_acceleration_increment",
    "flap_accelerations",
    "flap_frequency_sq",
    "flap_system",
    "hub_wind_direction",
    "hub_wind_forces",
    "hub_wind_moments",
    "lock_number",
    "main_rotor",
    "main_rotor_inflow_problem",
    "main_rotor_loads",
    "main_rotor_wake",
    "profile_drag_coefficient",
    "rotor_parameters",
    "solve_inflow",
    "solve_inflow_pair",
    "tail_rotor",
    "tail_rotor_flapping",
    "tail_rotor_flapping_in_lambda",
    "tail_rotor_forces",
    "tail_rotor_inflow_problem",
    "tail_rotor_loads",
    "thrust_coefficient_over_f0",
]
