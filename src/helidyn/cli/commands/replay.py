"""``helidyn replay``: re-simulate a recorded flight bit for bit; plot it or send it to FlightGear."""

from __future__ import annotations

from pathlib import Path


def add_parser(subparsers):
    p = subparsers.add_parser(
        "replay",
        help="re-simulate a recorded flight bit for bit; plot or send to FlightGear",
        epilog="example: helidyn replay out/flights/flight-20261212-101500.csv --plot replay.png",
    )
    p.add_argument("file", help="flight recording CSV")
    p.add_argument("--plot", metavar="PNG", help="write a plot of the replayed flight")
    p.add_argument("--flightgear", action="store_true", help="send the replayed flight to FlightGear in real time")
    p.add_argument("--fg-host", dest="fg_host", default="127.0.0.1")
    p.add_argument("--fg-port", dest="fg_port", type=int, default=5550)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from helidyn.realtime.recording import read_recording, replay

    rec = read_recording(args.file)
    res = replay(rec)
    if res.truncated:
        verdict = res.truncated
    elif res.identical:
        verdict = "identical to the recording, bit for bit"
    else:
        verdict = f"{res.n_mismatched_rows} rows differ (largest {res.max_abs_diff:.3g}); first: {res.first_mismatch}"
    if not res.complete:
        verdict += "; the recording is incomplete (its writer did not close it), so only the rows present were checked"
    ok = res.identical and res.complete
    if not ok or not args.quiet:  # a failed check is reported even with --quiet
        print(f"replayed {res.rows} frames of {args.file}: {verdict}")
    if args.plot:
        from helidyn.io.plots import plot_replay

        png = plot_replay(rec.t, res.x, Path(args.plot))
        if not args.quiet:
            print(f"plot: {png}")
    if args.flightgear:
        _send_to_flightgear(rec, res, args.fg_host, args.fg_port)
    return 0 if ok else 1


def _send_to_flightgear(rec, res, host, port):
    import time as _time

    from helidyn.io.flightgear import FlightGearSender
    from helidyn.realtime.fly import fdm_state
    from helidyn.realtime.recording import helicopter_from_header

    h = helicopter_from_header(rec.header)
    with FlightGearSender(host=host, port=port) as snd:
        t0 = _time.perf_counter()
        for i in range(0, len(rec), max(1, int(round(1.0 / (60.0 * rec.dt))))):
            _time.sleep(max(0.0, rec.t[i] - rec.t[0] - (_time.perf_counter() - t0)))
            snd.send(fdm_state(h, res.x[i], rec.u[i]))
