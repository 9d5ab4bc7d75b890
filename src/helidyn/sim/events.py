"""Scheduled events of a simulation run: SCAS engage/disengage and turbulence on/off at given times.

An event is a ``(t, fire)`` pair; :func:`helidyn.sim.run.simulate` calls ``fire(ctx)`` at the first
step at or after ``t`` with the run's :class:`RunContext` (its own parameter vector and turbulence).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from helidyn.model.indices import P_SCAS_AXIS, P_SCAS_ON
from helidyn.model.layout import COCKPIT_CONTROLS


@dataclass
class RunContext:
    """What an event may change during a run: the run's own parameter vector and turbulence."""

    prm: np.ndarray
    turbulence: object
    t: float = 0.0


def scas_switch(t, on=True, axes=None):
    """Event: engage/disengage the SCAS (all axes, or ``axes={"ped": False}``) at time ``t``."""

    def fire(ctx):
        ctx.prm[P_SCAS_ON] = 1.0 if on else 0.0
        for name, flag in (axes or {}).items():
            ctx.prm[P_SCAS_AXIS + COCKPIT_CONTROLS.index(name)] = 1.0 if flag else 0.0

    return (float(t), fire)


def turbulence_switch(t, on=True):
    """Event: switch the turbulence on or off at time ``t``."""

    def fire(ctx):
        if ctx.turbulence is None:
            raise ValueError("turbulence_switch: the run has no turbulence")
        ctx.turbulence.enabled = bool(on)

    return (float(t), fire)
