"""Skid ground contact and ground effect (extensions for piloted flight, off in the paper's model)."""

import numpy as np
import pytest

from helidyn.analysis.ground import on_ground
from helidyn.analysis.trim import trim
from helidyn.model import params as P
from helidyn.model import state as S
from helidyn.model.helicopter import Helicopter
from helidyn.integrate.rk4 import rk4


@pytest.fixture(scope="module")
def parked():
    g = on_ground(Helicopter(ground_contact=True, ground_effect=True))
    assert g.success, g.message
    return g


def test_at_rest_on_the_skids_stays_at_rest(parked):
    """20 s on the ground, rotor turning at flat pitch: no creep beyond 0.02 ft, no bounce growth."""
    h, x0, u = parked.helicopter, parked.x, parked.u
    r = rk4(h.derivatives, x0, 20.0, 0.005, u=u)
    assert r.success
    drift = np.hypot(r.x[:, S.XN] - x0[S.XN], r.x[:, S.YE] - x0[S.YE])
    assert drift.max() < 0.02
    assert np.max(np.abs(r.x[:, S.ZD] - x0[S.ZD])) < 1e-3
    assert np.max(np.abs(r.x[-2000:, S.U:S.R + 1])) < 1e-3
    # the skids carry the weight: the ground force equals the weight less the small rotor thrust
    b = h.breakdown(r.x[-1], u)
    assert -b["ground"][2] == pytest.approx(b["gravity"][2] + b["main_rotor"][2] + b["fuselage"][2]
                                           + b["horizontal_stabilizer"][2] + b["tail_rotor"][2]
                                           + b["vertical_fin"][2], rel=1e-3)


def test_dropped_onto_the_skids_the_bounce_decays(parked):
    h, u = parked.helicopter, parked.u
    x = parked.x.copy()
    x[S.ZD] -= 0.5                              # 6 in above the rest height
    r = rk4(h.derivatives, x, 4.0, 0.002, u=u)
    z = r.x[:, S.ZD] - parked.x[S.ZD]
    peaks = [abs(z[i]) for i in range(1, len(z) - 1) if abs(z[i]) >= abs(z[i - 1]) and abs(z[i]) >= abs(z[i + 1])]
    assert r.success and all(b <= a + 1e-9 for a, b in zip(peaks, peaks[1:]))
    assert abs(z[-1]) < 0.01


def test_vertical_take_off_and_landing_stays_finite(parked):
    """Lift off, hover near 10 ft, descend and land, flown by a simple proportional pilot that holds
    attitude and heading (the open-loop helicopter is unstable in hover, as a real one is)."""
    from helidyn.model.rigid_body import euler_from_quat
    h = parked.helicopter
    hover = trim(Helicopter(ground_contact=True, ground_effect=True), airspeed=0.0, altitude=15.0)
    assert hover.success
    th0, ph0 = np.radians(hover.attitude_deg["theta"]), np.radians(hover.attitude_deg["phi"])
    col_h = hover.u[S.U_COL]

    def u(t, x):
        uu = hover.u.copy()
        phi, theta, psi = euler_from_quat(*x[S.Q0:S.Q3 + 1])
        alt = -x[S.ZD]
        if t < 6.0:                                   # lift off and climb to about 10 ft above the skids
            target = 16.0
        elif t < 9.0:
            target = 16.0
        else:                                         # descend at about 2 ft/s and land
            target = 16.0 - 2.0 * (t - 9.0)
        climb = -x[S.W]
        col = col_h + 0.15 * (target - alt) - 0.3 * climb
        uu[S.U_COL] = min(max(col, 0.0), h.aircraft.controls.col_travel) if t < 17.0 else 0.0
        uu[S.U_LON] += -8.0 * (theta - th0) - 3.0 * x[S.Q] + 0.05 * x[S.U]
        uu[S.U_LAT] += 8.0 * (phi - ph0) * -1.0 - 3.0 * x[S.P] - 0.05 * x[S.V]
        uu[S.U_PED] += -3.0 * x[S.R] - 2.0 * psi + 0.6 * (uu[S.U_COL] - col_h)
        return uu
    r = rk4(h.derivatives, parked.x, 20.0, 0.005, u=u, names=S.NAMES, limits=S.RUNAWAY_LIMITS)
    assert r.success, r.message
    alt = -r.x[:, S.ZD]
    assert alt.max() > alt[0] + 5.0                 # it lifted off
    assert abs(alt[-1] - alt[0]) < 0.5              # and came back down onto its skids
    assert np.all(np.abs(r.x[:, S.P:S.R + 1]) < 1.0)
    assert np.max(np.abs(r.x[-200:, S.U:S.W + 1])) < 0.5


def test_ground_effect_reduces_hover_power_by_a_plausible_amount():
    """Hub at half a rotor diameter above ground (z = R): Cheeseman-Bennett scales the induced
    velocity by 1 - 1/16, so the induced power falls by about 6 % of itself: total hover power
    by 3-7 %."""
    oge = trim(Helicopter(), airspeed=0.0, altitude=0.0)
    h = Helicopter(ground_effect=True)
    R = h.aircraft.main_rotor.radius
    hub_above_cg = -h.p[P.P_RH_Z]
    ige = trim(h, airspeed=0.0, altitude=R - hub_above_cg)
    assert ige.success, ige.message
    ratio = ige.power_hp["total"] / oge.power_hp["total"]
    assert 0.93 < ratio < 0.97
    high = trim(h, airspeed=0.0, altitude=10 * R)            # far from the ground: no effect
    assert high.power_hp["total"] == pytest.approx(
        trim(Helicopter(), airspeed=0.0, altitude=10 * R).power_hp["total"], rel=2e-3)


def test_ground_contact_needs_a_landing_gear():
    from helidyn.config.loader import load_aircraft
    ac = load_aircraft().replace({"landing_gear.stiffness": 0.0})
    with pytest.raises(ValueError, match="landing_gear"):
        Helicopter(ac, ground_contact=True)
    with pytest.raises(ValueError, match="ground contact"):
        on_ground(Helicopter())
