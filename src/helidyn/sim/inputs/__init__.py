"""Pilot-input library: composable time functions for one cockpit control.

An *input* is a function of time t (s) that returns a control **increment** in inches.
It is added to the trim position of one cockpit control. The classes are:

==================  ===================================================================
:class:`Step`       0 before ``start``, ``amplitude`` from ``start`` on
:class:`Pulse`      ``amplitude`` during ``width`` seconds
:class:`Doublet`    +``amplitude`` for ``width``, then -``amplitude`` for ``width``
:class:`MultiStep`  alternating steps of ``pattern`` x ``dt`` seconds (default 3-2-1-1)
:class:`Ramp`       linear from 0 to ``amplitude`` over ``duration``, then held
:class:`Sweep`      logarithmic chirp from ``f0`` to ``f1`` Hz over ``duration``, faded
:class:`CsvInput`   time/value columns of a CSV file, linearly interpolated
==================  ===================================================================

Inputs combine: ``a + b`` (and ``a - b``) gives a :class:`Sum`, and ``k * a`` gives a
:class:`Scaled` for a real number ``k``. :class:`ControlInputs` groups four inputs, one per
cockpit control, and evaluates them as one 4-vector.

Common conventions

* ``inp(t)`` takes a scalar time and returns a float, or takes an array of times and
  returns an array of the same shape. Times must be finite.
* Segment boundaries are half-open: a pulse from ``start`` lasting ``width`` is
  ``amplitude`` for ``start <= t < start + width``.
* ``start`` (s) is when the input begins to act. ``duration`` (s) is how long after
  ``start`` the input keeps changing; after ``end_time = start + duration`` the value is
  constant (0 for pulses, doublets, 3-2-1-1s and sweeps; ``amplitude`` for steps and
  ramps). A step therefore has duration 0.
* ``amplitude`` is the peak increment in inches and may be negative. Give
  ``percent_of=travel_in`` to state the amplitude in percent of a control's full travel
  instead. For example, ``Doublet(1.0, 10, 0.5, percent_of=12.0)`` is a 1.2 in doublet.
* Invalid parameters raise one :class:`ValueError` naming the class, the parameter,
  the value and what is allowed.

Example::

    from helidyn.sim.inputs import ControlInputs, Doublet, MultiStep, Sweep

    inputs = ControlInputs(
        lon=Doublet(start=1.0, amplitude=0.5, width=1.0),
        ped=MultiStep(start=2.0, amplitude=-0.3, dt=0.4),
    )
    delta = inputs(t)          # array([d_lon, d_col, d_lat, d_ped]) in inches
"""

from __future__ import annotations

import csv
import math
import numbers
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from helidyn.model.layout import COCKPIT_CONTROLS

__all__ = [
    "Input",
    "Step",
    "Pulse",
    "Doublet",
    "MultiStep",
    "Ramp",
    "Sweep",
    "Sum",
    "Scaled",
    "CsvInput",
    "ControlInputs",
    "CONTROL_NAMES",
    "engine_failure",
]

CONTROL_NAMES = COCKPIT_CONTROLS
"""Cockpit controls in model order: longitudinal cyclic, collective, lateral cyclic, pedals."""


# ---------------------------------------------------------------------------------------
# Parameter checking
# ---------------------------------------------------------------------------------------


def _number(
    owner: str,
    name: str,
    value: Any,
    unit: str,
    *,
    rule: str = "any",
) -> float:
    """Return ``value`` as float or raise one ValueError that says what is allowed.

    ``rule`` is one of ``"any"`` (finite), ``">0"`` (finite, positive) or ``">=0"``.
    """
    allowed = {"any": "a finite number", ">0": "a finite number > 0", ">=0": "a finite number >= 0"}[rule]
    # bool is a numbers.Real in Python, but True seconds is certainly a mistake.
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{owner}: {name} = {value!r} is invalid; {name} must be {allowed} ({unit})")
    x = float(value)
    ok = math.isfinite(x) and (rule == "any" or (x > 0 if rule == ">0" else x >= 0))
    if not ok:
        raise ValueError(f"{owner}: {name} = {value!r} is invalid; {name} must be {allowed} ({unit})")
    return x


def _amplitude(owner: str, amplitude: Any, percent_of: Any) -> float:
    """Amplitude in inches, converting from percent of travel when ``percent_of`` is given."""
    a = _number(owner, "amplitude", amplitude, "in, or % of travel with percent_of")
    if percent_of is None:
        return a
    travel = _number(owner, "percent_of", percent_of, "full control travel, in", rule=">0")
    return a / 100.0 * travel


def _times(t: Any) -> np.ndarray:
    arr = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError("input evaluation: time t must be finite (s)")
    return arr


# ---------------------------------------------------------------------------------------
# Base class and composition
# ---------------------------------------------------------------------------------------


class Input:
    """Base class: a control increment (in) as a function of time (s).

    Subclasses set ``self.start`` (s) and ``self.amplitude`` (in), provide ``duration``,
    and implement ``_evaluate(t)`` for a float ndarray of times.
    """

    start: float
    amplitude: float

    @property
    def duration(self) -> float:
        """Time after :attr:`start` during which the input changes, s."""
        raise NotImplementedError

    @property
    def end_time(self) -> float:
        """Time after which the value is constant, s (``start + duration``)."""
        return self.start + self.duration

    def __call__(self, t):
        """Evaluate at time ``t`` (s): a float for a scalar, an array for an array."""
        arr = _times(t)
        out = self._evaluate(arr)
        return float(out) if arr.ndim == 0 else out

    def _evaluate(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    # Composition. Only Inputs and real numbers take part, so a mistake such as
    # Step(...) + "x" fails loudly instead of producing something odd.
    def __add__(self, other: Any) -> Input:
        if isinstance(other, Input):
            return Sum(self, other)
        return NotImplemented

    def __radd__(self, other: Any) -> Input:
        # Built-in sum() starts from 0; 0 + input is the input itself.
        if isinstance(other, numbers.Real) and not isinstance(other, bool) and other == 0:
            return self
        return NotImplemented

    def __sub__(self, other: Any) -> Input:
        if isinstance(other, Input):
            return Sum(self, Scaled(other, -1.0))
        return NotImplemented

    def __mul__(self, factor: Any) -> Input:
        if isinstance(factor, numbers.Real) and not isinstance(factor, bool):
            return Scaled(self, factor)
        return NotImplemented

    __rmul__ = __mul__

    def __neg__(self) -> Input:
        return Scaled(self, -1.0)

    def to_csv(self, path: str | os.PathLike, times: Sequence[float] | np.ndarray) -> None:
        """Sample the input at ``times`` (s) and write a CSV file readable by :class:`CsvInput`.

        The file has a header ``time_s,value_in`` and one row per time, written with
        17 significant digits, so reading it back reproduces the samples exactly.
        ``times`` must be finite and strictly increasing.
        """
        t = np.asarray(times, dtype=float)
        if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(
                f"to_csv: times must be a non-empty 1-D array of finite, strictly increasing values (s), "
                f"got shape {t.shape}"
            )
        values = self(t)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(["time_s", "value_in"])
            for ti, vi in zip(t, values, strict=False):
                writer.writerow([repr(float(ti)), repr(float(vi))])


class Step(Input):
    """Step of height ``amplitude`` (in) at time ``start`` (s), held afterwards.

    Parameters
    ----------
    start : float
        Step time, s.
    amplitude : float
        Step height, in (or % of ``percent_of``).
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(self, start: float, amplitude: float, *, percent_of: float | None = None) -> None:
        self.start = _number("Step", "start", start, "s")
        self.amplitude = _amplitude("Step", amplitude, percent_of)

    @property
    def duration(self) -> float:
        """0 s: the value is constant after the step."""
        return 0.0

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        return np.where(t >= self.start, self.amplitude, 0.0)

    def __repr__(self) -> str:
        return f"Step(start={self.start!r}, amplitude={self.amplitude!r})"


class Pulse(Input):
    """Rectangular pulse: ``amplitude`` (in) for ``start <= t < start + width``, else 0.

    Parameters
    ----------
    start : float
        Pulse start, s.
    amplitude : float
        Pulse height, in (or % of ``percent_of``).
    width : float
        Pulse length, s, > 0.
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(self, start: float, amplitude: float, width: float, *, percent_of: float | None = None) -> None:
        self.start = _number("Pulse", "start", start, "s")
        self.amplitude = _amplitude("Pulse", amplitude, percent_of)
        self.width = _number("Pulse", "width", width, "s", rule=">0")

    @property
    def duration(self) -> float:
        """Pulse width, s."""
        return self.width

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        on = (t >= self.start) & (t < self.start + self.width)
        return np.where(on, self.amplitude, 0.0)

    def __repr__(self) -> str:
        return f"Pulse(start={self.start!r}, amplitude={self.amplitude!r}, width={self.width!r})"


class MultiStep(Input):
    """Alternating multi-step input, by default the 3-2-1-1.

    The input is a sequence of steps of ``pattern[k] * dt`` seconds each. Their signs
    alternate +, -, +, ..., so the default ``(3, 2, 1, 1)`` gives +A for 3 dt, -A for
    2 dt, +A for dt and -A for dt. A negative ``amplitude`` flips every sign.

    Parameters
    ----------
    start : float
        Start of the first step, s.
    amplitude : float
        Step height, in (or % of ``percent_of``).
    dt : float
        Unit step length, s, > 0. Choose it so the mode of interest falls in the
        upper-middle of the input spectrum (for a 3-2-1-1, near 1/(3 dt) .. 1/dt Hz).
    pattern : sequence of float
        Step lengths in units of ``dt``. Each must be > 0, and at least one is needed.
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(
        self,
        start: float,
        amplitude: float,
        dt: float,
        pattern: Sequence[float] = (3, 2, 1, 1),
        *,
        percent_of: float | None = None,
    ) -> None:
        owner = type(self).__name__
        self.start = _number(owner, "start", start, "s")
        self.amplitude = _amplitude(owner, amplitude, percent_of)
        self.dt = _number(owner, "dt", dt, "s", rule=">0")
        try:
            items = list(pattern)
        except TypeError:
            raise ValueError(
                f"{owner}: pattern = {pattern!r} is invalid; pattern must be a sequence of numbers > 0 (units of dt)"
            ) from None
        if not items:
            raise ValueError(f"{owner}: pattern = {pattern!r} is invalid; pattern needs at least one step")
        self.pattern = tuple(_number(owner, f"pattern[{k}]", p, "units of dt", rule=">0") for k, p in enumerate(items))
        # Boundaries relative to start: 0, p0*dt, (p0+p1)*dt, ...
        self._edges = np.concatenate(([0.0], np.cumsum(self.pattern) * self.dt))
        self._signs = np.array([1.0 if k % 2 == 0 else -1.0 for k in range(len(self.pattern))])

    @property
    def duration(self) -> float:
        """Total length ``sum(pattern) * dt``, s."""
        return float(self._edges[-1])

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        tau = t - self.start
        k = np.searchsorted(self._edges, tau, side="right") - 1  # segment index, -1 before start
        inside = (k >= 0) & (k < len(self.pattern))
        sign = self._signs[np.clip(k, 0, len(self.pattern) - 1)]
        return np.where(inside, self.amplitude * sign, 0.0)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(start={self.start!r}, amplitude={self.amplitude!r}, "
            f"dt={self.dt!r}, pattern={self.pattern!r})"
        )


class Doublet(MultiStep):
    """Doublet: +``amplitude`` for ``width`` s, then -``amplitude`` for ``width`` s.

    Parameters
    ----------
    start : float
        Start, s.
    amplitude : float
        Half the peak-to-peak value, in (or % of ``percent_of``).
    width : float
        Length of each half, s, > 0. The period is ``2 * width``.
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(self, start: float, amplitude: float, width: float, *, percent_of: float | None = None) -> None:
        # Check width here, so an error names the parameter the caller actually gave.
        width = _number("Doublet", "width", width, "s", rule=">0")
        super().__init__(start, amplitude, width, (1, 1), percent_of=percent_of)
        self.width = self.dt

    def __repr__(self) -> str:
        return f"Doublet(start={self.start!r}, amplitude={self.amplitude!r}, width={self.width!r})"


class Ramp(Input):
    """Ramp from 0 at ``start`` to ``amplitude`` at ``start + duration``, then held.

    Parameters
    ----------
    start : float
        Ramp start, s.
    amplitude : float
        Final value, in (or % of ``percent_of``).
    duration : float
        Ramp time, s, > 0. The slope is ``amplitude / duration`` in/s.
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(self, start: float, amplitude: float, duration: float, *, percent_of: float | None = None) -> None:
        self.start = _number("Ramp", "start", start, "s")
        self.amplitude = _amplitude("Ramp", amplitude, percent_of)
        self._duration = _number("Ramp", "duration", duration, "s", rule=">0")

    @property
    def duration(self) -> float:
        """Ramp time, s."""
        return self._duration

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * np.clip((t - self.start) / self._duration, 0.0, 1.0)

    def __repr__(self) -> str:
        return f"Ramp(start={self.start!r}, amplitude={self.amplitude!r}, duration={self._duration!r})"


class Sweep(Input):
    """Logarithmic frequency sweep (exponential chirp) with raised-cosine fades.

    For ``0 <= tau = t - start <= T`` the value is ``A * w(tau) * sin(phi(tau))``, and 0
    outside. The instantaneous frequency rises exponentially:

        f(tau) = f0 * (f1/f0)**(tau/T)                       (Hz)
        phi(tau) = 2 pi f0 T / ln(f1/f0) * ((f1/f0)**(tau/T) - 1)   (rad)

    so that ``dphi/dtau = 2 pi f(tau)``. The sweep therefore spends equal time per octave,
    which is the usual choice for frequency-response identification. The envelope
    ``w`` rises as ``(1 - cos(pi tau / fade)) / 2`` over the first ``fade`` seconds and
    falls the same way over the last ``fade`` seconds. This avoids the trim offset and
    the jump at the end that an abrupt start or stop of a sinusoid would cause.

    Parameters
    ----------
    start : float
        Sweep start, s.
    amplitude : float
        Peak of the envelope, in (or % of ``percent_of``).
    f0, f1 : float
        Start and end frequency, Hz. They need ``0 < f0 < f1``. The integration step
        must resolve ``f1``; use at least about 20 steps per period.
    duration : float
        Sweep length T, s, > 0.
    fade : float
        Fade-in and fade-out time each, s, with ``0 <= fade <= duration / 2``.
    percent_of : float, optional
        Full control travel, in; makes ``amplitude`` a percentage of it.
    """

    def __init__(
        self,
        start: float,
        amplitude: float,
        f0: float,
        f1: float,
        duration: float,
        fade: float = 0.0,
        *,
        percent_of: float | None = None,
    ) -> None:
        self.start = _number("Sweep", "start", start, "s")
        self.amplitude = _amplitude("Sweep", amplitude, percent_of)
        self.f0 = _number("Sweep", "f0", f0, "Hz", rule=">0")
        self.f1 = _number("Sweep", "f1", f1, "Hz", rule=">0")
        if not self.f1 > self.f0:
            raise ValueError(f"Sweep: f1 = {f1!r} is invalid; f1 must be greater than f0 = {f0!r} (Hz)")
        self._duration = _number("Sweep", "duration", duration, "s", rule=">0")
        self.fade = _number("Sweep", "fade", fade, "s", rule=">=0")
        if self.fade > self._duration / 2.0:
            raise ValueError(
                f"Sweep: fade = {fade!r} is invalid; fade must be <= duration/2 = {self._duration / 2.0!r} (s)"
            )
        self._rate = math.log(self.f1 / self.f0) / self._duration  # d ln f / d tau, 1/s

    @property
    def duration(self) -> float:
        """Sweep length T, s."""
        return self._duration

    def instantaneous_frequency(self, t):
        """Instantaneous frequency ``f0 * (f1/f0)**((t-start)/T)``, Hz. NaN outside the sweep."""
        tau = _times(t) - self.start
        f = np.where((tau >= 0) & (tau <= self._duration), self.f0 * np.exp(self._rate * tau), np.nan)
        return float(f) if np.ndim(f) == 0 else f

    def phase(self, t):
        """Phase ``phi(t - start)`` of the carrier, rad (unbounded; 0 at the start)."""
        tau = np.clip(_times(t) - self.start, 0.0, self._duration)
        phi = 2.0 * math.pi * self.f0 / self._rate * np.expm1(self._rate * tau)
        return float(phi) if np.ndim(phi) == 0 else phi

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        tau = t - self.start
        inside = (tau >= 0.0) & (tau <= self._duration)
        tau_c = np.clip(tau, 0.0, self._duration)
        # expm1 keeps the phase accurate near tau = 0, where k**(tau/T) - 1 is tiny.
        phi = 2.0 * math.pi * self.f0 / self._rate * np.expm1(self._rate * tau_c)
        envelope = np.ones_like(tau_c)
        if self.fade > 0.0:
            rise = np.clip(tau_c / self.fade, 0.0, 1.0)
            fall = np.clip((self._duration - tau_c) / self.fade, 0.0, 1.0)
            envelope = 0.5 * (1.0 - np.cos(np.pi * rise)) * 0.5 * (1.0 - np.cos(np.pi * fall))
        return np.where(inside, self.amplitude * envelope * np.sin(phi), 0.0)

    def __repr__(self) -> str:
        return (
            f"Sweep(start={self.start!r}, amplitude={self.amplitude!r}, f0={self.f0!r}, "
            f"f1={self.f1!r}, duration={self._duration!r}, fade={self.fade!r})"
        )


class Sum(Input):
    """Sum of inputs, usually built with ``a + b``.

    ``start`` is the earliest start and ``end_time`` the latest end. ``amplitude`` is the
    sum of the terms' absolute amplitudes, an upper bound on ``|value|`` (in).
    Nested sums are flattened.
    """

    def __init__(self, *terms: Input) -> None:
        if not terms:
            raise ValueError("Sum: terms = () is invalid; Sum needs at least one Input")
        flat: list[Input] = []
        for term in terms:
            if not isinstance(term, Input):
                raise ValueError(f"Sum: term {term!r} is invalid; every term must be an Input")
            flat.extend(term.terms if isinstance(term, Sum) else (term,))
        self.terms = tuple(flat)
        self.start = min(term.start for term in self.terms)
        self.amplitude = float(sum(abs(term.amplitude) for term in self.terms))

    @property
    def end_time(self) -> float:
        """Latest end time of the terms, s."""
        return max(term.end_time for term in self.terms)

    @property
    def duration(self) -> float:
        """``end_time - start``, s."""
        return self.end_time - self.start

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        total = np.zeros(t.shape)
        for term in self.terms:
            total = total + term._evaluate(t)
        return total

    def __repr__(self) -> str:
        return " + ".join(repr(term) for term in self.terms)


class Scaled(Input):
    """An input multiplied by a constant factor, usually built with ``k * a``.

    ``amplitude`` is ``factor * inner.amplitude`` (in). Timing is the inner input's.
    """

    def __init__(self, inner: Input, factor: float) -> None:
        if not isinstance(inner, Input):
            raise ValueError(f"Scaled: inner = {inner!r} is invalid; inner must be an Input")
        factor = _number("Scaled", "factor", factor, "dimensionless")
        if isinstance(inner, Scaled):  # collapse k1 * (k2 * a) to (k1 k2) * a
            factor *= inner.factor
            inner = inner.inner
        self.inner = inner
        self.factor = factor
        self.start = inner.start
        self.amplitude = factor * inner.amplitude

    @property
    def duration(self) -> float:
        """Duration of the inner input, s."""
        return self.inner.duration

    @property
    def end_time(self) -> float:
        """End time of the inner input, s."""
        return self.inner.end_time

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        return self.factor * self.inner._evaluate(t)

    def __repr__(self) -> str:
        return f"{self.factor!r} * ({self.inner!r})"


# ---------------------------------------------------------------------------------------
# Inputs from a CSV file
# ---------------------------------------------------------------------------------------


class CsvInput(Input):
    """Input read from a CSV file: a time column (s) and a value column (in), interpolated linearly.

    File format: comma-separated by default; blank lines and lines starting with ``#``
    are skipped. An optional header row of column names is recognised when none of
    its fields is a number. There must be at least one data row, the selected fields
    must be finite numbers, and the times must be strictly increasing. Before the first
    time and after the last the end values are **held**, not zeroed. A file that should
    act as an increment therefore starts and ends with the values it should rest at.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file.
    time_column, value_column : int or str
        Column index (0-based) or header name. The defaults are 0 and 1.
    start : float or None
        None uses the file's times as absolute simulation times. A number shifts the
        file so its first row falls at ``start`` (s).
    scale : float
        Factor applied to the file values, for example 2.54**-1 when the file is in
        cm. The default is 1.
    percent_of : float, optional
        Full control travel, in. When given, file values (after ``scale``) are
        percentages of it.
    delimiter : str
        Field separator, one character.

    Attributes
    ----------
    times : ndarray
        File times, s, shifted when ``start`` is given.
    values : ndarray
        Values, in.
    amplitude : float
        Largest ``|value|``, in.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        time_column: int | str = 0,
        value_column: int | str = 1,
        *,
        start: float | None = None,
        scale: float = 1.0,
        percent_of: float | None = None,
        delimiter: str = ",",
    ) -> None:
        self.path = os.fspath(path)
        scale = _number("CsvInput", "scale", scale, "dimensionless")
        if percent_of is not None:
            scale *= _number("CsvInput", "percent_of", percent_of, "full control travel, in", rule=">0") / 100.0
        if not isinstance(delimiter, str) or len(delimiter) != 1:
            raise ValueError(f"CsvInput: delimiter = {delimiter!r} is invalid; delimiter must be one character")
        t, v = _read_csv_columns(self.path, time_column, value_column, delimiter)
        shift = 0.0 if start is None else _number("CsvInput", "start", start, "s") - t[0]
        self.times = t + shift
        self.values = v * scale
        self.start = float(self.times[0])
        self.amplitude = float(np.max(np.abs(self.values)))

    @property
    def duration(self) -> float:
        """Time span of the file, last time minus first time, s."""
        return float(self.times[-1] - self.times[0])

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        # np.interp holds the end values outside the table.
        return np.interp(t, self.times, self.values)

    def __repr__(self) -> str:
        return f"CsvInput({self.path!r}, rows={self.times.size}, start={self.start!r})"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_csv_columns(
    path: str, time_column: int | str, value_column: int | str, delimiter: str
) -> tuple[np.ndarray, np.ndarray]:
    """Read two numeric columns; every failure becomes one ValueError naming the file."""
    where = f"CsvInput: file {path!r}"
    try:
        # utf-8-sig strips the byte-order mark that spreadsheet programs write.
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = [
                (n, [field.strip() for field in row])
                for n, row in enumerate(csv.reader(fh, delimiter=delimiter), start=1)
            ]
    except FileNotFoundError:
        raise ValueError(f"{where} does not exist; give the path of an existing CSV file") from None
    except IsADirectoryError:
        raise ValueError(f"{where} is a directory; give the path of a CSV file") from None
    except (OSError, ValueError, csv.Error) as exc:  # ValueError: undecodable text, a NUL in the path
        raise ValueError(f"{where} cannot be read as UTF-8 CSV text: {exc}") from None

    rows = [(n, row) for n, row in rows if any(row) and not row[0].startswith("#")]
    if not rows:
        raise ValueError(f"{where} is empty; it needs at least one data row 'time, value'")

    header: list[str] | None = None
    if not any(_is_number(field) for field in rows[0][1]):
        header = rows[0][1]
        rows = rows[1:]
        if not rows:
            raise ValueError(f"{where} has a header but no data rows; it needs at least one row 'time, value'")

    def column_index(column: int | str, role: str) -> int:
        if isinstance(column, str):
            if header is None:
                raise ValueError(f"{where}: {role} = {column!r} is a name, but the file has no header row")
            if column not in header:
                raise ValueError(f"{where}: {role} = {column!r} is not a column; the header has {header}")
            return header.index(column)
        if isinstance(column, bool) or not isinstance(column, numbers.Integral) or column < 0:
            raise ValueError(f"{where}: {role} = {column!r} is invalid; it must be an index >= 0 or a header name")
        return int(column)

    it = column_index(time_column, "time_column")
    iv = column_index(value_column, "value_column")
    if it == iv:
        raise ValueError(f"{where}: time_column and value_column are the same column ({it})")

    times = np.empty(len(rows))
    values = np.empty(len(rows))
    for k, (line, row) in enumerate(rows):
        for index, role, out in ((it, "time", times), (iv, "value", values)):
            if index >= len(row):
                raise ValueError(
                    f"{where}, line {line}: has {len(row)} column(s); the {role} column {index} is missing"
                )
            text = row[index]
            try:
                x = float(text)
            except ValueError:
                raise ValueError(
                    f"{where}, line {line}: {role} {text!r} is not a number; {role}s must be finite numbers"
                ) from None
            if not math.isfinite(x):
                raise ValueError(f"{where}, line {line}: {role} {text!r} is not finite; {role}s must be finite numbers")
            out[k] = x

    steps = np.diff(times)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise ValueError(
            f"{where}, line {rows[k + 1][0]}: time {float(times[k + 1])!r} s does not increase past "
            f"{float(times[k])!r} s (line {rows[k][0]}); times must be strictly increasing"
        )
    return times, values


# ---------------------------------------------------------------------------------------
# Four-control container
# ---------------------------------------------------------------------------------------


class ControlInputs:
    """Inputs for the four cockpit controls and the engine throttle, evaluated together.

    Parameters
    ----------
    lon, col, lat, ped : Input or None
        Increments for the longitudinal cyclic, collective, lateral cyclic and pedals,
        in. None means no input (zero).
    throttle : Input or None
        Increment of the engine's throttle switch (TM-84281 App. G: 1 in flight, 0 off), added to
        the trim's 1 and held within 0 to 1 by the run: ``Step(5.0, -1.0)`` (or
        :func:`engine_failure`) shuts the engine down at t = 5 s.

    Calling ``inputs(t)`` returns ``array([lon, col, lat, ped])`` in inches: shape (4,)
    for a scalar ``t``, or ``(4,) + t.shape`` for an array of times; :meth:`throttle_increment`
    gives the throttle's.
    """

    def __init__(
        self,
        lon: Input | None = None,
        col: Input | None = None,
        lat: Input | None = None,
        ped: Input | None = None,
        throttle: Input | None = None,
    ) -> None:
        self._inputs: dict[str, Input | None] = {}
        for name, inp in zip((*CONTROL_NAMES, "throttle"), (lon, col, lat, ped, throttle), strict=True):
            if inp is not None and not isinstance(inp, Input):
                raise ValueError(f"ControlInputs: {name} = {inp!r} is invalid; it must be an Input or None")
            self._inputs[name] = inp

    def __getitem__(self, name: str) -> Input | None:
        """The input of control ``name`` ('lon', 'col', 'lat', 'ped' or 'throttle'), or None."""
        if name not in self._inputs:
            raise KeyError(f"unknown control {name!r}; controls are {[*CONTROL_NAMES, 'throttle']}")
        return self._inputs[name]

    @property
    def throttle(self) -> Input | None:
        """Throttle switch input (a fraction of the switch's 0 to 1)."""
        return self._inputs["throttle"]

    def throttle_increment(self, t) -> np.ndarray:
        """The throttle switch increment at time(s) ``t`` (zeros without a throttle input)."""
        arr = _times(t)
        inp = self._inputs["throttle"]
        return np.zeros(arr.shape) if inp is None else np.asarray(inp._evaluate(arr), dtype=float)

    @property
    def lon(self) -> Input | None:
        """Longitudinal cyclic input."""
        return self._inputs["lon"]

    @property
    def col(self) -> Input | None:
        """Collective input."""
        return self._inputs["col"]

    @property
    def lat(self) -> Input | None:
        """Lateral cyclic input."""
        return self._inputs["lat"]

    @property
    def ped(self) -> Input | None:
        """Pedal input."""
        return self._inputs["ped"]

    @property
    def end_time(self) -> float:
        """Latest end time of the defined inputs, s (0 when none is defined)."""
        ends = [inp.end_time for inp in self._inputs.values() if inp is not None]
        return max(ends) if ends else 0.0

    def __call__(self, t) -> np.ndarray:
        """Control increments at time ``t`` (s), in inches, in the order lon, col, lat, ped."""
        arr = _times(t)
        out = np.zeros((4,) + arr.shape)
        for k, name in enumerate(CONTROL_NAMES):
            inp = self._inputs[name]
            if inp is not None:
                out[k] = inp._evaluate(arr)
        return out

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self._inputs.items() if v is not None)
        return f"ControlInputs({inner})"


def engine_failure(t: float) -> Input:
    """The throttle input of an engine failure at time ``t`` (s): the switch from 1 to 0, so the
    delivered power decays with the throttle's time constant (TM-84281 App. G).  For
    ``ControlInputs(throttle=engine_failure(5.0))``."""
    return Step(start=t, amplitude=-1.0)
