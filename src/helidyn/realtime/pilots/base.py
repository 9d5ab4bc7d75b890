"""The common part of the pilot sources: the control vector, its travel, :class:`PilotSource`.

Every source is a callable ``source(t=None, x=None) -> ndarray`` that returns the full
control vector ``[lon, col, lat, ped, throttle]`` of :mod:`helidyn.model.state`: cockpit
displacements in inches in the internal convention of :mod:`helidyn.model.controls`
(aft stick, collective up, right stick and right pedal positive; collective 0 = full
down) and the engine throttle switch (1 = flight, 0 = off).  The vector is *always*
complete, finite and within the travel of :func:`helidyn.model.controls.travel_ranges`
(throttle within [0, 1]): malformed input is ignored, counted in ``n_malformed`` and the
previous value is held.  ``t`` is the simulation time (s) the loop passes; the keyboard
uses it for its rate limits, the others ignore it.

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
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from helidyn.config.loader import load_aircraft
from helidyn.model.controls import travel_ranges
from helidyn.model.indices import CONTROL_NAMES, NU

__all__ = [
    "CONTROL_NAMES",
    "CENTRED_CONTROLS",
    "LEVER_CONTROLS",
    "control_travel",
    "PilotSource",
    "PilotDeviceError",
]

CONTROL_NAMES = CONTROL_NAMES
"""``("lon", "col", "lat", "ped", "throttle")``, the order of the control vector."""

CENTRED_CONTROLS = ("lon", "lat", "ped")
"""Controls with a spring centre (cyclic and pedals): an axis maps -1..1 around a centre."""

LEVER_CONTROLS = ("col", "throttle")
"""Controls that stay where they are put: an axis maps -1..1 onto the whole travel."""

_IDX = {n: i for i, n in enumerate(CONTROL_NAMES)}


class PilotDeviceError(RuntimeError):
    """No usable input device: none plugged in, none that a mapping fits, or pygame cannot start."""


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
        if tr.shape != (NU, 2) or not np.all(np.isfinite(tr)) or np.any(tr[:, 0] >= tr[:, 1]):
            raise ValueError(f"travel must be a finite (5, 2) array of (low, high) with low < high, got {tr!r}")
        return tr
    if aircraft is None:
        aircraft = load_aircraft()
    elif hasattr(aircraft, "aircraft"):  # a Helicopter
        aircraft = aircraft.aircraft
    (lon, col, lat, ped) = travel_ranges(aircraft)
    return np.array([lon, col, lat, ped, (0.0, 1.0)], dtype=float)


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
        if u.shape != (NU,) or not np.all(np.isfinite(u)):
            raise ValueError(f"initial controls must be {NU} finite values, got {initial!r}")
        lo, hi = self.travel[:, 0], self.travel[:, 1]
        out = (u < lo) | (u > hi)
        if out.any():
            i = int(np.argmax(out))
            raise ValueError(f"initial {CONTROL_NAMES[i]} = {u[i]!r} is outside its travel [{lo[i]:g}, {hi[i]:g}]")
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
    def rejected(self) -> dict[str, int]:
        """Inputs ignored, by reason (reasons with a count only); the network sources name
        the packet's fault (``wrong_size``, ``non_finite``, ``bad_json``, ...)."""
        return {"malformed": self._n_malformed} if self._n_malformed else {}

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
        raise ImportError("the joystick and keyboard pilots need pygame: pip install 'helidyn[pilot]'") from exc
    if not pygame.display.get_init():
        try:
            pygame.display.init()  # the event queue belongs to the video subsystem
        except pygame.error as exc:
            raise PilotDeviceError(
                f"pygame cannot start its video subsystem ({exc}); on a machine "
                "without a display set SDL_VIDEODRIVER=dummy"
            ) from exc
    if not pygame.joystick.get_init():
        pygame.joystick.init()
    return pygame


def _event_getter(pygame, types: Iterable[int]) -> Callable[[], list]:
    types = list(types)
    return lambda: pygame.event.get(types)
