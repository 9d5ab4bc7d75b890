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


# ----------------------------------------------------------------------------- the solver
def test_quasi_newton_solves_classic_nonlinear_systems_to_round_off():
    """MINPACK's test problems (More, Garbow & Hillstrom 1981) from their standard starts, and a system
    on which Newton's method diverges (|z0| > 1.39 for atan): each root to round-off."""
    from helidyn.analysis.trim import _newton

    def rosenbrock(z):
        return np.array([10.0 * (z[1] - z[0] ** 2), 1.0 - z[0]])

    def powell_badly_scaled(z):
        return np.array([1e4 * z[0] * z[1] - 1.0, math.exp(-z[0]) + math.exp(-z[1]) - 1.0001])

    def helical_valley(z):
        th = math.atan2(z[1], z[0]) / (2.0 * math.pi)
        return np.array([10.0 * (z[2] - 10.0 * th), 10.0 * (math.hypot(z[0], z[1]) - 1.0), z[2]])

    def broyden_tridiagonal(z):
        return (3.0 - 2.0 * z) * z - np.r_[0.0, z[:-1]] - 2.0 * np.r_[z[1:], 0.0] + 1.0

    def arctan(z):
        return np.array([math.atan(z[0]), z[1] ** 3 - 8.0])

    for fun, z0, root in (
        (rosenbrock, [-1.2, 1.0], [1.0, 1.0]),
        (powell_badly_scaled, [0.0, 1.0], [1.098159329699759e-05, 9.106146739867318]),
        (helical_valley, [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        (broyden_tridiagonal, -np.ones(10), None),
        (arctan, [3.0, 0.5], [0.0, 2.0]),
    ):
        z, r = _newton(fun, z0, maxfev=1000)
        assert np.all(np.abs(r) < 1e-13), fun.__name__
        if root is not None:
            assert np.allclose(z, root, rtol=1e-10, atol=1e-12), fun.__name__


@pytest.mark.parametrize(
    "aircraft, cond",
    [
        ("ah1g", dict(airspeed=0.0)),
        ("ah1g", dict(airspeed=140 * KT, altitude=5000.0)),
        ("ah1g", dict(airspeed=30 * KT, sideslip=math.pi)),
        ("ah1g", dict(airspeed=60 * KT, climb_rate=-1000 / 60)),
        ("ah1g", dict(airspeed=80 * KT, bank=math.radians(45))),
        ("ah1g", dict(airspeed=80 * KT, lateral="ball_centred", turn_rate=math.radians(3))),
        ("bo105", dict(airspeed=100 * KT)),
    ],
)
def test_trim_solver_finds_the_root_minpack_finds(aircraft, cond, monkeypatch):
    """The solver of its own and MINPACK's hybrid method (SciPy, kept as the fallback) give one root
    to round-off (over 900 conditions when written: at most 3e-14 of each vector's scale)."""
    import helidyn.analysis.trim as T

    h = HELI if aircraft == "ah1g" else load_helicopter(aircraft)
    a = trim(h, **cond)
    monkeypatch.setattr(T, "_solve", T._solve_minpack)
    b = trim(h, **cond)
    assert a.success and b.success, (a.message, b.message)
    for va, vb in ((a.x, b.x), (a.u, b.u)):
        assert np.abs(va - vb).max() <= 1e-12 * np.abs(vb).max()


def test_minpack_takes_over_where_the_solver_finds_no_root(monkeypatch):
    import helidyn.analysis.trim as T

    monkeypatch.setattr(T, "_newton", lambda fun, z0: (np.asarray(z0, dtype=float), fun(z0)))
    r = trim(HELI, airspeed=60 * KT)
    assert r.success and r.max_residual < 1.0
    assert r.x == pytest.approx(trim_60kt_x(), rel=0, abs=1e-10)


def trim_60kt_x():
    return trim(HELI, airspeed=60 * KT).x
