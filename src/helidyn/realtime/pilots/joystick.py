"""Joystick or HOTAS pilot source through pygame (SDL2): :class:`JoystickPilot`.

pygame is imported when a :class:`JoystickPilot` is made, not with this module.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from helidyn.realtime.pilots.base import _IDX, LEVER_CONTROLS, PilotDeviceError, PilotSource, _event_getter, _pygame
from helidyn.realtime.pilots.joystick_mapping import (
    _BUTTON_KEYS,
    AxisMapping,
    JoystickMapping,
    MappingError,
    load_joystick_mapping,
)
from helidyn.realtime.pilots.shaping import lever_axis, shape_axis

__all__ = ["JoystickPilot", "GamepadDevice"]


# ---------------------------------------------------------------------------------------
# Joystick
# ---------------------------------------------------------------------------------------


class JoystickPilot(PilotSource):
    """A joystick or HOTAS through pygame, configured by a :class:`JoystickMapping`.

    Parameters
    ----------
    mapping : JoystickMapping, path, mapping or None
        A parsed mapping, a TOML file path, a dict in the file's layout, or None: the
        built-in mapping for the device plugged in
        (:func:`helidyn.realtime.pilots.builtin.mapping_for_device`).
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
    :attr:`n_malformed` and held.  No device, or none that fits the mapping, is a
    :class:`~helidyn.realtime.pilots.base.PilotDeviceError` (a RuntimeError).

    A mapping with ``layout = "gamepad"`` reads the device through SDL's game-controller
    layout (:class:`GamepadDevice`) and takes its buttons from ``CONTROLLERBUTTONDOWN``
    events, so one mapping fits every pad on every platform.
    """

    _EVENT_NAMES = (
        "JOYAXISMOTION",
        "JOYBALLMOTION",
        "JOYHATMOTION",
        "JOYBUTTONDOWN",
        "JOYBUTTONUP",
        "CONTROLLERBUTTONDOWN",
        "JOYDEVICEADDED",
        "JOYDEVICEREMOVED",
    )

    def __init__(
        self,
        mapping: JoystickMapping | str | os.PathLike | Mapping[str, Any] | None = None,
        aircraft: Any = None,
        *,
        initial=None,
        joystick: Any = None,
        event_source: Callable[[], Iterable[Any]] | None = None,
    ) -> None:
        super().__init__(aircraft, initial)
        self._pg = _pygame()
        pg = self._pg
        if mapping is None:
            from helidyn.realtime.pilots.builtin import mapping_for_device

            self.mapping, _ = mapping_for_device(pg)
        elif isinstance(mapping, JoystickMapping):
            self.mapping = mapping
        elif isinstance(mapping, Mapping):
            self.mapping = JoystickMapping.from_dict(mapping)
        else:
            self.mapping = load_joystick_mapping(mapping)
        self._types = {name: getattr(pg, name) for name in self._EVENT_NAMES if hasattr(pg, name)}
        self._events = event_source or _event_getter(pg, self._types.values())
        # which press events carry this mapping's button numbers
        self._button_event = self._types.get(
            "CONTROLLERBUTTONDOWN" if self.mapping.layout == "gamepad" else "JOYBUTTONDOWN"
        )
        self._owns_joystick = joystick is None
        self.joystick = joystick if joystick is not None else self._open()
        self._check_device(self.joystick)
        self.connected = True
        self.disconnects = 0
        self.centre = self.initial.copy()  # centres of lon, lat, ped (col/throttle unused)
        self._trim_hold = False
        self.n_trims = 0
        self.n_throttle_toggles = 0

    # -- device
    def _open(self):
        pg = self._pg
        m = self.mapping
        count = pg.joystick.get_count()
        if count == 0:
            raise PilotDeviceError(
                f"{m.source}: no joystick found (pygame sees 0 devices); plug one in or use KeyboardPilot"
            )
        if m.device_name:
            names = [pg.joystick.Joystick(i).get_name() for i in range(count)]
            for i, nm in enumerate(names):
                if m.device_name.lower() in nm.lower():
                    js = pg.joystick.Joystick(i)
                    break
            else:
                raise PilotDeviceError(f"{m.source}: no joystick name contains {m.device_name!r}; found {names}")
        else:
            if m.device_index >= count:
                raise PilotDeviceError(
                    f"{m.source}: device.index = {m.device_index} but pygame sees only {count} joystick(s)"
                )
            js = pg.joystick.Joystick(m.device_index)
        if hasattr(js, "init"):
            js.init()
        if m.layout == "gamepad":
            return GamepadDevice.open(pg, js, m.source)
        return js

    def _check_device(self, js) -> None:
        m = self.mapping
        n_axes = js.get_numaxes()
        for am in m.axes.values():
            if am.axis >= n_axes:
                raise MappingError(
                    m.source,
                    f"axes.{am.control}.axis",
                    f"axis {am.axis} does not exist: the joystick has {n_axes} axes (0..{n_axes - 1})",
                )
        n_buttons = js.get_numbuttons()
        for key, attr in _BUTTON_KEYS.items():
            b = getattr(m, attr)
            if b is not None and b >= n_buttons:
                raise MappingError(
                    m.source, f"buttons.{key}", f"button {b} does not exist: the joystick has {n_buttons} buttons"
                )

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
                    except (PilotDeviceError, MappingError, self._pg.error):
                        continue
                    self.joystick, self.connected = js, True
                    me = js.get_instance_id()
            elif et is not None and et == self._button_event:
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


class GamepadDevice:
    """A game controller read in SDL's game-controller layout, with the joystick interface the
    pilot polls (``get_axis``, ``get_numaxes``, ``get_numbuttons``, ``get_instance_id``).

    Axes: 0 left X, 1 left Y, 2 right X, 3 right Y (-1..1, right and down/back positive), 4 left
    and 5 right trigger (-1 released .. +1 pulled, so that a lever maps them onto its travel).
    Buttons: SDL's order, 0 A, 1 B, 2 X, 3 Y, 4 back, 5 guide, 6 start, 7/8 stick clicks,
    9/10 shoulders, 11-14 the d-pad.
    """

    N_AXES = 6
    N_BUTTONS = 15
    _TRIGGERS = (4, 5)

    def __init__(self, joystick: Any, controller: Any) -> None:
        self.joystick, self.controller = joystick, controller

    @classmethod
    def open(cls, pg: Any, joystick: Any, source: str = "") -> GamepadDevice:
        """Open the joystick ``joystick`` as a game controller (PilotDeviceError if SDL does not know it as one)."""
        try:
            from pygame._sdl2 import controller
        except ImportError as exc:  # pragma: no cover - a pygame without the SDL2 extras
            raise PilotDeviceError(f"{source}: layout = 'gamepad' needs pygame's SDL2 game-controller module") from exc
        if not controller.get_init():
            controller.init()
        i = joystick.get_id() if hasattr(joystick, "get_id") else 0
        if not controller.is_controller(i):
            raise PilotDeviceError(
                f"{source}: layout = 'gamepad' but SDL does not know {joystick.get_name()!r} as a game controller; "
                "use a joystick-layout mapping (helidyn joystick shows its axes)"
            )
        return cls(joystick, controller.Controller(i))

    def get_axis(self, i: int) -> float:
        v = self.controller.get_axis(i) / 32767.0
        if i in self._TRIGGERS:
            v = 2.0 * v - 1.0
        return min(max(v, -1.0), 1.0)

    def get_numaxes(self) -> int:
        return self.N_AXES

    def get_numbuttons(self) -> int:
        return self.N_BUTTONS

    def get_button(self, i: int) -> bool:
        return bool(self.controller.get_button(i))

    def get_numhats(self) -> int:
        return 0  # the d-pad is buttons 11-14 in this layout

    def get_instance_id(self) -> int:
        return self.joystick.get_instance_id()

    def get_name(self) -> str:
        return self.joystick.get_name()

    def quit(self) -> None:
        for dev in (self.controller, self.joystick):
            try:
                dev.quit()
            except Exception:
                pass
