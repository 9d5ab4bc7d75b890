"""Pilot-input sources for the real-time loop: joystick/HOTAS, keyboard and network.

Every source is a callable ``source(t=None, x=None) -> ndarray`` that returns the full
control vector ``[lon, col, lat, ped, throttle]`` of :mod:`helidyn.model.state`: cockpit
displacements in inches in the internal convention of :mod:`helidyn.model.controls`
(aft stick, collective up, right stick and right pedal positive; collective 0 = full
down) and the engine throttle switch (1 = flight, 0 = off).  The vector is *always*
complete, finite and within the travel of :func:`helidyn.model.controls.travel_ranges`
(throttle within [0, 1]): malformed input is ignored, counted in ``n_malformed`` and the
previous value is held.  ``t`` is the simulation time (s) the loop passes; the keyboard
uses it for its rate limits, the others ignore it.

Sources
-------
:class:`JoystickPilot`
    A joystick or HOTAS through pygame (SDL2), configured by a TOML mapping file
    (:func:`load_joystick_mapping`): axis -> control, inversion, dead zone, expo, scale
    to the control's travel, a cyclic trim button and a throttle toggle button.  Without
    a mapping, the built-in one for the device plugged in (:mod:`~helidyn.realtime.pilots.builtin`:
    a generic 4-axis stick, an Xbox-style gamepad, the Logitech Extreme 3D Pro and the
    Thrustmaster T.16000M and T.Flight HOTAS).
:class:`KeyboardPilot`
    Keyboard fallback through pygame key events: arrow keys cyclic, W/S collective,
    A/D pedals, with rate-limited motion and spring centring of cyclic and pedals.
:class:`FlightGearPilot`
    FlightGear's ``--native-ctrls`` packets (:class:`helidyn.io.flightgear.udp.ControlsReceiver`).
:class:`JsonPilot`
    The JSON control protocol (:class:`helidyn.io.pilot_json.PilotJsonReceiver`).

pygame is imported lazily, only by the two pygame sources, so the network sources and
the rest of helidyn work without it.  Install it with ``pip install 'helidyn[pilot]'``.

Modules: :mod:`~helidyn.realtime.pilots.base` (the control vector, its travel and
:class:`PilotSource`), :mod:`~helidyn.realtime.pilots.shaping` (axis shaping),
:mod:`~helidyn.realtime.pilots.joystick_mapping` (the TOML mapping file),
:mod:`~helidyn.realtime.pilots.builtin` (the mappings shipped, and the choice of one),
:mod:`~helidyn.realtime.pilots.joystick`, :mod:`~helidyn.realtime.pilots.keyboard` and
:mod:`~helidyn.realtime.pilots.network` (the sources).  The pygame event queue is
described in :mod:`helidyn.realtime.pilots.base`.
"""

from __future__ import annotations

from helidyn.realtime.pilots.base import (
    CENTRED_CONTROLS,
    CONTROL_NAMES,
    LEVER_CONTROLS,
    PilotDeviceError,
    PilotSource,
    control_travel,
)
from helidyn.realtime.pilots.builtin import BUILTIN_MAPPINGS, builtin_mapping, mapping_for_device, resolve_mapping
from helidyn.realtime.pilots.joystick import GamepadDevice, JoystickPilot
from helidyn.realtime.pilots.joystick_mapping import AxisMapping, JoystickMapping, MappingError, load_joystick_mapping
from helidyn.realtime.pilots.keyboard import KeyboardPilot
from helidyn.realtime.pilots.network import FlightGearPilot, JsonPilot
from helidyn.realtime.pilots.shaping import lever_axis, shape_axis

__all__ = [
    "CONTROL_NAMES",
    "CENTRED_CONTROLS",
    "LEVER_CONTROLS",
    "control_travel",
    "shape_axis",
    "lever_axis",
    "MappingError",
    "AxisMapping",
    "JoystickMapping",
    "load_joystick_mapping",
    "BUILTIN_MAPPINGS",
    "builtin_mapping",
    "resolve_mapping",
    "mapping_for_device",
    "PilotSource",
    "PilotDeviceError",
    "JoystickPilot",
    "GamepadDevice",
    "KeyboardPilot",
    "FlightGearPilot",
    "JsonPilot",
]
