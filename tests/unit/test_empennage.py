"""Tests of the empennage model (App. E; docs/equations section 4).

The expected values are independent facts: the AH-1G numbers quoted in
docs/equations 4.4 (from Table J-1 and lifting-line theory), the constraints the
paper's prose states (20 %/20 % post-stall rule, zero lift and unit profile
drag at pi/2, 80 % rearward lift, continuity), and physics (symmetry, a
passive surface only takes energy from the flow, signs of the lift).
"""

import math

import numpy as np
import pytest

from helidyn.model import empennage as E

RHO = 0.002377  # slug/ft^3, sea-level standard
SPEED = 100.0  # ft/s

# AH-1G, Table J-1 (docs/equations 10.1); incidences read as 0 (notes 10.2).
HS = dict(area=14.7, aspect_ratio=3.0, cl_max=1.2, eta=0.8)
VF = dict(area=18.6, aspect_ratio=1.56, sweep=0.7853, cl_max=1.2, eta=0.9)

STEP_DEG = 0.1
STEP = math.radians(STEP_DEG)
# Continuity bound.  Along a unit-speed sweep of the flow direction each
# force component / (q S eta) changes at most at the rate
#   |dCL/da| + |dCD/da| + |CL| + |CD|   (coefficient slopes plus the turning
# of the wind axes), and the spanwise fade g = cos(beta) adds at most |CL| and
# |CDp| more.  AH-1G: |dCL/da| <= a_s <= 2.75/rad (the post-stall drop has
# slope -a_s, the parabola about -1.6), |dCDp/da| <= 0.09415 + 0.977525 = 1.07,
# |d CDi/da| <= 2 CLmax a_s / (0.8 pi AR) <= 1.7, |CL| <= 1.2, |CD| <= 1.4:
# about 9/rad with the fade terms.  So a continuous law never changes by more
# than SLOPE_BOUND * STEP (1.6 % of qS) between neighbouring 0.1-deg samples,
# and a jump of a few per cent stands out as an outlier (the printed 0.9415
# drag fit jumps by 0.30, 19 times the bound; see the meta-test).
SLOPE_BOUND = 9.0  # 1/rad, relative to q S eta
STEP_BOUND = SLOPE_BOUND * STEP


def direction(alpha, beta):
    """Body-axis unit vector of the relative velocity for body alpha, beta."""
    return (math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta))


def hs_force(c, speed=SPEED, incidence=0.0, smooth=False):
    return E.horizontal_stabilizer(
        speed * c[0],
        speed * c[1],
        speed * c[2],
        RHO,
        HS["area"],
        HS["aspect_ratio"],
        HS["cl_max"],
        HS["eta"],
        incidence,
        smooth,
    )


def vf_force(c, speed=SPEED, incidence=0.0, smooth=False):
    return E.vertical_fin(
        speed * c[0],
        speed * c[1],
        speed * c[2],
        RHO,
        VF["area"],
        VF["aspect_ratio"],
        VF["sweep"],
        VF["cl_max"],
        VF["eta"],
        incidence,
        smooth,
    )


def qs(surface, speed=SPEED):
    return 0.5 * RHO * speed * speed * surface["area"] * surface["eta"]


def max_step(values, scale):
    """Largest step-to-step change of any column, relative to ``scale``."""
    arr = np.asarray(values, dtype=float) / scale
    return float(np.abs(np.diff(arr, axis=0)).max())


# Angles (-180, 180] deg in 0.1-deg steps, closed by repeating the first
# sample so that the step across +-180 deg is checked as well.
SWEEP = np.radians(np.arange(-1799, 1801) * STEP_DEG)
SWEEP = np.append(SWEEP, SWEEP[0])


# --------------------------------------------------------------------------
# lift-curve slope and stall (notes 4.1, 4.4)
# --------------------------------------------------------------------------
def test_ah1g_lift_curve_slopes_and_stall():
    a_hs = E.lift_curve_slope(3.0, 0.0)
    assert a_hs == pytest.approx(3.77, abs=5e-3)  # 2 pi 3/5
    alpha_s, clm = E.stall_angle(a_hs, 1.2)
    assert alpha_s == pytest.approx(0.318, abs=1e-3)
    assert clm == 1.2
    a_vf = E.lift_curve_slope(1.56, math.radians(45.0))
    assert a_vf == pytest.approx(2.33, abs=5e-3)


def test_lift_curve_slope_limits():
    # Unswept, infinite aspect ratio -> 2 pi; cos clamped at 0 -> no lift.
    assert E.lift_curve_slope(1e9, 0.0) == pytest.approx(2.0 * math.pi, rel=1e-8)
    assert E.lift_curve_slope(3.0, math.radians(90.0)) == pytest.approx(0.0, abs=1e-15)
    assert E.lift_curve_slope(3.0, math.radians(120.0)) == 0.0
    assert E.lift_curve_slope(0.0, 0.0) == 0.0


def test_stall_limited_at_quarter_pi():
    # A slope too low to reach CLmax by pi/4 stalls at pi/4 with CLmax = a pi/4.
    alpha_s, clm = E.stall_angle(1.0, 1.2)
    assert alpha_s == pytest.approx(math.pi / 4.0, abs=1e-15)
    assert clm == pytest.approx(math.pi / 4.0, abs=1e-15)
    assert E.stall_angle(0.0, 1.2) == (pytest.approx(math.pi / 4.0), 0.0)


# --------------------------------------------------------------------------
# coefficients (notes 4.1-4.3)
# --------------------------------------------------------------------------
@pytest.mark.parametrize("a_s", [3.7699111843077517, 1.0])
def test_post_stall_20_20_rule(a_s):
    alpha_s, clm = E.stall_angle(a_s, 1.2)
    alpha_1 = 1.2 * alpha_s
    cl, _ = E.surface_coefficients(alpha_1, a_s, 1.2, 3.0, False)
    assert cl == pytest.approx(0.8 * clm, abs=1e-12)
    cl_s, _ = E.surface_coefficients(alpha_s, a_s, 1.2, 3.0, False)
    assert cl_s == pytest.approx(clm, abs=1e-12)
    # Linear below the stall with the given slope.
    cl_small, _ = E.surface_coefficients(0.1 * alpha_s, a_s, 1.2, 3.0, False)
    assert cl_small == pytest.approx(a_s * 0.1 * alpha_s, rel=1e-12)
    # Just below alpha_1 the linear drop also ends at 0.8 CLmax.
    cl_below, _ = E.surface_coefficients(alpha_1 * (1.0 - 1e-12), a_s, 1.2, 3.0, False)
    assert cl_below == pytest.approx(0.8 * clm, abs=1e-9)


def test_post_stall_shape_near_right_angle():
    # Beyond alpha_1 the lift falls monotonically to zero at pi/2 with a
    # flat-plate-like slope: the recommended parabola gives
    # -1.6 CLmax / (pi/2 - alpha_1) = -1.6/rad for the AH-1G HS (notes 4.2),
    # close to the flat plate's -2 (a straight line would give -0.8).
    a_s = E.lift_curve_slope(3.0, 0.0)
    alpha_1 = 1.2 * E.stall_angle(a_s, 1.2)[0]
    h = 1e-6
    end = math.pi / 2.0
    slope = (
        E.surface_coefficients(end - h, a_s, 1.2, 3.0, False)[0]
        - E.surface_coefficients(end - 2.0 * h, a_s, 1.2, 3.0, False)[0]
    ) / h
    assert slope == pytest.approx(-1.6, abs=0.05)
    cls = [E.surface_coefficients(a, a_s, 1.2, 3.0, False)[0] for a in np.linspace(alpha_1, end, 200)]
    assert np.all(np.diff(cls) < 0.0)


@pytest.mark.parametrize("smooth", [False, True])
def test_flat_plate_values_at_right_angle(smooth):
    a_s = E.lift_curve_slope(3.0, 0.0)
    for alpha in (math.pi / 2.0, -math.pi / 2.0, 1.5 * math.pi, -2.5 * math.pi):
        cl, cd = E.surface_coefficients(alpha, a_s, 1.2, 3.0, smooth)
        assert abs(cl) < 1e-12
        assert cd == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("smooth", [False, True])
def test_profile_drag_continuous_at_junction(smooth):
    a_s = E.lift_curve_slope(3.0, 0.0)
    below = E.surface_coefficients(0.35, a_s, 1.2, 3.0, smooth)[1]
    above = E.surface_coefficients(math.nextafter(0.35, 1.0), a_s, 1.2, 3.0, smooth)[1]
    assert abs(above - below) < 1e-4
    assert E.profile_drag(0.35, smooth) == pytest.approx(0.022475, abs=1e-12)
    # The printed 0.9415 would jump by about 0.30 here (docs/equations 4.3).
    printed = -0.1254 + 0.9415 * 0.35 + 0.977525 * math.sin(0.35) ** 2
    assert printed - E.profile_drag(0.35, smooth) > 0.25


def test_profile_drag_at_zero_and_induced_drag():
    a_s = E.lift_curve_slope(3.0, 0.0)
    cl, cd = E.surface_coefficients(0.0, a_s, 1.2, 3.0, False)
    assert cl == 0.0 and cd == pytest.approx(0.009, abs=1e-15)
    alpha = 0.2
    cl, cd = E.surface_coefficients(alpha, a_s, 1.2, 3.0, False)
    assert cd == pytest.approx(0.009 + 0.11 * alpha**2 + cl**2 / (0.8 * math.pi * 3.0), rel=1e-12)


def test_four_quadrant_lift():
    a_s = E.lift_curve_slope(3.0, 0.0)
    for alpha in np.linspace(0.01, math.pi / 2.0 - 0.01, 157):
        cl = E.surface_coefficients(alpha, a_s, 1.2, 3.0, False)[0]
        assert cl > 0.0
        # symmetric airfoil
        assert E.surface_coefficients(-alpha, a_s, 1.2, 3.0, False)[0] == pytest.approx(-cl, abs=1e-12)
        # rearward flight: 80 % of forward at the mirrored angle, opposite sign
        rear = E.surface_coefficients(math.pi - alpha, a_s, 1.2, 3.0, False)[0]
        assert rear == pytest.approx(-0.8 * cl, abs=1e-12)
        rear_neg = E.surface_coefficients(-math.pi + alpha, a_s, 1.2, 3.0, False)[0]
        assert rear_neg == pytest.approx(0.8 * cl, abs=1e-12)
        # any real angle: periodic in 2 pi
        assert E.surface_coefficients(alpha + 4.0 * math.pi, a_s, 1.2, 3.0, False)[0] == pytest.approx(cl, abs=1e-9)


def test_drag_even_and_symmetric_about_right_angle():
    a_s = E.lift_curve_slope(3.0, 0.0)
    for alpha in np.linspace(0.0, math.pi / 2.0, 91):
        cd = E.surface_coefficients(alpha, a_s, 1.2, 3.0, False)[1]
        assert E.surface_coefficients(-alpha, a_s, 1.2, 3.0, False)[1] == pytest.approx(cd, abs=1e-12)
        # profile part is symmetric about pi/2 (the induced part scales with 0.8^2)
        assert E.profile_drag(E.fold_angle(math.pi - alpha), False) == pytest.approx(
            E.profile_drag(alpha, False), abs=1e-12
        )


def test_coefficient_sweep_continuous_and_meta_check():
    a_s = E.lift_curve_slope(3.0, 0.0)
    rows = [E.surface_coefficients(a, a_s, 1.2, 3.0, False) for a in SWEEP]
    # Coefficients are forces / (q S): same bound as the force sweeps.
    assert max_step(rows, 1.0) < STEP_BOUND
    # The checker must catch a real discontinuity: the printed drag fit.
    printed = []
    for a, (cl, cd) in zip(SWEEP, rows, strict=False):
        ai = E.fold_angle(a)
        if ai > 0.35:
            cd = cd + (0.9415 - 0.09415) * ai
        printed.append((cl, cd))
    assert max_step(printed, 1.0) > 10.0 * STEP_BOUND


# --------------------------------------------------------------------------
# forces (notes 4.5, 4.6)
# --------------------------------------------------------------------------
def test_hs_reduces_to_coefficients_without_sideslip():
    # With v = 0 the fade is 1 and the force is the notes' T6 resolution.
    a_s = E.lift_curve_slope(3.0, 0.0)
    for alpha in np.radians([-170.0, -90.0, -30.0, -5.0, 3.0, 20.0, 90.0, 135.0, 180.0]):
        for inc in (0.0, 0.04):
            c = direction(alpha, 0.0)
            x, y, z = hs_force(c, incidence=inc)
            cl, cd = E.surface_coefficients(alpha + inc, a_s, 1.2, 3.0, False)
            k = qs(HS)
            assert x == pytest.approx(k * (cl * math.sin(alpha) - cd * math.cos(alpha)), abs=1e-9 * k)
            assert y == pytest.approx(0.0, abs=1e-12)
            assert z == pytest.approx(-k * (cl * math.cos(alpha) + cd * math.sin(alpha)), abs=1e-9 * k)


def test_hs_signs():
    # Positive alpha (air from below) lifts: Z < 0; negative alpha pushes down.
    assert hs_force(direction(math.radians(5.0), 0.0))[2] < 0.0
    assert hs_force(direction(math.radians(-5.0), 0.0))[2] > 0.0
    # Leading edge up in level flow also lifts.
    assert hs_force(direction(0.0, 0.0), incidence=0.05)[2] < 0.0
    # Axial flow: pure friction drag, opposing u.
    x, y, z = hs_force((1.0, 0.0, 0.0))
    assert x == pytest.approx(-0.009 * qs(HS), rel=1e-12) and y == 0.0 and z == 0.0
    # Flow from below at 90 deg: a flat plate pushed up with CD = 1.
    x, y, z = hs_force((0.0, 0.0, 1.0))
    assert z == pytest.approx(-qs(HS), rel=1e-4) and abs(x) < 1e-9
    # Rearward flight with air from behind and below still lifts the plate.
    assert hs_force(direction(math.radians(175.0), 0.0))[2] < 0.0


def test_fin_signs():
    # Wind from the right (fin moving right through the air, v > 0):
    # alpha_F > 0, lift toward -y, i.e. the fin resists the sideslip.
    assert vf_force(direction(0.0, math.radians(5.0)))[1] < 0.0
    assert vf_force(direction(0.0, math.radians(-5.0)))[1] > 0.0
    # Leading edge left (i_F > 0) in level flow: lift toward -y.
    assert vf_force((1.0, 0.0, 0.0), incidence=0.05)[1] < 0.0
    x, y, z = vf_force((1.0, 0.0, 0.0))
    assert x == pytest.approx(-0.009 * qs(VF), rel=1e-12) and y == 0.0 and z == 0.0
    # Air from the right at 90 deg: flat plate pushed left, CD = 1.
    x, y, z = vf_force((0.0, 1.0, 0.0))
    assert y == pytest.approx(-qs(VF), rel=1e-4)


def test_fin_small_sideslip_slope():
    # dY/dbeta at beta = 0 is -(a_VF + CD0) q S eta: lift slope 2.33/rad
    # plus the zero-lift drag 0.009 turned with the wind axes.
    b = 1e-4
    y = vf_force(direction(0.0, b))[1]
    assert y / (qs(VF) * b) == pytest.approx(-(2.3304 + 0.009), rel=2e-4)


def test_fin_flow_along_swept_leading_edge_makes_no_lift():
    # Air moving up at 45 deg relative to the fin (w > 0, beta_F = +45 deg)
    # runs along the 45-deg swept-back leading edge: simple sweep theory
    # leaves no normal velocity, hence no lift; only the drag remains.
    # With the opposite vertical flow the same fin lifts.
    def fin_dir(alpha_w, beta_f):
        return (math.cos(beta_f) * math.cos(alpha_w), math.cos(beta_f) * math.sin(alpha_w), math.sin(beta_f))

    a = math.radians(5.0)
    k = qs(VF)
    y_along = vf_force(fin_dir(a, math.radians(45.0)))[1] / k
    y_other = vf_force(fin_dir(a, math.radians(-45.0)))[1] / k
    assert abs(y_along) < 0.01  # drag only: CD sin(5 deg) cos(45 deg)
    assert y_other < -0.1  # lift toward -y


def test_mirror_symmetry():
    for alpha in np.radians([-150.0, -40.0, 0.0, 12.0, 80.0, 170.0]):
        for beta in np.radians([3.0, 25.0, 70.0]):
            c = direction(alpha, beta)
            m = (c[0], -c[1], c[2])
            hx, hy, hz = hs_force(c)
            mx, my, mz = hs_force(m)
            assert (mx, my, mz) == pytest.approx((hx, -hy, hz), abs=1e-9)
            # The fin (incidence 0) is symmetric about the x-z plane too.
            fx, fy, fz = vf_force(c)
            gx, gy, gz = vf_force(m)
            assert (gx, gy, gz) == pytest.approx((fx, -fy, fz), abs=1e-9)


def test_dynamic_pressure_scaling():
    c = direction(0.3, 0.2)
    for f in (hs_force, vf_force):
        a = np.array(f(c, speed=50.0))
        b = np.array(f(c, speed=100.0))
        assert np.allclose(b, 4.0 * a, rtol=1e-12, atol=0.0)


def test_zero_speed_gives_exact_zeros():
    for s in (0.0, 1e-7, 9e-7):
        for c in ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.6, 0.0, 0.8)):
            assert hs_force(c, speed=s) == (0.0, 0.0, 0.0)
            assert vf_force(c, speed=s) == (0.0, 0.0, 0.0)


def _sphere_directions():
    dirs = [direction(math.radians(a), math.radians(b)) for a in range(-180, 181, 2) for b in range(-90, 91, 2)]
    # Exact axes, with signed zeros, where atan2 and asin sit on their edges.
    for s in (1.0, -1.0):
        for z0 in (0.0, -0.0):
            dirs += [(s, z0, z0), (z0, s, z0), (z0, z0, s)]
    return dirs


def test_no_nan_and_passive_on_sphere():
    # A passive surface only takes energy from the flow: F . V = -qS CD V < 0.
    for f, surf in ((hs_force, HS), (vf_force, VF)):
        k = qs(surf)
        for smooth in (False, True):
            for c in _sphere_directions():
                fx, fy, fz = f(c, incidence=0.03, smooth=smooth)
                assert math.isfinite(fx) and math.isfinite(fy) and math.isfinite(fz)
                power = (fx * c[0] + fy * c[1] + fz * c[2]) / k
                assert power < -0.008  # at least the 0.009 friction drag


@pytest.mark.parametrize("which", ["hs", "hs_smooth", "vf", "vf_smooth"])
def test_continuity_sweeps(which):
    f, surf = (hs_force, HS) if which.startswith("hs") else (vf_force, VF)
    smooth = which.endswith("smooth")
    inc = 0.05 if smooth else 0.0
    k = qs(surf)
    worst = 0.0
    # alpha sweeps at fixed beta and beta sweeps at fixed alpha.  The beta
    # sweeps cross the HS poles (v = +-V); the alpha sweep at beta = 0 and the
    # beta sweep at alpha = 90 deg cross the fin poles (w = +-V).
    for beta in np.radians([0.0, 10.0, -30.0, 60.0, -89.0, 89.9]):
        rows = [f(direction(a, beta), incidence=inc, smooth=smooth) for a in SWEEP]
        worst = max(worst, max_step(rows, k))
    for alpha in np.radians([0.0, 20.0, 90.0, 160.0, -120.0, -45.0]):
        rows = [f(direction(alpha, b), incidence=inc, smooth=smooth) for b in SWEEP]
        worst = max(worst, max_step(rows, k))
    assert worst < STEP_BOUND, f"largest 0.1-deg step {worst:.4g} of qS"


@pytest.mark.parametrize("pole", [(0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)])
def test_pole_limit_independent_of_approach(pole):
    # Near spanwise flow the angle of attack is undefined; the loads must
    # still converge to one value from every direction (module deviation 7).
    eps = 1e-3
    p = np.array(pole)
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.cross(p, e1)
    for f, surf in ((hs_force, HS), (vf_force, VF)):
        k = qs(surf)
        ref = np.array(f(tuple(p)))
        for phi in np.radians(np.arange(0.0, 360.0, 5.0)):
            c = math.cos(eps) * p + math.sin(eps) * (math.cos(phi) * e1 + math.sin(phi) * e2)
            dev = np.abs(np.array(f(tuple(c))) - ref).max() / k
            assert dev < SLOPE_BOUND * eps
