"""Skid ground contact and ground effect (extensions for piloted flight, off in the paper's model)."""

import numpy as np
import pytest

from helidyn import load_helicopter
from helidyn.analysis.ground import on_ground
from helidyn.analysis.trim import trim
from helidyn.integrate.rk4 import rk4
from helidyn.model import state
from helidyn.model.indices import (
    P_RH_Z,
    STATE_NAMES,
    U_COL,
    U_LAT,
    U_LON,
    U_PED,
    X_P,
    X_Q,
    X_Q0,
    X_Q3,
    X_R,
    X_U,
    X_V,
    X_W,
    X_XN,
    X_YE,
    X_ZD,
)


@pytest.fixture(scope="module")
def parked():
    g = on_ground(load_helicopter(ground_contact=True, ground_effect=True))
    assert g.success, g.message
    return g


def test_at_rest_on_the_skids_stays_at_rest(parked):
    """20 s on the ground, rotor turning at flat pitch: no creep beyond 0.02 ft, no bounce growth."""
    h, x0, u = parked.helicopter, parked.x, parked.u
    r = rk4(h.derivatives, x0, 20.0, 0.005, u=u)
    assert r.success
    drift = np.hypot(r.x[:, X_XN] - x0[X_XN], r.x[:, X_YE] - x0[X_YE])
    assert drift.max() < 0.02
    assert np.max(np.abs(r.x[:, X_ZD] - x0[X_ZD])) < 1e-3
    assert np.max(np.abs(r.x[-2000:, X_U : X_R + 1])) < 1e-3
    # the skids carry the weight: the ground force equals the weight less the small rotor thrust
    b = h.breakdown(r.x[-1], u)
    assert -b["ground"][2] == pytest.approx(
        b["gravity"][2]
        + b["main_rotor"][2]
        + b["fuselage"][2]
        + b["horizontal_stabilizer"][2]
        + b["tail_rotor"][2]
        + b["vertical_fin"][2],
        rel=1e-3,
    )


def test_dropped_onto_the_skids_the_bounce_decays(parked):
    h, u = parked.helicopter, parked.u
    x = parked.x.copy()
    x[X_ZD] -= 0.5  # 6 in above the rest height
    r = rk4(h.derivatives, x, 4.0, 0.002, u=u)
    z = r.x[:, X_ZD] - parked.x[X_ZD]
    peaks = [abs(z[i]) for i in range(1, len(z) - 1) if abs(z[i]) >= abs(z[i - 1]) and abs(z[i]) >= abs(z[i + 1])]
    assert r.success and all(b <= a + 1e-9 for a, b in zip(peaks, peaks[1:], strict=False))
    assert abs(z[-1]) < 0.01


def test_vertical_take_off_and_landing_stays_finite(parked):
    """Lift off, hover near 10 ft, descend and land, flown by a simple proportional pilot that holds
    attitude and heading (the open-loop helicopter is unstable in hover, as a real one is)."""
    from helidyn.model.rigid_body import euler_from_quat

    h = parked.helicopter
    hover = trim(load_helicopter(ground_contact=True, ground_effect=True), airspeed=0.0, altitude=15.0)
    assert hover.success
    th0, ph0 = np.radians(hover.attitude_deg["theta"]), np.radians(hover.attitude_deg["phi"])
    col_h = hover.u[U_COL]

    def u(t, x):
        uu = hover.u.copy()
        phi, theta, psi = euler_from_quat(*x[X_Q0 : X_Q3 + 1])
        alt = -x[X_ZD]
        if t < 6.0:  # lift off and climb to about 10 ft above the skids
            target = 16.0
        elif t < 9.0:
            target = 16.0
        else:  # descend at about 2 ft/s and land
            target = 16.0 - 2.0 * (t - 9.0)
        climb = -x[X_W]
        col = col_h + 0.15 * (target - alt) - 0.3 * climb
        uu[U_COL] = min(max(col, 0.0), h.aircraft.controls.col_travel) if t < 17.0 else 0.0
        uu[U_LON] += -8.0 * (theta - th0) - 3.0 * x[X_Q] + 0.05 * x[X_U]
        uu[U_LAT] += 8.0 * (phi - ph0) * -1.0 - 3.0 * x[X_P] - 0.05 * x[X_V]
        uu[U_PED] += -3.0 * x[X_R] - 2.0 * psi + 0.6 * (uu[U_COL] - col_h)
        return uu

    r = rk4(h.derivatives, parked.x, 20.0, 0.005, u=u, names=STATE_NAMES, limits=state.RUNAWAY_LIMITS)
    assert r.success, r.message
    alt = -r.x[:, X_ZD]
    assert alt.max() > alt[0] + 5.0  # it lifted off
    assert abs(alt[-1] - alt[0]) < 0.5  # and came back down onto its skids
    assert np.all(np.abs(r.x[:, X_P : X_R + 1]) < 1.0)
    assert np.max(np.abs(r.x[-200:, X_U : X_W + 1])) < 0.5


def test_ground_effect_reduces_hover_power_by_a_plausible_amount():
    """Hub at half a rotor diameter above ground (z = R): Cheeseman-Bennett scales the induced
    velocity by 1 - 1/16, so the induced power falls by about 6 % of itself: total hover power
    by 3-7 %."""
    oge = trim(load_helicopter(), airspeed=0.0, altitude=0.0)
    h = load_helicopter(ground_effect=True)
    R = h.aircraft.main_rotor.radius
    hub_above_cg = -h.prm[P_RH_Z]
    ige = trim(h, airspeed=0.0, altitude=R - hub_above_cg)
    assert ige.success, ige.message
    ratio = ige.power_hp["total"] / oge.power_hp["total"]
    assert 0.93 < ratio < 0.97
    high = trim(h, airspeed=0.0, altitude=10 * R)  # far from the ground: no effect
    assert high.power_hp["total"] == pytest.approx(
        trim(load_helicopter(), airspeed=0.0, altitude=10 * R).power_hp["total"], rel=2e-3
    )


def test_ground_contact_needs_a_landing_gear():
    from helidyn.config.loader import load_aircraft

    ac = load_aircraft().replace({"landing_gear.stiffness": 0.0})
    with pytest.raises(ValueError, match="landing_gear"):
        load_helicopter(ac, ground_contact=True)
    with pytest.raises(ValueError, match="ground contact"):
        on_ground(load_helicopter())
