"""Physical constants, one home each (the paper's units: ft, slug, lb, s, rad).

Only constants of nature and of definitions live here; conversion factors are in
:mod:`helidyn.units`, the standard atmosphere's layer constants in
:mod:`helidyn.environment.atmosphere`.
"""

from __future__ import annotations

#: standard gravity, ft/s^2 (9.80665 m/s^2)
G0 = 32.17405
#: mechanical horsepower, ft lb/s
FTLBS_PER_HP = 550.0
#: sea-level density as Table J-1 quotes it, slug/ft^3: the reference density that relates the
#: Lock number to the blade flapping inertia (the 1976 standard's own value, P0 / (R T0) =
#: 0.00237689, is computed by helidyn.environment.atmosphere)
RHO_SL = 0.0023769
