"""Fuselage aerodynamics over the whole sphere of wind directions.

NASA TM-84281 (Talbot et al. 1982), Appendix F; equations as reconstructed in
``docs/equations.md`` section 5.  Forces are ``q_f`` times an area (ft^2),
moments ``q_f`` times a volume (ft^3), with the coefficients of Table J-1
(D1..D6, XL0, XL1, Y1, YL1, YL2, XM1, XM2, XM3, XN1, XN2).

Conventions (docs/equations 0.2, 0.3, 5.1): body axes x forward, y right,
z down; ft, slug, lb, s, rad.  The input (u, v, w) is the velocity of the
fuselage aerodynamic reference point relative to its local air, in body
axes, with the rotor downwash already included by the caller (T9:
``w_f = w_B + w_if`` with ``w_if = -(w_i/v_i)_F v_i`` negative for a downwash
moving the air down).  ``alpha_f = atan2(w, u)``, ``beta_f = asin(v / V)``,
``q_f = rho V^2 / 2`` on the total relative speed (downwash included).
The outputs are body-axis forces and moments about the fuselage reference
point (STAACF, WLACF); the caller adds ``r_f x F`` for the moment about the
c.g. (T10, second part).

Model (notes 5.2-5.4): the paper's low-angle model (wind axes, turned into
body axes by T10) for a phase angle psi_f <= 15 deg, a crossflow model in
body axes for psi_f >= 30 deg, and linear interpolation in psi_f between,
done in body axes; psi_f = acos(u / V) is the angle between the body x
axis and the relative wind.

All numeric functions are plain functions over floats decorated with
:func:`helidyn._jit.njit`; they return tuples of floats, raise nothing, and
return exact zeros when the relative speed is below ``V_MIN``.

Deviations from the printed paper
---------------------------------
1. **T10 X row corrected** (notes 5.5): the OCR prints the side-force term
   of X_f as ``-Y sin(beta) sin(alpha)``; the rotation from wind to body axes
   requires ``-Y sin(beta) cos(alpha)`` (otherwise the transformation is not
   orthogonal and changes the magnitude of the force when alpha and beta are
   both nonzero).  The moment rows, illegible in the OCR, are the same
   rotation applied to (R, M, N) (notes 5.5).
2. **Lateral sign** (notes 5.6): Y1, YL1, XN1, XN2 and YL2 are multiplied by
   ``lateral_sign``.  Read literally with beta = asin(v/V), Table J-1's
   Y1 = +93.85 ft^2/rad would pull the fuselage toward the wind and the
   lateral loads would change sign across the blend band; the table's
   entries are self-consistent with a wind-yaw angle psi_w = -beta.  The
   project passes ``lateral_sign = -1.0`` (side force opposes sideslip,
   weathercock-stable yawing moment, centre of pressure 9.7 ft aft and
   2.6 ft above the reference point); +1.0 reproduces the literal table.
3. **High-angle model** (notes 5.3, recommended): the paper's formulas are
   lost except fragments (|sin| sin attitude laws, drag areas at 90 deg).
   We use the body-axis crossflow form
   ``F = -q (D1 cx|cx|, D6 cy|cy|, D5 cz|cz|)``,
   ``M = q (YL2 cy|cy|, XM3 cz|cz|, XN2 cy|cy|)`` with c = V/|V|, which
   reproduces the legible fragments at beta = 0 and at alpha = 0 and is
   continuous on the whole sphere, poles beta = +-90 deg included.  The
   axial D1 term (not in the two-parameter fragments) keeps a drag in
   rearward flight.
4. **Blending** (notes 5.4): the paper's "complex phase angle" is lost; we
   use psi_f = acos(cos(alpha) cos(beta)) = acos(u/V), equal to
   sqrt(alpha^2 + beta^2) to second order and defined everywhere, and
   interpolate in body axes (after T10) over 15 < psi_f < 30 deg.  The
   low-angle polynomials are evaluated up to 30 deg inside the band.
5. **Low-angle lateral/longitudinal forms** (notes 5.2): only D = D_alpha +
   D_beta with D4 beta^2 is legible; L, M, Y, R, N follow the Table J-1
   parameter definitions (value at zero plus a linear variation).
"""

from __future__ import annotations

import math

from helidyn._jit import njit
from helidyn.model.arctan import atan2

V_MIN = 1.0e-6  # ft/s; below this all loads are zero
BLEND_START = 15.0 * math.pi / 180.0  # psi_f where the high-angle share starts
BLEND_WIDTH = 15.0 * math.pi / 180.0  # full high-angle model from 30 deg
COS_BLEND_START = math.cos(BLEND_START)


@njit
def fuselage_angles(u, v, w):
    """(V, alpha_f, beta_f) of the fuselage relative wind (App. F T9; notes 5.1).

    ``alpha_f = atan2(w, u)`` in (-pi, pi], ``beta_f = asin(v / V)`` in
    [-pi/2, pi/2]; all three are zero when V < 1e-6 ft/s.
    """
    speed = math.sqrt(u * u + v * v + w * w)
    if speed < V_MIN:
        return 0.0, 0.0, 0.0
    s = v / speed
    if s > 1.0:  # round-off guard for asin
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return speed, math.atan2(w, u), math.asin(s)


@njit
def fuselage_blend_weight(cos_psi):
    """High-angle share w in [0, 1] from cos(psi_f) = u/V (notes 5.4).

    ``psi_f = acos(u/V)``; ``w = clip((psi_f - 15 deg) / 15 deg, 0, 1)``.
    """
    c = cos_psi
    if c >= COS_BLEND_START:
        return 0.0  # psi_f <= 15 deg (acos is decreasing): no high-angle share, no acos
    if c < -1.0:
        c = -1.0
    x = (math.acos(c) - BLEND_START) / BLEND_WIDTH
    if x < 0.0:
        return 0.0
    if x > 1.0:
        return 1.0
    return x


@njit
def fuselage_low_angle(alpha, beta, q, D1, D2, D3, D4, XL0, XL1, Y1, YL1, XM1, XM2, XN1, lateral_sign):
    """Low-angle loads in BODY axes (X, Y, Z, L, M, N) about the reference point.

    Wind-axis model (App. F "Low-angle approximation"; notes 5.2):
    ``D = q (D1 + D2 a + D3 a^2 + D4 b^2)``, ``L = q (XL0 + XL1 a)``,
    ``Y = q s Y1 b``, ``R = q s YL1 b``, ``M = q (XM1 + XM2 a)``,
    ``N = q s XN1 b`` (s = lateral_sign, notes 5.6), then T10 (notes 5.5)
    with wind axes x_w = V/|V|, y_w = (-ca sb, cb, -sa sb), z_w = (-sa, 0, ca)
    and wind-axis force (-D, Y, -L):

        X = -D cb ca - Y sb ca + L sa      (X row corrected, deviation 1)
        Y = Y cb - D sb
        Z = -L ca - D cb sa - Y sb sa
        L_f = R ca cb - M ca sb - N sa
        M_f = R sb + M cb
        N_f = R sa cb - M sa sb + N ca

    Valid for |alpha|, |beta| up to the 30 deg blend limit.
    """
    return _low_angle_loads(
        alpha,
        beta,
        math.sin(alpha),
        math.cos(alpha),
        math.sin(beta),
        math.cos(beta),
        q,
        D1,
        D2,
        D3,
        D4,
        XL0,
        XL1,
        Y1,
        YL1,
        XM1,
        XM2,
        XN1,
        lateral_sign,
    )


@njit
def _low_angle_loads(a, b, sa, ca, sb, cb, q, D1, D2, D3, D4, XL0, XL1, Y1, YL1, XM1, XM2, XN1, lateral_sign):
    """:func:`fuselage_low_angle` with the sines and cosines of alpha and beta given."""
    drag = q * (D1 + D2 * a + D3 * a * a + D4 * b * b)
    lift = q * (XL0 + XL1 * a)
    side = q * lateral_sign * Y1 * b
    roll = q * lateral_sign * YL1 * b
    pitch = q * (XM1 + XM2 * a)
    yaw = q * lateral_sign * XN1 * b
    x = -drag * cb * ca - side * sb * ca + lift * sa
    y = side * cb - drag * sb
    z = -lift * ca - drag * cb * sa - side * sb * sa
    l_f = roll * ca * cb - pitch * ca * sb - yaw * sa
    m_f = roll * sb + pitch * cb
    n_f = roll * sa * cb - pitch * sa * sb + yaw * ca
    return x, y, z, l_f, m_f, n_f


@njit
def fuselage_high_angle(cx, cy, cz, q, D1, D5, D6, YL2, XM3, XN2, lateral_sign):
    """High-angle crossflow loads in BODY axes (X, Y, Z, L, M, N) (notes 5.3).

    ``(cx, cy, cz) = (u, v, w) / V``.  Each body-axis velocity component
    drags its own 90-deg crossflow area with the |sin| sin law of bodies of
    revolution (deviation 3):

        X = -q D1 cx|cx|,  Y = -q D6 cy|cy|,  Z = -q D5 cz|cz|
        L = q s YL2 cy|cy|,  M = q XM3 cz|cz|,  N = q s XN2 cy|cy|

    (s = lateral_sign).  Hover (air from above, cz = -1): download +q D5.
    """
    ax = cx * abs(cx)
    ay = cy * abs(cy)
    az = cz * abs(cz)
    return (
        -q * D1 * ax,
        -q * D6 * ay,
        -q * D5 * az,
        q * lateral_sign * YL2 * ay,
        q * XM3 * az,
        q * lateral_sign * XN2 * ay,
    )


@njit(inline="always")
def fuselage_loads(u, v, w, rho, D1, D2, D3, D4, D5, D6, XL0, XL1, Y1, YL1, YL2, XM1, XM2, XM3, XN1, XN2, lateral_sign):
    """Fuselage forces and moments (X, Y, Z, L, M, N), body axes, lb and lb ft.

    App. F; notes 5.1-5.6.  (u, v, w): velocity of the fuselage reference
    point relative to the local air, body axes, ft/s, downwash included by
    the caller.  Moments are about the fuselage aerodynamic reference point
    (STAACF, WLACF); the caller adds r_f x F.  ``lateral_sign`` multiplies
    Y1, YL1, XN1, XN2, YL2 (the project passes -1.0, deviation 2).

    ``q_f = rho V^2 / 2``; ``F = (1 - w) F_lo + w F_hi`` in body axes with
    w = :func:`fuselage_blend_weight` of u/V (notes 5.4).  Exact zeros for
    V < 1e-6 ft/s; continuous over every wind direction, poles included
    (there psi_f = 90 deg and only the crossflow model acts).
    """
    flow = fuselage_flow(u, v, w)
    return fuselage_loads_from_flow(
        flow, rho, D1, D2, D3, D4, D5, D6, XL0, XL1, Y1, YL1, YL2, XM1, XM2, XM3, XN1, XN2, lateral_sign
    )


@njit(inline="always")
def fuselage_flow(u, v, w):
    """The fuselage's relative-wind quantities (App. F T9; notes 5.1, 5.4), the first half of :func:`fuselage_loads`:
    ``(V^2, V, u/V, v/V, w/V, blend weight, alpha_f, beta_f, sin alpha_f, cos alpha_f, sin beta_f, cos beta_f)``.

    The angles (and their sines and cosines, from the velocity components) only where the low-angle
    model has a share (weight below 1; there u > 0, so h = sqrt(u^2 + w^2) > 0, and beta_f = asin(v / V)
    is taken as atan2(v, h), which the compiler inlines), else zeros; everything zero but V^2 and V
    below V = 1e-6 ft/s.  Separate from the loads so that the assembly can form the angles of the
    fuselage, the stabilizer and the fin together (see
    :func:`helidyn.model.empennage.horizontal_stabilizer_from_flow`).
    """
    vsq = u * u + v * v + w * w
    speed = math.sqrt(vsq)
    if speed < V_MIN:
        return vsq, speed, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    cx = u / speed
    cy = v / speed
    cz = w / speed
    wt = fuselage_blend_weight(cx)
    alpha = beta = sa = ca = sb = cb = 0.0
    if wt < 1.0:
        # psi_f < 30 deg here, so u > 0 and alpha, beta lie within +-30 deg.
        sb = cy
        if sb > 1.0:
            sb = 1.0
        elif sb < -1.0:
            sb = -1.0
        h = math.sqrt(u * u + w * w)
        alpha = atan2(w, u)
        beta = atan2(v, h)
        sa = w / h
        ca = u / h
        cb = h / speed
    return vsq, speed, cx, cy, cz, wt, alpha, beta, sa, ca, sb, cb


@njit(inline="always")
def fuselage_loads_from_flow(
    flow, rho, D1, D2, D3, D4, D5, D6, XL0, XL1, Y1, YL1, YL2, XM1, XM2, XM3, XN1, XN2, lateral_sign
):
    """:func:`fuselage_loads` from ``flow = fuselage_flow(u, v, w)``: the blend of the low-angle loads
    (App. F; notes 5.2, 5.5) and the high-angle crossflow loads (notes 5.3) by the weight (notes 5.4)."""
    vsq, speed, cx, cy, cz, wt, alpha, beta, sa, ca, sb, cb = flow
    if speed < V_MIN:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    q = 0.5 * rho * vsq
    x = 0.0
    y = 0.0
    z = 0.0
    l_f = 0.0
    m_f = 0.0
    n_f = 0.0
    if wt < 1.0:
        xl, yl, zl, ll, ml, nl = _low_angle_loads(
            alpha, beta, sa, ca, sb, cb, q, D1, D2, D3, D4, XL0, XL1, Y1, YL1, XM1, XM2, XN1, lateral_sign
        )
        k = 1.0 - wt
        x += k * xl
        y += k * yl
        z += k * zl
        l_f += k * ll
        m_f += k * ml
        n_f += k * nl
    if wt > 0.0:
        xh, yh, zh, lh, mh, nh = fuselage_high_angle(cx, cy, cz, q, D1, D5, D6, YL2, XM3, XN2, lateral_sign)
        x += wt * xh
        y += wt * yh
        z += wt * zh
        l_f += wt * lh
        m_f += wt * mh
        n_f += wt * nh
    return x, y, z, l_f, m_f, n_f
