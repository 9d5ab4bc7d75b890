"""UDP transport: FDM packets out (:class:`FlightGearSender`), controls packets in (:class:`ControlsReceiver`).

No socket blocks the simulation loop. ``_DrainingReceiver``, the base of
:class:`ControlsReceiver`, drains its socket on each poll and keeps the newest valid
packet; :class:`helidyn.io.pilot_json.PilotJsonReceiver` is built on it too.
"""

from __future__ import annotations

import collections
import socket
from typing import Any

from helidyn.io.flightgear.net_ctrls import FGControls, decode_ctrls
from helidyn.io.flightgear.net_fdm import FDMState, PacketError, encode_fdm
from helidyn.io.geodetic import DEFAULT_ORIGIN, GeodeticOrigin

__all__ = [
    "DEFAULT_FDM_PORT",
    "DEFAULT_CTRLS_PORT",
    "FlightGearSender",
    "ControlsReceiver",
]

DEFAULT_FDM_PORT = 5550
"""UDP port FlightGear listens on for FGNetFDM (JSBSim's convention; FG has no default)."""

DEFAULT_CTRLS_PORT = 5551
"""UDP port this module listens on for FGNetCtrls (this module's own convention)."""


_RECV_BUFFER = 65536  # larger than any UDP payload, so an oversize packet is seen whole


# ---------------------------------------------------------------------------------------
# UDP transport
# ---------------------------------------------------------------------------------------


def _resolve(host: str, port: int) -> tuple[int, tuple[Any, ...]]:
    """Resolve host/port once, so configuration errors surface at construction."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port = {port!r} must be an integer in 0..65535")
    try:
        info = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    except socket.gaierror as exc:
        raise ValueError(f"cannot resolve host {host!r}: {exc}") from exc
    family, _, _, _, address = info[0]
    return family, address


class FlightGearSender:
    """Send FGNetFDM packets to FlightGear over UDP.

    Parameters
    ----------
    host : str
        Address of the machine running FlightGear.
    port : int
        UDP port of FlightGear's ``--native-fdm=socket,in,...`` (default 5550).
    origin : GeodeticOrigin
        Origin of the local NED frame used in :class:`FDMState`.

    Notes
    -----
    The socket does not block. :meth:`send` never stalls the simulation loop, and a
    packet the OS cannot queue is dropped and counted. A missing FlightGear also costs
    nothing, since UDP is connectionless. A bad host name raises ``ValueError`` at
    construction.
    """

    def __init__(
        self, host: str = "127.0.0.1", port: int = DEFAULT_FDM_PORT, origin: GeodeticOrigin = DEFAULT_ORIGIN
    ) -> None:
        if not isinstance(origin, GeodeticOrigin):
            raise ValueError(f"origin must be a GeodeticOrigin, got {type(origin).__name__}")
        family, self._address = _resolve(host, port)
        self.origin = origin
        self.n_sent = 0  #: packets handed to the OS
        self.n_errors = 0  #: packets the OS refused (buffer full, network down, ...)
        self.last_error: str | None = None  #: text of the latest send error
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        self._sock.setblocking(False)

    @property
    def address(self) -> tuple[Any, ...]:
        """Resolved destination address (host, port)."""
        return self._address

    def send(self, state: FDMState) -> bool:
        """Encode ``state`` and send it; return True if the OS accepted the datagram.

        Raises ``ValueError`` (from :func:`encode_fdm`) for a state that cannot be
        encoded; transport errors are counted in :attr:`n_errors` instead.
        """
        packet = encode_fdm(state, self.origin)
        try:
            self._sock.sendto(packet, self._address)
        except OSError as exc:  # includes BlockingIOError and ConnectionRefusedError
            self.n_errors += 1
            self.last_error = str(exc)
            return False
        self.n_sent += 1
        return True

    def close(self) -> None:
        """Close the socket. Calling it again is harmless."""
        self._sock.close()

    def __enter__(self) -> FlightGearSender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _DrainingReceiver:
    """Non-blocking UDP receiver that drains its socket on each poll and keeps the newest valid packet.

    Subclasses implement ``_decode(data) -> (value, error_kind, message)``: ``value``
    is None for a rejected packet.
    """

    def __init__(self, host: str, port: int, max_per_poll: int) -> None:
        if isinstance(max_per_poll, bool) or not isinstance(max_per_poll, int) or max_per_poll < 1:
            raise ValueError(f"max_per_poll = {max_per_poll!r} must be an integer >= 1")
        family, address = _resolve(host, port)
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            self._sock.bind(address)
        except OSError as exc:
            self._sock.close()
            raise OSError(exc.errno, f"cannot bind UDP {host}:{port}: {exc.strerror}") from exc
        self._sock.setblocking(False)
        self._max_per_poll = max_per_poll
        self.latest: Any = None  #: newest valid packet ever received, or None
        self.n_valid = 0  #: valid packets received
        self.n_malformed = 0  #: packets rejected
        self.errors: collections.Counter[str] = collections.Counter()  #: rejected packets by kind
        self.last_error: str | None = None  #: message of the latest rejected packet

    @property
    def port(self) -> int:
        """Local UDP port actually bound (useful with ``port=0``)."""
        return self._sock.getsockname()[1]

    def poll(self) -> Any:
        """Read every queued datagram without blocking.

        Returns the newest valid packet received during this call, or None. Rejected
        packets are counted and skipped, so this method does not raise for any packet
        content. At most ``max_per_poll`` datagrams are read per call, so a flood
        cannot stall the simulation loop; the rest wait for the next call.
        """
        newest = None
        for _ in range(self._max_per_poll):
            try:
                data = self._sock.recv(_RECV_BUFFER)
            except BlockingIOError:
                break
            except ConnectionResetError:
                # Windows reports an earlier ICMP "port unreachable" this way; not our packet.
                continue
            value, kind, message = self._decode(data)
            if value is None:
                self.n_malformed += 1
                self.errors[kind] += 1
                self.last_error = message
            else:
                self.n_valid += 1
                newest = value
        if newest is not None:
            self.latest = newest
        return newest

    def _decode(self, data: bytes) -> tuple[Any, str, str]:  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        """Close the socket. Calling it again is harmless."""
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ControlsReceiver(_DrainingReceiver):
    """Receive FlightGear's FGNetCtrls packets (``--native-ctrls=socket,out,...``) without blocking.

    Parameters
    ----------
    host : str
        Local address to bind. ``'127.0.0.1'`` accepts packets from this machine only;
        use ``'0.0.0.0'`` when FlightGear runs elsewhere.
    port : int
        Local UDP port (default 5551; 0 picks a free port, see :attr:`port`).
    max_per_poll : int
        Most datagrams read by one :meth:`poll`.

    :meth:`poll` returns the newest valid :class:`FGControls` that arrived since the
    last call, or None. :attr:`latest` keeps the newest ever. Packets with a wrong size,
    a wrong version or non-finite controls are counted in :attr:`n_malformed`, by kind in
    :attr:`errors` ("size", "version", "value").
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_CTRLS_PORT, max_per_poll: int = 1000) -> None:
        super().__init__(host, port, max_per_poll)

    def _decode(self, data: bytes) -> tuple[FGControls | None, str, str]:
        try:
            return decode_ctrls(data), "", ""
        except PacketError as exc:
            return None, exc.kind, str(exc)
