"""Tests of the fuselage model (App. F; docs/equations section 5).

Expected values are independent facts: the meaning of the Table J-1
coefficients (drag area at alpha = beta = 0, at alpha = 90 deg, at
beta = 90 deg, lift and pitching moment at zero angle), the AH-1G hover
download of docs/equations 5.1 (about 190 lb, 2.3 % of 8000 lb), properties of
rotations (the wind-to-body transformation keeps magnitudes), physics
(left-right symmetry, a passive body takes energy from the flow, the side
force opposes the sideslip), and the paper's continuity requirement.
"""

import math

import numpy as np
import pytest

from helidyn.model import fuselage as F

RHO = 0.002377
SPEED = 100.0
Q = 0.5 * RHO * SPEED**2

# AH-1G, Table J-1 (docs/equations 10.1).  YL2 reads 0 (notes 10.2); the
# "exercise" set uses the geometry estimate 410 ft^3 so that every term acts.
TABLE = dict(
    D1=5.5,
    D2=-4.01,
    D3=41.56,
    D4=141.16,
    D5=84.7,
    D6=156.1,
    XL0=-4.11,
    XL1=15.64,
    Y1=93.85,
    YL1=246.31,
    YL2=0.0,
    XM1=-6.901,
    XM2=280.405,
    XM3=300.0,
    XN1=-913.35,
    XN2=-600.0,
)
EXERCISE = dict(TABLE, YL2=410.0)
ORDER = ("D1", "D2", "D3", "D4", "D5", "D6", "XL0", "XL1", "Y1", "YL1", "YL2", "XM1", "XM2", "XM3", "XN1", "XN2")
SIGN = -1.0  # the project's lateral sign (notes 5.6)

FORCE_SCALE = max(abs(EXERCISE[k]) for k in ("D1", "D2", "D3", "D4", "D5", "D6", "XL0", "XL1", "Y1"))  # 156.1 ft^2
MOMENT_SCALE = max(abs(EXERCISE[k]) for k in ("YL1", "YL2", "XM1", "XM2", "XM3", "XN1", "XN2"))  # 913.35 ft^3

STEP_DEG = 0.1
STEP = math.radians(STEP_DEG)
# Continuity bound.  Along a unit-speed sweep of the flow direction:
#  * crossflow part: d(c|c|)/dtheta = 2|c| sqrt(1 - c^2) <= 1, so each
#    component changes at most at 1 x (largest area or volume) per rad;
#  * blend weight: slope 1/(15 deg) = 3.8/rad times |F_lo - F_hi| inside the
#    band, which for the AH-1G data stays below 0.17 x 156 ft^2 (forces) and
#    0.37 x 913 ft^3 (moments): <= 0.7 and 1.4 per rad;
#  * low-angle part inside the band (|alpha|, |beta| <= 30 deg): polynomial
#    slopes (2 D4 beta, Y1, XN1, ...) plus the turning of the wind axes,
#    below about 3.5/rad relative to the same scales.
# Sum below 6/rad: a continuous model never changes by more than
# SLOPE_BOUND * STEP = 1.05 % of the largest coefficient between neighbouring
# 0.1-deg samples, so a jump stands out as an outlier (a switch from the low-
# to the high-angle model without the band jumps by up to 17 %; meta-test).
SLOPE_BOUND = 6.0
STEP_BOUND = SLOPE_BOUND * STEP


def loads(c, speed=SPEED, params=EXERCISE, sign=SIGN):
    return F.fuselage_loads(speed * c[0], speed * c[1], speed * c[2], RHO, *(params[k] for k in ORDER), sign)


def direction(alpha, beta):
    return (math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta))


def max_steps(rows):
    """(largest force step / (q FORCE_SCALE), largest moment step / (q MOMENT_SCALE))."""
    arr = np.abs(np.diff(np.asarray(rows, dtype=float), axis=0))
    return (float(arr[:, :3].max()) / (Q * FORCE_SCALE), float(arr[:, 3:].max()) / (Q * MOMENT_SCALE))


SWEEP = np.radians(np.arange(-1799, 1801) * STEP_DEG)
SWEEP = np.append(SWEEP, SWEEP[0])  # close the circle across +-180 deg


# --------------------------------------------------------------------------
# angles
# --------------------------------------------------------------------------
def test_fuselage_angles():
    v, a, b = F.fuselage_angles(100.0, 0.0, 100.0)
    assert v == pytest.approx(math.sqrt(2.0) * 100.0)
    assert a == pytest.approx(math.pi / 4.0) and b == 0.0
    v, a, b = F.fuselage_angles(0.0, 50.0, 0.0)
    assert (v, a, b) == (50.0, 0.0, pytest.approx(math.pi / 2.0))
    assert F.fuselage_angles(-10.0, 0.0, -0.0)[1] == pytest.approx(-math.pi)
    assert F.fuselage_angles(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert F.fuselage_angles(5e-7, 5e-7, 0.0) == (0.0, 0.0, 0.0)


# --------------------------------------------------------------------------
# coefficient meanings (Table J-1) at the cardinal directions
# --------------------------------------------------------------------------
def test_axial_flow_uses_zero_angle_coefficients():
    x, y, z, l, m, n = loads((1.0, 0.0, 0.0), params=TABLE)
    assert x == pytest.approx(-Q * 5.5)  # drag D1 opposes u
    assert z == pytest.approx(Q * 4.11)  # lift XL0 = -4.11 ft^2 (down)
    assert m == pytest.approx(-Q * 6.901)  # XM1
    assert y == 0.0 and l == 0.0 and n == 0.0


def test_hover_download():
    # Air from above (fuselage moving up through it): download q D5.
    x, y, z, l, m, n = loads((0.0, 0.0, -1.0), params=TABLE)
    assert z == pytest.approx(Q * 84.7) and x == 0.0 and y == 0.0
    assert m == pytest.approx(-Q * 300.0)  # nose-down in the downwash
    # AH-1G hover at 8000 lb, sea level: momentum theory v_i, seed downwash
    # ratio 1.299 at chi = 0 -> about 190 lb (docs/equations 5.1).
    weight, radius = 8000.0, 22.0
    v_i = math.sqrt(weight / (2.0 * RHO * math.pi * radius**2))
    w_f = -1.299 * v_i
    z = F.fuselage_loads(0.0, 0.0, w_f, RHO, *(TABLE[k] for k in ORDER), SIGN)[2]
    assert z == pytest.approx(190.0, abs=5.0)
    assert z / weight == pytest.approx(0.023, abs=0.001)


def test_crossflow_coefficients():
    x, y, z, l, m, n = loads((0.0, 0.0, 1.0), params=TABLE)  # alpha = 90 deg
    assert z == pytest.approx(-Q * 84.7) and m == pytest.approx(Q * 300.0)
    x, y, z, l, m, n = loads((0.0, 1.0, 0.0), params=EXERCISE)  # beta = 90 deg
    assert y == pytest.approx(-Q * 156.1)  # opposes v
    assert n == pytest.approx(Q * 600.0)  # nose into the wind
    assert l == pytest.approx(-Q * 410.0)  # sign * YL2
    x, y, z, l, m, n = loads((-1.0, 0.0, 0.0), params=TABLE)  # rearward
    assert x == pytest.approx(Q * 5.5)


# --------------------------------------------------------------------------
# T10 and the low-angle model
# --------------------------------------------------------------------------
def test_t10_is_a_rotation():
    # alpha = beta = 10 deg: psi_f = 14.1 deg, pure low-angle model.  A
    # rotation keeps the magnitude of the wind-axis force (-D, Y, -L) and of
    # the moment (R, M, N), and the drag is minus the component along V.
    a = b = math.radians(10.0)
    p = TABLE
    d = Q * (p["D1"] + p["D2"] * a + p["D3"] * a * a + p["D4"] * b * b)
    lift = Q * (p["XL0"] + p["XL1"] * a)
    side = Q * SIGN * p["Y1"] * b
    roll = Q * SIGN * p["YL1"] * b
    pitch = Q * (p["XM1"] + p["XM2"] * a)
    yaw = Q * SIGN * p["XN1"] * b
    c = direction(a, b)
    assert math.degrees(math.acos(c[0])) < 15.0
    x, y, z, l, m, n = loads(c, params=TABLE)
    assert math.hypot(x, y, z) == pytest.approx(math.hypot(d, side, lift), rel=1e-12)
    assert math.hypot(l, m, n) == pytest.approx(math.hypot(roll, pitch, yaw), rel=1e-12)
    assert x * c[0] + y * c[1] + z * c[2] == pytest.approx(-d, rel=1e-12)
    # The printed X row (-Y sin(beta) sin(alpha)) would fail the first check.
    x_printed = x + side * math.sin(b) * math.cos(a) - side * math.sin(b) * math.sin(a)
    assert abs(math.hypot(x_printed, y, z) - math.hypot(d, side, lift)) > 1e-3 * abs(d)


def test_drag_opposes_u_at_small_angles():
    for a in np.radians(np.arange(-15.0, 15.01, 1.0)):
        for b in np.radians(np.arange(-15.0, 15.01, 1.0)):
            assert loads(direction(a, b), params=TABLE)[0] < 0.0


def test_side_force_opposes_sideslip_everywhere():
    for a in np.radians(np.arange(-180.0, 180.1, 3.0)):
        for b in np.radians(np.arange(-89.0, 89.1, 2.0)):
            if b == 0.0:
                continue
            y = loads(direction(a, b), params=TABLE)[1]
            assert y * math.sin(b) < 0.0


def test_lateral_sign_rationale():
    b = math.radians(5.0)
    c = direction(0.0, b)
    # Project sign: side force opposes the sideslip, yawing moment turns the
    # nose into the wind (weathercock stable).
    _, y, _, _, _, n = loads(c, params=TABLE, sign=-1.0)
    assert y < 0.0 and n > 0.0
    # Literal table (+1): the side force pulls toward the wind (notes 5.6).
    assert loads(c, params=TABLE, sign=1.0)[1] > 0.0
    # lateral_sign is exactly a sign on Y1, YL1, YL2, XN1, XN2.
    flipped = dict(EXERCISE, **{k: -EXERCISE[k] for k in ("Y1", "YL1", "YL2", "XN1", "XN2")})
    for cc in (c, direction(0.3, -0.4), direction(2.0, 1.0)):
        assert loads(cc, params=EXERCISE, sign=-1.0) == pytest.approx(
            loads(cc, params=flipped, sign=1.0), rel=1e-14, abs=1e-12
        )


def test_mirror_symmetry():
    for a in np.radians([-170.0, -60.0, -10.0, 0.0, 7.0, 25.0, 100.0, 180.0]):
        for b in np.radians([2.0, 12.0, 20.0, 50.0, 89.0]):
            c = direction(a, b)
            x, y, z, l, m, n = loads(c)
            xm, ym, zm, lm, mm, nm = loads((c[0], -c[1], c[2]))
            assert (xm, ym, zm, lm, mm, nm) == pytest.approx((x, -y, z, -l, m, -n), rel=1e-12, abs=1e-9)


def test_dynamic_pressure_scaling():
    c = direction(0.4, -0.3)
    a = np.array(loads(c, speed=40.0))
    b = np.array(loads(c, speed=80.0))
    assert np.allclose(b, 4.0 * a, rtol=1e-12, atol=0.0)


# --------------------------------------------------------------------------
# blending (notes 5.4)
# --------------------------------------------------------------------------
def _parts(c):
    a = math.atan2(c[2], c[0])
    b = math.asin(c[1])
    p = EXERCISE
    lo = F.fuselage_low_angle(
        a,
        b,
        Q,
        p["D1"],
        p["D2"],
        p["D3"],
        p["D4"],
        p["XL0"],
        p["XL1"],
        p["Y1"],
        p["YL1"],
        p["XM1"],
        p["XM2"],
        p["XN1"],
        SIGN,
    )
    hi = F.fuselage_high_angle(c[0], c[1], c[2], Q, p["D1"], p["D5"], p["D6"], p["YL2"], p["XM3"], p["XN2"], SIGN)
    return np.array(lo), np.array(hi)


def _cone(psi, phi):
    return (math.cos(psi), math.sin(psi) * math.cos(phi), math.sin(psi) * math.sin(phi))


def test_blend_endpoints_and_midpoint():
    for phi in np.radians([0.0, 40.0, 90.0, 135.0, 200.0, 270.0, 333.0]):
        for psi_deg, share in ((5.0, 0.0), (14.99, 0.0), (22.5, 0.5), (30.01, 1.0), (60.0, 1.0)):
            c = _cone(math.radians(psi_deg), phi)
            lo, hi = _parts(c)
            expect = (1.0 - share) * lo + share * hi
            assert np.allclose(loads(c), expect, rtol=1e-12, atol=1e-9)


def test_blend_band_is_continuous():
    # Fine sweep across both band edges on several meridians of the cone.
    fine = math.radians(0.01)
    psis = np.arange(math.radians(10.0), math.radians(35.0), fine)
    for phi in np.radians(np.arange(0.0, 360.0, 22.5)):
        rows = [loads(_cone(p, phi)) for p in psis]
        fs, ms = max_steps(rows)
        assert fs < SLOPE_BOUND * fine and ms < SLOPE_BOUND * fine


def test_continuity_checker_catches_a_hard_switch():
    # Meta-test: switching from the low- to the high-angle model at a
    # phase angle without the band is a jump the stated bound must flag.
    for switch in (15.0, 30.0):
        rows = []
        for p in np.radians(np.arange(10.0, 35.0, STEP_DEG)):
            lo, hi = _parts(_cone(p, math.radians(90.0)))
            rows.append(lo if math.degrees(p) < switch else hi)
        fs, ms = max_steps(rows)
        assert max(fs, ms) > 3.0 * STEP_BOUND


# --------------------------------------------------------------------------
# whole sphere
# --------------------------------------------------------------------------
def test_continuity_sweeps():
    worst_f = worst_m = 0.0
    # alpha sweeps at fixed beta; beta sweeps at fixed alpha cross the poles
    # beta = +-90 deg, where alpha is undefined.
    for beta in np.radians([0.0, 5.0, -12.0, 20.0, -45.0, 80.0, 89.9]):
        fs, ms = max_steps([loads(direction(a, beta)) for a in SWEEP])
        worst_f, worst_m = max(worst_f, fs), max(worst_m, ms)
    for alpha in np.radians([0.0, 10.0, -25.0, 90.0, 135.0, 180.0]):
        fs, ms = max_steps([loads(direction(alpha, b)) for b in SWEEP])
        worst_f, worst_m = max(worst_f, fs), max(worst_m, ms)
    assert worst_f < STEP_BOUND, f"force step {worst_f:.4g}"
    assert worst_m < STEP_BOUND, f"moment step {worst_m:.4g}"


@pytest.mark.parametrize("pole", [(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)])
def test_pole_limit_independent_of_approach(pole):
    eps = 1e-3
    p = np.array(pole)
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.array([0.0, 0.0, 1.0])
    ref = np.array(loads(tuple(p)))
    for phi in np.radians(np.arange(0.0, 360.0, 5.0)):
        c = math.cos(eps) * p + math.sin(eps) * (math.cos(phi) * e1 + math.sin(phi) * e2)
        dev = np.abs(np.array(loads(tuple(c))) - ref)
        assert dev[:3].max() / (Q * FORCE_SCALE) < SLOPE_BOUND * eps
        assert dev[3:].max() / (Q * MOMENT_SCALE) < SLOPE_BOUND * eps


def test_zero_speed_gives_exact_zeros():
    for s in (0.0, 1e-7, 9e-7):
        for c in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0), (0.6, 0.0, 0.8)):
            assert loads(c, speed=s) == (0.0,) * 6


def test_no_nan_and_passive_on_sphere():
    dirs = [direction(math.radians(a), math.radians(b)) for a in range(-180, 181, 1) for b in range(-90, 91, 1)]
    for s in (1.0, -1.0):
        for z0 in (0.0, -0.0):
            dirs += [(s, z0, z0), (z0, s, z0), (z0, z0, s)]
    for c in dirs:
        out = loads(c)
        assert all(math.isfinite(v) for v in out)
        # A passive body takes energy from the flow: F . V < 0.
        assert out[0] * c[0] + out[1] * c[1] + out[2] * c[2] < 0.0
