"""WGS-84 geodetic position of a point given in a local flat-Earth NED frame.

:class:`GeodeticOrigin` is the geodetic point where the local frame has its origin.
:func:`ned_to_geodetic` converts north, east and down in ft to longitude and latitude in
rad and altitude in m, with the WGS-84 radii of curvature at the origin
(:func:`wgs84_radii`). FlightGear's FDM packet (:mod:`helidyn.io.flightgear.net_fdm`)
carries its position this way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from helidyn.units import M_PER_FT as FT_TO_M  # one conversion table: helidyn.units

__all__ = [
    "WGS84_A_M",
    "WGS84_F",
    "WGS84_E2",
    "GeodeticOrigin",
    "DEFAULT_ORIGIN",
    "wgs84_radii",
    "ned_to_geodetic",
]

WGS84_A_M = 6378137.0
"""WGS-84 semi-major axis, m."""

WGS84_F = 1.0 / 298.257223563
"""WGS-84 flattening, dimensionless."""

WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
"""WGS-84 first eccentricity squared, dimensionless."""


# ---------------------------------------------------------------------------------------
# Geodetic position from a flat-Earth NED position
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GeodeticOrigin:
    """Geodetic point where the local flat-Earth NED frame has its origin.

    Attributes
    ----------
    lat_deg : float
        Geodetic latitude, deg, strictly between -90 and 90, since north and east are
        undefined at a pole.
    lon_deg : float
        Longitude, deg, east positive. Any finite value is accepted; it is wrapped
        when converted.
    alt_ft : float
        Altitude above mean sea level (WGS-84 ellipsoid), ft. The local frame's
        ``down = 0`` sits at this altitude.
    """

    lat_deg: float
    lon_deg: float
    alt_ft: float = 0.0

    def __post_init__(self) -> None:
        for name in ("lat_deg", "lon_deg", "alt_ft"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise ValueError(f"GeodeticOrigin: {name} = {value!r} is not a number")
            if not math.isfinite(value):
                raise ValueError(f"GeodeticOrigin: {name} = {value!r} must be finite")
        if not -90.0 < self.lat_deg < 90.0:
            raise ValueError(f"GeodeticOrigin: lat_deg = {self.lat_deg!r} must lie strictly between -90 and 90 deg")


DEFAULT_ORIGIN = GeodeticOrigin(lat_deg=37.6189, lon_deg=-122.3750, alt_ft=13.0)
"""Convenience origin near San Francisco International (KSFO), for which FlightGear ships
scenery by default. Choose an origin above your own scenery for real use."""


def wgs84_radii(lat_rad: float) -> tuple[float, float]:
    """WGS-84 radii of curvature at a geodetic latitude.

    Parameters
    ----------
    lat_rad : float
        Geodetic latitude, rad.

    Returns
    -------
    (meridian_m, prime_vertical_m) : tuple of float
        Meridian radius M (north-south curvature), m, and prime-vertical radius N
        (east-west curvature), m.
    """
    s2 = math.sin(lat_rad) ** 2
    w = math.sqrt(1.0 - WGS84_E2 * s2)
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**3
    prime_vertical = WGS84_A_M / w
    return meridian, prime_vertical


def ned_to_geodetic(north_ft, east_ft, down_ft, origin: GeodeticOrigin = DEFAULT_ORIGIN):
    """Convert a flat-Earth NED position to geodetic longitude, latitude and altitude.

    The local frame is tangent to the WGS-84 ellipsoid at ``origin``. The conversion
    uses the radii of curvature at the origin, each raised by the origin altitude.
    That is the first-order (flat-Earth) mapping, so its horizontal error grows
    roughly as (distance / Earth radius)^2 and stays far below a metre within a few
    nautical miles.

    Parameters
    ----------
    north_ft, east_ft, down_ft : float or array_like
        Position relative to the origin, ft: north, east and down (down positive).
    origin : GeodeticOrigin
        Origin of the local frame.

    Returns
    -------
    (lon_rad, lat_rad, alt_m) : tuple
        Longitude in rad, wrapped into [-pi, pi); geodetic latitude in rad; altitude
        above sea level in m. The values are floats for scalar input and arrays
        otherwise.

    Raises
    ------
    ValueError
        If an input is not finite, or if the position is so far from the origin that
        the latitude would pass a pole.
    """
    n = np.asarray(north_ft, dtype=float)
    e = np.asarray(east_ft, dtype=float)
    d = np.asarray(down_ft, dtype=float)
    if not (np.all(np.isfinite(n)) and np.all(np.isfinite(e)) and np.all(np.isfinite(d))):
        raise ValueError("ned_to_geodetic: north_ft, east_ft and down_ft must be finite")
    lat0 = math.radians(origin.lat_deg)
    lon0 = math.radians(origin.lon_deg)
    h0_m = origin.alt_ft * FT_TO_M
    meridian, prime_vertical = wgs84_radii(lat0)
    lat = lat0 + n * FT_TO_M / (meridian + h0_m)
    lon = lon0 + e * FT_TO_M / ((prime_vertical + h0_m) * math.cos(lat0))
    lon = np.mod(lon + math.pi, 2.0 * math.pi) - math.pi
    alt_m = h0_m - d * FT_TO_M
    if np.any(np.abs(lat) >= math.pi / 2.0):
        raise ValueError(
            "ned_to_geodetic: position is too far north/south of the origin "
            f"(latitude would reach {math.degrees(float(np.max(np.abs(lat)))):.3f} deg); "
            "the flat-Earth frame is only meant for distances far below the Earth radius"
        )
    if n.ndim == 0 and e.ndim == 0 and d.ndim == 0:
        return float(lon), float(lat), float(alt_m)
    return lon, lat, alt_m
