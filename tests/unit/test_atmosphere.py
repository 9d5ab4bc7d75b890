"""1976 U.S. Standard Atmosphere against published table values (English units).

Reference values: U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF), English-unit
tables (T in deg R, p in lb/ft^2, rho in slug/ft^3, a in ft/s).  The tables
print 5 significant figures, so the tolerance is 0.05 %.
"""

import pytest

from helidyn.environment.atmosphere import standard_atmosphere

TABLE = [  # h ft, T R, p psf, rho slug/ft3, a ft/s
    (0.0, 518.67, 2116.2, 2.3769e-3, 1116.4),
    (5000.0, 500.84, 1760.9, 2.0482e-3, 1097.1),
    (10000.0, 483.03, 1455.6, 1.7556e-3, 1077.4),
    (20000.0, 447.42, 973.27, 1.2673e-3, 1036.9),
    (30000.0, 411.84, 629.66, 8.9068e-4, 994.85),
    (35000.0, 394.06, 499.34, 7.3820e-4, 973.14),
    (40000.0, 389.97, 393.13, 5.8727e-4, 968.08),
]


@pytest.mark.parametrize("h,T,p,rho,a", TABLE)
def test_table_values(h, T, p, rho, a):
    r, pp, t, aa = standard_atmosphere(h)
    assert t == pytest.approx(T, rel=5e-4)
    assert pp == pytest.approx(p, rel=5e-4)
    assert r == pytest.approx(rho, rel=5e-4)
    assert aa == pytest.approx(a, rel=5e-4)


def test_temperature_deviation_keeps_pressure_and_lowers_density():
    r0, p0, t0, _ = standard_atmosphere(4000.0)
    r1, p1, t1, _ = standard_atmosphere(4000.0, dT=36.0)  # ISA + 20 K
    assert p1 == p0 and t1 == pytest.approx(t0 + 36.0)
    assert r1 == pytest.approx(r0 * t0 / t1)


@pytest.mark.parametrize(
    "h,dT,msg",
    [
        (2e5, 0.0, "outside the standard atmosphere's range"),
        (float("nan"), 0.0, "outside"),
        (0.0, -600.0, "temperature deviation"),
    ],
)
def test_bad_input(h, dT, msg):
    with pytest.raises(ValueError, match=msg):
        standard_atmosphere(h, dT)
