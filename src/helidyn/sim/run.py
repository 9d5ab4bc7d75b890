"""Simulation runs: the nonlinear model from a trim (or any state) with pilot inputs.

:func:`simulate` integrates with fixed-step RK4 (reproducible, the real-time
integrator) and returns a :class:`TimeHistory`: time, every state, the
controls and derived outputs (airspeed, angles of attack and sideslip, load
factor, power, torque, flapping, blade angles, per-component forces).  With
``output_dir`` the history is written incrementally to CSV (flushed every
``flush_every`` steps) with a JSON metadata file beside it, so an
interrupted run (Ctrl-C, SIGTERM) leaves a valid partial CSV; the result then
says ``interrupted``.
"""
from __future__ import annotations

import csv
import json
import math
import signal
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from helidyn.model import state as S
from helidyn.model.controls import travel_ranges
from helidyn.model.helicopter import D_TOTAL
from helidyn.model.helicopter import D_WIND_U as D_WIND_INDEX
from helidyn.model.helicopter import DIAG_NAMES, NDIAG, Helicopter, derivatives_core, derivatives_state
from helidyn.model.rigid_body import euler_from_quat
from helidyn.units import DEG_PER_RAD, KT_PER_FPS
from helidyn.integrate.rk4 import check_state

OUTPUTS = ("airspeed_kt", "alpha_deg", "beta_deg", "nz", "phi_deg", "theta_deg", "psi_deg", "altitude_ft",
           "power_hp", "power_mr_hp", "torque_mr_ftlb", "thrust_lb", "tr_thrust_lb", "rotor_rpm", "a1_deg", "b1_deg",
           "a1s_deg", "b1s_deg", "theta0_deg", "A1s_deg", "B1s_deg", "theta0_tr_deg", "inflow_lambda", "mu",
           "vrs_flag")
COMPONENT_COLUMNS = tuple(DIAG_NAMES[:D_TOTAL + 6])


@dataclass
class TimeHistory:
    """A simulated time history.  ``data`` is a NumPy structured array with one field per column."""
    data: np.ndarray
    success: bool
    message: str
    meta: dict = field(default_factory=dict)
    csv_path: str | None = None
    json_path: str | None = None

    @property
    def t(self):
        return self.data["t"]

    def __getitem__(self, name):
        return self.data[name]

    @property
    def columns(self):
        return self.data.dtype.names

    def states(self):
        """(n, NX) array of the model states."""
        return np.column_stack([self.data[n] for n in S.NAMES])

    def to_dataframe(self):
        """A pandas DataFrame (pandas is optional)."""
        import pandas as pd

        return pd.DataFrame({n: self.data[n] for n in self.columns})

    def to_csv(self, path):
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.columns)
            for row in self.data:
                w.writerow([repr(float(v)) for v in row])
        return path


def _columns():
    return (("t",) + S.NAMES + tuple(f"u_{n}" for n in S.CONTROL_NAMES) + S.GUST_NAMES + OUTPUTS
            + ("d_lon", "d_col", "d_lat", "d_ped") + COMPONENT_COLUMNS)


def _row(t, x, u, dg):
    phi, theta, psi = euler_from_quat(*x[S.Q0:S.Q3 + 1])
    d = dict(zip(DIAG_NAMES, dg))
    out = [t, *x, *u[:S.NU], *(u[S.NU:S.NU_GUST] if u.size >= S.NU_GUST else (0.0,) * 6),
           d["vair"] * KT_PER_FPS, d["alpha"] * DEG_PER_RAD, d["beta"] * DEG_PER_RAD, d["nz"],
           phi * DEG_PER_RAD, theta * DEG_PER_RAD, psi * DEG_PER_RAD, -x[S.ZD],
           d["p_req"], d["p_mr"], d["q"], d["t"], d["tr_t"], x[S.OMEGA] * 60 / (2 * math.pi),
           d["a1w"] * DEG_PER_RAD, d["b1w"] * DEG_PER_RAD, x[S.A1S] * DEG_PER_RAD, x[S.B1S] * DEG_PER_RAD,
           d["theta0"] * DEG_PER_RAD, d["a1s"] * DEG_PER_RAD, d["b1s"] * DEG_PER_RAD, d["theta0_tr"] * DEG_PER_RAD,
           d["lam"], d["mu"], d["flag"], d["d_lon"], d["d_col"], d["d_lat"], d["d_ped"]]
    out += [d[n] for n in COMPONENT_COLUMNS]
    return out


_DIAG_INDEX = {n: i for i, n in enumerate(DIAG_NAMES)}


def _block(ts, xs, us, dgs):
    """Rows for many samples at once (the vectorized twin of :func:`_row`, same values)."""
    q0, q1, q2, q3 = (xs[:, S.Q0 + i] for i in range(4))
    nrm = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / nrm, q1 / nrm, q2 / nrm, q3 / nrm
    theta = np.arcsin(np.clip(2.0 * (q0 * q2 - q1 * q3), -1.0, 1.0))
    phi = np.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    psi = np.arctan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))

    def d(name):
        return dgs[:, _DIAG_INDEX[name]]
    gust = us[:, S.NU:S.NU_GUST] if us.shape[1] >= S.NU_GUST else np.zeros((len(ts), 6))
    cols = [ts[:, None], xs, us[:, :S.NU], gust,
            np.column_stack([d("vair") * KT_PER_FPS, d("alpha") * DEG_PER_RAD, d("beta") * DEG_PER_RAD, d("nz"),
                             phi * DEG_PER_RAD, theta * DEG_PER_RAD, psi * DEG_PER_RAD, -xs[:, S.ZD],
                             d("p_req"), d("p_mr"), d("q"), d("t"), d("tr_t"), xs[:, S.OMEGA] * 60 / (2 * math.pi),
                             d("a1w") * DEG_PER_RAD, d("b1w") * DEG_PER_RAD, xs[:, S.A1S] * DEG_PER_RAD,
                             xs[:, S.B1S] * DEG_PER_RAD, d("theta0") * DEG_PER_RAD, d("a1s") * DEG_PER_RAD,
                             d("b1s") * DEG_PER_RAD, d("theta0_tr") * DEG_PER_RAD, d("lam"), d("mu"), d("flag"),
                             d("d_lon"), d("d_col"), d("d_lat"), d("d_ped")]),
            np.column_stack([d(n) for n in COMPONENT_COLUMNS])]
    return np.column_stack(cols)


class _StopFlag:
    """Turns SIGINT/SIGTERM into a graceful stop of the integration loop."""

    def __init__(self):
        self.stop = False
        self._old = {}

    def __enter__(self):
        import threading

        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handler)
        return self

    def _handler(self, signum, frame):
        self.stop = True

    def __exit__(self, *exc):
        for sig, h in self._old.items():
            signal.signal(sig, h)
        return False


@dataclass
class RunContext:
    """What an event may change during a run: the run's own parameter vector and turbulence."""
    p: np.ndarray
    turbulence: object
    t: float = 0.0


def scas_switch(t, on=True, axes=None):
    """Event: engage/disengage the SCAS (all axes, or ``axes={"ped": False}``) at time ``t``."""
    from helidyn.model import params as P
    from helidyn.model.scas import CONTROLS

    def fire(ctx):
        ctx.p[P.P_SCAS_ON] = 1.0 if on else 0.0
        for name, flag in (axes or {}).items():
            ctx.p[P.P_SCAS_AXIS + CONTROLS.index(name)] = 1.0 if flag else 0.0
    return (float(t), fire)


def turbulence_switch(t, on=True):
    """Event: switch the turbulence on or off at time ``t``."""
    def fire(ctx):
        if ctx.turbulence is None:
            raise ValueError("turbulence_switch: the run has no turbulence")
        ctx.turbulence.enabled = bool(on)
    return (float(t), fire)


def simulate(start, duration, *, inputs=None, helicopter: Helicopter | None = None, dt=0.01, controls=None,
             clamp_to_travel=True, output_dir=None, name="run", flush_every=50, progress=None,
             meta=None, turbulence=None, wind=None, ground_elevation=0.0, events=(),
             _force_python=False) -> TimeHistory:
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
    :func:`helidyn.environment.turbulence.mean_wind_ned`; evaluated once per step.
    ``events``: ``(t, fire)`` pairs (:func:`scas_switch`,
    :func:`turbulence_switch`) applied at the first step at or after ``t``.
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
    if x0.shape != (S.NX,) or u0.shape != (S.NU,):
        raise ValueError(f"state must have {S.NX} and controls {S.NU} entries")
    lo = np.array([r[0] for r in travel_ranges(heli.aircraft)])
    hi = np.array([r[1] for r in travel_ranges(heli.aircraft)])
    n = int(round(duration / dt))
    cols = _columns()
    data = np.zeros(n + 1, dtype=[(c, "f8") for c in cols])
    from helidyn.model import params as P

    p = heli.p.copy()
    if turbulence is not None and abs(turbulence.dt - dt) > 1e-12 * dt:
        raise ValueError(f"turbulence dt = {turbulence.dt} s differs from the run's dt = {dt} s")
    ctx = RunContext(p, turbulence)
    pending = sorted(events, key=lambda e: e[0])
    gust = np.zeros(6)
    xd = np.empty(S.NX)
    dg = np.empty(NDIAG)
    k1, k2, k3, k4 = (np.empty(S.NX) for _ in range(4))
    clipped = 0

    def controls_at(t):
        nonlocal clipped
        u = np.zeros(S.NU_GUST) if turbulence is not None else np.zeros(S.NU)
        u[:S.NU] = u0[:S.NU]
        if turbulence is not None:
            u[S.U_GUST:] = gust
        if inputs is not None:
            u[:4] += np.asarray(inputs(t), dtype=float).reshape(4)
        if clamp_to_travel:
            c = np.clip(u[:4], lo, hi)
            if np.any(c != u[:4]):
                clipped += 1
            u[:4] = c
        return u

    csv_path = json_path = None
    fcsv = writer = None
    info = {"aircraft": heli.aircraft.name, "aircraft_source": heli.aircraft.source_file, "options": heli.options,
            "dt_s": dt, "duration_s": duration, "integrator": "rk4 (fixed step)", "trim": trim_info,
            "scas": None if heli.scas is None else {"name": heli.scas.name, "source": heli.scas.source,
                                                    "engaged": bool(p[P.P_SCAS_ON] > 0.5)},
            "turbulence": None if turbulence is None else {
                "seed_entropy": str(getattr(turbulence.seed_sequence, "entropy", None)),
                "severity": getattr(turbulence, "_severity", None), "w20_fps": getattr(turbulence, "_w20", None),
                "b_ft": turbulence.b_ft, "enabled": turbulence.enabled},
            "events": [e[0] for e in events], **(meta or {})}
    if output_dir is not None:
        from helidyn import __version__

        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv_path, json_path = str(out / f"{name}.csv"), str(out / f"{name}.json")
        info["helidyn_version"] = __version__
        info["columns"] = list(cols)
        with open(json_path, "w") as f:
            json.dump(info, f, indent=1, default=str)
        fcsv = open(csv_path, "w", newline="")
        writer = csv.writer(fcsv)
        writer.writerow(cols)
    x = x0.copy()
    t = 0.0
    success, message = True, "completed"
    last = 0
    fast = turbulence is None and wind is None and not pending and not _force_python
    try:
        with _StopFlag() as flag:
            if fast:
                # compiled RK4 (helidyn.integrate.batch, bit-identical to the loop below) in chunks, so
                # the CSV grows as the run goes and a signal stops it between chunks
                from helidyn.integrate.batch import run_compiled

                tgrid = np.arange(n + 1) * dt
                ctl = np.array([controls_at(ti) for ti in tgrid])
                k0 = 0
                chunk = max(int(flush_every), 1) * 20
                while k0 < n:
                    k1_ = min(k0 + chunk, n)
                    xs, dgs, done = run_compiled(p, x, ctl[k0:k1_ + 1], dt)
                    m = done + 1
                    rows = _block(tgrid[k0:k0 + m], xs[:m], ctl[k0:k0 + m], dgs[:m])
                    # the chunk's first row repeats the previous chunk's last one
                    start_row = 0 if k0 == 0 else 1
                    for r in rows[start_row:]:
                        data[k0 + start_row] = tuple(r)
                        if writer is not None:
                            writer.writerow([repr(float(v)) for v in r])
                        start_row += 1
                    last = k0 + m - 1
                    if writer is not None:
                        fcsv.flush()
                    if progress is not None:
                        progress(last * dt, duration)
                    if done < k1_ - k0:
                        xbad = xs[done + 1]
                        msg = check_state((k0 + done + 1) * dt, xbad, S.NAMES, S.RUNAWAY_LIMITS)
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
                        h_agl = max(-x[S.ZD] - ground_elevation, 0.0)
                        if wind is not None:
                            p[P.P_WIND_N:P.P_WIND_D + 1] = wind(h_agl)
                        if turbulence is not None:
                            # speed relative to the mean air mass (no gust: no algebraic loop)
                            derivatives_core(t, x, u0[:S.NU], p, xd, dg)
                            v_mean = math.sqrt(sum((x[S.U + i] - dg[D_WIND_INDEX + i]) ** 2 for i in range(3)))
                            gust[:] = turbulence.step(v_mean, max(h_agl, 10.0))
                    u = controls_at(t)
                    derivatives_core(t, x, u, p, xd, dg)
                    data[k] = tuple(_row(t, x, u, dg))
                    last = k
                    if writer is not None:
                        writer.writerow([repr(float(v)) for v in data[k]])
                        if k % flush_every == 0:
                            fcsv.flush()
                    if progress is not None and k % 100 == 0:
                        progress(t, duration)
                    if k == n:
                        break
                    if flag.stop:
                        success, message = False, f"interrupted at t = {t:.3f} s"
                        break
                    # RK4 with the controls held over the step (helidyn.integrate.rk4.rk4_step)
                    k1[:] = xd
                    derivatives_state(t + dt / 2, x + dt / 2 * k1, u, p, k2, dg)
                    derivatives_state(t + dt / 2, x + dt / 2 * k2, u, p, k3, dg)
                    derivatives_state(t + dt, x + dt * k3, u, p, k4, dg)
                    xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                    msg = check_state(t + dt, xn, S.NAMES, S.RUNAWAY_LIMITS)
                    if msg:
                        success = False
                        message = f"simulation diverged: {msg}; the history up to t = {t:.3f} s is kept"
                        break
                    x = xn
    finally:
        if fcsv is not None:
            fcsv.close()
    data = data[:last + 1]
    info.update({"success": success, "message": message, "clipped_control_samples": clipped,
                 "t_end_s": float(data["t"][-1])})
    if json_path is not None:
        with open(json_path, "w") as f:
            json.dump(info, f, indent=1, default=str)
    return TimeHistory(data, success, message, info, csv_path, json_path)


def linear_response(lm, history: TimeHistory, inputs):
    """The linear model's response to the same inputs at the history's time points.

    Returns ``{state: trim value + perturbation}`` for the linear model's states.
    """
    t = history.t
    du = np.array([np.asarray(inputs(ti), dtype=float).reshape(4) for ti in t]) if inputs is not None \
        else np.zeros((len(t), 4))
    y = lm.simulate(t, du)
    return {s: lm.x0[i] + y[:, i] for i, s in enumerate(lm.states)}


def plot_comparison(history: TimeHistory, linear: dict | None, path, title=""):
    """Nonlinear time history with the linear overlay: rates, attitudes, velocities, controls."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = history.t
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    panels = ((ax[0, 0], ("q", "p", "r"), "rate (deg/s)", DEG_PER_RAD, False),
              (ax[1, 0], ("u", "v", "w"), "velocity change from t = 0 (ft/s)", 1.0, True))
    for a, items, lab, f, rel in panels:
        for name in items:
            ref = history[name][0] if rel else 0.0
            line, = a.plot(t, (history[name] - ref) * f, label=f"{name} nonlinear")
            if linear is not None and name in linear:
                a.plot(t, (linear[name] - ref) * f, "--", color=line.get_color(), label=f"{name} linear")
        a.set_ylabel(lab)
        a.legend(fontsize=7, ncol=2)
    a = ax[0, 1]
    for col, name in (("theta_deg", "theta"), ("phi_deg", "phi")):
        line, = a.plot(t, history[col], label=f"{name} nonlinear")
        if linear is not None and name in linear:
            a.plot(t, linear[name] * DEG_PER_RAD, "--", color=line.get_color(), label=f"{name} linear")
    a.set_ylabel("attitude (deg)")
    a.legend(fontsize=7, ncol=2)
    a = ax[1, 1]
    for c in S.CONTROL_NAMES[:4]:
        a.plot(t, history[f"u_{c}"], label=c)
    a.set_ylabel("control (in)")
    a.legend(fontsize=7, ncol=2)
    for a in ax[1]:
        a.set_xlabel("time (s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
