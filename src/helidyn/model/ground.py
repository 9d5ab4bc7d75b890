"""Ground contact and ground effect: extensions of the paper's model for piloted flight from the ground.

Neither is in TM-84281 (its model is for flight away from the ground); both are listed among the
deviations in docs/model.md.  Skid contact: four contact points with a vertical spring-damper and
elasto-plastic (stick-slip) friction.  Ground effect: the main rotor's inflow is reduced by the
image-rotor factor ``(R / 4 z)^2`` of Cheeseman and Bennett, clamped where the fit ends.
"""

from __future__ import annotations

import math

from helidyn._jit import njit
from helidyn.model.indices import (
    D_GND,
    P_CP0_X,
    P_CP0_Y,
    P_CP0_Z,
    P_GEAR_C,
    P_GEAR_K,
    P_GEAR_MU,
    P_GROUND_ELEV,
    P_MR,
    P_RH_X,
    P_RH_Y,
    P_RH_Z,
    RP_R,
    X_GND0,
    X_P,
    X_Q,
    X_R,
    X_U,
    X_V,
    X_W,
    X_XN,
    X_YE,
    X_ZD,
)


@njit(inline="always")
def ground_effect_factor(x, prm, c20, c21, c22):
    """The inflow reduction ``(R / 4 z)^2`` at the hub height ``z`` above flat ground (clamped at 0.5).

    ``c20, c21, c22``: the last row of the body-to-NED direction-cosine matrix.
    """
    hub_d = x[X_ZD] + c20 * prm[P_RH_X] + c21 * prm[P_RH_Y] + c22 * prm[P_RH_Z]
    hgt = -prm[P_GROUND_ELEV] - hub_d
    radius = prm[P_MR + RP_R]
    if hgt > 0.0:
        ge = (radius / (4.0 * hgt)) ** 2
        if ge > 0.5:  # clamp: the fit is meant for z > 0.35 R
            ge = 0.5
    else:
        ge = 0.5
    return ge


@njit
def skid_contact_loads(x, prm, c00, c01, c02, c10, c11, c12, c20, c21, c22, diag, xdot):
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
    pr, qr, rr = x[X_P], x[X_Q], x[X_R]
    zg = -prm[P_GROUND_ELEV]
    kk, cc, mu = prm[P_GEAR_K], prm[P_GEAR_C], prm[P_GEAR_MU]
    tau = 0.02  # s, anchor relaxation (out of contact, and while sliding)
    fxs = fys = fzs = mxs = mys = mzs = 0.0
    for k in range(4):
        rx = prm[P_CP0_X + 3 * k]
        ry = prm[P_CP0_Y + 3 * k]
        rz = prm[P_CP0_Z + 3 * k]
        pn = x[X_XN] + c00 * rx + c01 * ry + c02 * rz
        pe = x[X_YE] + c10 * rx + c11 * ry + c12 * rz
        dpen = x[X_ZD] + c20 * rx + c21 * ry + c22 * rz - zg
        vbx = x[X_U] + qr * rz - rr * ry
        vby = x[X_V] + rr * rx - pr * rz
        vbz = x[X_W] + pr * ry - qr * rx
        vn = c00 * vbx + c01 * vby + c02 * vbz
        ve = c10 * vbx + c11 * vby + c12 * vbz
        vd = c20 * vbx + c21 * vby + c22 * vbz
        an = x[X_GND0 + 2 * k]
        ae = x[X_GND0 + 2 * k + 1]
        sn = pn - an
        se = pe - ae
        nrm = kk * dpen + cc * vd if dpen > 0.0 else 0.0
        if nrm <= 0.0:
            xdot[X_GND0 + 2 * k] = vn + sn / tau
            xdot[X_GND0 + 2 * k + 1] = ve + se / tau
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
            xdot[X_GND0 + 2 * k] = vn + excess * sn / smag / tau
            xdot[X_GND0 + 2 * k + 1] = ve + excess * se / smag / tau
        else:
            fmag = math.sqrt(fn * fn + fe * fe)
            if fmag > flim:
                fn *= flim / fmag
                fe *= flim / fmag
            xdot[X_GND0 + 2 * k] = 0.0
            xdot[X_GND0 + 2 * k + 1] = 0.0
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
