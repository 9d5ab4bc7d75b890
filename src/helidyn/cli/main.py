"""The ``helidyn`` command line: a thin layer over the Python API.

Every command accepts ``--aircraft FILE`` (or a built-in name), repeated
``--set NAME=VALUE`` overrides and ``--quiet``.  Quantities take units:
``--speed 60kt``, ``--climb 500fpm``, ``--bank 30deg``.  Errors are one line
on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from helidyn.config.loader import ConfigError, iter_parameters, load_aircraft
from helidyn.units import DEG_PER_RAD, FPS_PER_KT, parse_quantity

EPILOG = """examples:
  helidyn info
  helidyn trim --speed 60kt
  helidyn trim --speed 80kt --bank 30deg --altitude 2000ft
  helidyn sweep --from 0kt --to 150kt --step 10kt --output out/sweep
  helidyn linearize --speed 100kt --output out/lin --format json
  helidyn modes --speed 60kt --full
  helidyn simulate --speed 60kt --duration 10s --input lon=doublet,amplitude=0.5,start=1,width=1
  helidyn simulate --speed 80kt --altitude 500ft --turbulence moderate --seed 1 --scas ah1g_example
  helidyn report --output out/report
  helidyn study run example --output out/study      (Dask; helidyn study --help)
"""


class CliError(ValueError):
    pass


def S_INDEX(name):
    from helidyn.model.state import index
    return index(name)


def _parse_sets(items):
    out = {}
    for item in items or ():
        if "=" not in item:
            raise CliError(f"--set {item!r}: write NAME=VALUE, e.g. --set weight=8500")
        k, v = item.split("=", 1)
        v = v.strip()
        try:
            val = int(v) if v.lstrip("-").isdigit() else float(v)
        except ValueError:
            val = v
        out[k.strip()] = val
    return out


def _helicopter(args):
    from helidyn.model.helicopter import Helicopter

    ac = load_aircraft(args.aircraft, overrides=_parse_sets(args.set))
    return Helicopter(ac, rpm_mode=args.rpm, scas=getattr(args, "scas", None))


def _q(text, kind, default_unit, name):
    if text is None:
        return None
    try:
        return parse_quantity(text, kind, default_unit)
    except ValueError as exc:
        raise CliError(f"{name}: {exc}") from None


def _condition(args):
    from helidyn.analysis.trim import TrimCondition

    return TrimCondition(
        airspeed=_q(args.speed, "speed", "kt", "--speed") or 0.0,
        altitude=_q(args.altitude, "length", "ft", "--altitude") or 0.0,
        climb_rate=_q(args.climb, "speed", "fpm", "--climb"),
        flight_path_angle=_q(args.gamma, "angle", "deg", "--gamma"),
        sideslip=_q(args.sideslip, "angle", "deg", "--sideslip") or 0.0,
        heading=_q(args.heading, "angle", "deg", "--heading") or 0.0,
        turn_rate=_q(args.turn_rate, "angular_rate", "deg/s", "--turn-rate"),
        bank=_q(args.bank, "angle", "deg", "--bank"),
        lateral=args.lateral)


def _trim(args, heli=None):
    from helidyn.analysis.trim import trim

    heli = heli or _helicopter(args)
    res = trim(heli, _condition(args))
    if not res.success:
        raise CliError(res.summary())
    return res


def _write(args, name, payload_rows, json_payload):
    if not args.output:
        return None
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if args.format == "json":
        path = out / f"{name}.json"
        path.write_text(json.dumps(json_payload, indent=1, default=str))
    else:
        import csv
        path = out / f"{name}.csv"
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            for row in payload_rows:
                w.writerow(row)
    return path


def cmd_info(args):
    ac = load_aircraft(args.aircraft, overrides=_parse_sets(args.set))
    d = ac.derived
    print(f"{ac.name}: {ac.description}")
    print(f"  source: {ac.source_file}")
    print(f"  disk area {d.disk_area:.1f} ft^2, tip speed {d.tip_speed:.1f} ft/s, "
          f"solidity {d.solidity_geometric:.5f} (table {ac.main_rotor.solidity}), "
          f"mass {d.mass:.2f} slug, TR gear ratio {d.tr_gear_ratio:.3f}")
    if args.quiet:
        return 0
    section = None
    for sec, prm, value in iter_parameters(ac):
        if sec != section:
            section = sec
            print(f"\n[{sec}]")
        val = ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else (
            f"{value:g}" if isinstance(value, float) else str(value))
        origin = "" if prm.table else "  (not in Table J-1)"
        print(f"  {prm.key:<20} {prm.mnemonic or '-':<8} {prm.symbol:<14} {val:>14} {prm.unit:<16} {prm.name}{origin}")
    return 0


def cmd_trim(args):
    res = _trim(args)
    rows = [["quantity", "value", "unit"]]
    c = res.controls_in
    for k in ("lon", "col", "lat", "ped"):
        rows.append([f"control {k}", f"{c[k]:.4f}", "in"])
        rows.append([f"control {k}", f"{res.controls_percent[k]:.2f}", "% travel"])
    for k, v in res.blade_angles_deg.items():
        rows.append([k, f"{v:.4f}", "deg"])
    for k, v in res.attitude_deg.items():
        rows.append([k, f"{v:.4f}", "deg"])
    for k in ("a1s", "b1s", "a1", "b1"):
        rows.append([f"flapping {k}", f"{res.flapping_deg[k]:.4f}", "deg"])
    rows.append(["sideslip (track from heading)", f"{res.sideslip * DEG_PER_RAD:.4f}", "deg"])
    rows.append(["turn rate", f"{res.turn_rate * DEG_PER_RAD:.4f}", "deg/s"])
    for k, v in res.power_hp.items():
        rows.append([f"power {k}", f"{v:.2f}", "hp"])
    rows.append(["main-rotor torque", f"{res.torque_ftlb['main_rotor']:.1f}", "ft lb"])
    rows.append(["main-rotor thrust", f"{res.torque_ftlb['thrust_lb']:.1f}", "lb"])
    rows.append(["max residual / tolerance", f"{res.max_residual:.3g}", "-"])
    rows.append(["evaluations", str(res.nfev), "-"])
    if not args.quiet:
        print(f"trim: {res.condition.describe()}")
        for r in rows[1:]:
            print(f"  {r[0]:<32} {r[1]:>12} {r[2]}")
        for w in res.warnings:
            print(f"  warning: {w}")
    path = _write(args, "trim", rows, {"condition": res.condition.describe(), "controls_in": res.controls_in,
                                       "controls_percent": res.controls_percent, "blade_angles_deg": res.blade_angles_deg,
                                       "attitude_deg": res.attitude_deg, "flapping_deg": res.flapping_deg,
                                       "power_hp": res.power_hp, "torque_ftlb": res.torque_ftlb,
                                       "residuals": res.residuals, "nfev": res.nfev})
    if path and not args.quiet:
        print(f"written: {path}")
    return 0


def cmd_sweep(args):
    import numpy as np
    from helidyn.analysis.sweep import AIRCRAFT_VARIABLES, plot_sweep, sweep

    heli = _helicopter(args)
    var = args.variable
    kinds = {"airspeed": ("speed", "kt"), "altitude": ("length", "ft"), "climb_rate": ("speed", "fpm"),
             "weight": ("weight", "lb"), "cg_station": ("length", "in"), "cg_waterline": ("length", "in")}
    if var not in kinds:
        raise CliError(f"--variable {var!r}: allowed {', '.join(kinds)}")
    kind, unit = kinds[var]
    lo, hi, st = (_q(getattr(args, n), kind, unit, f"--{n}") for n in ("from_", "to", "step"))
    if var in AIRCRAFT_VARIABLES and kind == "length":        # stations are in inches
        lo, hi, st = lo * 12.0, hi * 12.0, st * 12.0
    if st is None or st <= 0:
        raise CliError("--step must be > 0")
    values = np.arange(lo, hi + 0.5 * st, st)
    base = _condition(args)
    n = len(values)

    def progress(i, total, res):
        if not args.quiet:
            print(f"\r  {i}/{total} {'ok ' if res.success else 'FAIL'}", end="", flush=True, file=sys.stderr)
    out = args.output or "out/sweep"
    res = sweep(heli, var, values, base=base, output_dir=out, name="sweep", progress=progress)
    if not args.quiet:
        print(file=sys.stderr)
        fails = [r for r in res.results if not r.success]
        print(f"sweep of {var}: {n - len(fails)}/{n} points trimmed; written {res.csv_path}, {res.json_path}")
        for r in fails[:5]:
            print(f"  {r.summary()}")
    ok = [r for r in res.rows if r["success"]]
    if ok:
        sub = type(res)(res.variable, res.values, [r for r in res.results if r.success], ok)
        xcol = {"airspeed": "airspeed_kt", "altitude": "altitude_ft", "climb_rate": "climb_rate_fpm",
                "weight": "weight_lb", "cg_station": "cg_station_in"}.get(var, "airspeed_kt")
        png = plot_sweep(sub, Path(out) / "sweep.png", xcol=xcol, xlabel=xcol)
        if not args.quiet:
            print(f"plot: {png}")
    return 0


def _linear_model(args):
    from helidyn.analysis.linearize import linearize_6dof, linearize_full

    res = _trim(args)
    return (linearize_full(res) if args.full else linearize_6dof(res)), res


def cmd_linearize(args):
    import numpy as np
    from helidyn.analysis.linearize import derivative_table

    lm, res = _linear_model(args)
    np.set_printoptions(precision=5, suppress=True, linewidth=160)
    if not args.quiet:
        print(f"linear model ({lm.kind}) at {res.condition.describe()}")
        print("states: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.states, lm.state_units)))
        print("controls: " + ", ".join(f"{s} [{u}]" for s, u in zip(lm.controls, lm.control_units)))
        print("F =")
        print(lm.A)
        print("G =")
        print(lm.B)
    d = derivative_table(lm)
    if not args.quiet:
        print("derivatives:")
        for k, (v, u) in d.items():
            print(f"  {k:<8} {v:12.5g} {u}")
    rows = [["row"] + list(lm.states) + list(lm.controls)]
    for i, s in enumerate(lm.states):
        rows.append([s] + [repr(float(v)) for v in lm.A[i]] + [repr(float(v)) for v in lm.B[i]])
    path = _write(args, "linear_model", rows, {"kind": lm.kind, "states": lm.states, "state_units": lm.state_units,
                                               "controls": lm.controls, "F": lm.A.tolist(), "G": lm.B.tolist(),
                                               "x0": lm.x0.tolist(), "u0": lm.u0.tolist(),
                                               "derivatives": {k: v for k, v in d.items()},
                                               "condition": res.condition.describe()})
    if args.output:
        lm.savemat(Path(args.output) / "linear_model.mat")
        if not args.quiet:
            print(f"written: {path}, {Path(args.output) / 'linear_model.mat'}")
    if args.bode:
        from helidyn.analysis.linearize import bode_plot
        pairs = []
        for item in args.bode.split(","):
            if "/" not in item:
                raise CliError(f"--bode {args.bode!r}: write OUTPUT/CONTROL pairs, e.g. q/lon,p/lat")
            o, c = (s.strip() for s in item.split("/", 1))
            if o not in lm.states or c not in lm.controls:
                raise CliError(f"--bode pair {item!r}: outputs are {', '.join(lm.states)}; controls {', '.join(lm.controls)}")
            pairs.append((o, c))
        png = bode_plot(lm, pairs, Path(args.output or ".") / "bode.png", title=res.condition.describe())
        if not args.quiet:
            print(f"plot: {png}")
    return 0


def cmd_modes(args):
    from helidyn.analysis.modes import mode_table, modes

    lm, res = _linear_model(args)
    ms = modes(lm)
    if not args.quiet:
        print(f"modes ({lm.kind} model) at {res.condition.describe()}")
        print(mode_table(ms))
    rows = [["name", "real", "imag", "wn_rad_s", "zeta", "period_s", "time_to_half_s", "time_to_double_s"]]
    for m in ms:
        d = m.as_dict()
        rows.append([d[k] for k in ("name", "real", "imag", "wn_rad_s", "zeta", "period_s", "time_to_half_s", "time_to_double_s")])
    _write(args, "modes", rows, [m.as_dict() for m in ms])
    return 0


def _parse_input(spec, travel):
    """'lon=doublet,amplitude=0.5,start=1,width=1' -> (control, Input)."""
    from helidyn.sim.inputs.spec import parse_control_input

    try:
        return parse_control_input(spec, travel)
    except ValueError as exc:
        raise CliError(f"--input {spec!r}: {exc}") from None


def cmd_simulate(args):
    from helidyn.model.controls import travel_ranges
    from helidyn.sim.inputs import ControlInputs
    from helidyn.sim.run import simulate

    heli = _helicopter(args)
    res = _trim(args, heli)
    travel = {n: hi - lo for n, (lo, hi) in zip(("lon", "col", "lat", "ped"), travel_ranges(heli.aircraft))}
    specs = {}
    for s in args.input or ():
        ctl, inp = _parse_input(s, travel)
        specs[ctl] = specs[ctl] + inp if ctl in specs else inp
    inputs = ControlInputs(**specs) if specs else None
    duration = _q(args.duration, "time", "s", "--duration")
    dt = _q(args.dt, "time", "s", "--dt")
    out = args.output or "out/simulate"

    def progress(t, total):
        if not args.quiet:
            print(f"\r  t = {t:6.2f} / {total:.2f} s", end="", flush=True, file=sys.stderr)
    turb = wind = None
    if args.turbulence != "off":
        from helidyn.environment.turbulence import DrydenTurbulence
        turb = DrydenTurbulence.for_aircraft(heli.aircraft, dt, seed=args.seed, severity=args.turbulence)
    if args.wind:
        from helidyn.environment.turbulence import mean_wind_ned
        if "@" not in args.wind:
            raise CliError(f"--wind {args.wind!r}: write SPEED@FROM, e.g. 20kt@270deg")
        spd, frm = args.wind.split("@", 1)
        spd = _q(spd, "speed", "kt", "--wind")
        frm = _q(frm, "angle", "deg", "--wind") * DEG_PER_RAD
        log = args.wind_profile == "log"
        wind = lambda h: mean_wind_ned(h, spd, frm, log_profile=log)
    hist = simulate(res, duration, inputs=inputs, dt=dt, output_dir=out, name="simulation", progress=progress,
                    turbulence=turb, wind=wind)
    if not args.quiet:
        print(file=sys.stderr)
        print(f"simulation from {res.condition.describe()}: {hist.message}; {len(hist.t)} samples")
        print(f"written: {hist.csv_path}, {hist.json_path}")
    if args.plot:
        from helidyn.analysis.linearize import linearize_full
        from helidyn.sim.run import linear_response, plot_comparison
        lin = linear_response(linearize_full(res), hist, inputs) if args.linear else None
        png = plot_comparison(hist, lin, Path(out) / "simulation.png", res.condition.describe())
        if not args.quiet:
            print(f"plot: {png}")
    return 0 if hist.success else 1


def cmd_report(args):
    from helidyn.report import make_report

    heli = _helicopter(args)
    speeds = None
    if args.max_speed or args.speed_step:
        import numpy as np
        hi = (_q(args.max_speed, "speed", "kt", "--max-speed") or 200 * FPS_PER_KT) / FPS_PER_KT
        st = (_q(args.speed_step, "speed", "kt", "--speed-step") or 5 * FPS_PER_KT) / FPS_PER_KT
        speeds = np.arange(0.0, hi + 0.5 * st, st)
    make_report(args.output, heli, speeds_kt=speeds, duration=_q(args.duration, "time", "s", "--duration"),
                quiet=args.quiet)
    return 0


def cmd_fly(args):
    import time as _time

    from helidyn.config.loader import load_aircraft as _load
    from helidyn.model.helicopter import Helicopter
    from helidyn.realtime.fly import fly
    from helidyn.io.flightgear import DEFAULT_ORIGIN, GeodeticOrigin

    ac = _load(args.aircraft, overrides=_parse_sets(args.set))
    heli = Helicopter(ac, rpm_mode=args.rpm, scas=args.scas, ground_contact=True, ground_effect=True)
    origin = DEFAULT_ORIGIN
    if args.origin:
        try:
            lat, lon, alt = (float(v) for v in args.origin.split(","))
        except ValueError:
            raise CliError(f"--origin {args.origin!r}: write LAT,LON,ALT_FT in degrees and ft") from None
        origin = GeodeticOrigin(lat, lon, alt)
    record = args.record or str(Path(args.output or "out/flights") / f"flight-{_time.strftime('%Y%m%d-%H%M%S')}.csv")
    dur = _q(args.duration, "time", "s", "--duration") if args.duration else math.inf
    loop = fly(heli=heli, start=args.start, speed=_q(args.speed, "speed", "kt", "--speed") or 0.0,
               altitude=_q(args.altitude, "length", "ft", "--altitude") or 0.0, duration=dur,
               rate_hz=args.rate, input_kind=args.input, mapping=args.mapping, input_port=args.input_port,
               fg_host=None if args.no_flightgear else args.fg_host, fg_port=args.fg_port, origin=origin,
               record=record, status=not args.quiet)
    if not args.quiet:
        print(loop.stats.summary())
        if loop.fault:
            print(f"stopped: {loop.fault}")
        print(f"recorded: {record} (replay: helidyn replay {record})")
    return 1 if loop.fault else 0


def cmd_replay(args):
    from helidyn.realtime.recording import read_recording, replay

    rec = read_recording(args.file)
    res = replay(rec)
    if not args.quiet:
        print(f"replayed {res.rows} frames of {args.file}: "
              + ("identical to the recording, bit for bit" if res.identical else
                 f"{res.n_mismatched_rows} rows differ (largest {res.max_abs_diff:.3g}); first: {res.first_mismatch}"))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
        t = rec.t
        ax[0].plot(t, -res.x[:, S_INDEX("z_d")], label="altitude (ft)")
        for n in ("u", "v", "w"):
            ax[1].plot(t, res.x[:, S_INDEX(n)], label=f"{n} (ft/s)")
        for n in ("p", "q", "r"):
            ax[2].plot(t, np.degrees(res.x[:, S_INDEX(n)]), label=f"{n} (deg/s)")
        for a in ax:
            a.legend(fontsize=8)
            a.grid(alpha=0.3)
        ax[-1].set_xlabel("time (s)")
        png = Path(args.plot)
        fig.savefig(png, dpi=100)
        plt.close(fig)
        if not args.quiet:
            print(f"plot: {png}")
    if args.flightgear:
        import time as _time

        from helidyn.realtime.fly import fdm_state
        from helidyn.io.flightgear import FlightGearSender
        from helidyn.realtime.recording import helicopter_from_header
        h = helicopter_from_header(rec.header)
        with FlightGearSender(host=args.fg_host, port=args.fg_port) as snd:
            t0 = _time.perf_counter()
            for i in range(0, len(rec), max(1, int(round(1.0 / (60.0 * rec.dt))))):
                _time.sleep(max(0.0, rec.t[i] - rec.t[0] - (_time.perf_counter() - t0)))
                snd.send(fdm_state(h, res.x[i], rec.u[i]))
    return 0 if res.identical else 1


def cmd_validate(args):
    from helidyn.verification.record import validation_record, write_record

    checks = validation_record(quick=args.quick)
    path = write_record(checks, args.output or "out/validation")
    if not args.quiet:
        for c in checks:
            print(f"  {'pass' if c.passed else 'FAIL'}  {c.area}: {c.name}: {c.measured}")
        print(f"validation record: {path}")
    return 0 if all(c.passed for c in checks) else 1


def build_parser():
    ap = argparse.ArgumentParser(prog="helidyn", description="NASA TM-84281 helicopter model (AH-1G built in).",
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG)
    from helidyn import __version__
    ap.add_argument("--version", action="version", version=f"helidyn {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(p):
        p.add_argument("--aircraft", metavar="FILE", default=None, help="aircraft TOML file or built-in name (default: ah1g)")
        p.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="override a parameter (section.key, alias such as weight, or Table J-1 mnemonic); repeatable")
        p.add_argument("--rpm", choices=("governed", "constant"), default="governed",
                       help="rotor-speed model: governed (10-DOF, default) or constant (9-DOF)")
        p.add_argument("--scas", metavar="FILE", help="SCAS configuration (TOML) or built-in name, e.g. ah1g_example")
        p.add_argument("--quiet", action="store_true", help="print less")
        p.add_argument("--output", metavar="DIR", help="write results into DIR")
        p.add_argument("--format", choices=("csv", "json"), default="csv", help="output file format (default csv)")

    def condition(p):
        p.add_argument("--speed", default="0kt", help="true airspeed, e.g. 60kt, 100fps (default 0kt: hover)")
        p.add_argument("--altitude", default="0ft", help="altitude above sea level, e.g. 2000ft")
        p.add_argument("--climb", help="climb rate, e.g. 500fpm (negative: descent)")
        p.add_argument("--gamma", help="flight-path angle, e.g. -6deg")
        p.add_argument("--sideslip", default="0deg", help="track angle from the heading (180deg: rearward, 90deg: to the right)")
        p.add_argument("--heading", default="0deg", help="heading, e.g. 90deg")
        p.add_argument("--turn-rate", dest="turn_rate", help="steady turn rate, e.g. 3deg/s (right positive)")
        p.add_argument("--bank", help="steady turn with this bank angle, e.g. 30deg")
        p.add_argument("--lateral", choices=("sideslip", "wings_level", "ball_centred"), default="sideslip",
                       help="lateral trim option (default: given sideslip)")

    p = sub.add_parser("info", help="configuration summary with Table J-1 names")
    common(p)
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("trim", help="trim at one flight condition", epilog="example: helidyn trim --speed 60kt --climb 500fpm")
    common(p)
    condition(p)
    p.set_defaults(func=cmd_trim)
    p = sub.add_parser("sweep", help="trim sweep (airspeed, altitude, climb rate, weight or c.g.)",
                       epilog="example: helidyn sweep --from 0kt --to 150kt --step 5kt")
    common(p)
    condition(p)
    p.add_argument("--variable", default="airspeed", help="airspeed (default), altitude, climb_rate, weight, cg_station, cg_waterline")
    p.add_argument("--from", dest="from_", required=True, help="first value, with unit (e.g. 0kt, 7000lb, 190in)")
    p.add_argument("--to", required=True, help="last value")
    p.add_argument("--step", required=True, help="step")
    p.set_defaults(func=cmd_sweep)
    for name, func, hlp in (("linearize", cmd_linearize, "linear model (App. I 6-DOF, or --full)"),
                            ("modes", cmd_modes, "eigenvalues and named modes")):
        p = sub.add_parser(name, help=hlp, epilog=f"example: helidyn {name} --speed 60kt")
        common(p)
        condition(p)
        p.add_argument("--full", action="store_true", help="full-order model (flapping, rotor speed, governor)")
        if name == "linearize":
            p.add_argument("--bode", metavar="OUT/CTL,...", help="Bode plot of output/control pairs, e.g. q/lon,p/lat")
        p.set_defaults(func=func)
    p = sub.add_parser("simulate", help="nonlinear simulation from a trim with pilot inputs",
                       epilog="example: helidyn simulate --speed 60kt --duration 10s --input lon=doublet,amplitude=0.5,start=1,width=1\n"
                       "input kinds: step, pulse, doublet, 3211, ramp, sweep (f0, f1, duration), csv (path); amplitude in in or %")
    common(p)
    condition(p)
    p.add_argument("--duration", default="10s", help="simulated time, e.g. 10s")
    p.add_argument("--dt", default="0.01s", help="integration step (RK4), e.g. 0.01s")
    p.add_argument("--input", action="append", metavar="CONTROL=KIND,key=value,...", help="pilot input; repeatable")
    p.add_argument("--turbulence", choices=("off", "light", "moderate", "severe"), default="off",
                   help="Dryden turbulence (MIL-F-8785) severity")
    p.add_argument("--seed", type=int, default=0, help="turbulence random seed (same seed, same run)")
    p.add_argument("--wind", help="mean wind SPEED@FROM, e.g. 20kt@270deg (direction it blows from)")
    p.add_argument("--wind-profile", dest="wind_profile", choices=("constant", "log"), default="constant",
                   help="wind speed constant with height, or a logarithmic profile from the 20 ft value")
    p.add_argument("--plot", action="store_true", help="write a PNG of the response")
    p.add_argument("--linear", action="store_true", help="with --plot: overlay the linear model's response")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("report", help="the main job: trim sweep, modes, derivatives, responses in one HTML report",
                       epilog="example: helidyn report --output out/report")
    common(p)
    p.add_argument("--max-speed", dest="max_speed", help="highest sweep speed (default 200kt; stops at the first failure)")
    p.add_argument("--speed-step", dest="speed_step", help="sweep step (default 5kt)")
    p.add_argument("--duration", default="8s", help="length of each response run")
    p.set_defaults(func=cmd_report, output=None)
    p = sub.add_parser("fly", help="real-time piloted flight (ground contact and ground effect on), FlightGear visuals",
                       epilog="example: helidyn fly --input keyboard\n"
                              "FlightGear: fgfs --aircraft=ufo --fdm=external --native-fdm=socket,in,60,,5550,udp "
                              "--lat=37.6189 --lon=-122.3750\n"
                              "record: every frame is written to --record (default out/flights/flight-<time>.csv)")
    common(p)
    p.add_argument("--start", choices=("ground", "trim"), default="ground", help="on the skids, or from a trim")
    p.add_argument("--speed", default="0kt", help="trim airspeed with --start trim")
    p.add_argument("--altitude", default="500ft", help="trim altitude with --start trim")
    p.add_argument("--input", choices=("none", "keyboard", "joystick", "flightgear", "json"), default="none",
                   help="pilot input: none (fixed controls), keyboard/joystick (pygame), FlightGear --native-ctrls, "
                        "or the UDP/JSON protocol of helidyn.io.flightgear")
    p.add_argument("--mapping", metavar="FILE", help="joystick axis/button mapping (TOML), for --input joystick")
    p.add_argument("--input-port", dest="input_port", type=int, help="UDP port for --input flightgear/json")
    p.add_argument("--fg-host", dest="fg_host", default="127.0.0.1", help="FlightGear host for the FDM packets")
    p.add_argument("--fg-port", dest="fg_port", type=int, default=5550, help="FlightGear --native-fdm port")
    p.add_argument("--no-flightgear", action="store_true", help="do not send FDM packets")
    p.add_argument("--origin", help="geodetic origin of the local frame LAT,LON,ALT_FT (deg, deg, ft)")
    p.add_argument("--rate", type=float, default=100.0, help="frame rate, Hz (default 100)")
    p.add_argument("--duration", help="stop after this time, e.g. 60s (default: until Ctrl-C)")
    p.add_argument("--record", metavar="FILE", help="flight recording CSV (a JSON header is written beside it)")
    p.set_defaults(func=cmd_fly)
    p = sub.add_parser("validate", help="regenerate the validation record (verification evidence in human form)",
                       epilog="example: helidyn validate --output out/validation")
    p.add_argument("--output", metavar="DIR", help="where to write validation.md and validation.json")
    p.add_argument("--quick", action="store_true", help="fewer random states and a shorter turbulence run")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("replay", help="re-simulate a recorded flight bit for bit; plot or send to FlightGear",
                       epilog="example: helidyn replay out/flights/flight-20261212-101500.csv --plot replay.png")
    p.add_argument("file", help="flight recording CSV")
    p.add_argument("--plot", metavar="PNG", help="write a plot of the replayed flight")
    p.add_argument("--flightgear", action="store_true", help="send the replayed flight to FlightGear in real time")
    p.add_argument("--fg-host", dest="fg_host", default="127.0.0.1")
    p.add_argument("--fg-port", dest="fg_port", type=int, default=5550)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_replay)
    return ap


def _join_negative_values(argv):
    """Let ``--climb -500fpm`` mean ``--climb=-500fpm`` (argparse would read -500fpm as an option)."""
    out = []
    i = 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else ""
        if a.startswith("--") and "=" not in a and len(nxt) > 1 and nxt[0] == "-" and (nxt[1].isdigit() or nxt[1] == "."):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv=None):
    if (sys.argv[1:] if argv is None else list(argv))[:1] == ["study"]:
        # large studies on Dask: helidyn study run FILE | resume DIR | summary DIR (helidyn.study)
        from helidyn.study import main as study_main
        return study_main(argv)
    ap = build_parser()
    args = ap.parse_args(_join_negative_values(sys.argv[1:] if argv is None else list(argv)))
    if args.command == "report" and not args.output:
        args.output = "out/report"
    from helidyn._jit import cache_is_cold
    if args.command != "info" and cache_is_cold() and not getattr(args, "quiet", False):
        print("helidyn: compiling the model (first run after install or upgrade; about 20 s, "
              "then cached)...", file=sys.stderr, flush=True)
    try:
        return args.func(args)
    except (ConfigError, CliError, ValueError, ImportError) as exc:
        print(f"helidyn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("helidyn: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error: one line, the traceback on request
        import os
        if os.environ.get("HELIDYN_DEBUG"):
            raise
        print(f"helidyn: internal error: {type(exc).__name__}: {exc} (set HELIDYN_DEBUG=1 for the traceback; "
              "please report it)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
