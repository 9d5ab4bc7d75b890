"""The joystick mappings shipped with helidyn, and the choice of one for a device.

``helidyn fly --input joystick`` without ``--mapping`` flies with one of these:

=============================  ==========================================================
``logitech_extreme_3d_pro``    a device whose name contains "Extreme 3D"
``thrustmaster_t16000m``       a device whose name contains "T.16000M"
``thrustmaster_tflight_hotas`` a device whose name contains "T.Flight Hotas" (X, 4, One)
``gamepad``                    any device SDL knows as a game controller (Xbox-style pad)
``generic_stick``              any other device with at least 4 axes
=============================  ==========================================================

The files are TOML in the layout of :func:`~helidyn.realtime.pilots.load_joystick_mapping`,
under ``helidyn/realtime/pilots/mappings/``; ``helidyn joystick --builtin NAME`` prints one
to start a mapping of one's own from.  They name no device: the device is the one they
were chosen for (:func:`choose_mapping`), or device 0.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from helidyn.realtime.pilots.base import PilotDeviceError, _pygame
from helidyn.realtime.pilots.joystick_mapping import JoystickMapping, MappingError, load_joystick_mapping

__all__ = [
    "BUILTIN_MAPPINGS",
    "DeviceInfo",
    "PilotDeviceError",
    "builtin_mapping",
    "builtin_text",
    "choose_mapping",
    "devices",
    "mapping_for_device",
    "resolve_mapping",
]


#: built-in mapping name -> (what it is for, lower-case substrings of device names it is chosen for)
BUILTIN_MAPPINGS: dict[str, tuple[str, tuple[str, ...]]] = {
    "logitech_extreme_3d_pro": ("Logitech Extreme 3D Pro", ("extreme 3d",)),
    "thrustmaster_t16000m": ("Thrustmaster T.16000M stick", ("t.16000m", "t16000m")),
    "thrustmaster_tflight_hotas": (
        "Thrustmaster T.Flight HOTAS X / 4 / One",
        ("t.flight hotas", "t-flight hotas", "tflight hotas", "t.flight stick"),
    ),
    "gamepad": ("an Xbox-style gamepad (any SDL game controller)", ()),
    "generic_stick": ("a generic 4-axis stick: X, Y, throttle, twist", ()),
}
#: the fall-backs: a game controller, then any device with enough axes
GAMEPAD, GENERIC = "gamepad", "generic_stick"
GENERIC_MIN_AXES = 4


def _path(name: str):
    return resources.files("helidyn.realtime.pilots").joinpath("mappings", f"{name}.toml")


def builtin_text(name: str) -> str:
    """The TOML text of the built-in mapping ``name`` (a key of :data:`BUILTIN_MAPPINGS`)."""
    if name not in BUILTIN_MAPPINGS:
        raise MappingError(name, "(name)", f"no built-in mapping of that name; built-in: {', '.join(BUILTIN_MAPPINGS)}")
    return _path(name).read_text(encoding="utf-8")


def builtin_mapping(name: str, device_index: int | None = 0, device_name: str | None = None) -> JoystickMapping:
    """The built-in mapping ``name``, parsed, for the device of that index (or name)."""
    m = JoystickMapping.from_dict(tomllib.loads(builtin_text(name)), source=f"built-in mapping {name!r}")
    return dataclasses.replace(m, device_index=None if device_name else device_index, device_name=device_name)


def resolve_mapping(spec: str | os.PathLike) -> JoystickMapping:
    """A mapping file, or the name of a built-in mapping when no such file exists."""
    if isinstance(spec, str) and spec in BUILTIN_MAPPINGS and not Path(spec).exists():
        return builtin_mapping(spec)
    return load_joystick_mapping(spec)


def choose_mapping(name: str, n_axes: int, gamepad: bool) -> str | None:
    """The built-in mapping for a device of this name: a named stick, a game controller, a
    generic stick with at least :data:`GENERIC_MIN_AXES` axes, or None when none fits."""
    low = name.lower()
    for key, (_, patterns) in BUILTIN_MAPPINGS.items():
        if any(p in low for p in patterns):
            return key
    if gamepad:
        return GAMEPAD
    if n_axes >= GENERIC_MIN_AXES:
        return GENERIC
    return None


@dataclasses.dataclass(frozen=True)
class DeviceInfo:
    """One joystick as pygame sees it."""

    index: int
    name: str
    n_axes: int
    n_buttons: int
    n_hats: int
    gamepad: bool  # SDL knows it as a game controller

    @property
    def builtin(self) -> str | None:
        """The built-in mapping chosen for it (None: none fits)."""
        return choose_mapping(self.name, self.n_axes, self.gamepad)


def _is_controller(pg, i: int) -> bool:
    try:
        from pygame._sdl2 import controller
    except ImportError:  # pragma: no cover - a pygame without the SDL2 extras
        return False
    try:
        if not controller.get_init():
            controller.init()
        return bool(controller.is_controller(i))
    except pg.error:  # pragma: no cover
        return False


def devices(pg: Any = None) -> list[DeviceInfo]:
    """The joysticks pygame sees now (initialises pygame's joystick module)."""
    pg = pg or _pygame()
    out = []
    for i in range(pg.joystick.get_count()):
        js = pg.joystick.Joystick(i)
        js.init()
        out.append(
            DeviceInfo(i, js.get_name(), js.get_numaxes(), js.get_numbuttons(), js.get_numhats(), _is_controller(pg, i))
        )
    return out


def mapping_for_device(pg: Any = None) -> tuple[JoystickMapping, DeviceInfo]:
    """The built-in mapping for the first device one fits, preferring a named stick, then a game
    controller, then a generic stick; :class:`PilotDeviceError` when there is no device or none
    fits (the message says how to write a mapping)."""
    devs = devices(pg)
    if not devs:
        raise PilotDeviceError("no joystick found (pygame sees 0 devices); plug one in, or fly with --input keyboard")
    ranked = []
    for d in devs:
        key = d.builtin
        if key is not None:
            rank = 2 if key == GENERIC else (1 if key == GAMEPAD else 0)
            ranked.append((rank, d.index, key, d))
    if not ranked:
        found = "; ".join(f"{d.index}: {d.name!r} with {d.n_axes} axes" for d in devs)
        raise PilotDeviceError(
            f"no built-in mapping fits the joystick(s) found ({found}): a helicopter needs 4 axes; "
            "write a mapping (helidyn joystick shows the axes) and give it with --mapping FILE"
        )
    _, index, key, dev = min(ranked, key=lambda r: r[:2])
    m = builtin_mapping(key, device_index=index)
    return dataclasses.replace(m, source=f"built-in mapping {key!r} for {dev.name!r} (device {index})"), dev
