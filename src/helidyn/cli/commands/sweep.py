"""``helidyn sweep``: a trim sweep over airspeed, altitude, climb rate, weight or c.g."""

from __future__ import annotations

import os
import signal
import sys
import threading

from helidyn.cli.common import (
    CliError,
    RunFailed,
    add_common_options,
    add_condition_options,
    condition,
    csv_text,
    emit_json,
    emit_jsonl,
    helicopter,
    output_dir,
    quantity,
    status,
)
from helidyn.io.tables import SweepWriter, write_dict_rows_csv, write_json

# the variable -> (quantity kind, default unit) of --from/--to/--step
KINDS = {
    "airspeed": ("speed", "kt"),
    "altitude": ("length", "ft"),
    "climb_rate": ("speed", "fpm"),
    "weight": ("weight", "lb"),
    "cg_station": ("length", "in"),
    "cg_waterline": ("length", "in"),
}


#: the largest sweep the command line runs (a 0.01 kt step over 100 kt)
MAX_POINTS = 10_001


EPILOG = """examples:
  helidyn sweep --from 0kt --to 150kt --step 5kt
  helidyn sweep --variable weight --from 7000lb --to 9500lb --step 500lb --speed 60kt
  helidyn sweep --from 0kt --to 150kt --step 10kt --format jsonl | jq -c '[.airspeed_kt, .power_hp]'
  helidyn sweep --from 0kt --to 150kt --step 10kt --format csv > sweep.csv
files: sweep.csv, sweep.json and sweep.png in --output (default out/sweep), written as the sweep goes
"""

#: the stdout formats of a sweep: text (a table at the end), json (one document at the end),
#: jsonl (a line per point as it is trimmed) and csv (a header, then a row per point as it is trimmed)
FORMATS = ("text", "json", "jsonl", "csv")

#: the x column of the plot for each variable
XCOL = {
    "airspeed": "airspeed_kt",
    "altitude": "altitude_ft",
    "climb_rate": "climb_rate_fpm",
    "weight": "weight_lb",
    "cg_station": "cg_station_in",
    "cg_waterline": "cg_waterline_in",
}


def add_parser(subparsers):
    p = subparsers.add_parser(
        "sweep",
        help="trim sweep (airspeed, altitude, climb rate, weight or c.g.)",
        description="Trims over a range of one variable, each point starting from its neighbour; the "
        "points are written to sweep.csv and sweep.json as they come.",
        epilog=EPILOG,
    )
    add_common_options(p, formats=FORMATS, output=False)
    p.add_argument(
        "--output", metavar="DIR", help="write sweep.csv, sweep.json and sweep.png into DIR (default: out/sweep)"
    )
    add_condition_options(p)
    p.add_argument(
        "--variable",
        default="airspeed",
        help="the swept variable: airspeed, altitude, climb_rate, weight, cg_station, cg_waterline",
    )
    p.add_argument(
        "--from", dest="from_", metavar="VALUE", required=True, help="first value, with unit (e.g. 0kt, 7000lb, 190in)"
    )
    p.add_argument("--to", metavar="VALUE", required=True, help="last value, with unit")
    p.add_argument(
        "--step",
        metavar="VALUE",
        required=True,
        help="step, with unit (> 0; the sweep runs downwards when --to < --from)",
    )
    p.set_defaults(func=run)
    return p


#: a sweep of at most this many points runs the model in plain Python (helidyn.cli.main.main's ``program``):
#: about 10 ms a trim, against 0.9 s for loading numba and about 3 ms a trim compiled
MAX_INTERPRETED = 100


def _range(args):
    """``(first, last, step, points)`` of ``--from``/``--to``/``--step`` in internal units (model not loaded)."""
    var = args.variable
    if var not in KINDS:
        raise CliError(f"--variable {var!r}: allowed {', '.join(KINDS)}")
    kind, unit = KINDS[var]
    lo, hi, st = (
        quantity(getattr(args, n), kind, unit, o) for n, o in (("from_", "--from"), ("to", "--to"), ("step", "--step"))
    )
    if var in ("cg_station", "cg_waterline"):  # stations are in inches
        lo, hi, st = lo * 12.0, hi * 12.0, st * 12.0
    if st is None or st <= 0:
        raise CliError("--step must be > 0")
    span = abs(hi - lo) / st  # may be inf for a step of 1e-320
    if span >= MAX_POINTS:
        count = f"{int(span) + 1}" if span < 1e18 else "more than 1e18"
        raise CliError(
            f"--step {args.step}: {count} points from {args.from_} to {args.to}; at most {MAX_POINTS} allowed"
        )
    return lo, hi, st, int(span) + 1


def interpreted(args) -> bool:
    try:
        return _range(args)[3] <= MAX_INTERPRETED
    except CliError:
        return False  # run reports it


def ahead_of_time(args) -> bool:
    """Trims only, at any number of points: the derivative, an entry point of the ahead-of-time module."""
    return True


def run(args) -> int:
    import numpy as np

    from helidyn.analysis.sweep import COLUMNS, sweep
    from helidyn.io.plots import PLOT_EXTRA, have_matplotlib, plot_sweep

    var = args.variable
    lo, hi, st, _ = _range(args)
    base = condition(args)
    out = output_dir(args, "out/sweep")
    heli = helicopter(args)
    # a sweep may run either way (continuation from the neighbour works both ways)
    values = np.arange(lo, hi + 0.5 * st, st) if hi >= lo else np.arange(lo, hi - 0.5 * st, -st)
    n = len(values)
    fmt = args.format

    def progress(i, total, res):
        status(args, f"\r  {i}/{total} {'ok ' if res.success else 'FAIL'}", end="", flush=True)

    writer = _SweepFiles(out, COLUMNS, var, values, name="sweep")
    if fmt == "csv":
        sys.stdout.write(csv_text([COLUMNS]))
        sys.stdout.flush()

    def on_point(row, h):
        writer(row, h)
        if fmt == "jsonl":
            emit_jsonl(row)
        elif fmt == "csv":
            sys.stdout.write(csv_text([[_csv_value(row.get(k, "")) for k in COLUMNS]]))
            sys.stdout.flush()

    try:
        res = sweep(heli, var, values, base=base, progress=progress, on_point=on_point)
    except KeyboardInterrupt:
        writer.finish(heli, interrupted=True)
        status(args)
        status(
            args,
            f"sweep of {var} interrupted after {len(writer.rows)}/{n} points; "
            f"written: {writer.csv_path}, {writer.json_path}",
        )
        if fmt == "json":  # the points so far, as the document says
            emit_json(writer.document)
        raise
    finally:
        writer.close()
    writer.finish(heli, interrupted=False)
    fails = [r for r in res.results if not r.success]
    status(args)
    summary = f"sweep of {var}: {n - len(fails)}/{n} points trimmed"
    if fmt == "json":
        emit_json(writer.document)
    elif fmt == "text" and not args.quiet:
        for line in text(res.rows, var):
            print(line)
        print(summary)
        for r in fails[:5]:
            print(f"  {r.summary()}")
    status(args, f"written: {writer.csv_path}, {writer.json_path}")
    if len(fails) == n:
        raise RunFailed(f"sweep of {var}: none of the {n} points trimmed (first: {fails[0].summary()})")
    ok = [r for r in res.rows if r["success"]]
    if ok:
        sub = type(res)(res.variable, res.values, [r for r in res.results if r.success], ok)
        xcol = XCOL.get(var, "airspeed_kt")
        if have_matplotlib():
            png = plot_sweep(sub, out / "sweep.png", xcol=xcol, xlabel=xcol)
            status(args, f"plot: {png}")
        else:
            status(args, f"plot: none ({PLOT_EXTRA})")
    return 0


def _csv_value(v):
    return repr(float(v)) if isinstance(v, float) else v


#: the columns of the text table: (column, heading, format)
TEXT_COLUMNS = (
    ("lon_pct", "lon %", "{:7.2f}"),
    ("col_pct", "col %", "{:7.2f}"),
    ("lat_pct", "lat %", "{:7.2f}"),
    ("ped_pct", "ped %", "{:7.2f}"),
    ("theta_deg", "theta deg", "{:9.2f}"),
    ("phi_deg", "phi deg", "{:8.2f}"),
    ("power_hp", "power hp", "{:8.1f}"),
)


def text(rows, var) -> list:
    """The human-readable table of the points: the variable, whether it trimmed, controls, attitude, power."""
    x = XCOL.get(var, "airspeed_kt")
    head = f"{x:>15} {'trim':>4} " + " ".join(f"{h:>{len(f.format(0.0))}}" for _, h, f in TEXT_COLUMNS)
    lines = [head]
    for r in rows:
        if r["success"]:
            cells = " ".join(f.format(r[k]) for k, _, f in TEXT_COLUMNS)
        else:
            cells = "  " + str(r["message"])[:60]
        lines.append(f"{r[x]:15.6g} {'ok' if r['success'] else 'FAIL':>4} {cells}")
    return lines


class _SweepFiles(SweepWriter):
    """The sweep's CSV and JSON written as it goes (:class:`~helidyn.io.tables.SweepWriter`), and at the
    end, :meth:`finish`: the JSON rewritten with ``"interrupted"`` (true when the sweep did not reach
    its last value) and, after an interruption, the CSV rewritten from the same points, so the two
    files always hold the same points (an interruption while the JSON was being rewritten left it one
    point behind the CSV)."""

    def __init__(self, output_dir, columns, variable, values, name="sweep"):
        super().__init__(output_dir, columns, variable, values, name=name)
        self.columns = list(columns)

    def finish(self, heli, interrupted: bool) -> None:
        with _NoSigint():
            self.close()
            rows = list(self.rows)
            if interrupted:
                tmp = self.csv_path + ".tmp"
                write_dict_rows_csv(tmp, rows, self.columns)
                os.replace(tmp, self.csv_path)
            #: what sweep.json holds, and ``--format json`` prints
            self.document = self.payload(heli, rows, interrupted=interrupted, n_points=len(rows))
            write_json(self.json_path, self.document)


class _NoSigint:
    """Ctrl-C ignored while the files are finished (a second one would leave them half done)."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)
        return False
