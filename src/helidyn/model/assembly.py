"""The assembled helicopter: one derivative function for the full nonlinear model.

``derivatives_core(t, x, u, prm, xdot, diag)`` is the paper's total force and
moment model (Fig. 1): controls (App. H) -> main rotor (App. C, T1/T2) ->
tail rotor (App. D, T3/T4, with main-rotor downwash) -> horizontal
stabilizer and vertical fin (App. E, T5-T8, with rotor downwash and
tail-rotor sidewash) -> fuselage (App. F, T9/T10, with downwash) -> sum at
the c.g. -> rigid body (App. I eqs. / docs/equations 8.1), flapping (App. C)
and rotor speed with the governor (App. G).

State and control layouts: :mod:`helidyn.model.state`.  Parameters:
:mod:`helidyn.model.params`.  ``diag`` receives the per-component
breakdown of forces and moments in body axes about the c.g. and the rotor
and engine diagnostics (``D_*`` indices below).

Angular accelerations and the normal load factor feed the flapping equations
(App. C assumption 3) but depend on the forces: the main rotor is evaluated
once with the accelerations of a first pass (which uses zero angular
acceleration and the gravity-only load factor), then the loads are summed
again.  For the teetering rotor the loads do not depend on these inputs, so
the second pass only refines the flapping accelerations, in closed form
(``rotor.flap_acceleration_increment``).  Without main-rotor downwash data at
the tail rotor (and out of ground effect) the two rotors' inflows are
independent and are solved side by side (``rotor.solve_inflow_pair``).

``derivatives_state`` is the same function without the output block, for the
intermediate Runge-Kutta stages (bit-identical ``xdot``).
"""

from __future__ import annotations

import math

import numpy as np

from helidyn._jit import entry, njit
from helidyn.constants import FTLBS_PER_HP
from helidyn.environment.atmosphere import atmosphere
from helidyn.model.controls import blade_angles
from helidyn.model.empennage import (
    flow_angles,
    horizontal_stabilizer,
    horizontal_stabilizer_from_flow,
    vertical_fin_from_flow,
)
from helidyn.model.engine import engine_derivatives, engine_power
from helidyn.model.fuselage import fuselage_flow, fuselage_loads_from_flow
from helidyn.model.ground import ground_effect_factor, skid_contact_loads
from helidyn.model.indices import (
    D_A1S,
    D_A1W,
    D_ALPHA,
    D_B1S,
    D_B1W,
    D_BE_WORK,
    D_BETA,
    D_BETAW,
    D_CHI,
    D_CT,
    D_D_COL,
    D_D_LAT,
    D_D_LON,
    D_D_PED,
    D_DELTA,
    D_FLAG,
    D_FUS,
    D_GND,
    D_GRAV,
    D_H,
    D_HS,
    D_LAM,
    D_MR,
    D_MRO,
    D_MU,
    D_NZ,
    D_OMEGA_DOT,
    D_P_E,
    D_P_MR,
    D_P_REQ,
    D_P_TR,
    D_PHI,
    D_PSI,
    D_Q,
    D_Q_E,
    D_RHO,
    D_SCAS_WORK,
    D_T,
    D_THETA,
    D_THETA0,
    D_THETA0_TR,
    D_TOTAL,
    D_TR,
    D_TR_CT,
    D_TR_FLAG,
    D_TR_LAM,
    D_TR_MU,
    D_TR_Q,
    D_TR_T,
    D_TR_VI,
    D_TRO,
    D_VAIR,
    D_VF,
    D_VI,
    D_WIND_U,
    D_WIND_V,
    D_WIND_W,
    D_YW,
    K_FUS,
    K_HS0,
    K_HS90,
    K_HS180,
    K_TR0,
    K_TR90,
    K_TR180,
    K_VF0,
    K_VF90,
    K_VF180,
    MR_A0DD,
    MR_A1SDD,
    MR_A1W,
    MR_B1SDD,
    MR_B1W,
    MR_CHI,
    MR_COS_BW,
    MR_CT,
    MR_DELTA,
    MR_DLAM0,
    MR_DLAMC,
    MR_DLAMS,
    MR_FLAG,
    MR_H,
    MR_L,
    MR_LAM,
    MR_M,
    MR_MU,
    MR_N,
    MR_Q,
    MR_SIN_BW,
    MR_T,
    MR_VI,
    MR_X,
    MR_Y,
    MR_YW,
    MR_Z,
    NDIAG_PUBLIC,
    NU_GUST,
    P_AF_F,
    P_AF_ON,
    P_AF_R,
    P_C1,
    P_C2,
    P_C3,
    P_C4,
    P_C5,
    P_C6,
    P_C7,
    P_C8,
    P_CA1S,
    P_CB1S,
    P_D1,
    P_D2,
    P_D3,
    P_D4,
    P_D5,
    P_D6,
    P_DT_ISA,
    P_G,
    P_G1,
    P_G2,
    P_G3,
    P_GE_ON,
    P_GROUND_ON,
    P_HS_AR,
    P_HS_AREA,
    P_HS_CLMAX,
    P_HS_ETA,
    P_HS_INC,
    P_HS_KMR,
    P_INFLOW,
    P_J,
    P_KE,
    P_LAT_SIGN,
    P_MASS,
    P_MR,
    P_MR_CW,
    P_OMEGA0,
    P_PE0,
    P_PMAX,
    P_PRINTED_WEIGHTS,
    P_RF_X,
    P_RF_Y,
    P_RF_Z,
    P_RH_X,
    P_RH_Y,
    P_RH_Z,
    P_RHS_X,
    P_RHS_Y,
    P_RHS_Z,
    P_ROTOR_MODEL,
    P_RPM_MODE,
    P_RTR_X,
    P_RTR_Y,
    P_RTR_Z,
    P_RVF_X,
    P_RVF_Y,
    P_RVF_Z,
    P_SCAS_ON,
    P_SHAFT_COS,
    P_SHAFT_SIN,
    P_SMOOTH_DRAG,
    P_SW_AR,
    P_SW_AREA,
    P_SW_CLMAX,
    P_SW_INC,
    P_SW_X,
    P_SW_Y,
    P_SW_Z,
    P_TAU_E,
    P_TAU_T,
    P_TR,
    P_TR_DOWNWASH,
    P_TR_GEAR,
    P_TR_TOP_FWD,
    P_VF_AR,
    P_VF_AREA,
    P_VF_CLMAX,
    P_VF_COS_SWEEP,
    P_VF_ETA,
    P_VF_INC,
    P_VF_KTR,
    P_VF_SIN_SWEEP,
    P_WIND_D,
    P_WIND_E,
    P_WIND_N,
    P_XL0,
    P_XL1,
    P_XM1,
    P_XM2,
    P_XM3,
    P_XN1,
    P_XN2,
    P_Y1,
    P_YL1,
    P_YL2,
    RP_TEETER,
    TR_CT,
    TR_FLAG,
    TR_L,
    TR_LAM,
    TR_M,
    TR_MU,
    TR_N,
    TR_Q,
    TR_T,
    TR_VI,
    TR_X,
    TR_Y,
    TR_Z,
    U_GUST,
    U_THROTTLE,
    X_A0,
    X_A0DOT,
    X_A1S,
    X_A1SDOT,
    X_B1S,
    X_B1SDOT,
    X_GND0,
    X_GOVINT,
    X_LAM0,
    X_LAMC,
    X_LAMS,
    X_OMEGA,
    X_P,
    X_PGAS,
    X_Q,
    X_Q0,
    X_Q1,
    X_Q2,
    X_Q3,
    X_R,
    X_THROTTLE,
    X_U,
    X_V,
    X_W,
    X_ZD,
)
from helidyn.model.interference import downwash_ratio
from helidyn.model.rigid_body import (
    angular_accelerations,
    dcm_elements,
    euler_from_quat,
    gravity_body,
    rigid_body_rates,
)
from helidyn.model.rotor.blade_element_rotor import blade_element_main_rotor
from helidyn.model.rotor.flapping import flap_acceleration_increment
from helidyn.model.rotor.inflow import solve_inflow, solve_inflow_pair
from helidyn.model.rotor.main_rotor import (
    harmonic_inflow_rates,
    main_rotor_dynamic_inflow,
    main_rotor_inflow_problem,
    main_rotor_loads,
    main_rotor_wake,
    pitt_peters_inflow,
)
from helidyn.model.rotor.tail_rotor import tail_rotor, tail_rotor_inflow_problem, tail_rotor_loads
from helidyn.model.scas import scas_controls

_F64 = np.dtype(np.float64)


def as_core_array(a, shape=None):
    """A C-contiguous, writeable float64 array for the compiled core (``a`` itself when it is one).

    numba compiles one version per argument type, and a read-only array (a broadcast view, a frame of
    the real-time loop) or a strided one is a different type: passed as is, it would compile the whole
    model a second time (docs/internals.md).  ``shape``: broadcast to it first.
    """
    if shape is None and type(a) is np.ndarray and a.dtype == _F64 and a.flags.c_contiguous and a.flags.writeable:
        return a
    a = np.asarray(a, dtype=float)
    if shape is not None:
        a = np.broadcast_to(a, shape)
    if a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.array(a, dtype=float, order="C")


@njit
def _add_load(diag, off, fx, fy, fz, mx, my, mz, rx, ry, rz):
    """Store a component's force and its moment about the c.g.: M + r x F (docs/equations 0.3)."""
    diag[off] = fx
    diag[off + 1] = fy
    diag[off + 2] = fz
    diag[off + 3] = mx + ry * fz - rz * fy
    diag[off + 4] = my + rz * fx - rx * fz
    diag[off + 5] = mz + rx * fy - ry * fx


@njit
def _add_main_rotor_load(diag, prm):
    """The main-rotor result (about the hub) as a load about the c.g."""
    _add_load(
        diag,
        D_MR,
        diag[D_MRO + MR_X],
        diag[D_MRO + MR_Y],
        diag[D_MRO + MR_Z],
        diag[D_MRO + MR_L],
        diag[D_MRO + MR_M],
        diag[D_MRO + MR_N],
        prm[P_RH_X],
        prm[P_RH_Y],
        prm[P_RH_Z],
    )


@njit
def _load_sum(diag, k):
    """Sum over the components (gravity excluded) of load k (X Y Z L M N)."""
    return diag[D_MR + k] + diag[D_TR + k] + diag[D_HS + k] + diag[D_VF + k] + diag[D_FUS + k] + diag[D_GND + k]


@njit
def _point_velocity(ua, va, wa, pa, qa, ra, rx, ry, rz):
    """Air-relative velocity of a point at r from the c.g.: V + omega x r."""
    return ua + qa * rz - ra * ry, va + ra * rx - pa * rz, wa + pa * ry - qa * rx


@njit(inline="always")
def _main_rotor_problem(x, prm, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s):
    """The main rotor's inflow problem at its hub (rotor.main_rotor_inflow_problem).  With Pitt-Peters
    inflow the rotor sees the rates plus those of the inflow gradients (rotor.harmonic_inflow_rates)."""
    pr, qr, rr = x[X_P], x[X_Q], x[X_R]
    if prm[P_INFLOW] > 0.5:
        pr, qr, rr = harmonic_inflow_rates(omega, prm[P_SHAFT_COS], prm[P_SHAFT_SIN], pr, qr, rr, x[X_LAMS], x[X_LAMC])
    uh, vh, wh = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RH_X], prm[P_RH_Y], prm[P_RH_Z])
    return main_rotor_inflow_problem(
        prm,
        rho,
        omega,
        prm[P_SHAFT_COS],
        prm[P_SHAFT_SIN],
        uh,
        vh,
        wh,
        pr,
        qr,
        rr,
        pd,
        qd,
        rd,
        n_h,
        theta0,
        a1s,
        b1s,
        x[X_A0],
        x[X_A1S],
        x[X_B1S],
        x[X_A0DOT],
        x[X_A1SDOT],
        x[X_B1SDOT],
        prm[P_MR_CW] > 0.5,
        P_MR,
    )


@njit
def _main_rotor_pass(x, prm, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s, diag, ge):
    """One evaluation of the main rotor (rotor.main_rotor) into diag[D_MRO:]."""
    st = _main_rotor_problem(x, prm, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s)
    lam, nu, ct, flag = solve_inflow(st[0], st[1], st[2], st[3], ge)
    if prm[P_INFLOW] > 0.5:  # dynamic inflow: the states replace the momentum-theory solution
        lam, nu, ct, flag = pitt_peters_inflow(st, x[X_LAM0])
    main_rotor_wake(st, lam, nu, diag, D_MRO)
    main_rotor_loads(
        prm, rho, omega, prm[P_SHAFT_COS], prm[P_SHAFT_SIN], theta0, n_h, st, lam, nu, ct, flag, diag, P_MR, D_MRO
    )
    _rotor_options(x, prm, rho, omega, theta0, n_h, st, lam, ct, diag, ge)


@njit(inline="always")
def _rotor_options(x, prm, rho, omega, theta0, n_h, st, lam, ct, diag, ge):
    """After the closed forms' main-rotor loads: the blade elements' (rotor_model), the Pitt-Peters rates."""
    if prm[P_ROTOR_MODEL] > 0.5:
        cs, sn = prm[P_SHAFT_COS], prm[P_SHAFT_SIN]
        ct_b, cs_b, cc_b = blade_element_main_rotor(prm, rho, omega, cs, sn, theta0, n_h, st, lam, ct, diag, D_BE_WORK)
        if prm[P_INFLOW] > 0.5:
            _dynamic_inflow(x, prm, omega, theta0, st, lam, ct_b, diag, ge, True, cs_b, cc_b)
    elif prm[P_INFLOW] > 0.5:
        _dynamic_inflow(x, prm, omega, theta0, st, lam, ct, diag, ge)


@njit(inline="always")
def _dynamic_inflow(x, prm, omega, theta0, st, lam, ct, diag, ge=0.0, moments=False, cs=0.0, cc=0.0):
    """rotor.main_rotor_dynamic_inflow at the states of x (``ge``: the ground-effect factor, (R/4z)^2;
    ``moments``: the lift moments ``cs, cc`` given, the blade-element rotor's)."""
    main_rotor_dynamic_inflow(
        prm, omega, prm[P_SHAFT_COS], prm[P_SHAFT_SIN], theta0, st, lam, ct, x[X_LAM0], x[X_LAMS], x[X_LAMC],
        diag, P_MR, D_MRO, ge, moments, cs, cc,
    )  # fmt: skip


@njit(inline="always")
def _plus_point_load(fx, fy, fz, mx, my, mz, rx, ry, rz, gx, gy, gz):
    """The load (F, M about the c.g.) plus a force g at r from the c.g.: F + g, M + r x g (equations 0.3)."""
    return fx + gx, fy + gy, fz + gz, mx + (ry * gz - rz * gy), my + (rz * gx - rx * gz), mz + (rx * gy - ry * gx)


@njit(inline="always")
def _airframe_drag(prm, rho, ua, va, wa, pa, qa, ra, kd, si, ci, diag):
    """Flat-plate drag areas and the stub wings (an extension; docs/equations 4.7), added to the fuselage's
    load about the c.g. (``D_FUS``).

    Each area f at its point r: ``F = -0.5 rho |V| V f`` with V the point's velocity relative to its air;
    the skids' and the stores' air carries the fuselage's rotor downwash ``kd`` (along the shaft), the hub's
    none.  The stub wings: App. E's horizontal-surface model (lift over all angles with stall, drag;
    :func:`helidyn.model.empennage.horizontal_stabilizer`) with dynamic-pressure ratio 1, in the same
    downwash.  The inputs are first multiplied by the flag (1.0): opaque copies, so that the compiler
    does not merge these products with the equal ones of the paper's code path, whose rounding would
    then move (the same device as main_rotor.main_rotor_dynamic_inflow).
    """
    one = prm[P_AF_ON]
    rho, kd = rho * one, kd * one
    ua, va, wa, pa, qa, ra = ua * one, va * one, wa * one, pa * one, qa * one, ra * one
    fx = fy = fz = mx = my = mz = 0.0
    for k in range(3):
        f = prm[P_AF_F + k]
        if f <= 0.0:
            continue
        rx, ry, rz = prm[P_AF_R + 3 * k], prm[P_AF_R + 3 * k + 1], prm[P_AF_R + 3 * k + 2]
        u, v, w = _point_velocity(ua, va, wa, pa, qa, ra, rx, ry, rz)
        if k > 0:
            u += kd * si
            w -= kd * ci
        c = -0.5 * rho * f * math.sqrt(u * u + v * v + w * w)
        fx, fy, fz, mx, my, mz = _plus_point_load(fx, fy, fz, mx, my, mz, rx, ry, rz, c * u, c * v, c * w)
    if prm[P_SW_AREA] > 0.0:
        rx, ry, rz = prm[P_SW_X], prm[P_SW_Y], prm[P_SW_Z]
        u, v, w = _point_velocity(ua, va, wa, pa, qa, ra, rx, ry, rz)
        gx, gy, gz = horizontal_stabilizer(
            u + kd * si,
            v,
            w - kd * ci,
            rho,
            prm[P_SW_AREA],
            prm[P_SW_AR],
            prm[P_SW_CLMAX],
            1.0,
            prm[P_SW_INC],
            prm[P_SMOOTH_DRAG] > 0.5,
        )
        fx, fy, fz, mx, my, mz = _plus_point_load(fx, fy, fz, mx, my, mz, rx, ry, rz, gx, gy, gz)
    diag[D_FUS] += fx
    diag[D_FUS + 1] += fy
    diag[D_FUS + 2] += fz
    diag[D_FUS + 3] += mx
    diag[D_FUS + 4] += my
    diag[D_FUS + 5] += mz


@njit
def _rigid_accelerations(prm, x, diag):
    """Body angular accelerations (App. I, :func:`rigid_body.angular_accelerations`) and the
    shaft-normal load factor from the total aerodynamic loads ``diag[D_TOTAL:]``."""
    pd, qd, rd = angular_accelerations(
        x[X_P], x[X_Q], x[X_R], diag[D_TOTAL + 3], diag[D_TOTAL + 4], diag[D_TOTAL + 5], prm, P_MASS
    )
    # n_H = -z_H . (F_aero / m) / g  (specific force along the shaft, TM-84281 App. C; equations 2.1)
    n_h = -(-prm[P_SHAFT_SIN] * diag[D_TOTAL] + prm[P_SHAFT_COS] * diag[D_TOTAL + 2]) / (prm[P_MASS] * prm[P_G])
    return pd, qd, rd, n_h


@njit
def wind_in_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, prm):
    """The mean wind (prm's north, east, down velocity of the air) resolved in body axes, ft/s:
    the transpose of the body-to-earth matrix applied to it (docs/equations 0.3)."""
    wn, we, wd = prm[P_WIND_N], prm[P_WIND_E], prm[P_WIND_D]
    return (
        c00 * wn + c10 * we + c20 * wd,
        c01 * wn + c11 * we + c21 * wd,
        c02 * wn + c12 * we + c22 * wd,
    )


@njit
def mean_air_speed(x, prm):
    """Speed of the c.g. relative to the mean air mass (the wind, without gusts), ft/s: the speed
    that drives the Dryden filters (no gust in it, so no algebraic loop).  The body wind is the
    one :func:`derivatives_core` uses (and stores as its wind_u/v/w outputs)."""
    q0, q1, q2, q3 = x[X_Q0], x[X_Q1], x[X_Q2], x[X_Q3]
    nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = dcm_elements(q0 / nq, q1 / nq, q2 / nq, q3 / nq)
    wbu, wbv, wbw = wind_in_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, prm)
    du, dv, dw = x[X_U] - wbu, x[X_V] - wbv, x[X_W] - wbw
    return math.sqrt(du * du + dv * dv + dw * dw)


#: the signature of the two entry points (t, x, u, prm, xdot, diag) in the ahead-of-time module
_SIGNATURE = "void(float64, float64[::1], float64[::1], float64[::1], float64[::1], float64[::1])"


@entry(_SIGNATURE)
@njit
def derivatives_core(t, x, u, prm, xdot, diag):
    """State derivative ``xdot`` and diagnostics ``diag`` of the full model (see module doc)."""
    _derivatives(t, x, u, prm, xdot, diag, diag.size > 0)  # a run-time flag: one compilation serves both


@entry(_SIGNATURE)
@njit
def derivatives_state(t, x, u, prm, xdot, diag):
    """:func:`derivatives_core` without the output block: the same ``xdot``, bit for bit.

    ``diag`` is used as work space and receives the per-component loads, but
    not the outputs after them (rotor diagnostics, angles, powers): the
    intermediate Runge-Kutta stages need none of those, and skipping them
    (Euler angles, flow angles, the zeroing and the stores) saves about a
    tenth of an evaluation.
    """
    _derivatives(t, x, u, prm, xdot, diag, diag.size < 0)


@njit
def _derivatives(t, x, u, prm, xdot, diag, outputs):
    if outputs:
        for i in range(NDIAG_PUBLIC):
            diag[i] = 0.0
    pr, qr, rr = x[X_P], x[X_Q], x[X_R]
    q0, q1, q2, q3 = x[X_Q0], x[X_Q1], x[X_Q2], x[X_Q3]
    qn2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    nq = math.sqrt(qn2)
    e0, e1, e2, e3 = q0 / nq, q1 / nq, q2 / nq, q3 / nq
    rho, _pa, _ta, _sa = atmosphere(-x[X_ZD], prm[P_DT_ISA])
    if prm[P_RPM_MODE] > 0.5:
        omega = prm[P_OMEGA0]
    else:
        omega = x[X_OMEGA]
    # --- air-relative c.g. velocity: V_B minus the wind resolved in body axes, minus the gust
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = dcm_elements(e0, e1, e2, e3)
    wbu, wbv, wbw = wind_in_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, prm)
    ua, va, wa = x[X_U] - wbu, x[X_V] - wbv, x[X_W] - wbw
    # gusts (optional inputs u[5:11], helidyn.environment.turbulence): the air mass moves with
    # (u_g, v_g, w_g) and rotates with (p_g, q_g, r_g); every component sees its local air
    # velocity (V - V_g) + (omega - omega_g) x r.  The rotor's own flapping keeps the body rates
    # (its inertial terms); the gust gradient across the disk is not modelled.
    pa, qa, ra = pr, qr, rr
    if u.size >= NU_GUST:
        ua -= u[U_GUST]
        va -= u[U_GUST + 1]
        wa -= u[U_GUST + 2]
        pa -= u[U_GUST + 3]
        qa -= u[U_GUST + 4]
        ra -= u[U_GUST + 5]
    phi_e = theta_e = psi_e = 0.0
    if outputs or prm[P_SCAS_ON] > 0.5:  # the SCAS feeds back roll and pitch attitude
        phi_e, theta_e, psi_e = euler_from_quat(q0, q1, q2, q3)
    vair = math.sqrt(ua * ua + va * va + wa * wa)
    # --- Fig. 4 SCAS -> App. H controls -> blade angles
    d_lon, d_col, d_lat, d_ped = scas_controls(x, u, prm, vair, theta_e, phi_e, xdot, diag, D_SCAS_WORK)
    theta0, a1s, b1s, theta0_tr = blade_angles(
        d_lon,
        d_col,
        d_lat,
        d_ped,
        prm[P_C1],
        prm[P_C2],
        prm[P_C3],
        prm[P_C4],
        prm[P_C5],
        prm[P_C6],
        prm[P_C7],
        prm[P_C8],
        prm[P_CA1S],
        prm[P_CB1S],
    )
    # --- main rotor, first pass (zero angular acceleration, gravity-only load factor)
    gx, gy, gz = gravity_body(e0, e1, e2, e3, prm[P_G])
    ge = 0.0
    if prm[P_GE_ON] > 0.5:
        ge = ground_effect_factor(x, prm, c20, c21, c22)
    si, ci = prm[P_SHAFT_SIN], prm[P_SHAFT_COS]
    n_h0 = (-si * gx + ci * gz) / prm[P_G]
    omega_tr = prm[P_TR_GEAR] * omega
    tr_done = ge <= 0.0 and prm[P_TR_DOWNWASH] < 0.5
    if tr_done:
        # no main-rotor wake at the tail rotor (and no ground effect on the main rotor's inflow law):
        # the two inflows are independent and are solved side by side, so that the processor
        # overlaps their iterations (the same steps as one after the other)
        st_mr = _main_rotor_problem(x, prm, rho, omega, ua, va, wa, pa, qa, ra, 0.0, 0.0, 0.0, n_h0, theta0, a1s, b1s)
        ut, vt, wt = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RTR_X], prm[P_RTR_Y], prm[P_RTR_Z])
        st_tr = tail_rotor_inflow_problem(
            prm, rho, omega_tr, ut, vt, wt, pr, rr, theta0_tr, prm[P_TR_TOP_FWD] > 0.5, P_TR
        )
        l1, n1, c1, f1, l2, n2, c2, f2 = solve_inflow_pair(
            st_mr[0], st_mr[1], st_mr[2], st_mr[3], st_tr[0], st_tr[1], st_tr[2], st_tr[3]
        )
        if prm[P_INFLOW] > 0.5:  # dynamic inflow: the main rotor's states replace its momentum solution
            l1, n1, c1, f1 = pitt_peters_inflow(st_mr, x[X_LAM0])
        # the wake first, then the components downstream of it, then the two rotors' forces: the processor
        # works on the stabilizer, fin and fuselage while the rotors' long sums are still in flight
        chi, vi, cbw, sbw = main_rotor_wake(st_mr, l1, n1, diag, D_MRO)
        tr_vi = n2 * st_tr[15]  # the tail rotor's induced velocity (its loads store it as TR_VI)
    else:
        _main_rotor_pass(x, prm, rho, omega, ua, va, wa, pa, qa, ra, 0.0, 0.0, 0.0, n_h0, theta0, a1s, b1s, diag, ge)
        vi = diag[D_MRO + MR_VI]
        chi = diag[D_MRO + MR_CHI]
        cbw = diag[D_MRO + MR_COS_BW]  # hub sideslip beta_w (mirrored for a clockwise rotor)
        sbw = diag[D_MRO + MR_SIN_BW]
    pw = prm[P_PRINTED_WEIGHTS] > 0.5
    # downwash moves the air down along the shaft: velocity relative to the air gains -v along z_H
    # --- tail rotor (T3 with the main-rotor downwash, T4), unless solved above
    if not tr_done:
        kd = downwash_ratio(chi, cbw, sbw, prm, K_TR0, K_TR90, K_TR180, pw) * vi
        ut, vt, wt = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RTR_X], prm[P_RTR_Y], prm[P_RTR_Z])
        ut += kd * si
        wt -= kd * ci
        tail_rotor(prm, rho, omega_tr, ut, vt, wt, pr, rr, theta0_tr, prm[P_TR_TOP_FWD] > 0.5, diag, P_TR, D_TRO)
        tr_vi = diag[D_TRO + TR_VI]
    # --- horizontal stabilizer (T5/T6), vertical fin (T7/T8: main-rotor downwash and tail-rotor sidewash)
    # and fuselage (T9/T10): the three local winds and their angles first, then the three loads, so that
    # the processor overlaps the three chains of square roots, divisions and arctangents
    kd = prm[P_HS_KMR] * downwash_ratio(chi, cbw, sbw, prm, K_HS0, K_HS90, K_HS180, pw) * vi
    uh, vh, wh = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RHS_X], prm[P_RHS_Y], prm[P_RHS_Z])
    flow_hs = flow_angles(uh + kd * si, wh - kd * ci, vh)  # (u, normal w, spanwise v)
    kd = downwash_ratio(chi, cbw, sbw, prm, K_VF0, K_VF90, K_VF180, pw) * vi
    uf, vf, wf = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RVF_X], prm[P_RVF_Y], prm[P_RVF_Z])
    flow_vf = flow_angles(uf + kd * si, vf + prm[P_VF_KTR] * tr_vi, wf - kd * ci)  # (u, normal v, spanwise w)
    kd = downwash_ratio(chi, cbw, sbw, prm, K_FUS, K_FUS, K_FUS, pw) * vi
    ufu, vfu, wfu = _point_velocity(ua, va, wa, pa, qa, ra, prm[P_RF_X], prm[P_RF_Y], prm[P_RF_Z])
    flow_fu = fuselage_flow(ufu + kd * si, vfu, wfu - kd * ci)
    fx, fy, fz = horizontal_stabilizer_from_flow(
        flow_hs,
        rho,
        prm[P_HS_AREA],
        prm[P_HS_AR],
        prm[P_HS_CLMAX],
        prm[P_HS_ETA],
        prm[P_HS_INC],
        prm[P_SMOOTH_DRAG] > 0.5,
    )
    _add_load(diag, D_HS, fx, fy, fz, 0.0, 0.0, 0.0, prm[P_RHS_X], prm[P_RHS_Y], prm[P_RHS_Z])
    fx, fy, fz = vertical_fin_from_flow(
        flow_vf,
        rho,
        prm[P_VF_AREA],
        prm[P_VF_AR],
        prm[P_VF_COS_SWEEP],
        prm[P_VF_SIN_SWEEP],
        prm[P_VF_CLMAX],
        prm[P_VF_ETA],
        prm[P_VF_INC],
        prm[P_SMOOTH_DRAG] > 0.5,
    )
    _add_load(diag, D_VF, fx, fy, fz, 0.0, 0.0, 0.0, prm[P_RVF_X], prm[P_RVF_Y], prm[P_RVF_Z])
    fl = fuselage_loads_from_flow(
        flow_fu,
        rho,
        prm[P_D1],
        prm[P_D2],
        prm[P_D3],
        prm[P_D4],
        prm[P_D5],
        prm[P_D6],
        prm[P_XL0],
        prm[P_XL1],
        prm[P_Y1],
        prm[P_YL1],
        prm[P_YL2],
        prm[P_XM1],
        prm[P_XM2],
        prm[P_XM3],
        prm[P_XN1],
        prm[P_XN2],
        prm[P_LAT_SIGN],
    )
    _add_load(diag, D_FUS, fl[0], fl[1], fl[2], fl[3], fl[4], fl[5], prm[P_RF_X], prm[P_RF_Y], prm[P_RF_Z])
    if prm[P_AF_ON] > 0.5:  # the airframe drag Table J-1 leaves out (docs/equations 4.7), with the fuselage's
        _airframe_drag(prm, rho, ua, va, wa, pa, qa, ra, kd, si, ci, diag)
    # --- the two rotors' loads when solved together above
    if tr_done:
        main_rotor_loads(prm, rho, omega, ci, si, theta0, n_h0, st_mr, l1, n1, c1, f1, diag, P_MR, D_MRO)
        _rotor_options(x, prm, rho, omega, theta0, n_h0, st_mr, l1, c1, diag, 0.0)
        tail_rotor_loads(prm, theta0_tr, st_tr, l2, n2, c2, f2, diag, P_TR, D_TRO)
    _add_load(
        diag,
        D_TR,
        diag[D_TRO + TR_X],
        diag[D_TRO + TR_Y],
        diag[D_TRO + TR_Z],
        diag[D_TRO + TR_L],
        diag[D_TRO + TR_M],
        diag[D_TRO + TR_N],
        prm[P_RTR_X],
        prm[P_RTR_Y],
        prm[P_RTR_Z],
    )
    # --- ground contact (extension): spring-damper skid points with regularized Coulomb friction
    for k in range(6):
        diag[D_GND + k] = 0.0
    for k in range(8):
        xdot[X_GND0 + k] = 0.0
    if prm[P_GROUND_ON] > 0.5:
        skid_contact_loads(x, prm, c00, c01, c02, c10, c11, c12, c20, c21, c22, diag, xdot)
    # --- main rotor pass 2 with the accelerations the pass-1 loads produce
    _add_main_rotor_load(diag, prm)
    for k in range(6):
        diag[D_TOTAL + k] = _load_sum(diag, k)
    pd, qd, rd, n_h = _rigid_accelerations(prm, x, diag)
    if prm[P_MR + RP_TEETER] > 0.5:
        # teetering rotor: its loads and inflow do not depend on these accelerations, and the
        # flapping accelerations depend on them linearly: add the change (the second pass in closed form);
        # the loads, so the accelerations of the rigid body, are those of the first pass
        _da0, da1, db1 = flap_acceleration_increment(prm, pd, qd, rd, n_h - n_h0, ci, si, P_MR)
        diag[D_MRO + MR_A1SDD] += da1
        diag[D_MRO + MR_B1SDD] += db1
    else:
        _main_rotor_pass(x, prm, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s, diag, ge)
        _add_main_rotor_load(diag, prm)
        for k in range(6):
            diag[D_TOTAL + k] = _load_sum(diag, k)
        pd, qd, rd = angular_accelerations(
            pr, qr, rr, diag[D_TOTAL + 3], diag[D_TOTAL + 4], diag[D_TOTAL + 5], prm, P_MASS
        )
    fx, fy, fz = diag[D_TOTAL], diag[D_TOTAL + 1], diag[D_TOTAL + 2]
    m = prm[P_MASS]
    diag[D_GRAV] = m * gx
    diag[D_GRAV + 1] = m * gy
    diag[D_GRAV + 2] = m * gz
    # --- rigid body (TM-84281 App. I; equations 8.1): the one implementation, helidyn.model.rigid_body,
    # with the attitude terms formed above
    rigid_body_rates(
        x, fx, fy, fz, pd, qd, rd, qn2, gx, gy, gz, c00, c01, c02, c10, c11, c12, c20, c21, c22, prm, P_MASS, xdot
    )
    # --- flapping (App. C): first-order form of the second-order equations
    teeter = prm[P_MR + RP_TEETER] > 0.5
    xdot[X_A0] = 0.0 if teeter else x[X_A0DOT]
    xdot[X_A0DOT] = 0.0 if teeter else diag[D_MRO + MR_A0DD]
    xdot[X_A1S] = x[X_A1SDOT]
    xdot[X_B1S] = x[X_B1SDOT]
    xdot[X_A1SDOT] = diag[D_MRO + MR_A1SDD]
    xdot[X_B1SDOT] = diag[D_MRO + MR_B1SDD]
    # --- Pitt-Peters inflow states (docs/equations 2.11; zero derivative with the uniform inflow)
    if prm[P_INFLOW] > 0.5:
        xdot[X_LAM0] = diag[D_MRO + MR_DLAM0]
        xdot[X_LAMS] = diag[D_MRO + MR_DLAMS]
        xdot[X_LAMC] = diag[D_MRO + MR_DLAMC]
    else:
        xdot[X_LAM0] = xdot[X_LAMS] = xdot[X_LAMC] = 0.0
    # --- rotor speed and engine (App. G)
    q_req = diag[D_MRO + MR_Q] + prm[P_TR_GEAR] * diag[D_TRO + TR_Q]
    if prm[P_RPM_MODE] > 0.5:
        xdot[X_OMEGA] = 0.0
        xdot[X_PGAS] = 0.0
        xdot[X_THROTTLE] = 0.0
        xdot[X_GOVINT] = 0.0
        omega_dot = 0.0
    else:
        od, pgd, xtd, gid = engine_derivatives(
            omega,
            prm[P_OMEGA0],
            x[X_PGAS],
            x[X_THROTTLE],
            x[X_GOVINT],
            q_req,
            u[U_THROTTLE],
            prm[P_J],
            prm[P_KE],
            prm[P_TAU_E],
            prm[P_TAU_T],
            prm[P_G1],
            prm[P_G2],
            prm[P_G3],
            prm[P_PE0],
            prm[P_PMAX],
        )
        xdot[X_OMEGA] = od
        xdot[X_PGAS] = pgd
        xdot[X_THROTTLE] = xtd
        xdot[X_GOVINT] = gid
        omega_dot = od
    # --- outputs (not needed for the state derivative)
    if not outputs:
        return
    p_e = engine_power(x[X_PGAS], x[X_THROTTLE], prm[P_PMAX])
    diag[D_T] = diag[D_MRO + MR_T]
    diag[D_H] = diag[D_MRO + MR_H]
    diag[D_YW] = diag[D_MRO + MR_YW]
    diag[D_Q] = diag[D_MRO + MR_Q]
    diag[D_LAM] = diag[D_MRO + MR_LAM]
    diag[D_VI] = diag[D_MRO + MR_VI]
    diag[D_MU] = diag[D_MRO + MR_MU]
    diag[D_BETAW] = math.atan2(sbw, cbw)
    diag[D_CT] = diag[D_MRO + MR_CT]
    diag[D_FLAG] = diag[D_MRO + MR_FLAG]
    diag[D_A1W] = diag[D_MRO + MR_A1W]
    diag[D_B1W] = diag[D_MRO + MR_B1W]
    diag[D_CHI] = diag[D_MRO + MR_CHI]
    diag[D_DELTA] = diag[D_MRO + MR_DELTA]
    diag[D_TR_T] = diag[D_TRO + TR_T]
    diag[D_TR_Q] = diag[D_TRO + TR_Q]
    diag[D_TR_LAM] = diag[D_TRO + TR_LAM]
    diag[D_TR_VI] = diag[D_TRO + TR_VI]
    diag[D_TR_MU] = diag[D_TRO + TR_MU]
    diag[D_TR_CT] = diag[D_TRO + TR_CT]
    diag[D_TR_FLAG] = diag[D_TRO + TR_FLAG]
    diag[D_D_LON] = d_lon
    diag[D_D_COL] = d_col
    diag[D_D_LAT] = d_lat
    diag[D_D_PED] = d_ped
    diag[D_THETA0] = theta0
    diag[D_A1S] = a1s
    diag[D_B1S] = b1s
    diag[D_THETA0_TR] = theta0_tr
    diag[D_RHO] = rho
    diag[D_VAIR] = vair
    diag[D_ALPHA] = math.atan2(wa, ua) if vair > 1e-9 else 0.0
    diag[D_BETA] = math.asin(va / vair) if vair > 1e-9 else 0.0
    diag[D_NZ] = -fz / (m * prm[P_G])
    diag[D_P_MR] = diag[D_MRO + MR_Q] * omega / FTLBS_PER_HP
    diag[D_P_TR] = diag[D_TRO + TR_Q] * omega_tr / FTLBS_PER_HP
    diag[D_P_REQ] = q_req * omega / FTLBS_PER_HP
    diag[D_Q_E] = FTLBS_PER_HP * p_e / omega
    diag[D_P_E] = p_e
    diag[D_OMEGA_DOT] = omega_dot
    diag[D_PHI] = phi_e
    diag[D_THETA] = theta_e
    diag[D_PSI] = psi_e
    diag[D_WIND_U] = wbu
    diag[D_WIND_V] = wbv
    diag[D_WIND_W] = wbw
