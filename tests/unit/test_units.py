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
