"""``helidyn sweep``: a trim sweep over airspeed, altitude, climb rate, weight or c.g."""

from __future__ import annotations

import sys
from pathlib import Path

from helidyn.cli.common import CliError, add_common_options, add_condition_options, condition, helicopter, quantity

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


def add_parser(subparsers):
    p = subparsers.add_parser(
        "sweep",
        help="trim sweep (airspeed, altitude, climb rate, weight or c.g.)",
        epilog="example: helidyn sweep --from 0kt --to 150kt --step 5kt",
    )
    add_common_options(p)
    add_condition_options(p)
    p.add_argument(
        "--variable",
        default="airspeed",
        help="airspeed (default), altitude, climb_rate, weight, cg_station, cg_waterline",
    )
    p.add_argument("--from", dest="from_", required=True, help="first value, with unit (e.g. 0kt, 7000lb, 190in)")
    p.add_argument("--to", required=True, help="last value")
    p.add_argument("--step", required=True, help="step")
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
    lo, hi, st = (quantity(getattr(args, n), kind, unit, f"--{n}") for n in ("from_", "to", "step"))
    if var in ("cg_station", "cg_waterline"):  # stations are in inches
        lo, hi, st = lo * 12.0, hi * 12.0, st * 12.0
    if st is None or st <= 0:
        raise CliError("--step must be > 0")
    npts = int(abs(hi - lo) / st) + 1
    if npts > MAX_POINTS:
        raise CliError(
            f"--step {args.step}: {npts} points from {args.from_} to {args.to}; at most {MAX_POINTS} allowed"
        )
    return lo, hi, st, npts


def interpreted(args) -> bool:
    try:
        return _range(args)[3] <= MAX_INTERPRETED
    except CliError:
        return False  # run reports it


def run(args) -> int:
    import numpy as np

    from helidyn.analysis.sweep import COLUMNS, sweep
    from helidyn.io.plots import plot_sweep
    from helidyn.io.tables import SweepWriter

    var = args.variable
    lo, hi, st, _ = _range(args)
    heli = helicopter(args)
    # a sweep may run either way (continuation from the neighbour works both ways)
    values = np.arange(lo, hi + 0.5 * st, st) if hi >= lo else np.arange(lo, hi - 0.5 * st, -st)
    base = condition(args)
    n = len(values)

    def progress(i, total, res):
        if not args.quiet:
            print(f"\r  {i}/{total} {'ok ' if res.success else 'FAIL'}", end="", flush=True, file=sys.stderr)

    out = args.output or "out/sweep"
    writer = SweepWriter(out, COLUMNS, var, values, name="sweep")
    try:
        res = sweep(heli, var, values, base=base, progress=progress, on_point=writer)
    finally:
        writer.close()
    if not args.quiet:
        print(file=sys.stderr)
        fails = [r for r in res.results if not r.success]
        print(f"sweep of {var}: {n - len(fails)}/{n} points trimmed; written {writer.csv_path}, {writer.json_path}")
        for r in fails[:5]:
            print(f"  {r.summary()}")
    ok = [r for r in res.rows if r["success"]]
    if ok:
        sub = type(res)(res.variable, res.values, [r for r in res.results if r.success], ok)
        xcol = {
            "airspeed": "airspeed_kt",
            "altitude": "altitude_ft",
            "climb_rate": "climb_rate_fpm",
            "weight": "weight_lb",
            "cg_station": "cg_station_in",
        }.get(var, "airspeed_kt")
        png = plot_sweep(sub, Path(out) / "sweep.png", xcol=xcol, xlabel=xcol)
        if not args.quiet:
            print(f"plot: {png}")
    return 0
