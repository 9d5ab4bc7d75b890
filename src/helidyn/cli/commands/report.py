"""``helidyn report``: the main job -- trim sweep, modes, derivatives and responses in one HTML report."""

from __future__ import annotations

from helidyn.cli.common import add_common_options, helicopter, quantity

DEFAULT_OUTPUT = "out/report"


def add_parser(subparsers):
    p = subparsers.add_parser(
        "report",
        help="the main job: trim sweep, modes, derivatives, responses in one HTML report",
        epilog="example: helidyn report --output out/report",
    )
    add_common_options(p)
    p.add_argument(
        "--max-speed", dest="max_speed", help="highest sweep speed (default 200kt; stops at the first failure)"
    )
    p.add_argument("--speed-step", dest="speed_step", help="sweep step (default 5kt)")
    p.add_argument("--duration", default="8s", help="length of each response run")
    p.set_defaults(func=run, output=None)
    return p


def run(args) -> int:
    from helidyn.report import make_report
    from helidyn.units import FPS_PER_KT

    if not args.output:
        args.output = DEFAULT_OUTPUT
    heli = helicopter(args)
    speeds = None
    if args.max_speed or args.speed_step:
        import numpy as np

        hi = (quantity(args.max_speed, "speed", "kt", "--max-speed") or 200 * FPS_PER_KT) / FPS_PER_KT
        st = (quantity(args.speed_step, "speed", "kt", "--speed-step") or 5 * FPS_PER_KT) / FPS_PER_KT
        speeds = np.arange(0.0, hi + 0.5 * st, st)
    make_report(
        args.output,
        heli,
        speeds_kt=speeds,
        duration=quantity(args.duration, "time", "s", "--duration"),
        quiet=args.quiet,
    )
    return 0
