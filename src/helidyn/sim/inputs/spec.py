"""Pilot inputs from their written form: the one table of input kinds, used by the CLI and by studies.

A written input is a kind name and its parameters, e.g. ``{"kind": "doublet", "amplitude": 0.5,
"start": 1, "width": 1}`` in a study file, or ``lon=doublet,amplitude=0.5,start=1,width=1`` on the
command line.  An ``amplitude`` may be given as a percentage of the control's full travel (``"5%"``).
"""

from __future__ import annotations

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
    if kind not in KINDS:
        raise ValueError(f"input kind {kind!r} is not one of {', '.join(KINDS)}")
    kw = dict(params)
    amp = kw.get("amplitude")
    if isinstance(amp, str) and amp.strip().endswith("%"):
        try:
            kw["amplitude"] = float(amp.strip()[:-1])
        except ValueError:
            raise ValueError(f"amplitude = {amp!r}: write a number in inches or a percentage such as '5%'") from None
        kw["percent_of"] = travel_in
    try:
        return KINDS[kind](**kw)
    except TypeError as exc:
        raise ValueError(f"{kind} input: {exc}") from None


def parse_control_input(text: str, travel: dict[str, float]) -> tuple[str, Input]:
    """``"lon=doublet,amplitude=0.5,start=1,width=1"`` -> ``("lon", Doublet(...))``.

    ``travel`` maps each control name to its full travel (in), for percentage amplitudes.  Numbers
    may carry the units the signals use (``1s``, ``0.5in``, ``2Hz``).  Raises ``ValueError`` naming
    the part of ``text`` that is wrong.
    """
    if "=" not in text:
        raise ValueError("write CONTROL=KIND,key=value,... e.g. lon=doublet,amplitude=0.5,start=1,width=1")
    ctl, rest = text.split("=", 1)
    ctl = ctl.strip()
    if ctl not in CONTROL_NAMES:
        raise ValueError(f"control {ctl!r} is not one of {', '.join(CONTROL_NAMES)}")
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
        elif k in TEXT_PARAMETERS.get(kind, ()):
            kw[k] = v
        else:
            try:
                kw[k] = float(v.rstrip("insHz").strip())
            except ValueError:
                kw[k] = v
    return ctl, from_spec(kind, kw, travel[ctl])
