"""Piloted real-time flight: ``helidyn fly`` and ``helidyn replay``.

Wires the pieces together: a :class:`~helidyn.model.helicopter.Helicopter`
with the ground extensions on (skid contact, ground effect), a start on the
ground or from a trim, a pilot source (:mod:`helidyn.realtime.pilots`: joystick,
keyboard, FlightGear's controls, the JSON protocol, or none), the
:class:`~helidyn.realtime.loop.RealtimeLoop` at 100 Hz, FlightGear visuals
through its native FDM protocol (:mod:`helidyn.io.flightgear`), a live status
line, and a recording of every frame (:mod:`helidyn.realtime.recording`) that
``helidyn replay`` re-simulates bit for bit.

FlightGear, on the same machine, started as an external-FDM image generator::

    fgfs --aircraft=ufo --fdm=external --native-fdm=socket,in,60,,5550,udp \\
         --lat=37.6189 --lon=-122.3750 --altitude=13 --heading=0

and, to fly with FlightGear's own joystick set-up, add
``--native-ctrls=socket,out,60,127.0.0.1,5551,udp`` and run
``helidyn fly --input flightgear``.  The geodetic origin of helidyn's local
frame is ``--origin LAT,LON,ALT_FT`` (default near KSFO, as above).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from helidyn.model import state
from helidyn.model.indices import (
    P_MASS,
    STATE_NAMES,
    X_OMEGA,
    X_P,
    X_Q,
    X_Q0,
    X_Q3,
    X_R,
    X_THROTTLE,
    X_U,
    X_V,
    X_W,
    X_XN,
    X_YE,
    X_ZD,
)
from helidyn.model.rigid_body import euler_from_quat
from helidyn.units import KT_PER_FPS


def fdm_state(heli, x, u):
    """The FlightGear state description of a model state (helidyn.io.flightgear.FDMState)."""
    from helidyn.io.flightgear import FDMState

    out = heli.outputs(x, u)
    phi, theta, psi = euler_from_quat(*x[X_Q0 : X_Q3 + 1])
    p, q, r = x[X_P], x[X_Q], x[X_R]
    # Euler-angle rates (what FlightGear's fields mean), from the body rates
    phid = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(theta)
    thetad = q * math.cos(phi) - r * math.sin(phi)
    psid = (q * math.sin(phi) + r * math.cos(phi)) / max(math.cos(theta), 1e-6)
    xd = heli.derivatives(0.0, x, u)
    m = heli.prm[P_MASS]
    # specific force at the c.g. (what an accelerometer reads), body axes
    ax, ay, az = out["total_X"] / m, out["total_Y"] / m, out["total_Z"] / m
    return FDMState(
        north_ft=x[X_XN],
        east_ft=x[X_YE],
        down_ft=x[X_ZD],
        phi_rad=phi,
        theta_rad=theta,
        psi_rad=psi,
        alpha_rad=out["alpha"],
        beta_rad=out["beta"],
        phi_dot_rps=phid,
        theta_dot_rps=thetad,
        psi_dot_rps=psid,
        airspeed_kt=out["vair"] * KT_PER_FPS,
        v_north_fps=xd[X_XN],
        v_east_fps=xd[X_YE],
        v_down_fps=xd[X_ZD],
        u_fps=x[X_U],
        v_fps=x[X_V],
        w_fps=x[X_W],
        ax_pilot_fps2=ax,
        ay_pilot_fps2=ay,
        az_pilot_fps2=az,
        rotor_rpm=x[X_OMEGA] * 60.0 / (2.0 * math.pi),
        engine_running=x[X_THROTTLE] > 0.5,
    )


def _pilot(kind, heli, initial, mapping=None, host="127.0.0.1", port=None):
    from helidyn.realtime import pilots as PL

    if kind == "none":
        fixed = np.array(initial, dtype=float)
        return lambda t, x: fixed
    if kind == "keyboard":
        return PL.KeyboardPilot(heli.aircraft, initial=initial)
    if kind == "joystick":
        if mapping is None:
            raise ValueError("--input joystick needs --mapping FILE (a TOML axis/button mapping)")
        return PL.JoystickPilot(mapping, heli.aircraft, initial=initial)
    if kind == "flightgear":
        kw = {} if port is None else {"port": port}
        return PL.FlightGearPilot(heli.aircraft, initial=initial, host=host, **kw)
    if kind == "json":
        kw = {} if port is None else {"port": port}
        return PL.JsonPilot(heli.aircraft, initial=initial, host=host, **kw)
    raise ValueError(f"--input {kind!r}: allowed none, keyboard, joystick, flightgear, json")


def fly(
    *,
    heli=None,
    start="ground",
    speed=0.0,
    altitude=0.0,
    duration=math.inf,
    rate_hz=100.0,
    input_kind="none",
    mapping=None,
    input_port=None,
    fg_host=None,
    fg_port=5550,
    origin=None,
    record=None,
    status=True,
    clock=None,
    out=sys.stdout,
):
    """Fly in real time.  Returns the loop (its ``stats``, final state) after ``duration`` s or a stop."""
    from helidyn.analysis.ground import on_ground
    from helidyn.analysis.trim import trim
    from helidyn.config.loader import load_aircraft
    from helidyn.io.flightgear import DEFAULT_ORIGIN, FlightGearSender
    from helidyn.model.helicopter import Helicopter
    from helidyn.realtime.loop import RealtimeLoop, every
    from helidyn.realtime.recording import FlightRecorder

    heli = heli or Helicopter(load_aircraft(), ground_contact=True, ground_effect=True)
    if start == "ground":
        g = on_ground(heli)
        if not g.success:
            raise ValueError(f"cannot start on the ground: {g.message}")
        h, x0, u0, tr = g.helicopter, g.x, g.u, None
    else:
        tr = trim(heli, airspeed=speed, altitude=altitude)
        if not tr.success:
            raise ValueError(tr.summary())
        h, x0, u0 = tr.helicopter, tr.x.copy(), tr.u.copy()
        h.reset_ground_anchors(x0)
    src = _pilot(input_kind, h, u0, mapping, port=input_port)
    sinks = []
    sender = None
    if fg_host:
        sender = FlightGearSender(host=fg_host, port=fg_port, origin=origin or DEFAULT_ORIGIN)
        sinks.append(every(max(1, int(round(rate_hz / 60.0))), lambda f: sender.send(fdm_state(h, f.x, f.u))))
    if status:

        def show(f):
            o = h.outputs(f.x, f.u)
            phi, th, psi = (math.degrees(a) for a in euler_from_quat(*f.x[X_Q0 : X_Q3 + 1]))
            st = loop.stats
            out.write(
                f"\r t {f.t:7.2f} s  alt {-f.x[X_ZD]:7.1f} ft  IAS {o['vair'] * KT_PER_FPS:5.1f} kt  "
                f"pitch {th:5.1f}  roll {phi:5.1f}  hdg {psi % 360:5.1f} deg  power {o['p_req']:5.0f} hp  "
                f"rpm {f.x[X_OMEGA] * 30 / math.pi:5.1f}  step {1e6 * st.step_time_max:4.0f} us max  "
                f"misses {st.deadline_misses}{'  PAUSED' if f.paused else ''}"
            )
            out.flush()

        sinks.append(every(max(1, int(rate_hz // 4)), show))

    def commands(f):
        # keyboard pause/reset keys (KeyboardPilot.commands)
        cmds = getattr(src, "commands", None)
        while cmds:
            c = cmds.pop(0)
            if c == "pause":
                loop.toggle_pause()
            elif c == "reset":
                loop.reset()

    sinks.append(commands)
    rec = None
    if record is not None:
        Path(record).parent.mkdir(parents=True, exist_ok=True)
        rec = FlightRecorder(
            record,
            x0=x0,
            dt=1.0 / rate_hz,
            u0=u0,
            helicopter=h,
            trim=tr,
            metadata={"start": start, "input": input_kind},
        )
    loop = RealtimeLoop(
        h.derivatives,
        x0,
        u0,
        rate_hz=rate_hz,
        input_source=src,
        sinks=sinks,
        clock=clock,
        recorder=rec,
        names=STATE_NAMES,
        limits=state.RUNAWAY_LIMITS,
    )
    try:
        loop.run(duration)
    except KeyboardInterrupt:
        pass
    finally:
        if rec is not None:
            rec.close()
            import json

            stats_path = Path(record).with_suffix(".stats.json")
            st = loop.stats
            stats_path.write_text(
                json.dumps(
                    {k: (v if isinstance(v, (int, float, str)) else str(v)) for k, v in vars(st).items()},
                    indent=1,
                    default=str,
                )
            )
        if sender is not None:
            sender.close()
        if hasattr(src, "close"):
            src.close()
        if status:
            out.write("\n")
    return loop
