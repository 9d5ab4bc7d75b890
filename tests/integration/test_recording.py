"""Flight recording (incremental CSV + JSON header) and bit-for-bit deterministic replay."""

import json

import numpy as np
import pytest

import helidyn
from helidyn import load_helicopter
from helidyn.analysis.trim import trim
from helidyn.model.indices import CONTROL_NAMES, GUST_NAMES, NX, STATE_NAMES, X_A1SDOT, X_Q
from helidyn.realtime.clock import ManualClock
from helidyn.realtime.loop import RealtimeLoop
from helidyn.realtime.recording import FlightRecorder, header_path
from helidyn.realtime.replay import Recording, helicopter_from_header, read_recording, replay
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
        assert res.truncated == f"truncated at row {keep} (the header says 30 rows)"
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


# ------------------------------------------------------------------ issue 20: honest replays


@pytest.fixture
def copy_of(flight, tmp_path):
    """A fresh copy of the 2 s hover recording (CSV and header) to damage."""

    def make(name="copy.csv"):
        src, _ = flight
        dst = tmp_path / name
        dst.write_bytes(src.read_bytes())
        header_path(dst).write_bytes(header_path(src).read_bytes())
        return dst

    return make


def edit_header(path, **changes):
    h = json.loads(header_path(path).read_text())
    for k, v in changes.items():
        if v is None:
            h.pop(k, None)
        else:
            h[k] = v
    header_path(path).write_text(json.dumps(h))


def replay_cli(path, capsys, *extra):
    from helidyn.cli.main import main

    code = main(["replay", str(path), *extra])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_recording_without_its_header_or_columns_is_one_line(copy_of, capsys):
    path = copy_of()
    edit_header(path, columns=None)
    code, out, err = replay_cli(path, capsys)
    assert (code, out) == (2, "")
    assert (
        err
        == f"helidyn: error: {header_path(path)}: the header has no 'columns' (the list of the CSV's column names)\n"
    )
    header_path(path).write_text('{"format": "helidyn-flight-recording", "format_version": 1,')
    code, out, err = replay_cli(path, capsys)
    assert code == 2 and err.startswith(f"helidyn: error: {header_path(path)}: not a JSON header (line 1, column ")
    header_path(path).unlink()
    code, out, err = replay_cli(path, capsys)
    assert code == 2 and err == (
        f"helidyn: error: {path}: the recording's JSON header {header_path(path)} is missing "
        "(a recording is the CSV and the header beside it)\n"
    )


def test_replay_says_where_a_closed_recording_was_cut_short(copy_of, capsys):
    path = copy_of()
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[: 1 + 100]))  # 100 of its 200 rows
    code, out, _ = replay_cli(path, capsys, "--quiet")
    assert code == 1 and out == f"replayed 100 frames of {path}: truncated at row 100 (the header says 200 rows)\n"
    path.write_bytes(lines[0])  # the column names only
    code, out, _ = replay_cli(path, capsys)
    assert code == 1 and out.endswith(f"replayed 0 frames of {path}: truncated at row 0 (the header says 200 rows)\n")


def test_the_checksum_is_recorded_and_verified(flight, capsys):
    import hashlib

    path, _ = flight
    h = json.loads(header_path(path).read_text())
    data = path.read_bytes().split(b"\n", 1)[1]
    assert h["sha256"] == hashlib.sha256(data).hexdigest()
    col = hashlib.sha256(b"".join(line.split(b",")[3] + b"\n" for line in data.splitlines())).hexdigest()
    assert h["control_sha256"]["ctl_lon"] == col
    res = replay(path)
    assert res.identical and res.checksum == "verified" and res.notes == ()
    code, out, _ = replay_cli(path, capsys)
    assert (
        code == 0
        and out == f"replayed 200 frames of {path}: identical to the recording, bit for bit, checksum verified\n"
    )


def _change_field(path, row, column, new):
    lines = path.read_bytes().split(b"\n")
    cols = lines[0].decode().split(",")
    fields = lines[1 + row].split(b",")
    old = fields[cols.index(column)]
    fields[cols.index(column)] = new(old)
    lines[1 + row] = b",".join(fields)
    path.write_bytes(b"\n".join(lines))


def _one_ulp_up(old):
    # the next double up, written as the recorder writes it: a valid row with another value
    return repr(float(np.nextafter(float(old), np.inf))).encode()


@pytest.mark.parametrize(
    "row, column, change, what",
    [
        (120, "q", _one_ulp_up, "the recorded value differs from the replay"),
        (77, "ctl_lat", _one_ulp_up, "its bytes differ from the recorded checksum"),
        (150, "q2", lambda old: old + b"0", None),
        (30, "k", lambda old: b"+" + old, None),
    ],
)
def test_damage_is_found_by_row_and_column(copy_of, capsys, row, column, change, what):
    path = copy_of()
    _change_field(path, row, column, change)
    res = replay(path)
    assert not res.identical and res.checksum == "mismatch"
    assert res.damaged.startswith(f"damaged at row {row} (line {row + 2}), column {column}: ")
    if what:
        assert res.damaged.endswith(what)
    else:  # the same number written otherwise than the recorder writes it
        assert "is not as the recorder writes" in res.damaged
    code, out, _ = replay_cli(path, capsys, "--quiet")
    assert code == 1 and out == f"replayed 200 frames of {path}: {res.damaged}\n"


def test_unreadable_rows_are_damage_with_row_and_column(copy_of, capsys):
    path = copy_of()
    _change_field(path, 42, "w", lambda old: b"1.5x")
    code, out, _ = replay_cli(path, capsys, "--quiet")
    assert code == 1
    assert out == f"replayed 0 frames of {path}: damaged at row 42 (line 44), column w: '1.5x' is not a number\n"
    path = copy_of("b.csv")
    _change_field(path, 3, "u", lambda old: old + b"\xe9")
    with pytest.raises(ValueError, match=r"damaged at row 3 \(line 5\), column u: byte 0xe9 is not ASCII"):
        read_recording(path)


def test_a_recording_from_before_checksums_still_replays_and_says_so(copy_of, capsys):
    path = copy_of()
    edit_header(path, sha256=None, control_sha256=None)
    res = replay(path)
    assert res.identical and res.checksum == "absent"
    code, out, _ = replay_cli(path, capsys)
    assert code == 0 and out.splitlines() == [
        "note: the recording has no checksum (written before helidyn recorded one); rows not verified by one",
        f"replayed 200 frames of {path}: identical to the recording, bit for bit",
    ]


def test_replay_errors_name_the_recording(copy_of):
    path = copy_of()
    edit_header(path, sha256=None, control_sha256=None)  # no checksum: a gap is an error, not damage
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:100] + lines[101:]))
    edit_header(path, rows=199)
    with pytest.raises(ValueError) as e:
        replay(path)
    assert str(e.value) == f"{path}: row 99: step 101 follows step 99 in segment 0; rows are missing"
    path = copy_of("b.csv")  # with its checksum the same gap is damage, found at its row
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:100] + lines[101:]))
    edit_header(path, rows=199)
    res = replay(path)
    assert (
        res.damaged == "damaged at row 99 (line 101), column k: step 101 follows step 99 in segment 0; rows are missing"
    )


def test_replay_uses_the_recorded_aircraft_when_its_file_is_gone_or_changed(hover, tmp_path, capsys):
    from importlib import resources

    from helidyn.config.loader import load_aircraft
    from helidyn.model.helicopter import Helicopter

    acfile = tmp_path / "mine.toml"
    text = resources.files("helidyn.config").joinpath("data", "ah1g.toml").read_text()
    acfile.write_text(text)
    heli = Helicopter(load_aircraft(acfile))
    path = tmp_path / "mine.csv"
    loop = RealtimeLoop(heli.derivatives, hover.x, hover.u, input_source=pilot_for(hover), clock=ManualClock())
    rec = FlightRecorder.for_loop(path, loop, helicopter=heli)
    loop.recorder = rec
    loop.run(0.5)
    rec.close()
    assert replay(path).notes == ()
    h = json.loads(header_path(path).read_text())
    assert h["aircraft"]["values"]["main_rotor"]["radius"] == heli.aircraft.main_rotor.radius
    heavier = text.replace("weight = { value = 8000.0,", "weight = { value = 9000.0,")
    assert heavier != text
    acfile.write_text(text + "\n# a comment changes the file but not its values\n")
    assert replay(path).notes == ()
    cases = [(heavier, "changed since the recording"), ("this is not TOML [", "no longer loads"), (None, "is gone")]
    for new, words in cases:
        if new is None:
            acfile.unlink()
        else:
            acfile.write_text(new)
        res = replay(path)
        assert res.identical, res.first_mismatch
        assert len(res.notes) == 1 and res.notes[0].startswith(f"aircraft file {acfile} {words}")
        assert res.notes[0].endswith("; replaying with the recorded parameters")
        code, out, _ = replay_cli(path, capsys)
        assert code == 0 and out.splitlines()[0] == f"note: {res.notes[0]}"
