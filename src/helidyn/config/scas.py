"""SCAS configuration files (the paper's Fig. 4): TOML -> a validated :class:`ScasConfig`.

The file format is described in :mod:`helidyn.model.scas` (the compiled control law).  Validation
gives one clear error naming the file, key and value.  :func:`helidyn.model.params.apply_scas` writes
a configuration into the model's parameter vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from helidyn.config.loader import MAX_MAGNITUDE, ConfigError, parse_toml, printable, read_text_file, shown
from helidyn.model.indices import SCAS_MAX_BREAKPOINTS
from helidyn.model.layout import COCKPIT_CONTROLS as CONTROLS
from helidyn.model.layout import FEEDBACK_STATES as FEEDBACK
from helidyn.units import FPS_PER_KT

BUILTIN = {"ah1g_example": "ah1g_scas_example.toml"}


class ScasError(ValueError):
    pass


@dataclass(frozen=True)
class ScasConfig:
    """A validated SCAS description (gains in in per state unit, breakpoints in ft/s)."""

    name: str
    breakpoints: tuple  # schedule variable: airspeed, ft/s
    kff: np.ndarray  # (n, 4, 4) row = control commanded, column = pilot control
    kfb: np.ndarray  # (n, 4, 8) row = control, column = FEEDBACK state
    authority: tuple = (math.inf,) * 4  # in
    actuator_tau: tuple = (0.0,) * 4  # s
    washout_tau: tuple = (0.0,) * 8  # s
    source: str = ""
    axes: tuple = (True, True, True, True)
    extra: dict = field(default_factory=dict)

    @property
    def has_filters(self):
        return any(t > 0 for t in self.actuator_tau) or any(t > 0 for t in self.washout_tau)

    def gains_at(self, airspeed):
        """(K_FF, K_FB) interpolated at an airspeed (ft/s), clamped at the table ends."""
        x = np.asarray(self.breakpoints)
        if len(x) == 1:
            return self.kff[0].copy(), self.kfb[0].copy()
        s = min(max(airspeed, x[0]), x[-1])
        k = min(int(np.searchsorted(x, s, side="right")) - 1, len(x) - 2)
        w = (s - x[k]) / (x[k + 1] - x[k])
        return (1 - w) * self.kff[k] + w * self.kff[k + 1], (1 - w) * self.kfb[k] + w * self.kfb[k + 1]


def _err(file, key, value, allowed):
    return ScasError(f"{printable(file)}: {printable(key)} = {shown(value)}: {allowed}")


def _num(file, key, v, positive=False, allow_inf=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(file, key, v, "must be a number")
    try:
        v = float(v)
    except OverflowError:
        v = math.copysign(math.inf, v)
    if math.isnan(v) or (math.isinf(v) and not allow_inf) or (math.isfinite(v) and abs(v) > MAX_MAGNITUDE):
        raise _err(file, key, v, f"must be a finite number of at most {MAX_MAGNITUDE:g} in magnitude")
    if positive and v < 0:
        raise _err(file, key, v, "must be >= 0")
    return v


def scas_from_dict(d, file="<dict>"):
    """Validate the ``[scas]`` table of a SCAS file."""
    if "scas" not in d or not isinstance(d["scas"], dict):
        raise _err(file, "scas", d.get("scas"), "the file needs a [scas] table")
    sc = d["scas"]
    known = {
        "name",
        "breakpoints_kt",
        "authority_in",
        "actuator_tau_s",
        "washout_tau_s",
        "feedback",
        "feedforward",
        "axes",
        "source",
    }
    for k in sc:
        if k not in known:
            raise _err(file, f"scas.{k}", sc[k], "unknown key; allowed: " + ", ".join(sorted(known)))
    bp = sc.get("breakpoints_kt", [0.0])
    if not isinstance(bp, list) or not bp or len(bp) > SCAS_MAX_BREAKPOINTS:
        raise _err(file, "scas.breakpoints_kt", bp, f"a list of 1 to {SCAS_MAX_BREAKPOINTS} airspeeds in kt")
    bp = [_num(file, "scas.breakpoints_kt", v) for v in bp]
    if any(b2 <= b1 for b1, b2 in zip(bp, bp[1:], strict=False)):
        raise _err(file, "scas.breakpoints_kt", bp, "must be strictly increasing")
    n = len(bp)

    def per(table, names, default, key, positive=True, allow_inf=False):
        t = sc.get(table, {})
        if not isinstance(t, dict):
            raise _err(file, f"scas.{table}", t, "must be a table of " + ", ".join(names))
        out = []
        for k in t:
            if k not in names:
                raise _err(file, f"scas.{table}.{k}", t[k], "unknown name; allowed: " + ", ".join(names))
        for nme in names:
            out.append(_num(file, f"scas.{table}.{nme}", t[nme], positive, allow_inf) if nme in t else default)
        return tuple(out)

    authority = per("authority_in", CONTROLS, math.inf, "authority", allow_inf=True)
    act_tau = per("actuator_tau_s", CONTROLS, 0.0, "actuator")
    wo_tau = per("washout_tau_s", FEEDBACK, 0.0, "washout")

    def matrix(table, cols, width):
        m = np.zeros((n, 4, width))
        t = sc.get(table, {})
        if not isinstance(t, dict):
            raise _err(file, f"scas.{table}", t, "must be a table with one sub-table per control (lon, col, lat, ped)")
        for row, entries in t.items():
            if row not in CONTROLS:
                raise _err(file, f"scas.{table}.{row}", entries, "unknown control; allowed: " + ", ".join(CONTROLS))
            if not isinstance(entries, dict):
                raise _err(file, f"scas.{table}.{row}", entries, "must be a table of gains by name")
            for col, vals in entries.items():
                if col not in cols:
                    raise _err(file, f"scas.{table}.{row}.{col}", vals, "unknown name; allowed: " + ", ".join(cols))
                v = vals if isinstance(vals, list) else [vals]
                if len(v) not in (1, n):
                    raise _err(file, f"scas.{table}.{row}.{col}", vals, f"needs 1 value or one per breakpoint ({n})")
                v = [_num(file, f"scas.{table}.{row}.{col}", x) for x in v]
                m[:, CONTROLS.index(row), cols.index(col)] = v if len(v) == n else v * n
        return m

    kff = matrix("feedforward", CONTROLS, 4)
    kfb = matrix("feedback", FEEDBACK, 8)
    axes = sc.get("axes", {})
    if not isinstance(axes, dict) or any(k not in CONTROLS or not isinstance(v, bool) for k, v in axes.items()):
        raise _err(file, "scas.axes", axes, "a table of true/false per control (lon, col, lat, ped)")
    return ScasConfig(
        name=str(sc.get("name", "")),
        breakpoints=tuple(b * FPS_PER_KT for b in bp),
        kff=kff,
        kfb=kfb,
        authority=authority,
        actuator_tau=act_tau,
        washout_tau=wo_tau,
        source=file,
        axes=tuple(axes.get(c, True) for c in CONTROLS),
    )


def load_scas(path):
    """Load a SCAS file (path or built-in name, e.g. ``"ah1g_example"``)."""
    try:
        if str(path) in BUILTIN:
            text = resources.files("helidyn.config").joinpath("data", BUILTIN[str(path)]).read_text(encoding="utf-8")
            label = f"<built-in {BUILTIN[str(path)]}>"
        else:
            text, label = read_text_file(path, f"built-in SCAS: {', '.join(BUILTIN)}"), str(Path(path))
        d = parse_toml(text, label)
    except ConfigError as exc:
        raise ScasError(str(exc)) from None
    return scas_from_dict(d, label)
