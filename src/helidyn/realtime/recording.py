"""Flight recording of every frame: the recorder and the recording's file format.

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
  every column, and on closing the number of rows, ``complete: true`` and the checksums
  of the data rows (``sha256`` of their bytes as written, and ``control_sha256``, one
  per control column, of the column's fields each followed by a newline).  A recording
  whose writing failed (a full disk) is cut back to its last complete row when it
  closes; its header then says ``complete: false``, ``write_error`` and the rows and
  checksums of what was kept.  The aircraft entry records the parameter vector and the
  aircraft's configuration values, so a replay needs neither the aircraft file nor the
  options of the flight.

Every float is written with :func:`repr`, the shortest decimal string that reads back
as the same IEEE-754 double (at most 17 significant digits), and read back with
:class:`float`, so the round trip is exact.  JSON floats use the same ``repr``.

This module holds the writing side: :class:`FlightRecorder`, the format's constants
and file names (:func:`header_path`, :func:`stats_path`), :func:`check_record_path`
(can a recording be written there?) and the errors :class:`RecordingError` and
:class:`RecordingDamaged`.  Reading a recording back, verifying it against its header
and replaying it are in :mod:`helidyn.realtime.replay`.

Example::

    from helidyn.realtime.recording import FlightRecorder
    from helidyn.realtime.replay import replay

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
import hashlib
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from helidyn import __version__
from helidyn.config.loader import as_dict
from helidyn.model.indices import CONTROL_NAMES, CONTROL_UNITS, GUST_NAMES, GUST_UNITS, STATE_NAMES, STATE_UNITS
from helidyn.realtime.loop import Frame, RealtimeLoop

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "RecordingError",
    "RecordingDamaged",
    "header_path",
    "stats_path",
    "check_record_path",
    "FlightRecorder",
]

FORMAT = "helidyn-flight-recording"
FORMAT_VERSION = 1
CONTROL_PREFIX = "ctl_"
_INDEX_COLUMNS = ("segment", "k", "t")


def header_path(csv_path: str | os.PathLike) -> Path:
    """The JSON sidecar of a recording: the CSV path with the suffix ``.json``."""
    p = Path(csv_path)
    return p.with_suffix(".json") if p.suffix.lower() != ".json" else p.with_name(p.name + ".header.json")


def stats_path(csv_path: str | os.PathLike) -> Path:
    """Where ``helidyn fly`` writes the loop statistics of a recording: ``<name>.stats.json``."""
    return Path(csv_path).with_suffix(".stats.json")


class RecordingError(ValueError):
    """A recording that cannot be written or read; the message names the file and the problem."""


class RecordingDamaged(RecordingError):
    """A data row of a recording that cannot be read back as written.

    ``row`` is the 0-based data row (the file's line ``row + 2``: line 1 holds the column
    names) and ``column`` the column's name.
    """

    def __init__(self, path: str | os.PathLike, row: int, column: str, what: str) -> None:
        self.path, self.row, self.column, self.what = Path(path), row, column, what
        super().__init__(f"{path}: {damage_text(row, column, what)}")


def damage_text(row: int, column: str | None, what: str) -> str:
    """``damaged at row N (line L), column C: what`` (the words every damage report uses)."""
    col = f", column {column}" if column else ""
    return f"damaged at row {row} (line {row + 2}){col}: {what}"


def _reason(exc: OSError) -> str:
    """The OS's words for an error ("No space left on device"), with its errno name."""
    import errno

    name = errno.errorcode.get(exc.errno or 0)
    text = exc.strerror or str(exc)
    return f"{text} ({name})" if name else text


def check_record_path(path: str | os.PathLike) -> Path:
    """Check that a recording can be written at ``path`` (with its header and stats files).

    Creates missing parent folders (as the recorder would) and probes each file by
    opening it for appending (a file that did not exist is removed again).  Raises
    :class:`RecordingError` naming the path and what is wrong.
    """
    p = Path(path)
    if p.name in ("", ".", ".."):
        raise RecordingError(f"{path}: give a file name for the recording, such as {p / 'flight.csv'}")
    for q in (p, header_path(p), stats_path(p)):
        if q.is_dir():
            raise RecordingError(f"{q} is a folder; give a file name for the recording, such as {p / 'flight.csv'}")
    parent = p.parent
    existing = parent
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if existing.exists() and not existing.is_dir():
        raise RecordingError(f"cannot write the recording {p}: {existing} is a file, not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RecordingError(
            f"cannot write the recording {p}: cannot create the folder {parent}: {_reason(exc)}"
        ) from None
    for q, what in ((p, ""), (header_path(p), "'s header"), (stats_path(p), "'s stats file")):
        existed = q.exists()
        try:
            with open(q, "ab"):
                pass
        except OSError as exc:
            raise RecordingError(f"cannot write the recording{what} {q}: {_reason(exc)}") from None
        if not existed:
            try:
                q.unlink()
            except OSError:
                pass
    return p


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
        # the configuration values, so that the aircraft object is rebuilt as flown
        # (and a replay can tell whether the aircraft file has changed since)
        "values": _jsonable(as_dict(ac)) if hasattr(ac, "main_rotor") else None,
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
        Recorded in the header (aircraft, options, parameter vector, configuration values)
        so that :func:`replay` can rebuild the model.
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

    A file that cannot be created raises :class:`RecordingError` here.  A write that
    fails later (a full disk, a file-size limit) ends the recording: :attr:`error` says
    what happened, :meth:`record` then does nothing (so the loop is not disturbed; the
    caller decides whether to stop the flight), :meth:`write_row` raises
    :class:`RecordingError`, and :meth:`close` cuts the file back to its last complete
    row and records the rows kept.  :meth:`close` never raises for the OS; when the
    header cannot be rewritten :attr:`header_error` says so.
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
        self.error: str | None = None  #: why writing stopped (the OS error), or None
        self.header_error: str | None = None  #: why the header could not be rewritten at close, or None
        self.closed = False
        self._sha = hashlib.sha256()
        self._ctl_sha = [hashlib.sha256() for _ in range(self.nu)]
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)  # a new flights folder is made, as simulate() does
            self._write_header()
            self._fh = open(self.path, "wb")  # bytes: the checksum is of exactly what is written
            self._fh.write((",".join(self.columns) + "\n").encode("ascii"))
            self._fh.flush()
        except OSError as exc:
            raise RecordingError(f"cannot write the recording {self.path}: {_reason(exc)}") from None

    @classmethod
    def for_loop(cls, path: str | os.PathLike, loop: RealtimeLoop, **kw) -> FlightRecorder:
        """A recorder with the loop's ``x0``, ``u0``, ``dt`` and ``t0`` (other options as keywords)."""
        return cls(path, x0=loop.x0, u0=loop.u0, dt=loop.dt, t0=loop.t0, **kw)

    def _write_header(self) -> None:
        # Write to a temporary file and rename, so a reader never sees half a header.
        tmp = self.header_file.with_name(self.header_file.name + ".tmp")
        try:
            tmp.write_text(json.dumps(self.header, indent=1, allow_nan=False) + "\n", encoding="utf-8")
            os.replace(tmp, self.header_file)
        except OSError:
            try:
                tmp.unlink()
            except OSError:
                pass
            raise

    def write_row(self, segment: int, k: int, t: float, u, x) -> None:
        """Append one row (see the module docstring for the meaning of each column).

        Raises :class:`RecordingError` when the recording is closed or writing failed
        (:attr:`error`).
        """
        if self.closed:
            raise ValueError(f"recording {self.path} is closed")
        if self.error is not None:
            raise RecordingError(self.error)
        if not self._write(segment, k, t, u, x):
            raise RecordingError(self.error)

    def _write(self, segment, k, t, u, x) -> bool:
        u = _floats(u)
        x = _floats(x)
        if len(u) != self.nu or len(x) != self.nx:
            raise ValueError(f"row needs {self.nu} controls and {self.nx} states, got {len(u)} and {len(x)}")
        ctl = [repr(v) for v in u]
        line = (f"{int(segment)},{int(k)},{float(t)!r}," + ",".join(ctl) + "," + ",".join(map(repr, x)) + "\n").encode(
            "ascii"
        )
        try:
            self._fh.write(line)
            if (self.rows + 1) % self.flush_every == 0:
                self._fh.flush()
        except OSError as exc:
            self._fail(exc)
            return False
        self.rows += 1
        self._sha.update(line)
        for h, v in zip(self._ctl_sha, ctl, strict=True):
            h.update(v.encode("ascii") + b"\n")
        return True

    def _fail(self, exc: OSError) -> None:
        """Writing failed: note it, release the file, keep what is on disk up to its last complete row."""
        self.error = f"writing the recording {self.path} failed: {_reason(exc)}"
        try:
            self._fh.close()  # tries to flush what is buffered once more
        except OSError:
            pass
        try:
            if not self._fh.closed:
                self._fh.raw.close()
        except (OSError, AttributeError):
            pass
        try:
            _cut_to_last_row(self.path)
            self.rows, sha, ctl = _digest_rows(self.path, self.nu)
            self._sha, self._ctl_sha = sha, ctl
        except OSError as exc2:  # the file cannot even be read back: the header cannot vouch for it
            self.error += f"; the rows kept could not be counted ({_reason(exc2)})"
            self.rows, self._sha, self._ctl_sha = 0, None, None

    def record(self, frame: Frame) -> None:
        """Record a stepped :class:`~helidyn.realtime.loop.Frame` (paused frames are skipped).

        After a write error (:attr:`error`) this does nothing.
        """
        if frame.paused or self.error is not None or self.closed:
            return
        self._write(frame.segment, frame.k, frame.t, frame.u, frame.x)

    def flush(self) -> None:
        if self.error is None and not self.closed:
            try:
                self._fh.flush()
            except OSError as exc:
                self._fail(exc)

    def close(self, stats: Any = None) -> None:
        """Flush and close the CSV and complete the header (``stats``: optional loop stats).

        Never raises for the OS: a failed final flush is a write error (:attr:`error`), a
        header that cannot be rewritten is :attr:`header_error`.
        """
        if self.closed:
            return
        if self.error is None:
            try:
                self._fh.close()
            except OSError as exc:
                self._fail(exc)
        self.closed = True
        self.header["rows"] = self.rows
        self.header["complete"] = self.error is None
        if self.error is not None:
            self.header["write_error"] = self.error
        if self._sha is not None:
            self.header["sha256"] = self._sha.hexdigest()
            self.header["control_sha256"] = {
                CONTROL_PREFIX + n: h.hexdigest()
                for n, h in zip(self.header["control_names"], self._ctl_sha, strict=True)
            }
        if stats is not None:
            self.header["loop_stats"] = _jsonable(stats.as_dict() if hasattr(stats, "as_dict") else stats)
        try:
            self._write_header()
        except OSError as exc:
            self.header_error = f"cannot rewrite the recording's header {self.header_file}: {_reason(exc)}"

    def __enter__(self) -> FlightRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _cut_to_last_row(path: Path) -> None:
    """Truncate a CSV after its last newline (a row cut short by a failed write goes)."""
    with open(path, "r+b") as fh:
        end = fh.seek(0, os.SEEK_END)
        pos = end
        while pos > 0:
            start = max(0, pos - 65536)
            fh.seek(start)
            chunk = fh.read(pos - start)
            i = chunk.rfind(b"\n")
            if i >= 0:
                keep = start + i + 1
                if keep != end:
                    fh.truncate(keep)
                return
            pos = start
        fh.truncate(0)


def _digest_rows(path: Path, nu: int):
    """Rows, SHA-256 of the data rows and per-control-column SHA-256 of a CSV as it is on disk."""
    sha = hashlib.sha256()
    ctl = [hashlib.sha256() for _ in range(nu)]
    rows = 0
    with open(path, "rb") as fh:
        fh.readline()  # the column names
        for line in fh:
            sha.update(line)
            fields = line.rstrip(b"\n").split(b",")
            for h, v in zip(ctl, fields[3 : 3 + nu], strict=False):
                h.update(v + b"\n")
            rows += 1
    return rows, sha, ctl
