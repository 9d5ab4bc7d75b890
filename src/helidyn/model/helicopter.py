"""The assembled helicopter: one derivative function for the full nonlinear model.

``derivatives_core(t, x, u, p, xdot, diag)`` is the paper's total force and
moment model (Fig. 1): controls (App. H) -> main rotor (App. C, T1/T2) ->
tail rotor (App. D, T3/T4, with main-rotor downwash) -> horizontal
stabilizer and vertical fin (App. E, T5-T8, with rotor downwash and
tail-rotor sidewash) -> fuselage (App. F, T9/T10, with downwash) -> sum at
the c.g. -> rigid body (App. I eqs. / model-notes 8.1), flapping (App. C)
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

from helidyn._jit import njit
from helidyn.model import params as P
from helidyn.model import state as S
from helidyn.environment.atmosphere import atmosphere
from helidyn.model.controls import blade_angles
from helidyn.model.empennage import horizontal_stabilizer, vertical_fin
from helidyn.model.engine import HP, engine_derivatives, engine_power
from helidyn.model.fuselage import fuselage_loads
from helidyn.model.interference import downwash_ratio
from helidyn.model.rigid_body import dcm_elements, euler_from_quat, gravity_body
from helidyn.model.scas import scas_controls
from helidyn.model.rotor import RP_TEETER, MR_A0DD, MR_A1SDD, MR_B1SDD, MR_COS_BW, MR_SIN_BW, MR_CHI, MR_CT, MR_FLAG, MR_H, MR_L, MR_LAM, MR_M, MR_MU, MR_N, MR_Q, MR_T, MR_VI, MR_X, MR_Y, MR_YW, MR_Z, MR_A1W, MR_B1W, MR_DELTA, NMR_OUT, NTR_OUT, TR_CT, TR_FLAG, TR_L, TR_LAM, TR_M, TR_MU, TR_N, TR_Q, TR_T, TR_VI, TR_X, TR_Y, TR_Z, flap_acceleration_increment, main_rotor_inflow_problem, main_rotor_loads, solve_inflow, solve_inflow_pair, tail_rotor, tail_rotor_inflow_problem, tail_rotor_loads

# ---- diagnostics layout
COMPONENTS = ("main_rotor", "tail_rotor", "horizontal_stabilizer", "vertical_fin", "fuselage", "ground", "gravity")
D_MR, D_TR, D_HS, D_VF, D_FUS, D_GND, D_GRAV = 0, 6, 12, 18, 24, 30, 36   # 6 loads each: X Y Z L M N
D_TOTAL = 42                                                     # sum without gravity: X Y Z L M N
_diag_names = ["D_LON", "D_COL", "D_LAT", "D_PED", "T", "H", "YW", "Q", "LAM", "VI", "MU", "BETAW", "CT", "FLAG", "A1W", "B1W", "CHI", "DELTA",
               "TR_T", "TR_Q", "TR_LAM", "TR_VI", "TR_MU", "TR_CT", "TR_FLAG",
               "THETA0", "A1S", "B1S", "THETA0_TR",
               "RHO", "VAIR", "ALPHA", "BETA", "NZ",
               "P_MR", "P_TR", "P_REQ", "Q_E", "P_E", "OMEGA_DOT",
               "PHI", "THETA", "PSI", "WIND_U", "WIND_V", "WIND_W"]
(D_D_LON, D_D_COL, D_D_LAT, D_D_PED, D_T, D_H, D_YW, D_Q, D_LAM, D_VI, D_MU, D_BETAW, D_CT, D_FLAG,
 D_A1W, D_B1W, D_CHI, D_DELTA, D_TR_T, D_TR_Q, D_TR_LAM, D_TR_VI, D_TR_MU, D_TR_CT, D_TR_FLAG,
 D_THETA0, D_A1S, D_B1S, D_THETA0_TR, D_RHO, D_VAIR, D_ALPHA, D_BETA, D_NZ, D_P_MR, D_P_TR, D_P_REQ,
 D_Q_E, D_P_E, D_OMEGA_DOT, D_PHI, D_THETA, D_PSI, D_WIND_U, D_WIND_V,
 D_WIND_W) = range(D_TOTAL + 6, D_TOTAL + 6 + 46)   # one per name above (test_layouts.py)
NDIAG_PUBLIC = D_TOTAL + 6 + len(_diag_names)
# Scratch space at the end of ``diag`` (not outputs): the rotor results and the SCAS work values live
# in the caller's buffer at these offsets, so the compiled core allocates nothing per call.  The
# functions get the whole array and an offset, never a slice: in numba every array view costs an
# atomic reference-count update, and in a batch those of vehicles sharing one parent array contend
# for the same cache line across cores.
D_MRO = NDIAG_PUBLIC
D_TRO = D_MRO + NMR_OUT
D_SCAS_WORK = D_TRO + NTR_OUT
NDIAG = D_SCAS_WORK + 12
DIAG_NAMES = tuple(
    [f"{c}_{a}" for c in COMPONENTS for a in ("X", "Y", "Z", "L", "M", "N")]
    + [f"total_{a}" for a in ("X", "Y", "Z", "L", "M", "N")] + [n.lower() for n in _diag_names])


@njit
def _add_load(diag, off, fx, fy, fz, mx, my, mz, rx, ry, rz):
    """Store a component's force and its moment about the c.g.: M + r x F (model-notes 0.3)."""
    diag[off] = fx
    diag[off + 1] = fy
    diag[off + 2] = fz
    diag[off + 3] = mx + ry * fz - rz * fy
    diag[off + 4] = my + rz * fx - rx * fz
    diag[off + 5] = mz + rx * fy - ry * fx


@njit
def _add_main_rotor_load(diag, p):
    """The main-rotor result (about the hub) as a load about the c.g."""
    _add_load(diag, D_MR, diag[D_MRO + MR_X], diag[D_MRO + MR_Y], diag[D_MRO + MR_Z], diag[D_MRO + MR_L],
              diag[D_MRO + MR_M], diag[D_MRO + MR_N], p[P.P_RH_X], p[P.P_RH_Y], p[P.P_RH_Z])


@njit
def _load_sum(diag, k):
    """Sum over the components (gravity excluded) of load k (X Y Z L M N)."""
    return (diag[D_MR + k] + diag[D_TR + k] + diag[D_HS + k] + diag[D_VF + k] + diag[D_FUS + k]
            + diag[D_GND + k])


@njit
def _point_velocity(ua, va, wa, p, q, r, rx, ry, rz):
    """Air-relative velocity of a point at r from the c.g.: V + omega x r."""
    return ua + q * rz - r * ry, va + r * rx - p * rz, wa + p * ry - q * rx


@njit
def _main_rotor_problem(x, p, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s):
    """The main rotor's inflow problem at its hub (rotor.main_rotor_inflow_problem)."""
    pr, qr, rr = x[S.P], x[S.Q], x[S.R]
    uh, vh, wh = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RH_X], p[P.P_RH_Y], p[P.P_RH_Z])
    return main_rotor_inflow_problem(p, rho, omega, p[P.P_SHAFT_COS], p[P.P_SHAFT_SIN], uh, vh, wh, pr, qr, rr,
                                     pd, qd, rd, n_h, theta0, a1s, b1s, x[S.A0], x[S.A1S], x[S.B1S],
                                     x[S.A0DOT], x[S.A1SDOT], x[S.B1SDOT], p[P.P_MR_CW] > 0.5, P.P_MR)


@njit
def _main_rotor_pass(x, p, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s, diag, ge):
    """One evaluation of the main rotor (rotor.main_rotor) into diag[D_MRO:]."""
    st = _main_rotor_problem(x, p, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s)
    lam, nu, ct, flag = solve_inflow(st[0], st[1], st[2], st[3], ge)
    main_rotor_loads(p, rho, omega, p[P.P_SHAFT_COS], p[P.P_SHAFT_SIN], theta0, n_h, st, lam, nu, ct, flag, diag,
                     P.P_MR, D_MRO)


@njit
def _ground_loads(x, p, c00, c01, c02, c10, c11, c12, c20, c21, c22, diag, xdot):
    """Skid contact (extension): four points with a vertical spring-damper and stick-slip friction.

    Penetration below flat ground at GROUND_ELEV gives a normal force
    ``N = max(0, k d + c d_dot)`` (NED up).  Friction is elasto-plastic: each
    contact point has an anchor on the ground (states ``gnd_*``); while it
    sticks, a tangential spring-damper (the same k and c) holds the point to
    its anchor, so a parked helicopter does not creep; when the spring force
    would exceed ``mu N`` the point slides with the Coulomb force ``mu N`` and
    the anchor is dragged along.  Out of contact the anchor follows the point.
    Forces are resolved in body axes and summed with their moments about the c.g.
    """
    pr, qr, rr = x[S.P], x[S.Q], x[S.R]
    zg = -p[P.P_GROUND_ELEV]
    kk, cc, mu = p[P.P_GEAR_K], p[P.P_GEAR_C], p[P.P_GEAR_MU]
    tau = 0.02                       # s, anchor relaxation (out of contact, and while sliding)
    fxs = fys = fzs = mxs = mys = mzs = 0.0
    for k in range(4):
        rx = p[P.P_CP0_X + 3 * k]
        ry = p[P.P_CP0_Y + 3 * k]
        rz = p[P.P_CP0_Z + 3 * k]
        pn = x[S.XN] + c00 * rx + c01 * ry + c02 * rz
        pe = x[S.YE] + c10 * rx + c11 * ry + c12 * rz
        dpen = x[S.ZD] + c20 * rx + c21 * ry + c22 * rz - zg
        vbx = x[S.U] + qr * rz - rr * ry
        vby = x[S.V] + rr * rx - pr * rz
        vbz = x[S.W] + pr * ry - qr * rx
        vn = c00 * vbx + c01 * vby + c02 * vbz
        ve = c10 * vbx + c11 * vby + c12 * vbz
        vd = c20 * vbx + c21 * vby + c22 * vbz
        an = x[S.GND0 + 2 * k]
        ae = x[S.GND0 + 2 * k + 1]
        sn = pn - an
        se = pe - ae
        nrm = kk * dpen + cc * vd if dpen > 0.0 else 0.0
        if nrm <= 0.0:
            xdot[S.GND0 + 2 * k] = vn + sn / tau
            xdot[S.GND0 + 2 * k + 1] = ve + se / tau
            continue
        fn = -kk * sn - cc * vn
        fe = -kk * se - cc * ve
        flim = mu * nrm
        smag = math.sqrt(sn * sn + se * se)
        if kk * smag > flim and smag > 0.0:
            # sliding: Coulomb force along the spring; the anchor is dragged to the friction limit
            fn = -flim * sn / smag
            fe = -flim * se / smag
            excess = smag - flim / kk
            xdot[S.GND0 + 2 * k] = vn + excess * sn / smag / tau
            xdot[S.GND0 + 2 * k + 1] = ve + excess * se / smag / tau
        else:
            fmag = math.sqrt(fn * fn + fe * fe)
            if fmag > flim:
                fn *= flim / fmag
                fe *= flim / fmag
            xdot[S.GND0 + 2 * k] = 0.0
            xdot[S.GND0 + 2 * k + 1] = 0.0
        fd = -nrm
        # NED -> body: the transpose of C
        bx = c00 * fn + c10 * fe + c20 * fd
        by = c01 * fn + c11 * fe + c21 * fd
        bz = c02 * fn + c12 * fe + c22 * fd
        fxs += bx
        fys += by
        fzs += bz
        mxs += ry * bz - rz * by
        mys += rz * bx - rx * bz
        mzs += rx * by - ry * bx
    diag[D_GND] = fxs
    diag[D_GND + 1] = fys
    diag[D_GND + 2] = fzs
    diag[D_GND + 3] = mxs
    diag[D_GND + 4] = mys
    diag[D_GND + 5] = mzs


@njit
def _rigid_accelerations(p, x, fx, fy, fz, mx, my, mz):
    """Body angular accelerations and the shaft-normal load factor from the total aero loads."""
    pr, qr, rr = x[S.P], x[S.Q], x[S.R]
    ixx, iyy, izz, ixz = p[P.P_IXX], p[P.P_IYY], p[P.P_IZZ], p[P.P_IXZ]
    # I = [[ixx,0,-ixz],[0,iyy,0],[-ixz,0,izz]]; h = I w; tau = M - w x h
    hx = ixx * pr - ixz * rr
    hy = iyy * qr
    hz = -ixz * pr + izz * rr
    tx = mx - (qr * hz - rr * hy)
    ty = my - (rr * hx - pr * hz)
    tz = mz - (pr * hy - qr * hx)
    pd = p[P.P_INV00] * tx + p[P.P_INV02] * tz
    qd = p[P.P_INV11] * ty
    rd = p[P.P_INV20] * tx + p[P.P_INV22] * tz
    # n_H = -z_H . (F_aero / m) / g  (specific force along the shaft, model-notes 2.1)
    n_h = -(-p[P.P_SHAFT_SIN] * fx + p[P.P_SHAFT_COS] * fz) / (p[P.P_MASS] * p[P.P_G])
    return pd, qd, rd, n_h


@njit
def derivatives_core(t, x, u, p, xdot, diag):
    """State derivative ``xdot`` and diagnostics ``diag`` of the full model (see module doc)."""
    _derivatives(t, x, u, p, xdot, diag, True)


@njit
def derivatives_state(t, x, u, p, xdot, diag):
    """:func:`derivatives_core` without the output block: the same ``xdot``, bit for bit.

    ``diag`` is used as work space and receives the per-component loads, but
    not the outputs after them (rotor diagnostics, angles, powers): the
    intermediate Runge-Kutta stages need none of those, and skipping them
    (Euler angles, flow angles, the zeroing and the stores) saves about a
    tenth of an evaluation.
    """
    _derivatives(t, x, u, p, xdot, diag, False)


@njit
def _derivatives(t, x, u, p, xdot, diag, outputs):
    if outputs:
        for i in range(NDIAG_PUBLIC):
            diag[i] = 0.0
    pr, qr, rr = x[S.P], x[S.Q], x[S.R]
    q0, q1, q2, q3 = x[S.Q0], x[S.Q1], x[S.Q2], x[S.Q3]
    nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    e0, e1, e2, e3 = q0 / nq, q1 / nq, q2 / nq, q3 / nq
    rho, _pa, _ta, _sa = atmosphere(-x[S.ZD], p[P.P_DT_ISA])
    if p[P.P_RPM_MODE] > 0.5:
        omega = p[P.P_OMEGA0]
    else:
        omega = x[S.OMEGA]
    # --- air-relative c.g. velocity: V_B minus the wind resolved in body axes, minus the gust
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = dcm_elements(e0, e1, e2, e3)
    wn, we, wd = p[P.P_WIND_N], p[P.P_WIND_E], p[P.P_WIND_D]
    wbu = c00 * wn + c10 * we + c20 * wd
    wbv = c01 * wn + c11 * we + c21 * wd
    wbw = c02 * wn + c12 * we + c22 * wd
    ua, va, wa = x[S.U] - wbu, x[S.V] - wbv, x[S.W] - wbw
    # gusts (optional inputs u[5:11], helidyn.environment.turbulence): the air mass moves with
    # (u_g, v_g, w_g) and rotates with (p_g, q_g, r_g); every component sees its local air
    # velocity (V - V_g) + (omega - omega_g) x r.  The rotor's own flapping keeps the body rates
    # (its inertial terms); the gust gradient across the disk is not modelled.
    pa, qa, ra = pr, qr, rr
    if u.size >= S.NU_GUST:
        ua -= u[S.U_GUST]
        va -= u[S.U_GUST + 1]
        wa -= u[S.U_GUST + 2]
        pa -= u[S.U_GUST + 3]
        qa -= u[S.U_GUST + 4]
        ra -= u[S.U_GUST + 5]
    phi_e = theta_e = psi_e = 0.0
    if outputs or p[P.P_SCAS_ON] > 0.5:         # the SCAS feeds back roll and pitch attitude
        phi_e, theta_e, psi_e = euler_from_quat(q0, q1, q2, q3)
    vair = math.sqrt(ua * ua + va * va + wa * wa)
    # --- Fig. 4 SCAS -> App. H controls -> blade angles
    d_lon, d_col, d_lat, d_ped = scas_controls(x, u, p, vair, theta_e, phi_e, xdot, diag, D_SCAS_WORK)
    theta0, a1s, b1s, theta0_tr = blade_angles(d_lon, d_col, d_lat, d_ped,
                                               p[P.P_C1], p[P.P_C2], p[P.P_C3], p[P.P_C4], p[P.P_C5],
                                               p[P.P_C6], p[P.P_C7], p[P.P_C8], p[P.P_CA1S], p[P.P_CB1S])
    # --- main rotor, first pass (zero angular acceleration, gravity-only load factor)
    gx, gy, gz = gravity_body(e0, e1, e2, e3, p[P.P_G])
    ge = 0.0
    if p[P.P_GE_ON] > 0.5:
        # hub height above flat ground: ground effect on the main-rotor inflow (extension)
        hub_d = x[S.ZD] + c20 * p[P.P_RH_X] + c21 * p[P.P_RH_Y] + c22 * p[P.P_RH_Z]
        hgt = -p[P.P_GROUND_ELEV] - hub_d
        rr_ = p[P.P_MR + 0]
        if hgt > 0.0:
            ge = (rr_ / (4.0 * hgt)) ** 2
            if ge > 0.5:               # clamp: the fit is meant for z > 0.35 R
                ge = 0.5
        else:
            ge = 0.5
    si, ci = p[P.P_SHAFT_SIN], p[P.P_SHAFT_COS]
    n_h0 = (-si * gx + ci * gz) / p[P.P_G]
    omega_tr = p[P.P_TR_GEAR] * omega
    tr_done = ge <= 0.0 and p[P.P_TR_DOWNWASH] < 0.5
    if tr_done:
        # no main-rotor wake at the tail rotor (and no ground effect on the main rotor's inflow law):
        # the two inflows are independent and are solved side by side, so that the processor
        # overlaps their iterations (the same steps as one after the other)
        st_mr = _main_rotor_problem(x, p, rho, omega, ua, va, wa, pa, qa, ra, 0.0, 0.0, 0.0, n_h0, theta0, a1s,
                                    b1s)
        ut, vt, wt = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RTR_X], p[P.P_RTR_Y], p[P.P_RTR_Z])
        st_tr = tail_rotor_inflow_problem(p, rho, omega_tr, ut, vt, wt, pr, rr, theta0_tr, p[P.P_TR_TOP_FWD] > 0.5,
                                          P.P_TR)
        l1, n1, c1, f1, l2, n2, c2, f2 = solve_inflow_pair(st_mr[0], st_mr[1], st_mr[2], st_mr[3],
                                                           st_tr[0], st_tr[1], st_tr[2], st_tr[3])
        main_rotor_loads(p, rho, omega, ci, si, theta0, n_h0, st_mr, l1, n1, c1, f1, diag, P.P_MR, D_MRO)
        tail_rotor_loads(p, theta0_tr, st_tr, l2, n2, c2, f2, diag, P.P_TR, D_TRO)
    else:
        _main_rotor_pass(x, p, rho, omega, ua, va, wa, pa, qa, ra, 0.0, 0.0, 0.0, n_h0, theta0, a1s, b1s, diag,
                         ge)
    vi = diag[D_MRO + MR_VI]
    chi = diag[D_MRO + MR_CHI]
    cbw = diag[D_MRO + MR_COS_BW]          # hub sideslip beta_w (mirrored for a clockwise rotor)
    sbw = diag[D_MRO + MR_SIN_BW]
    pw = p[P.P_PRINTED_WEIGHTS] > 0.5
    # downwash moves the air down along the shaft: velocity relative to the air gains -v along z_H
    # --- tail rotor (T3 with the main-rotor downwash, T4), unless solved above
    if not tr_done:
        kd = downwash_ratio(chi, cbw, sbw, p, P.K_TR0, P.K_TR90, P.K_TR180, pw) * vi
        ut, vt, wt = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RTR_X], p[P.P_RTR_Y], p[P.P_RTR_Z])
        ut += kd * si
        wt -= kd * ci
        tail_rotor(p, rho, omega_tr, ut, vt, wt, pr, rr, theta0_tr, p[P.P_TR_TOP_FWD] > 0.5, diag, P.P_TR, D_TRO)
    _add_load(diag, D_TR, diag[D_TRO + TR_X], diag[D_TRO + TR_Y], diag[D_TRO + TR_Z], diag[D_TRO + TR_L],
              diag[D_TRO + TR_M], diag[D_TRO + TR_N], p[P.P_RTR_X], p[P.P_RTR_Y], p[P.P_RTR_Z])
    # --- horizontal stabilizer (T5/T6)
    kd = p[P.P_HS_KMR] * downwash_ratio(chi, cbw, sbw, p, P.K_HS0, P.K_HS90, P.K_HS180, pw) * vi
    uh, vh, wh = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RHS_X], p[P.P_RHS_Y], p[P.P_RHS_Z])
    fx, fy, fz = horizontal_stabilizer(uh + kd * si, vh, wh - kd * ci, rho, p[P.P_HS_AREA], p[P.P_HS_AR],
                                       p[P.P_HS_CLMAX], p[P.P_HS_ETA], p[P.P_HS_INC], p[P.P_SMOOTH_DRAG] > 0.5)
    _add_load(diag, D_HS, fx, fy, fz, 0.0, 0.0, 0.0, p[P.P_RHS_X], p[P.P_RHS_Y], p[P.P_RHS_Z])
    # --- vertical fin (T7/T8): main-rotor downwash and tail-rotor sidewash
    kd = downwash_ratio(chi, cbw, sbw, p, P.K_VF0, P.K_VF90, P.K_VF180, pw) * vi
    uf, vf, wf = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RVF_X], p[P.P_RVF_Y], p[P.P_RVF_Z])
    fx, fy, fz = vertical_fin(uf + kd * si, vf + p[P.P_VF_KTR] * diag[D_TRO + TR_VI], wf - kd * ci, rho,
                              p[P.P_VF_AREA], p[P.P_VF_AR], p[P.P_VF_SWEEP], p[P.P_VF_CLMAX], p[P.P_VF_ETA],
                              p[P.P_VF_INC], p[P.P_SMOOTH_DRAG] > 0.5)
    _add_load(diag, D_VF, fx, fy, fz, 0.0, 0.0, 0.0, p[P.P_RVF_X], p[P.P_RVF_Y], p[P.P_RVF_Z])
    # --- fuselage (T9/T10)
    kd = downwash_ratio(chi, cbw, sbw, p, P.K_FUS, P.K_FUS, P.K_FUS, pw) * vi
    ufu, vfu, wfu = _point_velocity(ua, va, wa, pa, qa, ra, p[P.P_RF_X], p[P.P_RF_Y], p[P.P_RF_Z])
    fl = fuselage_loads(ufu + kd * si, vfu, wfu - kd * ci, rho, p[P.P_D1], p[P.P_D2], p[P.P_D3], p[P.P_D4],
                        p[P.P_D5], p[P.P_D6], p[P.P_XL0], p[P.P_XL1], p[P.P_Y1], p[P.P_YL1], p[P.P_YL2],
                        p[P.P_XM1], p[P.P_XM2], p[P.P_XM3], p[P.P_XN1], p[P.P_XN2], p[P.P_LAT_SIGN])
    _add_load(diag, D_FUS, fl[0], fl[1], fl[2], fl[3], fl[4], fl[5], p[P.P_RF_X], p[P.P_RF_Y], p[P.P_RF_Z])
    # --- ground contact (extension): spring-damper skid points with regularized Coulomb friction
    for k in range(6):
        diag[D_GND + k] = 0.0
    for k in range(8):
        xdot[S.GND0 + k] = 0.0
    if p[P.P_GROUND_ON] > 0.5:
        _ground_loads(x, p, c00, c01, c02, c10, c11, c12, c20, c21, c22, diag, xdot)
    # --- main rotor pass 2 with the accelerations the pass-1 loads produce
    _add_main_rotor_load(diag, p)
    pd, qd, rd, n_h = _rigid_accelerations(p, x, _load_sum(diag, 0), _load_sum(diag, 1), _load_sum(diag, 2),
                                           _load_sum(diag, 3), _load_sum(diag, 4), _load_sum(diag, 5))
    if p[P.P_MR + RP_TEETER] > 0.5:
        # teetering rotor: its loads and inflow do not depend on these accelerations, and the
        # flapping accelerations depend on them linearly: add the change (the second pass in closed form)
        _da0, da1, db1 = flap_acceleration_increment(p, pd, qd, rd, n_h - n_h0, ci, si, P.P_MR)
        diag[D_MRO + MR_A1SDD] += da1
        diag[D_MRO + MR_B1SDD] += db1
    else:
        _main_rotor_pass(x, p, rho, omega, ua, va, wa, pa, qa, ra, pd, qd, rd, n_h, theta0, a1s, b1s, diag, ge)
        _add_main_rotor_load(diag, p)
    for k in range(6):
        diag[D_TOTAL + k] = _load_sum(diag, k)
    fx, fy, fz = diag[D_TOTAL], diag[D_TOTAL + 1], diag[D_TOTAL + 2]
    m = p[P.P_MASS]
    diag[D_GRAV] = m * gx
    diag[D_GRAV + 1] = m * gy
    diag[D_GRAV + 2] = m * gz
    # --- rigid body (model-notes 8.1)
    u_, v_, w_ = x[S.U], x[S.V], x[S.W]
    xdot[S.U] = fx / m + gx - (qr * w_ - rr * v_)
    xdot[S.V] = fy / m + gy - (rr * u_ - pr * w_)
    xdot[S.W] = fz / m + gz - (pr * v_ - qr * u_)
    if p[P.P_MR + RP_TEETER] < 0.5:     # teetering: the loads are those of pass 1, and so are pd, qd, rd
        pd, qd, rd, _nh = _rigid_accelerations(p, x, fx, fy, fz, diag[D_TOTAL + 3], diag[D_TOTAL + 4],
                                               diag[D_TOTAL + 5])
    xdot[S.P] = pd
    xdot[S.Q] = qd
    xdot[S.R] = rd
    kq = 1.0 - nq * nq
    xdot[S.Q0] = 0.5 * (-q1 * pr - q2 * qr - q3 * rr) + kq * q0
    xdot[S.Q1] = 0.5 * (q0 * pr + q2 * rr - q3 * qr) + kq * q1
    xdot[S.Q2] = 0.5 * (q0 * qr - q1 * rr + q3 * pr) + kq * q2
    xdot[S.Q3] = 0.5 * (q0 * rr + q1 * qr - q2 * pr) + kq * q3
    xdot[S.XN] = c00 * u_ + c01 * v_ + c02 * w_
    xdot[S.YE] = c10 * u_ + c11 * v_ + c12 * w_
    xdot[S.ZD] = c20 * u_ + c21 * v_ + c22 * w_
    # --- flapping (App. C): first-order form of the second-order equations
    teeter = p[P.P_MR + RP_TEETER] > 0.5
    xdot[S.A0] = 0.0 if teeter else x[S.A0DOT]
    xdot[S.A0DOT] = 0.0 if teeter else diag[D_MRO + MR_A0DD]
    xdot[S.A1S] = x[S.A1SDOT]
    xdot[S.B1S] = x[S.B1SDOT]
    xdot[S.A1SDOT] = diag[D_MRO + MR_A1SDD]
    xdot[S.B1SDOT] = diag[D_MRO + MR_B1SDD]
    # --- rotor speed and engine (App. G)
    q_req = diag[D_MRO + MR_Q] + p[P.P_TR_GEAR] * diag[D_TRO + TR_Q]
    if p[P.P_RPM_MODE] > 0.5:
        xdot[S.OMEGA] = 0.0
        xdot[S.PGAS] = 0.0
        xdot[S.THROTTLE] = 0.0
        xdot[S.GOVINT] = 0.0
        omega_dot = 0.0
    else:
        od, pgd, xtd, gid = engine_derivatives(omega, p[P.P_OMEGA0], x[S.PGAS], x[S.THROTTLE], x[S.GOVINT],
                                               q_req, u[S.U_THROTTLE], p[P.P_J], p[P.P_KE], p[P.P_TAU_E],
                                               p[P.P_TAU_T], p[P.P_G1], p[P.P_G2], p[P.P_G3], p[P.P_PE0],
                                               p[P.P_PMAX])
        xdot[S.OMEGA] = od
        xdot[S.PGAS] = pgd
        xdot[S.THROTTLE] = xtd
        xdot[S.GOVINT] = gid
        omega_dot = od
    # --- outputs (not needed for the state derivative)
    if not outputs:
        return
    p_e = engine_power(x[S.PGAS], x[S.THROTTLE], p[P.P_PMAX])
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
    diag[D_NZ] = -fz / (m * p[P.P_G])
    diag[D_P_MR] = diag[D_MRO + MR_Q] * omega / HP
    diag[D_P_TR] = diag[D_TRO + TR_Q] * omega_tr / HP
    diag[D_P_REQ] = q_req * omega / HP
    diag[D_Q_E] = HP * p_e / omega
    diag[D_P_E] = p_e
    diag[D_OMEGA_DOT] = omega_dot
    diag[D_PHI] = phi_e
    diag[D_THETA] = theta_e
    diag[D_PSI] = psi_e
    diag[D_WIND_U] = wbu
    diag[D_WIND_V] = wbv
    diag[D_WIND_W] = wbw


class Helicopter:
    """A configured helicopter: the aircraft, its parameter vector and the model functions.

    >>> heli = Helicopter()                       # built-in AH-1G
    >>> x = heli.state(altitude=1000.0)
    >>> xdot = heli.derivatives(0.0, x, heli.controls(col=4.5))

    ``rpm_mode="constant"`` holds rotor speed (9-DOF); ``wind_ned`` is the
    steady wind (ft/s, velocity of the air mass); ``temperature_deviation``
    deg R from ISA.
    """

    def __init__(self, aircraft=None, *, rpm_mode="governed", wind_ned=(0.0, 0.0, 0.0),
                 temperature_deviation=0.0, coriolis_hub_moments=False, smooth_drag=False,
                 printed_downwash_weights=False, ground_contact=False, ground_effect=False, ground_elevation=0.0,
                 scas=None, p=None):
        from helidyn.config.loader import Aircraft, load_aircraft
        from helidyn.model.scas import ScasConfig, load_scas

        if aircraft is None or not isinstance(aircraft, Aircraft):
            aircraft = load_aircraft(aircraft)
        self.aircraft = aircraft
        self.options = dict(rpm_mode=rpm_mode, wind_ned=tuple(wind_ned),
                            temperature_deviation=temperature_deviation,
                            coriolis_hub_moments=coriolis_hub_moments, smooth_drag=smooth_drag,
                            printed_downwash_weights=printed_downwash_weights, ground_contact=ground_contact,
                            ground_effect=ground_effect, ground_elevation=ground_elevation)
        if scas is not None and not isinstance(scas, ScasConfig):
            scas = load_scas(scas)
        self.scas = scas
        if p is None:
            p = P.build_parameters(aircraft, **self.options)
            if scas is not None:
                p = scas.apply(p, engaged=True)
        self.p = np.array(p, dtype=float)
        self._diag = np.empty(NDIAG)

    # ---- construction helpers
    def with_parameters(self, p):
        """A copy sharing the aircraft, options and SCAS but with another parameter vector."""
        return Helicopter(self.aircraft, p=p, scas=self.scas, **self.options)

    @property
    def scas_engaged(self):
        return self.scas is not None and self.p[P.P_SCAS_ON] > 0.5

    def engage_scas(self, on=True, axes=None):
        """Switch the SCAS on/off (all axes, or per axis: ``axes={"ped": False}``), in place.

        Takes effect at the next derivative evaluation (run-time switching).
        """
        if self.scas is None:
            raise ValueError("this helicopter has no SCAS configuration (Helicopter(scas=...))")
        self.p[P.P_SCAS_ON] = 1.0 if on else 0.0
        from helidyn.model.scas import CONTROLS
        for name, flag in (axes or {}).items():
            if name not in CONTROLS:
                raise ValueError(f"unknown SCAS axis {name!r}; axes are {', '.join(CONTROLS)}")
            self.p[P.P_SCAS_AXIS + CONTROLS.index(name)] = 1.0 if flag else 0.0
        return self

    def state(self, *, u=0.0, v=0.0, w=0.0, p=0.0, q=0.0, r=0.0, phi=0.0, theta=0.0, psi=0.0,
              x_n=0.0, y_e=0.0, altitude=0.0, a1s=0.0, b1s=0.0, omega=None, p_gas=None):
        """A full state vector from named values (Euler angles in rad, altitude ft)."""
        from helidyn.model.rigid_body import quat_from_euler

        x = np.zeros(S.NX)
        x[S.U], x[S.V], x[S.W], x[S.P], x[S.Q], x[S.R] = u, v, w, p, q, r
        x[S.Q0:S.Q3 + 1] = quat_from_euler(phi, theta, psi)
        x[S.XN], x[S.YE], x[S.ZD] = x_n, y_e, -altitude
        x[S.A0] = self.aircraft.main_rotor.precone
        x[S.A1S], x[S.B1S] = a1s, b1s
        x[S.OMEGA] = self.aircraft.main_rotor.omega if omega is None else omega
        x[S.PGAS] = self.p[P.P_PE0] if p_gas is None else p_gas
        x[S.THROTTLE] = 1.0
        self.reset_ground_anchors(x)
        return x

    def reset_ground_anchors(self, x):
        """Put the skid friction anchors under the contact points (no initial friction spring), in place."""
        from helidyn.model.rigid_body import dcm_body_to_ned

        c = dcm_body_to_ned(*(x[S.Q0:S.Q3 + 1] / np.linalg.norm(x[S.Q0:S.Q3 + 1])))
        for k in range(4):
            r = self.p[P.P_CP0_X + 3 * k:P.P_CP0_X + 3 * k + 3]
            pos = c @ r
            x[S.GND0 + 2 * k] = x[S.XN] + pos[0]
            x[S.GND0 + 2 * k + 1] = x[S.YE] + pos[1]
        return x

    @staticmethod
    def controls(lon=0.0, col=0.0, lat=0.0, ped=0.0, throttle=1.0):
        """Control vector (in; internal zero convention, see helidyn.model.controls)."""
        return np.array([lon, col, lat, ped, throttle], dtype=float)

    # ---- model evaluation
    def derivatives(self, t, x, u):
        """State derivative (a new array) for the integrators."""
        xd = np.empty(S.NX)
        derivatives_state(t, np.asarray(x, dtype=float), np.asarray(u, dtype=float), self.p, xd, self._diag)
        return xd

    def evaluate(self, x, u, t=0.0):
        """``(xdot, diag)`` as new arrays."""
        xd = np.empty(S.NX)
        dg = np.empty(NDIAG)
        derivatives_core(t, np.asarray(x, dtype=float), np.asarray(u, dtype=float), self.p, xd, dg)
        return xd, dg

    def outputs(self, x, u, t=0.0):
        """Diagnostics as a ``{name: value}`` dict (see DIAG_NAMES)."""
        _, dg = self.evaluate(x, u, t)
        return dict(zip(DIAG_NAMES, (float(v) for v in dg)))

    def breakdown(self, x, u, t=0.0):
        """Per-component body-axis forces (lb) and moments about the c.g. (lb ft)."""
        _, dg = self.evaluate(x, u, t)
        out = {}
        for k, name in enumerate(COMPONENTS + ("total",)):
            out[name] = tuple(float(v) for v in dg[6 * k:6 * k + 6])
        return out
