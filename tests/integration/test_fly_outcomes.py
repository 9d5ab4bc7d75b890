"""helidyn fly, issue 20 "honest outcomes": impossible rates, unwritable recordings, a full disk,
dropped frames and rejected network input are each said plainly, with the right exit code."""

import json
import socket
import struct
import subprocess
import sys
import time

import pytest

from helidyn.cli.main import main
from helidyn.io import pilot_json as pj
from helidyn.realtime import fly as F
from helidyn.realtime import recording as R
from helidyn.realtime.clock import ManualClock
from helidyn.realtime.recording import header_path
from helidyn.realtime.replay import read_recording, replay

RATE_LINE = (
    "helidyn: error: --rate {}: allowed 25 to 1000 Hz (below 25 Hz the RK4 step is unstable on the rotor "
    "flapping mode; above 1000 Hz a frame is shorter than the operating system's sleep can keep)\n"
)


def fly_cli(*args):
    return main(["fly", "--no-flightgear", *args])


@pytest.mark.parametrize("rate", ["0", "1e6", "-100", "nan", "inf", "24.9", "1000.5", "fast"])
def test_impossible_rates_are_refused_with_the_allowed_range(rate, tmp_path, capsys):
    assert fly_cli("--rate", rate, "--duration", "1s", "--record", str(tmp_path / "r.csv")) == 2
    out, err = capsys.readouterr()
    assert err == RATE_LINE.format(rate) and out == ""
    assert not (tmp_path / "r.csv").exists()  # refused before anything was started


def test_the_allowed_rates_are_the_documented_range():
    assert F.check_rate("25") == 25.0 and F.check_rate(1000) == 1000.0 and F.check_rate(100.0) == 100.0
    with pytest.raises(ValueError, match="allowed 25 to 1000 Hz"):
        F.fly(rate_hz=0.0, duration=0.1, status=False, clock=ManualClock())


class SlowClock(ManualClock):
    """A computer that needs `work` seconds of clock for every frame (each now() is read several times per frame)."""

    def __init__(self, work):
        super().__init__()
        self.work = work

    def now(self):
        self.t += self.work
        return self.t


def test_a_flight_that_drops_frames_says_so_plainly(tmp_path):
    loop = F.fly(duration=1.0, rate_hz=100.0, clock=SlowClock(0.004), status=False, record=tmp_path / "s.csv")
    st = loop.stats
    assert st.dropped_frames > 0.5 * (st.frames + st.dropped_frames)
    share = 100.0 * st.dropped_frames / (st.frames + st.dropped_frames)
    assert F.dropped_warning(st, 100.0) == (
        f"not real time: the loop dropped {st.dropped_frames} of {st.frames + st.dropped_frames} frames "
        f"({share:.1f} %), so the flight ran {st.dropped_time:.3f} s behind the clock; this computer did not "
        "keep up with 100 Hz"
    )
    clean = F.fly(duration=0.5, clock=ManualClock(), status=False)
    assert clean.stats.dropped_frames == 0 and F.dropped_warning(clean.stats, 100.0) is None


@pytest.mark.parametrize(
    "where, message",
    [
        ("{d}", "{d} is a folder; give a file name for the recording, such as {d}/flight.csv"),
        ("{d}/afile/x.csv", "cannot write the recording {d}/afile/x.csv: {d}/afile is a file, not a folder"),
        (
            "{d}/afile/deeper/x.csv",
            "cannot write the recording {d}/afile/deeper/x.csv: {d}/afile is a file, not a folder",
        ),
        (
            "/proc/helidyn-test.csv",
            "cannot write the recording /proc/helidyn-test.csv: No such file or directory (ENOENT)",
        ),
    ],
)
def test_an_unwritable_record_path_is_one_line_before_the_flight(where, message, tmp_path, capsys):
    (tmp_path / "afile").write_text("not a folder")
    path = where.format(d=tmp_path)
    assert fly_cli("--duration", "1s", "--record", path) == 2
    out, err = capsys.readouterr()
    assert err == f"helidyn: error: --record: {message.format(d=tmp_path)}\n" and out == ""


def test_a_permission_error_on_the_record_path_is_one_line(tmp_path, monkeypatch, capsys):
    # as root no chmod stops a write: refuse the open itself, as the OS would for another user
    def refuse(file, mode="r", *a, **kw):
        raise PermissionError(13, "Permission denied", str(file))

    monkeypatch.setattr(R, "open", refuse, raising=False)
    path = tmp_path / "flights" / "p.csv"
    assert fly_cli("--duration", "1s", "--record", str(path)) == 2
    out, err = capsys.readouterr()
    assert err == f"helidyn: error: --record: cannot write the recording {path}: Permission denied (EACCES)\n"
    assert not path.exists() and not header_path(path).exists()


@pytest.mark.subprocess
@pytest.mark.realtime
def test_a_full_disk_ends_the_flight_cleanly(tmp_path, file_size_limit):
    """A recording that hits a file-size limit (about 58 rows of 680 bytes after the 14 kB header):
    one line naming the file and the OS error, exit 1, the rows kept up to the last complete one,
    the header and stats still written, and --quiet does not hide it."""
    rec = tmp_path / "full.csv"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "helidyn",
            "fly",
            "--duration",
            "5s",
            "--no-flightgear",
            "--record",
            str(rec),
            "--quiet",
        ],
        preexec_fn=file_size_limit(40_000),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 1, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr and r.stdout == ""
    h = json.loads(header_path(rec).read_text())
    n = h["rows"]
    assert lines[0].startswith(f"helidyn: error: writing the recording {rec} failed: File too large (EFBIG); ")
    assert lines[0].endswith(f"; the recording keeps its first {n} rows")
    assert "the flight was stopped at t = " in lines[0]
    data = rec.read_bytes()
    assert 0 < n and data.endswith(b"\n") and data.count(b"\n") == n + 1 and len(data) <= 40_000
    assert h["complete"] is False and h["write_error"] == f"writing the recording {rec} failed: File too large (EFBIG)"
    stats = json.loads(rec.with_suffix(".stats.json").read_text())
    assert stats["recorder_errors"] == 1 and stats["steps"] < 5 * 100 // 2  # stopped, not flown on
    res = replay(rec)
    assert res.identical and res.checksum == "verified" and not res.complete and res.rows == n
    assert main(["replay", str(rec), "--quiet"]) == 1


def test_a_stats_file_that_cannot_be_written_is_reported(tmp_path):
    rec = tmp_path / "s.csv"

    class Clock(ManualClock):
        def sleep(self, seconds):  # mid-flight, something takes the stats file's name
            if self.t > 0.1 and not rec.with_suffix(".stats.json").exists():
                rec.with_suffix(".stats.json").mkdir()
            super().sleep(seconds)

    loop = F.fly(duration=0.3, record=rec, clock=Clock(), status=False)
    oc = loop.outcome
    assert oc.failed and oc.recording_error is None
    assert oc.stats_error == f"cannot write the stats file {rec.with_suffix('.stats.json')}: Is a directory"
    assert replay(rec).identical  # the recording itself is whole


@pytest.mark.realtime
def test_quiet_still_reports_a_diverged_flight(tmp_path, capsys):
    # twice the rotor speed puts the flapping mode beyond what RK4 at 25 Hz can hold: it diverges in 0.5 s
    args = ("--set", "rotor_speed=66", "--rate", "25", "--duration", "0.6s", "--record", str(tmp_path / "d.csv"))
    assert fly_cli(*args, "--quiet") == 1
    out, _ = capsys.readouterr()
    assert out.startswith("stopped: simulation diverged: runaway: ") and len(out.splitlines()) == 1


# ------------------------------------------------------------------ rejected network input


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SendingClock(ManualClock):
    """Sends the packets over loopback once the flight has started (the pilot's socket is open)."""

    def __init__(self, port, packets):
        super().__init__()
        self.port, self.packets = port, packets

    def sleep(self, seconds):
        if self.packets and self.t >= 0.05:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
                for p in self.packets:
                    tx.sendto(p, ("127.0.0.1", self.port))
            self.packets = None
            time.sleep(0.05)  # loopback delivery
        super().sleep(seconds)


def fg_packet(version=27, aileron=0.0):
    buf = bytearray(744)
    struct.pack_into(">I", buf, 0, version)
    struct.pack_into(">d", buf, 8, aileron)
    return bytes(buf)


@pytest.mark.parametrize(
    "kind, packets, expected",
    [
        (
            "json",
            [
                b"{not json",
                b'{"lon": 1, "col": 2, "lat": 3}',
                b'{"lon": NaN, "col": 2, "lat": 3, "ped": 0}',
                b'{"lon": 1e999, "col": 2, "lat": 3, "ped": 0}',
                b"\xff\xfe",
                pj.encode_pilot_json(99.0, 2.0, 0.0, 0.0),
            ],
            ({"bad_encoding": 1, "bad_json": 1, "missing_key": 1, "non_finite": 2}, 1),
        ),
        (
            "flightgear",
            [
                b"\x00" * 100,
                b"\x00" * 408,
                fg_packet(version=26),
                fg_packet(aileron=float("inf")),
                fg_packet(aileron=3.0),
            ],
            ({"wrong_size": 2, "wrong_version": 1, "non_finite": 1}, 1),
        ),
    ],
)
def test_rejected_packets_are_counted_by_reason_in_status_summary_and_stats(kind, packets, expected, tmp_path):
    rejected, clamped = expected
    port = _free_port()
    out = __import__("io").StringIO()
    rec = tmp_path / "n.csv"
    loop = F.fly(duration=0.5, input_kind=kind, input_port=port, record=rec, clock=SendingClock(port, packets), out=out)
    st = loop.stats
    assert st.input_rejected == rejected and st.input_clamped == clamped and st.input_errors == 0
    total = sum(rejected.values())
    text = f"{total} (" + ", ".join(f"{k} {v}" for k, v in sorted(rejected.items())) + ")"
    assert f"rejected {text}" in out.getvalue().splitlines()[-1]  # the live status line
    assert f"input rejected {text}, clamped {clamped}" in st.summary()
    stats = json.loads(rec.with_suffix(".stats.json").read_text())
    assert stats["input_rejected"] == rejected and stats["input_rejected_total"] == total
    assert stats["input_clamped"] == clamped
    assert read_recording(rec).header["loop_stats"]["input_rejected"] == rejected
