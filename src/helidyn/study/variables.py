"""Study variables: flight conditions, aircraft parameters and simulation variables.

What each variable is (:data:`CONDITIONS`, :data:`SIM_VARIABLES`, aircraft parameters from
:mod:`helidyn.config.schema`) and the validation of its values, grids and distributions in the
study file (display units: kt, ft, deg, ...).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from helidyn.config.loader import finite_number, magnitude_note
from helidyn.config.schema import ALIASES, all_params, lookup
from helidyn.study.errors import StudyError, _check_keys, _missing
from helidyn.units import FPS_PER_KT, RAD_PER_DEG, parse_quantity

MAX_CASES = 1_000_000  # a typo in a range should not silently ask for a billion cases


@dataclass(frozen=True)
class _Cond:
    """A flight-condition variable: column name, parse_quantity kind, display unit, unit -> internal."""

    column: str
    kind: str | None
    unit: str
    factor: float


def _conditions():
    return {
        "airspeed": _Cond("airspeed_kt", "speed", "kt", FPS_PER_KT),
        "altitude": _Cond("altitude_ft", "length", "ft", 1.0),
        "climb_rate": _Cond("climb_rate_fpm", "speed", "fpm", 1.0 / 60.0),
        "flight_path_angle": _Cond("flight_path_angle_deg", "angle", "deg", RAD_PER_DEG),
        "sideslip": _Cond("sideslip_deg", "angle", "deg", RAD_PER_DEG),
        "heading": _Cond("heading_deg", "angle", "deg", RAD_PER_DEG),
        "turn_rate": _Cond("turn_rate_deg_s", "angular_rate", "deg/s", RAD_PER_DEG),
        "bank": _Cond("bank_deg", "angle", "deg", RAD_PER_DEG),
        "lateral": _Cond("lateral", None, "", 1.0),
        "temperature_deviation": _Cond("temperature_deviation_degR", None, "degR", 1.0),
    }


CONDITIONS = _conditions()
CONDITION_DEFAULTS = {
    "airspeed": 0.0,
    "altitude": 0.0,
    "climb_rate": None,
    "flight_path_angle": None,
    "sideslip": 0.0,
    "heading": 0.0,
    "turn_rate": None,
    "bank": None,
    "lateral": "sideslip",
    "temperature_deviation": 0.0,
}
LATERAL = ("sideslip", "wings_level", "ball_centred")
SIM_VARIABLES = ("input", "turbulence", "turbulence_seed")
SEVERITIES = ("off", "light", "moderate", "severe")
DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "triangular": ("low", "mode", "high"),
    "integers": ("low", "high"),
    "choice": ("values",),
}


def _is_num(v):
    """A real number (not a bool), finite and of at most MAX_MAGNITUDE (an integer of 400 digits is not)."""
    return finite_number(v) is not None


def _classify(file, key, name, inputs):
    """Variable kind: ("cond", _Cond) | ("sim", name) | ("ac", (section, Param))."""
    if name in CONDITIONS:
        return "cond", CONDITIONS[name]
    if name in SIM_VARIABLES:
        return "sim", name
    try:
        section, prm = lookup(name)
    except KeyError:
        known = list(CONDITIONS) + list(SIM_VARIABLES) + list(ALIASES) + [f"{s}.{p.key}" for s, p in all_params()]
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise StudyError(
            file,
            key,
            allowed=f"unknown variable; {hint}allowed: flight conditions ("
            + ", ".join(CONDITIONS)
            + "), simulation variables ("
            + ", ".join(SIM_VARIABLES)
            + ") or an aircraft parameter (section.key such as mass.weight, an alias such as "
            "weight, cg_station, cg_waterline, cg_buttline, rotor_speed, or a Table J-1 mnemonic)",
            has_value=False,
        ) from None
    if prm.kind == "vector4":
        raise StudyError(
            file, key, allowed=f"{section}.{prm.key} is a 4-vector and cannot be varied by a study", has_value=False
        )
    return "ac", (section, prm)


def _value(file, key, kind, info, v, inputs, check_range=True):
    """One variable value, validated, in display units."""
    if kind == "cond":
        c = info
        if c.column == "lateral":
            if v not in LATERAL:
                raise StudyError(file, key, v, "one of " + ", ".join(repr(x) for x in LATERAL))
            return v
        if c.kind is None:
            if not _is_num(v):
                raise StudyError(file, key, v, f"a finite number ({c.unit}){magnitude_note(v)}")
            return float(v)
        if isinstance(v, str):
            try:
                return parse_quantity(v, c.kind, c.unit) / c.factor
            except ValueError as exc:
                raise StudyError(file, key, v, f"a number in {c.unit} or a quantity with a unit: {exc}") from None
        if not _is_num(v):
            raise StudyError(
                file, key, v, f"a finite number ({c.unit}) or a quantity such as '10{c.unit}'{magnitude_note(v)}"
            )
        if check_range and c.column == "airspeed_kt" and v < 0:
            raise StudyError(file, key, v, "an airspeed >= 0 kt (use sideslip = 180 for rearward flight)")
        return float(v)
    if kind == "sim":
        if info == "input":
            if not isinstance(v, str) or (v != "none" and v not in inputs):
                raise StudyError(
                    file,
                    key,
                    v,
                    "'none' or the name of an [inputs] table (" + (", ".join(inputs) or "none defined") + ")",
                )
            return v
        if info == "turbulence":
            if v not in SEVERITIES:
                raise StudyError(file, key, v, "one of " + ", ".join(repr(s) for s in SEVERITIES))
            return v
        if not isinstance(v, int) or isinstance(v, bool) or not 0 <= v < 2**63:
            raise StudyError(file, key, v, "an integer seed >= 0")
        return int(v)
    section, prm = info
    if prm.kind == "str":
        if v not in prm.choices:
            raise StudyError(file, key, v, prm.allowed())
        return v
    if not _is_num(v):
        raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit}){magnitude_note(v)}")
    if prm.kind == "int":
        if float(v) != int(v):
            raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit})")
        v = int(v)
    else:
        v = float(v)
    if check_range:
        low = v <= prm.lo if prm.lo_open else v < prm.lo
        high = v >= prm.hi if prm.hi_open else v > prm.hi
        if low or high:
            raise StudyError(file, key, v, f"{prm.allowed()} ({prm.unit})")
    return v


def _grid_values(file, key, kind, info, spec, inputs):
    if isinstance(spec, list):
        if not spec:
            raise StudyError(file, key, spec, "a non-empty list of values or a range {start, stop, step | num}")
        return [_value(file, f"{key}[{i}]", kind, info, v, inputs) for i, v in enumerate(spec)]
    if isinstance(spec, dict):
        _check_keys(file, key, spec, ("start", "stop", "step", "num"))
        if "start" not in spec or "stop" not in spec or (("step" in spec) == ("num" in spec)):
            raise StudyError(file, key, spec, "a range needs start, stop and one of step or num")
        if (
            kind == "cond"
            and info.kind is None
            and info.column == "lateral"
            or kind == "sim"
            and info != "turbulence_seed"
            or kind == "ac"
            and info[1].kind == "str"
        ):
            raise StudyError(file, key, spec, "a range needs a numeric variable; give a list")
        conv = lambda k, v: _value(file, f"{key}.{k}", kind, info, v, inputs, check_range=False)
        start, stop = float(conv("start", spec["start"])), float(conv("stop", spec["stop"]))
        if "num" in spec:
            num = spec["num"]
            if not isinstance(num, int) or isinstance(num, bool) or not 1 <= num <= MAX_CASES:
                raise StudyError(file, f"{key}.num", num, f"an integer from 1 to {MAX_CASES}")
            vals = np.linspace(start, stop, num)
        else:
            step = float(conv("step", spec["step"]))
            if not step > 0 or stop < start:
                raise StudyError(file, f"{key}.step", spec["step"], "a step > 0 with stop >= start")
            span = (stop - start) / step + 1e-9  # inf for a step of 1e-300
            if not span < MAX_CASES:
                raise StudyError(file, f"{key}.step", spec["step"], f"at most {MAX_CASES} values per range")
            count = int(math.floor(span)) + 1
            vals = start + step * np.arange(count)
        # round away the last-bit noise of start + k*step so 0.1-steps print and compare as typed
        out = [float(f"{v:.12g}") for v in vals]
        return [
            _value(
                file, key, kind, info, int(v) if kind == "sim" or kind == "ac" and info[1].kind == "int" else v, inputs
            )
            for v in out
        ]
    raise StudyError(file, key, spec, "a list of values or a range {start, stop, step | num}")


def _distribution(file, key, kind, info, spec, inputs):
    if not isinstance(spec, dict) or "distribution" not in spec:
        raise StudyError(file, key, spec, "a table with distribution = one of " + ", ".join(DISTRIBUTIONS))
    d = spec["distribution"]
    if d not in DISTRIBUTIONS:
        raise StudyError(file, f"{key}.distribution", d, "one of " + ", ".join(DISTRIBUTIONS))
    allowed = DISTRIBUTIONS[d] + (("weights",) if d == "choice" else ())
    _check_keys(file, key, {k: v for k, v in spec.items() if k != "distribution"}, allowed)
    for k in DISTRIBUTIONS[d]:
        if k not in spec:
            raise _missing(file, f"{key}.{k}", f"missing; a {d} distribution needs " + ", ".join(DISTRIBUTIONS[d]))
    numeric = not (
        kind == "cond"
        and info.column == "lateral"
        or kind == "sim"
        and info != "turbulence_seed"
        or kind == "ac"
        and info[1].kind == "str"
    )
    integral = kind == "sim" or kind == "ac" and info[1].kind == "int"
    out = {"distribution": d}
    if d == "choice":
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise StudyError(file, f"{key}.values", vals, "a non-empty list of values")
        out["values"] = [_value(file, f"{key}.values[{i}]", kind, info, v, inputs) for i, v in enumerate(vals)]
        if "weights" in spec:
            w = spec["weights"]
            if (
                not isinstance(w, list)
                or len(w) != len(vals)
                or not all(_is_num(x) and x >= 0 for x in w)
                or sum(w) <= 0
            ):
                raise StudyError(file, f"{key}.weights", w, f"a list of {len(vals)} numbers >= 0 with a positive sum")
            out["weights"] = [float(x) / sum(w) for x in w]
        return out
    if not numeric:
        raise StudyError(file, f"{key}.distribution", d, "this variable takes values from a list: use 'choice'")
    if integral and d != "integers":
        raise StudyError(file, f"{key}.distribution", d, "an integer variable: use 'integers' or 'choice'")
    if d == "integers" and not integral:
        raise StudyError(file, f"{key}.distribution", d, "'integers' is for integer variables; use 'uniform'")
    for k in DISTRIBUTIONS[d]:
        v = spec[k]
        if d == "integers":
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise StudyError(file, f"{key}.{k}", v, "an integer >= 0")
            out[k] = int(v)
        else:
            out[k] = float(_value(file, f"{key}.{k}", kind, info, v, inputs, check_range=False))
    if d in ("uniform", "integers", "triangular") and not out["high"] > out["low"] - (d == "integers"):
        raise StudyError(file, f"{key}.high", spec["high"], f"greater than low = {spec['low']!r}")
    if d == "triangular" and not out["low"] <= out["mode"] <= out["high"]:
        raise StudyError(file, f"{key}.mode", spec["mode"], "between low and high")
    if d == "normal" and out["std"] < 0:
        raise StudyError(file, f"{key}.std", spec["std"], "a standard deviation >= 0")
    return out
