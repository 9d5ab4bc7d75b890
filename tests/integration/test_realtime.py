"""Real-time loop: scheduling against a fake clock, catch-up policy, commands, robustness, step rate."""

import math

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.linearize import linearize_full
from helidyn.analysis.trim import trim
from helidyn.integrate.rk4 import rk4
from helidyn.model import state
from helidyn.model.indices import NX, X_A1S, X_A1SDOT, X_P, X_Q
from helidyn.realtime.clock import ManualClock, SystemClock
from helidyn.realtime.loop import DEFAULT_RATE_HZ, RealtimeLoop, every, rk4_step
from helidyn.sim.inputs import Doublet


def lag(t, x, u):
    """First-order lag x' = u - x: simple, smooth and cheap."""
    return np.asarray(u, dtype=float)[: x.size] - x


def make(clock=None, **kw):
    kw.setdefault("rate_hz", 100.0)
    return RealtimeLoop(lag, [0.0], [1.0], clock=clock or ManualClock(), **kw)


@pytest.fixture(scope="module")
def hover():
    tr = trim(load_helicopter(), airspeed=0.0, altitude=100.0)
    assert tr.success, tr.message
    return tr


# ------------------------------------------------------------------ scheduling


def test_run_steps_once_per_slot_and_sleeps_to_each_slot():
    clock = ManualClock(t=123.0)  # an arbitrary epoch: only differences matter
    calls = []

    def source(t, x):
        calls.append(t)
        return np.array([1.0])

    loop = make(clock, input_source=source)
    stats = loop.run(0.5)
    assert stats.steps == stats.frames == 50
    assert loop.k == 50 and loop.t == pytest.approx(0.5)
    # input sampled exactly once per frame, at the frame's start time t0 + k dt
    assert calls == pytest.approx([k * 0.01 for k in range(50)], abs=1e-15)
    assert stats.deadline_misses == stats.dropped_frames == stats.catchup_frames == 0
    # the loop slept up to each of the 49 later slots, then to the end of the window
    assert len(clock.sleeps) == 50 and clock.sleeps == pytest.approx([0.01] * 50)
    assert clock.t == pytest.approx(123.5)
    # consecutive runs keep the pace: a second run starts one slot after the last frame
    loop.run(0.1)
    assert loop.k == 60 and clock.t == pytest.approx(123.6)


def test_slot_count_rounds_up_partial_frames():
    loop = make()
    loop.run(0.015)  # slots at 0 and 0.01
    assert loop.k == 2
    loop.run(0.0)
    assert loop.k == 2


def test_loop_step_is_bit_identical_to_offline_rk4(hover):
    # a piloted, off-trim run: the state moves, so rounding cannot hide a different step
    d = Doublet(start=0.1, amplitude=0.8, width=0.15)

    def source(t, x):
        return hover.u + np.array([d(t), 0.0, -d(t - 0.2), 0.0, 0.0])

    x0 = hover.x.copy()
    x0[X_Q] = 0.05
    loop = RealtimeLoop(hover.helicopter.derivatives, x0, hover.u, input_source=source, clock=ManualClock())
    for _ in range(50):
        loop.step_frame()
    ref = rk4(hover.helicopter.derivatives, x0, 0.5, 0.01, u=source)
    # both must really have flown 50 steps (a fault would leave both at x0 and "agree")
    assert ref.success and loop.fault is None and loop.k == 50 and len(ref.t) == 51
    assert np.ptp(ref.x[:, X_Q]) > 0.01 and np.ptp(ref.x[:, X_A1SDOT]) > 0.1
    assert np.array_equal(loop.x, ref.x[-1])
    assert loop.t == ref.t[-1]


def test_step_uses_simulation_time():
    # x' = cos(t) from t0 = 5 s: x(t) = sin(t) - sin(5); wrong stage times show up at once
    loop = RealtimeLoop(lambda t, x, u: np.array([math.cos(t)]), [0.0], [0.0], t0=5.0, clock=ManualClock())
    loop.run(1.0)
    assert loop.t == pytest.approx(6.0)
    assert loop.x[0] == pytest.approx(math.sin(6.0) - math.sin(5.0), abs=1e-10)


def test_compute_time_statistics_from_the_injected_clock():
    clock = ManualClock()

    def slow(t, x, u):
        clock.advance(0.001)  # every derivative evaluation "costs" 1 ms
        return lag(t, x, u)

    def source(t, x):
        clock.advance(0.0005)  # the input costs 0.5 ms per frame
        return np.array([1.0])

    loop = RealtimeLoop(slow, [0.0], [1.0], clock=clock, input_source=source)
    stats = loop.run(0.2)
    assert stats.steps == 20
    assert stats.step_time_mean == pytest.approx(0.004) and stats.step_time_max == pytest.approx(0.004)
    assert stats.frame_time_mean == pytest.approx(0.0045) and stats.frame_time_max == pytest.approx(0.0045)
    assert stats.deadline_misses == 0  # 4.5 ms fits in a 10 ms frame
    assert "deadline misses" in stats.summary()


def test_every_frame_misses_when_compute_exceeds_the_frame():
    clock = ManualClock()

    def slow(t, x, u):
        clock.advance(0.003)  # 12 ms per step at 100 Hz
        return lag(t, x, u)

    loop = RealtimeLoop(slow, [0.0], [1.0], clock=clock, max_catchup=0)
    stats = loop.run(0.12)
    # each frame ends 2 ms after its deadline; with no catch-up allowed, every second
    # slot comes due while the previous frame runs and is dropped
    assert stats.steps + stats.dropped_frames == 12
    assert stats.deadline_misses == stats.steps
    assert stats.dropped_frames > 0 and stats.catchup_frames == 0
    assert stats.dropped_time == pytest.approx(stats.dropped_frames * 0.01)


# ------------------------------------------------------------------ catch-up policy


def _hiccup_loop(max_catchup, stall=0.095, at_k=11):
    clock = ManualClock()
    loop = make(clock, max_catchup=max_catchup)

    def hiccup(frame):
        if frame.k == at_k:  # slot 10 stalls for 95 ms (an OS or GC pause)
            clock.advance(stall)

    loop.add_sink(hiccup)
    return loop, loop.run(0.5)


def test_catchup_runs_at_most_n_frames_then_drops_the_rest():
    loop, st = _hiccup_loop(max_catchup=3)
    # Slot 10 ends at 0.195 s (deadline 0.11: miss).  Slots 11..19 are then due:
    # 1 + 3 run (16, 17, 18, 19), the 5 older ones (11..15) are dropped.
    assert st.dropped_frames == 5 and st.dropped_time == pytest.approx(0.05)
    assert st.catchup_frames == 3
    # slots 16, 17, 18 finish at 0.195 > their deadlines 0.17, 0.18, 0.19; slot 19 is on time
    assert st.deadline_misses == 4
    assert st.steps == 45 and loop.t == pytest.approx(0.45)  # simulated time gave up 50 ms
    assert st.max_lateness == pytest.approx(0.195 - 0.16)


def test_catchup_zero_drops_everything_but_the_newest_slot():
    loop, st = _hiccup_loop(max_catchup=0)
    assert st.dropped_frames == 8 and st.catchup_frames == 0 and st.deadline_misses == 1
    assert st.steps == 42


def test_large_catchup_recovers_all_time():
    loop, st = _hiccup_loop(max_catchup=20)
    # slots 11..19 are due at 0.195 s: one regular frame and 8 catch-up frames
    assert st.dropped_frames == 0 and st.catchup_frames == 8 and st.steps == 50
    assert loop.t == pytest.approx(0.5)


# ------------------------------------------------------------------ commands


def test_pause_resume_keeps_inputs_and_sinks_alive_without_catchup():
    clock = ManualClock()
    frames = []
    n_input = [0]

    def source(t, x):
        n_input[0] += 1
        return np.array([1.0])

    loop = make(clock, input_source=source, sinks=[frames.append])

    def operator(frame):
        if frame.k == 10 and not frame.paused:
            loop.pause()
        if frame.paused and len(frames) == 30:
            loop.resume()

    loop.add_sink(operator)
    st = loop.run(0.5)
    paused = [f for f in frames if f.paused]
    assert st.paused_frames == len(paused) == 20
    assert all(f.k == 10 and f.t == pytest.approx(0.1) for f in paused)  # frozen state
    assert n_input[0] == 50  # inputs sampled in paused frames too
    assert st.steps == 30 and st.dropped_frames == 0 and st.catchup_frames == 0
    assert loop.t == pytest.approx(0.3)


def test_step_frame_commands_apply_at_the_next_frame():
    loop = make()
    loop.step_frame()
    x1 = loop.x.copy()
    loop.pause()
    assert not loop.paused  # queued, not yet applied
    f = loop.step_frame()
    assert f.paused and loop.paused and np.array_equal(loop.x, x1) and loop.k == 1
    loop.toggle_pause()
    f = loop.step_frame()
    assert not f.paused and loop.k == 2


def test_reset_returns_to_initial_state_and_new_segment():
    loop = make()
    for _ in range(5):
        loop.step_frame()
    assert loop.x[0] > 0.0
    loop.reset()
    f = loop.step_frame()  # reset applied, then one step from x0
    assert f.segment == 1 and f.k == 1 and f.t == pytest.approx(0.01)
    fresh = make()
    assert np.array_equal(f.x, fresh.step_frame().x)
    assert loop.stats.resets == 1


def test_reset_while_paused_stays_paused_on_initial_state():
    loop = make()
    loop.step_frame()
    loop.pause()
    loop.reset()
    f = loop.step_frame()
    assert f.paused and f.k == 0 and np.array_equal(f.x, loop.x0)


def test_stop_ends_run_early():
    loop = make()
    loop.add_sink(lambda f: loop.stop() if f.k == 7 else None)
    loop.run(math.inf)
    assert loop.k == 7


# ------------------------------------------------------------------ robustness


def test_sink_exception_is_counted_and_loop_continues():
    seen = []

    def bad(frame):
        raise RuntimeError("display gone")

    loop = make(sinks=[bad, seen.append])
    loop.add_sink(bad)  # a second copy gets its own name
    loop.run(0.1)
    assert loop.stats.steps == 10 and len(seen) == 10
    assert loop.stats.sink_errors == {"bad": 10, "bad#2": 10}
    assert "display gone" in loop.stats.last_error


def test_sink_decimation():
    a, b = [], []
    loop = make(sinks=[every(3, a.append)])
    loop.add_sink(b.append, every=2)
    loop.run(0.1)
    assert [f.k for f in a] == [1, 4, 7, 10] and [f.k for f in b] == [1, 3, 5, 7, 9]
    with pytest.raises(ValueError):
        loop.add_sink(b.append, every=0)


def test_frames_are_read_only_copies():
    got = []
    loop = make(sinks=[got.append])
    loop.step_frame()
    with pytest.raises(ValueError):
        got[0].x[0] = 99.0
    assert loop.x[0] != 99.0


@pytest.mark.parametrize("bad", [RuntimeError("unplugged"), np.array([np.nan]), np.array([1.0, 2.0]), "junk"])
def test_bad_input_is_counted_and_previous_controls_held(bad):
    n = [0]

    def source(t, x):
        n[0] += 1
        if n[0] == 3:
            if isinstance(bad, Exception):
                raise bad
            return bad
        return np.array([float(n[0])])

    frames = []
    loop = make(input_source=source, sinks=[frames.append])
    loop.run(0.05)
    assert loop.stats.input_errors == 1 and loop.stats.steps == 5
    assert [float(f.u[0]) for f in frames] == [1.0, 2.0, 2.0, 4.0, 5.0]


def test_divergence_pauses_on_last_good_state_and_reset_recovers():
    def blowup(t, x, u):
        return x * x  # x = 1 / (1 - t) blows up at t = 1

    loop = RealtimeLoop(blowup, [1.0], [0.0], clock=ManualClock(), names=("y",), limits=np.array([1e3]))
    loop.run(2.0)
    assert loop.paused and loop.fault and "diverged" in loop.fault and "state y" in loop.fault
    assert loop.stats.faults == 1
    assert np.isfinite(loop.x).all() and abs(loop.x[0]) <= 1e3
    assert 0.9 < loop.t <= 1.01  # RK4 lags the exact blow-up slightly
    assert loop.stats.paused_frames > 0  # the loop kept serving frames (sinks, inputs)
    loop.reset()
    loop.resume()
    loop.step_frame()
    assert loop.fault is None and loop.k == 1 and not loop.paused


def test_model_exception_is_a_fault_not_a_crash():
    def broken(t, x, u):
        raise ZeroDivisionError("bad table")

    loop = RealtimeLoop(broken, [1.0], [0.0], clock=ManualClock())
    f = loop.step_frame()
    assert f.paused and "ZeroDivisionError" in loop.fault


def test_recorder_exception_is_counted():
    class Broken:
        def record(self, frame):
            raise OSError("disk full")

    loop = make(recorder=Broken())
    loop.run(0.03)
    assert loop.stats.recorder_errors == 3 and loop.stats.steps == 3


def test_constructor_validation():
    with pytest.raises(ValueError):
        make(rate_hz=0.0)
    with pytest.raises(ValueError):
        make(max_catchup=-1)
    with pytest.raises(ValueError):
        RealtimeLoop(lag, [np.nan], [1.0])
    with pytest.raises(TypeError):
        make(input_source=42)
    with pytest.raises(ValueError):
        make().run(-1.0)


def test_system_clock_is_monotonic_and_the_default():
    c = SystemClock()
    a = c.now()
    c.sleep(0.0)
    c.sleep(-1.0)  # negative waits are ignored, not errors
    assert c.now() >= a
    assert isinstance(RealtimeLoop(lag, [0.0], [1.0]).clock, SystemClock)


def test_rk4_step_matches_exact_solution_to_fourth_order():
    # x' = u - x, x(0) = 0, u = 1: x(dt) = 1 - exp(-dt); RK4 error is dt^5 / 120
    for dt in (0.1, 0.01):
        x = rk4_step(lag, 0.0, np.array([0.0]), np.array([1.0]), dt)
        assert abs(x[0] - (1 - math.exp(-dt))) < dt**5 / 100


# ------------------------------------------------------------------ step rate


def _piloted_run(tr, rate, duration=5.0):
    d = Doublet(start=0.5, amplitude=0.5, width=0.5)

    def source(t, x):  # longitudinal, then lateral, then pedal doublets
        return tr.u + np.array([d(t), 0.0, 0.5 * d(t - 1.0), 0.2 * d(t - 2.0), 0.0])

    loop = RealtimeLoop(tr.helicopter.derivatives, tr.x, tr.u, rate_hz=rate, input_source=source, clock=ManualClock())
    xs = [loop.step_frame().x for _ in range(int(round(duration * rate)))]
    assert loop.fault is None
    return np.array(xs)


def test_100hz_is_converged_against_200hz(hover):
    assert DEFAULT_RATE_HZ == 100.0
    a = _piloted_run(hover, 100.0)
    b = _piloted_run(hover, 200.0)[1::2]  # the same instants t = 0.01, 0.02, ...
    c = _piloted_run(hover, 400.0)[3::4]
    assert a.shape == b.shape == (500, NX)
    tol = {
        "u": 1e-4,
        "v": 1e-4,
        "w": 1e-4,  # ft/s
        "p": 2e-5,
        "q": 2e-5,
        "r": 2e-5,  # rad/s
        "q0": 1e-6,
        "q1": 1e-6,
        "q2": 1e-6,
        "q3": 1e-6,  # quaternion
        "x_n": 1e-4,
        "y_e": 1e-4,
        "z_d": 1e-4,  # ft
        "a1s": 1e-4,
        "b1s": 1e-4,  # rad (0.006 deg)
        "a1s_dot": 5e-3,
        "b1s_dot": 5e-3,  # rad/s
        "omega": 1e-4,
        "p_gas": 1e-2,
    }  # rad/s, hp
    for name, tl in tol.items():
        i = state.INDEX[name]
        diff = np.max(np.abs(a[:, i] - b[:, i]))
        assert diff < tl, f"{name}: 100 Hz and 200 Hz differ by {diff:.3g} (tolerance {tl:g})"
    # the inputs really excited the aircraft (otherwise agreement would prove nothing)
    assert np.ptp(a[:, X_P]) > 0.02 and np.ptp(a[:, X_A1SDOT]) > 0.3
    # and the difference shrinks by about 2^4 per halving of the step: RK4 is in its
    # asymptotic range at 100 Hz, not merely stable
    i = X_A1S
    ratio = np.max(np.abs(a[:, i] - b[:, i])) / np.max(np.abs(b[:, i] - c[:, i]))
    assert 10.0 < ratio < 25.0


def test_flapping_mode_sits_well_inside_rk4_stability_at_100hz(hover):
    lam = linearize_full(hover).eigenvalues()
    fast = lam[np.argmax(np.abs(lam))]
    assert 55.0 < abs(fast) < 75.0  # the flapping mode near 64 rad/s
    z = fast / DEFAULT_RATE_HZ
    amp = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24  # RK4 amplification factor
    assert abs(amp) < 1.0  # stable
    assert abs(amp / np.exp(z) - 1.0) < 2e-3  # accurate per step
