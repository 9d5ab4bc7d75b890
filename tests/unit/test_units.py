import pytest

from helidyn.units import FPS_PER_KT, kt_to_fps, parse_quantity


def test_conversions():
    assert kt_to_fps(1.0) == pytest.approx(1.68781, rel=1e-5)
    assert parse_quantity("60kt", "speed") == pytest.approx(60 * FPS_PER_KT)
    assert parse_quantity("-5 deg", "angle") == pytest.approx(-0.0872665, rel=1e-5)
    assert parse_quantity("500fpm", "speed") == pytest.approx(500 / 60)
    assert parse_quantity("3", "angle", default_unit="deg") == pytest.approx(0.0523599, rel=1e-5)


@pytest.mark.parametrize("text", ["60 mph", "fast", "1e999kt"])
def test_bad_quantities(text):
    with pytest.raises(ValueError):
        parse_quantity(text, "speed")


@pytest.mark.parametrize(
    "text, kind, message",
    [
        # a unit of another quantity is refused, naming the units the quantity takes
        ("5Hz", "speed", "unknown speed unit 'Hz' in '5Hz'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s"),
        ("5ft", "time", "unknown time unit 'ft' in '5ft'; allowed: s"),
        ("3kt", "length", "unknown length unit 'kt' in '3kt'; allowed: ft, in, m"),
        ("5ft", "frequency", "unknown frequency unit 'ft' in '5ft'; allowed: Hz, hz"),
        ("3deg", "angular_rate", "unknown angular_rate unit 'deg' in '3deg'; allowed: rad/s, deg/s"),
        ("3deg/s", "angle", "unknown angle unit 'deg/s' in '3deg/s'; allowed: rad, deg"),
        ("7000kt", "weight", "unknown weight unit 'kt' in '7000kt'; allowed: lb"),
        ("5s", "power", "unknown power unit 's' in '5s'; allowed: hp"),
        # numbers that are not finite, or too large to mean anything
        ("1e999kt", "speed", "'1e999kt' is not a finite speed of at most 1e+12 in magnitude"),
        ("1e300kt", "speed", "'1e300kt' is not a finite speed of at most 1e+12 in magnitude"),
        (
            "9" * 400,
            "length",
            "'999999999999999999999999999...9999999' is not a finite length of at most 1e+12 in magnitude",
        ),
        (10**400, "time", "a number of more than 40 digits is not a finite time of at most 1e+12 in magnitude"),
        (float("nan"), "time", "nan is not a finite time of at most 1e+12 in magnitude"),
        # what is not a quantity at all
        (True, "speed", "True is not a speed; write a number with an optional unit"),
        (
            "5kt",
            "loudness",
            "unknown kind of quantity 'loudness'; "
            "kinds: speed, angle, angular_rate, length, power, time, frequency, weight",
        ),
    ],
)
def test_a_quantity_is_refused_with_one_clear_line(text, kind, message):
    with pytest.raises(ValueError) as e:
        parse_quantity(text, kind)
    assert str(e.value) == message
