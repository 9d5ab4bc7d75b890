"""Fixed-step real-time simulation loop paced to an injected clock.

One *frame* is one slot of the real-time schedule, ``dt = 1 / rate_hz`` seconds long.
In a running frame the loop

1. applies queued commands (pause, resume, reset, stop),
2. samples the pilot input **once** (``input_source(t, x)``, a full control vector),
3. advances the state by one classical RK4 step of ``derivatives(t, x, u)`` with the
   controls held over the step (:func:`helidyn.integrate.rk4.rk4_step`, the same arithmetic as
   :func:`helidyn.integrate.rk4.rk4`, so a loop run and an offline run agree bit for bit),
4. hands the new state to the recorder, then to each sink.

A paused frame skips step 3 and the recorder: the input is still sampled (so network
sockets and event queues keep draining) and the sinks still get the frozen state (so an
image generator keeps showing the aircraft).

Step rate: 100 Hz by default
----------------------------
The fastest dynamics of the AH-1G model are the rotor flapping modes: the linearised
full model has a pair at about ``-10.7 +- 64.0j`` rad/s (|lambda| = 64.8 rad/s) in hover
and at 100 kt.  At 100 Hz, ``|lambda dt|`` = 0.65, and RK4's amplification factor for
this mode differs from the exact ``exp(lambda dt)`` by 0.1 % per step (0.03 % in modulus,
0.001 rad in phase); the mode also dies out within about 0.3 s (time constant 0.094 s).
Coarser steps degrade quickly: the per-step error is 3.6 % at 50 Hz and 50 % at 30 Hz
(the flapping is then badly mis-damped), and below about 22 Hz RK4 is unstable on this
mode.  100 Hz is therefore converged for everything a pilot or a recording sees.
``tests/integration/test_realtime.py`` checks this: a 5 s piloted run at 100 Hz and one at 200 Hz
agree to tight tolerances, the difference shrinks by about 2^4 at 400 Hz, and the
linearised flapping eigenvalue is re-derived from the model.  The model costs a few
microseconds per derivative, so a 100 Hz frame is almost entirely idle.

Pacing, deadlines and catch-up
------------------------------
:meth:`RealtimeLoop.run` schedules frame ``j`` of a run at clock time
``T_j = T_start + j dt`` and sleeps until then.  A frame's *deadline* is the start of
the next slot, ``T_(j+1)``; a frame that finishes later counts as a **deadline miss**.
When the loop wakes up with several slots already due (a slow frame, an OS hiccup),
it runs the due frame plus at most ``max_catchup`` catch-up frames back to back.  Any
older slots beyond that are **dropped**: the simulation does not step for them, so
simulated time falls behind wall time by ``dropped_frames * dt`` instead of the loop
racing to catch up (which would make the aircraft move in fast motion, and could spiral
if frames are slow).  Dropped frames and the dropped time are counted
(:class:`~helidyn.realtime.stats.LoopStats`).

The clock is injected: any object with ``now() -> float`` (s, monotonic) and
``sleep(seconds)`` (:mod:`helidyn.realtime.clock`).  :class:`~helidyn.realtime.clock.SystemClock`
uses :func:`time.perf_counter` and :func:`time.sleep`; tests use a fake clock
(:class:`~helidyn.realtime.clock.ManualClock`), so no test depends on wall time.
:meth:`RealtimeLoop.step_frame` runs one frame without pacing, for deterministic
drivers and for external schedulers.

Robustness
----------
* An exception in a sink is counted (per sink) and logged once; the loop and the other
  sinks go on.
* An exception in the input source, or a control vector of the wrong shape or with
  non-finite values, is counted; the previous controls are held.  Input that a source
  rejects itself (the pilot sources' ``rejected`` counts by reason, e.g. a network packet
  of the wrong size) and values it clamps (``n_clamped``) are copied into the stats
  (``input_rejected``, ``input_clamped``) after each sample.
* A recorder exception is counted; the loop goes on (the recording is then incomplete).
* A non-finite or runaway state, or an exception in ``derivatives``, is a *fault*: the
  step is not committed, the loop pauses on the last good state and
  :attr:`RealtimeLoop.fault` says what happened.  :meth:`RealtimeLoop.reset` clears it.

Commands (:meth:`~RealtimeLoop.pause`, :meth:`~RealtimeLoop.resume`,
:meth:`~RealtimeLoop.toggle_pause`, :meth:`~RealtimeLoop.reset`,
:meth:`~RealtimeLoop.stop`) are queued and take effect at the start of the next frame,
so they are safe to call from a sink, from an input source or from another thread.

Example::

    from helidyn import load_helicopter
    from helidyn.analysis.trim import trim
    from helidyn.realtime.loop import RealtimeLoop

    tr = trim(load_helicopter(), airspeed=0.0, altitude=100.0)
    loop = RealtimeLoop(tr.helicopter.derivatives, tr.x, tr.u, rate_hz=100.0,
                        input_source=my_pilot, sinks=[my_display])
    loop.run(60.0)            # one minute, paced to time.perf_counter
    print(loop.stats.summary())
"""

from __future__ import annotations

import collections
import logging
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from helidyn.integrate.rk4 import check_state, rk4_step
from helidyn.model import state
from helidyn.model.indices import NX, STATE_NAMES
from helidyn.realtime.clock import Clock, SystemClock
from helidyn.realtime.stats import LoopStats

__all__ = [
    "DEFAULT_RATE_HZ",
    "rk4_step",
    "Frame",
    "RealtimeLoop",
    "every",
]

log = logging.getLogger(__name__)

DEFAULT_RATE_HZ = 100.0
"""Default integration and frame rate, Hz (see the module docstring for why)."""

# Slots are counted from clock differences; this tolerance (in frames) absorbs the
# rounding of ``start + j * dt`` so that a clock that lands exactly on a slot boundary
# counts that slot as due.  1e-6 frames is 10 ns at 100 Hz, far below any clock jitter.
_SLOT_TOL = 1e-6


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only copy, so a sink cannot change the loop's state by accident."""
    c = np.array(a, dtype=float)
    c.setflags(write=False)
    return c


@dataclass(frozen=True)
class Frame:
    """What sinks and the recorder receive after each frame.

    Attributes
    ----------
    k : int
        Steps since the start or the last reset; the state is ``x(t0 + k dt)``.
    t : float
        Simulation time of ``x``, s.
    x : ndarray
        State at ``t`` (read-only copy).
    u : ndarray
        Controls held over the step that ended at ``t`` (read-only copy), in.  In a
        paused frame: the controls the input source gave in this frame.
    segment : int
        0 at the start, incremented by each reset (the recorder writes it so that a
        replay knows where the state went back to the initial state).
    paused : bool
        True when no step was taken in this frame.
    wall : float
        Clock time at which the state was ready (after the step, before the outputs), s.
    """

    k: int
    t: float
    x: np.ndarray
    u: np.ndarray
    segment: int
    paused: bool
    wall: float


class _Sink:
    __slots__ = ("fn", "every", "name", "count")

    def __init__(self, fn: Callable[[Frame], Any], every: int, name: str) -> None:
        if not callable(fn):
            raise TypeError(f"sink {fn!r} is not callable")
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise ValueError(f"sink {name!r}: every = {every!r} must be an integer >= 1")
        self.fn, self.every, self.name, self.count = fn, every, name, 0


def every(n: int, sink: Callable[[Frame], Any]) -> Callable[[Frame], Any]:
    """Wrap ``sink`` so that it runs on every ``n``-th frame only.

    For example ``every(2, send_to_flightgear)`` sends at 50 Hz from a 100 Hz loop.
    (``RealtimeLoop.add_sink(sink, every=n)`` does the same.)
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"every: n = {n!r} must be an integer >= 1")
    counter = [0]

    def decimated(frame: Frame) -> Any:
        counter[0] += 1
        if (counter[0] - 1) % n == 0:
            return sink(frame)
        return None

    decimated.__name__ = f"every_{n}_{getattr(sink, '__name__', type(sink).__name__)}"
    return decimated


class RealtimeLoop:
    """Fixed-step RK4 simulation, paced to a clock, with pilot input, sinks and a recorder.

    Parameters
    ----------
    derivatives : callable
        ``derivatives(t, x, u) -> xdot`` (for a helicopter,
        :meth:`helidyn.model.helicopter.Helicopter.derivatives`).
    x0 : array_like
        Initial state; :meth:`reset` returns to it.
    u0 : array_like
        Initial controls: held until the input source gives valid ones, and used in
        every frame when there is no input source.
    rate_hz : float
        Frame and integration rate, Hz (default 100, see the module docstring).
    input_source : callable, optional
        ``input_source(t, x) -> u``, called once per frame with the simulation time at
        the start of the frame (s) and a read-only copy of the state.  The sources of
        :mod:`helidyn.realtime.pilots` fit.
    sinks : iterable of callables, optional
        Each is called as ``sink(frame)`` with a :class:`Frame` after every frame.
    clock : Clock, optional
        Default :class:`~helidyn.realtime.clock.SystemClock`.
    max_catchup : int
        Most catch-up frames run back to back after a late wake-up (default 2); older
        due frames are dropped and counted.
    recorder : object, optional
        Anything with ``record(frame)``, such as
        :class:`helidyn.realtime.recording.FlightRecorder`; called after each step (not in
        paused frames), before the sinks.
    t0 : float
        Simulation time of ``x0``, s.
    names, limits :
        State names and divergence limits for the fault check (default: the helicopter
        layout and :data:`helidyn.model.state.RUNAWAY_LIMITS` when ``x0`` has the
        helicopter's size, otherwise generic names and a finiteness check only).
    check : callable, optional
        ``check(t, x, u) -> (outcome, message) | None`` on each new state, e.g. the flight
        envelope (:func:`helidyn.integrate.envelope.violation`): a state it refuses is kept (the
        frame shows and records it) and the loop pauses there with the fault
        ``"<outcome>: <message>"``, as on a divergence.
    """

    def __init__(
        self,
        derivatives: Callable,
        x0,
        u0,
        *,
        rate_hz: float = DEFAULT_RATE_HZ,
        input_source: Callable | None = None,
        sinks: Iterable[Callable] = (),
        clock: Clock | None = None,
        max_catchup: int = 2,
        recorder: Any = None,
        t0: float = 0.0,
        names: tuple[str, ...] | None = None,
        limits: np.ndarray | None = None,
        check: Callable | None = None,
    ) -> None:
        if not callable(derivatives):
            raise TypeError("derivatives must be callable as derivatives(t, x, u)")
        rate = float(rate_hz)
        if not (math.isfinite(rate) and rate > 0.0):
            raise ValueError(f"rate_hz = {rate_hz!r} must be a finite number > 0 (Hz)")
        if isinstance(max_catchup, bool) or not isinstance(max_catchup, int) or max_catchup < 0:
            raise ValueError(f"max_catchup = {max_catchup!r} must be an integer >= 0")
        if not math.isfinite(float(t0)):
            raise ValueError(f"t0 = {t0!r} must be finite (s)")
        if input_source is not None and not callable(input_source):
            raise TypeError("input_source must be callable as input_source(t, x) -> u")
        self.derivatives = derivatives
        self.rate_hz = rate
        self.dt = 1.0 / rate
        self.t0 = float(t0)
        self.x0 = np.array(x0, dtype=float)
        self.u0 = np.array(u0, dtype=float)
        if self.x0.ndim != 1 or self.u0.ndim != 1:
            raise ValueError("x0 and u0 must be one-dimensional vectors")
        if not np.all(np.isfinite(self.u0)):
            raise ValueError(f"u0 = {self.u0!r} must be finite")
        if names is None:
            names = STATE_NAMES if self.x0.size == NX else tuple(f"x[{i}]" for i in range(self.x0.size))
        if limits is None and self.x0.size == NX:
            limits = state.RUNAWAY_LIMITS
        self.names = tuple(names)
        self.limits = None if limits is None else np.asarray(limits, dtype=float)
        msg = check_state(self.t0, self.x0, self.names, self.limits)
        if msg:
            raise ValueError("initial state is not valid: " + msg)
        self.input_source = input_source
        self.check = check
        self.clock: Clock = clock if clock is not None else SystemClock()
        self.max_catchup = max_catchup
        self.recorder = recorder
        self._sinks: list[_Sink] = []
        for s in sinks:
            self.add_sink(s)
        self._commands: collections.deque[str] = collections.deque()
        self.stats = LoopStats()
        self.fault: str | None = None  #: why the loop paused itself, or None
        self.paused = False
        self.segment = 0
        self.k = 0
        self.x = self.x0.copy()
        self.u = self.u0.copy()
        self._stop = False
        self._frame_end = 0.0

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        """Simulation time of the current state, s (``t0 + k dt``, never accumulated)."""
        return self.t0 + self.k * self.dt

    def add_sink(self, sink: Callable[[Frame], Any], *, every: int = 1, name: str | None = None) -> None:
        """Add an output ``sink(frame)``, called on every ``every``-th frame."""
        label = name or getattr(sink, "__name__", None) or type(sink).__name__
        taken = {s.name for s in self._sinks}
        base, n = label, 2
        while label in taken:  # distinct names keep the per-sink error counts apart
            label, n = f"{base}#{n}", n + 1
        self._sinks.append(_Sink(sink, every, label))

    # --------------------------------------------------------------- commands
    def pause(self) -> None:
        """Freeze the simulation from the next frame (inputs and sinks keep running)."""
        self._commands.append("pause")

    def resume(self) -> None:
        """Continue from the frozen state from the next frame."""
        self._commands.append("resume")

    def toggle_pause(self) -> None:
        self._commands.append("toggle")

    def reset(self) -> None:
        """Return to ``x0`` at ``t0`` from the next frame; clears a fault; starts a new segment.

        The pause state is kept: a paused loop stays paused on the initial state.
        """
        self._commands.append("reset")

    def stop(self) -> None:
        """Make :meth:`run` return after the current frame."""
        self._stop = True

    def _apply_commands(self) -> None:
        while self._commands:
            cmd = self._commands.popleft()
            if cmd == "pause":
                self.paused = True
            elif cmd == "resume":
                self.paused = False
            elif cmd == "toggle":
                self.paused = not self.paused
            elif cmd == "reset":
                self.x = self.x0.copy()
                self.k = 0
                self.segment += 1
                self.fault = None
                self.stats.resets += 1

    # ------------------------------------------------------------------ frame
    def _sample_input(self) -> None:
        if self.input_source is None:
            return
        try:
            u = np.array(self.input_source(self.t, _frozen(self.x)), dtype=float)
        except Exception as exc:  # a broken pilot device must not stop the aircraft
            self.stats.input_errors += 1
            self.stats.last_error = f"input source raised {type(exc).__name__}: {exc}"
            if self.stats.input_errors == 1:
                log.warning("input source raised; holding the previous controls", exc_info=True)
            return
        self._input_counts()
        if u.shape != self.u0.shape or not np.all(np.isfinite(u)):
            self.stats.input_errors += 1
            self.stats.last_error = (
                f"input source returned {u!r}; need {self.u0.size} finite values (held the previous controls)"
            )
            return
        self.u = u

    def _input_counts(self) -> None:
        """Copy the source's own counts of rejected and clamped input (when it keeps them) into the stats."""
        src = self.input_source
        try:
            rejected = getattr(src, "rejected", None)
            if rejected is not None:
                self.stats.input_rejected = {str(k): int(v) for k, v in dict(rejected).items()}
            clamped = getattr(src, "n_clamped", None)
            if clamped is not None:
                self.stats.input_clamped = int(clamped)
        except Exception as exc:  # a source's counters are informative: never a reason to stop
            self.stats.last_error = f"input source counters: {type(exc).__name__}: {exc}"

    def _step(self) -> bool:
        """Integrate one step; on a fault, pause without committing.  True if stepped."""
        t = self.t0 + self.k * self.dt
        tn = self.t0 + (self.k + 1) * self.dt
        try:
            xn = rk4_step(self.derivatives, t, self.x, self.u, self.dt)
        except Exception as exc:
            self._set_fault(f"model raised {type(exc).__name__} at t = {t:.4f} s: {exc}")
            return False
        msg = check_state(tn, xn, self.names, self.limits)
        if msg:
            self._set_fault(f"simulation diverged: {msg}; paused on the last good state at t = {t:.4f} s", "diverged")
            return False
        self.x = xn
        self.k += 1
        if self.check is not None:
            ended = self.check(tn, xn, self.u)
            if ended is not None:  # kept, so the frame shows (and the recording holds) where it ended
                kind, message = ended
                self._set_fault(f"{kind}: {message}", kind)
        return True

    def _set_fault(self, message: str, kind: str = "model error") -> None:
        self.fault = message
        self.paused = True
        self.stats.outcome = kind
        self.stats.faults += 1
        self.stats.last_error = message
        log.error(message)

    def _emit(self, frame: Frame, stepped: bool) -> None:
        if stepped and self.recorder is not None:
            try:
                self.recorder.record(frame)
            except Exception as exc:
                self.stats.recorder_errors += 1
                self.stats.last_error = f"recorder raised {type(exc).__name__}: {exc}"
                if self.stats.recorder_errors == 1:
                    log.warning("recorder raised; the recording is incomplete", exc_info=True)
        for s in self._sinks:
            s.count += 1
            if (s.count - 1) % s.every:
                continue
            try:
                s.fn(frame)
            except Exception as exc:  # a display or network hiccup must not stop the simulation
                self.stats.sink_errors[s.name] += 1
                self.stats.last_error = f"sink {s.name!r} raised {type(exc).__name__}: {exc}"
                if self.stats.sink_errors[s.name] == 1:
                    log.warning("sink %r raised (counted; later errors are not logged)", s.name, exc_info=True)

    def step_frame(self) -> Frame:
        """Run one frame now, without pacing; return its :class:`Frame`.

        Deterministic: the result depends only on the commands queued so far, the input
        source and the model.  Work times are still measured with the clock.
        """
        clock = self.clock
        start = clock.now()
        self._apply_commands()
        self._sample_input()
        stepped = False
        if not self.paused:
            s0 = clock.now()
            stepped = self._step()
            if stepped:
                dts = clock.now() - s0
                self.stats.steps += 1
                self.stats.step_time_total += dts
                self.stats.step_time_max = max(self.stats.step_time_max, dts)
        frame = Frame(self.k, self.t, _frozen(self.x), _frozen(self.u), self.segment, not stepped, clock.now())
        self._emit(frame, stepped)
        end = clock.now()
        self._frame_end = end
        self.stats.frames += 1
        if not stepped:
            self.stats.paused_frames += 1
        work = end - start
        self.stats.frame_time_total += work
        self.stats.frame_time_max = max(self.stats.frame_time_max, work)
        return frame

    # -------------------------------------------------------------------- run
    def run(self, duration: float) -> LoopStats:
        """Run paced to the clock for ``duration`` seconds of clock time; return :attr:`stats`.

        The run has ``ceil(duration * rate_hz)`` slots; slot ``j`` starts at
        ``T_start + j dt``.  Each slot is either run (a stepped or paused frame) or
        dropped by the catch-up policy, so ``frames + dropped`` of a run equals its
        slot count.  The run returns at the end of its last slot (it sleeps until then),
        so consecutive runs keep the pace.  ``duration = math.inf`` runs until
        :meth:`stop`.
        """
        d = float(duration)
        if not (d >= 0.0):
            raise ValueError(f"duration = {duration!r} must be >= 0 (s)")
        n_slots = math.inf if math.isinf(d) else math.ceil(d * self.rate_hz - _SLOT_TOL)
        clock, dt = self.clock, self.dt
        start = clock.now()
        slot = 0  # next slot of this run to run or drop
        self._stop = False
        while slot < n_slots and not self._stop:
            now = clock.now()
            due = math.floor((now - start) * self.rate_hz + _SLOT_TOL) + 1  # slots j with T_j <= now
            due = min(due, n_slots)
            if due <= slot:
                clock.sleep(start + slot * dt - now)
                continue
            behind = due - slot
            n_run = min(behind, 1 + self.max_catchup)
            if behind > n_run:
                # Drop the oldest due slots: the newest ones are the least stale.
                drop = behind - n_run
                self.stats.dropped_frames += drop
                self.stats.dropped_time += drop * dt
                slot += drop
            for i in range(n_run):
                lateness = clock.now() - (start + slot * dt)
                self.stats.max_lateness = max(self.stats.max_lateness, lateness)
                self.step_frame()
                if self._frame_end > start + (slot + 1) * dt + _SLOT_TOL * dt:
                    self.stats.deadline_misses += 1
                if i > 0:
                    self.stats.catchup_frames += 1
                slot += 1
                if self._stop:
                    break
        if not self._stop and not math.isinf(n_slots):
            end = start + n_slots * dt
            now = clock.now()
            if now < end:
                clock.sleep(end - now)
        return self.stats
