"""Quantities in the Python API: a number in the internal unit or a string with a unit, and the one-line
errors naming the argument (helidyn.quantity, TrimCondition, sweep values, Helicopter.state)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helidyn.analysis.sweep import _value, sweep_values
from helidyn.analysis.trim import TrimCondition, TrimError
from helidyn.quantity import as_optional_quantity, as_quantity
from helidyn.units import FPS_PER_KT, RAD_PER_DEG


@pytest.mark.parametrize(
    "value, kind, expected",
    [
        ("60kt", "speed", 60 * FPS_PER_KT),
        ("500fpm", "speed", 500 / 60),
        ("30m/s", "speed", 30 / 0.3048),
        ("3deg", "angle", 3 * RAD_PER_DEG),
        ("3deg/s", "angular_rate", 3 * RAD_PER_DEG),
        ("2000ft", "length", 2000.0),
        ("100m", "length", 100 / 0.3048),
        ("10s", "time", 10.0),
        ("50Hz", "frequency", 50.0),
        ("12.5", "speed", 12.5),  # a bare number in a string: the internal unit
        (12.5, "speed", 12.5),
        (7, "length", 7.0),
        (np.float32(0.25), "angle", 0.25),
        (np.int64(3), "time", 3.0),
    ],
)
def test_numbers_are_internal_and_strings_carry_their_unit(value, kind, expected):
    got = as_quantity(value, kind, "x")
    assert isinstance(got, float) and got == pytest.approx(expected, rel=1e-15)


def test_a_number_passes_through_exactly():
    v = 101.26859143
    assert as_quantity(v, "speed", "airspeed") == v
    assert as_optional_quantity(None, "speed", "climb_rate") is None


@pytest.mark.parametrize(
    "value, kind, message",
    [
        (
            "60ft",
            "speed",
            "airspeed = '60ft': unknown speed unit 'ft' in '60ft'; "
            "allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        ("fast", "speed", "airspeed = 'fast': cannot read 'fast' as a speed"),
        (math.nan, "speed", "airspeed = nan: must be a finite number (ft/s)"),
        (math.inf, "speed", "airspeed = inf: must be a finite number (ft/s)"),
        (1e13, "speed", "airspeed = 10000000000000.0: 10000000000000.0 is not a finite speed of at most 1e+12"),
        (10**400, "speed", "airspeed = an integer of more than 48 digits: a number of more than 40 digits"),
        ("9" * 300 + "kt", "speed", "airspeed = '" + "9" * 44 + "...9999999kt': '"),
        (True, "speed", "airspeed = True: give a number in ft/s or a string with a unit (e.g. '60kt'"),
        ([60], "speed", "airspeed = [60]: give a number in ft/s or a string with a unit"),
        (None, "speed", "airspeed = None: give a number in ft/s"),
    ],
)
def test_a_bad_quantity_is_one_line_naming_the_argument(value, kind, message):
    with pytest.raises(ValueError) as e:
        as_quantity(value, kind, "airspeed")
    text = str(e.value)
    assert text.startswith(message) and "\n" not in text
    assert len(text) < 400


def test_the_error_class_is_the_callers():
    with pytest.raises(TrimError):
        as_quantity("3kt", "angle", "bank", error=TrimError)


def test_trim_condition_reads_units_into_internal_fields():
    c = TrimCondition(
        airspeed="60kt", altitude="500ft", climb_rate="500fpm", sideslip="5deg", heading="90deg", turn_rate="3deg/s"
    )
    assert c.airspeed == pytest.approx(60 * FPS_PER_KT)
    assert c.altitude == 500.0 and c.climb_rate == pytest.approx(500 / 60)
    assert c.sideslip == pytest.approx(5 * RAD_PER_DEG) and c.heading == pytest.approx(math.pi / 2)
    assert c.turn_rate == pytest.approx(3 * RAD_PER_DEG) and c.bank is None
    assert c == TrimCondition(
        airspeed=60 * FPS_PER_KT,
        altitude=500.0,
        climb_rate=500 / 60,
        sideslip=5 * RAD_PER_DEG,
        heading=math.pi / 2,
        turn_rate=3 * RAD_PER_DEG,
    )
    d = c.to_dict()
    assert d["airspeed_kt"] == pytest.approx(60) and d["climb_rate_fpm"] == pytest.approx(500)
    assert d["heading_deg"] == pytest.approx(90) and d["turn_rate_deg_s"] == pytest.approx(3)
    assert d["bank_deg"] is None and d["lateral"] == "sideslip"
    assert TrimCondition(airspeed="100fps", flight_path_angle="-3deg").to_dict()["flight_path_deg"] == pytest.approx(-3)


def test_trim_condition_validates_after_reading_units():
    # a vertical descent given in ft/min becomes airspeed |climb rate| at -90 deg
    v = TrimCondition(airspeed="0kt", climb_rate="-1000fpm").validate()
    assert v.airspeed == pytest.approx(1000 / 60) and v.flight_path_angle == pytest.approx(-math.pi / 2)
    with pytest.raises(TrimError, match="exceeds the airspeed"):
        TrimCondition(airspeed="5kt", climb_rate="1000fpm").validate()


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(airspeed="60ft"), "airspeed = '60ft': unknown speed unit 'ft'"),
        (dict(altitude="60kt"), "altitude = '60kt': unknown length unit 'kt' in '60kt'; allowed: ft, in, m"),
        (dict(bank="30deg/s"), "bank = '30deg/s': unknown angle unit 'deg/s'"),
        (dict(turn_rate="3deg"), "turn_rate = '3deg': unknown angular_rate unit 'deg'"),
        (dict(climb_rate=[1.0]), "climb_rate = [1.0]: give a number in ft/s"),
        (dict(lateral="crabbed"), "lateral = 'crabbed': allowed 'sideslip', 'wings_level', 'ball_centred'"),
        (dict(lateral=None), "lateral = None: allowed"),
    ],
)
def test_trim_condition_refuses_a_wrong_unit_naming_the_field(kw, message):
    with pytest.raises(TrimError) as e:
        TrimCondition(**kw)
    assert str(e.value).startswith(message)


def test_sweep_values_read_the_variables_unit():
    assert sweep_values("airspeed", "0kt", "60kt", "20kt") == pytest.approx(
        [0, 20 * FPS_PER_KT, 40 * FPS_PER_KT, 60 * FPS_PER_KT]
    )
    assert sweep_values("altitude", 0, "1000ft", "500ft") == [0.0, 500.0, 1000.0]
    assert sweep_values("climb_rate", "-500fpm", "500fpm", "500fpm") == pytest.approx([-500 / 60, 0.0, 500 / 60])
    assert sweep_values("bank", "0deg", "30deg", "15deg") == pytest.approx([0, math.pi / 12, math.pi / 6])
    # a c.g. position: a bare number is inches (Table J-1), a unit converts
    assert _value("cg_station", 190, "v") == 190.0
    assert _value("cg_station", "190in", "v") == pytest.approx(190.0)
    assert _value("cg_station", "5m", "v") == pytest.approx(5 / 0.3048 * 12)
    assert _value("weight", "8000lb", "v") == 8000.0


@pytest.mark.parametrize(
    "args, message",
    [
        (("airspeed", "0kt", "60kt", "0kt"), "step = '0kt': must be > 0"),
        (("airspeed", "60kt", "0kt", "10kt"), "stop = '0kt' is below start = '60kt'"),
        (("airspeed", "0kt", "60ft", "10kt"), "stop = '60ft': unknown speed unit 'ft'"),
        (("airspeed", 0, 1e9, 1), "1000000001 sweep points"),
    ],
)
def test_bad_sweep_ranges(args, message):
    with pytest.raises(ValueError, match=message):
        sweep_values(*args)


def test_helicopter_state_takes_units(heli):
    x = heli.state(u="60kt", theta="-3deg", q="2deg/s", altitude="500ft")
    y = heli.state(u=60 * FPS_PER_KT, theta=-3 * RAD_PER_DEG, q=2 * RAD_PER_DEG, altitude=500.0)
    assert np.allclose(x, y, rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="altitude = '500kt': unknown length unit 'kt'"):
        heli.state(altitude="500kt")
