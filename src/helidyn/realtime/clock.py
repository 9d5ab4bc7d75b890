"""Clocks for the real-time loop: what it needs from one, the real one and a manual one.

:class:`~helidyn.realtime.loop.RealtimeLoop` is paced to an injected clock: any object
with ``now() -> float`` (s, monotonic) and ``sleep(seconds)`` (:class:`Clock`).
:class:`SystemClock` is the real clock (the loop's default); :class:`ManualClock` is one
whose time moves only when the loop sleeps or the caller advances it, for deterministic
runs and tests that do not depend on wall time.
"""

from __future__ import annotations

import time
from typing import Protocol

__all__ = ["Clock", "SystemClock", "ManualClock"]


class Clock(Protocol):
    """What the loop needs from a clock: monotonic seconds and a way to wait."""

    def now(self) -> float:  # pragma: no cover - protocol
        ...

    def sleep(self, seconds: float) -> None:  # pragma: no cover - protocol
        ...


class SystemClock:
    """The real clock: :func:`time.perf_counter` (s) and :func:`time.sleep`.

    ``perf_counter`` is monotonic and has sub-microsecond resolution on all major
    platforms.  ``time.sleep`` overshoots by up to about a millisecond on a desktop OS
    (Python 3.11 uses high-resolution timers on Windows as well); the loop tolerates
    that because it schedules from absolute slot times, so overshoot never accumulates.
    """

    def now(self) -> float:
        return time.perf_counter()

    def sleep(self, seconds: float) -> None:
        if seconds > 0.0:
            time.sleep(seconds)


class ManualClock:
    """A clock whose time moves only when the loop sleeps or the caller advances it.

    For running the real-time loop deterministically and as fast as the
    computer allows (offline runs of piloted scripts, tests): the loop sees
    every frame on time.  ``sleeps`` lists the waits the loop asked for.
    """

    def __init__(self, t: float = 0.0):
        self.t = float(t)
        self.sleeps: list[float] = []

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.t += max(seconds, 0.0)

    def advance(self, seconds: float) -> None:
        """Let time pass without the loop (a stall, a slow frame)."""
        self.t += seconds
