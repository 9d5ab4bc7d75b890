"""Trim sweeps with continuation, incremental output and plots.

Each point starts from its neighbour's solution (continuation).  Results are
appended to a CSV file row by row (flushed), and a JSON file with the
metadata and all rows so far is rewritten after every point, so an
interrupted sweep keeps every point it computed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from helidyn.analysis.trim import TrimCondition, TrimResult, trim
from helidyn.config.loader import load_aircraft
from helidyn.model.helicopter import Helicopter
from helidyn.units import DEG_PER_RAD, FPS_PER_KT

CONDITION_VARIABLES = ("airspeed", "altitude", "climb_rate", "flight_path_angle", "sideslip", "turn_rate", "bank")
AIRCRAFT_VARIABLES = {"weight": "mass.weight", "cg_station": "mass.cg_station", "cg_waterline": "mass.cg_waterline"}

COLUMNS = (
    "airspeed_kt",
    "altitude_ft",
    "climb_rate_fpm",
    "sideslip_deg",
    "turn_rate_deg_s",
    "weight_lb",
    "cg_station_in",
    "success",
    "message",
    "lon_in",
    "col_in",
    "lat_in",
    "ped_in",
    "lon_pct",
    "col_pct",
    "lat_pct",
    "ped_pct",
    "theta0_deg",
    "A1s_deg",
    "B1s_deg",
    "theta0_tr_deg",
    "theta_deg",
    "phi_deg",
    "a1s_deg",
    "b1s_deg",
    "a1_deg",
    "b1_deg",
    "mu",
    "power_hp",
    "power_mr_hp",
    "power_tr_hp",
    "torque_mr_ftlb",
    "thrust_lb",
    "tr_thrust_lb",
    "max_residual",
    "nfev",
    "ms",
    "cg_waterline_in",  # appended: the columns before it keep their positions
)


def row_of(res: TrimResult, weight, cg_station, cg_waterline=math.nan):
    """The flat row (:data:`COLUMNS`, each name ending with its unit) of a trim result; weight in lb,
    the c.g. station and waterline in inches."""
    c = res.condition
    r = {
        "airspeed_kt": c.airspeed / FPS_PER_KT,
        "altitude_ft": c.altitude,
        "climb_rate_fpm": c.airspeed * math.sin(c.gamma) * 60.0,
        "sideslip_deg": res.sideslip * DEG_PER_RAD,
        "turn_rate_deg_s": res.turn_rate * DEG_PER_RAD,
        "weight_lb": weight,
        "cg_station_in": cg_station,
        "cg_waterline_in": cg_waterline,
        "success": res.success,
        "message": res.message,
        "max_residual": res.max_residual,
        "nfev": res.nfev,
        "ms": res.seconds * 1e3,
    }
    for k, v in res.controls_in.items():
        r[f"{k}_in"] = v
    for k, v in res.controls_percent.items():
        r[f"{k}_pct"] = v
    for k, v in res.blade_angles_deg.items():
        r[f"{k}_deg"] = v
    r["theta_deg"] = res.attitude_deg.get("theta", math.nan)
    r["phi_deg"] = res.attitude_deg.get("phi", math.nan)
    for k in ("a1s", "b1s", "a1", "b1"):
        r[f"{k}_deg"] = res.flapping_deg.get(k, math.nan)
    r["mu"] = res.flapping_deg.get("mu", math.nan)
    r["power_hp"] = res.power_hp.get("total", math.nan)
    r["power_mr_hp"] = res.power_hp.get("main_rotor", math.nan)
    r["power_tr_hp"] = res.power_hp.get("tail_rotor", math.nan)
    r["torque_mr_ftlb"] = res.torque_ftlb.get("main_rotor", math.nan)
    r["thrust_lb"] = res.torque_ftlb.get("thrust_lb", math.nan)
    r["tr_thrust_lb"] = res.torque_ftlb.get("tail_rotor_thrust_lb", math.nan)
    return r


@dataclasses.dataclass
class SweepResult:
    variable: str
    values: list
    results: list  # TrimResult per point
    rows: list  # flat dicts (COLUMNS)

    @property
    def success(self):
        return all(r.success for r in self.results)

    def column(self, name):
        return np.array([r[name] for r in self.rows], dtype=float)


def sweep(
    heli: Helicopter | None = None,
    variable="airspeed",
    values=(),
    base: TrimCondition | None = None,
    progress=None,
    on_point=None,
    stop_on_failure=False,
) -> SweepResult:
    """Trim at each value of ``variable`` (internal units), each starting from its neighbour.

    ``variable``: a :class:`TrimCondition` field (airspeed, altitude,
    climb_rate, ...) or an aircraft parameter (weight, cg_station,
    cg_waterline).  ``progress(i, n, result)`` is called after each point, and
    ``on_point(row, helicopter)`` with the point's flat row (:data:`COLUMNS`), e.g. a
    :class:`helidyn.io.tables.SweepWriter` that writes CSV and JSON as the sweep goes.
    """
    heli = heli or Helicopter(load_aircraft())
    base = base or TrimCondition()
    if variable not in CONDITION_VARIABLES and variable not in AIRCRAFT_VARIABLES:
        raise ValueError(
            f"cannot sweep {variable!r}; allowed: {', '.join(CONDITION_VARIABLES + tuple(AIRCRAFT_VARIABLES))}"
        )
    values = [float(v) for v in values]
    if not values or not all(math.isfinite(v) for v in values):
        raise ValueError("sweep values must be a non-empty list of finite numbers")
    results, rows = [], []
    prev = None
    for i, v in enumerate(values):
        if variable in AIRCRAFT_VARIABLES:
            ac = heli.aircraft.replace({AIRCRAFT_VARIABLES[variable]: v})
            h = Helicopter(ac, **heli.options)
            cond = base
        else:
            h = heli
            cond = dataclasses.replace(base, **{variable: v})
        res = trim(h, cond, guess=prev)
        if not res.success and prev is not None and res.max_residual > 1.0:
            res = trim(h, cond)  # continuation failed: start afresh
        results.append(res)
        m = h.aircraft.mass
        row = row_of(res, m.weight, m.cg_station, m.cg_waterline)
        rows.append(row)
        if on_point is not None:
            on_point(row, h)
        if progress is not None:
            progress(i + 1, len(values), res)
        if res.max_residual <= 1.0:
            prev = res
        if stop_on_failure and not res.success:
            break
    return SweepResult(variable, values, results, rows)
