"""Virtual joysticks for the tests: SDL's own virtual-joystick API (SDL >= 2.24) through ctypes.

The device is attached to the SDL library pygame itself loaded, so pygame (and helidyn through it)
sees a real SDL joystick, with the name, axes and buttons the test gives it, and reads the axis
values and button presses the test sets, through the whole event path of SDL.  Only in this process:
a subprocess does not see it.  ``attach`` skips the test when the SDL library cannot be found or
is too old.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os

import pytest

GAMECONTROLLER, FLIGHT_STICK = 1, 4  # SDL_JoystickType


class _Desc(ctypes.Structure):  # SDL_VirtualJoystickDesc, version 1 (SDL 2.24)
    _fields_ = [
        ("version", ctypes.c_uint16),
        ("type", ctypes.c_uint16),
        ("naxes", ctypes.c_uint16),
        ("nbuttons", ctypes.c_uint16),
        ("nhats", ctypes.c_uint16),
        ("vendor_id", ctypes.c_uint16),
        ("product_id", ctypes.c_uint16),
        ("padding", ctypes.c_uint16),
        ("button_mask", ctypes.c_uint32),
        ("axis_mask", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("userdata", ctypes.c_void_p),
        ("Update", ctypes.c_void_p),
        ("SetPlayerIndex", ctypes.c_void_p),
        ("Rumble", ctypes.c_void_p),
        ("RumbleTriggers", ctypes.c_void_p),
        ("SetLED", ctypes.c_void_p),
        ("SendEffect", ctypes.c_void_p),
    ]


def _sdl(pygame):
    here = os.path.dirname(pygame.__file__)
    found = sorted(glob.glob(os.path.join(here, "..", "pygame.libs", "libSDL2-2*")))
    found += sorted(glob.glob(os.path.join(here, ".dylibs", "libSDL2*")))
    path = found[0] if found else ctypes.util.find_library("SDL2")
    if not path:
        pytest.skip("the SDL2 library pygame uses was not found")
    lib = ctypes.CDLL(path)
    if not hasattr(lib, "SDL_JoystickAttachVirtualEx"):
        pytest.skip("SDL is older than 2.24 (no virtual joysticks)")
    lib.SDL_JoystickAttachVirtualEx.restype = ctypes.c_int
    lib.SDL_JoystickAttachVirtualEx.argtypes = [ctypes.POINTER(_Desc)]
    lib.SDL_JoystickOpen.restype = ctypes.c_void_p
    lib.SDL_JoystickOpen.argtypes = [ctypes.c_int]
    lib.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    lib.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    lib.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    lib.SDL_JoystickDetachVirtual.argtypes = [ctypes.c_int]
    lib.SDL_NumJoysticks.restype = ctypes.c_int
    return lib


class VirtualJoystick:
    """One attached virtual device: ``axis(i, value)`` (-1..1), ``button(i, pressed)``, ``detach()``."""

    def __init__(self, pygame, name, n_axes=4, n_buttons=12, n_hats=0, gamepad=False):
        self.pygame = pygame
        self.lib = lib = _sdl(pygame)
        self._name = name.encode()  # kept alive while SDL holds the pointer
        desc = _Desc(
            version=1,
            type=GAMECONTROLLER if gamepad else FLIGHT_STICK,
            naxes=n_axes,
            nbuttons=n_buttons,
            nhats=n_hats,
            name=self._name,
        )
        self.index = lib.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if self.index < 0:
            pytest.skip("SDL refused to attach a virtual joystick")
        self.handle = lib.SDL_JoystickOpen(self.index)  # the handle the values are set through
        pygame.event.pump()

    def axis(self, i, value):
        raw = max(-32768, min(32767, round(value * 32767)))
        assert self.lib.SDL_JoystickSetVirtualAxis(self.handle, i, raw) == 0

    def button(self, i, pressed=True):
        assert self.lib.SDL_JoystickSetVirtualButton(self.handle, i, 1 if pressed else 0) == 0

    def press(self, i):
        """Press and release, one SDL update apart (the button-down event stays queued)."""
        self.button(i, True)
        self.pygame.event.pump()
        self.button(i, False)

    def detach(self):
        if self.handle:
            self.lib.SDL_JoystickClose(self.handle)
            self.lib.SDL_JoystickDetachVirtual(self.index)
            self.handle = None
            self.pygame.event.pump()


def sdl_pygame():
    """pygame with the dummy video driver and the joystick module started, or skip."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    pygame = pytest.importorskip("pygame")
    pygame.display.init()
    pygame.joystick.init()
    return pygame
