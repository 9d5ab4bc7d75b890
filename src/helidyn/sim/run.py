"""Simulation runs: the nonlinear model from a trim (or any state) with pilot inputs.

:func:`simulate` composes the pieces of a run: the control history (:mod:`helidyn.sim.inputs`), the
environment (turbulence and wind, :mod:`helidyn.environment`), scheduled events
(:mod:`helidyn.sim.events`), the one RK4 (:mod:`helidyn.integrate.rk4`, compiled in
:mod:`helidyn.integrate.batch`) and the history (:mod:`helidyn.sim.history`).  With ``output_dir``
the history is streamed to CSV (:mod:`helidyn.io.tables`, flushed every ``flush_every`` steps) with
a JSON metadata file beside it, so an interrupted run (Ctrl-C, SIGTERM) leaves a valid partial CSV;
the result then says ``interrupted``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from helidyn.integrate.batch import run_compiled
from helidyn.integrate.rk4 import check_state, rk4_step
from helidyn.io.tables import CsvStream, write_json
from helidyn.model.assembly import derivatives_core, derivatives_state
from helidyn.model.controls import travel_ranges
from helidyn.model.helicopter import Helicopter
from helidyn.model.indices import (
    D_WIND_U,
    NDIAG,
    NU,
    NU_GUST,
    NX,
    P_SCAS_ON,
    P_WIND_D,
    P_WIND_N,
    STATE_NAMES,
    U_GUST,
    X_U,
    X_ZD,
)
from helidyn.model.state import RUNAWAY_LIMITS
from helidyn.sim.events import RunContext
from helidyn.sim.history import TimeHistory, block, columns, row
from helidyn.sim.interrupt import StopFlag

__all__ = ["linear_response", "simulate"]


def simulate(
    start: Any,
    duration: float,
    *,
    inputs: Any = None,
    helicopter: Helicopter | None = None,
    dt: float = 0.01,
    controls: Any = None,
    clamp_to_travel: bool = True,
    output_dir: Any = None,
    name: str = "run",
    flush_every: int = 50,
    progress: Any = None,
    meta: dict | None = None,
    turbulence: Any = None,
    wind: Any = None,
    ground_elevation: float = 0.0,
    events: Any = (),
    _force_python: bool = False,
) -> TimeHistory:
    """Simulate the nonlinear model.

    ``start``: a successful :class:`~helidyn.analysis.trim.TrimResult` (state,
    controls and helicopter taken from it) or a state vector (then give
    ``helicopter`` and ``controls``).  ``inputs``: a
    :class:`~helidyn.sim.inputs.ControlInputs` (increments in inches added to
    the trim controls), any ``f(t) -> 4-vector``, or None (fixed controls).
    Cockpit controls are clipped to their travel when ``clamp_to_travel``
    (the result's meta counts the clipped samples).

    ``turbulence``: a :class:`~helidyn.environment.turbulence.DrydenTurbulence`
    (its ``dt`` must equal the run's); its gusts are drawn once per step at the
    current airspeed and height above ``ground_elevation`` and held over the
    step.  ``wind``: a function ``h_agl -> (north, east, down)`` of the mean
    wind (ft/s, velocity of the air), e.g. a log profile from
    :func:`helidyn.environment.wind.mean_wind_ned`; evaluated once per step.
    ``events``: ``(t, fire)`` pairs (:func:`~helidyn.sim.events.scas_switch`,
    :func:`~helidyn.sim.events.turbulence_switch`) applied at the first step at or after ``t``.
    The run works on its own copy of the parameter vector.

    Without turbulence, wind profile and events the run uses the compiled loop
    of :mod:`helidyn.integrate.batch` (identical numbers, far faster).
    """
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration = {duration!r} s: must be a finite number > 0")
    if not (dt > 0 and math.isfinite(dt) and dt <= duration):
        raise ValueError(f"dt = {dt!r} s: must be > 0 and not longer than the duration")
    if hasattr(start, "success"):
        if not start.success:
            raise ValueError(f"cannot start from a failed trim: {start.message}")
        heli = helicopter or start.helicopter
        x0 = start.x.copy()
        u0 = start.u.copy() if controls is None else np.asarray(controls, dtype=float)
        trim_info = {"condition": start.condition.describe(), "controls_in": start.controls_in}
    else:
        if helicopter is None or controls is None:
            raise ValueError("starting from a state vector needs helicopter= and controls=")
        heli, x0, u0 = helicopter, np.asarray(start, dtype=float).copy(), np.asarray(controls, dtype=float)
        trim_info = None
    if x0.shape != (NX,) or u0.shape != (NU,):
        raise ValueError(f"state must have {NX} and controls {NU} entries")
    lo = np.array([r[0] for r in travel_ranges(heli.aircraft)])
    hi = np.array([r[1] for r in travel_ranges(heli.aircraft)])
    n = int(round(duration / dt))
    cols = columns()
    data = np.zeros(n + 1, dtype=[(c, "f8") for c in cols])

    prm = heli.prm.copy()
    if turbulence is not None and abs(turbulence.dt - dt) > 1e-12 * dt:
        raise ValueError(f"turbulence dt = {turbulence.dt} s differs from the run's dt = {dt} s")
    ctx = RunContext(prm, turbulence)
    pending = sorted(events, key=lambda e: e[0])
    gust = np.zeros(6)
    xd = np.empty(NX)
    dg = np.empty(NDIAG)
    clipped = 0

    def controls_at(t):
        nonlocal clipped
        u = np.zeros(NU_GUST) if turbulence is not None else np.zeros(NU)
        u[:NU] = u0[:NU]
        if turbulence is not None:
            u[U_GUST:] = gust
        if inputs is not None:
            u[:4] += np.asarray(inputs(t), dtype=float).reshape(4)
        if clamp_to_travel:
            c = np.clip(u[:4], lo, hi)
            if np.any(c != u[:4]):
                clipped += 1
            u[:4] = c
        return u

    info = {
        "aircraft": heli.aircraft.name,
        "aircraft_source": heli.aircraft.source_file,
        "options": heli.options,
        "dt_s": dt,
        "duration_s": duration,
        "integrator": "rk4 (fixed step)",
        "trim": trim_info,
        "scas": None
        if heli.scas is None
        else {"name": heli.scas.name, "source": heli.scas.source, "engaged": bool(prm[P_SCAS_ON] > 0.5)},
        "turbulence": None
        if turbulence is None
        else {
            "seed_entropy": str(getattr(turbulence.seed_sequence, "entropy", None)),
            "severity": getattr(turbulence, "_severity", None),
            "w20_fps": getattr(turbulence, "_w20", None),
            "b_ft": turbulence.b_ft,
            "enabled": turbulence.enabled,
        },
        "events": [e[0] for e in events],
        **(meta or {}),
    }
    csv_path = json_path = None
    stream = None
    if output_dir is not None:
        from helidyn import __version__

        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv_path, json_path = str(out / f"{name}.csv"), str(out / f"{name}.json")
        info["helidyn_version"] = __version__
        info["columns"] = list(cols)
        write_json(json_path, info)
        stream = CsvStream(csv_path, cols)

    def state_derivative(t, xs, u):  # the RK4 stages 2-4 of the Python path
        out = np.empty(NX)
        derivatives_state(t, xs, u, prm, out, dg)
        return out

    x = x0.copy()
    t = 0.0
    success, message = True, "completed"
    last = 0
    fast = turbulence is None and wind is None and not pending and not _force_python
    try:
        with StopFlag() as flag:
            if fast:
                # the compiled RK4 (bit-identical to the Python path below) in chunks, so the CSV grows
                # as the run goes and a signal stops it between chunks
                tgrid = np.arange(n + 1) * dt
                ctl = np.array([controls_at(ti) for ti in tgrid])
                k0 = 0
                chunk = max(int(flush_every), 1) * 20
                while k0 < n:
                    k1_ = min(k0 + chunk, n)
                    xs, dgs, done = run_compiled(prm, x, ctl[k0 : k1_ + 1], dt)
                    m = done + 1
                    rows = block(tgrid[k0 : k0 + m], xs[:m], ctl[k0 : k0 + m], dgs[:m])
                    # the chunk's first row repeats the previous chunk's last one
                    start_row = 0 if k0 == 0 else 1
                    for r in rows[start_row:]:
                        data[k0 + start_row] = tuple(r)
                        if stream is not None:
                            stream.write(r)
                        start_row += 1
                    last = k0 + m - 1
                    if stream is not None:
                        stream.flush()
                    if progress is not None:
                        progress(last * dt, duration)
                    if done < k1_ - k0:
                        xbad = xs[done + 1]
                        msg = check_state((k0 + done + 1) * dt, xbad, STATE_NAMES, RUNAWAY_LIMITS)
                        success = False
                        message = f"simulation diverged: {msg}; the history up to t = {last * dt:.3f} s is kept"
                        break
                    x = xs[m - 1].copy()
                    k0 = k1_
                    if flag.stop:
                        # also when the signal came during the last chunk: the caller asked to stop
                        success, message = False, f"interrupted at t = {last * dt:.3f} s"
                        break
            else:
                k = -1
                while k < n:
                    k += 1
                    t = k * dt
                    ctx.t = t
                    while pending and pending[0][0] <= t + 1e-9 * dt:
                        pending.pop(0)[1](ctx)
                    if wind is not None or turbulence is not None:
                        h_agl = max(-x[X_ZD] - ground_elevation, 0.0)
                        if wind is not None:
                            prm[P_WIND_N : P_WIND_D + 1] = wind(h_agl)
                        if turbulence is not None:
                            # speed relative to the mean air mass (no gust: no algebraic loop)
                            derivatives_core(t, x, u0[:NU], prm, xd, dg)
                            v_mean = math.sqrt(sum((x[X_U + i] - dg[D_WIND_U + i]) ** 2 for i in range(3)))
                            gust[:] = turbulence.step(v_mean, max(h_agl, 10.0))
                    u = controls_at(t)
                    derivatives_core(t, x, u, prm, xd, dg)
                    data[k] = tuple(row(t, x, u, dg))
                    last = k
                    if stream is not None:
                        stream.write(data[k])
                        if k % flush_every == 0:
                            stream.flush()
                    if progress is not None and k % 100 == 0:
                        progress(t, duration)
                    if k == n:
                        break
                    if flag.stop:
                        success, message = False, f"interrupted at t = {t:.3f} s"
                        break
                    # the one RK4 with the controls held over the step; stage 1 is the evaluation above
                    xn = rk4_step(state_derivative, t, x, u, dt, k1=xd.copy())
                    msg = check_state(t + dt, xn, STATE_NAMES, RUNAWAY_LIMITS)
                    if msg:
                        success = False
                        message = f"simulation diverged: {msg}; the history up to t = {t:.3f} s is kept"
                        break
                    x = xn
    finally:
        if stream is not None:
            stream.close()
    data = data[: last + 1]
    info.update(
        {"success": success, "message": message, "clipped_control_samples": clipped, "t_end_s": float(data["t"][-1])}
    )
    if json_path is not None:
        write_json(json_path, info)
    return TimeHistory(data, success, message, info, csv_path, json_path)


def linear_response(lm, history: TimeHistory, inputs):
    """The linear model's response to the same inputs at the history's time points.

    Returns ``{state: trim value + perturbation}`` for the linear model's states.
    """
    t = history.t
    du = (
        np.array([np.asarray(inputs(ti), dtype=float).reshape(4) for ti in t])
        if inputs is not None
        else np.zeros((len(t), 4))
    )
    y = lm.simulate(t, du)
    return {s: lm.x0[i] + y[:, i] for i, s in enumerate(lm.states)}
