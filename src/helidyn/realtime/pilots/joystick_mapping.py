"""The joystick mapping file: which axis drives which control, and how (TOML).

:func:`load_joystick_mapping` reads and validates a file; :meth:`JoystickMapping.from_dict`
validates the same layout given as nested dicts.  Every problem raises a
:class:`MappingError` naming the file, the key and what is allowed.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from helidyn.realtime.pilots.base import _IDX, CENTRED_CONTROLS, CONTROL_NAMES, LEVER_CONTROLS

__all__ = ["MappingError", "AxisMapping", "JoystickMapping", "load_joystick_mapping"]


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
    layout: str = "joystick"

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<dict>") -> JoystickMapping:
        """Validate a mapping given as nested dicts (the parsed TOML); raise :class:`MappingError`."""
        return _parse_mapping(data, source)


_AXIS_KEYS = {"axis", "invert", "dead_zone", "expo", "scale"}
#: how the device's axes and buttons are numbered: as SDL's joystick reports them, or in SDL's
#: game-controller layout (the same on every platform for every pad SDL knows)
LAYOUTS = ("joystick", "gamepad")
_BUTTON_KEYS = {
    "cyclic_trim": "cyclic_trim_button",
    "trim_reset": "trim_reset_button",
    "throttle_toggle": "throttle_toggle_button",
}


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
        raise MappingError(
            source,
            ", ".join(sorted(unknown)),
            "unknown section; sections are [device], [axes.<control>], [buttons], [trim]",
        )
    device = _table(source, "[device]", data.get("device", {}))
    bad = set(device) - {"index", "name", "layout"}
    if bad:
        raise MappingError(source, f"device.{sorted(bad)[0]}", "unknown key; keys are index, name, layout")
    layout = device.get("layout", "joystick")
    if layout not in LAYOUTS:
        raise MappingError(source, "device.layout", f"{layout!r} is not one of {', '.join(LAYOUTS)}")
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
            raise MappingError(source, where, f"unknown control {control!r}; controls are {', '.join(CONTROL_NAMES)}")
        spec = _table(source, where, spec)
        bad = set(spec) - _AXIS_KEYS
        if bad:
            raise MappingError(
                source, f"{where}.{sorted(bad)[0]}", f"unknown key; keys are {', '.join(sorted(_AXIS_KEYS))}"
            )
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
            raise MappingError(
                source,
                f"{where}.{key}",
                f"applies to centred axes ({', '.join(CENTRED_CONTROLS)}) "
                f"only; {control} is a lever mapped onto its whole travel",
            )
        expo = _real(source, f"{where}.expo", spec.get("expo", 0.0), 0.0, 1.0, False, False)
        scale = _real(source, f"{where}.scale", spec.get("scale", 1.0), 0.0, 1.0, True, False)
        axes[control] = AxisMapping(control, axis, invert, dead_zone, expo, scale)

    buttons_in = _table(source, "[buttons]", data.get("buttons", {}))
    buttons: dict[str, int] = {}
    seen: dict[int, str] = {}
    for key, value in buttons_in.items():
        if key not in _BUTTON_KEYS:
            raise MappingError(
                source, f"buttons.{key}", f"unknown button function; functions are {', '.join(_BUTTON_KEYS)}"
            )
        b = _index(source, f"buttons.{key}", value)
        if b in seen:
            raise MappingError(source, f"buttons.{key}", f"button {b} is already used for {seen[b]!r}")
        seen[b] = key
        buttons[_BUTTON_KEYS[key]] = b
    if "throttle_toggle_button" in buttons and "throttle" in axes:
        raise MappingError(
            source, "buttons.throttle_toggle", "the throttle is also mapped to an axis; use one or the other"
        )
    trim = _table(source, "[trim]", data.get("trim", {}))
    bad = set(trim) - {"recentre"}
    if bad:
        raise MappingError(source, f"trim.{sorted(bad)[0]}", "unknown key; keys are recentre")
    recentre = _real(source, "trim.recentre", trim.get("recentre", 0.1), 0.0, 1.0, True, True)
    return JoystickMapping(
        axes=axes,
        device_index=index,
        device_name=name,
        trim_recentre=recentre,
        source=source,
        layout=layout,
        **buttons,
    )


def load_joystick_mapping(path: str | os.PathLike) -> JoystickMapping:
    """Read and validate a TOML joystick mapping file.

    Format (every table and key is optional except ``axis``)::

        [device]
        index = 0                  # pygame joystick index, default 0
        # name = "T.16000M"        # or: the first joystick whose name contains this
        # layout = "gamepad"       # number axes and buttons in SDL's game-controller
                                   # layout (default "joystick": as the device reports them)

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
