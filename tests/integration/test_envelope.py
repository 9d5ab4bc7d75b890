"""The flight envelope that ends runs (helidyn.integrate.envelope): the ground, the atmosphere's range,
rotor speed, airspeed, load factor and angular rates; the outcome of simulate, the batch and the CLI."""

import json
import math

import numpy as np
import pytest

from helidyn.analysis.trim import TrimCondition, trim
from helidyn.environment.atmosphere import H_MAX, H_MIN
from helidyn.integrate import envelope as ev
from helidyn.integrate.batch import batch_simulate, run_compiled
from helidyn.integrate.envelope import Envelope, envelope_check, lowest_point_depth
from helidyn.model.assembly import derivatives_core, derivatives_state
from helidyn.model.controls import travel_ranges
from helidyn.model.helicopter import Helicopter
from helidyn.model.indices import (
    D_NZ,
    D_TOTAL,
    NDIAG,
    NX,
    P_CP0_X,
    P_G,
    P_GROUND_ELEV,
    P_MASS,
    P_OMEGA0,
    P_RPM_MODE,
    P_WIND_N,
    U_COL,
    X_OMEGA,
    X_P,
    X_Q,
    X_Q0,
    X_R,
    X_U,
    X_W,
    X_ZD,
)
from helidyn.model.rigid_body import dcm_body_to_ned
from helidyn.sim.inputs import ControlInputs, Step
from helidyn.sim.run import simulate
from helidyn.units import FPS_PER_KT

LIM = Envelope().array()


@pytest.fixture(scope="module")
def tr500(heli):
    """60 kt at 500 ft: above the default ground at 0 ft."""
    tr = trim(heli, TrimCondition(airspeed=60 * FPS_PER_KT, altitude=500.0))
    assert tr.success
    return tr


def _code(x, prm, lim=LIM, u=None):
    x = np.ascontiguousarray(x, dtype=float)
    xd, dg = np.empty(NX), np.empty(NDIAG)
    derivatives_state(0.0, x, np.asarray(u, dtype=float), prm, xd, dg)
    return envelope_check(x, dg, prm, lim)


def _depth_numpy(x, prm):
    """The lowest contact point's depth below the terrain, from the direction-cosine matrix."""
    c = dcm_body_to_ned(*x[X_Q0 : X_Q0 + 4])
    pts = prm[P_CP0_X : P_CP0_X + 12].reshape(4, 3)
    return x[X_ZD] + max(c[2] @ p for p in pts) + prm[P_GROUND_ELEV]


def test_each_limit_gives_its_code(tr500):
    """Each limit, crossed alone from a state inside the envelope, gives its own code; the state
    just inside gives none.  Crossings by a small margin (1e-6 of the limit) show the comparison
    sits at the limit itself."""
    prm, u = tr500.helicopter.prm, tr500.u
    x0 = tr500.x.copy()
    assert _code(x0, prm, u=u) == ev.INSIDE
    om0 = prm[P_OMEGA0]

    def at(i, v):
        x = x0.copy()
        x[i] = v
        return _code(x, prm, u=u)

    no_ground = Envelope(ground=False).array()
    assert at(X_OMEGA, 1.3 * om0 * (1 + 1e-6)) == ev.ROTOR_OVERSPEED
    assert at(X_OMEGA, 1.3 * om0 * (1 - 1e-6)) == ev.INSIDE
    assert at(X_OMEGA, 0.5 * om0 * (1 - 1e-6)) == ev.ROTOR_UNDERSPEED
    assert at(X_OMEGA, 0.5 * om0 * (1 + 1e-6)) == ev.INSIDE
    for i, code in ((X_P, ev.ROLL_RATE), (X_Q, ev.PITCH_RATE), (X_R, ev.YAW_RATE)):
        assert at(i, -2 * math.pi * (1 + 1e-6)) == code
        assert at(i, 2 * math.pi * (1 - 1e-6)) == ev.INSIDE
    # the airspeed relative to the air (no wind here): 300 kt along the body x axis
    x0[X_U + 1 : X_U + 3] = 0.0  # v = w = 0
    assert at(X_U, 300 * FPS_PER_KT * (1 + 1e-6)) == ev.AIRSPEED_HIGH
    assert at(X_U, 300 * FPS_PER_KT * (1 - 1e-6)) == ev.INSIDE
    # at rest in a 310 kt wind (an air speed of 310 kt, a body velocity of zero): beyond the limit
    still = x0.copy()
    still[X_U : X_U + 3] = 0.0
    windy = prm.copy()
    windy[P_WIND_N] = 310 * FPS_PER_KT
    assert _code(still, windy, Envelope(ground=False).array(), u) == ev.AIRSPEED_HIGH
    assert _code(still, prm, Envelope(ground=False).array(), u) != ev.AIRSPEED_HIGH
    x0 = tr500.x.copy()
    # altitude: the atmosphere's range (ground off for the lower end)
    x = x0.copy()
    x[X_ZD] = -(H_MIN - 1.0)
    assert _code(x, prm, no_ground, u) == ev.ALTITUDE_LOW
    assert _code(x, prm, LIM, u) == ev.GROUND_IMPACT  # with a ground, the ground comes first
    x[X_ZD] = -(H_MAX + 1.0)
    assert _code(x, prm, no_ground, u) == ev.ALTITUDE_HIGH
    # the constant-rotor-speed model (9 DOF) has no rotor-speed limit to pass
    p9 = prm.copy()
    p9[P_RPM_MODE] = 1.0
    x = x0.copy()
    x[X_OMEGA] = 2 * om0
    assert _code(x, p9, u=u) == ev.INSIDE


def test_load_factor_limits_read_the_nz_output(tr500):
    """The envelope's load factor is the model's ``nz`` output (the same loads): equal to round-off
    in a pitching state; the limits sit at -4 g and +8 g of that load factor."""
    prm, u = tr500.helicopter.prm, tr500.u.copy()
    x = tr500.x.copy()
    x[X_W] += 15.0  # a gust-like change of incidence: the rotor's thrust changes, nz differs from 1
    xd, dg = np.empty(NX), np.empty(NDIAG)
    derivatives_core(0.0, x, u, prm, xd, dg)
    weight = prm[P_MASS] * prm[P_G]
    nz = -dg[D_TOTAL + 2] / weight
    assert nz == pytest.approx(dg[D_NZ], rel=1e-15) and abs(nz - 1.0) > 0.05
    assert envelope_check(x, dg, prm, LIM) == ev.INSIDE
    for n, code in (
        (8.0 * (1 + 1e-9), ev.LOAD_FACTOR_HIGH),
        (8.0 * (1 - 1e-9), ev.INSIDE),
        (-4.0 * (1 + 1e-9), ev.LOAD_FACTOR_LOW),
        (-4.0 * (1 - 1e-9), ev.INSIDE),
    ):
        dg[D_TOTAL + 2] = -n * weight
        assert envelope_check(x, dg, prm, LIM) == code, n


def test_lowest_point_against_the_direction_cosines(tr500):
    """The compiled lowest-point depth equals the one computed with the direction-cosine matrix,
    level and at large attitudes; in the 500 ft trim the skids are 500 ft minus their distance
    below the c.g. above the ground."""
    prm = tr500.helicopter.prm
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = tr500.x.copy()
        q = rng.normal(size=4)
        x[X_Q0 : X_Q0 + 4] = q / np.linalg.norm(q)
        x[X_ZD] = rng.uniform(-600.0, 50.0)
        assert lowest_point_depth(x, prm) == pytest.approx(_depth_numpy(x, prm), abs=1e-12)
    skid_below_cg = max(prm[P_CP0_X + 2 : P_CP0_X + 12 : 3])  # body z of the contact points, level
    assert skid_below_cg > 4.0  # the AH-1G's skids are about 5 ft below its c.g.
    assert -lowest_point_depth(tr500.x, prm) == pytest.approx(500.0 - skid_below_cg, abs=0.5)  # trim attitude


def test_ground_impact_ends_the_run_with_its_history(tr500):
    """The issue's dive (collective fully down from 60 kt): "ground impact", not "completed"; the
    history ends at the first state with the skids at or below the ground, the one before is
    above it; the compiled loop and the reference loop end at the same step with the same rows."""
    inp = ControlInputs(col=Step(start=0.5, amplitude=-20.0))
    a = simulate(tr500, 30.0, inputs=inp)
    b = simulate(tr500, 30.0, inputs=inp, _force_python=True)
    assert a.outcome == b.outcome == "ground impact" and not a.success
    assert a.message == b.message and a.message.startswith("hit the ground at t = ")
    assert np.array_equal(a.states(), b.states())
    prm = tr500.helicopter.prm
    xs = a.states()
    assert _depth_numpy(xs[-1], prm) > 0.0 >= _depth_numpy(xs[-2], prm)
    assert f"t = {a.t[-1]:.3f} s" in a.message and a.t[-1] < 30.0
    assert "descent rate" in a.message and "fpm" in a.message
    assert a.meta["outcome"] == "ground impact" and a.meta["terrain_ft"] == 0.0


def test_a_higher_terrain_is_hit_sooner_and_no_ground_flies_on(tr500):
    inp = ControlInputs(col=Step(start=0.5, amplitude=-20.0))
    base = simulate(tr500, 30.0, inputs=inp)
    high = simulate(tr500, 30.0, inputs=inp, ground_elevation=300.0)
    assert high.outcome == "ground impact" and high.t[-1] < base.t[-1]
    assert "terrain at 300.0 ft" in high.message
    free = simulate(tr500, 8.0, inputs=inp, envelope=Envelope(ground=False))
    assert free.outcome in ("completed", "envelope exceeded")
    assert free.meta["terrain_ft"] is None


def test_a_start_below_the_terrain_is_refused(trim_60kt, tr500):
    """A sea-level trim has its skids 5.9 ft under a ground at 0 ft: refused, saying what to do;
    without a ground it runs (the paper's responses far from the ground)."""
    with pytest.raises(ValueError, match=r"the start at altitude 0.0 ft has the helicopter's lowest point 5\.\d ft "):
        simulate(trim_60kt, 1.0)
    assert simulate(trim_60kt, 0.2, envelope=Envelope(ground=False)).outcome == "completed"
    with pytest.raises(ValueError, match="start higher"):
        simulate(tr500, 1.0, ground_elevation=498.0)
    outside = "the start is outside the flight envelope: left the envelope at t = 0.000 s: airspeed 60.0 kt above"
    with pytest.raises(ValueError, match=outside):
        simulate(tr500, 1.0, envelope=Envelope(airspeed_max_fps=50 * FPS_PER_KT))


def test_rotor_overspeed_ends_the_run_with_the_limit_named(tr500):
    """Collective down: the rotor speeds up before the governor catches it; a 101 % limit ends the run
    at the first step beyond it, and the message gives the value and the limit."""
    inp = ControlInputs(col=Step(start=0.5, amplitude=-4.0))
    h = simulate(tr500, 5.0, inputs=inp, envelope=Envelope(rotor_speed_max=1.01))
    assert h.outcome == "envelope exceeded"
    om = h["omega"] / tr500.helicopter.prm[P_OMEGA0]
    assert om[-1] > 1.01 >= om[-2]
    assert h.message.startswith(f"left the envelope at t = {h.t[-1]:.3f} s: rotor speed {100 * om[-1]:.1f} % ")
    assert h.message.endswith("above the limit 101 %")


def test_batch_vehicles_stop_each_at_its_own_limit(tr500):
    """In a batch, the vehicle that dives stops at the ground with its code, the other flies on;
    each equals its own single run."""
    n = 1500
    us = np.repeat(tr500.u[None, None, :], n + 1, axis=1).repeat(2, axis=0)
    us[1, 50:, U_COL] = travel_ranges(tr500.helicopter.aircraft)[U_COL][0]  # collective fully down
    x0 = np.array([tr500.x, tr500.x])
    xs, _, done, codes = batch_simulate(tr500.helicopter.prm, x0, us, 0.01, outputs=False)
    assert done[0] == n and codes[0] == ev.INSIDE
    assert done[1] < n and codes[1] == ev.GROUND_IMPACT
    assert ev.CODE_NAMES[codes[1]] == "ground" and ev.outcome_of(codes[1]) == "ground impact"
    one, _, d1, c1 = run_compiled(tr500.helicopter.prm, tr500.x, us[1], 0.01)
    assert (d1, c1) == (done[1], codes[1]) and np.array_equal(one[: d1 + 1], xs[1, : d1 + 1])
    assert (
        _depth_numpy(xs[1, done[1]], tr500.helicopter.prm)
        > 0.0
        >= _depth_numpy(xs[1, done[1] - 1], tr500.helicopter.prm)
    )


def test_skid_contact_carries_the_helicopter_and_a_crash_is_still_one(ah1g):
    """With ground contact the skids may touch: parked on them the run completes; dropped from 60 ft
    with the collective down, the gear cannot hold it and the skids go more than 1 ft in."""
    from helidyn.analysis.ground import on_ground

    h = Helicopter(ah1g, ground_contact=True)
    g = on_ground(h)
    assert g.success
    parked = simulate(g.x, 2.0, helicopter=h, controls=g.u)
    assert parked.outcome == "completed"
    x = g.x.copy()
    x[X_ZD] -= 60.0
    u = g.u.copy()
    dropped = simulate(x, 10.0, helicopter=h, controls=u)
    assert dropped.outcome == "ground impact"
    assert "(skid contact on: the skids " in dropped.message
    assert "a crash is more than 1 ft or a load factor beyond -4 to 8 g" in dropped.message
    last = dropped.states()[-1]
    assert _depth_numpy(last, h.prm) > 1.0 or dropped["nz"][-1] > 8.0


def test_cli_outcomes_exit_codes_and_sidecar(tmp_path, capsys):
    """The CLI says the outcome (also with --quiet), writes it in the JSON sidecar and exits 1; a start
    below the terrain is a usage error (2); --terrain none flies at sea level; --limit is checked."""
    from helidyn.cli.main import main

    out = tmp_path / "d"
    code = main(
        [
            "simulate",
            "--speed",
            "60kt",
            "--duration",
            "30s",
            "--input",
            "col=step,amplitude=-100%,start=1",
            "--output",
            str(out),
            "--quiet",
            "--output-rate",
            "10Hz",
        ]
    )
    err = capsys.readouterr().err
    assert code == 1
    assert err.strip().splitlines()[-1].startswith("helidyn: ground impact: hit the ground at t = ")
    meta = json.loads((out / "simulation.json").read_text())
    assert meta["outcome"] == "ground impact" and meta["success"] is False and meta["rows"] > 10
    assert main(["simulate", "--altitude", "0ft", "--duration", "0.1s", "--quiet"]) == 2
    assert "below the terrain at 0.0 ft" in capsys.readouterr().err
    assert (
        main(
            [
                "simulate",
                "--altitude",
                "0ft",
                "--terrain",
                "none",
                "--duration",
                "0.1s",
                "--quiet",
                "--output",
                str(tmp_path / "n"),
            ]
        )
        == 0
    )
    assert main(["simulate", "--duration", "0.1s", "--limit", "rotor_speed_max=99%"]) == 2
    assert (
        "--limit: envelope limit rotor_speed_max = '99%': must be at least 100 % (e.g. 130%)" in capsys.readouterr().err
    )
    assert main(["simulate", "--duration", "0.1s", "--terrain", "5kt"]) == 2
    assert "--terrain: unknown length unit 'kt'" in capsys.readouterr().err


def test_envelope_from_user_units_and_refusals():
    e = Envelope.from_user(
        rotor_speed_max="120%",
        airspeed_max="250kt",
        angular_rate_max="180deg/s",
        load_factor_max="6g",
        load_factor_min=-2,
        penetration="6in",
    )
    assert (e.rotor_speed_max, e.load_factor_max, e.load_factor_min, e.penetration_ft) == (1.2, 6.0, -2.0, 0.5)
    assert e.airspeed_max_fps == pytest.approx(250 * FPS_PER_KT) and e.angular_rate_max == pytest.approx(math.pi)
    for kw, msg in (
        ({"rotor_speed_max": "1.2"}, "must be at least 100 %"),
        ({"rotor_speed_max": "130g"}, "write a number in %, e.g. 130%"),
        ({"load_factor_max": "6%"}, "write a number in g, e.g. 8g"),
        ({"airspeed_max": "5ft"}, "unknown speed unit 'ft'"),
        ({"rotor_speed_min": "nan"}, "write a number in %"),
        ({"speed": "3"}, "envelope limit 'speed': use one of"),
    ):
        with pytest.raises(ValueError, match=msg):
            Envelope.from_user(**kw)
    with pytest.raises(ValueError, match="envelope rotor_speed_max = 0.9: must be a number from 1 to inf"):
        Envelope(rotor_speed_max=0.9)


def test_real_time_loop_pauses_where_a_flight_crashes(ah1g):
    """The real-time loop runs the same check each step: dropped from 60 ft onto its skids the
    helicopter crashes; the loop keeps the crash state, pauses there with the outcome, and the
    frames after it are paused (a reset would fly on)."""
    from helidyn.analysis.ground import on_ground
    from helidyn.integrate.envelope import violation
    from helidyn.realtime.clock import ManualClock
    from helidyn.realtime.loop import RealtimeLoop

    h = Helicopter(ah1g, ground_contact=True, ground_effect=True)
    g = on_ground(h)
    x0 = g.x.copy()
    x0[X_ZD] -= 60.0
    env = Envelope()
    loop = RealtimeLoop(
        h.derivatives, x0, g.u, clock=ManualClock(), check=lambda t, x, u: violation(t, x, u, h.prm, env)
    )
    loop.run(5.0)
    assert loop.stats.outcome == "ground impact" and loop.paused
    assert loop.fault.startswith("ground impact: hit the ground at t = ")
    assert loop.stats.paused_frames > 0 and loop.stats.faults == 1
    ended = violation(loop.t, loop.x, loop.u, h.prm, env)
    assert ended is not None and ended[0] == "ground impact"
    # parked on the skids, the same check lets the flight go on
    parked = RealtimeLoop(
        h.derivatives, g.x, g.u, clock=ManualClock(), check=lambda t, x, u: violation(t, x, u, h.prm, env)
    )
    parked.run(2.0)
    assert parked.stats.outcome == "completed" and parked.fault is None


def test_fly_refuses_a_start_outside_the_envelope():
    from helidyn.realtime.fly import fly

    with pytest.raises(ValueError, match="the start is outside the flight envelope: left the envelope at t = 0.000 s"):
        fly(
            start="trim",
            speed=60 * FPS_PER_KT,
            altitude=500.0,
            duration=0.1,
            status=False,
            envelope=Envelope(airspeed_max_fps=50 * FPS_PER_KT),
        )


def test_engine_failure_decays_the_throttle_and_ends_on_the_ground(heli):
    """The throttle input: the switch goes from 1 to 0 at t = 1 s; the throttle state decays with
    the engine's time constant, exp(-(t - 1)/tau_T), to RK4's accuracy; in a hover at 500 ft with the
    collective held the helicopter sinks and hits the ground (the outcome says when).  The compiled
    and the reference loop agree bit for bit, and the CLI's --engine-failure is the same input."""
    from helidyn.model.indices import P_TAU_T
    from helidyn.sim.inputs import engine_failure

    tr = trim(heli, TrimCondition(airspeed=0.0, altitude=500.0))
    inp = ControlInputs(throttle=engine_failure(1.0))
    a = simulate(tr, 20.0, inputs=inp)
    assert a.outcome == "ground impact" and a.t[-1] > 3.0
    t, sw, xt = a.t, a["u_throttle"], a["throttle"]
    assert np.all(sw[t < 1.0 - 1e-9] == 1.0) and np.all(sw[t >= 1.0 - 1e-9] == 0.0)
    later = t >= 1.0 - 1e-9
    expected = np.exp(-(t[later] - t[later][0]) / heli.prm[P_TAU_T])
    assert np.max(np.abs(xt[later] - expected)) < 1e-8  # RK4 on a linear lag, 0.01 s steps, tau 2 s
    assert a["rotor_rpm"][-1] < a["rotor_rpm"][0]
    b = simulate(tr, 20.0, inputs=inp, _force_python=True)
    assert b.outcome == a.outcome and np.array_equal(a.states(), b.states())
    # the throttle stays within its switch's 0..1 whatever the input asks
    over = simulate(tr, 0.5, inputs=ControlInputs(throttle=Step(start=0.1, amplitude=3.0)))
    assert np.all(over["u_throttle"] == 1.0)


def test_cli_engine_failure_and_throttle_input(tmp_path, capsys):
    from helidyn.cli.main import main
    from helidyn.sim.inputs.spec import parse_control_input

    ctl, inp = parse_control_input("throttle=step,amplitude=-100%,start=1", {})
    assert ctl == "throttle" and inp(np.array([0.5, 1.5])).tolist() == [0.0, -1.0]
    with pytest.raises(ValueError, match="the throttle's amplitude is a fraction of its switch"):
        parse_control_input("throttle=step,amplitude=-1in,start=1", {})
    args = ["simulate", "--speed", "0kt", "--duration", "30s", "--quiet", "--output-rate", "10Hz"]
    assert main([*args, "--engine-failure", "1s", "--output", str(tmp_path / "a")]) == 1
    err_a = capsys.readouterr().err.strip().splitlines()[-1]
    assert main([*args, "--input", "throttle=step,amplitude=-1,start=1", "--output", str(tmp_path / "b")]) == 1
    err_b = capsys.readouterr().err.strip().splitlines()[-1]
    assert err_a == err_b and err_a.startswith("helidyn: ground impact: hit the ground at t = ")
    assert (tmp_path / "a" / "simulation.csv").read_bytes() == (tmp_path / "b" / "simulation.csv").read_bytes()
    assert main(["simulate", "--engine-failure", "-1s", "--duration", "1s"]) == 2
    assert "--engine-failure -1s: must be a time >= 0 s" in capsys.readouterr().err


def test_vertical_descent_at_zero_airspeed_is_the_90_degree_flight_path():
    """``--speed 0kt --climb -1000fpm`` is a vertical descent: the same trim as 1000 fpm at -90 deg."""
    from helidyn.cli.main import main

    a = TrimCondition(airspeed=0.0, climb_rate=-1000 / 60).validate()
    b = TrimCondition(airspeed=1000 / 60, flight_path_angle=-math.pi / 2).validate()
    assert a == b and a.describe() == "vertical descent 1000 ft/min, altitude 0 ft"
    ta, tb = trim(None, a), trim(None, b)
    assert ta.success and np.array_equal(ta.x, tb.x) and np.array_equal(ta.u, tb.u)
    assert main(["trim", "--speed", "0kt", "--climb", "-1000fpm", "--quiet"]) == 0
    with pytest.raises(ValueError, match=r"exceeds the airspeed .* \(a vertical climb or descent: airspeed 0"):
        TrimCondition(airspeed=5.0, climb_rate=-10.0).validate()


def test_the_issue_hover_in_turbulence_hits_the_ground(tmp_path, capsys):
    """The first case of the issue: a hover at 500 ft in light turbulence with the example SCAS, an
    hour asked for; it used to end "completed" at -214,002 ft.  Now it ends at the ground, exit 1,
    with the time, and the file keeps the history up to there."""
    from helidyn.cli.main import main

    out = tmp_path / "h"
    args = ["simulate", "--speed", "0kt", "--altitude", "500ft", "--duration", "3600s", "--turbulence", "light"]
    code = main(
        [*args, "--seed", "3", "--scas", "ah1g_example", "--output", str(out), "--quiet", "--output-rate", "1Hz"]
    )
    assert code == 1
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("helidyn: ground impact: hit the ground at t = ")
    t_end = float(last.split("t = ")[1].split(" s")[0])
    meta = json.loads((out / "simulation.json").read_text())
    assert meta["outcome"] == "ground impact" and 10.0 < t_end < 3600.0 and meta["t_end_s"] == pytest.approx(t_end)


def test_a_recorded_crash_replays_bit_for_bit_and_says_how_it_ended(ah1g, tmp_path, capsys):
    """A flight that crashes is recorded up to the crash; replay reproduces it bit for bit and names
    how the recorded flight ended (the real-time loop's outcome in the recording's header)."""
    from helidyn.analysis.ground import on_ground
    from helidyn.cli.main import main
    from helidyn.integrate.envelope import violation
    from helidyn.realtime.clock import ManualClock
    from helidyn.realtime.loop import RealtimeLoop
    from helidyn.realtime.recording import FlightRecorder
    from helidyn.realtime.replay import read_recording, replay

    h = Helicopter(ah1g, ground_contact=True, ground_effect=True)
    g = on_ground(h)
    x0 = g.x.copy()
    x0[X_ZD] -= 60.0
    path = tmp_path / "crash.csv"
    rec = FlightRecorder(path, x0=x0, dt=0.01, u0=g.u, helicopter=h)
    env = Envelope()
    loop = RealtimeLoop(
        h.derivatives, x0, g.u, clock=ManualClock(), recorder=rec, check=lambda t, x, u: violation(t, x, u, h.prm, env)
    )
    loop.run(4.0)
    rec.close(loop.stats)
    assert loop.stats.outcome == "ground impact"
    r = read_recording(path)
    assert r.header["loop_stats"]["outcome"] == "ground impact"
    assert replay(r).identical
    assert main(["replay", str(path)]) == 0
    out = capsys.readouterr().out
    assert "identical to the recording, bit for bit" in out
    assert "the recorded flight ended: ground impact: hit the ground at t = " in out
