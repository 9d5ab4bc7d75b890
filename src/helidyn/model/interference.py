"""Rotor-wake interference (App. D, E, F): main-rotor downwash at the fuselage, HS, VF and TR.

The downwash at a component is the momentum induced velocity ``v_i`` times a
ratio given as a cubic in the wake angle ``chi`` (rad, clamped to [0, pi/2];
the fits are not meant for the vortex-ring or windmill region), fitted at hub
sideslip 0, +-90 and 180 deg and interpolated by |cos beta_w| / |sin beta_w|
(docs/equations 3.4; the squared weights are our default, see
:func:`downwash_ratio`).  The seed gives the fuselage cubic
``1.299 + 0.671 chi - 1.172 chi^2 + 0.351 chi^3`` and leaves the others to
the user (configuration ``[interference]``).
"""

from __future__ import annotations

import math

from helidyn._jit import njit


@njit
def _cubic(k, i, chi):
    return k[i] + chi * (k[i + 1] + chi * (k[i + 2] + chi * k[i + 3]))


@njit
def downwash_ratio(chi, cos_bw, sin_bw, k, i0, i90, i180, printed_weights):
    """w_i/v_i at a component; ``k`` holds the three cubics at offsets i0, i90, i180.

    ``cos_bw, sin_bw``: cosine and sine of the hub sideslip beta_w (the main
    rotor has them from its hub-wind direction, so no angle is needed here).

    Sideslip interpolation: with ``printed_weights`` the seed's legible form,
    weights |cos beta_w| and |sin beta_w|; by default their squares, which sum to
    one (equal fits then give the same downwash in every direction, where the
    printed weights add up to 1.41 at 45 deg) and are smooth through zero
    sideslip, where |sin| has a slope kink (docs deviation D7).
    """
    if chi < 0.0:
        chi = 0.0
    elif chi > 0.5 * math.pi:
        chi = 0.5 * math.pi
    cb = cos_bw
    sb = sin_bw
    if printed_weights:
        wc, ws = abs(cb), abs(sb)
    else:
        wc, ws = cb * cb, sb * sb
    if cb >= 0.0:
        return _cubic(k, i0, chi) * wc + _cubic(k, i90, chi) * ws
    return _cubic(k, i180, chi) * wc + _cubic(k, i90, chi) * ws
