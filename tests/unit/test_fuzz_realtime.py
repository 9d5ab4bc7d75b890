"""Property-based fuzzing (Hypothesis) of what helidyn reads from outside: recordings and network packets.

Every input gives either a valid result or a clean error of the project's own kinds (ValueError
subclasses with a message: RecordingError, PacketError), never another exception.  Example counts
are bounded and the examples derandomized, so a run is fast and reproducible.
"""

import json
import math
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helidyn.io.flightgear import CTRLS_SIZE, PacketError, decode_ctrls
from helidyn.io.flightgear.net_ctrls import FGControls
from helidyn.io.pilot_json import JSON_ERROR_KINDS, JsonDecodeResult, PilotCommand, TravelLimits, decode_pilot_json
from helidyn.realtime.recording import FlightRecorder, RecordingError, header_path
from helidyn.realtime.replay import Recording, ReplayResult, read_recording, replay

FUZZ = settings(
    max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
LIMITS = TravelLimits(lon=(-5.0, 5.0), col=(0.0, 9.0), lat=(-5.0, 5.0), ped=(-3.0, 3.0))

any_double = st.floats(allow_nan=True, allow_infinity=True)


# ------------------------------------------------------------------------ FGNetCtrls


def _check_ctrls(data):
    try:
        c = decode_ctrls(data)
    except PacketError as exc:
        assert str(exc) and exc.kind in ("size", "version", "value")
        return None
    assert isinstance(c, FGControls)
    assert all(math.isfinite(v) for v in (c.aileron, c.elevator, c.rudder, *c.throttle))
    return c


@FUZZ
@given(st.binary(max_size=2 * CTRLS_SIZE))
def test_fgnetctrls_decoder_on_arbitrary_bytes(data):
    _check_ctrls(data)


@FUZZ
@given(st.binary(min_size=CTRLS_SIZE - 8, max_size=CTRLS_SIZE - 8), st.sampled_from([27, 26, 0x1B000000, 2**32 - 1]))
def test_fgnetctrls_decoder_on_packets_of_the_right_size(body, version):
    _check_ctrls(struct.pack(">I", version) + b"\0" * 4 + body)


@pytest.fixture(scope="module")
def fg_pilot():
    from helidyn.realtime.pilots import FlightGearPilot

    with FlightGearPilot(port=0) as p:
        yield p


@FUZZ
@given(st.lists(any_double, min_size=7, max_size=7))
def test_flightgear_pilot_maps_any_decoded_packet_into_the_travel(fg_pilot, values):
    ail, ele, rud, ail_t, ele_t, rud_t, thr = values
    buf = bytearray(CTRLS_SIZE)
    struct.pack_into(">I", buf, 0, 27)
    struct.pack_into(">6d", buf, 8, ail, ele, rud, ail_t, ele_t, rud_t)
    struct.pack_into(">d", buf, 160, thr)
    c = _check_ctrls(bytes(buf))
    if c is not None:
        fg_pilot.apply(c)
    u = fg_pilot()
    assert np.all(np.isfinite(u)) and np.all(u >= fg_pilot.travel[:, 0]) and np.all(u <= fg_pilot.travel[:, 1])
    assert all(isinstance(n, int) and n > 0 for n in fg_pilot.rejected.values())


# ------------------------------------------------------------------------ JSON pilot


def _check_json(data):
    res = decode_pilot_json(data, LIMITS)
    assert isinstance(res, JsonDecodeResult)
    if res.command is None:
        assert res.error_kind in JSON_ERROR_KINDS and res.message
    else:
        assert isinstance(res.command, PilotCommand) and res.error_kind is None
        a = res.command.as_array()
        assert np.all(np.isfinite(a))
        for name, v in zip(("lon", "col", "lat", "ped"), a, strict=True):
            lo, hi = getattr(LIMITS, name)
            assert lo <= v <= hi
        assert res.command.throttle is None or 0.0 <= res.command.throttle <= 1.0


@FUZZ
@given(st.binary(max_size=600))
def test_json_pilot_decoder_on_arbitrary_bytes(data):
    _check_json(data)


@FUZZ
@given(st.text(max_size=300))
def test_json_pilot_decoder_on_arbitrary_text(text):
    _check_json(text)


json_values = st.recursive(
    st.none() | st.booleans() | any_double | st.integers() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
    max_leaves=8,
)


@FUZZ
@given(
    st.dictionaries(st.sampled_from(["lon", "col", "lat", "ped", "throttle", "x"]), json_values, max_size=6),
    st.booleans(),
)
def test_json_pilot_decoder_on_near_valid_objects(obj, as_bytes):
    text = json.dumps(obj)  # NaN and Infinity are written as JSON's non-standard constants
    _check_json(text.encode() if as_bytes else text)


# ------------------------------------------------------------------------ recordings


@pytest.fixture(scope="module")
def small_recording(tmp_path_factory):
    """A valid 20-row recording of the real model (flown from a hover trim with a pulse of stick)."""
    from helidyn import load_helicopter
    from helidyn.analysis.trim import trim
    from helidyn.realtime.clock import ManualClock
    from helidyn.realtime.loop import RealtimeLoop

    tr = trim(load_helicopter(), airspeed=0.0, altitude=100.0)
    pulse = np.array([0.3, 0.0, 0.0, 0.0, 0.0])
    loop = RealtimeLoop(
        tr.helicopter.derivatives,
        tr.x,
        tr.u,
        input_source=lambda t, x: tr.u + (pulse if 0.05 < t < 0.1 else 0.0),
        clock=ManualClock(),
    )
    path = tmp_path_factory.mktemp("fuzz") / "small.csv"
    rec = FlightRecorder.for_loop(path, loop, helicopter=tr.helicopter, trim=tr)
    loop.recorder = rec
    loop.run(0.2)
    rec.close(loop.stats)
    assert replay(path).identical
    return path, path.read_bytes(), header_path(path).read_bytes(), tr.helicopter.derivatives


def _check_recording(path, derivatives=None):
    try:
        rec = read_recording(path)
    except RecordingError as exc:
        assert str(exc)
        return None
    assert isinstance(rec, Recording)
    if derivatives is not None:
        try:
            res = replay(rec, derivatives)
        except RecordingError as exc:
            assert str(exc).startswith(f"{path}: ")  # every replay error names the recording
            return None
        assert isinstance(res, ReplayResult)
        assert res.identical == (res.n_mismatched_rows == 0 and res.truncated is None and res.damaged is None)
    return rec


@FUZZ
@given(st.binary(max_size=2000))
def test_recording_reader_on_arbitrary_csv_bytes(small_recording, data):
    path, _, header, _ = small_recording
    target = path.with_name("arbitrary.csv")
    target.write_bytes(data)
    header_path(target).write_bytes(header)
    _check_recording(target)


@FUZZ
@given(st.binary(max_size=2000) | json_values.map(lambda v: json.dumps(v).encode()))
def test_recording_reader_on_arbitrary_headers(small_recording, header):
    path, csv, _, _ = small_recording
    target = path.with_name("badheader.csv")
    target.write_bytes(csv)
    header_path(target).write_bytes(header)
    _check_recording(target)


@FUZZ
@given(st.data())
def test_recording_reader_and_replay_on_mutated_header_values(small_recording, data):
    """A valid header with one key's value replaced by any JSON value."""
    path, csv, header, derivatives = small_recording
    h = json.loads(header)
    key = data.draw(st.sampled_from(sorted(h)))
    h[key] = data.draw(json_values)
    target = path.with_name("mutheader.csv")
    target.write_bytes(csv)
    header_path(target).write_text(json.dumps(h))
    rec = _check_recording(target)
    if rec is not None:
        try:
            replay(rec)  # the model rebuilt from the (mutated) header
        except RecordingError as exc:
            assert str(exc).startswith(f"{target}: ")


mutation = st.tuples(st.sampled_from(["replace", "insert", "delete"]), st.integers(min_value=0), st.binary(max_size=4))


@FUZZ
@given(st.lists(mutation, min_size=1, max_size=4))
def test_recording_reader_and_replay_on_mutated_recordings(small_recording, mutations):
    path, csv, header, derivatives = small_recording
    data = bytearray(csv)
    for op, pos, chunk in mutations:
        pos %= len(data) + 1
        if op == "replace":
            data[pos : pos + len(chunk)] = chunk
        elif op == "insert":
            data[pos:pos] = chunk
        else:
            del data[pos : pos + 1 + len(chunk)]
    target = path.with_name("mutated.csv")
    target.write_bytes(bytes(data))
    header_path(target).write_bytes(header)
    rec = _check_recording(target, derivatives)
    if rec is not None and bytes(data) != csv:
        res = replay(rec, derivatives)
        assert not res.identical or res.checksum == "verified"  # a changed file is never passed unverified
