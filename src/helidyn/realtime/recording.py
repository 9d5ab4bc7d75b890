"""Flight recording of every frame, and deterministic replay.

A recording is two files:

* ``<name>.csv``: one row per integration step, written as the flight goes
  (incrementally; flushed every ``flush_every`` rows, so a crash loses at most that
  many).  Columns::

      segment, k, t, ctl_lon, ctl_col, ctl_lat, ctl_ped, ctl_throttle, u, v, w, ..., gov_int

  ``k`` counts steps since the start or the last reset and ``t = t0 + k dt`` (s) is the
  time of the state in the row.  ``ctl_*`` are the controls held over the step that
  ended at ``t`` (in; throttle dimensionless).  The state columns use the names of
  :mod:`helidyn.model.state` (the controls carry the ``ctl_`` prefix because the state
  has its own ``throttle``).  ``segment`` starts at 0 and is incremented by every reset
  of the loop: the first row of a segment is one step from the initial state.

* ``<name>.json``: the header sidecar, written when the recording opens and rewritten
  (atomically) when it closes: format version, helidyn version, aircraft (name,
  source, model options and the full parameter vector), trim (condition, state,
  controls, summary), rate and step, seed, ``t0``, ``x0``, ``u0``, names and units of
  every column, and on closing the number of rows and ``complete: true``.

Every float is written with :func:`repr`, the shortest decimal string that reads back
as the same IEEE-754 double (at most 17 significant digits), and read back with
:class:`float`, so the round trip is exact.  JSON floats use the same ``repr``.

Replay (:func:`replay`) re-integrates the recorded controls from the recorded initial
state with the recorded step, using :func:`helidyn.integrate.rk4.rk4_step` (the loop's
own step) and the loop's time arithmetic, and compares every state bit for bit.  For a
helicopter the model is rebuilt from the parameter vector in the header, so the replay
does not depend on the aircraft file or options being unchanged since.

Example::

    rec = FlightRecorder.for_loop("flight.csv", loop, helicopter=tr.helicopter, trim=tr)
    loop.recorder = rec
    loop.run(120.0)
    rec.close()
    result = replay("flight.csv")
    assert result.identical, result.first_mismatch
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from helidyn import __version__
from helidyn.integrate.rk4 import rk4_step
from helidyn.model.indices import CONTROL_NAMES, CONTROL_UNITS, GUST_NAMES, GUST_UNITS, STATE_NAMES, STATE_UNITS
from helidyn.realtime.loop import Frame, RealtimeLoop

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "header_path",
    "FlightRecorder",
    "Recording",
    "read_recording",
    "helicopter_from_header",
    "ReplayResult",
    "replay",
]

FORMAT = "helidyn-flight-recording"
FORMAT_VERSION = 1
CONTROL_PREFIX = "ctl_"
_INDEX_COLUMNS = ("segment", "k", "t")


def header_path(csv_path: str | os.PathLike) -> Path:
    """The JSON sidecar of a recording: the CSV path with the suffix ``.json``."""
    p = Path(csv_path)
    return p.with_suffix(".json") if p.suffix.lower() != ".json" else p.with_name(p.name + ".header.json")


def _floats(a) -> list[float]:
    # tolist() gives Python floats, whose repr is the exact shortest round-trip form
    # (numpy 2 scalars would print as "np.float64(...)").
    return np.asarray(a, dtype=float).tolist()


def _jsonable(value: Any) -> Any:
    """Dataclasses, numpy arrays and tuples to plain JSON types (floats stay exact)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # JSON has no NaN/inf; keep the information as text
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)  # anything else: informative text rather than a failed header


def _helicopter_info(heli) -> dict[str, Any]:
    ac = heli.aircraft
    return {
        "name": ac.name,
        "description": ac.description,
        "source_file": ac.source_file,
        "options": _jsonable(heli.options),
        # informative only: the SCAS gains and engagement are in the parameter vector
        "scas": _jsonable(getattr(heli, "scas", None)),
        # may hold inf (an "unlimited" parameter): stored as the string "inf"
        "parameters": _jsonable(_floats(heli.prm)),
    }


def _trim_info(tr) -> dict[str, Any]:
    out = {"success": bool(tr.success), "message": tr.message, "condition": _jsonable(tr.condition)}
    if tr.success:
        out.update(
            x=_floats(tr.x),
            u=_floats(tr.u),
            summary=tr.summary(),
            controls_in=_jsonable(tr.controls_in),
            attitude_deg=_jsonable(tr.attitude_deg),
            power_hp=_jsonable(tr.power_hp),
        )
    return out


def _default_controls(n: int | None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names and units of a helicopter control vector of length ``n`` (5, or 11 with gusts)."""
    names, units = tuple(CONTROL_NAMES), tuple(CONTROL_UNITS)
    gust_names, gust_units = GUST_NAMES, GUST_UNITS
    if n is None or n == len(names):
        return names, units
    if gust_names and n == len(names) + len(gust_names):
        return names + tuple(gust_names), units + tuple(gust_units)
    raise ValueError(f"a control vector of {n} values is not the helicopter layout; give control_names")


class FlightRecorder:
    """Write every frame of a flight to CSV as it happens, with a JSON header sidecar.

    Parameters
    ----------
    path : path
        The CSV file (overwritten).  The header goes to :func:`header_path` of it.
    x0 : array_like
        Initial state (where the loop starts and where a reset returns).
    dt : float
        Integration step, s.
    t0 : float
        Time of ``x0``, s.
    u0 : array_like, optional
        Initial controls (for the header).
    state_names, state_units, control_names, control_units :
        Column names and units; default the helicopter layout of :mod:`helidyn.model.state`
        (the controls follow the length of ``u0``: the five cockpit controls, plus the six
        gust inputs when the control vector carries them).
    helicopter : Helicopter, optional
        Recorded in the header (aircraft, options, parameter vector) so that
        :func:`replay` can rebuild the model.
    trim : TrimResult, optional
        The trim the flight started from.
    seed : int, optional
        Random seed of anything stochastic in the run (turbulence), for the header.
    metadata : mapping, optional
        Extra JSON-serialisable information for the header (key ``"metadata"``).
    flush_every : int
        Rows between flushes to the OS (default 100: 1 s at 100 Hz).

    Use :meth:`record` (the loop calls it) or :meth:`write_row`; close with
    :meth:`close` (or a ``with`` block), which completes the header.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        x0,
        dt: float,
        t0: float = 0.0,
        u0=None,
        state_names=STATE_NAMES,
        state_units=STATE_UNITS,
        control_names=None,
        control_units=None,
        helicopter: Any = None,
        trim: Any = None,
        seed: int | None = None,
        metadata: Mapping[str, Any] | None = None,
        flush_every: int = 100,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)  # a new flights folder is made, as simulate() does
        self.header_file = header_path(self.path)
        x0 = np.array(x0, dtype=float)
        if x0.ndim != 1 or len(state_names) != x0.size or len(state_units) != x0.size:
            raise ValueError(
                f"x0 has {x0.size} values but {len(state_names)} state names and {len(state_units)} units were given"
            )
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r} must be a finite number > 0 (s)")
        if control_names is None:
            control_names, control_units = _default_controls(None if u0 is None else len(np.ravel(u0)))
        elif control_units is None:
            control_units = ["-"] * len(control_names)
        if len(control_units) != len(control_names):
            raise ValueError("control_names and control_units differ in length")
        if u0 is not None and len(np.ravel(u0)) != len(control_names):
            raise ValueError(f"u0 has {len(np.ravel(u0))} values but {len(control_names)} control names were given")
        if isinstance(flush_every, bool) or not isinstance(flush_every, int) or flush_every < 1:
            raise ValueError(f"flush_every = {flush_every!r} must be an integer >= 1")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
            raise ValueError(f"seed = {seed!r} must be an integer or None")
        self.nx, self.nu = x0.size, len(control_names)
        self.dt, self.t0 = float(dt), float(t0)
        self.columns = list(_INDEX_COLUMNS) + [CONTROL_PREFIX + n for n in control_names] + list(state_names)
        if len(set(self.columns)) != len(self.columns):
            raise ValueError(f"column names are not unique: {self.columns}")
        self.header: dict[str, Any] = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "helidyn_version": __version__,
            "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "csv": self.path.name,
            "integrator": "classical RK4, fixed step, controls held over each step "
            "(helidyn.integrate.rk4.rk4_step); t = t0 + k * dt",
            "rate_hz": 1.0 / self.dt,
            "dt": self.dt,
            "t0": self.t0,
            "x0": _floats(x0),
            "u0": None if u0 is None else _floats(u0),
            "seed": seed,
            "columns": self.columns,
            "state_names": list(state_names),
            "state_units": list(state_units),
            "control_names": list(control_names),
            "control_units": list(control_units),
            "aircraft": None if helicopter is None else _helicopter_info(helicopter),
            "trim": None if trim is None else _trim_info(trim),
            "metadata": _jsonable(dict(metadata or {})),
            "rows": 0,
            "complete": False,
        }
        self.flush_every = flush_every
        self.rows = 0
        self._write_header()
        self._fh = open(self.path, "w", encoding="ascii", newline="\n")
        self._fh.write(",".join(self.columns) + "\n")
        self._fh.flush()
        self.closed = False

    @classmethod
    def for_loop(cls, path: str | os.PathLike, loop: RealtimeLoop, **kw) -> FlightRecorder:
        """A recorder with the loop's ``x0``, ``u0``, ``dt`` and ``t0`` (other options as keywords)."""
        return cls(path, x0=loop.x0, u0=loop.u0, dt=loop.dt, t0=loop.t0, **kw)

    def _write_header(self) -> None:
        # Write to a temporary file and rename, so a reader never sees half a header.
        tmp = self.header_file.with_name(self.header_file.name + ".tmp")
        tmp.write_text(json.dumps(self.header, indent=1, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, self.header_file)

    def write_row(self, segment: int, k: int, t: float, u, x) -> None:
        """Append one row (see the module docstring for the meaning of each column)."""
        if self.closed:
            raise ValueError(f"recording {self.path} is closed")
        u = _floats(u)
        x = _floats(x)
        if len(u) != self.nu or len(x) != self.nx:
            raise ValueError(f"row needs {self.nu} controls and {self.nx} states, got {len(u)} and {len(x)}")
        self._fh.write(
            f"{int(segment)},{int(k)},{float(t)!r}," + ",".join(map(repr, u)) + "," + ",".join(map(repr, x)) + "\n"
        )
        self.rows += 1
        if self.rows % self.flush_every == 0:
            self._fh.flush()

    def record(self, frame: Frame) -> None:
        """Record a stepped :class:`~helidyn.realtime.loop.Frame` (paused frames are skipped)."""
        if frame.paused:
            return
        self.write_row(frame.segment, frame.k, frame.t, frame.u, frame.x)

    def flush(self) -> None:
        self._fh.flush()

    def close(self, stats: Any = None) -> None:
        """Flush and close the CSV and complete the header (``stats``: optional loop stats)."""
        if self.closed:
            return
        self._fh.close()
        self.closed = True
        self.header["rows"] = self.rows
        self.header["complete"] = True
        if stats is not None:
            self.header["loop_stats"] = _jsonable(stats.as_dict() if hasattr(stats, "as_dict") else stats)
        self._write_header()

    def __enter__(self) -> FlightRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class Recording:
    """A recording read back (arrays aligned by row).

    ``segment`` and ``k`` (int arrays), ``t`` (s), ``u`` (rows x controls),
    ``x`` (rows x states), the ``header`` dict, and :attr:`x0`, :attr:`dt`, :attr:`t0`.
    """

    header: dict[str, Any]
    segment: np.ndarray
    k: np.ndarray
    t: np.ndarray
    u: np.ndarray
    x: np.ndarray

    @property
    def x0(self) -> np.ndarray:
        return np.array(self.header["x0"], dtype=float)

    @property
    def dt(self) -> float:
        return float(self.header["dt"])

    @property
    def t0(self) -> float:
        return float(self.header["t0"])

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.header["state_names"])

    def __len__(self) -> int:
        return len(self.t)


def read_recording(path: str | os.PathLike) -> Recording:
    """Read a recording's CSV and header.  Raises ValueError for a malformed file.

    An incomplete recording (the writer did not close it) is read up to its last
    complete row.
    """
    p = Path(path)
    header = json.loads(header_path(p).read_text(encoding="utf-8"))
    if header.get("format") != FORMAT:
        raise ValueError(f"{header_path(p)}: not a {FORMAT} header")
    if header.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{header_path(p)}: format version {header.get('format_version')!r}, this helidyn reads {FORMAT_VERSION}"
        )
    columns = header["columns"]
    nu, nx = len(header["control_names"]), len(header["state_names"])
    rows: list[list[str]] = []
    with open(p, encoding="ascii", newline="") as fh:
        first = fh.readline().rstrip("\n").split(",")
        if first != columns:
            raise ValueError(f"{p}: CSV columns do not match the header")
        for n, line in enumerate(fh, start=2):
            if not line.endswith("\n"):
                break  # a row cut short by a crash; everything before it is intact
            fields = line.rstrip("\n").split(",")
            if len(fields) != len(columns):
                raise ValueError(f"{p}:{n}: {len(fields)} fields, expected {len(columns)}")
            rows.append(fields)
    m = len(rows)
    seg = np.array([int(r[0]) for r in rows], dtype=np.int64)
    k = np.array([int(r[1]) for r in rows], dtype=np.int64)
    # float() of repr() is exact; np.array of Python floats keeps the bits.
    t = np.array([float(r[2]) for r in rows], dtype=float)
    u = np.array([[float(v) for v in r[3 : 3 + nu]] for r in rows], dtype=float).reshape(m, nu)
    x = np.array([[float(v) for v in r[3 + nu :]] for r in rows], dtype=float).reshape(m, nx)
    return Recording(header, seg, k, t, u, x)


def helicopter_from_header(header: Mapping[str, Any]):
    """Rebuild the recorded :class:`~helidyn.model.helicopter.Helicopter` from a header.

    The recorded parameter vector is used as is, so the model is the recorded one even
    if the aircraft file has changed since.  The aircraft object (names, travel) is
    loaded from the recorded source when it is a file that still exists, else the
    built-in AH-1G is used.
    """
    from helidyn.config.loader import load_aircraft
    from helidyn.model.helicopter import Helicopter

    info = header.get("aircraft")
    if not info:
        raise ValueError("the recording has no aircraft in its header: pass derivatives to replay()")
    src = info.get("source_file", "")
    ac = load_aircraft(src) if src and Path(src).is_file() else load_aircraft()
    opts = dict(info.get("options", {}))
    if "wind_ned" in opts:
        opts["wind_ned"] = tuple(opts["wind_ned"])
    p = np.array([float(v) for v in info["parameters"]], dtype=float)  # float("inf") reads the strings
    return Helicopter(ac, prm=p, **opts)


@dataclass
class ReplayResult:
    """Outcome of :func:`replay`.

    ``identical`` is True when every replayed state has exactly the recorded bits (and
    every recorded time is ``t0 + k dt``) and the file holds every row its header
    records.  ``n_mismatched_rows`` counts rows that differ; ``first_mismatch``
    describes the first one; ``max_abs_diff`` is the largest absolute state difference;
    ``x`` holds the replayed states.  ``complete`` is False for a recording its writer
    never closed (a crash: the rows present are replayed, but nothing says how many
    there should be); ``truncated`` says where a closed recording's file ends short of
    the rows its header records.
    """

    identical: bool
    rows: int
    n_mismatched_rows: int
    first_mismatch: str | None
    max_abs_diff: float
    x: np.ndarray
    complete: bool = True
    truncated: str | None = None


def replay(recording: Recording | str | os.PathLike, derivatives: Callable | None = None) -> ReplayResult:
    """Re-integrate a recording's controls from its initial state and compare bit for bit.

    ``derivatives(t, x, u)`` defaults to the helicopter rebuilt from the header
    (:func:`helicopter_from_header`).  The replay feeds its *own* states forward, so it
    is a true re-simulation: a single differing bit anywhere shows up.
    """
    rec = recording if isinstance(recording, Recording) else read_recording(recording)
    if derivatives is None:
        derivatives = helicopter_from_header(rec.header).derivatives
    dt, t0, x0 = rec.dt, rec.t0, rec.x0
    names = rec.state_names
    out = np.empty_like(rec.x)
    x = x0.copy()
    seg, k_prev = None, 0
    n_bad, first, max_diff = 0, None, 0.0
    for i in range(len(rec)):
        s, k = int(rec.segment[i]), int(rec.k[i])
        if s != seg:  # a reset: back to the initial state
            if seg is not None and s < seg:
                raise ValueError(f"row {i}: segment {s} after segment {seg}; rows are out of order")
            seg, x, k_prev = s, x0.copy(), 0
        if k != k_prev + 1:
            raise ValueError(f"row {i}: step {k} follows step {k_prev} in segment {s}; rows are missing")
        # The loop's own time arithmetic: start and end times from k, never accumulated.
        x = rk4_step(derivatives, t0 + k_prev * dt, x, rec.u[i], dt)
        out[i] = x
        k_prev = k
        t_ok = rec.t[i] == t0 + k * dt
        same = x.view(np.uint64) == rec.x[i].view(np.uint64)  # bits: -0.0 != 0.0, NaN == NaN
        if not (same.all() and t_ok):
            n_bad += 1
            diff = np.abs(x - rec.x[i])
            max_diff = max(max_diff, float(np.nanmax(diff)) if diff.size else 0.0)
            if first is None:
                if not t_ok:
                    first = f"row {i}: recorded t = {rec.t[i]!r} s, expected t0 + k dt = {t0 + k * dt!r} s"
                else:
                    j = int(np.argmin(same))
                    first = (
                        f"row {i} (segment {s}, k = {k}, t = {rec.t[i]!r} s): state {names[j]} "
                        f"recorded {rec.x[i, j]!r}, replayed {x[j]!r}"
                    )
    complete = bool(rec.header.get("complete", False))
    truncated = None
    recorded_rows = rec.header.get("rows")
    if complete and isinstance(recorded_rows, int) and recorded_rows != len(rec):
        truncated = f"truncated at row {len(rec)}: the header records {recorded_rows} rows, the file holds {len(rec)}"
    return ReplayResult(n_bad == 0 and truncated is None, len(rec), n_bad, first, max_diff, out, complete, truncated)
