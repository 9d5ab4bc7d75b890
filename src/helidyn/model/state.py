"""The helicopter state vector: helpers over the layout of :mod:`helidyn.model.layout`.

The layout itself (every state with its unit, symbol and paper reference) is written once, in
:data:`helidyn.model.layout.STATES`; the index constants (``X_U``, ``X_Q0``, ``X_OMEGA``, ...) are
generated into :mod:`helidyn.model.indices`.  This module adds name-based look-ups and the
divergence limits of a run.

The SCAS states (Fig. 4 of the paper with the usual actuator and washout additions) have zero
derivative when the SCAS is not engaged.  The controls vector ``u`` holds the four cockpit controls
(in) and the throttle switch, optionally followed by the six gust components (air-mass velocity in
body axes, ft/s, and air-mass rotation rates, rad/s; :mod:`helidyn.environment.turbulence`), which
the derivative function reads when ``u`` has ``NU_GUST`` entries.
"""

from __future__ import annotations

import numpy as np

from helidyn.model.indices import NX, STATE_NAMES, STATE_UNITS
from helidyn.model.layout import CONTACTS, FEEDBACK_STATES, FEEDBACK_UNITS

__all__ = [
    "CONTACTS",
    "FEEDBACK_STATES",
    "FEEDBACK_UNITS",
    "INDEX",
    "RUNAWAY",
    "RUNAWAY_LIMITS",
    "describe",
    "index",
    "to_dict",
]

INDEX = {n: i for i, n in enumerate(STATE_NAMES)}

# Limits beyond which a simulation is declared divergent ("runaway"): far outside
# anything a helicopter can fly, so they only catch numerical blow-up.
RUNAWAY = {
    "u": 1000.0,
    "v": 1000.0,
    "w": 1000.0,  # ft/s (about 590 kt)
    "p": 20.0,
    "q": 20.0,
    "r": 20.0,  # rad/s (over 1100 deg/s)
    "a0": 1.0,
    "a1s": 1.0,
    "b1s": 1.0,  # rad: flapping of 57 deg means the model is broken
    "a0_dot": 200.0,
    "a1s_dot": 200.0,
    "b1s_dot": 200.0,
    "omega": 1.0e3,
    "p_gas": 1.0e5,
}
RUNAWAY_LIMITS = np.full(NX, np.inf)
for _n, _v in RUNAWAY.items():
    RUNAWAY_LIMITS[INDEX[_n]] = _v


def index(name: str) -> int:
    """Index of a state by name (raises KeyError listing the names)."""
    try:
        return INDEX[name]
    except KeyError:
        raise KeyError(f"unknown state {name!r}; states are: {', '.join(STATE_NAMES)}") from None


def to_dict(x) -> dict:
    """State vector as an ordered ``{name: value}`` dict."""
    return {n: float(x[i]) for i, n in enumerate(STATE_NAMES)}


def describe(i: int) -> str:
    return f"{STATE_NAMES[i]} [{STATE_UNITS[i]}]"
