"""Scale lengths and intensities of the Dryden turbulence model, MIL-F-8785C (docs/equations 9.2).

NASA TM-84281 drives its turbulence with the Dryden model of MIL-F-8785B; its inputs are the
velocity relative to the air mass, the scale lengths and the rms gust levels, and the scale
lengths, wind and rms levels may depend on altitude.  The report does not print the turbulence
equations, so the values here follow the MIL-F-8785 series as collected in docs/equations 9.2.
Units throughout: ft, ft/s.

* Low-altitude scale lengths and intensities (h < 1000 ft AGL): the MIL-F-8785C law
  (L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20,
  sigma_u = sigma_v = sigma_w/(0.177 + 0.000823 h)^0.4, h clipped at 10 ft).
  The 1969 issue 8785B that TM-84281 cites used a different low-altitude law
  (L_w = h, L_u = 2 L_v = 145 h^(1/3)); it is not offered here (docs/equations 9.2).
  The 8785C law is the one checked against several public implementations.
* Medium/high altitude (h > 2000 ft): isotropic, L = 1750 ft (8785C sec. 3.7.2.1), sigma from
  the probability-of-exceedance chart (8785C Fig. 7) as tabulated by JSBSim; between 1000 and
  2000 ft both L and sigma are interpolated linearly between the two laws.  That rows 3/4/6
  are the light/moderate/severe curves follows JSBSim's labels, not a check of the chart.
* Scale lengths and filters must come from the same document: these are the 8785C lengths of
  the 8785C filters (:mod:`helidyn.environment.dryden_filter`), not the MIL-HDBK-1797 ones,
  which halve L_v and L_w and modify the filters accordingly.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from helidyn._jit import njit
from helidyn.environment._checks import _invalid, _nonneg, _real
from helidyn.units import FPS_PER_KT

__all__ = [
    "SEVERITIES",
    "POE_ALTITUDES_FT",
    "POE_SIGMA_FPS",
    "DrydenParameters",
    "dryden_parameters",
]

# Probability-of-exceedance chart, MIL-F-8785C Fig. 7, as carried by JSBSim:
# rows 1..7, sigma in ft/s against altitude in ft.
POE_ALTITUDES_FT = np.array(
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0]
)
POE_SIGMA_FPS = np.array(
    [
        [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
        [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
        [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
        [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
        [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
    ]
)

# name -> (W20 in ft/s, POE row).  W20 = 15/30/45 kt; rows follow JSBSim's labels.
SEVERITIES = {
    "light": (15.0 * FPS_PER_KT, 3),
    "moderate": (30.0 * FPS_PER_KT, 4),
    "severe": (45.0 * FPS_PER_KT, 6),
}

_H_CLIP_FT = 10.0  # the low-altitude law is clipped at 10 ft (docs/equations 9.2)
_H_LOW_FT = 1000.0
_H_HIGH_FT = 2000.0
_L_HIGH_FT = 1750.0


class DrydenParameters(NamedTuple):
    """Scale lengths (ft) and intensities (ft/s) of the three velocity components."""

    L_u: float
    L_v: float
    L_w: float
    sigma_u: float
    sigma_v: float
    sigma_w: float


def _resolve_severity(severity):
    """(W20 default or None, POE row or None) for a severity name or a POE row number."""
    if severity is None:
        return None, None
    if isinstance(severity, str):
        key = severity.strip().lower()
        if key not in SEVERITIES:
            raise _invalid("severity", severity, "one of 'light', 'moderate', 'severe', or a POE row number 1..7")
        return SEVERITIES[key]
    if (
        isinstance(severity, (int, np.integer))
        and not isinstance(severity, bool)
        and 1 <= int(severity) <= POE_SIGMA_FPS.shape[0]
    ):
        return None, int(severity)
    raise _invalid("severity", severity, "one of 'light', 'moderate', 'severe', or a POE row number 1..7")


@njit
def _low_altitude(h, w20):
    # MIL-F-8785C low-altitude law (docs/equations 9.2); h in ft AGL, already clipped >= 10 ft.
    f = 0.177 + 0.000823 * h
    L_uv = h / f**1.2
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / f**0.4
    return L_uv, L_uv, h, sigma_uv, sigma_uv, sigma_w


@njit
def _interp(h, xp, fp):
    """Linear interpolation in a table, the end values held outside it (as numpy.interp)."""
    n = xp.size
    if h <= xp[0]:
        return fp[0]
    if h >= xp[n - 1]:
        return fp[n - 1]
    j = 0
    while xp[j + 1] < h:
        j += 1
    return (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (h - xp[j]) + fp[j]


@njit
def _high_altitude(h, sigma_row):
    s = _interp(h, POE_ALTITUDES_FT, sigma_row)
    return _L_HIGH_FT, _L_HIGH_FT, _L_HIGH_FT, s, s, s


@njit
def dryden_parameters_core(h, w20, sigma_row):
    """The numbers of :func:`dryden_parameters` for a checked input: h (ft AGL, any value, clipped
    here at 10 ft), W20 (ft/s; NaN when not given), ``sigma_row`` the POE chart row (12 values,
    NaN when no row is given).  Returns (L_u, L_v, L_w, sigma_u, sigma_v, sigma_w); NaN where the
    law needs the missing W20 or row.  Compiled, so the simulation loop uses the same numbers."""
    h = max(h, _H_CLIP_FT)
    if h <= _H_LOW_FT:
        return _low_altitude(h, w20)
    if h >= _H_HIGH_FT:
        return _high_altitude(h, sigma_row)
    lo = _low_altitude(_H_LOW_FT, w20)
    hi = _high_altitude(_H_HIGH_FT, sigma_row)
    t = (h - _H_LOW_FT) / (_H_HIGH_FT - _H_LOW_FT)
    return (
        (1.0 - t) * lo[0] + t * hi[0],
        (1.0 - t) * lo[1] + t * hi[1],
        (1.0 - t) * lo[2] + t * hi[2],
        (1.0 - t) * lo[3] + t * hi[3],
        (1.0 - t) * lo[4] + t * hi[4],
        (1.0 - t) * lo[5] + t * hi[5],
    )


_NO_ROW = np.full(POE_ALTITUDES_FT.size, np.nan)


def severity_numbers(severity, w20_fps=None):
    """(W20 in ft/s or NaN, POE sigma row or a row of NaN) of a checked severity and W20, the data
    :func:`dryden_parameters_core` takes."""
    w20_default, row = _resolve_severity(severity)
    w20 = w20_default if w20_fps is None else float(w20_fps)
    return (np.nan if w20 is None else float(w20)), (_NO_ROW if row is None else POE_SIGMA_FPS[row - 1].copy())


def dryden_parameters(h_agl_ft, w20_fps=None, severity=None) -> DrydenParameters:
    """Scale lengths and intensities (L_u, L_v, L_w, sigma_u, sigma_v, sigma_w) at a height.

    Parameters
    ----------
    h_agl_ft : height above ground level, ft.  Clipped to >= 10 ft (the low-altitude law has
        L_w = h).  Use AGL, not ASL.
    w20_fps : wind speed at 20 ft AGL, ft/s; sets the low-altitude intensities
        (sigma_w = 0.1 W20).  Overrides the default of a named severity.
    severity : 'light' | 'moderate' | 'severe' (W20 = 15/30/45 kt and POE rows 3/4/6), or a POE
        row number 1..7 (then ``w20_fps`` is needed below 2000 ft).

    Below 1000 ft the MIL-F-8785C low-altitude law applies, above 2000 ft L = 1750 ft and sigma
    from the probability-of-exceedance chart (8785C Fig. 7), and in between every value is
    interpolated linearly between the two laws at 1000 and 2000 ft.  The POE row is needed
    above 1000 ft, W20 below 2000 ft.  See the module docstring for the 8785B/8785C question.
    """
    h = _real("h_agl_ft", h_agl_ft, "a finite height above ground in ft")
    w20_default, row = _resolve_severity(severity)
    w20 = (
        w20_default if w20_fps is None else _nonneg("w20_fps", w20_fps, "a finite wind speed at 20 ft AGL >= 0 (ft/s)")
    )
    if w20 is None and row is None:
        raise _invalid(
            "severity", severity, "give a severity ('light', 'moderate', 'severe' or a POE row 1..7) or w20_fps"
        )
    h = max(h, _H_CLIP_FT)
    if h < _H_HIGH_FT and w20 is None:
        raise _invalid(
            "w20_fps",
            w20_fps,
            f"a wind speed at 20 ft (ft/s) is required below {_H_HIGH_FT:g} ft AGL "
            f"(h_agl_ft={h:g}) when severity is a POE row number",
        )
    if h > _H_LOW_FT and row is None:
        raise _invalid(
            "severity",
            severity,
            f"a POE row (a named severity or 1..7) is required above {_H_LOW_FT:g} ft AGL (h_agl_ft={h:g})",
        )
    w20n, sigma_row = severity_numbers(severity, w20)
    return DrydenParameters(*dryden_parameters_core(h, w20n, sigma_row))
