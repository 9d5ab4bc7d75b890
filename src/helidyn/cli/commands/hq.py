"""``helidyn hq``: an ADS-33E-PRF handling-qualities assessment, linear and nonlinear, with Levels."""

from __future__ import annotations

import math

from helidyn.cli.common import (
    CliError,
    add_common_options,
    add_condition_options,
    emit,
    output_dir,
    quantity,
    status,
    write_output,
)

EPILOG = """examples:
  helidyn hq --speed 0kt
  helidyn hq --speed 60kt --scas ah1g_example
  helidyn hq --speed 0kt,60kt --format json
  helidyn hq --speed 60kt --axis pitch,roll --linear-only
  helidyn hq --speed 0kt --mte tracking --output out/hq        (hq.csv or hq.json, and the charts)
"""

AXES = ("pitch", "roll", "yaw", "heave")
#: the columns of hq.csv and ``--format csv``
COLUMNS = ("airspeed_kt", "configuration", "metric", "unit", "linear", "nonlinear", "difference_pct", "level")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "hq",
        help="ADS-33E handling qualities: bandwidth, phase delay, quickness, heave, Levels",
        description="An ADS-33E-PRF handling-qualities assessment about a trim: attitude bandwidth and phase delay "
        "per axis and the heave response from the exact linear model and from nonlinear frequency sweeps, "
        "side by side; quickness, large-amplitude rates, coupling, torque and rotor speed from nonlinear runs; "
        "each against the Level boundaries that could be transcribed (docs/howto/hq.md).",
        epilog=EPILOG,
    )
    add_common_options(p)
    add_condition_options(p)
    p.set_defaults(speed="0kt")
    p.add_argument("--axis", default="all", help="axes to assess, comma-separated from pitch, roll, yaw, heave, or all")
    p.add_argument(
        "--mte",
        choices=("other", "tracking"),
        default="other",
        help="mission-task-element category: other (all other MTEs) or tracking (target acquisition and tracking)",
    )
    p.add_argument("--uce", type=int, choices=(1, 2, 3), default=1, help="usable cue environment")
    p.add_argument(
        "--response-type",
        dest="response_type",
        choices=("rate", "attitude"),
        default="rate",
        help="response type: rate (lesser of gain and phase bandwidth) or attitude (phase bandwidth)",
    )
    p.add_argument(
        "--linear-only",
        dest="linear_only",
        action="store_true",
        help="the linear model only: no sweeps, no time-domain runs",
    )
    p.add_argument("--sweep-amplitude", dest="sweep_amplitude", default="0.25in", help="chirp amplitude, e.g. 0.25in")
    p.add_argument("--sweep-from", dest="sweep_from", default="0.08Hz", help="chirp start frequency, e.g. 0.08Hz")
    p.add_argument("--sweep-to", dest="sweep_to", default="3Hz", help="chirp end frequency, e.g. 3Hz")
    p.add_argument("--sweep-duration", dest="sweep_duration", default="90s", help="chirp length, e.g. 90s")
    p.set_defaults(func=run)
    return p


def interpreted(args) -> bool:
    """Linear only: a trim and difference Jacobians, faster in plain Python; with the nonlinear runs,
    minutes of simulated time: compiled."""
    return bool(args.linear_only)


def ahead_of_time(args) -> bool:
    """Linear only: the derivative only, an entry point of the ahead-of-time module."""
    return bool(args.linear_only)


def _axes(text):
    if text.strip() == "all":
        return AXES
    out = tuple(a.strip() for a in text.split(",") if a.strip())
    bad = [a for a in out if a not in AXES]
    if bad or not out:
        raise CliError(f"--axis {text!r}: write all or a comma-separated list of {', '.join(AXES)}")
    return out


def _speeds(text):
    items = [s.strip() for s in str(text).split(",") if s.strip()]
    if not items:
        raise CliError(f"--speed {text!r}: write one or more airspeeds, e.g. 0kt,60kt")
    for s in items:
        quantity(s, "speed", "kt", "--speed")
    return items


def _spec(args):
    from helidyn.hq.nonlinear import SweepSpec

    amp = quantity(args.sweep_amplitude, "length", "in", "--sweep-amplitude") * 12.0  # ft -> in
    f0 = quantity(args.sweep_from, "frequency", "Hz", "--sweep-from")
    f1 = quantity(args.sweep_to, "frequency", "Hz", "--sweep-to")
    dur = quantity(args.sweep_duration, "time", "s", "--sweep-duration")
    checks = (
        ("--sweep-amplitude", args.sweep_amplitude, amp, "a length > 0, e.g. 0.25in"),
        ("--sweep-from", args.sweep_from, f0, "a frequency > 0, e.g. 0.08Hz"),
        ("--sweep-to", args.sweep_to, f1, "a frequency above --sweep-from, e.g. 3Hz"),
        ("--sweep-duration", args.sweep_duration, dur, "a time of at least 10 s, e.g. 90s"),
    )
    for name, text, v, allowed in checks:
        if not (math.isfinite(v) and v > 0):
            raise CliError(f"{name} {text}: must be {allowed}")
    if not f1 > f0:
        raise CliError(f"--sweep-to {args.sweep_to}: must be above --sweep-from {args.sweep_from}")
    if dur < 10.0:
        raise CliError(f"--sweep-duration {args.sweep_duration}: must be at least 10 s")
    if f1 > 10.0:
        raise CliError(f"--sweep-to {args.sweep_to}: at most 10 Hz (the 0.01 s integration step resolves it)")
    return SweepSpec(amplitude_in=amp, f0_hz=f0, f1_hz=f1, duration_s=dur, window_s=min(30.0, dur / 3.0))


def rows(docs) -> list:
    from helidyn.hq.assess import difference_pct, summary_rows

    out = [list(COLUMNS)]
    for d in docs:
        for r in summary_rows(d):
            metric, unit, lv, nv, lvl = r
            vals = [lv, nv, difference_pct(lv, nv), lvl]
            out.append(
                [f"{d['airspeed_kt']:.6g}", d["configuration"], metric, unit, *("" if v is None else v for v in vals)]
            )
    return out


def text(docs) -> list:
    lines = []
    for d in docs:
        lines.append(
            f"handling qualities ({d['configuration']}) at {d['condition']}: "
            f"ADS-33E-PRF {d['regime'].replace('_', ' ')}, "
            f"{d['mte'].replace('_', ' ')}, UCE {d['uce']}, {d['response_type']} response type"
        )
        lines.append(f"  {'metric':<52} {'unit':<7} {'linear':>9} {'nonlinear':>10} {'diff %':>7}  level")
        from helidyn.hq.assess import difference_pct, summary_rows

        for metric, unit, lv, nv, lvl in summary_rows(d):

            def f(v):
                return "-" if v is None else f"{v:9.4g}"

            dp = difference_pct(lv, nv)
            lines.append(
                f"  {metric:<52} {unit:<7} {f(lv):>9} {f(nv):>10} {'-' if dp is None else f'{dp:+.1f}':>7}  {lvl or ''}"
            )
        if "coupling" in d:
            c = d["coupling"]
            y = c["yaw_due_to_collective"]

            def g(v):
                return "-" if v is None else f"{v:.3g}"

            lines.append(
                f"  coupling: pitch due to roll {g(c['pitch_due_to_roll'])}, "
                f"roll due to pitch {g(c['roll_due_to_pitch'])} "
                f"(deg/deg); yaw due to collective r(1 s)/hdot(3 s) {g(y['r1_over_hdot3_deg_s_per_ft_s'])}, "
                f"r(3 s)/hdot(3 s) {g(y['r3_over_hdot3_deg_s_per_ft_s'])} (deg/s per ft/s)"
            )
            t = d["torque_rotor_speed"]
            lines.append(
                f"  {t['step_in']:g} in collective step: torque peak {t['torque']['peak_change_pct']:+.1f} % at "
                f"{t['torque']['time_of_peak_s']:.2f} s, rotor speed min {t['rotor_speed']['min_change_pct']:+.2f} %"
            )
        if "sweep" in d:
            s = d["sweep"]
            lines.append(
                f"  sweeps: {s['amplitude_in']:g} in chirp {s['f0_hz']:g}-{s['f1_hz']:g} Hz "
                f"over {s['duration_s']:g} s, "
                f"loop: {s['loop']}; {s['estimate']}, Hann {s['window_s']:g} s windows, "
                f"coherence >= {s['coherence_min']:g}"
            )
        lines.append("  Levels: only the boundaries transcribed in helidyn.analysis.hq_criteria (docs/howto/hq.md)")
    return lines


def run(args) -> int:
    from helidyn.cli.common import helicopter, trim_from_args
    from helidyn.hq.assess import assess

    out = output_dir(args)  # checked before the work
    axes = _axes(args.axis)
    speeds = _speeds(args.speed)
    spec = None if args.linear_only else _spec(args)
    heli = helicopter(args)
    ident = None
    if not args.linear_only and heli.scas is None:
        from helidyn.api import load_helicopter
        from helidyn.cli.common import aircraft

        ident = load_helicopter(aircraft(args), rpm_mode=args.rpm, scas="ah1g_example")
    docs = []
    for s in speeds:
        args.speed = s
        tr = trim_from_args(args, heli)
        tr_id = trim_from_args(args, ident) if ident is not None else None
        status(args, f"assessing {tr.condition.describe()} ...")
        kw = {"nonlinear": False, "time_domain": False} if args.linear_only else {"spec": spec}
        docs.append(
            assess(
                tr,
                identification_trim=tr_id,
                axes=axes,
                mte=args.mte,
                uce=args.uce,
                response_type=args.response_type,
                **kw,
            )
        )
    from helidyn import __version__

    document = {"helidyn_version": __version__, "standard": "ADS-33E-PRF", "assessments": docs}
    emit(args, text(docs), rows(docs), document)
    path = write_output(args, "hq", rows(docs), document)
    if out is not None:
        from helidyn.io.hq_plots import hq_charts

        pngs = hq_charts(docs, out)
        status(args, f"written: {path}" + "".join(f", {p}" for p in pngs))
    return 0
