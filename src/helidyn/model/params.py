"""The model parameter vector: configuration -> one float array for the compiled core.

:func:`build_parameters` turns a validated :class:`~helidyn.config.loader.Aircraft`
(plus run options) into a flat ``float64`` array indexed by the ``P_*``
constants below.  Everything the derivative function needs is computed here,
once: positions from the c.g. in ft, the inertia tensor and its inverse, the
rotor parameter blocks, the gearing constants C1..C4 of the cyclic phasing,
and the operating point (governed rotor speed, trim engine power).

Keeping the core's inputs in one array lets the same compiled function run
any aircraft and lets a batch of helicopters be a 2-D array.
"""
from __future__ import annotations

import math

import numpy as np

from helidyn.units import G0
from helidyn.model.controls import cyclic_phasing
from helidyn.model.rotor import NRP, rotor_parameters

_names = [
    # mass and inertia
    "MASS", "G", "IXX", "IYY", "IZZ", "IXZ",
    "INV00", "INV02", "INV11", "INV20", "INV22",
    # positions from the c.g., body axes, ft
    "RH_X", "RH_Y", "RH_Z", "RTR_X", "RTR_Y", "RTR_Z", "RHS_X", "RHS_Y", "RHS_Z",
    "RVF_X", "RVF_Y", "RVF_Z", "RF_X", "RF_Y", "RF_Z",
    # main rotor
    "SHAFT_TILT", "SHAFT_COS", "SHAFT_SIN", "OMEGA0", "MR_CW",
    # tail rotor
    "TR_GEAR", "TR_TOP_FWD", "TR_DOWNWASH",
    # horizontal stabilizer, vertical fin
    "HS_AREA", "HS_AR", "HS_CLMAX", "HS_ETA", "HS_INC", "HS_KMR",
    "VF_AREA", "VF_AR", "VF_SWEEP", "VF_CLMAX", "VF_ETA", "VF_INC", "VF_KTR", "SMOOTH_DRAG",
    # fuselage
    "D1", "D2", "D3", "D4", "D5", "D6", "XL0", "XL1", "Y1", "YL1", "YL2", "XM1", "XM2", "XM3",
    "XN1", "XN2", "LAT_SIGN",
    # controls: gearing/rigging
    "C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "CA1S", "CB1S",
    # engine / governor
    "J", "KE", "TAU_E", "TAU_T", "G1", "G2", "G3", "PMAX", "PE0", "RPM_MODE",
    # environment
    "DT_ISA", "WIND_N", "WIND_E", "WIND_D",
    # options
    "PRINTED_WEIGHTS",
    # ground (extensions for piloted flight: skid contact, ground effect)
    "GROUND_ON", "GE_ON", "GROUND_ELEV", "GEAR_K", "GEAR_C", "GEAR_MU", "GEAR_V0",
    "CP0_X", "CP0_Y", "CP0_Z", "CP1_X", "CP1_Y", "CP1_Z", "CP2_X", "CP2_Y", "CP2_Z", "CP3_X", "CP3_Y", "CP3_Z",
]
# one index per name above (test_params.py checks the two lists agree)
(P_MASS, P_G, P_IXX, P_IYY, P_IZZ, P_IXZ, P_INV00, P_INV02, P_INV11, P_INV20, P_INV22, P_RH_X,
 P_RH_Y, P_RH_Z, P_RTR_X, P_RTR_Y, P_RTR_Z, P_RHS_X, P_RHS_Y, P_RHS_Z, P_RVF_X, P_RVF_Y, P_RVF_Z,
 P_RF_X, P_RF_Y, P_RF_Z, P_SHAFT_TILT, P_SHAFT_COS, P_SHAFT_SIN, P_OMEGA0, P_MR_CW, P_TR_GEAR, P_TR_TOP_FWD,
 P_TR_DOWNWASH, P_HS_AREA,
 P_HS_AR, P_HS_CLMAX, P_HS_ETA, P_HS_INC, P_HS_KMR, P_VF_AREA, P_VF_AR, P_VF_SWEEP, P_VF_CLMAX,
 P_VF_ETA, P_VF_INC, P_VF_KTR, P_SMOOTH_DRAG, P_D1, P_D2, P_D3, P_D4, P_D5, P_D6, P_XL0, P_XL1,
 P_Y1, P_YL1, P_YL2, P_XM1, P_XM2, P_XM3, P_XN1, P_XN2, P_LAT_SIGN, P_C1, P_C2, P_C3, P_C4, P_C5,
 P_C6, P_C7, P_C8, P_CA1S, P_CB1S, P_J, P_KE, P_TAU_E, P_TAU_T, P_G1, P_G2, P_G3, P_PMAX, P_PE0,
 P_RPM_MODE, P_DT_ISA, P_WIND_N, P_WIND_E, P_WIND_D, P_PRINTED_WEIGHTS, P_GROUND_ON, P_GE_ON,
 P_GROUND_ELEV, P_GEAR_K, P_GEAR_C, P_GEAR_MU, P_GEAR_V0, P_CP0_X, P_CP0_Y, P_CP0_Z, P_CP1_X,
 P_CP1_Y, P_CP1_Z, P_CP2_X, P_CP2_Y, P_CP2_Z, P_CP3_X, P_CP3_Y, P_CP3_Z) = range(109)
P_MR = len(_names)                 # main-rotor parameter block (rotor.RP_* layout)
P_TR = P_MR + NRP                  # tail-rotor block
P_K = P_TR + NRP                   # downwash cubics: fuselage, HS 0/90/180, TR 0/90/180, VF 0/90/180
K_FUS, K_HS0, K_HS90, K_HS180, K_TR0, K_TR90, K_TR180, K_VF0, K_VF90, K_VF180 = (
    P_K + 4 * i for i in range(10))
# SCAS block (helidyn.model.scas): engage flags, gain schedule, limits, filters, reference state
SCAS_MAX_BREAKPOINTS = 8
P_SCAS = P_K + 40
P_SCAS_ON = P_SCAS                       # 1 engaged
P_SCAS_AXIS = P_SCAS + 1                 # 4 per-axis engage flags (lon, col, lat, ped)
P_SCAS_NSCHED = P_SCAS + 5               # number of schedule breakpoints (>= 1)
P_SCAS_SX = P_SCAS + 6                   # breakpoints of the schedule variable (airspeed, ft/s)
P_SCAS_KFF = P_SCAS_SX + SCAS_MAX_BREAKPOINTS            # per breakpoint a 4x4 matrix (row = control)
P_SCAS_KFB = P_SCAS_KFF + 16 * SCAS_MAX_BREAKPOINTS      # per breakpoint a 4x8 matrix
P_SCAS_AUTH = P_SCAS_KFB + 32 * SCAS_MAX_BREAKPOINTS     # 4 authority limits (in, each side)
P_SCAS_TAU_ACT = P_SCAS_AUTH + 4                         # 4 actuator time constants (s; 0: none)
P_SCAS_TAU_WO = P_SCAS_TAU_ACT + 4                       # 8 washout time constants (s; 0: none)
P_SCAS_XREF = P_SCAS_TAU_WO + 8                          # 8 reference values (u w q theta v p phi r)
NP = P_SCAS_XREF + 8
PARAM_NAMES = tuple(_names)

RPM_GOVERNED, RPM_CONSTANT = 0.0, 1.0


def build_parameters(ac, *, rpm_mode="governed", temperature_deviation=0.0, wind_ned=(0.0, 0.0, 0.0),
                     coriolis_hub_moments=False, smooth_drag=False, printed_downwash_weights=False,
                     ground_contact=False, ground_effect=False, ground_elevation=0.0):
    """The model parameter vector of an aircraft, with run options.

    ``rpm_mode``: ``"governed"`` (10-DOF, App. G) or ``"constant"`` (rotor
    speed held at its nominal value, the classic 9-DOF model).
    ``temperature_deviation`` deg R from ISA.  ``wind_ned`` the steady wind
    velocity (ft/s, the velocity *of the air*, north-east-down).
    """
    if rpm_mode not in ("governed", "constant"):
        raise ValueError(f"rpm_mode {rpm_mode!r}: allowed 'governed' or 'constant'")
    p = np.zeros(NP)
    g = globals()
    d = ac.derived
    m = ac.mass
    mr, tr = ac.main_rotor, ac.tail_rotor
    hs, vf, fu, c, e, itf = (ac.horizontal_stabilizer, ac.vertical_fin, ac.fuselage, ac.controls,
                             ac.engine, ac.interference)

    def put(name, value):
        p[g["P_" + name]] = value

    put("MASS", d.mass)
    put("G", G0)
    inertia = np.array([[m.ixx, 0.0, -m.ixz], [0.0, m.iyy, 0.0], [-m.ixz, 0.0, m.izz]])
    inv = np.linalg.inv(inertia)
    for name, v in (("IXX", m.ixx), ("IYY", m.iyy), ("IZZ", m.izz), ("IXZ", m.ixz),
                    ("INV00", inv[0, 0]), ("INV02", inv[0, 2]), ("INV11", inv[1, 1]),
                    ("INV20", inv[2, 0]), ("INV22", inv[2, 2])):
        put(name, v)
    for prefix, r in (("RH", d.r_hub), ("RTR", d.r_tr), ("RHS", d.r_hs), ("RVF", d.r_vf), ("RF", d.r_fus)):
        put(prefix + "_X", r[0])
        put(prefix + "_Y", r[1])
        put(prefix + "_Z", r[2])
    teeter = mr.type == "teetering"
    p[P_MR:P_MR + NRP] = rotor_parameters(
        mr.radius, mr.lift_slope, mr.solidity, mr.blades, mr.chord, 0.0 if teeter else mr.hinge_offset,
        mr.flap_inertia, mr.weight_moment, 0.0 if teeter else mr.flap_spring, mr.pitch_flap_coupling,
        mr.twist, mr.precone, teeter, mr.blade_mass, coriolis_hub_moments, G0)
    p[P_TR:P_TR + NRP] = rotor_parameters(
        tr.radius, tr.lift_slope, tr.solidity, tr.blades, tr.chord, 0.0, d.tr_flap_inertia, 0.0, 0.0,
        tr.pitch_flap_coupling, tr.twist, tr.precone, True, 0.0, False, G0)
    put("SHAFT_TILT", mr.shaft_tilt)
    put("SHAFT_COS", math.cos(mr.shaft_tilt))     # used by the core (no trigonometry per call)
    put("SHAFT_SIN", math.sin(mr.shaft_tilt))
    put("OMEGA0", mr.omega)
    put("MR_CW", 1.0 if mr.rotation == "cw" else 0.0)
    put("TR_GEAR", d.tr_gear_ratio)
    put("TR_TOP_FWD", 1.0 if tr.rotation == "top_forward" else 0.0)
    for name, v in (("HS_AREA", hs.area), ("HS_AR", hs.aspect_ratio), ("HS_CLMAX", hs.cl_max),
                    ("HS_ETA", hs.eta), ("HS_INC", hs.incidence), ("HS_KMR", hs.k_mr),
                    ("VF_AREA", vf.area), ("VF_AR", vf.aspect_ratio), ("VF_SWEEP", vf.sweep),
                    ("VF_CLMAX", vf.cl_max), ("VF_ETA", vf.eta), ("VF_INC", vf.incidence),
                    ("VF_KTR", vf.k_tr), ("SMOOTH_DRAG", 1.0 if smooth_drag else 0.0)):
        put(name, v)
    for name in ("D1", "D2", "D3", "D4", "D5", "D6", "XL0", "XL1", "Y1", "YL1", "YL2", "XM1", "XM2",
                 "XM3", "XN1", "XN2"):
        put(name, getattr(fu, name))
    put("LAT_SIGN", fu.lateral_sign)
    c1, c2, c3, c4 = cyclic_phasing(ac)
    for name, v in (("C1", c1), ("C2", c2), ("C3", c3), ("C4", c4), ("C5", c.C5), ("C6", c.C6),
                    ("C7", c.C7), ("C8", c.C8), ("CA1S", c.CA1S), ("CB1S", c.CB1S)):
        put(name, v)
    for name, v in (("J", e.polar_inertia), ("KE", e.gain), ("TAU_E", e.tau_engine),
                    ("TAU_T", e.tau_throttle), ("G1", e.G1), ("G2", e.G2), ("G3", e.G3),
                    ("PMAX", e.power_max)):
        put(name, v)
    put("PE0", 0.0)
    put("RPM_MODE", RPM_GOVERNED if rpm_mode == "governed" else RPM_CONSTANT)
    put("PRINTED_WEIGHTS", 1.0 if printed_downwash_weights else 0.0)
    lg = ac.landing_gear
    if ground_contact and lg.stiffness <= 0.0:
        raise ValueError(f"{ac.source_file}: ground contact needs a [landing_gear] section with stiffness > 0")
    put("GROUND_ON", 1.0 if ground_contact else 0.0)
    put("GE_ON", 1.0 if ground_effect else 0.0)
    put("GROUND_ELEV", ground_elevation)
    put("GEAR_K", lg.stiffness)
    put("GEAR_C", lg.damping)
    put("GEAR_MU", lg.friction)
    put("GEAR_V0", lg.friction_speed)
    for k, r in enumerate(d.r_contacts):
        put(f"CP{k}_X", r[0])
        put(f"CP{k}_Y", r[1])
        put(f"CP{k}_Z", r[2])
    put("DT_ISA", temperature_deviation)
    put("WIND_N", wind_ned[0])
    put("WIND_E", wind_ned[1])
    put("WIND_D", wind_ned[2])
    for off, vec in ((K_FUS, itf.fuselage_downwash), (K_HS0, itf.hs_downwash_0), (K_HS90, itf.hs_downwash_90),
                     (K_HS180, itf.hs_downwash_180), (K_TR0, itf.tr_downwash_0), (K_TR90, itf.tr_downwash_90),
                     (K_TR180, itf.tr_downwash_180), (K_VF0, itf.vf_downwash_0), (K_VF90, itf.vf_downwash_90),
                     (K_VF180, itf.vf_downwash_180)):
        p[off:off + 4] = vec
    # main-rotor downwash at the tail rotor at all? (without it the two rotors' inflows are independent)
    put("TR_DOWNWASH", 1.0 if np.any(p[K_TR0:K_TR180 + 4] != 0.0) else 0.0)
    p[P_SCAS_NSCHED] = 1.0                  # no SCAS: one breakpoint with zero gains
    p[P_SCAS_AUTH:P_SCAS_AUTH + 4] = np.inf
    return p
