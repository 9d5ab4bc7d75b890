"""``helidyn replay``: re-simulate a recorded flight bit for bit; plot it or send it to FlightGear.

Exit codes: 0 the replay is identical to the recording, bit for bit, and the file holds
every row its header records with the recorded checksum; 1 it is not (rows differ, the
file is truncated or damaged, or the recording is incomplete); 2 the recording cannot be
read (no header, a header without the keys a replay needs, a missing file).  A failed
check is reported even with ``--quiet``.
"""

from __future__ import annotations

from pathlib import Path

from helidyn.cli.common import add_format_option, emit_json, status


def add_parser(subparsers):
    p = subparsers.add_parser(
        "replay",
        help="re-simulate a recorded flight bit for bit; plot or send to FlightGear",
        description="Re-simulate a flight recorded by helidyn fly and check it bit for bit: exit 0 when "
        "the replay is identical to the recording, 1 when it is not (or the file is truncated, damaged "
        "or incomplete), 2 when it cannot be read.",
        epilog="""examples:
  helidyn replay out/flights/flight-20261212-101500.csv --plot replay.png
  helidyn replay out/flights/flight-20261212-101500.csv --format json | jq .ok
""",
    )
    p.add_argument("file", help="flight recording CSV")
    p.add_argument("--plot", metavar="PNG", help="write a plot of the replayed flight")
    p.add_argument("--flightgear", action="store_true", help="send the replayed flight to FlightGear in real time")
    p.add_argument("--fg-host", dest="fg_host", default="127.0.0.1", help="FlightGear host for --flightgear")
    p.add_argument("--fg-port", dest="fg_port", type=int, default=5550, help="FlightGear --native-fdm port")
    add_format_option(p, ("text", "json"))
    p.add_argument("--quiet", action="store_true", help="print only a failed check (and errors)")
    p.set_defaults(func=run)
    return p


def verdict(res) -> tuple[bool, str]:
    """(ok, the one-line verdict) of a :class:`~helidyn.realtime.replay.ReplayResult`."""
    if res.truncated:
        text = res.truncated
    elif res.damaged:
        text = res.damaged
    elif res.identical:
        text = "identical to the recording, bit for bit"
        if res.checksum == "verified":
            text += ", checksum verified"
    else:
        text = f"{res.n_mismatched_rows} rows differ (largest {res.max_abs_diff:.3g}); first: {res.first_mismatch}"
    if res.write_error:
        text += f"; the recording stops at row {res.rows} because writing it failed"
    elif not res.complete:
        text += "; the recording is incomplete (its writer did not close it), so only the rows present were checked"
    return res.identical and res.complete, text


def run(args) -> int:
    from helidyn.realtime.recording import RecordingDamaged, damage_text
    from helidyn.realtime.replay import read_recording, replay

    as_json = args.format == "json"
    try:
        rec = read_recording(args.file)
    except RecordingDamaged as exc:  # the file is there but a row cannot be read: a failed replay
        text = damage_text(exc.row, exc.column, exc.what)
        if as_json:
            emit_json({"file": str(args.file), "ok": False, "frames": 0, "verdict": text})
        else:
            print(f"replayed 0 frames of {args.file}: {text}")
        return 1
    res = replay(rec)
    ok, text = verdict(res)
    flown = (rec.header.get("loop_stats") or {}).get("outcome")
    ended = None if flown in (None, "completed") else (rec.header["loop_stats"].get("last_error") or flown)
    if as_json:
        emit_json(
            {
                "file": str(args.file),
                "ok": ok,
                "frames": res.rows,
                "verdict": text,
                "identical": bool(res.identical),
                "complete": bool(res.complete),
                "checksum": res.checksum,
                "n_mismatched_rows": res.n_mismatched_rows,
                "max_abs_diff": res.max_abs_diff,
                "first_mismatch": res.first_mismatch,
                "truncated": res.truncated,
                "damaged": res.damaged,
                "write_error": res.write_error,
                "notes": list(res.notes),
                "recorded_outcome": flown,
                "recorded_end": ended,
            }
        )
    else:
        if not args.quiet:
            for note in res.notes:
                print(f"note: {note}")
        if not ok or not args.quiet:  # a failed check is reported even with --quiet
            print(f"replayed {res.rows} frames of {args.file}: {text}")
        if ended is not None and not args.quiet:  # how the recorded flight itself ended
            print(f"the recorded flight ended: {ended}")
    if args.plot:
        from helidyn.io.plots import plot_replay

        png = plot_replay(rec.t, res.x, Path(args.plot))
        status(args, f"plot: {png}")
    if args.flightgear:
        _send_to_flightgear(rec, res, args.fg_host, args.fg_port)
    return 0 if ok else 1


def _send_to_flightgear(rec, res, host, port):
    import time as _time

    from helidyn.io.flightgear import FlightGearSender
    from helidyn.realtime.fly import fdm_state
    from helidyn.realtime.replay import helicopter_from_header

    h = helicopter_from_header(rec.header)
    with FlightGearSender(host=host, port=port) as snd:
        t0 = _time.perf_counter()
        for i in range(0, len(rec), max(1, int(round(1.0 / (60.0 * rec.dt))))):
            _time.sleep(max(0.0, rec.t[i] - rec.t[0] - (_time.perf_counter() - t0)))
            snd.send(fdm_state(h, res.x[i], rec.u[i]))
