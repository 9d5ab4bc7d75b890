"""Keyboard pilot source through pygame key events: :class:`KeyboardPilot`.

pygame is imported when a :class:`KeyboardPilot` is made, not with this module.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from helidyn.model.indices import NU
from helidyn.realtime.pilots.base import _IDX, CENTRED_CONTROLS, PilotSource, _event_getter, _pygame

__all__ = ["KeyboardPilot"]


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

    _DEFAULT_KEYS = {
        "lon-": "K_UP",
        "lon+": "K_DOWN",
        "lat-": "K_LEFT",
        "lat+": "K_RIGHT",
        "col+": "K_w",
        "col-": "K_s",
        "ped-": "K_a",
        "ped+": "K_d",
        "cyclic_trim": "K_t",
        "throttle_toggle": None,
        "pause": "K_p",
        "reset": "K_r",
    }

    def __init__(
        self,
        aircraft: Any = None,
        *,
        initial=None,
        rate: float | Mapping[str, float] = 0.25,
        centring: float | Mapping[str, float] = 0.5,
        keys: Mapping[str, int | None] | None = None,
        event_source: Callable[[], Iterable[Any]] | None = None,
        frame_dt: float = 0.01,
        max_dt: float = 0.1,
    ) -> None:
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
        self.rate = self._per_control("rate", rate) * span  # in/s
        self.centring = self._per_control("centring", centring) * span  # in/s
        for name, v in (("frame_dt", frame_dt), ("max_dt", max_dt)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"KeyboardPilot: {name} = {v!r} must be a number > 0 (s)")
        self.frame_dt, self.max_dt = float(frame_dt), float(max_dt)
        types = [pg.KEYDOWN, pg.KEYUP] + [getattr(pg, n) for n in ("WINDOWFOCUSLOST",) if hasattr(pg, n)]
        self._focus_lost = getattr(pg, "WINDOWFOCUSLOST", None)
        self._events = event_source or _event_getter(pg, types)
        self.centre = self.initial.copy()
        self.commands: list[str] = []  # "pause" / "reset" key presses, drained by the loop's owner
        self._held: set[str] = set()
        self._last_t: float | None = None

    def _per_control(self, what: str, value) -> np.ndarray:
        out = np.zeros(NU)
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
