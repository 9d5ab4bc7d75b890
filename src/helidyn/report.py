"""The main job: an AH-1G (or any aircraft) flight-dynamics report in one self-contained HTML file.

``helidyn report`` / :func:`make_report`:

1. trim sweep from hover to the maximum trimmable speed (controls, attitudes,
   flapping, power against airspeed);
2. the App. I linear model at each speed: eigenvalues (root locus against
   airspeed) and named modes;
3. stability and control derivative tables at hover, 60 and 100 kt;
4. responses to standard inputs (doublets on each control) at hover and
   60 kt: nonlinear simulation with the linear model's response overlaid;

written to ``OUT/report.html`` (figures embedded as PNG) with the CSV data
beside it, and a summary table printed.  Deterministic: the same command gives
the same numbers.
"""

from __future__ import annotations

import base64
import csv
import html
import json
import math
from pathlib import Path

import numpy as np

from helidyn import __version__
from helidyn.analysis.linearize import derivative_table, linearize_6dof, linearize_full
from helidyn.analysis.modes import modes
from helidyn.analysis.sweep import COLUMNS, sweep
from helidyn.analysis.trim import TrimCondition, trim
from helidyn.config.loader import load_aircraft
from helidyn.integrate.envelope import Envelope
from helidyn.io.plots import plot_comparison, plot_root_locus, plot_sweep
from helidyn.io.tables import SweepWriter
from helidyn.model.helicopter import Helicopter
from helidyn.sim.inputs import ControlInputs, Doublet
from helidyn.sim.run import linear_response, simulate
from helidyn.units import FPS_PER_KT

TABLE_SPEEDS_KT = (0.0, 60.0, 100.0)
RESPONSE_SPEEDS_KT = (0.0, 60.0)
# Standard inputs: doublets of 0.25 in (1 in on collective is 2 deg; 0.25 in keeps every response
# in the linear range for the first seconds), 1 s per half, starting at 1 s.
STANDARD_INPUTS = {"lon": 0.25, "col": 0.25, "lat": 0.25, "ped": 0.25}


def _png(fig_path):
    return base64.b64encode(Path(fig_path).read_bytes()).decode("ascii")


def make_report(output_dir, heli: Helicopter | None = None, speeds_kt=None, duration=8.0, quiet=False, progress=None):
    """Build the report; returns a dict of the key numbers (also written as summary.json)."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    heli = heli or Helicopter(load_aircraft())
    say = (lambda *a: None) if quiet else print
    if speeds_kt is None:
        speeds_kt = np.arange(0.0, 205.0, 5.0)
    speeds = [v * FPS_PER_KT for v in speeds_kt]
    say(f"helidyn {__version__} report: {heli.aircraft.name} ({heli.aircraft.source_file})")
    writer = SweepWriter(out, COLUMNS, "airspeed", speeds, name="trim_sweep")
    try:
        sw = sweep(heli, "airspeed", speeds, stop_on_failure=True, progress=progress, on_point=writer)
    finally:
        writer.close()
    good = [r for r in sw.results if r.success]
    vmax_kt = good[-1].condition.airspeed / FPS_PER_KT if good else float("nan")
    limit = next((r.message for r in sw.results if not r.success), "")
    say(f"trim sweep: {len(good)} points up to {vmax_kt:.0f} kt" + (f"; beyond: {limit}" if limit else ""))
    okrows = [r for r in sw.rows if r["success"]]
    sw_ok = type(sw)(sw.variable, sw.values[: len(okrows)], good, okrows)
    plot_sweep(sw_ok, out / "trim_sweep.png")
    # modes against airspeed
    eigs, spd, mode_rows = [], [], []
    for r in good:
        lm = linearize_6dof(r)
        ev = lm.eigenvalues()
        eigs.append(ev)
        kt = r.condition.airspeed / FPS_PER_KT
        spd.append(kt)
        for m in modes(lm):
            mode_rows.append({"airspeed_kt": kt, **m.as_dict()})
    plot_root_locus(spd, eigs, out / "root_locus.png")
    with open(out / "modes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(mode_rows[0]))
        w.writeheader()
        w.writerows(mode_rows)
    # tables at hover, 60, 100 kt
    tables = {}
    mode_tables = {}
    for kt in TABLE_SPEEDS_KT:
        tr = trim(heli, TrimCondition(airspeed=kt * FPS_PER_KT))
        if not tr.success:
            continue
        lm = linearize_6dof(tr)
        tables[kt] = derivative_table(lm)
        mode_tables[kt] = (modes(lm), modes(linearize_full(tr)))
        with open(out / f"derivatives_{int(kt)}kt.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["derivative", "value", "unit"])
            for k, (v, u) in tables[kt].items():
                w.writerow([k, repr(v), u])
        np.savetxt(out / f"F_{int(kt)}kt.csv", lm.A, delimiter=",", header=",".join(lm.states))
        np.savetxt(out / f"G_{int(kt)}kt.csv", lm.B, delimiter=",", header=",".join(lm.controls))
    # responses
    responses = []
    for kt in RESPONSE_SPEEDS_KT:
        tr = trim(heli, TrimCondition(airspeed=kt * FPS_PER_KT))
        if not tr.success:
            continue
        lf = linearize_full(tr)
        for ctl, amp in STANDARD_INPUTS.items():
            inp = ControlInputs(**{ctl: Doublet(start=1.0, amplitude=amp, width=1.0)})
            hist = simulate(  # at sea level far from any ground, as the paper's responses
                tr,
                duration,
                inputs=inp,
                dt=0.01,
                output_dir=out / "runs",
                name=f"{ctl}_doublet_{int(kt)}kt",
                envelope=Envelope(ground=False),
            )
            lin = linear_response(lf, hist, inp)
            fig = out / f"response_{ctl}_{int(kt)}kt.png"
            plot_comparison(hist, lin, fig, f"{amp} in {ctl} doublet at {kt:.0f} kt (solid: nonlinear, dashed: linear)")
            responses.append((kt, ctl, amp, fig, hist.success))
    # trim table
    trim_table = [
        (
            r["airspeed_kt"],
            r["lon_in"],
            r["col_in"],
            r["lat_in"],
            r["ped_in"],
            r["theta_deg"],
            r["phi_deg"],
            r["power_hp"],
        )
        for r in okrows
    ]
    summary = {
        "aircraft": heli.aircraft.name,
        "helidyn_version": __version__,
        "max_trim_speed_kt": vmax_kt,
        "beyond_max_speed": limit,
        "trim": [
            dict(
                zip(
                    ("airspeed_kt", "lon_in", "col_in", "lat_in", "ped_in", "theta_deg", "phi_deg", "power_hp"),
                    row,
                    strict=False,
                )
            )
            for row in trim_table
        ],
        "modes": {f"{int(kt)}kt": [m.as_dict() for m in ms[0]] for kt, ms in mode_tables.items()},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    _write_html(out, heli, sw_ok, vmax_kt, limit, tables, mode_tables, responses, trim_table)
    say(_terminal_summary(trim_table, mode_tables))
    say(f"report: {out / 'report.html'}")
    return summary


def _terminal_summary(trim_table, mode_tables):
    lines = [f"{'kt':>5} {'lon in':>7} {'col in':>7} {'lat in':>7} {'ped in':>7} {'theta':>7} {'phi':>6} {'hp':>6}"]
    for row in trim_table:
        if row[0] % 20 == 0:
            lines.append(
                f"{row[0]:5.0f} {row[1]:7.3f} {row[2]:7.3f} {row[3]:7.3f} {row[4]:7.3f} {row[5]:7.2f} "
                f"{row[6]:6.2f} {row[7]:6.0f}"
            )
    for kt, (ms, _) in mode_tables.items():
        lines.append(
            f"modes at {kt:.0f} kt: "
            + "; ".join(
                f"{m.name} {m.eigenvalue.real:.3f}{f'{m.eigenvalue.imag:+.3f}i' if m.eigenvalue.imag else ''}"
                for m in ms
            )
        )
    return "\n".join(lines)


def _write_html(out, heli, sw, vmax_kt, limit, tables, mode_tables, responses, trim_table):
    e = html.escape
    parts = [
        f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>helidyn report: {e(heli.aircraft.name)}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}} table{{border-collapse:collapse;font-size:90%}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}} th{{background:#eee}} img{{max-width:100%}}</style></head><body>
<h1>{e(heli.aircraft.name)} flight dynamics (helidyn {__version__})</h1>
<p>{e(heli.aircraft.description)}. Aircraft file: {e(heli.aircraft.source_file)}. Model: NASA TM-84281 10-DOF
nonlinear model; options {e(json.dumps(heli.options))}. Units: kt, in (cockpit controls, internal zero convention:
cyclic centred, collective full down, pedals centred), deg, hp.</p>
<h2>1. Trim from hover to the maximum speed</h2>
<p>Trimmed up to {vmax_kt:.0f} kt. {e(("Beyond: " + limit) if limit else "")}</p>
<img src="data:image/png;base64,{_png(out / "trim_sweep.png")}" alt="trim sweep">
<table><tr><th>kt</th><th>lon in</th><th>col in</th><th>lat in</th><th>ped in</th><th>theta deg</th><th>phi deg</th><th>power hp</th></tr>"""
    ]
    for row in trim_table:
        parts.append(
            "<tr>" + "".join(f"<td>{v:.3f}</td>" if i else f"<td>{v:.0f}</td>" for i, v in enumerate(row)) + "</tr>"
        )
    parts.append("</table><p>Data: <a href='trim_sweep.csv'>trim_sweep.csv</a></p>")
    parts.append(f"""<h2>2. Modes against airspeed</h2><img src="data:image/png;base64,{_png(out / "root_locus.png")}" alt="root locus">
<p>Data: <a href='modes.csv'>modes.csv</a></p>""")
    for kt, (ms6, msf) in mode_tables.items():
        parts.append(
            f"<h3>Modes at {kt:.0f} kt</h3><table><tr><th>model</th><th>mode</th><th>eigenvalue</th><th>wn rad/s</th>"
            "<th>zeta</th><th>period s</th><th>t half s</th><th>t double s</th></tr>"
        )
        for label, ms in (("App. I 6-DOF", ms6), ("full order", msf)):
            for m in ms:
                f = lambda v: f"{v:.2f}" if math.isfinite(v) else "-"
                parts.append(
                    f"<tr><td>{label}</td><td style='text-align:left'>{e(m.name)}</td>"
                    f"<td>{m.eigenvalue.real:.4f} {m.eigenvalue.imag:+.4f}i</td><td>{m.wn:.4f}</td>"
                    f"<td>{m.zeta:.3f}</td><td>{f(m.period)}</td><td>{f(m.time_to_half)}</td><td>{f(m.time_to_double)}</td></tr>"
                )
        parts.append("</table>")
    parts.append("<h2>3. Stability and control derivatives (App. I normalisation)</h2>")
    if tables:
        keys = list(next(iter(tables.values())))
        parts.append(
            "<table><tr><th>derivative</th>" + "".join(f"<th>{kt:.0f} kt</th>" for kt in tables) + "<th>unit</th></tr>"
        )
        for k in keys:
            parts.append(
                f"<tr><td style='text-align:left'>{e(k)}</td>"
                + "".join(f"<td>{tables[kt][k][0]:.5g}</td>" for kt in tables)
                + f"<td>{e(next(iter(tables.values()))[k][1])}</td></tr>"
            )
        parts.append("</table>")
    parts.append(
        "<h2>4. Responses to standard inputs</h2><p>Solid: nonlinear 10-DOF simulation (RK4, 0.01 s); "
        "dashed: full-order linear model from the same trim. Data in runs/.</p>"
    )
    for kt, ctl, amp, fig, ok in responses:
        parts.append(
            f"<h3>{amp} in {ctl} doublet at {kt:.0f} kt{'' if ok else ' (run stopped early)'}</h3>"
            f"<img src='data:image/png;base64,{_png(fig)}' alt='{ctl} {kt}'>"
        )
    parts.append("</body></html>")
    (out / "report.html").write_text("\n".join(parts))
