"""FlightGear's native controls packet: ``FGNetCtrls`` version 27, 744 bytes, network byte order.

:func:`decode_ctrls` validates a packet and returns it as an :class:`FGControls`.

FGNetCtrls has **no collective field**. FlightGear helicopters bind the collective axis to
an aircraft-specific property, often ``/controls/engines/engine[0]/throttle``. That value
arrives here as ``throttle[0]``. A common mapping is aileron -> lateral cyclic,
elevator -> longitudinal cyclic, rudder -> pedals and ``throttle[0]`` -> collective. The
sign and travel scaling depend on the joystick set-up, so this module leaves that mapping
to the caller.
"""

from __future__ import annotations

import dataclasses
import math
import struct
from dataclasses import dataclass

from helidyn.io.flightgear.net_fdm import FDM_SIZE, PacketError, _check_version, _format, _split
from helidyn.units import M_PER_FT as FT_TO_M  # one conversion table: helidyn.units

__all__ = [
    "CTRLS_VERSION",
    "CTRLS_SIZE",
    "CTRLS_FORMAT",
    "FGControls",
    "decode_ctrls",
]

# ---------------------------------------------------------------------------------------
# Binary layout
# ---------------------------------------------------------------------------------------
# The layout table follows the convention of helidyn.io.flightgear.net_fdm: (name, struct
# code, count), big-endian, with the compiler padding written as 'x' entries.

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


CTRLS_VERSION = 27
"""FGNetCtrls version."""

CTRLS_SIZE = 744
"""sizeof(FGNetCtrls) for version 27 on natural-alignment ABIs (x86-64, ARM64), bytes."""

CTRLS_FORMAT = _format(_CTRLS_LAYOUT)
"""struct format of FGNetCtrls v27, with the three compiler pads written as 4x."""

_CTRLS_STRUCT = struct.Struct(CTRLS_FORMAT)

# These checks stay active under ``python -O``, unlike assert. A layout typo must
# stop the import; otherwise FlightGear would get a packet of the wrong size.
if _CTRLS_STRUCT.size != CTRLS_SIZE:
    raise RuntimeError(f"FGNetCtrls format is {_CTRLS_STRUCT.size} bytes, expected {CTRLS_SIZE}")

_BYTESWAPPED_CTRLS_VERSION = int.from_bytes(CTRLS_VERSION.to_bytes(4, "big"), "little")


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
        raise PacketError(f"FGNetCtrls packet must be {CTRLS_SIZE} bytes (version 27), got {len(data)}{hint}", "size")
    fields = _split(_CTRLS_LAYOUT, _CTRLS_STRUCT.unpack(data))
    _check_version("FGNetCtrls", fields["version"], CTRLS_VERSION, _BYTESWAPPED_CTRLS_VERSION)
    for name in _CTRLS_MUST_BE_FINITE:
        value = fields[name]
        items = value if isinstance(value, tuple) else (value,)
        if not all(math.isfinite(v) for v in items):
            raise PacketError(f"FGNetCtrls field {name!r} = {value!r} is not finite", "value")
    return FGControls(**fields)
