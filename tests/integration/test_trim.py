"""Trim of the full nonlinear model: residuals, physics, drift, continuity, clear failures."""

import math

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.sweep import COLUMNS, sweep
from helidyn.analysis.trim import TOL_ACCEL, TOL_ANGULAR, TOL_FLAP, TrimCondition, TrimError, trim
from helidyn.integrate.rk4 import rk4
from helidyn.io.plots import plot_sweep
from helidyn.io.tables import SweepWriter
from helidyn.model.indices import X_A1S, X_A1SDOT, X_B1S, X_B1SDOT, X_GOVINT, X_OMEGA, X_P, X_PGAS, X_R, X_U, X_W
from helidyn.units import FPS_PER_KT

HELI = load_helicopter()
KT = FPS_PER_KT


def _check_equilibrium(res):
    h = res.helicopter
    xd = h.derivatives(0.0, res.x, res.u)
    assert np.all(np.abs(xd[X_U : X_W + 1]) <= TOL_ACCEL)
    assert np.all(np.abs(xd[X_P : X_R + 1]) <= TOL_ANGULAR)
    assert np.all(np.abs(xd[[X_A1SDOT, X_B1SDOT]]) <= TOL_FLAP)
    assert np.all(xd[[X_A1S, X_B1S]] == 0.0)  # flapping rates zero
    # rotor speed at its governed value, engine delivering the power required
    assert res.x[X_OMEGA] == h.aircraft.main_rotor.omega
    assert abs(xd[X_OMEGA]) < 1e-9 and abs(xd[X_PGAS]) < 1e-9 and xd[X_GOVINT] == 0.0


@pytest.mark.parametrize(
    "cond",
    [
        dict(airspeed=0.0),
        dict(airspeed=0.0, altitude=8000.0),
        dict(airspeed=60 * KT),
        dict(airspeed=140 * KT),
        dict(airspeed=30 * KT, sideslip=math.pi),  # rearward
        dict(airspeed=25 * KT, sideslip=math.pi / 2),  # sideward, to the right
        dict(airspeed=25 * KT, sideslip=-math.pi / 2),  # to the left
        dict(airspeed=60 * KT, climb_rate=1000 / 60),
        dict(airspeed=60 * KT, flight_path_angle=math.radians(-6)),
        dict(airspeed=1000 / 60, climb_rate=1000 / 60),  # vertical climb
        dict(airspeed=80 * KT, sideslip=math.radians(10)),
        dict(airspeed=80 * KT, lateral="wings_level"),
        dict(airspeed=80 * KT, lateral="ball_centred", turn_rate=math.radians(3)),
        dict(airspeed=80 * KT, turn_rate=math.radians(6)),
        dict(airspeed=80 * KT, bank=math.radians(-30)),
    ],
)
def test_trims_are_true_equilibria(cond):
    res = trim(HELI, **cond)
    assert res.success, res.message
    _check_equilibrium(res)


def test_turn_kinematics_and_options():
    r = trim(HELI, airspeed=80 * KT, bank=math.radians(30))
    # level-turn relation psi_dot = g tan(phi) / V holds when the lift is the only lateral force; here
    # the tail-rotor thrust and rotor side force (about 300 lb against W tan(phi) = 4600 lb) shift it
    # by up to ~7 %
    assert r.turn_rate == pytest.approx(32.174 * math.tan(math.radians(30)) / (80 * KT), rel=0.08)
    w = trim(HELI, airspeed=80 * KT, lateral="wings_level")
    assert w.attitude_deg["phi"] == 0.0 and abs(w.sideslip) > 0.0
    b = trim(HELI, airspeed=80 * KT, turn_rate=math.radians(6), lateral="ball_centred")
    out = b.helicopter.outputs(b.x, b.u)
    assert abs(out["total_Y"]) < 1e-3


def test_hover_power_is_momentum_plus_profile_power():
    """Expected band: the model's hover power = ideal induced power of the rotor thrust (momentum
    theory, no induced-power factor, as the paper) + profile power sigma delta/8 rho A (Omega R)^3 with
    delta from the paper's formula + tail-rotor power.  Predicted here from the trim's thrust and the
    formulas, independently of the rotor code; agreement within 2 % (the closed forms add small
    flapping-related terms)."""
    r = trim(HELI, airspeed=0.0)
    ac = HELI.aircraft
    rho, R, om = 0.0023769, ac.main_rotor.radius, ac.main_rotor.omega
    A = math.pi * R**2
    T = r.torque_ftlb["thrust_lb"]
    ct = T / (rho * A * (om * R) ** 2)
    delta = 0.009 + 0.3 * (6 * ct / (ac.main_rotor.solidity * ac.main_rotor.lift_slope)) ** 2
    p_ind = T**1.5 / math.sqrt(2 * rho * A) / 550
    p_prof = ac.main_rotor.solidity * delta / 8 * rho * A * (om * R) ** 3 / 550
    assert r.power_hp["main_rotor"] == pytest.approx(p_ind + p_prof, rel=0.02)
    # thrust exceeds weight by the fuselage and stabilizer download: a few per cent
    assert 1.01 < T / ac.mass.weight < 1.06
    assert 700 < r.power_hp["total"] < 820  # docs/equations 2.6, 10.1: ~760 hp


def test_simulation_from_trim_does_not_drift():
    """2 s with fixed controls: the state moves only as far as the trim residual (1e-6 ft/s^2) grown by
    the unstable hover modes (real part 0.13 1/s) allows: far below 1e-4 ft/s."""
    for kt in (0, 80):
        r = trim(HELI, airspeed=kt * KT)
        sim = rk4(r.helicopter.derivatives, r.x, 2.0, 0.005, u=r.u)
        d = sim.x[-1] - r.x
        assert np.max(np.abs(d[X_U : X_R + 1])) < 1e-4
        assert np.max(np.abs(d[[X_A1S, X_B1S]])) < 1e-7


def test_sweep_continuity_and_either_side(tmp_path):
    speeds = np.arange(0, 141, 5) * KT
    writer = SweepWriter(tmp_path, COLUMNS, "airspeed", speeds, name="up")
    up = sweep(HELI, "airspeed", speeds, on_point=writer)
    writer.close()
    down = sweep(HELI, "airspeed", speeds[::-1])
    assert up.success and down.success
    for col, jump in (("col_in", 0.25), ("lon_in", 0.25), ("theta_deg", 0.6), ("power_hp", 60.0)):
        v = up.column(col)
        assert np.max(np.abs(np.diff(v))) < jump, col  # no jumps between 5-kt neighbours
        assert np.allclose(v, down.column(col)[::-1], atol=1e-6), col
    # incremental files
    text = (tmp_path / "up.csv").read_text().splitlines()
    assert len(text) == len(speeds) + 1 and text[0].startswith("airspeed_kt,")
    import json

    assert len(json.loads((tmp_path / "up.json").read_text())["points"]) == len(speeds)
    png = plot_sweep(up, tmp_path / "up.png")
    assert (tmp_path / "up.png").stat().st_size > 10000 and png


def test_sweep_over_weight_and_cg():
    r = sweep(HELI, "weight", [7000, 8000, 9000], base=TrimCondition(airspeed=0.0))
    p = r.column("power_hp")
    assert r.success and p[0] < p[1] < p[2]
    c = sweep(HELI, "cg_station", [190, 196, 202], base=TrimCondition(airspeed=60 * KT))
    lon = c.column("lon_in")
    assert c.success and lon[0] > lon[1] > lon[2] or lon[0] < lon[1] < lon[2]


@pytest.mark.parametrize(
    "cond,text",
    [
        (dict(airspeed=250 * KT), "no equilibrium found"),
        (dict(airspeed=180 * KT), "lon control"),
        (dict(airspeed=60 * KT, climb_rate=5000 / 60), "power required"),
    ],
)
def test_impossible_requests_say_which_limit_and_by_how_much(cond, text):
    r = trim(HELI, **cond)
    assert not r.success and text in r.message
    assert r.x is None and r.helicopter is None  # never an unconverged state as a trim
    if "power" in text:
        assert "exceeds the power available 1100 hp by" in r.message
    with pytest.raises(TrimError):
        trim(HELI, raise_on_failure=True, **cond)


@pytest.mark.parametrize(
    "kw,text",
    [
        (dict(airspeed=-5.0), "must be >= 0"),
        (dict(airspeed=float("nan")), "finite"),
        (dict(airspeed=10.0, climb_rate=20.0), "exceeds the airspeed"),
        (dict(airspeed=50.0, climb_rate=1.0, flight_path_angle=0.1), "either climb_rate or flight_path_angle"),
        (dict(airspeed=50.0, turn_rate=0.1, bank=0.2), "either turn_rate or bank"),
        (dict(airspeed=50.0, lateral="crabbed"), "lateral"),
    ],
)
def test_bad_trim_requests(kw, text):
    with pytest.raises(TrimError, match=text):
        trim(HELI, **kw)


def test_blade_loading_above_ctm_gives_a_warning():
    """Table J-1's CTM, read as (C_T/sigma)max, is used only for a warning (the model has no stall)."""
    heavy = load_helicopter(HELI.aircraft.replace({"weight": 14000.0}))
    r = trim(heavy, airspeed=0.0, altitude=15000.0)
    assert any("exceeds CTM = 0.165" in w for w in r.warnings)
    assert trim(HELI, airspeed=60 * KT).warnings == []


def test_trim_refuses_altitudes_the_atmosphere_cannot_represent():
    """The 1976 standard atmosphere covers -16,404 ft to 104,987 ft; outside it the density would be
    clamped silently, so trim refuses, naming the altitude and the range."""
    with pytest.raises(TrimError, match="altitude = nan: must be a finite number"):
        trim(HELI, airspeed=0.0, altitude=float("nan"))
    for alt in (-30000.0, -100000.0, 120000.0):
        with pytest.raises(TrimError, match=r"outside the standard atmosphere's range \[-16404, 104987\] ft"):
            trim(HELI, airspeed=0.0, altitude=alt)
    assert trim(HELI, airspeed=60 * KT, altitude=-16000.0).success  # just inside: a dense-air trim
