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

Replay (:func:`replay`) re-integrates the recorded controls from the recorded initial
state with the recorded step, using :func:`helidyn.integrate.rk4.rk4_step` (the loop's
own step) and the loop's time arithmetic, and compares every state bit for bit.  For a
helicopter the model is rebuilt from the parameter vector in the header, so the replay
does not depend on the aircraft file or options being unchanged since (it says so when
the file is gone or different).  It also verifies the file against its header: a file
with fewer rows than the header records is "truncated at row N (the header says M
rows)", and a file whose bytes do not match the recorded checksum is "damaged at row N
(line L), column C" (found by re-encoding every row as the recorder writes it, by the
per-column control checksums and by comparing every state with the replay).  Problems
with the files themselves raise :class:`RecordingError` (a ``ValueError``) naming the
file; rows that cannot be parsed raise :class:`RecordingDamaged` with the row and column.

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
import hashlib
import json
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from helidyn import __version__
from helidyn.config.loader import as_dict
from helidyn.integrate.rk4 import rk4_step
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


@dataclass
class Recording:
    """A recording read back (arrays aligned by row).

    ``segment`` and ``k`` (int arrays), ``t`` (s), ``u`` (rows x controls),
    ``x`` (rows x states), the ``header`` dict, and :attr:`x0`, :attr:`dt`, :attr:`t0`.
    ``path`` is the CSV it was read from (None for one built in memory), ``sha256`` the
    checksum of the data rows' bytes as read, and ``extra_bytes`` the length of an
    unterminated last line (not a row).
    """

    header: dict[str, Any]
    segment: np.ndarray
    k: np.ndarray
    t: np.ndarray
    u: np.ndarray
    x: np.ndarray
    path: Path | None = None
    sha256: str | None = None
    extra_bytes: int = 0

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


_MAX_INDEX = 2**53  # segment and step counts: exact in a double, far beyond any flight


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_number(v: Any) -> bool:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def _is_names(v: Any) -> bool:
    return isinstance(v, list) and all(isinstance(n, str) and n for n in v)


def _check_header(h: Any, hp: Path) -> dict[str, Any]:
    """Every header key the reader and replay rely on, with its type; RecordingError otherwise."""
    if not isinstance(h, dict):
        raise RecordingError(f"{hp}: not a {FORMAT} header (a JSON object is needed, found {type(h).__name__})")
    if h.get("format") != FORMAT:
        raise RecordingError(f"{hp}: not a {FORMAT} header (its 'format' is {_short(h.get('format'))})")
    version = h.get("format_version")
    if isinstance(version, bool) or version != FORMAT_VERSION:
        raise RecordingError(f"{hp}: format version {_short(version)}, this helidyn reads {FORMAT_VERSION}")

    def need(key: str, ok: Callable[[Any], bool], what: str, optional: bool = False) -> None:
        if key not in h:
            if optional:
                return
            raise RecordingError(f"{hp}: the header has no {key!r} ({what})")
        if not ok(h[key]):
            raise RecordingError(f"{hp}: header key {key!r} = {_short(h[key])} must be {what}")

    need("columns", _is_names, "the list of the CSV's column names")
    need("state_names", _is_names, "the list of the state names")
    need("control_names", _is_names, "the list of the control names")
    need("dt", lambda v: _is_number(v) and v > 0, "the step, a finite number > 0 (s)")
    need("t0", _is_number, "the start time, a finite number (s)")
    nx = len(h["state_names"])
    need("x0", lambda v: isinstance(v, list) and len(v) == nx and all(map(_is_number, v)), f"{nx} finite numbers")
    need("rows", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0, "an integer >= 0", True)
    need("complete", lambda v: isinstance(v, bool), "true or false", True)
    need("write_error", lambda v: isinstance(v, str), "a text", True)
    need(
        "sha256",
        lambda v: isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v),
        "64 hexadecimal digits",
        True,
    )
    need(
        "control_sha256",
        lambda v: isinstance(v, dict) and all(isinstance(c, str) for c in v.values()),
        "a table of column name to checksum",
        True,
    )
    need("aircraft", lambda v: v is None or isinstance(v, dict), "a table or null", True)
    expected = list(_INDEX_COLUMNS) + [CONTROL_PREFIX + n for n in h["control_names"]] + list(h["state_names"])
    if h["columns"] != expected:
        raise RecordingError(f"{hp}: the header's 'columns' do not match its 'control_names' and 'state_names'")
    return h


def _read_header(p: Path) -> dict[str, Any]:
    hp = header_path(p)
    try:
        raw = hp.read_bytes()
    except FileNotFoundError:
        raise RecordingError(
            f"{p}: the recording's JSON header {hp} is missing (a recording is the CSV and the header beside it)"
        ) from None
    except OSError as exc:
        raise RecordingError(f"{hp}: cannot read the recording's header: {_reason(exc)}") from None
    try:
        header = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{hp}: not a JSON header (byte {exc.start} is not UTF-8)") from None
    except json.JSONDecodeError as exc:
        raise RecordingError(f"{hp}: not a JSON header (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except RecursionError:
        raise RecordingError(f"{hp}: not a JSON header (nested too deeply)") from None
    return _check_header(header, hp)


def _parse_row(p: Path, i: int, line: bytes, columns: list[str], nu: int):
    """One data row (without its newline) -> (segment, k, t, u list, x list); RecordingDamaged otherwise."""
    try:
        text = line.decode("ascii")
    except UnicodeDecodeError as exc:
        j = line.count(b",", 0, exc.start)
        col = columns[j] if j < len(columns) else None
        raise RecordingDamaged(p, i, col, f"byte {line[exc.start]:#04x} is not ASCII") from None
    fields = text.split(",")
    if len(fields) != len(columns):
        raise RecordingDamaged(p, i, None, f"{len(fields)} fields, expected {len(columns)}")
    ints = []
    for j in (0, 1):
        try:
            v = int(fields[j])
        except ValueError:
            raise RecordingDamaged(p, i, columns[j], f"{_short(fields[j])} is not an integer") from None
        if not 0 <= v < _MAX_INDEX:
            raise RecordingDamaged(p, i, columns[j], f"{_short(fields[j])} is out of range")
        ints.append(v)
    floats = []
    for j in range(2, len(fields)):
        try:
            floats.append(float(fields[j]))
        except ValueError:
            raise RecordingDamaged(p, i, columns[j], f"{_short(fields[j])} is not a number") from None
    return ints[0], ints[1], floats[0], floats[1 : 1 + nu], floats[1 + nu :]


def read_recording(path: str | os.PathLike) -> Recording:
    """Read a recording's CSV and header.

    Raises :class:`RecordingError` (a ValueError) naming the file for a missing or
    malformed header or CSV, and :class:`RecordingDamaged` (with the row and column) for
    a data row that cannot be parsed.  An incomplete recording (the writer did not
    close it) is read up to its last complete row.
    """
    p = Path(path)
    header = _read_header(p)
    columns = header["columns"]
    nu, nx = len(header["control_names"]), len(header["state_names"])
    seg: list[int] = []
    ks: list[int] = []
    ts: list[float] = []
    us: list[list[float]] = []
    xs: list[list[float]] = []
    sha = hashlib.sha256()
    extra = 0
    try:
        fh = open(p, "rb")
    except FileNotFoundError:
        raise RecordingError(f"{p}: no such recording (its header {header_path(p)} exists)") from None
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read the recording: {_reason(exc)}") from None
    try:
        with fh:
            first = fh.readline()
            if not first:
                raise RecordingError(f"{p}: the file is empty (line 1 should hold the column names)")
            if first.rstrip(b"\n").split(b",") != [c.encode("utf-8") for c in columns] or not first.endswith(b"\n"):
                raise RecordingError(f"{p}: line 1: the CSV's column names do not match its header {header_path(p)}")
            for i, line in enumerate(fh):
                sha.update(line)
                if not line.endswith(b"\n"):
                    extra = len(line)  # a row cut short by a crash; everything before it is intact
                    break
                s, k, t, u, x = _parse_row(p, i, line[:-1], columns, nu)
                seg.append(s)
                ks.append(k)
                ts.append(t)
                us.append(u)
                xs.append(x)
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read the recording: {_reason(exc)}") from None
    m = len(ts)
    # float() of repr() is exact; np.array of Python floats keeps the bits.
    return Recording(
        header,
        np.array(seg, dtype=np.int64),
        np.array(ks, dtype=np.int64),
        np.array(ts, dtype=float),
        np.array(us, dtype=float).reshape(m, nu),
        np.array(xs, dtype=float).reshape(m, nx),
        path=p,
        sha256=sha.hexdigest(),
        extra_bytes=extra,
    )


def _aircraft_file(source: str) -> str | None:
    """The file an aircraft was loaded from, or None for a built-in or an unknown source."""
    if not source or source.startswith("<"):
        return None
    return source.removesuffix(" (with overrides)")


def _normalised(values: Any) -> Any:
    return json.loads(json.dumps(_jsonable(values), allow_nan=False))


def helicopter_from_header(header: Mapping[str, Any], notes: list[str] | None = None):
    """Rebuild the recorded :class:`~helidyn.model.helicopter.Helicopter` from a header.

    The recorded parameter vector is used as is, so the model is the recorded one even
    if the aircraft file has changed since.  The aircraft object (names, travel) is
    rebuilt from the recorded configuration values; a recording made before they were
    recorded loads it from the recorded source when that file still exists, else the
    built-in AH-1G.  When the aircraft file is gone, no longer loads or now holds other
    values, a line saying so (and that the recorded parameters are used) is appended to
    ``notes``.  Raises :class:`RecordingError` for a header whose aircraft entry cannot
    be rebuilt.
    """
    from helidyn.config.loader import ConfigError, from_dict, load_aircraft
    from helidyn.model.helicopter import Helicopter

    notes = [] if notes is None else notes
    info = header.get("aircraft")
    if not info:
        raise RecordingError("the recording has no aircraft in its header: pass derivatives to replay()")
    if not isinstance(info, Mapping):
        raise RecordingError("the header's 'aircraft' is not a table")
    src = info.get("source_file", "")
    src = src if isinstance(src, str) else ""
    values = info.get("values")
    file = _aircraft_file(src)
    current = None
    if file is not None:
        if not Path(file).is_file():
            notes.append(f"aircraft file {file} is gone; replaying with the recorded parameters")
        else:
            try:
                current = load_aircraft(file)
            except (ConfigError, OSError, ValueError) as exc:
                notes.append(f"aircraft file {file} no longer loads ({exc}); replaying with the recorded parameters")
            else:
                if values is not None and src == file and _normalised(as_dict(current)) != values:
                    notes.append(
                        f"aircraft file {file} changed since the recording; replaying with the recorded parameters"
                    )
    try:
        if isinstance(values, Mapping):
            name, description = info.get("name", ""), info.get("description", "")
            ac = from_dict(
                values,
                source=src or "<recording>",
                name=name if isinstance(name, str) else "",
                description=description if isinstance(description, str) else "",
                file_label="the recorded aircraft",
            )
        else:
            ac = current or load_aircraft()
        opts = dict(info.get("options", {}))
        if "wind_ned" in opts:
            opts["wind_ned"] = tuple(opts["wind_ned"])
        raw = info["parameters"]
        if not isinstance(raw, list):
            raise ValueError("'parameters' must be a list of numbers")
        p = np.array([float(v) for v in raw], dtype=float)  # float("inf") reads the strings
        heli = Helicopter(ac, prm=p, **opts)
    except (ConfigError, KeyError, TypeError, ValueError, OverflowError) as exc:
        what = f"{exc.args[0]!r} is missing" if isinstance(exc, KeyError) else str(exc)
        raise RecordingError(f"the recorded aircraft cannot be rebuilt: {what}") from None
    from helidyn.model.indices import NP

    if heli.prm.shape != (NP,):
        raise RecordingError(f"the recorded parameter vector has {heli.prm.size} values, this helidyn needs {NP}")
    return heli


@dataclass
class ReplayResult:
    """Outcome of :func:`replay`.

    ``identical`` is True when every replayed state has exactly the recorded bits (and
    every recorded time is ``t0 + k dt``), the file holds every row its header records
    and matches the recorded checksum.  ``n_mismatched_rows`` counts rows that differ;
    ``first_mismatch`` describes the first one; ``max_abs_diff`` is the largest absolute
    state difference; ``x`` holds the replayed states.  ``complete`` is False for a
    recording its writer never closed (a crash: the rows present are replayed, but
    nothing says how many there should be) or whose writing failed (``write_error``);
    ``truncated`` says where a file ends short of the rows its header records;
    ``damaged`` where its bytes differ from what was written (checksum mismatch);
    ``checksum`` is ``"verified"``, ``"absent"`` (a recording from before checksums, or
    an unclosed one) or ``"mismatch"``; ``notes`` are lines worth telling the user
    (aircraft file changed, no checksum, ...).
    """

    identical: bool
    rows: int
    n_mismatched_rows: int
    first_mismatch: str | None
    max_abs_diff: float
    x: np.ndarray
    complete: bool = True
    truncated: str | None = None
    damaged: str | None = None
    checksum: str = "absent"
    write_error: str | None = None
    notes: tuple[str, ...] = ()


def _sequence_problem(rec: Recording) -> tuple[int, str, str] | None:
    """The first row whose segment or step does not follow from the one before: (row, column, what)."""
    seg, k_prev = None, 0
    for i in range(len(rec)):
        s, k = int(rec.segment[i]), int(rec.k[i])
        if s != seg:
            if seg is not None and s < seg:
                return i, "segment", f"segment {s} after segment {seg}; rows are out of order"
            seg, k_prev = s, 0
        if k != k_prev + 1:
            return i, "k", f"step {k} follows step {k_prev} in segment {s}; rows are missing"
        k_prev = k
    return None


def _canonical_problem(path: Path, columns: list[str], nu: int, control_sums: Mapping[str, str]):
    """Second look at a CSV whose checksum failed: the first field not as the recorder writes it,
    and the control columns whose checksums differ.  Returns ((row, column, what) or None, bad columns)."""
    ctl = [hashlib.sha256() for _ in range(nu)]
    first = None
    with open(path, "rb") as fh:
        fh.readline()
        for i, line in enumerate(fh):
            if not line.endswith(b"\n"):
                break
            fields = line[:-1].decode("ascii").split(",")
            for h, v in zip(ctl, fields[3 : 3 + nu], strict=True):
                h.update(v.encode("ascii") + b"\n")
            if first is None:
                canon = [str(int(fields[0])), str(int(fields[1]))] + [repr(float(v)) for v in fields[2:]]
                for j, (a, b) in enumerate(zip(fields, canon, strict=True)):
                    if a != b:
                        first = (i, columns[j], f"{_short(a)} is not as the recorder writes {_short(b)}")
                        break
    names = columns[3 : 3 + nu]
    bad = [c for c, h in zip(names, ctl, strict=True) if c in control_sums and control_sums[c] != h.hexdigest()]
    return first, bad


def replay(recording: Recording | str | os.PathLike, derivatives: Callable | None = None) -> ReplayResult:
    """Re-integrate a recording's controls from its initial state and compare bit for bit.

    ``derivatives(t, x, u)`` defaults to the helicopter rebuilt from the header
    (:func:`helicopter_from_header`).  The replay feeds its *own* states forward, so it
    is a true re-simulation: a single differing bit anywhere shows up.  The file is
    also checked against its header (row count, checksum; see the module docstring).
    Raises :class:`RecordingError` naming the file when it cannot be replayed.
    """
    rec = recording if isinstance(recording, Recording) else read_recording(recording)
    where = f"{rec.path}: " if rec.path is not None else ""
    header = rec.header
    notes: list[str] = []
    if derivatives is None:
        try:
            derivatives = helicopter_from_header(header, notes).derivatives
        except RecordingError as exc:
            raise RecordingError(f"{where}{exc}") from None
    dt, t0, x0 = rec.dt, rec.t0, rec.x0
    if x0.shape != (rec.x.shape[1],):
        raise RecordingError(f"{where}the header's x0 has {x0.size} values, the rows {rec.x.shape[1]} states")
    names = rec.state_names
    complete = bool(header.get("complete", False))
    write_error = header.get("write_error")
    closed = complete or write_error is not None  # the writer counted and summed the rows
    # -- completeness: the rows the writer counted against the rows in the file
    truncated = None
    recorded_rows = header.get("rows")
    if closed and isinstance(recorded_rows, int):
        if len(rec) < recorded_rows:
            truncated = f"truncated at row {len(rec)} (the header says {recorded_rows} rows)"
        elif len(rec) > recorded_rows:
            truncated = f"the file holds {len(rec)} rows, the header says {recorded_rows}"
    # -- checksum
    recorded_sha = header.get("sha256") if closed else None
    if recorded_sha is None:
        checksum = "absent"
        if closed:
            notes.append(
                "the recording has no checksum (written before helidyn recorded one); rows not verified by one"
            )
    elif rec.path is not None and rec.sha256 == recorded_sha:
        checksum = "verified"
    elif rec.path is None:
        checksum = "absent"  # built in memory: there are no bytes to check
    else:
        checksum = "mismatch"
    damage: list[tuple[int, str | None, str]] = []
    bad_controls: list[str] = []
    if checksum == "mismatch" and truncated is None:
        try:
            first, bad_controls = _canonical_problem(
                rec.path, header["columns"], len(header["control_names"]), header.get("control_sha256") or {}
            )
        except (OSError, ValueError, UnicodeDecodeError):
            first = None
        if first is not None:
            damage.append(first)
    seq = _sequence_problem(rec)
    if seq is not None:
        if checksum == "mismatch":
            damage.append(seq)
        else:
            i, _, what = seq
            raise RecordingError(f"{where}row {i}: {what}")
    out = np.empty_like(rec.x)
    n_bad, first_bad, max_diff, first_row, first_cols = 0, None, 0.0, None, ()
    if seq is None:
        x = x0.copy()
        seg, k_prev = None, 0
        for i in range(len(rec)):
            s, k = int(rec.segment[i]), int(rec.k[i])
            if s != seg:  # a reset: back to the initial state
                seg, x, k_prev = s, x0.copy(), 0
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
                if first_bad is None:
                    first_row = i
                    if not t_ok:
                        first_cols = ("t",)
                        first_bad = f"row {i}: recorded t = {rec.t[i]!r} s, expected t0 + k dt = {t0 + k * dt!r} s"
                    else:
                        j = int(np.argmin(same))
                        first_cols = (names[j],)
                        first_bad = (
                            f"row {i} (segment {s}, k = {k}, t = {rec.t[i]!r} s): state {names[j]} "
                            f"recorded {rec.x[i, j]!r}, replayed {x[j]!r}"
                        )
    else:
        out[:] = np.nan
    if checksum == "mismatch" and truncated is None:
        if first_row is not None:
            if bad_controls:  # the controls fed the replay: the first state that moved shows the row
                damage.append((first_row, bad_controls[0], "its bytes differ from the recorded checksum"))
            else:
                damage.append((first_row, first_cols[0], "the recorded value differs from the replay"))
        elif bad_controls:
            damage.append(
                (len(rec), bad_controls[0], "the column's checksum differs (the replay does not show the row)")
            )
    damaged = None
    if damage:
        row, col, what = min(damage, key=lambda d: d[0])
        damaged = damage_text(row, col, what)
    elif checksum == "mismatch" and truncated is None:
        if rec.extra_bytes:
            damaged = f"damaged after row {len(rec)} (line {len(rec) + 2}): {rec.extra_bytes} bytes that are not a row"
        else:
            damaged = (
                "damaged: the rows do not match the recorded checksum, but no row differs "
                "(is the header's checksum damaged?)"
            )
    if seq is not None and damaged is None:  # cannot happen: a sequence problem with a checksum mismatch is damage
        raise RecordingError(f"{where}row {seq[0]}: {seq[2]}")
    if write_error is not None:
        notes.append(f"the recording stops at row {recorded_rows}: {write_error}")
    identical = n_bad == 0 and truncated is None and damaged is None and seq is None
    return ReplayResult(
        identical,
        len(rec),
        n_bad,
        first_bad,
        max_diff,
        out,
        complete,
        truncated,
        damaged,
        checksum,
        write_error,
        tuple(notes),
    )
