"""The command line, including bad arguments.

The commands run in process through :func:`helidyn.cli.main.main` (one interpreter, the compiled
model loaded once); a few smoke tests at the end run the real entry points in a subprocess: the
installed ``helidyn`` script, ``python -m helidyn.cli`` and ``python -m helidyn``.
"""

import json
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from helidyn.cli.main import main
from helidyn.model.indices import NX


@pytest.fixture
def run(capsys, monkeypatch, tmp_path):
    """``run(*args)`` -> ``.returncode``, ``.stdout``, ``.stderr`` of ``helidyn *args``, in process.

    The working directory is a fresh temporary one (default output directories land there)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")

    def _run(*args):
        capsys.readouterr()  # drop anything printed before
        code = main(list(args))
        out, err = capsys.readouterr()
        assert isinstance(code, int), f"main() returned {code!r}"
        return SimpleNamespace(returncode=code, stdout=out, stderr=err)

    return _run


def subprocess_run(*cmd):
    return subprocess.run(list(cmd), capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)


def test_info_and_help(run):
    r = run("info")
    assert r.returncode == 0 and "ROTOR" in r.stdout and "WAITIC" in r.stdout and "not in Table J-1" in r.stdout
    r = run("--help")
    assert r.returncode == 0 and "examples:" in r.stdout and "helidyn trim --speed 60kt" in r.stdout
    r = run("info", "--set", "weight=8500", "--quiet")
    assert r.returncode == 0


def test_trim_with_units_and_output(run, tmp_path):
    r = run("trim", "--speed", "60kt", "--climb", "500fpm", "--output", str(tmp_path), "--format", "json")
    assert r.returncode == 0, r.stderr
    # --format json: the document on stdout, and (no --output-format) trim.json in --output
    assert json.loads(r.stdout)["condition"] == "60.0 kt, climb 500 ft/min, altitude 0 ft"
    d = json.loads((tmp_path / "trim.json").read_text())
    assert set(d["controls_in"]) == {"lon", "col", "lat", "ped"} and d["power_hp"]["total"] > 400
    r = run("trim", "--speed", "30.87fps", "--quiet", "--output", str(tmp_path))
    assert r.returncode == 0 and (tmp_path / "trim.csv").read_text().startswith("quantity,value,unit")


def test_sweep_linearize_modes(run, tmp_path):
    r = run("sweep", "--from", "0kt", "--to", "40kt", "--step", "20kt", "--output", str(tmp_path / "s"), "--quiet")
    assert r.returncode == 0, r.stderr
    assert len((tmp_path / "s" / "sweep.csv").read_text().splitlines()) == 4
    assert (tmp_path / "s" / "sweep.png").exists()
    r = run("linearize", "--speed", "100kt", "--output", str(tmp_path / "l"), "--format", "json")
    assert r.returncode == 0 and "Mq" in json.loads(r.stdout)["derivatives"]
    r = run("linearize", "--speed", "100kt")
    assert r.returncode == 0 and "F =" in r.stdout and "Mq" in r.stdout
    d = json.loads((tmp_path / "l" / "linear_model.json").read_text())
    assert d["states"] == ["u", "w", "q", "theta", "v", "p", "phi", "r"] and len(d["F"]) == 8
    assert (tmp_path / "l" / "linear_model.mat").exists()
    r = run("modes", "--speed", "60kt", "--full")
    assert r.returncode == 0 and "Dutch roll" in r.stdout and "flapping" in r.stdout


def test_simulate(run, tmp_path):
    r = run(
        "simulate",
        "--speed",
        "60kt",
        "--duration",
        "2s",
        "--input",
        "lon=doublet,amplitude=0.3,start=0.5,width=0.5",
        "--input",
        "ped=step,amplitude=5%,start=1",
        "--output",
        str(tmp_path),
        "--plot",
        "--linear",
    )
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "simulation.csv").read_text().splitlines()
    assert len(lines) == 202 and (tmp_path / "simulation.png").exists()


def test_simulate_output_rate_columns_and_parquet(run, tmp_path):
    """--output-rate/--output-every thin the rows, --columns picks them, --format parquet writes the
    same numbers; the JSON records what was written."""
    import json

    base = ("simulate", "--speed", "60kt", "--duration", "2s", "--input", "lon=step,amplitude=0.2,start=0.5")
    assert (
        run(
            *base, "--output", str(tmp_path / "a"), "--output-rate", "10Hz", "--columns", "states,airspeed_kt"
        ).returncode
        == 0
    )
    lines = (tmp_path / "a" / "simulation.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) == 22 and header[:3] == ["t", "u", "v"] and header[-1] == "airspeed_kt" and len(header) == NX + 2
    assert [float(ln.split(",")[0]) for ln in lines[1:4]] == [0.0, 0.1, 0.2]
    meta = json.loads((tmp_path / "a" / "simulation.json").read_text())
    assert meta["rows"] == 21 and meta["output"]["every_steps"] == 10 and meta["columns"] == header
    pa = pytest.importorskip("pyarrow.parquet")
    r = run(*base, "--output", str(tmp_path / "b"), "--output-every", "10", "--format", "parquet")
    assert r.returncode == 0, r.stderr
    table = pa.read_table(tmp_path / "b" / "simulation.parquet")
    assert table.num_rows == 21 and table.column_names[0] == "t"
    a_u = [float(ln.split(",")[1]) for ln in lines[1:]]
    assert table.column("u").to_pylist() == a_u
    r = run("simulate", "--list-columns")
    assert r.returncode == 0 and "states: u, v, w" in r.stdout and "components: main_rotor_X" in r.stdout


@pytest.mark.parametrize(
    "args,msg",
    [
        (("trim", "--speed", "fast"), "--speed: cannot read 'fast'"),
        (("info", "--set", "wieght=9000"), "unknown parameter"),
        (("info", "--set", "weight=-1"), "mass.weight = -1.0: a finite number > 0"),
        (("info", "--aircraft", "nope.toml"), "no such file"),
        (("simulate", "--input", "tail=step,amplitude=1"), "control 'tail' is not one of"),
        (("simulate", "--input", "lon=wiggle"), "input kind 'wiggle'"),
        (("sweep", "--from", "0kt", "--to", "10kt", "--step", "0kt"), "--step must be > 0"),
        (
            ("sweep", "--from", "0kt", "--to", "100kt", "--step", "1e-9kt"),
            "--step 1e-9kt: 100000000001 points from 0kt to 100kt; at most 10001 allowed",
        ),
        (
            ("sweep", "--from", "0kt", "--to", "100kt", "--step", "1e-320kt"),
            "--step 1e-320kt: more than 1e18 points from 0kt to 100kt; at most 10001 allowed",
        ),
        (("simulate", "--input", "lon="), "no input kind after lon="),
        (("simulate", "--input", "lon=doublet,amplitude=0.5Hz,start=1,width=1"), "unit 'Hz' not allowed"),
        (("simulate", "--turbulence", "light", "--seed=-1"), "--seed -1: must be an integer >= 0"),
        (("trim", "--altitude=-30000ft"), "outside the standard atmosphere's range [-16404, 104987] ft"),
        (("simulate", "--output-rate", "30Hz"), "must divide the step rate 100 Hz into whole steps"),
        (("simulate", "--output-rate", "fast"), "--output-rate: cannot read 'fast'"),
        (("simulate", "--output-every", "0"), "--output-every 0: must be an integer >= 1"),
        (("simulate", "--columns", "t,speed"), "--columns: columns: unknown column 'speed'"),
        (("simulate", "--output-every", "2", "--output-rate", "10Hz"), "not both"),
        (("trim", "--inflow", "foo"), "--inflow foo: allowed uniform, pitt-peters"),
        (("trim", "--rotor-model", "foo"), "--rotor-model foo: allowed tip-path-plane, blade-element"),
        (
            ("info", "--set", "main_rotor.rotor_model=foo"),
            "main_rotor.rotor_model = 'foo': one of 'tip-path-plane', 'blade-element'",
        ),
        (("info", "--set", "main_rotor.inflow=foo"), "main_rotor.inflow = 'foo': one of 'uniform', 'pitt-peters'"),
    ],
)
def test_bad_arguments_give_one_clear_line(run, args, msg):
    r = run(*args)
    assert r.returncode == 2
    assert msg in r.stderr
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith("helidyn: compiling")]
    assert "Traceback" not in r.stderr and len(lines) == 1


def test_inflow_option(run):
    """``helidyn trim --speed 100kt --inflow pitt-peters`` (issue 23): the dynamic inflow trims, with the
    power of the uniform inflow (no hub moment, so no induced power from the gradients) and more left
    lateral cyclic (the lateral flapping of the skewed wake's fore-aft gradient)."""
    r = run("trim", "--speed", "100kt", "--inflow", "pitt-peters", "--format", "json")
    assert r.returncode == 0, r.stderr
    pp = json.loads(r.stdout)
    uni = json.loads(run("trim", "--speed", "100kt", "--format", "json").stdout)
    assert pp["power_hp"]["total"] == pytest.approx(uni["power_hp"]["total"], rel=1e-9)
    assert pp["controls_in"]["lat"] < uni["controls_in"]["lat"] - 0.1
    r = run("modes", "--speed", "60kt", "--full", "--inflow", "pitt-peters")
    assert r.returncode == 0 and "inflow (uniform)" in r.stdout and "inflow (gradients)" in r.stdout


def test_rotor_model_option(run):
    """``helidyn trim --speed 100kt --rotor-model blade-element`` (issue 23): the blade-element rotor
    trims; the airfoil table's lower profile drag lowers the power (docs/model.md)."""
    r = run("trim", "--speed", "100kt", "--rotor-model", "blade-element", "--format", "json")
    assert r.returncode == 0, r.stderr
    be = json.loads(r.stdout)
    tpp = json.loads(run("trim", "--speed", "100kt", "--format", "json").stdout)
    assert be["power_hp"]["total"] < tpp["power_hp"]["total"]
    assert be["controls_in"]["col"] > tpp["controls_in"]["col"]


def test_report_on_a_reduced_sweep(run, tmp_path):
    """The main job on a reduced sweep: the HTML exists, embeds its figures, and its tables agree with the API."""
    out = tmp_path / "rep"
    # --no-hq: the handling-qualities section has its own tests (integration/test_report.py, test_hq.py)
    r = run(
        "report", "--output", str(out), "--max-speed", "100kt", "--speed-step", "20kt", "--duration", "3s", "--no-hq"
    )
    assert r.returncode == 0, r.stderr
    html = (out / "report.html").read_text()
    imgs = re.findall(r"data:image/png;base64,", html)
    assert len(imgs) >= 2 + 8  # sweep, root locus, 8 responses
    from helidyn.analysis.linearize import derivative_table, linearize_6dof
    from helidyn.analysis.trim import trim
    from helidyn.config.loader import load_aircraft
    from helidyn.model.helicopter import Helicopter
    from helidyn.units import FPS_PER_KT

    tr = trim(Helicopter(load_aircraft()), airspeed=60 * FPS_PER_KT)
    d = derivative_table(linearize_6dof(tr))
    # the derivative table in the report and in the CSV equals the API's numbers
    rows = dict(
        (line.split(",")[0], float(line.split(",")[1]))
        for line in (out / "derivatives_60kt.csv").read_text().splitlines()[1:]
    )
    for k in ("Xu", "Zw", "Mq", "Lp", "Nr", "Z_col"):
        assert rows[k] == d[k][0]
        assert f"{d[k][0]:.5g}" in html
    summary = json.loads((out / "summary.json").read_text())
    api = {row["airspeed_kt"]: row for row in summary["trim"]}
    assert api[60.0]["col_in"] == pytest.approx(tr.controls_in["col"], abs=1e-12)
    assert f"{tr.controls_in['col']:.3f}" in html


def test_simulate_with_scas_turbulence_and_wind(run, tmp_path):
    r = run(
        "simulate",
        "--speed",
        "80kt",
        "--altitude",
        "500ft",
        "--duration",
        "1s",
        "--turbulence",
        "moderate",
        "--seed",
        "3",
        "--scas",
        "ah1g_example",
        "--wind",
        "15kt@270deg",
        "--wind-profile",
        "log",
        "--output",
        str(tmp_path),
        "--quiet",
    )
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "simulation.json").read_text())
    assert meta["scas"]["engaged"] and meta["turbulence"]["severity"] == "moderate"
    r = run("simulate", "--scas", "nope")
    assert r.returncode == 2 and "no such file" in r.stderr


def test_a_sweep_may_run_downwards(run, tmp_path):
    r = run("sweep", "--from", "100kt", "--to", "80kt", "--step", "10kt", "--output", str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "sweep.csv").read_text().splitlines()[1:]
    assert [round(float(row.split(",")[0])) for row in rows] == [100, 90, 80]


def test_negative_values_after_an_option(run):
    r = run("trim", "--speed", "60kt", "--climb", "-500fpm")
    assert r.returncode == 0 and "climb -500 ft/min" in r.stdout


# ----------------------------------------------------------------------------- main() in process
def test_main_returns_the_exit_code_argparse_would_give(run):
    """--help/--version return 0 and usage errors 2, as values: main() never exits the interpreter."""
    r = run("--version")
    assert r.returncode == 0 and r.stdout.startswith("helidyn ")
    r = run()
    assert r.returncode == 2 and "usage: helidyn" in r.stderr and "required" in r.stderr
    r = run("trim", "--speed")
    assert r.returncode == 2 and "expected one argument" in r.stderr
    r = run("trim", "--help")
    assert r.returncode == 0 and "--climb" in r.stdout
    r = run("study", "--help")
    assert r.returncode == 0 and "usage: helidyn study" in r.stdout
    r = run("study")
    assert r.returncode == 2 and "usage: helidyn study" in r.stderr


def test_main_can_run_again_and_leaves_the_signals_alone(run, tmp_path):
    """Two runs in one process give the same output; the SIGINT/SIGTERM handlers are restored after each."""
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    outputs = []
    for k in range(2):
        r = run("simulate", "--speed", "60kt", "--duration", "0.5s", "--output", str(tmp_path / f"r{k}"))
        assert r.returncode == 0, r.stderr
        assert {s: signal.getsignal(s) for s in before} == before
        outputs.append(
            (r.stdout.replace(str(tmp_path / f"r{k}"), "R"), (tmp_path / f"r{k}" / "simulation.csv").read_text())
        )
    assert outputs[0] == outputs[1]


# ----------------------------------------------------------------------------- real entry points
def _script():
    exe = Path(sys.executable).with_name("helidyn")
    return str(exe) if exe.exists() else shutil.which("helidyn")


@pytest.mark.subprocess
def test_installed_script_help():
    script = _script()
    if script is None:
        pytest.skip("the helidyn script is not installed (pip install -e .)")
    r = subprocess_run(script, "--help")
    assert r.returncode == 0 and "examples:" in r.stdout and "helidyn trim --speed 60kt" in r.stdout


@pytest.mark.subprocess
def test_python_m_helidyn_cli_trim():
    r = subprocess_run(sys.executable, "-m", "helidyn.cli", "trim", "--speed", "60kt", "--climb", "-500fpm")
    assert r.returncode == 0, r.stderr
    assert "climb -500 ft/min" in r.stdout


@pytest.mark.subprocess
def test_python_m_helidyn_cli_error_is_one_line():
    r = subprocess_run(sys.executable, "-m", "helidyn.cli", "info", "--set", "wieght=9000")
    assert r.returncode == 2 and "unknown parameter" in r.stderr
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith("helidyn: compiling")]
    assert "Traceback" not in r.stderr and len(lines) == 1


@pytest.mark.subprocess
def test_python_m_helidyn_version():
    r = subprocess_run(sys.executable, "-m", "helidyn", "--version")
    assert r.returncode == 0 and r.stdout.startswith("helidyn ")


# ----------------------------------------------------------------------------- what a command loads
_PROGRAM = (
    "import json, sys\n"
    "from helidyn.cli.main import program\n"
    "sys.argv = ['helidyn', *json.loads(sys.argv[1])]\n"
    "code = program()\n"
    "print('\\nMODULES ' + json.dumps(sorted(sys.modules)))\n"
    "sys.exit(code)\n"
)
HEAVY = ("scipy", "matplotlib", "pandas", "dask")


def _program_modules(cwd, *args, env=None):
    """The modules ``helidyn *args`` (the program, as the installed script runs it) has loaded at its end."""
    import os

    env = {k: v for k, v in os.environ.items() if k != "HELIDYN_NO_JIT"} | (env or {})
    r = subprocess.run(
        [sys.executable, "-c", _PROGRAM, json.dumps(args)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        stdin=subprocess.DEVNULL,
    )
    assert r.returncode == 0, r.stderr
    return set(json.loads(r.stdout.rpartition("MODULES ")[2]))


def _top(modules, names):
    return sorted(m for m in modules if m.split(".")[0] in names)


@pytest.mark.subprocess
def test_info_and_trim_load_neither_numba_nor_scipy_matplotlib_pandas_dask(tmp_path):
    """``helidyn info`` needs no model, and a trim runs the model interpreted (faster than loading numba)."""
    for args in (("info",), ("trim", "--speed", "60kt"), ("trim", "--speed", "80kt", "--bank", "30deg")):
        assert not _top(_program_modules(tmp_path, *args), HEAVY + ("numba",)), args
    # HELIDYN_NO_JIT=0 asks for the compiled model
    assert "numba" in _program_modules(tmp_path, "trim", "--speed", "60kt", env={"HELIDYN_NO_JIT": "0"})


@pytest.mark.subprocess
def test_simulate_loads_no_scipy_matplotlib_pandas_dask_beyond_what_numba_imports(tmp_path):
    """numba itself imports the top-level ``scipy`` package (a version check); nothing more of SciPy
    (numba's BLAS probe would import all of scipy.linalg: helidyn._jit._skip_blas_probe), and no plots."""
    r = subprocess.run(
        [sys.executable, "-c", "import json, sys, numba; print(json.dumps(sorted(sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
    )
    numba_alone = set(json.loads(r.stdout))
    args = ("simulate", "--speed", "60kt", "--duration", "0.2s", "--quiet")
    mods = _program_modules(tmp_path, *args, env={"HELIDYN_AOT": "0"})  # the JIT
    assert "numba" in mods
    assert not _top(mods - numba_alone, HEAVY)
    from helidyn import _jit

    aot = _jit.aot_path()
    if aot is not None and Path(aot).exists():  # on the ahead-of-time core (helidyn.aot): not even numba
        assert not _top(_program_modules(tmp_path, *args), HEAVY + ("numba",))


@pytest.mark.subprocess
def test_a_compilation_is_announced_with_its_time_and_a_cache_load_is_not(tmp_path):
    """The first run after an install compiles, and says so on stderr, with the time it took.

    Rather than compiling the whole model (a minute), the test copies the warm cache and removes the
    compiled simulation loop from it, so that ``helidyn simulate`` compiles just that entry point."""
    from helidyn import _jit

    if _jit.DISABLED or _jit.CACHE_DIR is None:
        pytest.skip("the compiled model is off")
    cache = tmp_path / "cache"
    shutil.copytree(_jit.CACHE_DIR, cache / Path(_jit.CACHE_DIR).name)
    loops = list(cache.rglob("loop.run_chunk-*.nbi"))
    assert loops, "the warm cache has no compiled loop"
    for f in loops:
        f.unlink()
    env = dict(__import__("os").environ, HELIDYN_CACHE_DIR=str(cache))
    env.pop("HELIDYN_NO_JIT", None)
    cmd = [sys.executable, "-m", "helidyn.cli", "simulate", "--speed", "60kt", "--duration", "0.2s", "--quiet"]
    first = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    lines = first.stderr.strip().splitlines()
    assert lines[0].startswith("helidyn: compiling the model for this machine"), first.stderr
    assert re.fullmatch(r"helidyn: compiling integrate\.loop\.run_chunk took \d+\.\d s", lines[1]), first.stderr
    assert "model.assembly" not in first.stderr  # the model itself came from the cache
    second = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0 and "compiling" not in second.stderr, second.stderr


# ----------------------------------------------------------------------------- honest outcomes (issue 20)
def _one_line(r):
    """The one error line of a run (compilation notices aside)."""
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith("helidyn: compiling")]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


@pytest.mark.parametrize(
    "args",
    [
        ("trim", "--speed", "60kt"),
        ("sweep", "--from", "0kt", "--to", "10kt", "--step", "10kt"),
        ("linearize", "--speed", "60kt"),
        ("modes", "--speed", "60kt"),
        ("report",),
        ("validate", "--quick"),
        ("study", "run", "example"),
    ],
    ids=lambda a: a[0] if a[0] != "study" else "study-run",
)
def test_an_output_that_cannot_be_a_directory_is_refused_before_any_work(run, tmp_path, monkeypatch, args):
    """--output DIR that is a file, lies under a file or where the system allows no files: one line naming
    the path and the reason, exit 2, and nothing computed (the model would fail the test if reached)."""

    def no_work(*a, **k):
        raise AssertionError("the command computed before checking --output")

    for target in (
        "helidyn.cli.common.helicopter",
        "helidyn.cli.commands.sweep.helicopter",
        "helidyn.cli.commands.report.helicopter",
        "helidyn.verification.record.validation_record",
        "helidyn.study.cli.run_study",
    ):
        monkeypatch.setattr(target, no_work)
    f = tmp_path / "a_file"
    f.write_text("not a directory")
    cases = [
        (f, f"--output {f}: exists and is not a directory; give a directory"),
        (f / "sub" / "dir", f"--output {f / 'sub' / 'dir'}: cannot be created: {f} is not a directory"),
    ]
    if Path("/proc/self").is_dir():
        cases.append(
            (
                "/proc/helidyn-test/x",
                "--output /proc/helidyn-test/x: cannot be created: the system does not allow files there",
            )
        )
    for path, message in cases:
        r = run(*args, "--output", str(path))
        assert r.returncode == 2, r.stderr
        assert _one_line(r) == f"helidyn: error: {message}"
    assert f.read_text() == "not a directory"


def test_an_output_directory_that_cannot_be_written_is_refused(run, tmp_path, monkeypatch):
    """As root every directory is writable whatever its mode: the refusals are simulated, once through
    access() and once through the probe file access() cannot judge (a read-only mount)."""
    import errno
    import os
    import tempfile

    ro = tmp_path / "ro"
    ro.mkdir()
    real_access, real_mkstemp = os.access, tempfile.mkstemp
    monkeypatch.setattr(os, "access", lambda p, mode, **k: False if Path(p) == ro else real_access(p, mode, **k))
    r = run("trim", "--output", str(ro))
    assert r.returncode == 2 and _one_line(r) == f"helidyn: error: --output {ro}: is not writable"
    monkeypatch.setattr(os, "access", real_access)

    def read_only(*a, dir=None, **k):
        if dir is not None and Path(dir) == ro:
            raise OSError(errno.EROFS, "Read-only file system")
        return real_mkstemp(*a, dir=dir, **k)

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    for args in (("modes",), ("sweep", "--from", "0kt", "--to", "10kt", "--step", "10kt"), ("study", "run", "example")):
        r = run(*args, "--output", str(ro))
        assert r.returncode == 2
        assert _one_line(r) == f"helidyn: error: --output {ro}: is not writable: read-only file system"
    assert list(ro.iterdir()) == []


@pytest.mark.parametrize(
    "args",
    [("trim",), ("linearize",), ("modes", "--full"), ("simulate", "--duration", "0.1s")],
    ids=lambda a: a[0],
)
def test_a_failed_trim_is_a_run_failure_exit_1(run, args):
    """The command line was fine, the helicopter cannot fly there: exit 1 (not 2), the trim's one line."""
    r = run(*args, "--speed", "300kt")
    assert r.returncode == 1
    line = _one_line(r)
    altitude = "500 ft" if args[0] == "simulate" else "0 ft"  # simulate trims above its ground at 0 ft
    assert line.startswith(f"helidyn: error: trim failed at 300.0 kt, altitude {altitude}: no equilibrium found"), line
    r = run(args[0], "--speed", "60kt", "--climb", "6000fpm")
    assert r.returncode == 1 and "power required" in _one_line(r)


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ("trim", "--speed", "5Hz"),
            "--speed: unknown speed unit 'Hz' in '5Hz'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (("trim", "--altitude", "3kt"), "--altitude: unknown length unit 'kt' in '3kt'; allowed: ft, in, m"),
        (
            ("trim", "--climb", "5deg"),
            "--climb: unknown speed unit 'deg' in '5deg'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (("trim", "--gamma", "5kt"), "--gamma: unknown angle unit 'kt' in '5kt'; allowed: rad, deg"),
        (("trim", "--sideslip", "3Hz"), "--sideslip: unknown angle unit 'Hz' in '3Hz'; allowed: rad, deg"),
        (("trim", "--heading", "5in"), "--heading: unknown angle unit 'in' in '5in'; allowed: rad, deg"),
        (("trim", "--bank", "5s"), "--bank: unknown angle unit 's' in '5s'; allowed: rad, deg"),
        (
            ("trim", "--turn-rate", "3deg"),
            "--turn-rate: unknown angular_rate unit 'deg' in '3deg'; allowed: rad/s, deg/s",
        ),
        (("trim", "--speed", "1e999kt"), "--speed: '1e999kt' is not a finite speed of at most 1e+12 in magnitude"),
        (("simulate", "--duration", "5ft"), "--duration: unknown time unit 'ft' in '5ft'; allowed: s"),
        (("simulate", "--dt", "1ft"), "--dt: unknown time unit 'ft' in '1ft'; allowed: s"),
        (("simulate", "--output-rate", "5ft"), "--output-rate: unknown frequency unit 'ft' in '5ft'; allowed: Hz, hz"),
        (
            ("simulate", "--wind", "20ft@270deg"),
            "--wind: unknown speed unit 'ft' in '20ft'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (("simulate", "--wind", "20kt@270ft"), "--wind: unknown angle unit 'ft' in '270ft'; allowed: rad, deg"),
        (
            ("simulate", "--input", "lon=step,amplitude=1,start=1Hz"),
            "--input 'lon=step,amplitude=1,start=1Hz': start='1Hz': unit 'Hz' not allowed; "
            "the unit of start is s (e.g. start=1s)",
        ),
        (
            ("simulate", "--input", "lon=pulse,amplitude=1,start=1,width=2in"),
            "--input 'lon=pulse,amplitude=1,start=1,width=2in': width='2in': unit 'in' not allowed; "
            "the unit of width is s (e.g. width=1s)",
        ),
        (
            ("simulate", "--input", "lon=sweep,amplitude=1,f0=1s,f1=2Hz,duration=5"),
            "--input 'lon=sweep,amplitude=1,f0=1s,f1=2Hz,duration=5': f0='1s': unit 's' not allowed; "
            "the unit of f0 is Hz (e.g. f0=1Hz)",
        ),
        (
            ("sweep", "--from", "0ft", "--to", "10kt", "--step", "5kt"),
            "--from: unknown speed unit 'ft' in '0ft'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (
            ("sweep", "--from", "0kt", "--to", "10s", "--step", "5kt"),
            "--to: unknown speed unit 's' in '10s'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (
            ("sweep", "--variable", "weight", "--from", "7000kt", "--to", "8000lb", "--step", "500lb"),
            "--from: unknown weight unit 'kt' in '7000kt'; allowed: lb",
        ),
        (
            ("sweep", "--variable", "cg_station", "--from", "190in", "--to", "200in", "--step", "5deg"),
            "--step: unknown length unit 'deg' in '5deg'; allowed: ft, in, m",
        ),
        (
            ("report", "--max-speed", "100ft"),
            "--max-speed: unknown speed unit 'ft' in '100ft'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (
            ("report", "--speed-step", "5s"),
            "--speed-step: unknown speed unit 's' in '5s'; allowed: fps, ft/s, kt, kts, knots, fpm, ft/min, m/s",
        ),
        (("report", "--duration", "5kt"), "--duration: unknown time unit 'kt' in '5kt'; allowed: s"),
        (("report", "--speed-step", "0kt"), "--speed-step 0kt: must be > 0"),
        (("report", "--duration", "0s"), "--duration 0s: must be > 0"),
    ],
)
def test_a_quantity_in_the_wrong_unit_is_refused(run, args, message):
    """Every quantity of the command line is read as its own kind: a frequency is not a length."""
    r = run(*args)
    assert r.returncode == 2
    assert _one_line(r) == f"helidyn: error: {message}"


@pytest.mark.parametrize(
    "value, shown, allowed",
    [
        ("1" * 400, "an integer of 400 digits", "a finite number > 0, at most 1e+12 in magnitude"),
        ("1e13", "10000000000000.0", "a finite number > 0, at most 1e+12 in magnitude"),
        ("1e999", "inf", "a finite number > 0"),
        ("inf", "inf", "a finite number > 0"),
        ("nan", "nan", "a finite number > 0"),
    ],
)
def test_huge_and_non_finite_set_values_are_refused(run, value, shown, allowed):
    r = run("info", "--set", f"weight={value}")
    assert r.returncode == 2
    assert _one_line(r) == f"helidyn: error: --set: mass.weight = {shown}: {allowed}"


def test_unreadable_aircraft_scas_and_study_files_name_the_file(run, tmp_path, monkeypatch):
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"# \xff\n")
    utf16 = tmp_path / "utf16.toml"
    utf16.write_bytes("[study]\n".encode("utf-16"))
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000)
    locked = tmp_path / "locked.toml"
    locked.write_text("[study]\n")
    real = Path.read_bytes

    def refuse(self):  # root reads any file whatever its mode: refuse this one the way the system would
        if self == locked:
            raise PermissionError(13, "Permission denied", str(self))
        return real(self)

    monkeypatch.setattr(Path, "read_bytes", refuse)
    reasons = {
        tmp_path: "file: is a directory, not a file",
        latin: "file: is not UTF-8 text (byte 0xff at offset 2); save it as UTF-8",
        utf16: "file: is UTF-16 text; save it as UTF-8",
        deep: "TOML: arrays or tables nested too deeply; at most 32 levels allowed",
        locked: "file: cannot be read: permission denied",
    }
    hints = {"--aircraft": " (built-in aircraft: ah1g, ah1g_stores, bo105)", "--scas": " (built-in SCAS: ah1g_example)"}
    for path, reason in reasons.items():
        for args, option in (
            (("info", "--aircraft", str(path)), "--aircraft"),
            (("trim", "--scas", str(path)), "--scas"),
            (("study", "run", str(path)), "study"),
        ):
            hint = {
                "--aircraft": hints["--aircraft"],
                "--scas": hints["--scas"],
                "study": " (built-in studies: example)",
            }
            more = hint[option] if path == tmp_path else ""
            r = run(*args)
            assert r.returncode == 2, (args, r.stderr)
            assert _one_line(r) == f"helidyn: error: {path}: {reason}{more}", args


def test_an_interrupted_sweep_leaves_the_same_points_in_its_csv_and_json(run, tmp_path, monkeypatch):
    """Ctrl-C while the JSON is being rewritten (the slow part of a point) used to leave it a point
    behind the CSV; now both hold every finished point and the JSON says the sweep was interrupted."""
    from helidyn.io import tables

    real = tables.write_json
    calls = []

    def interrupted_third(path, obj, **kw):
        calls.append(path)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(path, obj, **kw)

    monkeypatch.setattr(tables, "write_json", interrupted_third)
    out = tmp_path / "s"
    r = run("sweep", "--from", "0kt", "--to", "100kt", "--step", "20kt", "--output", str(out))
    assert r.returncode == 130 and r.stderr.splitlines()[-1] == "helidyn: interrupted"  # after the progress
    assert "sweep of airspeed interrupted after 3/6 points" in r.stderr  # a status line
    rows = (out / "sweep.csv").read_text().splitlines()[1:]
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["interrupted"] is True and meta["n_points"] == 3 == len(meta["points"]) == len(rows)
    assert [round(float(row.split(",")[0])) for row in rows] == [0, 20, 40]
    assert [round(p["airspeed_kt"]) for p in meta["points"]] == [0, 20, 40]
    monkeypatch.setattr(tables, "write_json", real)
    r = run("sweep", "--from", "0kt", "--to", "20kt", "--step", "20kt", "--output", str(out), "--quiet")
    assert r.returncode == 0
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["interrupted"] is False and meta["n_points"] == 2


def test_a_sweep_runs_from_100kt_down_to_hover(run, tmp_path):
    r = run("sweep", "--from", "100kt", "--to", "0kt", "--step", "50kt", "--output", str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "sweep.csv").read_text().splitlines()[1:]
    assert [round(float(row.split(",")[0])) for row in rows] == [100, 50, 0]
    assert [row.split(",")[7] for row in rows] == ["True"] * 3
    assert len(json.loads((tmp_path / "sweep.json").read_text())["points"]) == 3


def test_a_sweep_without_one_trimmed_point_is_a_run_failure(run, tmp_path):
    r = run("sweep", "--from", "300kt", "--to", "310kt", "--step", "10kt", "--output", str(tmp_path), "--quiet")
    assert r.returncode == 1
    assert _one_line(r).startswith(
        "helidyn: error: sweep of airspeed: none of the 2 points trimmed (first: trim failed"
    )
    assert len((tmp_path / "sweep.csv").read_text().splitlines()) == 3  # the failures are recorded


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ("trim", "--speed=-10kt"),
            "--speed -10kt: trim condition airspeed = -16.878098571011957 ft/s: must be >= 0 "
            "(use sideslip = 180 deg for rearward flight)",
        ),
        (
            ("trim", "--altitude=-30000ft"),
            "--altitude -30000ft: altitude -30000 ft is outside the standard atmosphere's range [-16404, 104987] ft",
        ),
        (
            ("trim", "--climb", "500fpm", "--gamma", "3deg"),
            "--climb 500fpm, --gamma 3deg: give either climb_rate or flight_path_angle, not both",
        ),
        (
            ("sweep", "--from", "0kt", "--to", "10kt", "--step", "5kt", "--turn-rate", "3deg/s", "--bank", "10deg"),
            "--turn-rate 3deg/s, --bank 10deg: give either turn_rate or bank, not both",
        ),
        (
            ("modes", "--speed", "10kt", "--climb", "1e5fpm"),
            "--climb 1e5fpm, --speed 10kt: climb rate 1667 ft/s exceeds the airspeed 16.88 ft/s: "
            "the airspeed includes the vertical component "
            "(a vertical climb or descent: airspeed 0 with the climb rate)",
        ),
        (
            ("trim", "--lateral", "wings_level", "--bank", "5deg"),
            "--lateral wings_level, --bank 5deg: a wings-level trim cannot also prescribe a bank angle",
        ),
        (("info", "--set", "BLADES=2.5"), "--set: main_rotor.blades = 2.5: an integer >= 2 and <= 12"),
        (
            ("info", "--set", "main_rotor.type=flat"),
            "--set: main_rotor.type = 'flat': one of 'teetering', 'articulated'",
        ),
        (("report", "--max-speed=-5kt"), "--max-speed -5kt: must be >= 0"),
        (("report", "--speed-step", "1e-6kt"), "--speed-step 1e-6kt: more than 1001 speeds up to 200 kt"),
        (("study", "run", "example", "--workers=-1"), "--workers -1: an integer >= 0 (0: in-process)"),
        (("study", "run", "example", "--batch-size", "0"), "--batch-size 0: an integer >= 1"),
        (("study", "run", "example", "--max-cases=-1"), "--max-cases -1: an integer >= 0"),
    ],
)
def test_errors_name_the_option_they_concern(run, tmp_path, args, message):
    r = run(*args)
    assert r.returncode == 2
    assert _one_line(r) == f"helidyn: error: {message}"
    assert not (tmp_path / "out").exists()  # refused before anything was written
