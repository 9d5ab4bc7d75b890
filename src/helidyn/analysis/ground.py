"""Starting on the ground: the helicopter at rest on its skids (extension, not in the paper).

:func:`on_ground` places the aircraft level on flat ground with the skids
just touching, rotor at its governed speed, collective full down and the
other controls centred, and lets it settle (fixed-step RK4) until it is at
rest.  It needs a helicopter built with ``ground_contact=True``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from helidyn.integrate.rk4 import rk4
from helidyn.model import state
from helidyn.model.helicopter import Helicopter
from helidyn.model.indices import P_CP0_Z, P_GROUND_ELEV, P_GROUND_ON, P_PE0, STATE_NAMES, X_PGAS, X_R, X_U


@dataclass
class GroundStart:
    success: bool
    message: str
    x: np.ndarray
    u: np.ndarray
    helicopter: Helicopter
    settle_time: float


def on_ground(heli: Helicopter, heading=0.0, controls=None, settle_time=8.0, dt=0.005, tol=1e-3) -> GroundStart:
    """Rest state on the skids.  ``controls`` default: collective full down, cyclic and pedals centred."""
    if heli.prm[P_GROUND_ON] < 0.5:
        raise ValueError("on_ground needs a helicopter with ground contact: load_helicopter(ground_contact=True)")
    u = heli.controls() if controls is None else np.asarray(controls, dtype=float)
    lowest = max(heli.prm[P_CP0_Z + 3 * k] for k in range(4))  # deepest point below the c.g., ft
    x = heli.state(psi=heading, altitude=heli.prm[P_GROUND_ELEV] + lowest)
    # the engine delivers the flat-pitch power: start the gas generator at the power required
    h = heli.with_parameters(heli.prm.copy())
    out = h.outputs(x, u)
    h.prm[P_PE0] = out["p_req"]
    x[X_PGAS] = out["p_req"]
    r = rk4(h.derivatives, x, settle_time, dt, u=u, names=STATE_NAMES, limits=state.RUNAWAY_LIMITS)
    xf = r.x[-1].copy()
    speed = float(np.max(np.abs(xf[X_U : X_R + 1])))
    ok = r.success and speed < tol
    msg = (
        "at rest on the ground"
        if ok
        else (r.message if not r.success else f"not settled after {settle_time} s: largest velocity/rate {speed:.3g}")
    )
    h.prm[P_PE0] = h.outputs(xf, u)["p_req"]
    xf[X_PGAS] = h.prm[P_PE0]
    return GroundStart(ok, msg, xf, u, h, settle_time)
