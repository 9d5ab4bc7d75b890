"""FlightGear bridge: native FDM packets out, native controls and a JSON control protocol in.

This module lets FlightGear act as the image generator for a helidyn simulation.
It covers four jobs:

* encode the aircraft state as FlightGear's native FDM packet (``FGNetFDM``, version 24,
  408 bytes, network byte order) and send it over UDP (:class:`FlightGearSender`);
* decode FlightGear's native controls packet (``FGNetCtrls``, version 27, 744 bytes) and
  receive it without blocking (:class:`ControlsReceiver`);
* decode a small JSON-over-UDP protocol that other programs can use to send cockpit
  control positions (:func:`decode_pilot_json`, :class:`PilotJsonReceiver`);
* convert a local flat-Earth NED position into geodetic coordinates
  (:func:`ned_to_geodetic`).

Units. The helidyn side uses ft, s and rad. The FlightGear side uses rad for longitude and
latitude, m for altitude and AGL, kt for airspeed and ft/s for velocities, as its headers
require. Every conversion happens in this module, and each field's docstring gives its unit.

FlightGear command lines
------------------------
Display only. FlightGear's own flight model is switched off, and helidyn sends the state
60 times a second to UDP port 5550. This is the convention of JSBSim's
``data_output/flightgear.xml``::

    fgfs --fdm=external --native-fdm=socket,in,60,,5550,udp

``--fdm=external`` is a synonym for ``--fdm=null``. The empty host field means
"listen on all interfaces". The general syntax is
``--<protocol>=medium,direction,hz,host,port,style``.

To also fly with FlightGear's joystick and controls, ask FlightGear to send its controls
packet to helidyn. Port 5551 is this module's default (:data:`DEFAULT_CTRLS_PORT`);
FlightGear has no standard port for it::

    fgfs --fdm=external --native-fdm=socket,in,60,,5550,udp \\
         --native-ctrls=socket,out,60,127.0.0.1,5551,udp

Then, in the simulation::

    sender = FlightGearSender(port=5550, origin=GeodeticOrigin(37.6189, -122.3750, 13.0))
    ctrls = ControlsReceiver(port=5551)
    ...
    sender.send(FDMState(...))        # once per frame, about 60 Hz
    c = ctrls.poll()                  # None when nothing new arrived

FGNetCtrls has **no collective field**. FlightGear helicopters bind the collective axis to
an aircraft-specific property, often ``/controls/engines/engine[0]/throttle``. That value
arrives here as ``throttle[0]``. A common mapping is aileron -> lateral cyclic,
elevator -> longitudinal cyclic, rudder -> pedals and ``throttle[0]`` -> collective. The
sign and travel scaling depend on the joystick set-up, so this module leaves that mapping
to the caller.

FlightGear checks the version word of every FDM packet. If it logs "version mismatch ...
read 402653184 need 24", the packet reached it in little-endian order: 402653184 is 24
with its bytes swapped. Packets from :func:`encode_fdm` are always big-endian.

JSON control protocol (version 1)
---------------------------------
For programs that are not FlightGear, such as a joystick bridge, a test rig or a
scripted pilot. Each UDP datagram carries one UTF-8 JSON object::

    {"lon": 0.5, "col": 4.2, "lat": -0.1, "ped": 0.0}
    {"lon": 0.5, "col": 4.2, "lat": -0.1, "ped": 0.0, "throttle": 1}

* ``lon`` longitudinal cyclic, ``col`` collective, ``lat`` lateral cyclic and ``ped``
  pedals are cockpit control displacements in **inches**, with the sign conventions of the
  model (aft stick, collective up, right stick and right pedal positive). All four are
  required in every packet, so each packet is a complete, stateless command.
* ``throttle`` is optional: the engine throttle, 0 = off or idle, 1 = flight. Values are
  clamped to [0, 1].
* Values must be JSON numbers that are finite after parsing (``NaN``, ``Infinity`` and
  ``1e999`` are rejected). ``true``/``false``, strings and ``null`` are rejected. Unknown
  keys and duplicate keys are rejected, and so is any datagram over
  :data:`MAX_JSON_BYTES` bytes.
* A control value outside the caller's :class:`TravelLimits` is clamped to the limit.
  The packet is accepted, and :attr:`PilotCommand.clamped` names the clamped controls.
* A rejected packet is ignored and counted, by kind (:data:`JSON_ERROR_KINDS`). It never
  raises an exception in the receiver.

:func:`encode_pilot_json` produces conforming packets.

Limitations: the FDM packet has no rotor fields beyond ``rpm[0]``, so there is no blade
flapping. Control surfaces (``elevator`` ... ``spoilers``) are sent as zero. Send rate is
the caller's business: sending every integration step is harmless but wasteful, so
decimate to about the FlightGear rate.
"""

from __future__ import annotations

import collections
import dataclasses
import json
import math
import socket
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "FDM_VERSION",
    "FDM_SIZE",
    "FDM_FORMAT",
    "CTRLS_VERSION",
    "CTRLS_SIZE",
    "CTRLS_FORMAT",
    "DEFAULT_FDM_PORT",
    "DEFAULT_CTRLS_PORT",
    "DEFAULT_JSON_PORT",
    "AGL_UNKNOWN_M",
    "MAX_JSON_BYTES",
    "JSON_ERROR_KINDS",
    "CONTROL_NAMES",
    "PacketError",
    "GeodeticOrigin",
    "DEFAULT_ORIGIN",
    "wgs84_radii",
    "ned_to_geodetic",
    "FDMState",
    "encode_fdm",
    "decode_fdm",
    "FGControls",
    "decode_ctrls",
    "FlightGearSender",
    "ControlsReceiver",
    "TravelLimits",
    "PilotCommand",
    "JsonDecodeResult",
    "decode_pilot_json",
    "encode_pilot_json",
    "PilotJsonReceiver",
]

# ---------------------------------------------------------------------------------------
# Units and constants
# ---------------------------------------------------------------------------------------

from helidyn.units import M_PER_FT as FT_TO_M  # noqa: E402  (one conversion table: helidyn.units)

WGS84_A_M = 6378137.0
"""WGS-84 semi-major axis, m."""

WGS84_F = 1.0 / 298.257223563
"""WGS-84 flattening, dimensionless."""

WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
"""WGS-84 first eccentricity squared, dimensionless."""

DEFAULT_FDM_PORT = 5550
"""UDP port FlightGear listens on for FGNetFDM (JSBSim's convention; FG has no default)."""

DEFAULT_CTRLS_PORT = 5551
"""UDP port this module listens on for FGNetCtrls (this module's own convention)."""

DEFAULT_JSON_PORT = 5560
"""UDP port this module listens on for the JSON control protocol (own convention)."""

AGL_UNKNOWN_M = -9999.0
"""AGL value sent when the caller does not know the height above ground, m.

FlightGear's receiver computes AGL from its own terrain when ``agl <= -9000``.
"""

MAX_JSON_BYTES = 4096
"""Largest JSON control datagram accepted, bytes. A valid packet needs about 100.

The limit keeps a stray large datagram from costing parse time in the simulation loop."""

_RECV_BUFFER = 65536  # larger than any UDP payload, so an oversize packet is seen whole


class PacketError(ValueError):
    """A binary FlightGear packet has the wrong size or version or cannot be decoded.

    Attributes
    ----------
    kind : str
        ``"size"``, ``"version"`` or ``"value"``. Receivers count rejected packets
        under this key.
    """

    def __init__(self, message: str, kind: str) -> None:
        super().__init__(message)
        self.kind = kind


# ---------------------------------------------------------------------------------------
# Binary layouts
# ---------------------------------------------------------------------------------------
# Each layout is a table of (name, struct code, count). The struct format string and every
# offset come from the table, so names, types and order are written down only once. The
# packets are big-endian ('>'), and in that mode struct adds no alignment padding. The
# FGNetCtrls compiler padding is therefore listed explicitly as 'x' entries with a name
# starting with "_".

_FDM_LAYOUT: tuple[tuple[str, str, int], ...] = (
    ("version", "I", 1),
    ("padding", "I", 1),
    ("longitude", "d", 1),
    ("latitude", "d", 1),
    ("altitude", "d", 1),
    ("agl", "f", 1),
    ("phi", "f", 1),
    ("theta", "f", 1),
    ("psi", "f", 1),
    ("alpha", "f", 1),
    ("beta", "f", 1),
    ("phidot", "f", 1),
    ("thetadot", "f", 1),
    ("psidot", "f", 1),
    ("vcas", "f", 1),
    ("climb_rate", "f", 1),
    ("v_north", "f", 1),
    ("v_east", "f", 1),
    ("v_down", "f", 1),
    ("v_body_u", "f", 1),
    ("v_body_v", "f", 1),
    ("v_body_w", "f", 1),
    ("A_X_pilot", "f", 1),
    ("A_Y_pilot", "f", 1),
    ("A_Z_pilot", "f", 1),
    ("stall_warning", "f", 1),
    ("slip_deg", "f", 1),
    ("num_engines", "I", 1),
    ("eng_state", "I", 4),
    ("rpm", "f", 4),
    ("fuel_flow", "f", 4),
    ("fuel_px", "f", 4),
    ("egt", "f", 4),
    ("cht", "f", 4),
    ("mp_osi", "f", 4),
    ("tit", "f", 4),
    ("oil_temp", "f", 4),
    ("oil_px", "f", 4),
    ("num_tanks", "I", 1),
    ("fuel_quantity", "f", 4),
    ("num_wheels", "I", 1),
    ("wow", "I", 3),
    ("gear_pos", "f", 3),
    ("gear_steer", "f", 3),
    ("gear_compression", "f", 3),
    ("cur_time", "I", 1),
    ("warp", "i", 1),
    ("visibility", "f", 1),
    ("elevator", "f", 1),
    ("elevator_trim_tab", "f", 1),
    ("left_flap", "f", 1),
    ("right_flap", "f", 1),
    ("left_aileron", "f", 1),
    ("right_aileron", "f", 1),
    ("rudder", "f", 1),
    ("nose_wheel", "f", 1),
    ("speedbrake", "f", 1),
    ("spoilers", "f", 1),
)

_CTRLS_LAYOUT: tuple[tuple[str, str, int], ...] = (
    ("version", "I", 1),
    ("_pad0", "x", 4),
    ("aileron", "d", 1),
    ("elevator", "d", 1),
    ("rudder", "d", 1),
    ("aileron_trim", "d", 1),
    ("elevator_trim", "d", 1),
    ("rudder_trim", "d", 1),
    ("flaps", "d", 1),
    ("spoilers", "d", 1),
    ("speedbrake", "d", 1),
    ("flaps_power", "I", 1),
    ("flap_motor_ok", "I", 1),
    ("num_engines", "I", 1),
    ("master_bat", "I", 4),
    ("master_alt", "I", 4),
    ("magnetos", "I", 4),
    ("starter_power", "I", 4),
    ("_pad1", "x", 4),
    ("throttle", "d", 4),
    ("mixture", "d", 4),
    ("condition", "d", 4),
    ("fuel_pump_power", "I", 4),
    ("prop_advance", "d", 4),
    ("feed_tank_to", "I", 4),
    ("reverse", "I", 4),
    ("engine_ok", "I", 4),
    ("mag_left_ok", "I", 4),
    ("mag_right_ok", "I", 4),
    ("spark_plugs_ok", "I", 4),
    ("oil_press_status", "I", 4),
    ("fuel_pump_ok", "I", 4),
    ("num_tanks", "I", 1),
    ("fuel_selector", "I", 8),
    ("xfer_pump", "I", 5),
    ("cross_feed", "I", 1),
    ("_pad2", "x", 4),
    ("brake_left", "d", 1),
    ("brake_right", "d", 1),
    ("copilot_brake_left", "d", 1),
    ("copilot_brake_right", "d", 1),
    ("brake_parking", "d", 1),
    ("gear_handle", "I", 1),
    ("master_avionics", "I", 1),
    ("comm_1", "d", 1),
    ("comm_2", "d", 1),
    ("nav_1", "d", 1),
    ("nav_2", "d", 1),
    ("wind_speed_kt", "d", 1),
    ("wind_dir_deg", "d", 1),
    ("turbulence_norm", "d", 1),
    ("temp_c", "d", 1),
    ("press_inhg", "d", 1),
    ("hground", "d", 1),
    ("magvar", "d", 1),
    ("icing", "I", 1),
    ("speedup", "I", 1),
    ("freeze", "I", 1),
    ("reserved", "I", 25),
)


def _format(layout: tuple[tuple[str, str, int], ...]) -> str:
    return ">" + "".join(f"{n}{c}" if n > 1 else c for _, c, n in layout)


FDM_VERSION = 24
"""FGNetFDM version of every released FlightGear (v25 was development-only and withdrawn)."""

FDM_SIZE = 408
"""sizeof(FGNetFDM) for version 24, bytes."""

FDM_FORMAT = _format(_FDM_LAYOUT)
"""struct format of FGNetFDM v24: big-endian, no implicit padding."""

CTRLS_VERSION = 27
"""FGNetCtrls version."""

CTRLS_SIZE = 744
"""sizeof(FGNetCtrls) for version 27 on natural-alignment ABIs (x86-64, ARM64), bytes."""

CTRLS_FORMAT = _format(_CTRLS_LAYOUT)
"""struct format of FGNetCtrls v27, with the three compiler pads written as 4x."""

_FDM_STRUCT = struct.Struct(FDM_FORMAT)
_CTRLS_STRUCT = struct.Struct(CTRLS_FORMAT)

# These checks stay active under ``python -O``, unlike assert. A layout typo must
# stop the import; otherwise FlightGear would get a packet of the wrong size.
if _FDM_STRUCT.size != FDM_SIZE:
    raise RuntimeError(f"FGNetFDM format is {_FDM_STRUCT.size} bytes, expected {FDM_SIZE}")
if _CTRLS_STRUCT.size != CTRLS_SIZE:
    raise RuntimeError(f"FGNetCtrls format is {_CTRLS_STRUCT.size} bytes, expected {CTRLS_SIZE}")

_BYTESWAPPED_FDM_VERSION = int.from_bytes(FDM_VERSION.to_bytes(4, "big"), "little")
_BYTESWAPPED_CTRLS_VERSION = int.from_bytes(CTRLS_VERSION.to_bytes(4, "big"), "little")


def _split(layout: tuple[tuple[str, str, int], ...], values: tuple[Any, ...]) -> dict[str, Any]:
    """Group a flat unpacked tuple into {name: scalar or tuple}; padding is skipped."""
    out: dict[str, Any] = {}
    i = 0
    for name, code, count in layout:
        if code == "x":  # pad bytes produce no value
            continue
        if count == 1:
            out[name] = values[i]
        else:
            out[name] = tuple(values[i:i + count])
        i += count
    return out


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
            raise ValueError(
                f"GeodeticOrigin: lat_deg = {self.lat_deg!r} must lie strictly between -90 and 90 deg"
            )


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


# ---------------------------------------------------------------------------------------
# FGNetFDM encoding
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FDMState:
    """Aircraft state sent to FlightGear. All values are in helidyn units unless noted.

    Attributes
    ----------
    north_ft, east_ft, down_ft : float
        Position of the c.g. relative to the :class:`GeodeticOrigin`, flat-Earth NED, ft.
    phi_rad, theta_rad, psi_rad : float
        Euler angles roll, pitch and yaw (true heading), rad. ``psi`` is wrapped into
        [0, 2 pi) before sending, because FlightGear shows it as a heading.
    alpha_rad, beta_rad : float
        Angle of attack and sideslip, rad.
    phi_dot_rps, theta_dot_rps, psi_dot_rps : float
        Euler-angle rates, rad/s. These are not the body rates p, q, r; JSBSim sends
        Euler rates in these fields too.
    airspeed_kt : float
        True airspeed, kt. It goes in the ``vcas`` (calibrated airspeed) field. The
        difference is ignored, which is fine for display at low altitude.
    v_north_fps, v_east_fps, v_down_fps : float
        Earth-relative velocity in NED axes, ft/s.
    u_fps, v_fps, w_fps : float
        Earth-relative velocity in body axes, ft/s.
    ax_pilot_fps2, ay_pilot_fps2, az_pilot_fps2 : float
        Specific force (what an accelerometer reads) at the pilot station, body axes,
        ft/s^2. In steady level flight ``az`` is about -32.17.
    rotor_rpm : float
        Main-rotor speed, rev/min. It is sent as engine 0's ``rpm[0]``, the only rotor
        field in the packet.
    climb_rate_fps : float or None
        Rate of climb, ft/s. ``None`` sends ``-v_down_fps``.
    agl_ft : float or None
        Height of the c.g. above ground, ft, sent in m. ``None`` sends
        :data:`AGL_UNKNOWN_M`, so FlightGear computes AGL from its own terrain.
    engine_running : bool
        Engine 0 state: True sends 2 (running), False sends 0 (off).
    visibility_m : float
        Visibility, m, in FlightGear's unit. It is a display setting, not a sim
        quantity. The default is 25 km, because zero would mean fog.
    stall_warning : float
        Stall-warning level, 0..1.
    slip_deg : float
        Slip-ball deflection, deg.
    cur_time : int
        Unix time, s, 0..2^32-1. FlightGear ignores it.
    warp : int
        Time offset, s. FlightGear ignores it.
    """

    north_ft: float = 0.0
    east_ft: float = 0.0
    down_ft: float = 0.0
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0
    alpha_rad: float = 0.0
    beta_rad: float = 0.0
    phi_dot_rps: float = 0.0
    theta_dot_rps: float = 0.0
    psi_dot_rps: float = 0.0
    airspeed_kt: float = 0.0
    v_north_fps: float = 0.0
    v_east_fps: float = 0.0
    v_down_fps: float = 0.0
    u_fps: float = 0.0
    v_fps: float = 0.0
    w_fps: float = 0.0
    ax_pilot_fps2: float = 0.0
    ay_pilot_fps2: float = 0.0
    az_pilot_fps2: float = 0.0
    rotor_rpm: float = 0.0
    climb_rate_fps: float | None = None
    agl_ft: float | None = None
    engine_running: bool = True
    visibility_m: float = 25000.0
    stall_warning: float = 0.0
    slip_deg: float = 0.0
    cur_time: int = 0
    warp: int = 0


def encode_fdm(state: FDMState, origin: GeodeticOrigin = DEFAULT_ORIGIN) -> bytes:
    """Encode ``state`` as a 408-byte FGNetFDM v24 packet in network byte order.

    Fields the state does not describe (fuel, gear, surfaces, engines 1-3) are zero.
    ``num_engines`` is 1, ``num_tanks`` and ``num_wheels`` are 0.

    Raises
    ------
    ValueError
        If a field is not finite or does not fit its packet type (float32, uint32,
        int32). The message names the field. Sending such a value would corrupt
        FlightGear's scene silently, so it is refused instead.
    """
    lon, lat, alt_m = ned_to_geodetic(state.north_ft, state.east_ft, state.down_ft, origin)
    climb = -state.v_down_fps if state.climb_rate_fps is None else state.climb_rate_fps
    agl_m = AGL_UNKNOWN_M if state.agl_ft is None else state.agl_ft * FT_TO_M
    values: dict[str, Any] = {
        "version": FDM_VERSION,
        "longitude": lon,
        "latitude": lat,
        "altitude": alt_m,
        "agl": agl_m,
        "phi": state.phi_rad,
        "theta": state.theta_rad,
        "psi": _wrap_heading(state.psi_rad),
        "alpha": state.alpha_rad,
        "beta": state.beta_rad,
        "phidot": state.phi_dot_rps,
        "thetadot": state.theta_dot_rps,
        "psidot": state.psi_dot_rps,
        "vcas": state.airspeed_kt,
        "climb_rate": climb,
        "v_north": state.v_north_fps,
        "v_east": state.v_east_fps,
        "v_down": state.v_down_fps,
        "v_body_u": state.u_fps,
        "v_body_v": state.v_fps,
        "v_body_w": state.w_fps,
        "A_X_pilot": state.ax_pilot_fps2,
        "A_Y_pilot": state.ay_pilot_fps2,
        "A_Z_pilot": state.az_pilot_fps2,
        "stall_warning": state.stall_warning,
        "slip_deg": state.slip_deg,
        "num_engines": 1,
        "eng_state": (2 if state.engine_running else 0, 0, 0, 0),
        "rpm": (state.rotor_rpm, 0.0, 0.0, 0.0),
        "cur_time": state.cur_time,
        "warp": state.warp,
        "visibility": state.visibility_m,
    }
    flat: list[Any] = []
    for name, code, count in _FDM_LAYOUT:
        value = values.get(name, 0 if count == 1 else (0,) * count)
        items = (value,) if count == 1 else tuple(value)
        for item in items:
            flat.append(_checked(name, code, item))
    return _FDM_STRUCT.pack(*flat)


_FLOAT32_MAX = float(np.finfo(np.float32).max)


def _wrap_heading(psi: float) -> float:
    """Wrap a finite heading into [0, 2 pi) rad; leave a non-finite one for _checked to refuse."""
    psi = float(psi)
    if not math.isfinite(psi):
        return psi
    wrapped = psi % (2.0 * math.pi)
    # A tiny negative angle wraps to a value that rounds to 2 pi; send 0 instead.
    return 0.0 if wrapped >= 2.0 * math.pi else wrapped


def _checked(name: str, code: str, value: Any) -> Any:
    """Check one packet value against its struct type and return it ready to pack."""
    if code in "fd":
        try:
            value = float(value)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"encode_fdm: field {name!r} = {value!r} is not a number") from exc
        if not math.isfinite(value):
            raise ValueError(f"encode_fdm: field {name!r} = {value!r} is not finite")
        if code == "f" and abs(value) > _FLOAT32_MAX:
            raise ValueError(f"encode_fdm: field {name!r} = {value!r} does not fit a float32")
        return value
    try:
        ivalue = int(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"encode_fdm: field {name!r} = {value!r} is not an integer") from exc
    lo, hi = (0, 2**32 - 1) if code == "I" else (-(2**31), 2**31 - 1)
    if ivalue != value or not lo <= ivalue <= hi:
        raise ValueError(f"encode_fdm: field {name!r} = {value!r} must be an integer in [{lo}, {hi}]")
    return ivalue


def decode_fdm(data: bytes) -> dict[str, Any]:
    """Decode an FGNetFDM v24 packet, for example one from ``--native-fdm=socket,out,...``.

    Returns
    -------
    dict
        Field name -> value, using the FlightGear names and units (see the module
        tables; lon/lat rad, altitude m, vcas kt, velocities ft/s). Array fields are
        tuples.

    Raises
    ------
    PacketError
        If the size is not 408 bytes or the version is not 24.
    """
    data = bytes(data)
    if len(data) != FDM_SIZE:
        raise PacketError(f"FGNetFDM packet must be {FDM_SIZE} bytes (version 24), got {len(data)}", "size")
    fields = _split(_FDM_LAYOUT, _FDM_STRUCT.unpack(data))
    _check_version("FGNetFDM", fields["version"], FDM_VERSION, _BYTESWAPPED_FDM_VERSION)
    return fields


def _check_version(kind: str, got: int, need: int, swapped: int) -> None:
    if got == need:
        return
    if got == swapped:
        raise PacketError(
            f"{kind} version word reads {got}, which is {need} byte-swapped: "
            "the sender used little-endian instead of network byte order",
            "version",
        )
    raise PacketError(f"{kind} version mismatch: read {got}, need {need}", "version")


# ---------------------------------------------------------------------------------------
# FGNetCtrls decoding
# ---------------------------------------------------------------------------------------

_U4 = tuple[int, int, int, int]
_F4 = tuple[float, float, float, float]


@dataclass(frozen=True)
class FGControls:
    """Decoded FGNetCtrls v27 packet: FlightGear's ``/controls`` tree and a few environment values.

    Attribute names follow FlightGear's ``net_ctrls.hxx``. Array fields are tuples with
    one entry per engine (4), tank selector (8) or transfer pump (5). "norm" means
    normalised, dimensionless. Integer switches are 0/1 unless noted.
    """

    version: int  #: packet version, always 27 after validation
    aileron: float  #: /controls/flight/aileron, norm -1..1
    elevator: float  #: /controls/flight/elevator, norm -1..1
    rudder: float  #: /controls/flight/rudder, norm -1..1
    aileron_trim: float  #: norm -1..1
    elevator_trim: float  #: norm -1..1
    rudder_trim: float  #: norm -1..1
    flaps: float  #: norm 0..1
    spoilers: float  #: norm
    speedbrake: float  #: norm
    flaps_power: int  #: flaps motor powered
    flap_motor_ok: int  #: flaps motor serviceable
    num_engines: int  #: number of valid engine entries
    master_bat: _U4  #: battery master, per engine
    master_alt: _U4  #: alternator master, per engine
    magnetos: _U4  #: magneto switch position, per engine
    starter_power: _U4  #: starter engaged, per engine
    throttle: _F4  #: /controls/engines/engine[i]/throttle, norm 0..1 (often the collective)
    mixture: _F4  #: norm 0..1
    condition: _F4  #: norm 0..1
    fuel_pump_power: _U4  #: fuel pump powered
    prop_advance: _F4  #: propeller lever, norm 0..1
    feed_tank_to: _U4  #: tank feeding each engine
    reverse: _U4  #: thrust reverser engaged
    engine_ok: _U4  #: engine serviceable
    mag_left_ok: _U4  #: left magneto serviceable
    mag_right_ok: _U4  #: right magneto serviceable
    spark_plugs_ok: _U4  #: spark plugs serviceable
    oil_press_status: _U4  #: oil pressure status 0 = normal, 1 = low, 2 = full fail
    fuel_pump_ok: _U4  #: fuel pump serviceable
    num_tanks: int  #: number of valid tank entries
    fuel_selector: tuple[int, ...]  #: fuel selector on/off, 8 tanks
    xfer_pump: tuple[int, ...]  #: transfer pump state, 5 pumps
    cross_feed: int  #: cross-feed valve open
    brake_left: float  #: norm 0..1
    brake_right: float  #: norm 0..1
    copilot_brake_left: float  #: norm 0..1
    copilot_brake_right: float  #: norm 0..1
    brake_parking: float  #: norm 0..1
    gear_handle: int  #: gear handle, 1 = down
    master_avionics: int  #: avionics master switch
    comm_1: float  #: COM1 frequency, MHz
    comm_2: float  #: COM2 frequency, MHz
    nav_1: float  #: NAV1 frequency, MHz
    nav_2: float  #: NAV2 frequency, MHz
    wind_speed_kt: float  #: wind speed, kt
    wind_dir_deg: float  #: wind direction (from), deg
    turbulence_norm: float  #: turbulence magnitude, norm 0..1
    temp_c: float  #: outside air temperature, deg C
    press_inhg: float  #: sea-level pressure, inHg
    hground: float  #: ground elevation under the aircraft, m
    magvar: float  #: local magnetic variation, deg
    icing: int  #: icing status
    speedup: int  #: sim speed-up factor, 1 = real time
    freeze: int  #: freeze bits: 0x01 master, 0x02 position, 0x04 fuel
    reserved: tuple[int, ...]  #: 25 reserved words

    @property
    def hground_ft(self) -> float:
        """Ground elevation under the aircraft in helidyn units, ft."""
        return self.hground / FT_TO_M

    @property
    def freeze_master(self) -> bool:
        """True when FlightGear's master freeze (pause) bit 0x01 is set."""
        return bool(self.freeze & 0x01)


_CTRLS_NAMES = tuple(name for name, code, _ in _CTRLS_LAYOUT if code != "x")
if tuple(f.name for f in dataclasses.fields(FGControls)) != _CTRLS_NAMES:
    raise RuntimeError("FGControls fields are out of step with the FGNetCtrls layout table")

_CTRLS_MUST_BE_FINITE = ("aileron", "elevator", "rudder", "throttle")


def decode_ctrls(data: bytes) -> FGControls:
    """Decode and validate a FGNetCtrls v27 packet (744 bytes, network byte order).

    Raises
    ------
    PacketError
        If the size is not 744 bytes, the version word is not 27 (with a hint when
        the byte order is swapped), or aileron, elevator, rudder or a throttle is
        NaN or infinite. The caller counts such packets and goes on.
    """
    try:
        data = bytes(data)
    except TypeError as exc:
        raise PacketError(f"FGNetCtrls packet must be bytes, got {type(data).__name__}", "size") from exc
    if len(data) != CTRLS_SIZE:
        hint = " (that is the size of an FGNetFDM v24 packet: ports mixed up?)" if len(data) == FDM_SIZE else ""
        raise PacketError(
            f"FGNetCtrls packet must be {CTRLS_SIZE} bytes (version 27), got {len(data)}{hint}", "size"
        )
    fields = _split(_CTRLS_LAYOUT, _CTRLS_STRUCT.unpack(data))
    _check_version("FGNetCtrls", fields["version"], CTRLS_VERSION, _BYTESWAPPED_CTRLS_VERSION)
    for name in _CTRLS_MUST_BE_FINITE:
        value = fields[name]
        items = value if isinstance(value, tuple) else (value,)
        if not all(math.isfinite(v) for v in items):
            raise PacketError(f"FGNetCtrls field {name!r} = {value!r} is not finite", "value")
    return FGControls(**fields)


# ---------------------------------------------------------------------------------------
# UDP transport
# ---------------------------------------------------------------------------------------


def _resolve(host: str, port: int) -> tuple[int, tuple[Any, ...]]:
    """Resolve host/port once, so configuration errors surface at construction."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port = {port!r} must be an integer in 0..65535")
    try:
        info = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    except socket.gaierror as exc:
        raise ValueError(f"cannot resolve host {host!r}: {exc}") from exc
    family, _, _, _, address = info[0]
    return family, address


class FlightGearSender:
    """Send FGNetFDM packets to FlightGear over UDP.

    Parameters
    ----------
    host : str
        Address of the machine running FlightGear.
    port : int
        UDP port of FlightGear's ``--native-fdm=socket,in,...`` (default 5550).
    origin : GeodeticOrigin
        Origin of the local NED frame used in :class:`FDMState`.

    Notes
    -----
    The socket does not block. :meth:`send` never stalls the simulation loop, and a
    packet the OS cannot queue is dropped and counted. A missing FlightGear also costs
    nothing, since UDP is connectionless. A bad host name raises ``ValueError`` at
    construction.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_FDM_PORT,
                 origin: GeodeticOrigin = DEFAULT_ORIGIN) -> None:
        if not isinstance(origin, GeodeticOrigin):
            raise ValueError(f"origin must be a GeodeticOrigin, got {type(origin).__name__}")
        family, self._address = _resolve(host, port)
        self.origin = origin
        self.n_sent = 0  #: packets handed to the OS
        self.n_errors = 0  #: packets the OS refused (buffer full, network down, ...)
        self.last_error: str | None = None  #: text of the latest send error
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        self._sock.setblocking(False)

    @property
    def address(self) -> tuple[Any, ...]:
        """Resolved destination address (host, port)."""
        return self._address

    def send(self, state: FDMState) -> bool:
        """Encode ``state`` and send it; return True if the OS accepted the datagram.

        Raises ``ValueError`` (from :func:`encode_fdm`) for a state that cannot be
        encoded; transport errors are counted in :attr:`n_errors` instead.
        """
        packet = encode_fdm(state, self.origin)
        try:
            self._sock.sendto(packet, self._address)
        except OSError as exc:  # includes BlockingIOError and ConnectionRefusedError
            self.n_errors += 1
            self.last_error = str(exc)
            return False
        self.n_sent += 1
        return True

    def close(self) -> None:
        """Close the socket. Calling it again is harmless."""
        self._sock.close()

    def __enter__(self) -> FlightGearSender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _DrainingReceiver:
    """Non-blocking UDP receiver that drains its socket on each poll and keeps the newest valid packet.

    Subclasses implement ``_decode(data) -> (value, error_kind, message)``: ``value``
    is None for a rejected packet.
    """

    def __init__(self, host: str, port: int, max_per_poll: int) -> None:
        if isinstance(max_per_poll, bool) or not isinstance(max_per_poll, int) or max_per_poll < 1:
            raise ValueError(f"max_per_poll = {max_per_poll!r} must be an integer >= 1")
        family, address = _resolve(host, port)
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            self._sock.bind(address)
        except OSError as exc:
            self._sock.close()
            raise OSError(exc.errno, f"cannot bind UDP {host}:{port}: {exc.strerror}") from exc
        self._sock.setblocking(False)
        self._max_per_poll = max_per_poll
        self.latest: Any = None  #: newest valid packet ever received, or None
        self.n_valid = 0  #: valid packets received
        self.n_malformed = 0  #: packets rejected
        self.errors: collections.Counter[str] = collections.Counter()  #: rejected packets by kind
        self.last_error: str | None = None  #: message of the latest rejected packet

    @property
    def port(self) -> int:
        """Local UDP port actually bound (useful with ``port=0``)."""
        return self._sock.getsockname()[1]

    def poll(self) -> Any:
        """Read every queued datagram without blocking.

        Returns the newest valid packet received during this call, or None. Rejected
        packets are counted and skipped, so this method does not raise for any packet
        content. At most ``max_per_poll`` datagrams are read per call, so a flood
        cannot stall the simulation loop; the rest wait for the next call.
        """
        newest = None
        for _ in range(self._max_per_poll):
            try:
                data = self._sock.recv(_RECV_BUFFER)
            except BlockingIOError:
                break
            except ConnectionResetError:
                # Windows reports an earlier ICMP "port unreachable" this way; not our packet.
                continue
            value, kind, message = self._decode(data)
            if value is None:
                self.n_malformed += 1
                self.errors[kind] += 1
                self.last_error = message
            else:
                self.n_valid += 1
                newest = value
        if newest is not None:
            self.latest = newest
        return newest

    def _decode(self, data: bytes) -> tuple[Any, str, str]:  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        """Close the socket. Calling it again is harmless."""
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ControlsReceiver(_DrainingReceiver):
    """Receive FlightGear's FGNetCtrls packets (``--native-ctrls=socket,out,...``) without blocking.

    Parameters
    ----------
    host : str
        Local address to bind. ``'127.0.0.1'`` accepts packets from this machine only;
        use ``'0.0.0.0'`` when FlightGear runs elsewhere.
    port : int
        Local UDP port (default 5551; 0 picks a free port, see :attr:`port`).
    max_per_poll : int
        Most datagrams read by one :meth:`poll`.

    :meth:`poll` returns the newest valid :class:`FGControls` that arrived since the
    last call, or None. :attr:`latest` keeps the newest ever. Packets with a wrong size,
    a wrong version or non-finite controls are counted in :attr:`n_malformed`, by kind in
    :attr:`errors` ("size", "version", "value").
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_CTRLS_PORT,
                 max_per_poll: int = 1000) -> None:
        super().__init__(host, port, max_per_poll)

    def _decode(self, data: bytes) -> tuple[FGControls | None, str, str]:
        try:
            return decode_ctrls(data), "", ""
        except PacketError as exc:
            return None, exc.kind, str(exc)


# ---------------------------------------------------------------------------------------
# JSON control protocol
# ---------------------------------------------------------------------------------------

CONTROL_NAMES = ("lon", "col", "lat", "ped")
"""Cockpit controls in model order: longitudinal cyclic, collective, lateral cyclic, pedals."""

JSON_ERROR_KINDS = (
    "too_large",      # datagram longer than MAX_JSON_BYTES
    "bad_encoding",   # not UTF-8
    "bad_json",       # not parseable JSON (or nested too deeply)
    "duplicate_key",  # a key appears twice
    "not_object",     # top level is not a JSON object
    "unknown_key",    # a key other than lon, col, lat, ped, throttle
    "missing_key",    # one of lon, col, lat, ped is absent
    "non_numeric",    # a value is a string, bool, null, array or object
    "non_finite",     # NaN, Infinity or a number too large for a double
)
"""Kinds under which :class:`PilotJsonReceiver` counts rejected packets."""

_ALLOWED_JSON_KEYS = frozenset(CONTROL_NAMES) | {"throttle"}


@dataclass(frozen=True)
class TravelLimits:
    """Cockpit control travel, as (minimum, maximum) displacement in inches for each control.

    The caller supplies these (they are aircraft configuration data). Each pair must be
    finite with minimum < maximum.
    """

    lon: tuple[float, float]  #: longitudinal cyclic travel (aft positive), in
    col: tuple[float, float]  #: collective travel (up positive), in
    lat: tuple[float, float]  #: lateral cyclic travel (right positive), in
    ped: tuple[float, float]  #: pedal travel (right pedal forward positive), in

    def __post_init__(self) -> None:
        for name in CONTROL_NAMES:
            pair = getattr(self, name)
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"TravelLimits: {name} = {pair!r} must be a pair (min_in, max_in)") from exc
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(
                    f"TravelLimits: {name} = {pair!r} must be finite with min < max (inches)"
                )
            object.__setattr__(self, name, (lo, hi))

    @classmethod
    def from_mapping(cls, limits: Mapping[str, tuple[float, float]]) -> TravelLimits:
        """Build from ``{'lon': (lo, hi), 'col': ..., 'lat': ..., 'ped': ...}`` (inches)."""
        keys = set(limits)
        if keys != set(CONTROL_NAMES):
            raise ValueError(
                f"TravelLimits: keys must be exactly {list(CONTROL_NAMES)}, got {sorted(keys)}"
            )
        return cls(**{k: tuple(limits[k]) for k in CONTROL_NAMES})


@dataclass(frozen=True)
class PilotCommand:
    """One decoded JSON control packet, with values clamped to the travel limits.

    Attributes
    ----------
    lon, col, lat, ped : float
        Longitudinal cyclic, collective, lateral cyclic and pedal displacement, in.
    throttle : float or None
        Engine throttle 0..1, or None when the packet did not carry one.
    clamped : tuple of str
        Names of the values that were outside their limits and have been clamped.
    """

    lon: float
    col: float
    lat: float
    ped: float
    throttle: float | None = None
    clamped: tuple[str, ...] = ()

    def as_array(self) -> np.ndarray:
        """Controls as a float array ``[lon, col, lat, ped]``, in."""
        return np.array([self.lon, self.col, self.lat, self.ped], dtype=float)


class JsonDecodeResult(NamedTuple):
    """Outcome of :func:`decode_pilot_json`: either ``command`` or ``error_kind``/``message``."""

    command: PilotCommand | None  #: the decoded command, None if rejected
    error_kind: str | None  #: one of :data:`JSON_ERROR_KINDS`, None if accepted
    message: str | None  #: human-readable reason, None if accepted


class _Reject(Exception):
    """Internal: raised from the JSON hooks to abort parsing with a kind."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def _no_constants(name: str) -> Any:
    raise _Reject("non_finite", f"JSON constant {name} is not allowed")


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Reject("duplicate_key", f"key {key!r} appears more than once")
        out[key] = value
    return out


def _number(key: str, value: Any) -> float:
    # bool is an int subclass in Python; "true" is not a displacement, so reject it.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Reject("non_numeric", f"{key!r} must be a number, got {json.dumps(value)[:40]}")
    try:
        number = float(value)
    except OverflowError:  # an integer literal beyond the double range
        raise _Reject("non_finite", f"{key!r} is too large") from None
    if not math.isfinite(number):
        raise _Reject("non_finite", f"{key!r} = {number!r} is not finite")
    return number


def decode_pilot_json(data: bytes | bytearray | memoryview | str, limits: TravelLimits) -> JsonDecodeResult:
    """Decode one datagram of the JSON control protocol (see the module docstring).

    Parameters
    ----------
    data : bytes or str
        The datagram payload.
    limits : TravelLimits
        Travel limits, in. Values outside are clamped.

    Returns
    -------
    JsonDecodeResult
        ``command`` set and ``error_kind`` None for an accepted packet; otherwise
        ``command`` is None and ``error_kind`` is one of :data:`JSON_ERROR_KINDS`.
        This function does not raise for any packet content.
    """
    try:
        if isinstance(data, str):
            text = data
            size = len(text.encode("utf-8", errors="surrogatepass"))
        else:
            raw = bytes(data)
            size = len(raw)
            if size > MAX_JSON_BYTES:
                raise _Reject("too_large", f"packet is {size} bytes, limit {MAX_JSON_BYTES}")
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _Reject("bad_encoding", f"packet is not UTF-8: {exc.reason}") from None
        if size > MAX_JSON_BYTES:
            raise _Reject("too_large", f"packet is {size} bytes, limit {MAX_JSON_BYTES}")
        try:
            obj = json.loads(text, parse_constant=_no_constants, object_pairs_hook=_no_duplicates)
        except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
            raise _Reject("bad_json", f"not valid JSON: {exc}") from None
        if not isinstance(obj, dict):
            raise _Reject("not_object", f"top level must be a JSON object, got {type(obj).__name__}")
        unknown = sorted(set(obj) - _ALLOWED_JSON_KEYS)
        if unknown:
            raise _Reject("unknown_key", f"unknown key(s) {unknown}; allowed {sorted(_ALLOWED_JSON_KEYS)}")
        missing = [k for k in CONTROL_NAMES if k not in obj]
        if missing:
            raise _Reject("missing_key", f"missing key(s) {missing}; all of {list(CONTROL_NAMES)} are required")
        values: dict[str, float] = {}
        clamped: list[str] = []
        for key in CONTROL_NAMES:
            lo, hi = getattr(limits, key)
            raw_value = _number(key, obj[key])
            value = min(max(raw_value, lo), hi)
            if value != raw_value:
                clamped.append(key)
            values[key] = value
        throttle = None
        if "throttle" in obj:
            raw_value = _number("throttle", obj["throttle"])
            throttle = min(max(raw_value, 0.0), 1.0)
            if throttle != raw_value:
                clamped.append("throttle")
        return JsonDecodeResult(PilotCommand(**values, throttle=throttle, clamped=tuple(clamped)), None, None)
    except _Reject as exc:
        return JsonDecodeResult(None, exc.kind, str(exc))


def encode_pilot_json(lon: float, col: float, lat: float, ped: float,
                      throttle: float | None = None) -> bytes:
    """Build a JSON control packet (inches; optional throttle 0..1) as UTF-8 bytes.

    Raises
    ------
    ValueError
        If a value is not a finite number. A receiver would reject that packet, so
        the sender is told at once.
    """
    obj: dict[str, float] = {}
    for key, value in (("lon", lon), ("col", col), ("lat", lat), ("ped", ped), ("throttle", throttle)):
        if key == "throttle" and value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                or not math.isfinite(value):
            raise ValueError(f"encode_pilot_json: {key} = {value!r} must be a finite number")
        obj[key] = float(value)
    return json.dumps(obj, allow_nan=False).encode("utf-8")


class PilotJsonReceiver(_DrainingReceiver):
    """Receive JSON control packets over UDP without blocking (see the module docstring).

    Parameters
    ----------
    limits : TravelLimits or mapping
        Travel limits in inches. A mapping ``{'lon': (lo, hi), ...}`` is converted with
        :meth:`TravelLimits.from_mapping`. Invalid limits raise ValueError here, once.
    host : str
        Local address to bind (default loopback only).
    port : int
        Local UDP port (default 5560; 0 picks a free port, see :attr:`port`).
    max_per_poll : int
        Most datagrams read by one :meth:`poll`.

    :meth:`poll` returns the newest accepted :class:`PilotCommand` since the last call,
    or None. Rejected packets are counted in :attr:`n_malformed`, and by kind in
    :attr:`errors`. :attr:`n_clamped` counts accepted packets in which some value was
    clamped.
    """

    def __init__(self, limits: TravelLimits | Mapping[str, tuple[float, float]],
                 host: str = "127.0.0.1", port: int = DEFAULT_JSON_PORT,
                 max_per_poll: int = 1000) -> None:
        self.limits = limits if isinstance(limits, TravelLimits) else TravelLimits.from_mapping(limits)
        super().__init__(host, port, max_per_poll)
        self.n_clamped = 0

    def _decode(self, data: bytes) -> tuple[PilotCommand | None, str, str]:
        command, kind, message = decode_pilot_json(data, self.limits)
        if command is None:
            return None, kind or "", message or ""
        if command.clamped:
            self.n_clamped += 1
        return command, "", ""
