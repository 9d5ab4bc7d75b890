"""1976 U.S. Standard Atmosphere, in the paper's units (ft, slug, lb, deg R).

Layers to 104,987 ft (32 km geopotential): troposphere (lapse -6.5 K/km),
isothermal tropopause layer to 20 km, then +1 K/km.  Altitude input is
geometric; the standard's layers are defined in geopotential altitude
``H = r0 h / (r0 + h)``.  A temperature deviation ``dT`` (deg R = 1.8 x K)
shifts the temperature at constant pressure altitude, the usual "ISA + dT"
convention: pressure is the standard value, density follows from the gas law.
"""

from __future__ import annotations

import math

from helidyn._jit import njit
from helidyn.constants import G0

R_AIR = 1716.49  # ft*lb/(slug*deg R), specific gas constant of air
GAMMA_AIR = 1.4
R0_EARTH = 20855531.5  # ft, effective Earth radius of the standard (6,356,766 m)
T0 = 518.67  # deg R (288.15 K)
P0 = 2116.2166  # lb/ft^2 (101,325 Pa)
RHO0 = P0 / (R_AIR * T0)  # 0.0023769 slug/ft^3
H_MAX = 104986.9  # ft, top of the layers implemented (32 km geopotential)
H_MIN = -16404.0  # ft (-5 km), below which the standard is not defined

# Layer bases (geopotential ft), base temperature (deg R), lapse rate (deg R/ft)
_HB = (0.0, 36089.24, 65616.80)
_TB = (518.67, 389.97, 389.97)
_LB = (-0.00356616, 0.0, 0.00054864)


def _base_pressures():
    """Pressure at each layer base (lb/ft^2), from the sea-level value up through the layers.

    Plain Python, run once at import: a compiled function called here would load numba's machinery
    (and, after an install, compile) in every process that merely imports the atmosphere.
    """
    pb = [P0]
    for i in range(2):
        dh = _HB[i + 1] - _HB[i]
        if _LB[i] == 0.0:
            pb.append(pb[i] * math.exp(-G0 * dh / (R_AIR * _TB[i])))
        else:
            pb.append(pb[i] * (_TB[i + 1] / _TB[i]) ** (-G0 / (R_AIR * _LB[i])))
    return tuple(pb)


_PB = _base_pressures()
# the pressure law's constants per layer, formed once: the exponent -g0/(R L) of the gradient layers and
# the coefficient -g0/(R T_b) of the isothermal one
_EXP0 = -G0 / (R_AIR * _LB[0])
_EXP2 = -G0 / (R_AIR * _LB[2])
_ISO1 = -G0 / (R_AIR * _TB[1])


@njit
def atmosphere(h, dT):
    """Density, pressure, temperature and speed of sound at geometric altitude.

    Parameters: ``h`` geometric altitude, ft (clipped to [H_MIN, H_MAX]);
    ``dT`` temperature deviation from standard, deg R.
    Returns ``(rho [slug/ft^3], p [lb/ft^2], T [deg R], a [ft/s])``.

    Each layer is written out with its constants (no division by a tabulated value per call):
    ``p = p_b (T / T_b)^(-g0/(R L))`` with ``T = T_b + L (H - H_b)`` in the gradient layers,
    ``p = p_b exp(-g0 (H - H_b) / (R T_b))`` in the isothermal one.
    """
    if h < H_MIN:
        h = H_MIN
    elif h > H_MAX:
        h = H_MAX
    hg = R0_EARTH * h / (R0_EARTH + h)
    if hg >= _HB[2]:
        t_std = _TB[2] + _LB[2] * (hg - _HB[2])
        p = _PB[2] * (t_std / _TB[2]) ** _EXP2
    elif hg >= _HB[1]:
        t_std = _TB[1]
        p = _PB[1] * math.exp(_ISO1 * (hg - _HB[1]))
    else:
        t_std = _TB[0] + _LB[0] * hg
        p = _PB[0] * (t_std / _TB[0]) ** _EXP0
    t = t_std + dT
    rho = p / (R_AIR * t)
    a = math.sqrt(GAMMA_AIR * R_AIR * t)
    return rho, p, t, a


def standard_atmosphere(h, dT=0.0):
    """Checked front end of :func:`atmosphere` for users.

    Raises ``ValueError`` outside the implemented range or for a deviation that
    would make the temperature non-positive.
    """
    h = float(h)
    dT = float(dT)
    if not math.isfinite(h) or not (H_MIN <= h <= H_MAX):
        raise ValueError(f"altitude {h!r} ft is outside the standard atmosphere's range [{H_MIN:.0f}, {H_MAX:.0f}] ft")
    if not math.isfinite(dT) or dT <= -300.0 or dT >= 300.0:
        raise ValueError(
            f"temperature deviation {dT!r} deg R is not allowed; use a finite value between -300 and 300 deg R"
        )
    return atmosphere(h, dT)
