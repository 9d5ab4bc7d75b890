"""Scheduled events of a simulation run: SCAS engage/disengage and turbulence on/off at given times.

An event is a ``(t, fire)`` pair: at the first step at or after ``t`` the run applies it.  The
built-in events are :class:`Event` pairs that also carry what they do as data (``settings``: which
slot of the run's parameter vector gets which value, slot -1 being the turbulence switch), which
the compiled loop (:mod:`helidyn.integrate.loop`) reads; ``fire(ctx)`` does the same to a
:class:`RunContext` in the reference loop.  Any other ``(t, fire)`` pair runs the reference loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from helidyn.integrate.loop import EVENT_TURBULENCE
from helidyn.model.indices import P_SCAS_AXIS, P_SCAS_ON
from helidyn.model.layout import COCKPIT_CONTROLS


@dataclass
class RunContext:
    """What an event may change during a run: the run's own parameter vector and turbulence."""

    prm: np.ndarray
    turbulence: object
    t: float = 0.0


class Event(tuple):
    """A ``(t, fire)`` pair with its effect as data: ``settings`` ((slot, value), ...) applied in
    order; ``turbulence`` True/False when it switches the turbulence, else None."""

    settings: tuple
    turbulence: bool | None

    def __new__(cls, t, settings, turbulence=None):
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"event time {t!r} s: must be a finite number")
        settings = tuple((int(s), float(v)) for s, v in settings)

        def fire(ctx):
            for slot, value in settings:
                if slot == EVENT_TURBULENCE:
                    if ctx.turbulence is None:
                        raise ValueError("turbulence_switch: the run has no turbulence")
                    ctx.turbulence.enabled = value > 0.5
                else:
                    ctx.prm[slot] = value

        self = super().__new__(cls, (t, fire))
        self.settings = settings
        self.turbulence = turbulence
        return self


def scas_switch(t, on=True, axes=None):
    """Event: engage/disengage the SCAS (all axes, or ``axes={"ped": False}``) at time ``t``."""
    settings = [(P_SCAS_ON, 1.0 if on else 0.0)]
    for name, flag in (axes or {}).items():
        if name not in COCKPIT_CONTROLS:
            raise ValueError(f"scas_switch: unknown axis {name!r}; axes are {', '.join(COCKPIT_CONTROLS)}")
        settings.append((P_SCAS_AXIS + COCKPIT_CONTROLS.index(name), 1.0 if flag else 0.0))
    return Event(t, settings)


def turbulence_switch(t, on=True):
    """Event: switch the turbulence on or off at time ``t``."""
    return Event(t, [(EVENT_TURBULENCE, 1.0 if on else 0.0)], turbulence=bool(on))
