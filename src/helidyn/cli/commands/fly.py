"""``helidyn fly``: real-time piloted flight (ground contact and ground effect on), FlightGear visuals."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from helidyn.cli.common import CliError, add_common_options, helicopter, quantity


def add_parser(subparsers):
    p = subparsers.add_parser(
        "fly",
        help="real-time piloted flight (ground contact and ground effect on), FlightGear visuals",
        description="Fly the model in real time with a pilot's inputs; every frame is recorded for helidyn replay.",
        epilog="""examples:
  helidyn fly --input keyboard
  helidyn fly --start trim --speed 60kt --input joystick --duration 60s
FlightGear: fgfs --aircraft=ufo --fdm=external --native-fdm=socket,in,60,,5550,udp --lat=37.6189 --lon=-122.3750
record: every frame is written to --record (default out/flights/flight-<time>.csv)
""",
    )
    add_common_options(p, formats=None, output=False)
    p.add_argument("--output", metavar="DIR", help="directory of the default recording (default: out/flights)")
    p.add_argument("--start", choices=("ground", "trim"), default="ground", help="start on the skids, or from a trim")
    p.add_argument("--speed", default="0kt", help="trim airspeed with --start trim")
    p.add_argument("--altitude", default="500ft", help="trim altitude with --start trim")
    p.add_argument(
        "--input",
        choices=("none", "keyboard", "joystick", "flightgear", "json"),
        default="none",
        help="pilot input: none (fixed controls), keyboard/joystick (pygame), FlightGear --native-ctrls, "
        "or the UDP/JSON protocol of helidyn.io.flightgear",
    )
    p.add_argument(
        "--mapping",
        metavar="FILE",
        help="joystick axis/button mapping (TOML) or a built-in one's name, for --input joystick "
        "(default: the built-in mapping for the device plugged in; helidyn joystick lists them)",
    )
    p.add_argument("--input-port", dest="input_port", type=int, help="UDP port for --input flightgear/json")
    p.add_argument("--fg-host", dest="fg_host", default="127.0.0.1", help="FlightGear host for the FDM packets")
    p.add_argument("--fg-port", dest="fg_port", type=int, default=5550, help="FlightGear --native-fdm port")
    p.add_argument("--no-flightgear", action="store_true", help="do not send FDM packets")
    p.add_argument("--origin", help="geodetic origin of the local frame LAT,LON,ALT_FT (deg, deg, ft)")
    p.add_argument("--rate", default="100", help="frame and integration rate, Hz, 25 to 1000")
    p.add_argument("--duration", help="stop after this time, e.g. 60s (default: until Ctrl-C)")
    p.add_argument("--record", metavar="FILE", help="flight recording CSV (a JSON header is written beside it)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """Exit 0 for a clean flight; 1 when it diverged or its recording or stats could not be written."""
    import time as _time

    from helidyn.io.flightgear import DEFAULT_ORIGIN, GeodeticOrigin
    from helidyn.realtime.fly import check_rate, dropped_warning, fly
    from helidyn.realtime.pilots.base import PilotDeviceError
    from helidyn.realtime.recording import RecordingError, check_record_path

    rate = check_rate(args.rate)  # before anything else: one line saying what is allowed
    record = args.record or str(Path(args.output or "out/flights") / f"flight-{_time.strftime('%Y%m%d-%H%M%S')}.csv")
    try:
        check_record_path(record)
    except RecordingError as exc:
        raise CliError(f"--record: {exc}") from None
    heli = helicopter(args, ground_contact=True, ground_effect=True)
    origin = DEFAULT_ORIGIN
    if args.origin:
        try:
            lat, lon, alt = (float(v) for v in args.origin.split(","))
        except ValueError:
            raise CliError(f"--origin {args.origin!r}: write LAT,LON,ALT_FT in degrees and ft") from None
        origin = GeodeticOrigin(lat, lon, alt)
    dur = quantity(args.duration, "time", "s", "--duration") if args.duration else math.inf
    mapping = _joystick_mapping(args) if args.input == "joystick" else args.mapping
    try:
        loop = _fly(fly, args, heli, dur, rate, mapping, origin, record)
    except PilotDeviceError as exc:  # no joystick, or pygame cannot start: one line
        raise CliError(str(exc)) from None
    return _report(args, loop, rate, record, dropped_warning)


def _joystick_mapping(args):
    """The mapping of ``--mapping`` (a file or a built-in name), or the built-in one for the device."""
    from helidyn.realtime.pilots.base import PilotDeviceError
    from helidyn.realtime.pilots.builtin import mapping_for_device, resolve_mapping

    try:
        mapping = resolve_mapping(args.mapping) if args.mapping else mapping_for_device()[0]
    except PilotDeviceError as exc:
        raise CliError(str(exc)) from None
    if not args.quiet:
        print(f"joystick: {mapping.source}")
    return mapping


def _fly(fly, args, heli, dur, rate, mapping, origin, record):
    return fly(
        heli=heli,
        start=args.start,
        speed=quantity(args.speed, "speed", "kt", "--speed") or 0.0,
        altitude=quantity(args.altitude, "length", "ft", "--altitude") or 0.0,
        duration=dur,
        rate_hz=rate,
        input_kind=args.input,
        mapping=mapping,
        input_port=args.input_port,
        fg_host=None if args.no_flightgear else args.fg_host,
        fg_port=args.fg_port,
        origin=origin,
        record=record,
        status=not args.quiet,
        out=sys.stdout,
    )


def _report(args, loop, rate, record, dropped_warning):
    oc = loop.outcome
    if not args.quiet:
        print(loop.stats.summary())
    # what went wrong is printed even with --quiet
    slow = dropped_warning(loop.stats, rate)
    if slow:
        print(slow)
    if loop.fault:
        print(f"stopped: {loop.fault}")
    if oc.recording_error:
        at = "" if oc.stopped_at is None else f"the flight was stopped at t = {oc.stopped_at:.2f} s; "
        print(
            f"helidyn: error: {oc.recording_error}; {at}the recording keeps its first {oc.recording_rows} rows",
            file=sys.stderr,
        )
    for problem in (oc.header_error, oc.stats_error):
        if problem:
            print(f"helidyn: error: {problem}", file=sys.stderr)
    if not args.quiet:  # where the files went: status lines, on stderr
        if not oc.stats_error:
            print(f"stats: {oc.stats_file}", file=sys.stderr)
        print(f"recorded: {record} (replay: helidyn replay {record})", file=sys.stderr)
    if loop.stats.outcome == "interrupted" and not (loop.fault or oc.failed):
        return 130
    return 1 if loop.fault or oc.failed else 0
