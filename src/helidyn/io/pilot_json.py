"""JSON control protocol (version 1): cockpit control positions over UDP.

For programs that are not FlightGear, such as a joystick bridge, a test rig or a
scripted pilot. Each UDP datagram carries one UTF-8 JSON object::

    {"lon": 0.5, "col": 4.2, "lat": -0.1, "ped": 0.0}
    {"lon": 0.5, "col": 4.2, "lat": -0.1, "ped": 0.0, "throttle": 1}

* ``lon`` longitudinal cyclic, ``col`` collective, ``lat`` lateral cyclic and ``ped``
  pedals are cockpit control displacements in **inches**, with the sign conventions of the
  model (aft stick, collective up, right stick and right pedal positive). All four are
  required in every packet, so each packet is a complete, stateless command.
* ``throttle`` is optional: the engine throttle, 0 = off or idle, 1 = flight. Values are
  clamped to [0, 1].
* Values must be JSON numbers that are finite after parsing (``NaN``, ``Infinity`` and
  ``1e999`` are rejected). ``true``/``false``, strings and ``null`` are rejected. Unknown
  keys and duplicate keys are rejected, and so is any datagram over
  :data:`MAX_JSON_BYTES` bytes.
* A control value outside the caller's :class:`TravelLimits` is clamped to the limit.
  The packet is accepted, and :attr:`PilotCommand.clamped` names the clamped controls.
* A rejected packet is ignored and counted, by kind (:data:`JSON_ERROR_KINDS`). It never
  raises an exception in the receiver.

:func:`encode_pilot_json` produces conforming packets; :class:`PilotJsonReceiver`
receives them without blocking.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from helidyn.io.flightgear.udp import _DrainingReceiver
from helidyn.model.layout import COCKPIT_CONTROLS

__all__ = [
    "DEFAULT_JSON_PORT",
    "MAX_JSON_BYTES",
    "JSON_ERROR_KINDS",
    "CONTROL_NAMES",
    "TravelLimits",
    "PilotCommand",
    "JsonDecodeResult",
    "decode_pilot_json",
    "encode_pilot_json",
    "PilotJsonReceiver",
]

DEFAULT_JSON_PORT = 5560
"""UDP port this module listens on for the JSON control protocol (own convention)."""

MAX_JSON_BYTES = 4096
"""Largest JSON control datagram accepted, bytes. A valid packet needs about 100.

The limit keeps a stray large datagram from costing parse time in the simulation loop."""


# ---------------------------------------------------------------------------------------
# JSON control protocol
# ---------------------------------------------------------------------------------------

CONTROL_NAMES = COCKPIT_CONTROLS
"""Cockpit controls in model order: longitudinal cyclic, collective, lateral cyclic, pedals."""

JSON_ERROR_KINDS = (
    "too_large",  # datagram longer than MAX_JSON_BYTES
    "bad_encoding",  # not UTF-8
    "bad_json",  # not parseable JSON (or nested too deeply)
    "duplicate_key",  # a key appears twice
    "not_object",  # top level is not a JSON object
    "unknown_key",  # a key other than lon, col, lat, ped, throttle
    "missing_key",  # one of lon, col, lat, ped is absent
    "non_numeric",  # a value is a string, bool, null, array or object
    "non_finite",  # NaN, Infinity or a number too large for a double
)
"""Kinds under which :class:`PilotJsonReceiver` counts rejected packets."""

_ALLOWED_JSON_KEYS = frozenset(CONTROL_NAMES) | {"throttle"}


@dataclass(frozen=True)
class TravelLimits:
    """Cockpit control travel, as (minimum, maximum) displacement in inches for each control.

    The caller supplies these (they are aircraft configuration data). Each pair must be
    finite with minimum < maximum.
    """

    lon: tuple[float, float]  #: longitudinal cyclic travel (aft positive), in
    col: tuple[float, float]  #: collective travel (up positive), in
    lat: tuple[float, float]  #: lateral cyclic travel (right positive), in
    ped: tuple[float, float]  #: pedal travel (right pedal forward positive), in

    def __post_init__(self) -> None:
        for name in CONTROL_NAMES:
            pair = getattr(self, name)
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"TravelLimits: {name} = {pair!r} must be a pair (min_in, max_in)") from exc
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"TravelLimits: {name} = {pair!r} must be finite with min < max (inches)")
            object.__setattr__(self, name, (lo, hi))

    @classmethod
    def from_mapping(cls, limits: Mapping[str, tuple[float, float]]) -> TravelLimits:
        """Build from ``{'lon': (lo, hi), 'col': ..., 'lat': ..., 'ped': ...}`` (inches)."""
        keys = set(limits)
        if keys != set(CONTROL_NAMES):
            raise ValueError(f"TravelLimits: keys must be exactly {list(CONTROL_NAMES)}, got {sorted(keys)}")
        return cls(**{k: tuple(limits[k]) for k in CONTROL_NAMES})


@dataclass(frozen=True)
class PilotCommand:
    """One decoded JSON control packet, with values clamped to the travel limits.

    Attributes
    ----------
    lon, col, lat, ped : float
        Longitudinal cyclic, collective, lateral cyclic and pedal displacement, in.
    throttle : float or None
        Engine throttle 0..1, or None when the packet did not carry one.
    clamped : tuple of str
        Names of the values that were outside their limits and have been clamped.
    """

    lon: float
    col: float
    lat: float
    ped: float
    throttle: float | None = None
    clamped: tuple[str, ...] = ()

    def as_array(self) -> np.ndarray:
        """Controls as a float array ``[lon, col, lat, ped]``, in."""
        return np.array([self.lon, self.col, self.lat, self.ped], dtype=float)


class JsonDecodeResult(NamedTuple):
    """Outcome of :func:`decode_pilot_json`: either ``command`` or ``error_kind``/``message``."""

    command: PilotCommand | None  #: the decoded command, None if rejected
    error_kind: str | None  #: one of :data:`JSON_ERROR_KINDS`, None if accepted
    message: str | None  #: human-readable reason, None if accepted


class _Reject(Exception):
    """Internal: raised from the JSON hooks to abort parsing with a kind."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def _no_constants(name: str) -> Any:
    raise _Reject("non_finite", f"JSON constant {name} is not allowed")


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Reject("duplicate_key", f"key {key!r} appears more than once")
        out[key] = value
    return out


def _number(key: str, value: Any) -> float:
    # bool is an int subclass in Python; "true" is not a displacement, so reject it.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Reject("non_numeric", f"{key!r} must be a number, got {json.dumps(value)[:40]}")
    try:
        number = float(value)
    except OverflowError:  # an integer literal beyond the double range
        raise _Reject("non_finite", f"{key!r} is too large") from None
    if not math.isfinite(number):
        raise _Reject("non_finite", f"{key!r} = {number!r} is not finite")
    return number


def decode_pilot_json(data: bytes | bytearray | memoryview | str, limits: TravelLimits) -> JsonDecodeResult:
    """Decode one datagram of the JSON control protocol (see the module docstring).

    Parameters
    ----------
    data : bytes or str
        The datagram payload.
    limits : TravelLimits
        Travel limits, in. Values outside are clamped.

    Returns
    -------
    JsonDecodeResult
        ``command`` set and ``error_kind`` None for an accepted packet; otherwise
        ``command`` is None and ``error_kind`` is one of :data:`JSON_ERROR_KINDS`.
        This function does not raise for any packet content.
    """
    try:
        if isinstance(data, str):
            text = data
            size = len(text.encode("utf-8", errors="surrogatepass"))
        else:
            raw = bytes(data)
            size = len(raw)
            if size > MAX_JSON_BYTES:
                raise _Reject("too_large", f"packet is {size} bytes, limit {MAX_JSON_BYTES}")
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _Reject("bad_encoding", f"packet is not UTF-8: {exc.reason}") from None
        if size > MAX_JSON_BYTES:
            raise _Reject("too_large", f"packet is {size} bytes, limit {MAX_JSON_BYTES}")
        try:
            obj = json.loads(text, parse_constant=_no_constants, object_pairs_hook=_no_duplicates)
        except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
            raise _Reject("bad_json", f"not valid JSON: {exc}") from None
        if not isinstance(obj, dict):
            raise _Reject("not_object", f"top level must be a JSON object, got {type(obj).__name__}")
        unknown = sorted(set(obj) - _ALLOWED_JSON_KEYS)
        if unknown:
            raise _Reject("unknown_key", f"unknown key(s) {unknown}; allowed {sorted(_ALLOWED_JSON_KEYS)}")
        missing = [k for k in CONTROL_NAMES if k not in obj]
        if missing:
            raise _Reject("missing_key", f"missing key(s) {missing}; all of {list(CONTROL_NAMES)} are required")
        values: dict[str, float] = {}
        clamped: list[str] = []
        for key in CONTROL_NAMES:
            lo, hi = getattr(limits, key)
            raw_value = _number(key, obj[key])
            value = min(max(raw_value, lo), hi)
            if value != raw_value:
                clamped.append(key)
            values[key] = value
        throttle = None
        if "throttle" in obj:
            raw_value = _number("throttle", obj["throttle"])
            throttle = min(max(raw_value, 0.0), 1.0)
            if throttle != raw_value:
                clamped.append("throttle")
        return JsonDecodeResult(PilotCommand(**values, throttle=throttle, clamped=tuple(clamped)), None, None)
    except _Reject as exc:
        return JsonDecodeResult(None, exc.kind, str(exc))


def encode_pilot_json(lon: float, col: float, lat: float, ped: float, throttle: float | None = None) -> bytes:
    """Build a JSON control packet (inches; optional throttle 0..1) as UTF-8 bytes.

    Raises
    ------
    ValueError
        If a value is not a finite number. A receiver would reject that packet, so
        the sender is told at once.
    """
    obj: dict[str, float] = {}
    for key, value in (("lon", lon), ("col", col), ("lat", lat), ("ped", ped), ("throttle", throttle)):
        if key == "throttle" and value is None:
            continue
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.floating, np.integer))
            or not math.isfinite(value)
        ):
            raise ValueError(f"encode_pilot_json: {key} = {value!r} must be a finite number")
        obj[key] = float(value)
    return json.dumps(obj, allow_nan=False).encode("utf-8")


class PilotJsonReceiver(_DrainingReceiver):
    """Receive JSON control packets over UDP without blocking (see the module docstring).

    Parameters
    ----------
    limits : TravelLimits or mapping
        Travel limits in inches. A mapping ``{'lon': (lo, hi), ...}`` is converted with
        :meth:`TravelLimits.from_mapping`. Invalid limits raise ValueError here, once.
    host : str
        Local address to bind (default loopback only).
    port : int
        Local UDP port (default 5560; 0 picks a free port, see :attr:`port`).
    max_per_poll : int
        Most datagrams read by one :meth:`poll`.

    :meth:`poll` returns the newest accepted :class:`PilotCommand` since the last call,
    or None. Rejected packets are counted in :attr:`n_malformed`, and by kind in
    :attr:`errors`. :attr:`n_clamped` counts accepted packets in which some value was
    clamped.
    """

    def __init__(
        self,
        limits: TravelLimits | Mapping[str, tuple[float, float]],
        host: str = "127.0.0.1",
        port: int = DEFAULT_JSON_PORT,
        max_per_poll: int = 1000,
    ) -> None:
        self.limits = limits if isinstance(limits, TravelLimits) else TravelLimits.from_mapping(limits)
        super().__init__(host, port, max_per_poll)
        self.n_clamped = 0

    def _decode(self, data: bytes) -> tuple[PilotCommand | None, str, str]:
        command, kind, message = decode_pilot_json(data, self.limits)
        if command is None:
            return None, kind or "", message or ""
        if command.clamped:
            self.n_clamped += 1
        return command, "", ""
