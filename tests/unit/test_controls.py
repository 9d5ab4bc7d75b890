"""Cockpit controls (App. H): gearing, rigging, cyclic phasing, zero conventions, travel."""

import math

import numpy as np
import pytest

from helidyn.config.loader import load_aircraft
from helidyn.model import rotor
from helidyn.model.controls import (
    blade_angles,
    check_travel,
    cyclic_phasing,
    from_alternate_zero,
    from_percent,
    to_percent,
)
from helidyn.model.indices import NRP, P_MR
from helidyn.model.params import build_parameters

AH1G = load_aircraft()
HINGELESS = AH1G.replace(
    {
        "main_rotor.type": "articulated",
        "main_rotor.hinge_offset": 0.08,
        "main_rotor.flap_spring": 2.0e5,
        "main_rotor.pitch_flap_coupling": 0.3,
    }
)


def _hover_steady_flapping(ac, a1c, b1c):
    """Steady a0, a1, b1 at hover (mu = 0, no rates) from the rotor's flapping equation."""
    p = build_parameters(ac)
    rp = p[P_MR : P_MR + NRP]
    gam = ac.main_rotor.lock_number
    om = ac.main_rotor.omega

    def res(z):
        return np.array(
            rotor.flap_accelerations(
                rp, gam, om, 0.0, -0.05, 0.0, 0.0, 0.0, 0.0, 0.25, a1c, b1c, 1.0, z[0], z[1], z[2], 0.0, 0.0, 0.0
            )
        )

    z0 = np.array([ac.main_rotor.precone, 0.0, 0.0])
    J = np.column_stack([(res(z0 + d) - res(z0 - d)) / 2e-6 for d in np.eye(3) * 1e-6])
    idx = [1, 2] if ac.main_rotor.type == "teetering" else [0, 1, 2]
    z = z0.copy()
    z[idx] -= np.linalg.solve(J[np.ix_(idx, idx)], res(z0)[idx])
    return z


@pytest.mark.parametrize("ac", [AH1G, HINGELESS], ids=["teetering", "hingeless"])
def test_dynamic_phasing_gives_pure_aft_and_right_tilt(ac):
    """App. H: phasing 'from the rotor's dynamic properties' makes aft stick tilt the disk purely aft
    and right stick purely right, with the sensitivities CK1, CK2 (rad of tilt per inch)."""
    c1, c2, c3, c4 = cyclic_phasing(ac)
    c = ac.controls
    z0 = _hover_steady_flapping(ac, 0.0, 0.0)
    th0, a1s, b1s, _ = blade_angles(1.0, 0.0, 0.0, 0.0, c1, c2, c3, c4, c.C5, c.C6, c.C7, c.C8, 0.0, 0.0)
    z = _hover_steady_flapping(ac, a1s, b1s) - z0
    assert z[1] == pytest.approx(c.CK1, rel=1e-4) and abs(z[2]) < 1e-4 * c.CK1
    th0, a1s, b1s, _ = blade_angles(0.0, 0.0, 1.0, 0.0, c1, c2, c3, c4, c.C5, c.C6, c.C7, c.C8, 0.0, 0.0)
    z = _hover_steady_flapping(ac, a1s, b1s) - z0
    assert z[2] == pytest.approx(c.CK2, rel=1e-4) and abs(z[1]) < 1e-4 * c.CK2


def test_phase_angle_method_reproduces_dynamic_phasing_direction():
    c1, c2, c3, c4 = cyclic_phasing(HINGELESS)
    psi0 = math.atan2(c4, c1)
    ac = HINGELESS.replace({"controls.phasing": "angle", "controls.phase_angle": psi0})
    d1, d2, d3, d4 = cyclic_phasing(ac)
    gain = math.hypot(c1, c4) / ac.controls.CK2
    assert np.allclose(np.array([d1, d2, d3, d4]) * gain, [c1, c2, c3, c4], rtol=1e-12)
    # the AH-1G teetering rotor needs no phasing: C1 = CK2, C3 = -CK1, C2 = C4 = 0
    assert np.allclose(cyclic_phasing(AH1G), [AH1G.controls.CK2, 0.0, -AH1G.controls.CK1, 0.0], atol=1e-15)


def test_rigging_values_of_table_j1():
    c = AH1G.controls
    th0, a1s, b1s, th_tr = blade_angles(
        0.0, 0.0, 0.0, 0.0, *cyclic_phasing(AH1G), c.C5, c.C6, c.C7, c.C8, c.CA1S, c.CB1S
    )
    assert math.degrees(th0) == pytest.approx(8.6, abs=0.01)  # C5 = 8.6 deg at full-down collective
    assert math.degrees(th_tr) == pytest.approx(6.75, abs=0.01)  # C7 = 6.75 deg at centred pedals
    # pedal sign (docs deviation D6): right pedal lowers TR pitch by C8 per inch
    _, _, _, th_r = blade_angles(0.0, 0.0, 0.0, 1.0, *cyclic_phasing(AH1G), c.C5, c.C6, c.C7, c.C8, 0.0, 0.0)
    assert th_r - th_tr == pytest.approx(-c.C8)


def test_zero_conventions_percent_and_travel():
    c = AH1G.controls
    assert from_alternate_zero(AH1G, lon=c.lon_travel, lat=c.lat_travel, ped=c.ped_travel) == {
        "lon": 0.0,
        "lat": 0.0,
        "ped": 0.0,
    }
    assert to_percent(AH1G, (0.0, 0.0, 0.0, 0.0)) == (50.0, 0.0, 50.0, 50.0)
    assert np.allclose(
        from_percent(AH1G, (100.0, 100.0, 0.0, 25.0)), (c.lon_travel, c.col_travel, -c.lat_travel, -c.ped_travel / 2)
    )
    bad = check_travel(AH1G, (6.0, -0.1, 0.0, 0.0))
    assert [b[0] for b in bad] == ["lon", "col"]
