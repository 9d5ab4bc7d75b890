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
    to the control's travel, a cyclic trim button and a throttle toggle button.
:class:`KeyboardPilot`
    Keyboard fallback through pygame key events: arrow keys cyclic, W/S collective,
    A/D pedals, with rate-limited motion and spring centring of cyclic and pedals.
:class:`FlightGearPilot`
    FlightGear's ``--native-ctrls`` packets (:class:`helidyn.io.flightgear.ControlsReceiver`).
:class:`JsonPilot`
    The JSON control protocol (:class:`helidyn.io.flightgear.PilotJsonReceiver`).

pygame is imported lazily, only by the two pygame sources, so the network sources and
the rest of helidyn work without it.  Install it with ``pip install pygame``.

pygame event queue
------------------
The pygame sources take their events with ``pygame.event.get(<their types>)`` unless
given an ``event_source`` callable.  That leaves other event types in the queue; an
application that opens a pygame window must drain its own window events as usual, or
drain the whole queue once per frame itself and pass each source its events through
``event_source``.  Before initialising pygame this module sets
``SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS=1`` (unless already set): the simulation window is
usually FlightGear's, and without that hint SDL stops reporting the joystick as soon as
no pygame window has the focus.
"""
from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from helidyn.model import state as S
from helidyn.model.controls import travel_ranges
from helidyn.io.flightgear import DEFAULT_CTRLS_PORT, DEFAULT_JSON_PORT, ControlsReceiver, FGControls, PilotJsonReceiver, TravelLimits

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
    "PilotSource",
    "JoystickPilot",
    "KeyboardPilot",
    "FlightGearPilot",
    "JsonPilot",
]

CONTROL_NAMES = S.CONTROL_NAMES
"""``("lon", "col", "lat", "ped", "throttle")``, the order of the control vector."""

CENTRED_CONTROLS = ("lon", "lat", "ped")
"""Controls with a spring centre (cyclic and pedals): an axis maps -1..1 around a centre."""

LEVER_CONTROLS = ("col", "throttle")
"""Controls that stay where they are put: an axis maps -1..1 onto the whole travel."""

_IDX = {n: i for i, n in enumerate(CONTROL_NAMES)}


# ---------------------------------------------------------------------------------------
# Travel
# ---------------------------------------------------------------------------------------

def control_travel(aircraft: Any = None) -> np.ndarray:
    """Travel of the five controls as a (5, 2) array of (low, high).

    Rows follow :data:`CONTROL_NAMES`: lon, col, lat, ped in inches from
    :func:`helidyn.model.controls.travel_ranges`, throttle (0, 1).  ``aircraft`` is an
    :class:`~helidyn.config.loader.Aircraft`, a
    :class:`~helidyn.model.helicopter.Helicopter` (its aircraft is used), a (5, 2) array
    (checked and returned) or None for the built-in AH-1G.
    """
    if aircraft is not None and not hasattr(aircraft, "controls") and not hasattr(aircraft, "aircraft"):
        tr = np.array(aircraft, dtype=float)
        if tr.shape != (S.NU, 2) or not np.all(np.isfinite(tr)) or np.any(tr[:, 0] >= tr[:, 1]):
            raise ValueError(f"travel must be a finite (5, 2) array of (low, high) with low < high, got {tr!r}")
        return tr
    if aircraft is None:
        from helidyn.config.loader import load_aircraft
        aircraft = load_aircraft()
    elif hasattr(aircraft, "aircraft"):  # a Helicopter
        aircraft = aircraft.aircraft
    (lon, col, lat, ped) = travel_ranges(aircraft)
    return np.array([lon, col, lat, ped, (0.0, 1.0)], dtype=float)


def _travel_limits(travel: np.ndarray) -> TravelLimits:
    return TravelLimits(lon=tuple(travel[_IDX["lon"]]), col=tuple(travel[_IDX["col"]]),
                        lat=tuple(travel[_IDX["lat"]]), ped=tuple(travel[_IDX["ped"]]))


def _from_normalised(n: float, lo: float, hi: float) -> float:
    """Map -1..1 linearly onto lo..hi (a symmetric travel gives n times the half travel)."""
    return lo + 0.5 * (n + 1.0) * (hi - lo)


# ---------------------------------------------------------------------------------------
# Axis shaping
# ---------------------------------------------------------------------------------------

def shape_axis(value: float, *, invert: bool = False, dead_zone: float = 0.0, expo: float = 0.0) -> float:
    """Shape a centred axis reading (-1..1) into a stick command (-1..1).

    Steps, in order:

    1. clamp to [-1, 1] (SDL reports -32768 / 32767 = -1.00003 at one end);
    2. invert the sign if asked;
    3. dead zone: ``|v| <= dead_zone`` gives 0, and the rest is rescaled so that full
       deflection still gives 1 (no jump at the edge of the dead zone);
    4. expo: ``(1 - expo) v + expo v**3``, which flattens the response near centre
       for fine control (expo 0 = linear, 1 = pure cubic) and keeps full deflection at 1.
    """
    v = min(max(float(value), -1.0), 1.0)
    if invert:
        v = -v
    a = abs(v)
    if a <= dead_zone:
        return 0.0
    a = (a - dead_zone) / (1.0 - dead_zone)
    a = (1.0 - expo) * a + expo * a * a * a
    return math.copysign(min(a, 1.0), v)


def lever_axis(value: float, *, invert: bool = False, dead_zone: float = 0.0) -> float:
    """Map a lever axis reading (-1..1) to a position 0..1 (0 = reading -1 after inversion).

    ``dead_zone`` is a band at *each end*: within it the lever reads exactly 0 or 1,
    so full down and full up are reached reliably despite sensor noise.
    """
    v = min(max(float(value), -1.0), 1.0)
    if invert:
        v = -v
    s = 0.5 * (v + 1.0)
    if dead_zone > 0.0:
        s = (s - dead_zone) / (1.0 - 2.0 * dead_zone)
    return min(max(s, 0.0), 1.0)


# ---------------------------------------------------------------------------------------
# Joystick mapping file
# ---------------------------------------------------------------------------------------

class MappingError(ValueError):
    """A problem in a joystick mapping, naming the file, the key and what is allowed."""

    def __init__(self, source: str, key: str, message: str) -> None:
        self.source, self.key = source, key
        super().__init__(f"{source}: {key}: {message}")


@dataclass(frozen=True)
class AxisMapping:
    """One joystick axis driving one control.

    ``axis`` pygame axis index; ``invert`` flips the sign; ``dead_zone`` in [0, 1)
    (centred axes: around centre; levers: at each end, below 0.5); ``expo`` in [0, 1]
    and ``scale`` in (0, 1] (fraction of the travel reached at full deflection) for
    centred axes only.
    """

    control: str
    axis: int
    invert: bool = False
    dead_zone: float = 0.0
    expo: float = 0.0
    scale: float = 1.0


@dataclass(frozen=True)
class JoystickMapping:
    """A parsed joystick mapping (see :func:`load_joystick_mapping` for the file format)."""

    axes: dict[str, AxisMapping]
    device_index: int | None = 0
    device_name: str | None = None
    cyclic_trim_button: int | None = None
    trim_reset_button: int | None = None
    throttle_toggle_button: int | None = None
    trim_recentre: float = 0.1
    source: str = "<dict>"

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<dict>") -> JoystickMapping:
        """Validate a mapping given as nested dicts (the parsed TOML); raise :class:`MappingError`."""
        return _parse_mapping(data, source)


_AXIS_KEYS = {"axis", "invert", "dead_zone", "expo", "scale"}
_BUTTON_KEYS = {"cyclic_trim": "cyclic_trim_button", "trim_reset": "trim_reset_button",
                "throttle_toggle": "throttle_toggle_button"}


def _index(source: str, key: str, value: Any) -> int:
    # bool is an int in Python, but "axis = true" is certainly a mistake.
    if isinstance(value, bool) or not isinstance(value, int):
        raise MappingError(source, key, f"{value!r} is not an integer (pygame indices count from 0)")
    if value < 0:
        raise MappingError(source, key, f"{value!r} must be >= 0")
    return value


def _real(source: str, key: str, value: Any, lo: float, hi: float, lo_open: bool, hi_open: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MappingError(source, key, f"{value!r} is not a finite number")
    v = float(value)
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    if not (ok_lo and ok_hi):
        interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        raise MappingError(source, key, f"{value!r} is outside {interval}")
    return v


def _table(source: str, key: str, value: Any) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise MappingError(source, key, f"must be a table, got {value!r}")
    return value


def _parse_mapping(data: Mapping[str, Any], source: str) -> JoystickMapping:
    data = _table(source, "(top level)", data)
    unknown = set(data) - {"device", "axes", "buttons", "trim"}
    if unknown:
        raise MappingError(source, ", ".join(sorted(unknown)),
                           "unknown section; sections are [device], [axes.<control>], [buttons], [trim]")
    device = _table(source, "[device]", data.get("device", {}))
    bad = set(device) - {"index", "name"}
    if bad:
        raise MappingError(source, f"device.{sorted(bad)[0]}", "unknown key; keys are index, name")
    name = device.get("name")
    if name is not None and (not isinstance(name, str) or not name):
        raise MappingError(source, "device.name", f"{name!r} must be a non-empty string")
    index = _index(source, "device.index", device["index"]) if "index" in device else (None if name else 0)

    axes_in = _table(source, "[axes]", data.get("axes", {}))
    axes: dict[str, AxisMapping] = {}
    used: dict[int, str] = {}
    for control, spec in axes_in.items():
        where = f"axes.{control}"
        if control not in _IDX:
            raise MappingError(source, where, f"unknown control {control!r}; controls are "
                               f"{', '.join(CONTROL_NAMES)}")
        spec = _table(source, where, spec)
        bad = set(spec) - _AXIS_KEYS
        if bad:
            raise MappingError(source, f"{where}.{sorted(bad)[0]}",
                               f"unknown key; keys are {', '.join(sorted(_AXIS_KEYS))}")
        if "axis" not in spec:
            raise MappingError(source, f"{where}.axis", "missing; give the pygame axis index")
        axis = _index(source, f"{where}.axis", spec["axis"])
        if axis in used:
            raise MappingError(source, f"{where}.axis", f"axis {axis} is already mapped to {used[axis]!r}")
        used[axis] = control
        invert = spec.get("invert", False)
        if not isinstance(invert, bool):
            raise MappingError(source, f"{where}.invert", f"{invert!r} must be true or false")
        lever = control in LEVER_CONTROLS
        dz_hi = 0.5 if lever else 1.0  # a lever band at each end must leave some travel between them
        dead_zone = _real(source, f"{where}.dead_zone", spec.get("dead_zone", 0.0), 0.0, dz_hi, False, True)
        if lever and ("expo" in spec or "scale" in spec):
            key = "expo" if "expo" in spec else "scale"
            raise MappingError(source, f"{where}.{key}", f"applies to centred axes ({', '.join(CENTRED_CONTROLS)}) "
                               f"only; {control} is a lever mapped onto its whole travel")
        expo = _real(source, f"{where}.expo", spec.get("expo", 0.0), 0.0, 1.0, False, False)
        scale = _real(source, f"{where}.scale", spec.get("scale", 1.0), 0.0, 1.0, True, False)
        axes[control] = AxisMapping(control, axis, invert, dead_zone, expo, scale)

    buttons_in = _table(source, "[buttons]", data.get("buttons", {}))
    buttons: dict[str, int] = {}
    seen: dict[int, str] = {}
    for key, value in buttons_in.items():
        if key not in _BUTTON_KEYS:
            raise MappingError(source, f"buttons.{key}", f"unknown button function; functions are "
                               f"{', '.join(_BUTTON_KEYS)}")
        b = _index(source, f"buttons.{key}", value)
        if b in seen:
            raise MappingError(source, f"buttons.{key}", f"button {b} is already used for {seen[b]!r}")
        seen[b] = key
        buttons[_BUTTON_KEYS[key]] = b
    if "throttle_toggle_button" in buttons and "throttle" in axes:
        raise MappingError(source, "buttons.throttle_toggle",
                           "the throttle is also mapped to an axis; use one or the other")
    trim = _table(source, "[trim]", data.get("trim", {}))
    bad = set(trim) - {"recentre"}
    if bad:
        raise MappingError(source, f"trim.{sorted(bad)[0]}", "unknown key; keys are recentre")
    recentre = _real(source, "trim.recentre", trim.get("recentre", 0.1), 0.0, 1.0, True, True)
    return JoystickMapping(axes=axes, device_index=index, device_name=name, trim_recentre=recentre,
                           source=source, **buttons)


def load_joystick_mapping(path: str | os.PathLike) -> JoystickMapping:
    """Read and validate a TOML joystick mapping file.

    Format (every table and key is optional except ``axis``)::

        [device]
        index = 0                  # pygame joystick index, default 0
        # name = "T.16000M"        # or: the first joystick whose name contains this

        [axes.lon]                 # longitudinal cyclic (centred)
        axis = 1                   # SDL: stick back gives +1, and aft stick is +lon
        dead_zone = 0.03           # [0, 1)
        expo = 0.3                 # [0, 1]
        [axes.lat]                 # lateral cyclic (centred); SDL: right gives +1
        axis = 0
        [axes.ped]                 # pedals or stick twist (centred); right = +1
        axis = 3
        [axes.col]                 # collective (lever over its whole travel)
        axis = 2
        invert = true              # HOTAS throttles usually read -1 when pushed forward
        dead_zone = 0.02           # levers: a band at each end, [0, 0.5)

        [buttons]
        cyclic_trim = 0            # hold the current cyclic as the new centre
        trim_reset = 2             # back to the initial centre
        throttle_toggle = 1        # engine throttle flight <-> off

        [trim]
        recentre = 0.1             # after trimming, ignore the stick until it is back
                                   # within this of its centre (0..1)

    ``scale`` (0, 1] on a centred axis limits the travel reached at full deflection.
    Raises :class:`MappingError` (a ValueError) naming the file and key for: unknown
    sections, keys or control names; an index that is not a non-negative integer; a
    dead zone outside [0, 1) (levers [0, 0.5)); expo outside [0, 1]; scale outside
    (0, 1]; one axis or button used twice; a throttle on both an axis and a button.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise MappingError(str(p), "(file)", f"cannot read: {exc.strerror or exc}") from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MappingError(str(p), "(syntax)", f"not valid TOML: {exc}") from exc
    return _parse_mapping(data, str(p))


# ---------------------------------------------------------------------------------------
# Base class
# ---------------------------------------------------------------------------------------

class PilotSource:
    """Common part of the pilot sources: travel, held controls, counters, clamping.

    Parameters
    ----------
    aircraft : optional
        Where the travel comes from (see :func:`control_travel`); default AH-1G.
    initial : array_like, optional
        Controls before any input arrives (5 values; e.g. a trim's ``u``).  Default:
        cyclic and pedals centred, collective full down, throttle 1.  For the
        joystick and keyboard it is also the centre of the cyclic and pedals, so a
        released stick flies the trim.  Must lie within the travel.

    :attr:`n_malformed` counts inputs ignored as malformed, :attr:`n_clamped` inputs
    accepted after clamping to the travel.
    """

    def __init__(self, aircraft: Any = None, initial=None) -> None:
        self.travel = control_travel(aircraft)
        if initial is None:
            u = np.array([0.0, self.travel[1, 0], 0.0, 0.0, 1.0])
        else:
            u = np.array(initial, dtype=float)
        if u.shape != (S.NU,) or not np.all(np.isfinite(u)):
            raise ValueError(f"initial controls must be {S.NU} finite values, got {initial!r}")
        lo, hi = self.travel[:, 0], self.travel[:, 1]
        out = (u < lo) | (u > hi)
        if out.any():
            i = int(np.argmax(out))
            raise ValueError(f"initial {CONTROL_NAMES[i]} = {u[i]!r} is outside its travel "
                             f"[{lo[i]:g}, {hi[i]:g}]")
        self.initial = u.copy()
        self._u = u.copy()
        self._n_malformed = 0
        self._n_clamped = 0

    @property
    def n_malformed(self) -> int:
        """Inputs ignored as malformed (the previous value was held)."""
        return self._n_malformed

    @property
    def n_clamped(self) -> int:
        """Inputs accepted after clamping to the travel."""
        return self._n_clamped

    @property
    def controls(self) -> np.ndarray:
        """The current control vector (a copy)."""
        return self._u.copy()

    def _set(self, name: str, value: float) -> None:
        """Set one control, clamped to its travel; count a clamp; ignore non-finite."""
        if not math.isfinite(value):
            self._n_malformed += 1
            return
        i = _IDX[name]
        lo, hi = self.travel[i]
        v = min(max(value, lo), hi)
        if v != value:
            self._n_clamped += 1
        self._u[i] = v

    def update(self, t: float | None) -> None:  # pragma: no cover - overridden
        """Read the device and update the held controls."""

    def __call__(self, t: float | None = None, x: Any = None) -> np.ndarray:
        """Controls for this frame: ``[lon, col, lat, ped, throttle]``, within travel."""
        self.update(t)
        # Belt and braces: whatever a subclass did, the loop gets a valid vector.
        np.clip(self._u, self.travel[:, 0], self.travel[:, 1], out=self._u)
        return self._u.copy()

    def close(self) -> None:
        """Release devices or sockets this source opened (harmless to repeat)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ---------------------------------------------------------------------------------------
# pygame helpers
# ---------------------------------------------------------------------------------------

def _pygame():
    """Import and initialise pygame on first use, with a clear error when it is missing."""
    # Must be set before SDL's joystick subsystem starts (see the module docstring).
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("the joystick and keyboard pilots need pygame: pip install pygame") from exc
    if not pygame.display.get_init():
        try:
            pygame.display.init()  # the event queue belongs to the video subsystem
        except pygame.error as exc:
            raise RuntimeError(f"pygame cannot start its video subsystem ({exc}); on a machine "
                               "without a display set SDL_VIDEODRIVER=dummy") from exc
    if not pygame.joystick.get_init():
        pygame.joystick.init()
    return pygame


def _event_getter(pygame, types: Iterable[int]) -> Callable[[], list]:
    types = list(types)
    return lambda: pygame.event.get(types)


# ---------------------------------------------------------------------------------------
# Joystick
# ---------------------------------------------------------------------------------------

class JoystickPilot(PilotSource):
    """A joystick or HOTAS through pygame, configured by a :class:`JoystickMapping`.

    Parameters
    ----------
    mapping : JoystickMapping, path or mapping
        A parsed mapping, a TOML file path or a dict in the file's layout.
    aircraft, initial :
        See :class:`PilotSource`.  The initial cyclic and pedals are the centres.
    joystick : object, optional
        An opened ``pygame.joystick.Joystick`` or any object with ``get_axis(i)``,
        ``get_numaxes()``, ``get_numbuttons()`` and ``get_instance_id()``.  Default: open
        the device the mapping names.
    event_source : callable, optional
        Returns the pygame events since the last call; default
        ``pygame.event.get(<joystick event types>)``.

    Each call polls the mapped axes (``get_axis``) and handles button presses from
    ``JOYBUTTONDOWN`` events, so a press shorter than a frame is not lost.

    Centred axes (lon, lat, ped) map a shaped command ``s`` in -1..1 to
    ``c + s (hi - c)`` for ``s > 0`` and ``c + s (c - lo)`` for ``s < 0`` (times
    ``scale``), where ``c`` is the centre: full deflection always reaches the stops, so
    trimming never costs control authority (the price: the gradient differs on the
    two sides of a trimmed centre).  Levers (col, throttle) map onto the whole travel.

    Cyclic trim button: the current cyclic output becomes the new centre (like a
    helicopter's force trim).  A spring-centred stick is still deflected at that moment,
    so the output is held at the trim until the stick comes back within
    ``trim_recentre`` of its centre, and follows it again from there; without that hold
    the output would jump by the deflection.  Trim reset returns to the initial centres.
    Throttle toggle: flight (1) <-> off (0).

    If the device is unplugged (``JOYDEVICEREMOVED``), the controls are held and
    :attr:`connected` is False; a device that reappears with a matching name or index
    is reopened.  An axis that reads non-finite or raises is counted in
    :attr:`n_malformed` and held.
    """

    _EVENT_NAMES = ("JOYAXISMOTION", "JOYBALLMOTION", "JOYHATMOTION", "JOYBUTTONDOWN", "JOYBUTTONUP",
                    "JOYDEVICEADDED", "JOYDEVICEREMOVED")

    def __init__(self, mapping: JoystickMapping | str | os.PathLike | Mapping[str, Any], aircraft: Any = None,
                 *, initial=None, joystick: Any = None,
                 event_source: Callable[[], Iterable[Any]] | None = None) -> None:
        super().__init__(aircraft, initial)
        if isinstance(mapping, JoystickMapping):
            self.mapping = mapping
        elif isinstance(mapping, Mapping):
            self.mapping = JoystickMapping.from_dict(mapping)
        else:
            self.mapping = load_joystick_mapping(mapping)
        self._pg = _pygame()
        pg = self._pg
        self._types = {name: getattr(pg, name) for name in self._EVENT_NAMES if hasattr(pg, name)}
        self._events = event_source or _event_getter(pg, self._types.values())
        self._owns_joystick = joystick is None
        self.joystick = joystick if joystick is not None else self._open()
        self._check_device(self.joystick)
        self.connected = True
        self.disconnects = 0
        self.centre = self.initial.copy()       # centres of lon, lat, ped (col/throttle unused)
        self._trim_hold = False
        self.n_trims = 0
        self.n_throttle_toggles = 0

    # -- device
    def _open(self):
        pg = self._pg
        m = self.mapping
        count = pg.joystick.get_count()
        if count == 0:
            raise RuntimeError(f"{m.source}: no joystick found (pygame sees 0 devices); "
                               "plug one in or use KeyboardPilot")
        if m.device_name:
            names = [pg.joystick.Joystick(i).get_name() for i in range(count)]
            for i, nm in enumerate(names):
                if m.device_name.lower() in nm.lower():
                    js = pg.joystick.Joystick(i)
                    break
            else:
                raise RuntimeError(f"{m.source}: no joystick name contains {m.device_name!r}; found {names}")
        else:
            if m.device_index >= count:
                raise RuntimeError(f"{m.source}: device.index = {m.device_index} but pygame sees only "
                                   f"{count} joystick(s)")
            js = pg.joystick.Joystick(m.device_index)
        if hasattr(js, "init"):
            js.init()
        return js

    def _check_device(self, js) -> None:
        m = self.mapping
        n_axes = js.get_numaxes()
        for am in m.axes.values():
            if am.axis >= n_axes:
                raise MappingError(m.source, f"axes.{am.control}.axis",
                                   f"axis {am.axis} does not exist: the joystick has {n_axes} axes (0..{n_axes - 1})")
        n_buttons = js.get_numbuttons()
        for key, attr in _BUTTON_KEYS.items():
            b = getattr(m, attr)
            if b is not None and b >= n_buttons:
                raise MappingError(m.source, f"buttons.{key}",
                                   f"button {b} does not exist: the joystick has {n_buttons} buttons")

    def close(self) -> None:
        if self._owns_joystick and self.joystick is not None and hasattr(self.joystick, "quit"):
            try:
                self.joystick.quit()
            except Exception:
                pass

    # -- events
    def _handle_events(self) -> None:
        ty = self._types
        m = self.mapping
        me = self.joystick.get_instance_id() if self.connected else None
        for ev in self._events():
            et = getattr(ev, "type", None)
            if et == ty.get("JOYDEVICEREMOVED"):
                if self.connected and getattr(ev, "instance_id", None) == me:
                    self.connected = False
                    self.disconnects += 1
            elif et == ty.get("JOYDEVICEADDED"):
                if not self.connected and self._owns_joystick:
                    try:
                        js = self._open()
                        self._check_device(js)
                    except (RuntimeError, MappingError, self._pg.error):
                        continue
                    self.joystick, self.connected = js, True
                    me = js.get_instance_id()
            elif et == ty.get("JOYBUTTONDOWN"):
                if not self.connected or getattr(ev, "instance_id", None) != me:
                    continue  # another device's buttons
                b = getattr(ev, "button", None)
                if b is None:
                    self._n_malformed += 1
                elif b == m.cyclic_trim_button:
                    self._trim()
                elif b == m.trim_reset_button:
                    self.centre[_IDX["lon"]] = self.initial[_IDX["lon"]]
                    self.centre[_IDX["lat"]] = self.initial[_IDX["lat"]]
                    self._trim_hold = False
                elif b == m.throttle_toggle_button:
                    i = _IDX["throttle"]
                    self._u[i] = 0.0 if self._u[i] > 0.5 else 1.0
                    self.n_throttle_toggles += 1

    def _trim(self) -> None:
        for name in ("lon", "lat"):
            self.centre[_IDX[name]] = self._u[_IDX[name]]
        self._trim_hold = True
        self.n_trims += 1

    # -- axes
    def _read(self, am: AxisMapping) -> float | None:
        try:
            raw = float(self.joystick.get_axis(am.axis))
        except Exception:  # pygame.error for a vanished device, or a junk value
            self._n_malformed += 1
            return None
        if not math.isfinite(raw):
            self._n_malformed += 1
            return None
        return raw

    def _centred(self, name: str, s: float, scale: float) -> float:
        i = _IDX[name]
        lo, hi = self.travel[i]
        c = self.centre[i]
        s *= scale
        return c + s * (hi - c) if s >= 0.0 else c + s * (c - lo)

    def update(self, t: float | None = None) -> None:
        self._handle_events()
        if not self.connected:
            return
        m = self.mapping
        cmds: dict[str, float] = {}
        for name, am in m.axes.items():
            raw = self._read(am)
            if raw is None:
                continue
            if name in LEVER_CONTROLS:
                lo, hi = self.travel[_IDX[name]]
                self._set(name, lo + lever_axis(raw, invert=am.invert, dead_zone=am.dead_zone) * (hi - lo))
            else:
                cmds[name] = shape_axis(raw, invert=am.invert, dead_zone=am.dead_zone, expo=am.expo)
        if self._trim_hold:
            # Wait for the spring to bring the stick back before following it again.
            cyc = [abs(cmds[n]) for n in ("lon", "lat") if n in cmds]
            if cyc and max(cyc) <= m.trim_recentre:
                self._trim_hold = False
        for name, s in cmds.items():
            if self._trim_hold and name in ("lon", "lat"):
                continue
            self._set(name, self._centred(name, s, m.axes[name].scale))


# ---------------------------------------------------------------------------------------
# Keyboard
# ---------------------------------------------------------------------------------------

class KeyboardPilot(PilotSource):
    """Keyboard flying through pygame key events, with rate-limited controls.

    Default keys (pygame key codes; ``keys`` overrides any of them)::

        Up / Down       cyclic forward / aft   (Up arrow = nose down, like pushing the stick)
        Left / Right    cyclic left / right
        W / S           collective up / down
        A / D           left / right pedal
        T               cyclic trim: the current cyclic becomes the centre
        P / R           pause-resume / reset to the start (queued in :attr:`commands`
                        for the real-time loop: ``helidyn fly`` applies them)
        (none)          throttle toggle, e.g. keys={"throttle_toggle": pygame.K_e}

    While a key is held, its control moves at ``rate`` (fraction of the control's full
    travel per second; default 0.25, i.e. 2.5 in/s on the AH-1G cyclic).  When neither
    key of a cyclic or pedal axis is held, that control returns to its centre at
    ``centring`` (fraction of full travel per second, default 0.5), as a spring-loaded
    stick would; the collective stays where it was left, as on a real friction lever.
    A key pressed and released within one frame still moves its control for that frame,
    so short taps work.  Losing the window focus releases all keys (a key released
    while another window had the focus would otherwise stay held).

    The time step is the difference of the ``t`` values the loop passes, limited to
    [0, ``max_dt``]; a paused simulation (``t`` not advancing) therefore freezes the
    controls.  Without ``t``, each call advances by ``frame_dt``.
    """

    _DEFAULT_KEYS = {"lon-": "K_UP", "lon+": "K_DOWN", "lat-": "K_LEFT", "lat+": "K_RIGHT",
                     "col+": "K_w", "col-": "K_s", "ped-": "K_a", "ped+": "K_d",
                     "cyclic_trim": "K_t", "throttle_toggle": None, "pause": "K_p", "reset": "K_r"}

    def __init__(self, aircraft: Any = None, *, initial=None, rate: float | Mapping[str, float] = 0.25,
                 centring: float | Mapping[str, float] = 0.5, keys: Mapping[str, int | None] | None = None,
                 event_source: Callable[[], Iterable[Any]] | None = None, frame_dt: float = 0.01,
                 max_dt: float = 0.1) -> None:
        super().__init__(aircraft, initial)
        pg = _pygame()
        self._pg = pg
        self.keys: dict[str, int | None] = {k: (getattr(pg, v) if v else None) for k, v in self._DEFAULT_KEYS.items()}
        for k, v in (keys or {}).items():
            if k not in self.keys:
                raise ValueError(f"KeyboardPilot: unknown key function {k!r}; functions are {sorted(self.keys)}")
            if v is not None and (isinstance(v, bool) or not isinstance(v, int)):
                raise ValueError(f"KeyboardPilot: key for {k!r} must be a pygame key code (int) or None")
            self.keys[k] = v
        self._action = {code: fn for fn, code in self.keys.items() if code is not None}
        if len(self._action) != sum(v is not None for v in self.keys.values()):
            raise ValueError("KeyboardPilot: one key is bound to two functions")
        span = self.travel[:, 1] - self.travel[:, 0]
        self.rate = self._per_control("rate", rate) * span           # in/s
        self.centring = self._per_control("centring", centring) * span  # in/s
        for name, v in (("frame_dt", frame_dt), ("max_dt", max_dt)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"KeyboardPilot: {name} = {v!r} must be a number > 0 (s)")
        self.frame_dt, self.max_dt = float(frame_dt), float(max_dt)
        types = [pg.KEYDOWN, pg.KEYUP] + [getattr(pg, n) for n in ("WINDOWFOCUSLOST",) if hasattr(pg, n)]
        self._focus_lost = getattr(pg, "WINDOWFOCUSLOST", None)
        self._events = event_source or _event_getter(pg, types)
        self.centre = self.initial.copy()
        self.commands: list[str] = []   # "pause" / "reset" key presses, drained by the loop's owner
        self._held: set[str] = set()
        self._last_t: float | None = None

    def _per_control(self, what: str, value) -> np.ndarray:
        out = np.zeros(S.NU)
        if isinstance(value, Mapping):
            for k, v in value.items():
                if k not in ("lon", "col", "lat", "ped"):
                    raise ValueError(f"KeyboardPilot: {what} for unknown control {k!r}")
                out[_IDX[k]] = v
            default = 0.25 if what == "rate" else 0.5
            for k in ("lon", "col", "lat", "ped"):
                if k not in value:
                    out[_IDX[k]] = default
        else:
            out[:4] = value
        if not np.all(np.isfinite(out)) or np.any(out[:4] <= 0):
            raise ValueError(f"KeyboardPilot: {what} = {value!r} must be > 0 (fraction of travel per s)")
        return out

    def _dt(self, t: float | None) -> float:
        if t is None:
            return self.frame_dt
        t = float(t)
        if self._last_t is None or t < self._last_t:  # first call or the simulation was reset
            self._last_t = t
            return 0.0
        dt = min(t - self._last_t, self.max_dt)
        self._last_t = t
        return dt

    def update(self, t: float | None = None) -> None:
        pg = self._pg
        tapped: set[str] = set()
        for ev in self._events():
            et = getattr(ev, "type", None)
            if et == self._focus_lost:
                self._held.clear()
                continue
            fn = self._action.get(getattr(ev, "key", None))
            if fn is None:
                continue
            if et == pg.KEYDOWN:
                if fn == "cyclic_trim":
                    self.centre[_IDX["lon"]] = self._u[_IDX["lon"]]
                    self.centre[_IDX["lat"]] = self._u[_IDX["lat"]]
                elif fn == "throttle_toggle":
                    i = _IDX["throttle"]
                    self._u[i] = 0.0 if self._u[i] > 0.5 else 1.0
                elif fn in ("pause", "reset"):
                    self.commands.append(fn)
                else:
                    self._held.add(fn)
                    tapped.add(fn)
            elif et == pg.KEYUP:
                self._held.discard(fn)
        dt = self._dt(t)
        active = self._held | tapped
        for name in ("lon", "col", "lat", "ped"):
            i = _IDX[name]
            direction = (f"{name}+" in active) - (f"{name}-" in active)
            v = self._u[i]
            if direction:
                v += direction * self.rate[i] * dt
            elif name in CENTRED_CONTROLS:
                err = self.centre[i] - v
                v += math.copysign(min(abs(err), self.centring[i] * dt), err)
            lo, hi = self.travel[i]
            self._u[i] = min(max(v, lo), hi)  # running into a stop is not a malformed input


# ---------------------------------------------------------------------------------------
# Network
# ---------------------------------------------------------------------------------------

class FlightGearPilot(PilotSource):
    """Controls from FlightGear's ``--native-ctrls`` packets (FGNetCtrls v27).

    Mapping (FlightGear values are normalised; travel from the aircraft)::

        aileron     -1..1  ->  lat   full left .. full right
        elevator    -1..1  ->  lon   with the sign flipped: FlightGear's
                                     /controls/flight/elevator is positive for
                                     stick *forward* (nose down), helidyn's lon is
                                     positive aft, so lon = -elevator
        rudder      -1..1  ->  ped   left .. right pedal
        throttle[0]  0..1  ->  col   full down .. full up (FGNetCtrls has no
                                     collective field; FlightGear helicopters
                                     commonly put the collective on throttle[0])

    The sign of the elevator follows John Denker's note on flightgear-devel (2007,
    "flipper" properties): FlightGear's internal elevator property has the opposite of
    the nose-up-positive convention.  With ``use_trim`` (default) the FlightGear trims
    are added first (``aileron + aileron_trim`` and so on), since FlightGear keeps them
    in separate properties.  The engine throttle (``u[4]``) is not in the packet and
    stays at its initial value.  Values beyond their range are clamped and counted in
    :attr:`n_clamped`; packets with a wrong size, version or non-finite controls are
    rejected by the receiver and counted in :attr:`n_malformed`.  Until the first valid
    packet the initial controls are returned.

    Parameters
    ----------
    receiver : ControlsReceiver, optional
        Default: a new one bound to ``host:port`` (closed by :meth:`close`).
    """

    def __init__(self, aircraft: Any = None, *, initial=None, receiver: ControlsReceiver | None = None,
                 host: str = "127.0.0.1", port: int = DEFAULT_CTRLS_PORT, use_trim: bool = True) -> None:
        super().__init__(aircraft, initial)
        self._owns = receiver is None
        self.receiver = receiver if receiver is not None else ControlsReceiver(host=host, port=port)
        self.use_trim = bool(use_trim)
        self.last_packet: FGControls | None = None

    @property
    def n_malformed(self) -> int:
        """Packets rejected by the receiver plus packets this mapping could not use."""
        return self.receiver.n_malformed + self._n_malformed

    def _norm(self, value: float, lo: float, hi: float) -> float:
        v = min(max(value, lo), hi)
        if v != value:
            self._n_clamped += 1
        return v

    def apply(self, c: FGControls) -> None:
        """Map one decoded packet onto the controls (see the class docstring)."""
        trim = self.use_trim
        ail = c.aileron + (c.aileron_trim if trim else 0.0)
        ele = c.elevator + (c.elevator_trim if trim else 0.0)
        rud = c.rudder + (c.rudder_trim if trim else 0.0)
        values = {
            "lat": _from_normalised(self._norm(ail, -1.0, 1.0), *self.travel[_IDX["lat"]]),
            "lon": _from_normalised(-self._norm(ele, -1.0, 1.0), *self.travel[_IDX["lon"]]),
            "ped": _from_normalised(self._norm(rud, -1.0, 1.0), *self.travel[_IDX["ped"]]),
        }
        lo, hi = self.travel[_IDX["col"]]
        values["col"] = lo + self._norm(c.throttle[0], 0.0, 1.0) * (hi - lo)
        if not all(math.isfinite(v) for v in values.values()):  # e.g. finite aileron + huge trim
            self._n_malformed += 1
            return
        for k, v in values.items():
            self._u[_IDX[k]] = v
        self.last_packet = c

    def update(self, t: float | None = None) -> None:
        c = self.receiver.poll()
        if c is not None:
            self.apply(c)

    @property
    def port(self) -> int:
        return self.receiver.port

    def close(self) -> None:
        if self._owns:
            self.receiver.close()


class JsonPilot(PilotSource):
    """Controls from the JSON control protocol of :mod:`helidyn.io.flightgear`.

    Each accepted packet sets lon, col, lat, ped (inches, clamped to the travel by
    the receiver and counted in :attr:`n_clamped`) and, when present, the throttle.
    Rejected packets are counted in :attr:`n_malformed` (by kind in
    ``receiver.errors``).  Until the first valid packet the initial controls hold.

    Parameters
    ----------
    receiver : PilotJsonReceiver, optional
        Default: a new one bound to ``host:port`` with this aircraft's travel.
    """

    def __init__(self, aircraft: Any = None, *, initial=None, receiver: PilotJsonReceiver | None = None,
                 host: str = "127.0.0.1", port: int = DEFAULT_JSON_PORT) -> None:
        super().__init__(aircraft, initial)
        self._owns = receiver is None
        self.receiver = receiver if receiver is not None else PilotJsonReceiver(
            _travel_limits(self.travel), host=host, port=port)

    @property
    def n_malformed(self) -> int:
        """Packets rejected by the receiver (by kind in ``receiver.errors``)."""
        return self.receiver.n_malformed + self._n_malformed

    @property
    def n_clamped(self) -> int:
        """Accepted packets with a value clamped by the receiver, plus values clamped here."""
        return self.receiver.n_clamped + self._n_clamped

    def update(self, t: float | None = None) -> None:
        cmd = self.receiver.poll()
        if cmd is None:
            return
        for name, v in zip(("lon", "col", "lat", "ped"), cmd.as_array()):
            self._set(name, float(v))  # a receiver with wider limits is clamped here (and counted)
        if cmd.throttle is not None:
            self._set("throttle", float(cmd.throttle))

    @property
    def port(self) -> int:
        return self.receiver.port

    def close(self) -> None:
        if self._owns:
            self.receiver.close()
