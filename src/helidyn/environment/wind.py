"""Mean wind: the MIL-F-8785C logarithmic wind profile and the mean-wind vector in NED axes.

Mean-wind log profile (docs/equations 9.2): MIL-F-8785C wind shear,
u_w = W20 ln(h/z0)/ln(20/z0) for 3 ft < h < 1000 ft, z0 = 0.15 ft (Category C flight phases) or
2.0 ft (others).  The mean wind is horizontal; its direction is the one it blows *from*, degrees
true.  Units: ft, ft/s, degrees for the wind direction.  The airspeed relative to this mean air
mass drives the Dryden filters (:mod:`helidyn.environment.turbulence`).
"""

from __future__ import annotations

import math

import numpy as np

from helidyn._jit import njit
from helidyn.environment._checks import _invalid, _nonneg, _positive, _real
from helidyn.units import RAD_PER_DEG

__all__ = [
    "Z0_CATEGORY_C_FT",
    "Z0_OTHER_FT",
    "WindProfile",
    "wind_speed_log_profile",
    "mean_wind_ned",
]

Z0_CATEGORY_C_FT = 0.15  # terminal flight phases (take-off, approach, landing), 8785C
Z0_OTHER_FT = 2.0  # all other flight phases


def wind_speed_log_profile(h_agl_ft, w20_fps, z0_ft=Z0_OTHER_FT, h_min_ft=3.0, h_max_ft=1000.0) -> float:
    """Mean wind speed at height h from W20 by the MIL-F-8785C logarithmic profile, ft/s.

    u_w = W20 ln(h/z0)/ln(20/z0), stated for 3 ft < h < 1000 ft; outside that band the height is
    clipped to [h_min_ft, h_max_ft] (holding the edge value is our choice).  z0 is the
    surface-roughness length: 0.15 ft for Category C (terminal) flight phases, 2.0 ft otherwise.
    """
    h = _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
    w20 = _nonneg("w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
    z0 = _positive("z0_ft", z0_ft, "a finite roughness length > 0 and < h_min_ft and < 20 ft")
    h_min = _positive("h_min_ft", h_min_ft, "a finite height > z0_ft")
    h_max = _positive("h_max_ft", h_max_ft, "a finite height >= h_min_ft")
    if not z0 < min(h_min, 20.0):
        raise _invalid("z0_ft", z0_ft, f"a roughness length > 0 and < min(h_min_ft, 20 ft) (h_min_ft={h_min:g})")
    if h_max < h_min:
        raise _invalid("h_max_ft", h_max_ft, f"a height >= h_min_ft={h_min:g}")
    return log_profile_speed(h, w20, z0, h_min, h_max)


@njit
def log_profile_speed(h, w20, z0, h_min, h_max):
    """The number of :func:`wind_speed_log_profile` for checked inputs (compiled: the simulation
    loop evaluates the profile every step)."""
    h = min(max(h, h_min), h_max)
    return w20 * math.log(h / z0) / math.log(20.0 / z0)


@njit
def wind_ned(w, from_deg):
    """(north, east, down) velocity of the air for a horizontal wind of speed w (ft/s) blowing
    from ``from_deg`` (degrees true)."""
    a = from_deg * RAD_PER_DEG
    return -w * math.cos(a), -w * math.sin(a), 0.0


def mean_wind_ned(h_agl_ft, speed_fps, from_deg, *, log_profile=False, z0_ft=Z0_OTHER_FT) -> np.ndarray:
    """Mean-wind velocity of the air in NED axes (ft/s) at height h.

    ``from_deg`` is the direction the wind blows *from*, degrees true (0 = a north wind, which
    moves the air south: (-W, 0, 0)).  With ``log_profile`` the speed is taken as W20 and scaled
    with :func:`wind_speed_log_profile`; otherwise it is used at every height.  The mean wind is
    horizontal.  Subtract it (rotated to body axes) from the inertial velocity to get the
    airspeed that drives the Dryden filters.
    """
    psi = _real("from_deg", from_deg, "a finite wind direction in degrees true")
    if log_profile:
        w = wind_speed_log_profile(h_agl_ft, speed_fps, z0_ft)
    else:
        _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
        w = _nonneg("speed_fps", speed_fps, "a finite wind speed >= 0 (ft/s)")
    return np.array(wind_ned(w, psi))


class WindProfile:
    """A mean wind as data: ``WindProfile(speed_fps, from_deg, log_profile=False, z0_ft=2.0)``.

    Called with a height (ft AGL) it gives :func:`mean_wind_ned`; a simulation given one
    evaluates it inside the compiled loop (:mod:`helidyn.integrate.loop`) with the same numbers.
    """

    def __init__(self, speed_fps, from_deg, *, log_profile=False, z0_ft=Z0_OTHER_FT):
        self.speed_fps = _nonneg("speed_fps", speed_fps, "a finite wind speed >= 0 (ft/s)")
        self.from_deg = _real("from_deg", from_deg, "a finite wind direction in degrees true")
        self.log_profile = bool(log_profile)
        self.z0_ft = _positive("z0_ft", z0_ft, "a finite roughness length > 0 and < 3 ft")
        if self.log_profile:
            wind_speed_log_profile(20.0, self.speed_fps, self.z0_ft)  # checks z0 against the band

    def __call__(self, h_agl_ft):
        return mean_wind_ned(h_agl_ft, self.speed_fps, self.from_deg, log_profile=self.log_profile, z0_ft=self.z0_ft)

    def loop_data(self):
        """(log_profile, speed or W20, from_deg, z0, h_min, h_max) for the compiled loop."""
        return (float(self.log_profile), self.speed_fps, self.from_deg, self.z0_ft, 3.0, 1000.0)

    def __repr__(self):
        kind = f"log profile, z0 = {self.z0_ft:g} ft" if self.log_profile else "constant"
        return f"WindProfile({self.speed_fps:g} ft/s from {self.from_deg:g} deg, {kind})"
