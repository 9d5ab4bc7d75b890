"""``helidyn trim``: trim at one flight condition.

The result has one name per quantity, the name of the column of the sweep that holds it
(:data:`helidyn.analysis.sweep.COLUMNS`), its unit and a description: :data:`QUANTITIES`.
"""

from __future__ import annotations

from helidyn.cli.common import (
    add_common_options,
    add_condition_options,
    emit,
    output_dir,
    status,
    trim_from_args,
    write_output,
)

EPILOG = """examples:
  helidyn trim --speed 60kt --climb 500fpm
  helidyn trim --speed 80kt --bank 30deg --altitude 2000ft
  helidyn trim --speed 60kt --format json            (one JSON document on stdout)
  helidyn trim --speed 60kt --format csv > trim.csv
  helidyn trim --speed 60kt --output out/trim --output-format json
"""

#: (name, unit, description) of each quantity of a trim, in the order of the text, CSV and JSON
QUANTITIES = (
    ("lon_in", "in", "control lon"),
    ("lon_pct", "% travel", "control lon"),
    ("col_in", "in", "control col"),
    ("col_pct", "% travel", "control col"),
    ("lat_in", "in", "control lat"),
    ("lat_pct", "% travel", "control lat"),
    ("ped_in", "in", "control ped"),
    ("ped_pct", "% travel", "control ped"),
    ("theta0_deg", "deg", "main-rotor collective pitch theta0"),
    ("A1s_deg", "deg", "lateral cyclic pitch A1s"),
    ("B1s_deg", "deg", "longitudinal cyclic pitch B1s"),
    ("theta0_tr_deg", "deg", "tail-rotor collective pitch"),
    ("theta_deg", "deg", "pitch attitude theta"),
    ("phi_deg", "deg", "roll attitude phi"),
    ("psi_deg", "deg", "heading psi"),
    ("a1s_deg", "deg", "flapping a1s (shaft axes)"),
    ("b1s_deg", "deg", "flapping b1s (shaft axes)"),
    ("a1_deg", "deg", "flapping a1 (wind axes)"),
    ("b1_deg", "deg", "flapping b1 (wind axes)"),
    ("mu", "-", "advance ratio"),
    ("lam", "-", "inflow ratio lambda (up positive)"),
    ("lambda_s", "-", "inflow gradient lambda_s (Pitt-Peters)"),
    ("lambda_c", "-", "inflow gradient lambda_c (Pitt-Peters)"),
    ("sideslip_deg", "deg", "sideslip (track from heading)"),
    ("turn_rate_deg_s", "deg/s", "turn rate"),
    ("power_hp", "hp", "total power required"),
    ("power_mr_hp", "hp", "main-rotor power"),
    ("power_tr_hp", "hp", "tail-rotor power"),
    ("torque_mr_ftlb", "ft lb", "main-rotor torque"),
    ("thrust_lb", "lb", "main-rotor thrust"),
    ("tr_thrust_lb", "lb", "tail-rotor thrust"),
    ("max_residual", "-", "max residual / tolerance"),
    ("nfev", "-", "evaluations"),
)

#: the CSV header of trim.csv and of ``--format csv``: a row per quantity
HEADER = ("quantity", "value", "unit", "description")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "trim",
        help="trim at one flight condition",
        description="Trim at one flight condition: controls, blade pitch, attitude, flapping, power.",
        epilog=EPILOG,
    )
    add_common_options(p)
    add_condition_options(p)
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """A trim, a few dozen model evaluations: faster in plain Python (10 ms) than loading numba (0.9 s)."""
    return True


def ahead_of_time(args) -> bool:
    """Trims evaluate the derivative only: an entry point of the ahead-of-time module."""
    return True


def values(res) -> dict:
    """``{name: value}`` of :data:`QUANTITIES` for a trim result."""
    from helidyn.analysis.sweep import row_of

    ac = res.helicopter.aircraft if res.helicopter is not None else None
    row = row_of(res, ac.mass.weight if ac else None, ac.mass.cg_station if ac else None)
    row["psi_deg"] = res.attitude_deg.get("psi")
    return {name: row[name] for name, _, _ in QUANTITIES}


def document(res) -> dict:
    """The JSON document of a trim (``--format json`` and ``trim.json``)."""
    from helidyn import __version__

    ac = res.helicopter.aircraft if res.helicopter is not None else None
    vals = values(res)
    return {
        "helidyn_version": __version__,
        "aircraft": ac.name if ac else None,
        "condition": res.condition.describe(),
        "success": bool(res.success),
        "message": res.message,
        "controls_in": res.controls_in,
        "controls_percent": res.controls_percent,
        "blade_angles_deg": res.blade_angles_deg,
        "attitude_deg": res.attitude_deg,
        "flapping_deg": res.flapping_deg,
        "power_hp": res.power_hp,
        "torque_ftlb": res.torque_ftlb,
        "sideslip_deg": vals["sideslip_deg"],
        "turn_rate_deg_s": vals["turn_rate_deg_s"],
        "residuals": res.residuals,
        "max_residual": res.max_residual,
        "nfev": res.nfev,
        "warnings": list(res.warnings),
        "quantities": [{"name": n, "value": vals[n], "unit": u, "description": d} for n, u, d in QUANTITIES],
    }


def rows(res) -> list:
    """The CSV rows of a trim, header first: a row per quantity, every value in full precision."""
    vals = values(res)
    return [list(HEADER)] + [[n, _exact(vals[n]), u, d] for n, u, d in QUANTITIES]


def _exact(v):
    return repr(float(v)) if isinstance(v, float) else v


def text(res) -> list:
    """The human-readable lines of a trim."""
    vals = values(res)
    lines = [f"trim: {res.condition.describe()}"]
    for n, u, d in QUANTITIES:
        v = vals[n]
        shown = str(v) if n == "nfev" else (f"{v:.3g}" if n == "max_residual" else _fixed(n, v))
        lines.append(f"  {d:<38} {shown:>12} {u}")
    lines += [f"  warning: {w}" for w in res.warnings]
    return lines


def _fixed(name, v):
    digits = 2 if name.endswith(("_pct", "_hp")) else (1 if name.endswith(("_ftlb", "_lb")) else 4)
    return f"{v:.{digits}f}"


def run(args) -> int:
    output_dir(args)  # checked before the trim
    res = trim_from_args(args)
    emit(args, text(res), rows(res), document(res))
    path = write_output(args, "trim", rows(res), document(res))
    if path:
        status(args, f"written: {path}")
    return 0
