"""Empennage aerodynamics: horizontal stabilizer (HS) and vertical fin (VF).

NASA TM-84281 (Talbot et al. 1982), Appendix E; equations as reconstructed in
``docs/equations.md`` section 4.  The lift and drag coefficients are the same
functions for both surfaces in their own local wind axes (App. E, first
paragraph); only the velocity components that play the roles of "angle of
attack" and "sideslip" differ between the HS and the fin.

Conventions (docs/equations 0.2, 0.3): body axes x forward, y right, z down;
ft, slug, lb, s, rad.  Every force function takes the velocity of the surface
*relative to its local air*, in body axes: the caller has already formed
``V_B + omega x r + V_interf`` (a rotor downwash that moves the air down
enters as a *negative* w contribution, the tail-rotor sidewash at the fin as
``+k_VTR * v_iTR`` on v).  The functions return the body-axis force acting at
the surface's quarter chord / centre of area; the caller adds the moment
``r x F`` about the c.g. (transformations T6, T8).

All numeric functions are plain functions over floats decorated with
:func:`helidyn._jit.njit`; they return tuples of floats, raise nothing and
return exact zeros when the relative speed is below ``V_MIN``.

Deviations from the printed paper
---------------------------------
1. **Large-angle profile-drag fit, 0.09415 instead of 0.9415** (notes 4.3).
   The printed ``-0.1254 + 0.9415*a + 0.977525*sin(a)**2`` gives 2.33 at
   pi/2 (the text says 1) and jumps fourteen-fold at 0.35 rad; with 0.09415
   it is continuous at 0.35 to 1.4e-5 and equals 1.00002 at pi/2.  Physics
   (continuity, the stated value 1) decides for the notes against the OCR.
2. **Small-angle profile drag 0.009 + 0.11*a**2** (notes 4.3): illegible in
   the OCR, recovered from the large-angle fit's constant
   0.977525 = 1 - (0.009 + 0.11*0.35**2).
3. **Optional C1 profile drag** (``smooth_drag=True``, notes 4.3):
   ``0.02390 - 0.14384 sin^2 + 1.11993 sin^4`` on (0.35, pi/2], same value and
   slope at 0.35, value 1 with zero slope at pi/2.  Not the paper's; offered
   for central-difference linearization at large angles.  Default is off.
4. **Post-stall lift after alpha_1 = 1.2 alpha_s**: the paper's "particular
   variation" to zero lift at pi/2 is lost; we use the recommended parabola
   ``0.8 CLmax [1 - ((a_i - alpha_1)/(pi/2 - alpha_1))**2]`` (notes 4.2).
5. **Lift-curve-slope correction for sideslip and sweep**: the paper's formula
   is lost; we use the recommended simple-sweep cos form
   ``2 pi cos(L) AR / (AR + 2 cos(L))`` with ``cos(L)`` clamped at 0
   (notes 4.4), L = beta_HS for the HS and sweep + beta_F for the fin.
6. **Wind axes oriented by the flow angle without incidence** (notes 4.5,
   [D]); the incidence enters only the angle used for the coefficients.
7. **Spanwise-flow fade (ours, not in the paper or the notes).**  The
   paper's angle of attack ``atan2(w, u)`` (HS) or ``atan2(v, u)`` (fin) is
   undefined when the flow runs along the span (HS: v = +-V; fin: w = +-V),
   so any coefficient that still depends on it there makes the loads depend
   on the direction from which the flow approaches that pole.  In the notes'
   form this happens for the profile drag of both surfaces (the side force
   ``-qS CD sin(beta)`` tends to anything between 0.009 qS and qS) and, for
   the swept fin at beta_F -> -90 deg (flow down the span, where the
   cos-form slope is still 2.3/rad), for the lift, whose sign flips across
   the pole.  Physics: pressure forces come from the velocity component in
   the section plane (normal to the span), whose dynamic pressure is
   ``q cos^2(beta)``.  The paper's slope correction (HS) and its resolution of
   the drag along the full wind (both surfaces) already carry one factor
   ``cos(beta)``; we apply the second one, ``g = cos(beta) >= 0``, to the lift
   coefficient and to the pressure part of the profile drag,
   ``CDp -> 0.009 + g (CDp - 0.009)``; the 0.009 friction part acts along the
   full wind.  At beta = 0 the model is exactly the notes'; at 5 deg the
   change is 0.4 %, at 10 deg 1.5 %.  With it every load is continuous on
   the whole sphere of flow directions.  :func:`surface_coefficients`
   itself is the unfaded two-dimensional law of notes 4.1-4.3.
"""

from __future__ import annotations

import math

from helidyn._jit import njit
from helidyn.model.arctan import atan2

PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
QUARTER_PI = 0.25 * math.pi

V_MIN = 1.0e-6  # ft/s; below this all loads are exactly zero
CDP_ZERO = 0.009  # profile drag at a_i = 0 (notes 4.3)
CDP_K2 = 0.11  # small-angle profile-drag curvature, 1/rad^2
ALPHA_DRAG_JUNCTION = 0.35  # rad, junction of the two profile-drag fits
# Large-angle fit, with the printed 0.9415 corrected to 0.09415 (deviation 1).
CDP_HI_C0 = -0.1254
CDP_HI_C1 = 0.09415
CDP_HI_C2 = 0.977525
# C1 alternative on (0.35, pi/2] (deviation 3).
CDP_SMOOTH_C0 = 0.02390
CDP_SMOOTH_C2 = -0.14384
CDP_SMOOTH_C4 = 1.11993
INDUCED_EFFICIENCY = 0.8  # the printed 0.8 pi AR (notes 4.3)
STALL_ANGLE_GROWTH = 1.2  # alpha_1 = 1.2 alpha_s (notes 4.1)
POST_STALL_LIFT = 0.8  # CL(alpha_1) = 0.8 CLmax (notes 4.2)
REARWARD_LIFT = 0.8  # rearward lift is 80 % of forward (notes 4.2)


@njit
def wrap_angle(alpha):
    """Wrap an angle to (-pi, pi] (notes 4.1 uses alpha in (-pi, pi])."""
    if -PI < alpha <= PI:
        return alpha  # leave in-range angles bit-exact
    r = alpha - TWO_PI * math.floor((alpha + PI) / TWO_PI)
    if r > PI:  # round-off guards at the ends of the range
        r -= TWO_PI
    elif r <= -PI:
        r += TWO_PI
    return r


@njit
def fold_angle(alpha):
    """Folded angle of attack a_i in [0, pi/2] (App. E; notes 4.1).

    a_i = a, -a, pi - a, pi + a in the four quadrants; equivalently
    ``|a|`` reflected about pi/2.  ``alpha`` may be any real.
    """
    ai = abs(wrap_angle(alpha))
    if ai > HALF_PI:
        ai = PI - ai
    return ai


@njit
def lift_curve_slope(aspect_ratio, sweep_eff):
    """Lift-curve slope a_s, 1/rad (App. E; notes 4.4, recommended form).

    ``a_s = 2 pi c AR / (AR + 2 c)`` with ``c = max(cos(sweep_eff), 0)``:
    elliptic lifting line with the 2-D slope 2 pi reduced by simple sweep
    theory to the velocity normal to the leading edge.  ``sweep_eff`` is
    beta_HS for the stabilizer and sweep + beta_F for the fin.  AH-1G: HS
    (AR 3) 3.77/rad; fin (AR 1.56, 45 deg) 2.33/rad.  Returns 0 for a
    non-positive denominator (degenerate input) instead of dividing.
    """
    return _slope_from_cos(aspect_ratio, math.cos(sweep_eff))


@njit
def _slope_from_cos(aspect_ratio, c):
    """:func:`lift_curve_slope` from ``c = cos(sweep_eff)`` (the HS has it from its flow angles)."""
    if c < 0.0:
        c = 0.0  # beyond 90 deg effective sweep the surface makes no lift
    den = aspect_ratio + 2.0 * c
    if den <= 0.0:
        return 0.0
    return TWO_PI * c * aspect_ratio / den


@njit
def stall_angle(a_s, cl_max):
    """Stall angle and effective CLmax, (alpha_s, cl_max_eff) (App. E; notes 4.1).

    ``alpha_s = CLmax / a_s`` if that is below pi/4; otherwise the slope does
    not reach CLmax by pi/4 and ``alpha_s = pi/4``, ``CLmax = a_s pi/4``.
    A zero slope (spanwise flow) gives (pi/4, 0).  Negative inputs are
    clamped to zero so that the lift law stays well defined.
    """
    a = a_s if a_s > 0.0 else 0.0
    c = cl_max if cl_max > 0.0 else 0.0
    if c < a * QUARTER_PI:  # then a > 0 and c / a < pi/4
        return c / a, c
    return QUARTER_PI, a * QUARTER_PI


@njit
def lift_coefficient_folded(alpha_i, a_s, alpha_s, cl_max_eff):
    """C_L0(a_i) for a_i in [0, pi/2] (App. E; notes 4.2).

    Linear to the stall, the "20 %/20 %" drop to 0.8 CLmax at
    alpha_1 = 1.2 alpha_s, then the recommended parabola to zero at pi/2
    (deviation 4).  Since CLmax = a_s alpha_s in both stall cases, the
    linear drop ends at exactly 0.8 CLmax.
    """
    alpha_1 = STALL_ANGLE_GROWTH * alpha_s
    if alpha_i < alpha_s:
        return a_s * alpha_i
    if alpha_i < alpha_1:
        return cl_max_eff - a_s * (alpha_i - alpha_s)
    # alpha_1 <= 1.2 pi/4 < pi/2, so the denominator is >= 0.1 pi.
    x = (alpha_i - alpha_1) / (HALF_PI - alpha_1)
    return POST_STALL_LIFT * cl_max_eff * (1.0 - x * x)


@njit
def profile_drag(alpha_i, smooth_drag):
    """Profile-drag coefficient C_Dp(a_i), a_i in [0, pi/2] (App. E; notes 4.3).

    ``0.009 + 0.11 a_i^2`` up to 0.35 rad; beyond it the corrected fit
    ``-0.1254 + 0.09415 a_i + 0.977525 sin^2 a_i`` (deviation 1), or with
    ``smooth_drag`` the C1 alternative (deviation 3).  Both equal 1 at pi/2.
    """
    if alpha_i <= ALPHA_DRAG_JUNCTION:
        return CDP_ZERO + CDP_K2 * alpha_i * alpha_i
    s = math.sin(alpha_i)
    s2 = s * s
    if smooth_drag:
        return CDP_SMOOTH_C0 + CDP_SMOOTH_C2 * s2 + CDP_SMOOTH_C4 * s2 * s2
    return CDP_HI_C0 + CDP_HI_C1 * alpha_i + CDP_HI_C2 * s2


@njit
def induced_drag(cl, aspect_ratio):
    """Induced-drag coefficient ``CL^2 / (0.8 pi AR)`` (App. E; notes 4.3).

    Zero for a non-positive aspect ratio (degenerate input, no division).
    """
    if aspect_ratio <= 0.0:
        return 0.0
    # the reciprocal depends on the aspect ratio only, so it is formed before the lift is known
    return cl * cl * (1.0 / (INDUCED_EFFICIENCY * PI * aspect_ratio))


@njit(inline="always")
def lift_and_profile_drag(alpha, a_s, cl_max, smooth_drag):
    """(C_L, C_Dp) for any real angle of attack (App. E; notes 4.1-4.3).

    The four-quadrant rule: C_L = C_L0, -C_L0, -0.8 C_L0, 0.8 C_L0 for
    alpha in [0, pi/2), [-pi/2, 0), [pi/2, pi), [-pi, -pi/2); the 0.8 is
    the rearward-flight lift (assumption 6).  Lift is zero at 0, +-pi/2 and
    pi, so the quadrant switches are continuous.
    """
    a = wrap_angle(alpha)
    ai = abs(a)
    if ai > HALF_PI:
        ai = PI - ai
    if (a_s if a_s > 0.0 else 0.0) * ai < cl_max and ai < QUARTER_PI:
        # below the stall angle in either case of stall_angle (a_i < CLmax / a_s, a_i < pi/4) without its
        # division; the lift is continuous at the stall, so the decision there matters to round-off only
        cl0 = a_s * ai
    else:
        alpha_s, cl_max_eff = stall_angle(a_s, cl_max)
        cl0 = lift_coefficient_folded(ai, a_s, alpha_s, cl_max_eff)
    if a >= 0.0:
        cl = cl0 if a < HALF_PI else -REARWARD_LIFT * cl0
    else:
        cl = -cl0 if a >= -HALF_PI else REARWARD_LIFT * cl0
    return cl, profile_drag(ai, smooth_drag)


@njit
def surface_coefficients(alpha, a_s, cl_max, aspect_ratio, smooth_drag):
    """Lift and drag coefficients (C_L, C_D) of an empennage surface.

    App. E; notes 4.1 (stall, fold), 4.2 (lift), 4.3 (drag):
    ``C_D = C_Dp(a_i) + C_L^2 / (0.8 pi AR)``.  ``alpha`` is the surface
    angle of attack including incidence, any real (wrapped to (-pi, pi]);
    ``a_s`` the lift-curve slope (:func:`lift_curve_slope`); ``cl_max`` the
    tabulated maximum lift coefficient (the stall limit at pi/4 is applied
    here).  This is the two-dimensional law without the spanwise-flow fade
    that the force functions add (module deviation 7).
    """
    cl, cdp = lift_and_profile_drag(alpha, a_s, cl_max, smooth_drag)
    return cl, cdp + induced_drag(cl, aspect_ratio)


@njit(inline="always")
def _faded_coefficients(alpha, cos_beta, a_s, cl_max, aspect_ratio, smooth_drag):
    """(C_L, C_D) with the spanwise-flow fade g = cos(beta) (deviation 7)."""
    cl, cdp = lift_and_profile_drag(alpha, a_s, cl_max, smooth_drag)
    cl = cos_beta * cl
    # Only the pressure part above the zero-angle (friction) value fades.
    cdp = CDP_ZERO + cos_beta * (cdp - CDP_ZERO)
    return cl, cdp + induced_drag(cl, aspect_ratio)


@njit(inline="always")
def flow_angles(u, v_normal, w_span):
    """Local-wind angles of a surface: ``(V^2, alpha_w, sin alpha_w, cos alpha_w, sin beta, cos beta)``.

    ``alpha_w = atan2(v_normal, u)`` and the spanwise angle ``beta = asin(w_span/V)``;
    the sines and cosines come from the velocity components (no further
    trigonometric calls).  The same angles serve both surfaces: for the HS the
    normal velocity is w and the spanwise one v; for the fin, v and w (App. E, T5/T7).
    """
    vsq = u * u + v_normal * v_normal + w_span * w_span
    if vsq < V_MIN * V_MIN:
        return vsq, 0.0, 0.0, 1.0, 0.0, 1.0
    speed = math.sqrt(vsq)
    sb = w_span / speed
    if sb > 1.0:
        sb = 1.0
    elif sb < -1.0:
        sb = -1.0
    alpha_w = atan2(v_normal, u)
    h = math.sqrt(u * u + v_normal * v_normal)
    if h > 0.0:
        sa = v_normal / h
        ca = u / h
    else:  # flow along the span: atan2 of signed zeros decides, as before
        sa = math.sin(alpha_w)
        ca = math.cos(alpha_w)
    return vsq, alpha_w, sa, ca, sb, h / speed


@njit(inline="always")
def horizontal_stabilizer(u, v, w, rho, area, aspect_ratio, cl_max, eta, incidence, smooth_drag):
    """Body-axis force (X, Y, Z), lb, on the horizontal stabilizer.

    App. E "Horizontal tail", T5/T6; notes 4.5.  Inputs: (u, v, w) the
    velocity of the HS relative to its local air in body axes, ft/s (caller
    adds omega x r and subtracts the downwash, ``w -= K_HS (w_i/v_i) v_i``);
    rho slug/ft^3; area S_HS ft^2; cl_max the table's CLMHS; eta the
    dynamic-pressure ratio; incidence i_HS rad, leading edge up positive.

    ``alpha_w = atan2(w, u)``, ``alpha_HS = alpha_w + i_HS``,
    ``beta_HS = asin(v / V)``, ``a_s = lift_curve_slope(AR, beta_HS)``,
    ``qS = 0.5 rho V^2 S eta``, and with the fade g = cos(beta_HS)
    (deviation 7)

        X = qS (C_L sin(alpha_w) - C_D cos(alpha_w) cos(beta))
        Y = -qS C_D sin(beta)
        Z = -qS (C_L cos(alpha_w) + C_D sin(alpha_w) cos(beta))

    i.e. drag along the relative wind, lift normal to it and to the span (y).
    Positive alpha (air from below) gives lift up, Z < 0.  The force acts at
    the quarter chord at the centre of area; the caller adds r_HS x F.
    """
    return horizontal_stabilizer_from_flow(
        flow_angles(u, w, v), rho, area, aspect_ratio, cl_max, eta, incidence, smooth_drag
    )


@njit(inline="always")
def horizontal_stabilizer_from_flow(flow, rho, area, aspect_ratio, cl_max, eta, incidence, smooth_drag):
    """:func:`horizontal_stabilizer` from its local-wind angles ``flow = flow_angles(u, w, v)`` (App. E, T5/T6).

    The two halves let the assembly form the angles of all the surfaces first (the square roots,
    divisions and arctangents of the stabilizer, the fin and the fuselage, which do not depend on one
    another) and their loads afterwards, so that the processor overlaps the three chains.
    """
    vsq, alpha_w, sa, ca, sb, cb = flow
    if vsq < V_MIN * V_MIN:
        return 0.0, 0.0, 0.0
    a_s = _slope_from_cos(aspect_ratio, cb)  # lift_curve_slope(AR, beta_HS)
    cl, cd = _faded_coefficients(alpha_w + incidence, cb, a_s, cl_max, aspect_ratio, smooth_drag)
    qs = 0.5 * rho * vsq * area * eta
    x = qs * (cl * sa - cd * ca * cb)
    y = -qs * cd * sb
    z = -qs * (cl * ca + cd * sa * cb)
    return x, y, z


@njit(inline="always")
def vertical_fin(u, v, w, rho, area, aspect_ratio, sweep, cl_max, eta, incidence, smooth_drag):
    """Body-axis force (X, Y, Z), lb, on the vertical fin.

    App. E "Vertical fin", T7/T8; notes 4.6.  Inputs: (u, v, w) the velocity
    of the fin relative to its local air in body axes, ft/s (caller adds
    omega x r, the tail-rotor sidewash ``v += k_VTR v_iTR`` and the main-rotor
    downwash on w); sweep Lambda_F rad (swept back positive); incidence i_F
    rad, leading edge LEFT positive (seed); other inputs as for the HS.

    ``alpha_w = atan2(v, u)``, ``alpha_F = alpha_w + i_F``,
    ``beta_F = asin(w / V)`` (positive: air moving up along the span, which
    increases the effective sweep of a swept-back fin),
    ``a_s = lift_curve_slope(AR, Lambda_F + beta_F)``, and with the fade
    g = cos(beta_F) (deviation 7)

        X = qS (C_L sin(alpha_w) - C_D cos(alpha_w) cos(beta))
        Y = -qS (C_L cos(alpha_w) + C_D sin(alpha_w) cos(beta))
        Z = -qS C_D sin(beta)

    Sign: wind from the right (v > 0, the fin moving right through the air)
    gives alpha_F > 0, C_L > 0 and a side force toward -y (left): the fin
    resists the sideslip.  A positive i_F (leading edge left) in forward
    flight also gives lift toward -y.  The caller adds r_VF x F.
    """
    return vertical_fin_swept(
        u, v, w, rho, area, aspect_ratio, math.cos(sweep), math.sin(sweep), cl_max, eta, incidence, smooth_drag
    )


@njit(inline="always")
def vertical_fin_swept(u, v, w, rho, area, aspect_ratio, cos_sweep, sin_sweep, cl_max, eta, incidence, smooth_drag):
    """:func:`vertical_fin` with the cosine and sine of the sweep given (the model has them in its parameters).

    The slope's ``cos(Lambda_F + beta_F)`` is formed as ``cos Lambda_F cos beta_F - sin Lambda_F sin beta_F``
    from the flow angles' sine and cosine (``cos beta_F >= 0`` for ``beta_F = asin(w / V)``), so no
    trigonometric call is needed.
    """
    return vertical_fin_from_flow(
        flow_angles(u, v, w), rho, area, aspect_ratio, cos_sweep, sin_sweep, cl_max, eta, incidence, smooth_drag
    )


@njit(inline="always")
def vertical_fin_from_flow(flow, rho, area, aspect_ratio, cos_sweep, sin_sweep, cl_max, eta, incidence, smooth_drag):
    """:func:`vertical_fin_swept` from its local-wind angles ``flow = flow_angles(u, v, w)`` (App. E, T7/T8; the
    two halves as for :func:`horizontal_stabilizer_from_flow`)."""
    vsq, alpha_w, sa, ca, sb, cb = flow
    if vsq < V_MIN * V_MIN:
        return 0.0, 0.0, 0.0
    a_s = _slope_from_cos(aspect_ratio, cos_sweep * cb - sin_sweep * sb)  # lift_curve_slope(AR, sweep + beta_F)
    cl, cd = _faded_coefficients(alpha_w + incidence, cb, a_s, cl_max, aspect_ratio, smooth_drag)
    qs = 0.5 * rho * vsq * area * eta
    x = qs * (cl * sa - cd * ca * cb)
    y = -qs * (cl * ca + cd * sa * cb)
    z = -qs * cd * sb
    return x, y, z
