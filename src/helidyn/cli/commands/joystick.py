"""``helidyn joystick``: the joysticks pygame sees, their axes and buttons live, the built-in mappings.

To write or check a mapping: ``helidyn joystick`` lists every device with the built-in mapping
``helidyn fly --input joystick`` would choose for it, then shows one device's axes, buttons and
hats as they move (and, with ``--mapping``, the controls that mapping makes of them).
"""

from __future__ import annotations

import math
import sys
import time

from helidyn.cli.common import CliError, RunFailed, quantity

#: refresh of the live display, Hz
RATE_HZ = 20.0


def add_parser(subparsers):
    p = subparsers.add_parser(
        "joystick",
        help="list joysticks and show their axes and buttons live (to write or check a mapping)",
        epilog="examples:\n  helidyn joystick                      list, then watch device 0 (Ctrl-C ends)\n"
        "  helidyn joystick --once               list and one reading\n"
        "  helidyn joystick --mapping stick.toml --duration 20s   also the controls it gives\n"
        "  helidyn joystick --builtin gamepad > pad.toml          start a mapping from a built-in one",
    )
    p.add_argument("--device", type=int, default=None, help="the device to watch (default: the one fly would use)")
    p.add_argument(
        "--mapping", metavar="FILE", help="also show the controls this mapping (a file or a built-in name) gives"
    )
    p.add_argument(
        "--layout",
        choices=("joystick", "gamepad"),
        help="number the axes and buttons as the device reports them, or in SDL's game-controller layout "
        '(what a mapping with layout = "gamepad" uses; default for a game controller)',
    )
    p.add_argument("--duration", help="watch for this long, e.g. 10s (default: until Ctrl-C)")
    p.add_argument("--once", action="store_true", help="list and print one reading, then stop")
    p.add_argument(
        "--builtin",
        nargs="?",
        const="",
        metavar="NAME",
        help="list the built-in mappings, or print one (TOML) to start a mapping of your own from",
    )
    p.add_argument("--quiet", action="store_true", help="print only the readings")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    if args.builtin is not None:
        return _builtin(args.builtin)
    duration = quantity(args.duration, "time", "s", "--duration") if args.duration else math.inf
    if duration <= 0:
        raise CliError(f"--duration {args.duration}: must be > 0")
    if args.device is not None and args.device < 0:
        raise CliError(f"--device {args.device}: must be >= 0")
    from helidyn.realtime.pilots.base import PilotDeviceError, _pygame
    from helidyn.realtime.pilots.builtin import devices, mapping_for_device

    try:
        pg = _pygame()
        devs = devices(pg)
    except PilotDeviceError as exc:
        raise CliError(str(exc)) from None
    if not devs:
        raise RunFailed("no joystick found (pygame sees 0 devices); plug one in and run helidyn joystick again")
    if not args.quiet:
        for d in devs:
            kind = ", a game controller" if d.gamepad else ""
            fits = f"built-in mapping {d.builtin}" if d.builtin else "no built-in mapping fits: write one"
            counts = f"{_n(d.n_axes, 'axis', 'axes')}, {_n(d.n_buttons, 'button')}, {_n(d.n_hats, 'hat')}"
            print(f"joystick {d.index}: {d.name!r}: {counts}{kind}; {fits}")
    if args.device is None:
        try:
            index = mapping_for_device(pg)[1].index
        except PilotDeviceError:
            index = 0
    else:
        index = args.device
        if index >= len(devs):
            raise CliError(f"--device {index}: pygame sees {len(devs)} joystick(s), 0..{len(devs) - 1}")
    js = pg.joystick.Joystick(index)
    js.init()
    layout = args.layout or ("gamepad" if devs[index].gamepad else "joystick")
    if layout == "gamepad":
        from helidyn.realtime.pilots.joystick import GamepadDevice

        try:
            js = GamepadDevice.open(pg, js, f"--layout gamepad: joystick {index}")
        except PilotDeviceError as exc:
            raise CliError(str(exc)) from None
    events: list = []  # each frame's events, drained here and handed to the pilot
    pilot = _pilot(args.mapping, pg, index, events) if args.mapping else None
    if not args.quiet:
        what = f"; controls by {pilot.mapping.source}" if pilot else ""
        print(f"watching joystick {index} in the {layout} layout{what}" + ("" if args.once else " (Ctrl-C ends)"))
    return _watch(pg, js, pilot, events, 0.0 if args.once else duration)


def _builtin(name: str) -> int:
    from helidyn.realtime.pilots.builtin import BUILTIN_MAPPINGS, builtin_text

    if not name:
        for key, (what, patterns) in BUILTIN_MAPPINGS.items():
            chosen = f"chosen for names containing {' or '.join(repr(p) for p in patterns)}" if patterns else ""
            if key == "gamepad":
                chosen = "chosen for a game controller"
            elif key == "generic_stick":
                chosen = "chosen for any other device with 4 axes or more"
            print(f"{key:28s} {what}; {chosen}")
        return 0
    if name not in BUILTIN_MAPPINGS:
        raise CliError(f"--builtin {name!r}: no built-in mapping of that name; built-in: {', '.join(BUILTIN_MAPPINGS)}")
    sys.stdout.write(builtin_text(name))
    return 0


def _pilot(spec, pg, index, events):
    """A JoystickPilot on device ``index`` with the mapping ``spec``, fed the events this command drains."""
    import dataclasses

    from helidyn.realtime.pilots import JoystickPilot
    from helidyn.realtime.pilots.base import PilotDeviceError
    from helidyn.realtime.pilots.builtin import resolve_mapping

    m = dataclasses.replace(resolve_mapping(spec), device_index=index, device_name=None)
    try:
        return JoystickPilot(m, event_source=lambda: events)
    except PilotDeviceError as exc:
        raise CliError(f"--mapping {spec}: {exc}") from None


def _reading(js, pilot) -> str:
    axes = " ".join(f"{i}:{js.get_axis(i):+.3f}" for i in range(js.get_numaxes()))
    down = [str(b) for b in range(js.get_numbuttons()) if js.get_button(b)]
    hats = " ".join(str(js.get_hat(h)) for h in range(js.get_numhats()))
    text = f"axes {axes}  buttons {' '.join(down) or '-'}"
    if hats:
        text += f"  hats {hats}"
    if pilot is not None:
        u = pilot()
        text += "  controls " + " ".join(
            f"{n} {v:.2f}" for n, v in zip(("lon", "col", "lat", "ped", "throttle"), u, strict=True)
        )
    return text


def _watch(pg, js, pilot, events, duration) -> int:
    """Print readings until ``duration`` s have passed (0: one reading); a line each at a pipe."""
    live = sys.stdout.isatty()
    t0 = time.monotonic()
    period = 1.0 / RATE_HZ if live else 0.5
    gone = getattr(pg, "JOYDEVICEREMOVED", None)
    me = js.get_instance_id()
    try:
        while True:
            events[:] = pg.event.get()
            if any(getattr(e, "type", None) == gone and getattr(e, "instance_id", None) == me for e in events):
                if live:
                    print()
                raise RunFailed(f"joystick {js.get_name()!r} was unplugged")
            line = _reading(js, pilot)
            if live:
                sys.stdout.write("\r" + line + "\033[K")
            else:
                sys.stdout.write(line + "\n")
            sys.stdout.flush()
            elapsed = time.monotonic() - t0
            if elapsed >= duration:
                break
            time.sleep(min(period, duration - elapsed))
    except KeyboardInterrupt:
        pass  # Ctrl-C is how a watch without --duration ends
    if live:
        print()
    return 0


def _n(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"
