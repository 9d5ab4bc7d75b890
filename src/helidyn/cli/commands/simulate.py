"""``helidyn simulate``: a nonlinear simulation from a trim with pilot inputs, turbulence and wind."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from helidyn.cli.common import (
    CliError,
    add_common_options,
    add_condition_options,
    add_output_options,
    emit_json,
    file_format,
    helicopter,
    output_dir,
    quantity,
    status,
    trim_from_args,
)

#: what stdout gets: text (a summary), json (the summary as one document), jsonl (the history, an
#: object a row), csv (the history as written, which needs --output-format csv); parquet: the old
#: spelling of --output-format parquet
FORMATS = ("text", "json", "jsonl", "csv", "parquet")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "simulate",
        help="nonlinear simulation from a trim with pilot inputs",
        description="A nonlinear simulation from a trim: pilot inputs, turbulence, wind, SCAS; the time "
        "history is written to simulation.csv (or .parquet) and its metadata to simulation.json.",
        epilog="""examples:
  helidyn simulate --speed 60kt --duration 10s --input lon=doublet,amplitude=0.5,start=1,width=1
  helidyn simulate --speed 80kt --turbulence moderate --seed 1 --scas ah1g_example --plot
  helidyn simulate --speed 60kt --duration 5s --format json | jq .outcome
  helidyn simulate --speed 60kt --duration 5s --output-rate 10Hz --format csv > history.csv
  helidyn simulate --speed 60kt --duration 5s --output-rate 1Hz --format jsonl | jq -c '[.t, .q]'
input kinds: step, pulse, doublet, 3211, ramp, sweep (f0, f1, duration), csv (path);
  amplitude in in or %; controls lon, col, lat, ped, throttle (a fraction of the engine's switch:
  throttle=step,amplitude=-1,start=2 is --engine-failure 2s)
files: simulation.csv (or .parquet), simulation.json, simulation.png in --output (default out/simulate)
""",
    )
    # stdout: text (a summary), json (the summary as a document) or csv (the history); the history's
    # file: CSV, or Parquet (needs pyarrow); ``--format parquet``, the old spelling of
    # ``--output-format parquet``, is still understood
    add_common_options(
        p,
        formats=FORMATS,
        output=False,
        meaning={
            "json": "the summary as one strict JSON document",
            "jsonl": "the time history, one JSON object a row ({column: value}), read back from its file",
            "csv": "the time history as written (needs --output-format csv)",
            "parquet": "the old spelling of --output-format parquet",
        },
    )
    add_output_options(
        p, ("csv", "parquet"), help="write the history and its metadata into DIR (default: out/simulate)"
    )
    add_condition_options(p)
    # a run has a ground (the terrain, 0 ft unless --terrain): it starts above it by default
    p.set_defaults(altitude="500ft")
    p.add_argument(
        "--terrain",
        default="0ft",
        metavar="ELEVATION|none",
        help="terrain elevation, e.g. 100ft; the run ends when the skids reach it; "
        "none: no ground (flight far from any ground)",
    )
    p.add_argument(
        "--limit",
        action="append",
        metavar="NAME=VALUE",
        help="a limit of the flight envelope that ends the run: rotor_speed_max=130%%, rotor_speed_min=50%%, "
        "airspeed_max=300kt, load_factor_max=8g, load_factor_min=-4g, angular_rate_max=360deg/s (the "
        "defaults); repeatable",
    )
    p.add_argument(
        "--engine-failure",
        dest="engine_failure",
        metavar="TIME",
        help="the engine fails (throttle switch to 0) at this time, e.g. 2s: an autorotation entry",
    )
    p.add_argument("--duration", default="10s", help="simulated time, e.g. 10s")
    p.add_argument("--dt", default="0.01s", help="integration step (RK4), e.g. 0.01s")
    p.add_argument("--input", action="append", metavar="CONTROL=KIND,key=value,...", help="pilot input; repeatable")
    p.add_argument(
        "--turbulence",
        choices=("off", "light", "moderate", "severe"),
        default="off",
        help="Dryden turbulence (MIL-F-8785) severity",
    )
    p.add_argument("--seed", type=int, default=0, help="turbulence random seed (same seed, same run)")
    p.add_argument("--wind", help="mean wind SPEED@FROM, e.g. 20kt@270deg (direction it blows from)")
    p.add_argument(
        "--wind-profile",
        dest="wind_profile",
        choices=("constant", "log"),
        default="constant",
        help="wind speed constant with height, or a logarithmic profile from the 20 ft value",
    )
    p.add_argument(
        "--output-rate",
        dest="output_rate",
        metavar="RATE",
        help="rows written per simulated second, e.g. 10Hz (must divide the step rate; default: every step)",
    )
    p.add_argument("--output-every", dest="output_every", type=int, metavar="N", help="a row every N steps")
    p.add_argument(
        "--columns",
        metavar="LIST",
        help="columns written, comma-separated names or groups: states, controls, gusts, outputs, commands, "
        "components, all (default all; t always first)",
    )
    p.add_argument("--list-columns", dest="list_columns", action="store_true", help="print the columns and exit")
    p.add_argument("--plot", action="store_true", help="write a PNG of the response")
    p.add_argument("--linear", action="store_true", help="with --plot: overlay the linear model's response")
    p.set_defaults(func=run)
    return p


def parse_input(spec, travel):
    """'lon=doublet,amplitude=0.5,start=1,width=1' -> (control, Input)."""
    from helidyn.sim.inputs.spec import parse_control_input

    try:
        return parse_control_input(spec, travel)
    except ValueError as exc:
        raise CliError(f"--input {spec!r}: {exc}") from None


#: exit code of each run outcome: 0 completed, 130 interrupted (as Ctrl-C), 1 any other end
OUTCOME_EXIT_CODES = {"completed": 0, "ground impact": 1, "envelope exceeded": 1, "diverged": 1, "interrupted": 130}


def envelope_from_args(args):
    """``(Envelope, terrain elevation ft or None)`` of ``--terrain`` and ``--limit``."""
    from helidyn.integrate.envelope import Envelope

    text = str(args.terrain).strip()
    ground = text.lower() != "none"
    terrain = quantity(text, "length", "ft", "--terrain") if ground else None
    limits = {}
    for item in args.limit or ():
        if "=" not in item:
            raise CliError(f"--limit {item!r}: write NAME=VALUE, e.g. --limit rotor_speed_max=120%")
        k, v = item.split("=", 1)
        limits[k.strip()] = v.strip()
    try:
        return Envelope.from_user(ground=ground, **limits), terrain
    except ValueError as exc:
        raise CliError(f"--limit: {exc}") from None


def ahead_of_time(args) -> bool:
    """The trim, the compiled simulation loop and the history's CSV text: entry points of the
    ahead-of-time module (a wind or a linear overlay adds model evaluations from Python, which it
    covers too)."""
    return True


def run(args) -> int:
    from helidyn.model.controls import full_travel
    from helidyn.sim.inputs import ControlInputs
    from helidyn.sim.output import COLUMN_GROUPS, select_columns
    from helidyn.sim.run import simulate
    from helidyn.units import DEG_PER_RAD

    if args.format == "parquet":  # the old spelling of --output-format parquet
        args.format, args.output_format = "text", args.output_format or "parquet"
    if args.format == "csv" and file_format(args) != "csv":
        raise CliError("--format csv prints the history's CSV: it needs --output-format csv")
    if args.list_columns:
        grouped = {c for g in COLUMN_GROUPS.values() if g for c in g}
        groups = {group: list(names) for group, names in COLUMN_GROUPS.items() if names is not None}
        groups["other"] = [c for c in select_columns(None) if c not in grouped]
        if args.format == "json":
            emit_json(groups)
        else:
            for group, names in groups.items():
                print(f"{group}: {', '.join(names)}")
        return 0
    try:
        cols = select_columns(args.columns)
    except ValueError as exc:
        raise CliError(f"--columns: {exc}") from None
    if args.output_rate is not None and args.output_every is not None:
        raise CliError("give --output-rate or --output-every, not both")
    if args.output_every is not None and args.output_every < 1:
        raise CliError(f"--output-every {args.output_every}: must be an integer >= 1 (steps)")
    rate = None if args.output_rate is None else quantity(args.output_rate, "frequency", "Hz", "--output-rate")
    envelope, terrain = envelope_from_args(args)
    duration = quantity(args.duration, "time", "s", "--duration")
    dt = quantity(args.dt, "time", "s", "--dt")
    if args.seed < 0:
        raise CliError(f"--seed {args.seed}: must be an integer >= 0")
    wind = None
    if args.wind:
        from helidyn.environment.wind import WindProfile

        if "@" not in args.wind:
            raise CliError(f"--wind {args.wind!r}: write SPEED@FROM, e.g. 20kt@270deg")
        spd, frm = args.wind.split("@", 1)
        spd = quantity(spd, "speed", "kt", "--wind")
        frm = quantity(frm, "angle", "deg", "--wind") * DEG_PER_RAD
        wind = WindProfile(spd, frm, log_profile=args.wind_profile == "log")
    out = output_dir(args, "out/simulate")  # checked before any work
    if args.plot:
        from helidyn.io.plots import require_matplotlib

        require_matplotlib()  # the plot extra, before the run
    heli = helicopter(args)
    travel = full_travel(heli.aircraft)
    specs = {}
    for s in args.input or ():
        ctl, inp = parse_input(s, travel)
        specs[ctl] = specs[ctl] + inp if ctl in specs else inp
    if args.engine_failure is not None:
        from helidyn.sim.inputs import engine_failure

        t_fail = quantity(args.engine_failure, "time", "s", "--engine-failure")
        if not 0.0 <= t_fail:
            raise CliError(f"--engine-failure {args.engine_failure}: must be a time >= 0 s")
        specs["throttle"] = (
            specs["throttle"] + engine_failure(t_fail) if "throttle" in specs else engine_failure(t_fail)
        )
    inputs = ControlInputs(**specs) if specs else None
    res = trim_from_args(args, heli)

    def progress(t, total):
        status(args, f"\r  t = {t:6.2f} / {total:.2f} s", end="", flush=True)

    turb = None
    if args.turbulence != "off":
        from helidyn.environment.turbulence import DrydenTurbulence

        turb = DrydenTurbulence.for_aircraft(heli.aircraft, dt, seed=args.seed, severity=args.turbulence)

    try:
        hist = simulate(
            res,
            duration,
            inputs=inputs,
            dt=dt,
            output_dir=out,
            name="simulation",
            progress=progress,
            turbulence=turb,
            wind=wind,
            output_every=args.output_every,
            output_rate_hz=rate,
            columns=cols,
            output_format=file_format(args),
            in_memory=False if not args.plot else None,
            envelope=envelope,
            ground_elevation=terrain,
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    status(args)  # ends the progress line
    summary = f"simulation from {res.condition.describe()}: {hist.message}; {hist.meta['rows']} rows"
    png = None
    if args.plot:
        from helidyn.analysis.linearize import linearize_full
        from helidyn.io.plots import plot_comparison
        from helidyn.sim.run import linear_response

        lin = linear_response(linearize_full(res), hist, inputs) if args.linear else None
        png = plot_comparison(hist, lin, Path(out) / "simulation.png", res.condition.describe())
    if args.format == "json":
        emit_json(document(res, hist, png))
    elif args.format == "csv":
        with open(hist.output_path) as f:
            shutil.copyfileobj(f, sys.stdout)
        sys.stdout.flush()
    elif args.format == "jsonl":
        emit_history_jsonl(hist)
    elif not args.quiet:
        print(summary)
    if args.quiet and not hist.success:  # --quiet still says when a run did not complete
        print(f"helidyn: {hist.outcome}: {hist.message}", file=sys.stderr)
    status(args, f"written: {hist.output_path}, {hist.json_path}")
    if png:
        status(args, f"plot: {png}")
    return OUTCOME_EXIT_CODES[hist.outcome]


def emit_history_jsonl(hist, block_rows=2000) -> None:
    """The history as JSON Lines on stdout, a row an object ``{column: value}`` (non-finite values as
    null), read from the run's file a block at a time, so a long run needs no more memory than a block."""
    from helidyn.cli.common import emit_jsonl

    names = list(hist.columns)
    if str(hist.output_path).endswith(".parquet"):
        import pyarrow.parquet as pq

        for batch in pq.ParquetFile(hist.output_path).iter_batches(batch_size=block_rows):
            cols = [batch.column(i).to_pylist() for i in range(batch.num_columns)]
            for row in zip(*cols, strict=True):
                emit_jsonl(dict(zip(names, row, strict=True)))
        return
    with open(hist.output_path) as f:
        f.readline()  # the header: the names are the history's columns
        for line in f:
            emit_jsonl(dict(zip(names, (float(v) for v in line.rstrip("\n").split(",")), strict=True)))


def document(res, hist, png=None) -> dict:
    """The JSON document of a simulation (``--format json``): how it ended, the files and the
    metadata written to simulation.json."""
    return {
        "condition": res.condition.describe(),
        "outcome": hist.outcome,
        "success": bool(hist.success),
        "message": hist.message,
        "rows": hist.meta.get("rows"),
        "files": {
            "history": str(hist.output_path),
            "metadata": str(hist.json_path),
            "plot": None if png is None else str(png),
        },
        "metadata": hist.meta,
    }
