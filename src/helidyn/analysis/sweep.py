"""Trim sweeps with continuation, incremental output and plots.

Each point starts from its neighbour's solution (continuation).  Results are
appended to a CSV file row by row (flushed), and a JSON file with the
metadata and all rows so far is rewritten after every point, so an
interrupted sweep keeps every point it computed.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np

from helidyn.model.helicopter import Helicopter
from helidyn.units import DEG_PER_RAD, FPS_PER_KT
from helidyn.analysis.trim import TrimCondition, TrimResult, trim

CONDITION_VARIABLES = ("airspeed", "altitude", "climb_rate", "flight_path_angle", "sideslip", "turn_rate", "bank")
AIRCRAFT_VARIABLES = {"weight": "mass.weight", "cg_station": "mass.cg_station", "cg_waterline": "mass.cg_waterline"}

COLUMNS = ("airspeed_kt", "altitude_ft", "climb_rate_fpm", "sideslip_deg", "turn_rate_deg_s", "weight_lb",
           "cg_station_in", "success", "message", "lon_in", "col_in", "lat_in", "ped_in", "lon_pct", "col_pct",
           "lat_pct", "ped_pct", "theta0_deg", "A1s_deg", "B1s_deg", "theta0_tr_deg", "theta_deg", "phi_deg",
           "a1s_deg", "b1s_deg", "a1_deg", "b1_deg", "mu", "power_hp", "power_mr_hp", "power_tr_hp",
           "torque_mr_ftlb", "thrust_lb", "tr_thrust_lb", "max_residual", "nfev", "ms")


def row_of(res: TrimResult, weight, cg_station):
    c = res.condition
    r = {"airspeed_kt": c.airspeed / FPS_PER_KT, "altitude_ft": c.altitude,
         "climb_rate_fpm": c.airspeed * math.sin(c.gamma) * 60.0, "sideslip_deg": res.sideslip * DEG_PER_RAD,
         "turn_rate_deg_s": res.turn_rate * DEG_PER_RAD, "weight_lb": weight, "cg_station_in": cg_station,
         "success": res.success, "message": res.message, "max_residual": res.max_residual, "nfev": res.nfev,
         "ms": res.seconds * 1e3}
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
    results: list          # TrimResult per point
    rows: list             # flat dicts (COLUMNS)
    csv_path: str | None = None
    json_path: str | None = None

    @property
    def success(self):
        return all(r.success for r in self.results)

    def column(self, name):
        return np.array([r[name] for r in self.rows], dtype=float)


def sweep(heli: Helicopter | None = None, variable="airspeed", values=(), base: TrimCondition | None = None,
          output_dir=None, name="sweep", progress=None, stop_on_failure=False) -> SweepResult:
    """Trim at each value of ``variable`` (internal units), each starting from its neighbour.

    ``variable``: a :class:`TrimCondition` field (airspeed, altitude,
    climb_rate, ...) or an aircraft parameter (weight, cg_station,
    cg_waterline).  ``output_dir``: write ``<name>.csv`` (incremental) and
    ``<name>.json``.  ``progress(i, n, result)`` is called after each point.
    """
    heli = heli or Helicopter()
    base = base or TrimCondition()
    if variable not in CONDITION_VARIABLES and variable not in AIRCRAFT_VARIABLES:
        raise ValueError(f"cannot sweep {variable!r}; allowed: {', '.join(CONDITION_VARIABLES + tuple(AIRCRAFT_VARIABLES))}")
    values = [float(v) for v in values]
    if not values or not all(math.isfinite(v) for v in values):
        raise ValueError("sweep values must be a non-empty list of finite numbers")
    csv_path = json_path = None
    fcsv = writer = None
    if output_dir is not None:
        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv_path, json_path = str(out / f"{name}.csv"), str(out / f"{name}.json")
        fcsv = open(csv_path, "w", newline="")
        writer = csv.DictWriter(fcsv, fieldnames=COLUMNS)
        writer.writeheader()
        fcsv.flush()
    results, rows = [], []
    prev = None
    try:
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
                res = trim(h, cond)                   # continuation failed: start afresh
            results.append(res)
            row = row_of(res, h.aircraft.mass.weight, h.aircraft.mass.cg_station)
            rows.append(row)
            if writer is not None:
                writer.writerow({k: row.get(k, "") for k in COLUMNS})
                fcsv.flush()
                _write_json(json_path, variable, values, rows, h)
            if progress is not None:
                progress(i + 1, len(values), res)
            if res.max_residual <= 1.0:
                prev = res
            if stop_on_failure and not res.success:
                break
    finally:
        if fcsv is not None:
            fcsv.close()
    return SweepResult(variable, values, results, rows, csv_path, json_path)


def _write_json(path, variable, values, rows, heli):
    from helidyn import __version__

    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"helidyn_version": __version__, "aircraft": heli.aircraft.name,
                   "aircraft_source": heli.aircraft.source_file, "options": heli.options, "variable": variable,
                   "values": values, "points": rows}, f, indent=1, default=str)
    os.replace(tmp, path)


def plot_sweep(res: SweepResult, path, xcol="airspeed_kt", xlabel="airspeed (kt)"):
    """Controls (% travel), attitudes, flapping and power against the swept variable, one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = np.array([r["success"] for r in res.rows], dtype=bool)
    x = res.column(xcol)
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5), sharex=True)
    for k, lab in (("lon_pct", "long. cyclic"), ("col_pct", "collective"), ("lat_pct", "lat. cyclic"), ("ped_pct", "pedals")):
        ax[0, 0].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 0].set_ylabel("control position (% of travel)")
    ax[0, 0].legend(fontsize=8)
    for k, lab in (("theta_deg", "pitch theta"), ("phi_deg", "roll phi")):
        ax[0, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[0, 1].set_ylabel("attitude (deg)")
    ax[0, 1].legend(fontsize=8)
    for k, lab in (("a1_deg", "a1 (hub-wind, aft)"), ("b1_deg", "b1 (hub-wind)"), ("a1s_deg", "a1s (hub-body)"), ("b1s_deg", "b1s (hub-body)")):
        ax[1, 0].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[1, 0].set_ylabel("flapping (deg)")
    ax[1, 0].legend(fontsize=8)
    for k, lab in (("power_hp", "total"), ("power_mr_hp", "main rotor"), ("power_tr_hp", "tail rotor")):
        ax[1, 1].plot(x[ok], res.column(k)[ok], ".-", label=lab)
    ax[1, 1].set_ylabel("power required (hp)")
    ax[1, 1].legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel(xlabel)
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
