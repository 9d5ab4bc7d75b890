"""Pilot inputs from their written form: the one table of input kinds, used by the CLI and by studies.

A written input is a kind name and its parameters, e.g. ``{"kind": "doublet", "amplitude": 0.5,
"start": 1, "width": 1}`` in a study file, or ``lon=doublet,amplitude=0.5,start=1,width=1`` on the
command line.  An ``amplitude`` may be given as a percentage of the control's full travel (``"5%"``).
"""

from __future__ import annotations

import inspect
import math
import re
from typing import Any

from helidyn.sim.inputs import CONTROL_NAMES, CsvInput, Doublet, Input, MultiStep, Pulse, Ramp, Step, Sweep

#: input kind name -> signal class (the one table; ``3211`` is the classic multistep)
KINDS: dict[str, type[Input]] = {
    "step": Step,
    "pulse": Pulse,
    "doublet": Doublet,
    "3211": MultiStep,
    "multistep": MultiStep,
    "ramp": Ramp,
    "sweep": Sweep,
    "csv": CsvInput,
}
#: the unit a parameter may carry on the command line (``start=1s``, ``f1=2Hz``, ``amplitude=0.5in``)
PARAMETER_UNITS: dict[str, str] = {
    "amplitude": "in",
    "start": "s",
    "width": "s",
    "dt": "s",
    "duration": "s",
    "fade": "s",
    "f0": "Hz",
    "f1": "Hz",
}
_NUMBER_UNIT = re.compile(r"^([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)$")

#: parameters that are text, not numbers (per kind)
TEXT_PARAMETERS: dict[str, tuple[str, ...]] = {"csv": ("path", "file")}


def from_spec(kind: str, params: dict[str, Any], travel_in: float) -> Input:
    """One input signal from its kind and parameters.

    Parameters
    ----------
    kind : str
        A key of :data:`KINDS`.
    params : dict
        The signal's keyword arguments; ``amplitude`` may be a string ``"N%"`` (percent of full travel).
    travel_in : float, in
        Full travel of the control the input drives (for percentage amplitudes).

    Raises ``ValueError`` with one line naming the kind, parameter or value and what is allowed.
    """
    if not isinstance(kind, str) or kind not in KINDS:
        raise ValueError(f"input kind {kind!r} is not one of {', '.join(KINDS)}")
    kw = dict(params)
    names = parameters(kind)
    for k in kw:
        if k not in names or k == "percent_of":
            raise ValueError(f"{kind} input: unknown parameter {k!r}; allowed: {', '.join(names)}")
    missing = [k for k, p in names.items() if p.default is inspect.Parameter.empty and k not in kw]
    if missing:
        raise ValueError(
            f"{kind} input: missing {', '.join(missing)}; a {kind} input needs {', '.join(required(kind))}"
        )
    for k, v in kw.items():
        if isinstance(v, str) and k not in TEXT_PARAMETERS.get(kind, ()) and not (k == "amplitude" and "%" in v):
            kw[k] = _number_with_unit(k, v.strip())
    amp = kw.get("amplitude")
    if isinstance(amp, str) and amp.strip().endswith("%"):
        try:
            kw["amplitude"] = float(amp.strip()[:-1])
        except ValueError:
            raise ValueError(f"amplitude = {amp!r}: write a number in inches or a percentage such as '5%'") from None
        kw["percent_of"] = travel_in
    try:
        return KINDS[kind](**kw)
    except TypeError as exc:  # pragma: no cover - the parameters are checked above
        raise ValueError(f"{kind} input: {exc}") from None


def parameters(kind: str) -> dict[str, inspect.Parameter]:
    """The parameters an input kind takes (``percent_of`` is set from a ``"N%"`` amplitude)."""
    sig = inspect.signature(KINDS[kind])
    return {k: p for k, p in sig.parameters.items() if k != "percent_of"}


def required(kind: str) -> list[str]:
    """The parameters an input kind cannot do without."""
    return [k for k, p in parameters(kind).items() if p.default is inspect.Parameter.empty]


def parse_control_input(text: str, travel: dict[str, float]) -> tuple[str, Input]:
    """``"lon=doublet,amplitude=0.5,start=1,width=1"`` -> ``("lon", Doublet(...))``.

    ``travel`` maps each control name to its full travel (in), for percentage amplitudes; the
    ``throttle`` (the engine's switch, 0 off to 1 in flight) takes a fraction or a percentage of it.  Numbers
    may carry the units the signals use (``1s``, ``0.5in``, ``2Hz``).  Raises ``ValueError`` naming
    the part of ``text`` that is wrong.
    """
    if "=" not in text:
        raise ValueError("write CONTROL=KIND,key=value,... e.g. lon=doublet,amplitude=0.5,start=1,width=1")
    ctl, rest = text.split("=", 1)
    ctl = ctl.strip()
    if ctl not in CONTROL_NAMES and ctl != "throttle":
        raise ValueError(f"control {ctl!r} is not one of {', '.join(CONTROL_NAMES)}, throttle")
    parts = [part for part in rest.split(",") if part]
    if not parts:
        raise ValueError(f"no input kind after {ctl}=; kinds are {', '.join(KINDS)}")
    kind = parts[0].strip().lower()
    if kind not in KINDS:
        raise ValueError(f"input kind {kind!r} is not one of {', '.join(KINDS)}")
    kw: dict[str, Any] = {}
    for part in parts[1:]:
        if "=" not in part:
            raise ValueError(f"{part!r} is not key=value")
        k, v = part.split("=", 1)
        k, v = k.strip(), v.strip()
        if k == "amplitude" and v.endswith("%"):
            kw[k] = v
        elif k == "amplitude" and ctl == "throttle":  # the switch's fraction, or % of it: no unit
            try:
                kw[k] = float(v)
            except ValueError:
                raise ValueError(
                    f"amplitude = {v!r}: the throttle's amplitude is a fraction of its switch (0 off, 1 in flight), "
                    "e.g. amplitude=-1 or amplitude=-100%"
                ) from None
        elif k in TEXT_PARAMETERS.get(kind, ()):
            kw[k] = v
        else:
            kw[k] = _number_with_unit(k, v)
    return ctl, from_spec(kind, kw, 1.0 if ctl == "throttle" else travel[ctl])


def _number_with_unit(key: str, text: str) -> Any:
    """A number, optionally followed by the parameter's unit; another unit is refused (a frequency is
    not a length).  Text that is not a number is passed on for the signal to judge."""
    m = _NUMBER_UNIT.match(text)
    if m is None:
        return text
    value, unit = m.groups()
    allowed = PARAMETER_UNITS.get(key)
    if unit and unit != allowed:
        hint = f"the unit of {key} is {allowed} (e.g. {key}=1{allowed})" if allowed else f"{key} takes a plain number"
        raise ValueError(f"{key}={text!r}: unit {unit!r} not allowed; {hint}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{key}={text!r}: not a finite number")
    return x
