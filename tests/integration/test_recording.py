"""Flight recording (incremental CSV + JSON header) and bit-for-bit deterministic replay."""

import json

import numpy as np
import pytest

import helidyn
from helidyn import load_helicopter
from helidyn.analysis.trim import trim
from helidyn.model.indices import CONTROL_NAMES, GUST_NAMES, NX, STATE_NAMES, X_A1SDOT, X_Q
from helidyn.realtime.loop import ManualClock, RealtimeLoop
from helidyn.realtime.recording import (
    FlightRecorder,
    Recording,
    header_path,
    helicopter_from_header,
    read_recording,
    replay,
)
from helidyn.sim.inputs import Doublet


@pytest.fixture(scope="module")
def hover():
    tr = trim(load_helicopter(), airspeed=0.0, altitude=100.0)
    assert tr.success, tr.message
    return tr


def pilot_for(tr):
    d = Doublet(start=0.3, amplitude=0.6, width=0.4)

    def source(t, x):  # longitudinal doublet, lateral doublet, a little collective
        return tr.u + np.array([d(t), 0.1 * d(t - 0.5), 0.4 * d(t - 0.8), 0.0, 0.0])

    return source


def fly(tr, path, seconds=2.0, **rec_kw):
    loop = RealtimeLoop(
        tr.helicopter.derivatives, tr.x, tr.u, rate_hz=100.0, input_source=pilot_for(tr), clock=ManualClock()
    )
    rec = FlightRecorder.for_loop(path, loop, helicopter=tr.helicopter, trim=tr, **rec_kw)
    loop.recorder = rec
    loop.run(seconds)
    rec.close(loop.stats)
    return loop


@pytest.fixture(scope="module")
def flight(hover, tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "hover.csv"
    loop = fly(hover, path, seed=42, metadata={"pilot": "test"})
    return path, loop


def test_replay_of_2s_hover_flight_is_bit_for_bit(flight, hover):
    path, loop = flight
    rec = read_recording(path)
    assert len(rec) == 200 and rec.k[-1] == 200 and np.all(rec.segment == 0)
    assert np.array_equal(rec.x[-1], loop.x)  # the file holds the loop's exact bits
    # the flight left trim: agreement below is not agreement of constant numbers
    assert np.ptp(rec.x[:, X_Q]) > 0.02 and np.ptp(rec.x[:, X_A1SDOT]) > 0.1
    res = replay(rec)  # model rebuilt from the header
    assert res.identical, res.first_mismatch
    assert res.rows == 200 and res.n_mismatched_rows == 0 and res.max_abs_diff == 0.0
    assert np.array_equal(res.x.view(np.uint64), rec.x.view(np.uint64))
    # with the original model object as well
    assert replay(path, hover.helicopter.derivatives).identical


def test_replay_detects_a_one_ulp_input_change(flight):
    path, _ = flight
    rec = read_recording(path)
    u = rec.u.copy()
    u[50, 0] = np.nextafter(u[50, 0], np.inf)  # one bit of one stick input
    res = replay(Recording(rec.header, rec.segment, rec.k, rec.t, u, rec.x))
    assert not res.identical
    assert res.first_mismatch.startswith("row 50 ")  # the next state already differs
    assert res.n_mismatched_rows == 150


def test_replay_detects_rounded_storage(flight):
    # what the recording would be worth if written with 15 significant digits
    path, _ = flight
    rec = read_recording(path)
    rounded = np.array([[float(f"{v:.15g}") for v in row] for row in rec.u])
    res = replay(Recording(rec.header, rec.segment, rec.k, rec.t, rounded, rec.x))
    assert not res.identical


def test_header_sidecar_contents(flight, hover):
    path, loop = flight
    h = json.loads(header_path(path).read_text())
    assert header_path(path) == path.with_suffix(".json")
    assert h["format"] == "helidyn-flight-recording" and h["format_version"] == 1
    assert h["helidyn_version"] == helidyn.__version__
    assert h["rate_hz"] == 100.0 and h["dt"] == 0.01 and h["seed"] == 42
    assert h["aircraft"]["name"] == "AH-1G"
    assert np.array_equal([float(v) for v in h["aircraft"]["parameters"]], hover.helicopter.prm)
    assert h["trim"]["success"] and h["trim"]["condition"]["airspeed"] == 0.0
    assert np.array_equal(h["trim"]["u"], hover.u) and np.array_equal(h["x0"], hover.x)
    assert h["state_names"] == list(STATE_NAMES) and h["control_names"] == list(CONTROL_NAMES)
    assert h["columns"][:8] == ["segment", "k", "t", "ctl_lon", "ctl_col", "ctl_lat", "ctl_ped", "ctl_throttle"]
    assert h["complete"] and h["rows"] == 200 and h["loop_stats"]["steps"] == 200
    assert h["metadata"] == {"pilot": "test"}
    heli = helicopter_from_header(h)
    assert np.array_equal(heli.prm, hover.helicopter.prm) and heli.options == hover.helicopter.options


def test_rows_are_written_incrementally(hover, tmp_path):
    path = tmp_path / "inc.csv"
    loop = RealtimeLoop(hover.helicopter.derivatives, hover.x, hover.u, clock=ManualClock())
    rec = FlightRecorder.for_loop(path, loop, flush_every=10)
    loop.recorder = rec
    assert json.loads(header_path(path).read_text())["complete"] is False  # header exists at once
    loop.run(0.25)
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + 20  # header line + two flushed blocks of 10
    part = read_recording(path)  # readable before close (after a crash)
    assert len(part) == 20 and replay(part, hover.helicopter.derivatives).identical
    rec.close()
    assert len(read_recording(path)) == 25


def test_reset_segments_replay_from_the_initial_state(hover, tmp_path):
    path = tmp_path / "reset.csv"
    loop = RealtimeLoop(
        hover.helicopter.derivatives, hover.x, hover.u, input_source=pilot_for(hover), clock=ManualClock()
    )
    rec = FlightRecorder.for_loop(path, loop, helicopter=hover.helicopter)
    loop.recorder = rec

    n_paused = [0]

    def operator(frame):
        if frame.k == 60 and frame.segment == 0:
            loop.reset()
        if frame.k == 30 and frame.segment == 1 and not frame.paused:
            loop.pause()
        if frame.paused:
            n_paused[0] += 1
            if n_paused[0] == 10:
                loop.resume()

    loop.add_sink(operator)
    loop.run(1.5)
    rec.close()
    r = read_recording(path)
    assert loop.stats.paused_frames == 10 and len(r) == 140  # paused frames are not recorded
    assert list(np.unique(r.segment)) == [0, 1] and r.k[60] == 1
    assert replay(r).identical


def test_float_round_trip_of_awkward_values(tmp_path):
    vals = np.array(
        [
            0.1 + 0.2,
            1 / 3,
            5e-324,
            2.2250738585072014e-308,
            -0.0,
            1.7976931348623157e308,
            np.nextafter(1.0, 2.0),
            -123456.78901234567,
            1e-17,
            3.0,
        ]
    )
    path = tmp_path / "f.csv"
    with FlightRecorder(
        path,
        x0=vals,
        dt=0.01,
        state_names=[f"s{i}" for i in range(10)],
        state_units=["-"] * 10,
        control_names=["a", "b"],
        control_units=["-", "-"],
    ) as rec:
        rec.write_row(0, 1, 0.01, vals[:2], vals)
    r = read_recording(path)
    assert r.x[0].view(np.uint64).tolist() == vals.view(np.uint64).tolist()  # bits, incl. -0.0
    assert r.u[0].view(np.uint64).tolist() == vals[:2].view(np.uint64).tolist()
    assert r.x0.view(np.uint64).tolist() == vals.view(np.uint64).tolist()  # JSON header too


def test_recorder_validation_and_misuse(tmp_path):
    with pytest.raises(ValueError):
        FlightRecorder(tmp_path / "a.csv", x0=np.zeros(3), dt=0.01)  # 3 states, 23 names
    with pytest.raises(ValueError):
        FlightRecorder(tmp_path / "b.csv", x0=np.zeros(NX), dt=0.0)
    rec = FlightRecorder(tmp_path / "c.csv", x0=np.zeros(NX), dt=0.01)
    with pytest.raises(ValueError):
        rec.write_row(0, 1, 0.01, np.zeros(4), np.zeros(NX))
    rec.close()
    with pytest.raises(ValueError, match="closed"):
        rec.write_row(0, 1, 0.01, np.zeros(5), np.zeros(NX))


def test_control_columns_follow_the_control_vector(tmp_path):
    rec = FlightRecorder(tmp_path / "a.csv", x0=np.zeros(NX), dt=0.01, u0=np.zeros(5))
    assert rec.columns[3:8] == ["ctl_" + n for n in CONTROL_NAMES]
    rec.close()
    if GUST_NAMES:  # the optional gust inputs of the model's control vector
        n = len(CONTROL_NAMES) + len(GUST_NAMES)
        rec = FlightRecorder(tmp_path / "b.csv", x0=np.zeros(NX), dt=0.01, u0=np.zeros(n))
        assert rec.columns[3 : 3 + n] == ["ctl_" + c for c in CONTROL_NAMES + GUST_NAMES]
        rec.close()
    with pytest.raises(ValueError, match="give control_names"):
        FlightRecorder(tmp_path / "c.csv", x0=np.zeros(NX), dt=0.01, u0=np.zeros(7))


def test_replay_refuses_gaps(flight):
    path, _ = flight
    rec = read_recording(path)
    keep = np.r_[0:10, 11 : len(rec)]
    gap = Recording(rec.header, rec.segment[keep], rec.k[keep], rec.t[keep], rec.u[keep], rec.x[keep])
    with pytest.raises(ValueError, match="rows are missing"):
        replay(gap)


def test_replay_verifies_that_the_file_holds_every_recorded_row(hover, tmp_path, capsys):
    """A closed recording whose CSV was cut short (or holds only its header row) is not 'identical':
    replay names where it ends; an unclosed one (a crash) is replayed as far as it goes and says so."""
    from helidyn.cli.main import main

    path = tmp_path / "cut.csv"
    loop = RealtimeLoop(hover.helicopter.derivatives, hover.x, hover.u, clock=ManualClock())
    rec = FlightRecorder.for_loop(path, loop, helicopter=hover.helicopter)
    loop.recorder = rec
    loop.run(0.3)
    rec.close()
    full = path.read_text().splitlines(keepends=True)
    assert json.loads(header_path(path).read_text())["rows"] == len(full) - 1 == 30
    assert replay(path).identical
    for keep in (15, 0):
        path.write_text("".join(full[: 1 + keep]))
        res = replay(path)
        assert not res.identical and res.rows == keep
        assert res.truncated == f"truncated at row {keep}: the header records 30 rows, the file holds {keep}"
        assert main(["replay", str(path), "--quiet"]) == 1  # reported even with --quiet
        assert f"truncated at row {keep}" in capsys.readouterr().out
    # the same rows from a writer that never closed: checked as far as they go, and flagged
    hdr = json.loads(header_path(path).read_text())
    hdr.update(complete=False, rows=0)
    header_path(path).write_text(json.dumps(hdr))
    path.write_text("".join(full[:16]))
    res = replay(path)
    assert res.identical and not res.complete and res.truncated is None
    assert main(["replay", str(path)]) == 1
    assert "the recording is incomplete" in capsys.readouterr().out
