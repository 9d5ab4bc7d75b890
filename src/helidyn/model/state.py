"""The helicopter state vector, named once.

Nothing else in helidyn hard-codes a state index: use the constants below
(plain module-level integers, so the compiled core can use them) or the
name-based helpers.

Layout (internal units):

==  =========  ==========  =====================================================
 #  name       unit        meaning
==  =========  ==========  =====================================================
 0  u          ft/s        body x velocity relative to the Earth
 1  v          ft/s        body y velocity
 2  w          ft/s        body z velocity
 3  p          rad/s       roll rate
 4  q          rad/s       pitch rate
 5  r          rad/s       yaw rate
 6  q0..q3     -           attitude quaternion (body to NED, scalar first)
10  x_n        ft          north position
11  y_e        ft          east position
12  z_d        ft          down position (altitude = -z_d above the origin at sea level)
13  a0         rad         coning (teetering rotor: held at the precone, derivative 0)
14  a1s        rad         longitudinal flapping, hub-body axes (aft tilt positive)
15  b1s        rad         lateral flapping, hub-body axes (tilt toward psi = 90 deg positive)
16  a0_dot     rad/s       coning rate
17  a1s_dot    rad/s
18  b1s_dot    rad/s
19  omega      rad/s       main-rotor speed (App. G rotor-speed degree of freedom)
20  p_gas      hp          gas-generator power (engine lag state)
21  throttle   -           throttle state x_T (1 = normal, 0 = engine off)
22  gov_int    rad         governor integrator: integral of the rotor-speed error
23  act_lon    in          SCAS actuator output, longitudinal cyclic (then col, lat, ped: 24-26)
27  wo_u       (state)     SCAS washout filter states, one per fed-back state
                           (u, w, q, theta, v, p, phi, r: 27-34), in that state's unit
35  gnd_n_fl   ft          skid friction anchors (north, east) of the contact points front
                           left, front right, rear left, rear right (35-42): ground contact only
==  =========  ==========  =====================================================

The SCAS states (Fig. 4 of the paper with the usual actuator and washout
additions) have zero derivative when the SCAS is not engaged.

Controls vector ``u``: the four cockpit controls (in) and the throttle switch;
optionally followed by the six gust components (air-mass velocity in body
axes, ft/s, and air-mass rotation rates, rad/s; helidyn.environment.turbulence), which
the derivative function reads when ``u`` has 11 entries.
"""
from __future__ import annotations

import numpy as np

U, V, W, P, Q, R = 0, 1, 2, 3, 4, 5
Q0, Q1, Q2, Q3 = 6, 7, 8, 9
XN, YE, ZD = 10, 11, 12
A0, A1S, B1S, A0DOT, A1SDOT, B1SDOT = 13, 14, 15, 16, 17, 18
OMEGA = 19
PGAS, THROTTLE, GOVINT = 20, 21, 22
ACT0 = 23            # 4 SCAS actuator states: lon, col, lat, ped
WO0 = 27             # 8 SCAS washout states: u, w, q, theta, v, p, phi, r
GND0 = 35            # 8 skid friction anchors: north, east (ft) of the 4 contact points
NX = 43
CONTACTS = ("fl", "fr", "rl", "rr")

FEEDBACK_STATES = ("u", "w", "q", "theta", "v", "p", "phi", "r")   # App. I order, used by the SCAS
FEEDBACK_UNITS = ("ft/s", "ft/s", "rad/s", "rad", "ft/s", "rad/s", "rad", "rad/s")
NAMES = (("u", "v", "w", "p", "q", "r", "q0", "q1", "q2", "q3", "x_n", "y_e", "z_d",
          "a0", "a1s", "b1s", "a0_dot", "a1s_dot", "b1s_dot", "omega", "p_gas", "throttle", "gov_int",
          "act_lon", "act_col", "act_lat", "act_ped") + tuple("wo_" + n for n in FEEDBACK_STATES)
         + tuple(f"gnd_{a}_{c}" for c in CONTACTS for a in ("n", "e")))
UNITS = ("ft/s", "ft/s", "ft/s", "rad/s", "rad/s", "rad/s", "-", "-", "-", "-", "ft", "ft", "ft",
         "rad", "rad", "rad", "rad/s", "rad/s", "rad/s", "rad/s", "hp", "-", "rad",
         "in", "in", "in", "in") + FEEDBACK_UNITS + ("ft",) * 8
INDEX = {n: i for i, n in enumerate(NAMES)}

# Limits beyond which a simulation is declared divergent ("runaway"): far outside
# anything a helicopter can fly, so they only catch numerical blow-up.
RUNAWAY = {
    "u": 1000.0, "v": 1000.0, "w": 1000.0,       # ft/s (about 590 kt)
    "p": 20.0, "q": 20.0, "r": 20.0,             # rad/s (over 1100 deg/s)
    "a0": 1.0, "a1s": 1.0, "b1s": 1.0,           # rad: flapping of 57 deg means the model is broken
    "a0_dot": 200.0, "a1s_dot": 200.0, "b1s_dot": 200.0,
    "omega": 1.0e3, "p_gas": 1.0e5,
}
RUNAWAY_LIMITS = np.full(NX, np.inf)
for _n, _v in RUNAWAY.items():
    RUNAWAY_LIMITS[INDEX[_n]] = _v

# Controls vector: cockpit displacements (in) in the order of App. I, then the
# throttle switch.
U_LON, U_COL, U_LAT, U_PED, U_THROTTLE = 0, 1, 2, 3, 4
NU = 5
CONTROL_NAMES = ("lon", "col", "lat", "ped", "throttle")
CONTROL_UNITS = ("in", "in", "in", "in", "-")
U_GUST = 5           # optional gust inputs u_g, v_g, w_g, p_g, q_g, r_g
NU_GUST = 11
GUST_NAMES = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")
GUST_UNITS = ("ft/s", "ft/s", "ft/s", "rad/s", "rad/s", "rad/s")


def index(name: str) -> int:
    """Index of a state by name (raises KeyError listing the names)."""
    try:
        return INDEX[name]
    except KeyError:
        raise KeyError(f"unknown state {name!r}; states are: {', '.join(NAMES)}") from None


def to_dict(x) -> dict:
    """State vector as an ordered ``{name: value}`` dict."""
    return {n: float(x[i]) for i, n in enumerate(NAMES)}


def describe(i: int) -> str:
    return f"{NAMES[i]} [{UNITS[i]}]"
