"""Pilot sources fed over UDP: FlightGear's native controls and the JSON control protocol.

:class:`FlightGearPilot` maps FlightGear's ``--native-ctrls`` packets
(:class:`helidyn.io.flightgear.udp.ControlsReceiver`) onto the controls; :class:`JsonPilot`
takes the JSON control protocol (:class:`helidyn.io.pilot_json.PilotJsonReceiver`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from helidyn.io.flightgear.net_ctrls import FGControls
from helidyn.io.flightgear.udp import DEFAULT_CTRLS_PORT, ControlsReceiver
from helidyn.io.pilot_json import DEFAULT_JSON_PORT, PilotJsonReceiver, TravelLimits
from helidyn.realtime.pilots.base import _IDX, PilotSource

__all__ = ["FlightGearPilot", "JsonPilot"]


# ---------------------------------------------------------------------------------------
# Travel in the terms of the network protocols
# ---------------------------------------------------------------------------------------


def _travel_limits(travel: np.ndarray) -> TravelLimits:
    return TravelLimits(
        lon=tuple(travel[_IDX["lon"]]),
        col=tuple(travel[_IDX["col"]]),
        lat=tuple(travel[_IDX["lat"]]),
        ped=tuple(travel[_IDX["ped"]]),
    )


_FG_REASONS = {"size": "wrong_size", "version": "wrong_version", "value": "non_finite"}
"""The receiver's kinds of rejected FGNetCtrls packets, in the words of the loop's statistics."""


def _by_reason(errors, names: dict[str, str], own: int, own_reason: str) -> dict[str, int]:
    out: dict[str, int] = {}
    for kind, n in errors.items():
        if n:
            key = names.get(kind, kind or "malformed")
            out[key] = out.get(key, 0) + n
    if own:
        out[own_reason] = out.get(own_reason, 0) + own
    return out


def _from_normalised(n: float, lo: float, hi: float) -> float:
    """Map -1..1 linearly onto lo..hi (a symmetric travel gives n times the half travel)."""
    return lo + 0.5 * (n + 1.0) * (hi - lo)


# ---------------------------------------------------------------------------------------
# Network
# ---------------------------------------------------------------------------------------


class FlightGearPilot(PilotSource):
    """Controls from FlightGear's ``--native-ctrls`` packets (FGNetCtrls v27).

    Mapping (FlightGear values are normalised; travel from the aircraft)::

        aileron     -1..1  ->  lat   full left .. full right
        elevator    -1..1  ->  lon   with the sign flipped: FlightGear's
                                     /controls/flight/elevator is positive for
                                     stick *forward* (nose down), helidyn's lon is
                                     positive aft, so lon = -elevator
        rudder      -1..1  ->  ped   left .. right pedal
        throttle[0]  0..1  ->  col   full down .. full up (FGNetCtrls has no
                                     collective field; FlightGear helicopters
                                     commonly put the collective on throttle[0])

    The sign of the elevator follows John Denker's note on flightgear-devel (2007,
    "flipper" properties): FlightGear's internal elevator property has the opposite of
    the nose-up-positive convention.  With ``use_trim`` (default) the FlightGear trims
    are added first (``aileron + aileron_trim`` and so on), since FlightGear keeps them
    in separate properties.  The engine throttle (``u[4]``) is not in the packet and
    stays at its initial value.  Values beyond their range are clamped and counted in
    :attr:`n_clamped`; packets with a wrong size, version or non-finite controls are
    rejected by the receiver and counted in :attr:`n_malformed`.  Until the first valid
    packet the initial controls are returned.

    Parameters
    ----------
    receiver : ControlsReceiver, optional
        Default: a new one bound to ``host:port`` (closed by :meth:`close`).
    """

    def __init__(
        self,
        aircraft: Any = None,
        *,
        initial=None,
        receiver: ControlsReceiver | None = None,
        host: str = "127.0.0.1",
        port: int = DEFAULT_CTRLS_PORT,
        use_trim: bool = True,
    ) -> None:
        super().__init__(aircraft, initial)
        self._owns = receiver is None
        self.receiver = receiver if receiver is not None else ControlsReceiver(host=host, port=port)
        self.use_trim = bool(use_trim)
        self.last_packet: FGControls | None = None

    @property
    def n_malformed(self) -> int:
        """Packets rejected by the receiver plus packets this mapping could not use."""
        return self.receiver.n_malformed + self._n_malformed

    @property
    def rejected(self) -> dict[str, int]:
        """Rejected packets by reason: ``wrong_size``, ``wrong_version``, ``non_finite``
        (a control, or a control plus its trim, that is NaN or infinite)."""
        return _by_reason(self.receiver.errors, _FG_REASONS, self._n_malformed, "non_finite")

    def _norm(self, value: float, lo: float, hi: float) -> float:
        v = min(max(value, lo), hi)
        if v != value:
            self._n_clamped += 1
        return v

    def apply(self, c: FGControls) -> None:
        """Map one decoded packet onto the controls (see the class docstring)."""
        trim = self.use_trim
        ail = c.aileron + (c.aileron_trim if trim else 0.0)
        ele = c.elevator + (c.elevator_trim if trim else 0.0)
        rud = c.rudder + (c.rudder_trim if trim else 0.0)
        values = {
            "lat": _from_normalised(self._norm(ail, -1.0, 1.0), *self.travel[_IDX["lat"]]),
            "lon": _from_normalised(-self._norm(ele, -1.0, 1.0), *self.travel[_IDX["lon"]]),
            "ped": _from_normalised(self._norm(rud, -1.0, 1.0), *self.travel[_IDX["ped"]]),
        }
        lo, hi = self.travel[_IDX["col"]]
        values["col"] = lo + self._norm(c.throttle[0], 0.0, 1.0) * (hi - lo)
        if not all(math.isfinite(v) for v in values.values()):  # e.g. finite aileron + huge trim
            self._n_malformed += 1
            return
        for k, v in values.items():
            self._u[_IDX[k]] = v
        self.last_packet = c

    def update(self, t: float | None = None) -> None:
        c = self.receiver.poll()
        if c is not None:
            self.apply(c)

    @property
    def port(self) -> int:
        return self.receiver.port

    def close(self) -> None:
        if self._owns:
            self.receiver.close()


class JsonPilot(PilotSource):
    """Controls from the JSON control protocol of :mod:`helidyn.io.pilot_json`.

    Each accepted packet sets lon, col, lat, ped (inches, clamped to the travel by
    the receiver and counted in :attr:`n_clamped`) and, when present, the throttle.
    Rejected packets are counted in :attr:`n_malformed` (by kind in
    ``receiver.errors``).  Until the first valid packet the initial controls hold.

    Parameters
    ----------
    receiver : PilotJsonReceiver, optional
        Default: a new one bound to ``host:port`` with this aircraft's travel.
    """

    def __init__(
        self,
        aircraft: Any = None,
        *,
        initial=None,
        receiver: PilotJsonReceiver | None = None,
        host: str = "127.0.0.1",
        port: int = DEFAULT_JSON_PORT,
    ) -> None:
        super().__init__(aircraft, initial)
        self._owns = receiver is None
        self.receiver = (
            receiver if receiver is not None else PilotJsonReceiver(_travel_limits(self.travel), host=host, port=port)
        )

    @property
    def n_malformed(self) -> int:
        """Packets rejected by the receiver (by kind in ``receiver.errors``)."""
        return self.receiver.n_malformed + self._n_malformed

    @property
    def rejected(self) -> dict[str, int]:
        """Rejected packets by reason: the kinds of :data:`helidyn.io.pilot_json.JSON_ERROR_KINDS`
        (``bad_json``, ``missing_key``, ``non_finite``, ...)."""
        return _by_reason(self.receiver.errors, {}, self._n_malformed, "non_finite")

    @property
    def n_clamped(self) -> int:
        """Accepted packets with a value clamped by the receiver, plus values clamped here."""
        return self.receiver.n_clamped + self._n_clamped

    def update(self, t: float | None = None) -> None:
        cmd = self.receiver.poll()
        if cmd is None:
            return
        for name, v in zip(("lon", "col", "lat", "ped"), cmd.as_array(), strict=False):
            self._set(name, float(v))  # a receiver with wider limits is clamped here (and counted)
        if cmd.throttle is not None:
            self._set("throttle", float(cmd.throttle))

    @property
    def port(self) -> int:
        return self.receiver.port

    def close(self) -> None:
        if self._owns:
            self.receiver.close()
