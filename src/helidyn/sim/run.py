"""Simulation runs: the nonlinear model from a trim (or any state) with pilot inputs.

:func:`simulate` composes the pieces of a run: the control history (:mod:`helidyn.sim.inputs`,
evaluated as arrays), the environment (turbulence and wind, :mod:`helidyn.environment`), scheduled
events (:mod:`helidyn.sim.events`), the compiled loop (:mod:`helidyn.integrate.loop`, the one RK4
of :mod:`helidyn.integrate.rk4`) and the output (:mod:`helidyn.sim.output`: columns, rate, file,
memory).  With ``output_dir`` the history is streamed to CSV or Parquet a block at a time with a
JSON metadata file beside it, so an interrupted run (Ctrl-C, SIGTERM) leaves a valid partial file;
the result then says ``interrupted``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from helidyn.environment.wind import WindProfile
from helidyn.integrate.envelope import (
    INSIDE,
    Envelope,
    describe_violation,
    envelope_check,
    lowest_point_depth,
    outcome_of,
    violation,
)
from helidyn.integrate.loop import (
    DIVERGED,
    ENV_GROUND,
    ENV_H_MAX,
    ENV_H_MIN,
    ENV_TURBULENCE,
    ENV_WIND_FROM,
    ENV_WIND_LOG,
    ENV_WIND_SPEED,
    ENV_Z0,
    N_ENV,
    OUTSIDE,
    run_chunk,
)
from helidyn.integrate.rk4 import check_state, rk4_step
from helidyn.io.tables import write_json
from helidyn.model.assembly import as_core_array, derivatives_core, derivatives_state, mean_air_speed
from helidyn.model.controls import travel_ranges
from helidyn.model.helicopter import Helicopter
from helidyn.model.indices import (
    NDIAG,
    NDIAG_PUBLIC,
    NU,
    NU_GUST,
    NX,
    P_GROUND_ELEV,
    P_SCAS_ON,
    P_WIND_D,
    P_WIND_N,
    STATE_NAMES,
    U_GUST,
    U_THROTTLE,
    X_ZD,
)
from helidyn.model.state import RUNAWAY_LIMITS
from helidyn.quantity import Quantity, as_optional_quantity, as_quantity
from helidyn.sim.events import RunContext
from helidyn.sim.history import TimeHistory
from helidyn.sim.inputs import ControlInputs, Input
from helidyn.sim.interrupt import StopFlag
from helidyn.sim.output import FORMATS, HistorySink, select_columns

__all__ = ["linear_response", "simulate"]


def _event_steps(events, dt):
    """Events sorted by time with the step each fires at: the first k with t_event <= k dt + 1e-9 dt
    (the test of the reference loop, evaluated the same way)."""
    out = []
    for e in sorted(events, key=lambda e: e[0]):
        te = float(e[0])
        k = max(0, math.ceil((te - 1e-9 * dt) / dt))
        while k > 0 and te <= (k - 1) * dt + 1e-9 * dt:
            k -= 1
        while not te <= k * dt + 1e-9 * dt:
            k += 1
        out.append((k, e))
    return out


def _output_every(output_every, output_rate_hz, dt):
    if output_rate_hz is not None:
        if output_every not in (None, 1):
            raise ValueError("give output_every or output_rate_hz, not both")
        r = float(output_rate_hz)
        if not (r > 0 and math.isfinite(r)):
            raise ValueError(f"output rate {output_rate_hz!r} Hz: must be a finite number > 0")
        steps = 1.0 / (r * dt)
        every = int(round(steps))
        if every < 1 or abs(steps - every) > 1e-6 * steps:
            raise ValueError(
                f"output rate {r:g} Hz: must divide the step rate {1.0 / dt:g} Hz into whole steps "
                f"(e.g. {1.0 / dt:g}, {0.5 / dt:g} or {0.1 / dt:g} Hz)"
            )
        return every
    every = 1 if output_every is None else output_every
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"output_every = {output_every!r}: must be an integer >= 1 (steps)")
    return int(every)


def simulate(
    start: Any,
    duration: Quantity,
    *,
    inputs: Any = None,
    helicopter: Helicopter | None = None,
    dt: Quantity = 0.01,
    controls: Any = None,
    clamp_to_travel: bool = True,
    output_dir: Any = None,
    name: str = "run",
    flush_every: int = 50,
    progress: Any = None,
    meta: dict | None = None,
    turbulence: Any = None,
    wind: Any = None,
    ground_elevation: Quantity | None = None,
    envelope: Envelope | None = None,
    events: Any = (),
    output_every: int | None = None,
    output_rate_hz: Quantity | None = None,
    columns: Any = None,
    output_format: str = "csv",
    in_memory: bool | None = None,
    _force_python: bool = False,
) -> TimeHistory:
    """Simulate the nonlinear model.

    ``duration`` and ``dt`` (s), ``ground_elevation`` (ft) and ``output_rate_hz`` (Hz): numbers in
    those units or strings with a unit (``simulate(tr, "6s", dt="0.01s", ground_elevation="100m")``).

    ``start``: a successful :class:`~helidyn.analysis.trim.TrimResult` (state,
    controls and helicopter taken from it) or a state vector (then give
    ``helicopter`` and ``controls``).  ``inputs``: a
    :class:`~helidyn.sim.inputs.ControlInputs` (increments in inches added to
    the trim controls; its ``throttle`` input moves the engine's switch, e.g.
    :func:`~helidyn.sim.inputs.engine_failure`), any ``f(t) -> 4-vector``, or None (fixed controls).
    Cockpit controls are clipped to their travel when ``clamp_to_travel``
    (the result's meta counts the clipped samples).

    ``turbulence``: a :class:`~helidyn.environment.turbulence.DrydenTurbulence`
    (its ``dt`` must equal the run's); its gusts are drawn once per step at the
    current airspeed relative to the mean air mass and height above the ground and held
    over the step.  ``wind``: the mean wind, a :class:`~helidyn.environment.wind.WindProfile` or any
    function ``h_agl -> (north, east, down)`` (ft/s, velocity of the air); evaluated once per step.
    ``events``: ``(t, fire)`` pairs (:func:`~helidyn.sim.events.scas_switch`,
    :func:`~helidyn.sim.events.turbulence_switch`) applied at the first step at or after ``t``.
    The run works on its own copy of the parameter vector.

    Output: a row every ``output_every`` steps (or at ``output_rate_hz``, which must divide the
    step rate) and at the last step; ``columns`` selects columns (names or groups,
    :func:`helidyn.sim.output.select_columns`).  With ``output_dir`` the rows go to
    ``<name>.csv`` (or ``.parquet`` with ``output_format="parquet"``, which needs pyarrow) a block
    at a time, with ``<name>.json`` beside it; ``in_memory`` keeps them in memory too (default:
    unless that would exceed 64 MB), otherwise the returned history reads its file when asked.

    The run ends early, keeping its history, when the state leaves the flight envelope
    (``envelope``, an :class:`~helidyn.integrate.envelope.Envelope`; default: the terrain at the
    helicopter's ground elevation, the atmosphere's range, rotor speed 50-130 %, 300 kt, -4..8 g,
    360 deg/s): the result's ``outcome`` is then ``ground impact`` or ``envelope exceeded`` and its
    ``message`` names the limit.  Other outcomes: ``completed``, ``diverged`` (a non-finite or
    runaway state), ``interrupted``.  A history file that cannot be written (a full disk) raises
    ``OSError`` saying so; its JSON file then says ``"outcome": "failed"`` with the message.
    ``ground_elevation`` (ft): the terrain of this run (default the helicopter's, 0 ft unless set),
    also for ground contact, ground effect, and the height the wind and the turbulence see.  A start
    outside the envelope (e.g. below the terrain: a trim at 0 ft has its skids under a ground at
    0 ft) is refused; ``Envelope(ground=False)`` runs without a ground, as the paper's responses far
    from it.

    Every run goes through the compiled loop (:mod:`helidyn.integrate.loop`): the pilot's inputs
    are evaluated as arrays, the wind profile, the turbulence and the built-in events as data.
    Only a wind or an event given as an arbitrary Python function, or turbulence whose law
    lacks data at some height, runs the reference loop in Python (``_force_python`` forces it;
    the tests compare the two).
    """
    duration = as_quantity(duration, "time", "duration")  # a number (s) or a string with a unit ("6s")
    dt = as_quantity(dt, "time", "dt")
    ground_elevation = as_optional_quantity(ground_elevation, "length", "ground_elevation")
    output_rate_hz = as_optional_quantity(output_rate_hz, "frequency", "output_rate_hz")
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
    every = _output_every(output_every, output_rate_hz, dt)
    names = select_columns(columns)
    if output_format not in FORMATS:
        raise ValueError(f"output_format {output_format!r}: use one of {', '.join(FORMATS)}")
    n = int(round(duration / dt))
    prm = heli.prm.copy()
    envelope = Envelope() if envelope is None else envelope
    if not isinstance(envelope, Envelope):
        raise ValueError(f"envelope must be a helidyn.integrate.envelope.Envelope; got {envelope!r}")
    if ground_elevation is not None:
        if not math.isfinite(ground_elevation):
            raise ValueError(f"ground_elevation = {ground_elevation!r} ft: must be a finite number")
        prm[P_GROUND_ELEV] = float(ground_elevation)
    ground_elevation = float(prm[P_GROUND_ELEV])
    _check_start(x0, u0, prm, envelope)
    if turbulence is not None and abs(turbulence.dt - dt) > 1e-12 * dt:
        raise ValueError(f"turbulence dt = {turbulence.dt} s differs from the run's dt = {dt} s")
    scheduled = _event_steps(events, dt)
    if turbulence is None and any(getattr(e, "turbulence", None) is not None for _, e in scheduled):
        raise ValueError("turbulence_switch: the run has no turbulence")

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
        "wind": None if wind is None else repr(wind),
        "events": [e[0] for e in events],
        "terrain_ft": ground_elevation if envelope.ground else None,
        "envelope": envelope.describe(),
        "output": {"every_steps": every, "rate_hz": 1.0 / (every * dt), "format": output_format},
        **(meta or {}),
    }
    out_path = json_path = None
    if output_dir is not None:
        from helidyn import __version__

        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        out_path, json_path = str(out / f"{name}.{output_format}"), str(out / f"{name}.json")
        info["helidyn_version"] = __version__
        info["columns"] = list(names)
        write_json(json_path, info)
    sink = HistorySink(names, out_path, output_format, in_memory, n // every + 2, metadata=info)

    lo = np.array([r[0] for r in travel_ranges(heli.aircraft)])
    hi = np.array([r[1] for r in travel_ranges(heli.aircraft)])
    clipped = 0

    def pilot_controls(k_first, k_last):
        """Cockpit controls of steps k_first..k_last (rows), trim plus inputs, clipped to travel."""
        nonlocal clipped
        ts = np.arange(k_first, k_last + 1) * dt
        us = np.repeat(u0[None, :NU], len(ts), axis=0)
        if inputs is not None:
            if isinstance(inputs, (ControlInputs, Input)):
                du = inputs(ts)
                us[:, :4] += du.T if du.ndim == 2 else du[:, None]
            else:
                us[:, :4] += np.array([np.asarray(inputs(t), dtype=float).reshape(4) for t in ts])
        if isinstance(inputs, ControlInputs) and inputs.throttle is not None:  # the switch stays in 0..1
            us[:, U_THROTTLE] = np.clip(u0[U_THROTTLE] + inputs.throttle_increment(ts), 0.0, 1.0)
        if clamp_to_travel:
            c = np.clip(us[:, :4], lo, hi)
            clipped += int(np.count_nonzero(np.any(c != us[:, :4], axis=1)))
            us[:, :4] = c
        return us

    compiled = not _force_python and all(getattr(e, "settings", None) is not None for _, e in scheduled)
    compiled = compiled and (wind is None or isinstance(wind, WindProfile))
    tdata = turbulence.loop_data() if turbulence is not None else None
    compiled = compiled and (turbulence is None or tdata is not None)
    run = _run_compiled if compiled else _run_reference
    info["loop"] = "compiled" if compiled else "python (reference)"
    try:
        with StopFlag() as flag:
            outcome, message = run(
                heli,
                prm,
                x0,
                u0,
                dt,
                n,
                every,
                pilot_controls,
                scheduled,
                wind,
                turbulence,
                tdata,
                ground_elevation,
                envelope,
                sink,
                flag,
                progress,
                max(int(flush_every), 1) * 40,
            )
        sink.close()
    except OSError as exc:  # the file could not be written (a full disk, a file-size limit): say so
        try:
            sink.close()
        except OSError:
            pass
        reason = exc.strerror or str(exc)
        message = (
            f"writing {out_path} failed: {reason}; the run stopped at t = {sink.t_last or 0.0:.3f} s and the "
            "file keeps the rows written before"
        )
        info.update({"success": False, "outcome": "failed", "message": message, "rows_attempted": sink.rows})
        if json_path is not None:
            try:
                write_json(json_path, info)
            except OSError:
                message += f" (and {json_path} could not be updated)"
        raise OSError(exc.errno, message) from None
    except BaseException:
        sink.close()
        raise
    success = outcome == "completed"
    info.update(
        {
            "success": success,
            "outcome": outcome,
            "message": message,
            "clipped_control_samples": clipped,
            "t_end_s": sink.t_last,
            "rows": sink.rows,
        }
    )
    if json_path is not None:
        write_json(json_path, info)
    data = sink.data() if sink.in_memory else None
    return TimeHistory(
        data,
        success,
        message,
        info,
        out_path if output_format == "csv" else None,
        json_path,
        loader=None if sink.in_memory else sink.loader(),
        output_path=out_path,
        outcome=outcome,
    )


def _check_start(x0, u0, prm, envelope):
    """Refuse a start outside the envelope (one line saying which limit and what to do)."""
    ended = violation(0.0, x0, u0[:NU], prm, envelope)
    if ended is None:
        return
    if ended[0] == "ground impact":
        depth = float(lowest_point_depth(as_core_array(x0), prm))
        raise ValueError(
            f"the start at altitude {-x0[X_ZD]:.1f} ft has the helicopter's lowest point {depth:.1f} ft below the "
            f"terrain at {prm[P_GROUND_ELEV]:.1f} ft: start higher (e.g. --altitude 500ft), lower the terrain "
            "(--terrain; in Python ground_elevation=) or run without a ground (--terrain none; in Python "
            "envelope=Envelope(ground=False))"
        )
    raise ValueError(f"the start is outside the flight envelope: {ended[1]}")


def _run_compiled(
    heli,
    prm,
    x0,
    u0,
    dt,
    n,
    every,
    pilot_controls,
    scheduled,
    wind,
    turbulence,
    tdata,
    ground,
    envelope,
    sink,
    flag,
    progress,
    chunk,
):
    """The run through :func:`helidyn.integrate.loop.run_chunk`, a chunk of steps at a time (the
    file grows as the run goes, and a signal stops it between chunks)."""
    ev_k = np.array([k for k, e in scheduled for _ in e.settings], dtype=np.int64)
    ev_slot = np.array([s for _, e in scheduled for s, _v in e.settings], dtype=np.int64)
    ev_val = np.array([v for _, e in scheduled for _s, v in e.settings], dtype=float)
    evp = np.zeros(1, dtype=np.int64)
    env = np.zeros(N_ENV)
    env[ENV_GROUND] = ground
    if wind is not None:
        log, spd, frm, z0, hmin, hmax = wind.loop_data()
        env[ENV_WIND_LOG], env[ENV_WIND_SPEED], env[ENV_WIND_FROM] = log, spd, frm
        env[ENV_Z0], env[ENV_H_MIN], env[ENV_H_MAX] = z0, hmin, hmax
        if not log:  # a constant wind: the same numbers every step
            prm[P_WIND_N : P_WIND_D + 1] = wind(0.0)
    nu = NU
    if turbulence is not None:
        env[ENV_TURBULENCE] = 1.0
        tcfg, trow, ts = tdata
        nu = NU_GUST
    else:
        tcfg, trow, ts = np.zeros(11), np.zeros(1), np.zeros(3)
    Phi, G, C, key = np.zeros((8, 8)), np.zeros((8, 8)), np.zeros((6, 8)), np.zeros(10)
    x = as_core_array(x0)
    u = np.zeros(nu)
    work = np.zeros((6, NX))
    diag = np.zeros(NDIAG)
    rows_cap = chunk // every + 2
    xs, us_out = np.zeros((rows_cap, NX)), np.zeros((rows_cap, nu))
    dgs, rows_k = np.zeros((rows_cap, NDIAG_PUBLIC)), np.zeros(rows_cap, dtype=np.int64)
    envlim = envelope.array()
    k0 = 0
    while k0 <= n:
        kstop = min(k0 + chunk, n + 1)
        us = pilot_controls(k0, kstop - 1)
        noise = turbulence.draw_noise(kstop - k0 + 1) if turbulence is not None else np.zeros((1, 8))
        status, code, k, r, npos = run_chunk(
            x,
            us,
            prm,
            dt,
            k0,
            kstop,
            n,
            every,
            RUNAWAY_LIMITS,
            envlim,
            ev_k,
            ev_slot,
            ev_val,
            evp,
            env,
            tcfg,
            trow,
            ts,
            Phi,
            G,
            C,
            key,
            noise,
            xs,
            us_out,
            dgs,
            rows_k,
            work,
            diag,
            u,
        )
        if turbulence is not None:
            turbulence.return_noise(noise[npos:], ts)
        sink.add(rows_k[:r] * dt, xs[:r], us_out[:r], dgs[:r])
        if progress is not None:
            progress(min(k, n) * dt, n * dt)
        if status == OUTSIDE:
            return outcome_of(code), describe_violation(code, k * dt, x, diag, prm, envelope)
        if status == DIVERGED:
            msg = check_state((k + 1) * dt, work[5], STATE_NAMES, RUNAWAY_LIMITS)
            return "diverged", f"simulation diverged: {msg}; the history up to t = {k * dt:.3f} s is kept"
        k0 = kstop
        if flag.stop and k0 <= n:
            return "interrupted", f"interrupted at t = {(k0 - 1) * dt:.3f} s"
    return "completed", "completed"


def _run_reference(
    heli,
    prm,
    x0,
    u0,
    dt,
    n,
    every,
    pilot_controls,
    scheduled,
    wind,
    turbulence,
    tdata,
    ground,
    envelope,
    sink,
    flag,
    progress,
    chunk,
):
    """The reference loop in Python (the same steps as the compiled loop, with the same compiled
    model): for a wind or an event given as a Python function, and for the tests."""
    ctx = RunContext(prm, turbulence)
    pending = list(scheduled)
    nu = NU_GUST if turbulence is not None else NU
    xd, dg = np.empty(NX), np.empty(NDIAG)
    rows_t, rows_x, rows_u, rows_d = [], [], [], []

    def state_derivative(t, xs, u):  # the RK4 stages 2-4
        out = np.empty(NX)
        derivatives_state(t, xs, u, prm, out, dg)
        return out

    def keep(t, x, u):
        rows_t.append(t)
        rows_x.append(x.copy())
        rows_u.append(u.copy())
        rows_d.append(dg[:NDIAG_PUBLIC].copy())

    def emit():
        if rows_t:
            sink.add(np.array(rows_t), np.array(rows_x), np.array(rows_u), np.array(rows_d))
            for rows in (rows_t, rows_x, rows_u, rows_d):
                rows.clear()

    x = x0.copy()
    envlim = envelope.array()
    for k in range(n + 1):
        t = k * dt
        ctx.t = t
        while pending and pending[0][0] <= k:
            pending.pop(0)[1][1](ctx)
        u = np.zeros(nu)
        if wind is not None or turbulence is not None:
            h_agl = max(-x[X_ZD] - ground, 0.0)
            if wind is not None:
                prm[P_WIND_N : P_WIND_D + 1] = wind(h_agl)
            if turbulence is not None:
                u[U_GUST:] = turbulence.step(mean_air_speed(x, prm), max(h_agl, 10.0))
        u[:NU] = pilot_controls(k, k)[0]
        derivatives_core(t, x, u, prm, xd, dg)
        code = envelope_check(x, dg, prm, envlim)
        if k % every == 0 or k == n or code != INSIDE:
            keep(t, x, u)
        if code != INSIDE:
            emit()
            return outcome_of(code), describe_violation(code, t, x, dg, prm, envelope)
        if len(rows_t) >= chunk or k == n:
            emit()
            if progress is not None:
                progress(t, n * dt)
        if k == n:
            break
        if flag.stop:
            if k % every != 0:
                keep(t, x, u)
            emit()
            return "interrupted", f"interrupted at t = {t:.3f} s"
        # the one RK4 with the controls held over the step; stage 1 is the evaluation above
        xn = rk4_step(state_derivative, t, x, u, dt, k1=xd.copy())
        msg = check_state(t + dt, xn, STATE_NAMES, RUNAWAY_LIMITS)
        if msg:
            if k % every != 0:
                keep(t, x, u)
            emit()
            return "diverged", f"simulation diverged: {msg}; the history up to t = {t:.3f} s is kept"
        x = xn
    emit()
    return "completed", "completed"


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
