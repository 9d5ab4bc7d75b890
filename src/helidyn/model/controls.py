"""Cockpit controls, gearing, rigging and cyclic phasing (Appendix H).

Internal control convention (inches), the paper's sign table (docs/equations 7.1):

=========  ==================  ==============  ===============
control    zero position       positive        produces
=========  ==================  ==============  ===============
``lon``    centred             aft             +M (nose up)
``col``    full down           up              -Z (up force)
``lat``    centred             right           +L (right roll)
``ped``    centred             right pedal     +N (nose right)
=========  ==================  ==============  ===============

The alternate zero positions of the paper (cyclic full forward / full left,
pedals full left) are converted by :func:`from_alternate_zero`.  Percent of
travel runs from full forward / left / down / left pedal (0 %) to full aft /
right / up / right pedal (100 %).

Gearing and rigging (App. H)::

    A1s = C1 d_lat + C2 d_lon + C_A1S
    B1s = C3 d_lon + C4 d_lat + C_B1S
    theta0    = C5 + C6 d_col
    theta0_TR = C7 - C8 d_ped          (sign: docs deviation D6)
"""

from __future__ import annotations

import math

from helidyn._jit import njit, python
from helidyn.constants import RHO_SL
from helidyn.model.layout import COCKPIT_CONTROLS
from helidyn.model.rotor.blade_constants import flap_frequency_sq, rotor_parameters

LON, COL, LAT, PED = 0, 1, 2, 3
NAMES = COCKPIT_CONTROLS


def cyclic_phasing(ac, rho=RHO_SL):
    """Gearing constants C1..C4 (rad/in) per App. H.

    ``phasing = "dynamic"``: from the rotor's dynamic properties so that aft
    stick gives pure aft disk tilt and right stick pure right tilt in hover
    (docs/equations 7.3, with kappa and nu from the hover flapping solution).
    ``phasing = "angle"``: from the given phase angle psi_0.
    """
    c = ac.controls
    ck1, ck2 = c.CK1, c.CK2
    if c.phasing == "angle":
        c1 = ck2 * math.cos(c.phase_angle)
        c4 = ck2 * math.sin(c.phase_angle)
    else:
        mr = ac.main_rotor
        eps = 0.0 if mr.type == "teetering" else mr.hinge_offset
        rp = rotor_parameters(
            mr.radius,
            mr.lift_slope,
            mr.solidity,
            mr.blades,
            mr.chord,
            eps,
            mr.flap_inertia,
            mr.weight_moment,
            0.0 if mr.type == "teetering" else mr.flap_spring,
            mr.pitch_flap_coupling,
            mr.twist,
            mr.precone,
            mr.type == "teetering",
        )
        gamma = mr.lock_number  # the table's Lock number belongs to the reference density
        p2 = python(flap_frequency_sq)(rp, gamma, mr.omega)  # once per aircraft: not worth loading compiled
        kappa = (1.0 - 8.0 / 3.0 * eps + 2.0 * eps * eps) / (1.0 - 4.0 / 3.0 * eps)
        nu = 8.0 * (p2 - 1.0) / (gamma * (1.0 - 4.0 / 3.0 * eps))
        c1 = kappa * ck2
        c4 = nu * ck2
    c3 = -c1 * ck1 / ck2
    c2 = c4 * ck1 / ck2
    return c1, c2, c3, c4


@njit
def blade_angles(d_lon, d_col, d_lat, d_ped, c1, c2, c3, c4, c5, c6, c7, c8, ca1s, cb1s):
    """Cockpit controls (in) -> (theta0, A1s, B1s, theta0_TR) in rad (App. H)."""
    a1s = c1 * d_lat + c2 * d_lon + ca1s
    b1s = c3 * d_lon + c4 * d_lat + cb1s
    theta0 = c5 + c6 * d_col
    theta0_tr = c7 - c8 * d_ped
    return theta0, a1s, b1s, theta0_tr


def travel_ranges(ac):
    """(low, high) travel of each control in the internal convention, inches."""
    c = ac.controls
    return (
        (-c.lon_travel, c.lon_travel),
        (0.0, c.col_travel),
        (-c.lat_travel, c.lat_travel),
        (-c.ped_travel, c.ped_travel),
    )


def full_travel(ac):
    """``{control name: full travel}`` (in), e.g. to turn a percentage amplitude into inches."""
    return {n: hi - lo for n, (lo, hi) in zip(COCKPIT_CONTROLS, travel_ranges(ac), strict=True)}


def to_percent(ac, controls):
    """Controls (in, internal convention) -> percent of travel (0 = full fwd/left/down/left pedal)."""
    out = []
    for (lo, hi), v in zip(travel_ranges(ac), controls[:4], strict=False):
        out.append(100.0 * (v - lo) / (hi - lo))
    return tuple(out)


def from_percent(ac, percents):
    """Percent of travel -> inches in the internal convention."""
    return tuple(lo + (hi - lo) * pc / 100.0 for (lo, hi), pc in zip(travel_ranges(ac), percents, strict=False))


def from_alternate_zero(ac, lon=None, lat=None, ped=None):
    """Convert inches measured from the paper's alternate zeros to the internal convention.

    Alternates (docs/equations 7.1): longitudinal cyclic from full forward, lateral
    cyclic from full left, pedals from full left.  The paper requires both
    cyclic axes to use the same convention.
    """
    c = ac.controls
    out = {}
    if lon is not None:
        out["lon"] = lon - c.lon_travel
    if lat is not None:
        out["lat"] = lat - c.lat_travel
    if ped is not None:
        out["ped"] = ped - c.ped_travel
    return out


def check_travel(ac, controls, tol=1e-9):
    """List of (name, value, low, high) for controls outside their travel."""
    bad = []
    for name, (lo, hi), v in zip(NAMES, travel_ranges(ac), controls[:4], strict=False):
        if v < lo - tol or v > hi + tol:
            bad.append((name, float(v), lo, hi))
    return bad
