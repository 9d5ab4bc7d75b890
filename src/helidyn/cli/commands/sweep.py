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
    helicopter,
    output_dir,
    quantity,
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

    def progress(i, total, res):
        if not args.quiet:
            print(f"\r  {i}/{total} {'ok ' if res.success else 'FAIL'}", end="", flush=True, file=sys.stderr)

    writer = _SweepFiles(out, COLUMNS, var, values, name="sweep")
    try:
        res = sweep(heli, var, values, base=base, progress=progress, on_point=writer)
    except KeyboardInterrupt:
        writer.finish(heli, interrupted=True)
        if not args.quiet:
            print(file=sys.stderr)
            print(
                f"sweep of {var} interrupted after {len(writer.rows)}/{n} points; "
                f"written {writer.csv_path}, {writer.json_path}"
            )
        raise
    finally:
        writer.close()
    writer.finish(heli, interrupted=False)
    fails = [r for r in res.results if not r.success]
    if not args.quiet:
        print(file=sys.stderr)
        print(f"sweep of {var}: {n - len(fails)}/{n} points trimmed; written {writer.csv_path}, {writer.json_path}")
        for r in fails[:5]:
            print(f"  {r.summary()}")
    if len(fails) == n:
        raise RunFailed(f"sweep of {var}: none of the {n} points trimmed (first: {fails[0].summary()})")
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
        if have_matplotlib():
            png = plot_sweep(sub, out / "sweep.png", xcol=xcol, xlabel=xcol)
            if not args.quiet:
                print(f"plot: {png}")
        elif not args.quiet:
            print(f"plot: none ({PLOT_EXTRA})")
    return 0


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
        from helidyn import __version__

        with _NoSigint():
            self.close()
            rows = list(self.rows)
            if interrupted:
                tmp = self.csv_path + ".tmp"
                write_dict_rows_csv(tmp, rows, self.columns)
                os.replace(tmp, self.csv_path)
            write_json(
                self.json_path,
                {
                    "helidyn_version": __version__,
                    "aircraft": heli.aircraft.name,
                    "aircraft_source": heli.aircraft.source_file,
                    "options": heli.options,
                    "variable": self.variable,
                    "values": self.values,
                    "interrupted": interrupted,
                    "n_points": len(rows),
                    "points": rows,
                },
            )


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
