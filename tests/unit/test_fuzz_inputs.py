"""Property-based fuzzing of what users write: any input gives a valid result or one clean error.

The readers of user input -- the aircraft loader (files and ``--set`` overrides), the quantity parser
(``60kt``), the written pilot inputs (``lon=doublet,...``) and the study loader -- are given arbitrary
and mutated input by Hypothesis.  Each must either return a valid result or raise its own error (a
ValueError subclass: ConfigError, ScasError, StudyError, CliError) whose message is one line and names
no Python exception class; any other exception (OverflowError, RecursionError, KeyError, TypeError ...)
is a bug.  The runs are bounded and derandomised (the same examples every time): a few seconds each.
"""

from __future__ import annotations

import builtins
import math
import os
import re
import tempfile
import tomllib
from importlib import resources
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helidyn.config.loader import Aircraft, ConfigError, load_aircraft
from helidyn.config.schema import ALIASES, all_params
from helidyn.units import _QUANTITY_UNITS, parse_quantity

FUZZ = settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
BUILTIN_TEXT = resources.files("helidyn.config").joinpath("data", "ah1g.toml").read_text()
STUDY_TEXT = resources.files("helidyn.config").joinpath("data", "example_study.toml").read_text()
TRAVEL = {"lon": 10.0, "col": 9.0, "lat": 10.0, "ped": 5.4}
#: the names of Python's exception classes, which a message for a user must never contain
EXCEPTION_NAMES = sorted(
    n for n, v in vars(builtins).items() if isinstance(v, type) and issubclass(v, BaseException)
) + ["Traceback"]
PARAMETER_NAMES = (
    [f"{s}.{p.key}" for s, p in all_params()] + list(ALIASES) + [p.mnemonic for _, p in all_params() if p.mnemonic]
)
#: values that have broken readers before: huge, tiny, non-finite, wrong types, deep nesting
NASTY_TOML = [
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e-320",
    "0",
    "-0.0",
    "-1",
    "1" + "0" * 400,
    '""',
    '"1e999"',
    "true",
    "[]",
    "{}",
    "[[[[[[[[1]]]]]]]]",
    "[1, 2, 3, 4]",
    "[1e300, 0, 0, 0]",
    '"teetering"',
    "{ value = 1e999 }",
    '{ value = "x" }',
    "{ unit = 'ft' }",
    "9223372036854775808",
    "-9223372036854775809",
]
TOMLISH = st.text(alphabet="[]{}=\"'.,\n #abcxyz_019-+eE\\\t", max_size=200)


def _assert_clean(exc: BaseException, given_text: str = "") -> None:
    """A message fit for a user: non-empty, one line, no exception class name it was not given."""
    assert isinstance(exc, ValueError), f"{type(exc).__name__}: {exc}"
    msg = str(exc)
    assert msg and "\n" not in msg and "\r" not in msg, repr(msg)
    named = [n for n in EXCEPTION_NAMES if re.search(rf"\b{n}\b", msg) and n not in given_text]
    assert not named, f"{named} in {msg!r}"


@pytest.fixture(scope="module")
def workdir():
    """A scratch directory for the files the examples are written to (and a harmless cwd for CSV paths)."""
    with tempfile.TemporaryDirectory(prefix="helidyn-fuzz-") as d:
        old = os.getcwd()
        os.chdir(d)
        try:
            yield Path(d)
        finally:
            os.chdir(old)


def _load_file(workdir: Path, data: bytes | str):
    p = workdir / "fuzz.toml"
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogatepass")
    p.write_bytes(data)
    try:
        ac = load_aircraft(p)
    except ConfigError as exc:
        _assert_clean(exc, data.decode("utf-8", "replace"))
        assert str(exc).startswith(f"{p}: "), str(exc)  # every file error names the file
        return None
    assert isinstance(ac, Aircraft)
    return ac


# ----------------------------------------------------------------------------- the aircraft loader
@FUZZ
@given(text=st.one_of(st.text(max_size=300), TOMLISH))
def test_aircraft_files_of_arbitrary_text(workdir, text):
    _load_file(workdir, text)


@FUZZ
@given(data=st.binary(max_size=200))
def test_aircraft_files_of_arbitrary_bytes(workdir, data):
    _load_file(workdir, data)


def _mutated(lines, edits):
    lines = list(lines)
    for index, op, token in edits:
        i = index % len(lines)
        if op == "value":
            lines[i] = re.sub(r"value = (\[[^\]]*\]|\"[^\"]*\"|[^,}]+)", f"value = {token}", lines[i], count=1)
        elif op == "bare":
            lines[i] = re.sub(r"=.*$", f"= {token}", lines[i], count=1)
        elif op == "drop":
            del lines[i]
        elif op == "repeat":
            lines.insert(i, lines[i])
        elif op == "cut":
            lines[i] = lines[i][: len(lines[i]) // 2]
        if not lines:
            lines = [""]
    return "\n".join(lines)


EDITS = st.lists(
    st.tuples(
        st.integers(0, 10_000),
        st.sampled_from(["value", "value", "value", "bare", "drop", "repeat", "cut"]),
        st.one_of(st.sampled_from(NASTY_TOML), st.floats().map(lambda x: repr(x).replace("inf", "1e999"))),
    ),
    min_size=1,
    max_size=4,
)


@FUZZ
@given(edits=EDITS)
def test_mutated_aircraft_files(workdir, edits):
    ac = _load_file(workdir, _mutated(BUILTIN_TEXT.splitlines(), edits))
    if ac is not None:  # what loads is a valid aircraft: every number finite and of a sane magnitude
        for section in ("main_rotor", "mass", "fuselage"):
            for v in vars(getattr(ac, section)).values():
                assert not isinstance(v, float) or (math.isfinite(v) and abs(v) <= 1e12)


OVERRIDE_VALUES = st.one_of(
    st.integers(),
    st.integers(min_value=10**300, max_value=10**400),
    st.floats(),
    st.text(max_size=12),
    st.booleans(),
    st.none(),
    st.lists(st.floats(), max_size=5),
    st.recursive(st.integers(), lambda c: st.lists(c, max_size=2), max_leaves=8),
)


@FUZZ
@given(
    overrides=st.dictionaries(
        st.one_of(st.sampled_from(PARAMETER_NAMES), st.text(max_size=12)), OVERRIDE_VALUES, max_size=4
    )
)
def test_arbitrary_overrides(overrides):
    try:
        ac = load_aircraft(overrides=overrides)
    except ConfigError as exc:
        _assert_clean(exc, repr(overrides))
        return
    for name in overrides:
        assert ac.get(name) is not None


@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(item=st.one_of(st.text(max_size=40), st.sampled_from(PARAMETER_NAMES).map(lambda k: k + "=")))
def test_cli_set_gives_exit_0_or_one_line_exit_2(item):
    """``helidyn info --set ITEM`` through the real command line: exit 0, or 2 with one clean line."""
    import contextlib
    import io

    from helidyn.cli.main import main

    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        code = main(["info", "--quiet", f"--set={item}"])
    lines = [ln for ln in err.getvalue().splitlines() if not ln.startswith("helidyn: compiling")]
    if code == 0:
        assert lines == []
    else:
        assert code == 2 and len(lines) == 1 and lines[0].startswith("helidyn: error: "), err.getvalue()
        named = [n for n in EXCEPTION_NAMES if re.search(rf"\b{n}\b", lines[0]) and n not in item]
        assert not named, lines[0]


# ----------------------------------------------------------------------------- quantities
KINDS = list(_QUANTITY_UNITS)
ALL_UNITS = sorted({u for units in _QUANTITY_UNITS.values() for u in units if u} | {"mph", "K", "ft/s/s", "x"})


@FUZZ
@given(
    text=st.one_of(st.text(max_size=40), st.integers(), st.floats(), st.booleans()),
    kind=st.one_of(st.sampled_from(KINDS), st.text(max_size=8)),
)
def test_parse_quantity_of_anything(text, kind):
    try:
        v = parse_quantity(text, kind)
    except ValueError as exc:
        _assert_clean(exc, str(text) + str(kind))
        return
    assert isinstance(v, float) and math.isfinite(v) and abs(v) <= 1e12


@FUZZ
@given(
    number=st.one_of(st.floats(allow_nan=False, allow_infinity=False).map(repr), st.integers().map(str)),
    unit=st.sampled_from(ALL_UNITS + [""]),
    kind=st.sampled_from(KINDS),
)
def test_parse_quantity_takes_exactly_the_units_of_its_kind(number, unit, kind):
    """A number with a unit is accepted exactly when the unit belongs to the kind (and it is not huge)."""
    text = number + unit
    try:
        v = parse_quantity(text, kind)
    except ValueError as exc:
        _assert_clean(exc, text)
        assert (
            unit not in _QUANTITY_UNITS[kind]
            or abs(float(number)) * _QUANTITY_UNITS[kind][unit] > 1e12
            or (abs(float(number)) > 1e12)
        ), str(exc)
        return
    assert unit in _QUANTITY_UNITS[kind]
    assert v == pytest.approx(float(number) * _QUANTITY_UNITS[kind][unit])


# ----------------------------------------------------------------------------- written pilot inputs
PARAMS = ["amplitude", "start", "width", "dt", "duration", "f0", "f1", "fade", "pattern", "path", "x", ""]
VALUES = st.one_of(
    st.sampled_from(["1", "0.5", "-1", "0", "1e999", "nan", "5%", "abc%", "%", "1s", "2Hz", "0.5in", "3ft", ""]),
    st.floats().map(repr),
    st.text(alphabet="0123456789.eE+-%sHzin", max_size=8),
)
WRITTEN = st.builds(
    lambda ctl, kind, params: f"{ctl}={kind}" + "".join(f",{k}={v}" for k, v in params),
    st.sampled_from(["lon", "col", "lat", "ped", "yaw", ""]),
    st.sampled_from(["step", "pulse", "doublet", "3211", "multistep", "ramp", "sweep", "csv", "wobble", "STEP"]),
    st.lists(st.tuples(st.sampled_from(PARAMS), VALUES), max_size=6),
)


@FUZZ
@given(text=st.one_of(WRITTEN, st.text(max_size=60)))
def test_written_inputs_of_anything(workdir, text):
    from helidyn.sim.inputs import Input
    from helidyn.sim.inputs.spec import parse_control_input

    try:
        ctl, inp = parse_control_input(text, TRAVEL)
    except ValueError as exc:
        _assert_clean(exc, text)
        return
    assert ctl in TRAVEL and isinstance(inp, Input)
    assert math.isfinite(inp(inp.start + 0.5))


# ----------------------------------------------------------------------------- the study loader
STUDY = tomllib.loads(STUDY_TEXT)
STUDY_KEYS = [
    ("study", "seed"),
    ("study", "aircraft"),
    ("study", "scas"),
    ("study", "rpm_mode"),
    ("study", "batch_size"),
]


def _study_edits(data, edits):
    """The example study with some values replaced (in [study], or in the first group's tables)."""
    import copy

    d = copy.deepcopy(data)
    for where, key, value in edits:
        if where == "study":
            d["study"][key] = value
        else:
            g = d["group"][0]
            table = g.setdefault(where, {}) if where in ("fixed", "grid", "random", "simulate") else g
            if isinstance(table, dict):
                table[key] = value
    return d


STUDY_VALUES = st.one_of(
    OVERRIDE_VALUES,
    st.sampled_from(["100kt", "3Hz", "1e999ft", "5ft", "nan", "inf", "none", "light", "adir", "", "."]),
    st.dictionaries(
        st.sampled_from(["start", "stop", "step", "num", "distribution", "low", "high", "values"]),
        st.one_of(st.integers(-5, 10**6), st.floats(), st.sampled_from(["uniform", "normal", "10kt", "x"])),
        max_size=4,
    ),
)
STUDY_EDITS = st.lists(
    st.tuples(
        st.sampled_from(["study", "fixed", "grid", "random", "simulate", "group"]),
        st.sampled_from(
            [
                "seed",
                "aircraft",
                "scas",
                "airspeed",
                "altitude",
                "weight",
                "turn_rate",
                "input",
                "n",
                "duration",
                "dt",
                "metrics",
                "compute",
                "keep",
                "name",
                "lateral",
                "mass.ixx",
                "WAITIC",
                "bogus",
            ]
        ),
        STUDY_VALUES,
    ),
    min_size=1,
    max_size=3,
)


@settings(max_examples=150, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
@given(edits=STUDY_EDITS)
def test_mutated_studies(workdir, edits):
    from helidyn.study import Study, StudyError, load_study

    (workdir / "adir").mkdir(exist_ok=True)
    data = _study_edits(STUDY, edits)
    try:
        st_ = load_study(data, base_dir=workdir)
    except StudyError as exc:
        _assert_clean(exc, repr(edits))
        return
    assert isinstance(st_, Study) and st_.n_cases >= 1


@FUZZ
@given(text=st.one_of(TOMLISH, st.text(max_size=200)))
def test_study_files_of_arbitrary_text(workdir, text):
    from helidyn.study import StudyError, load_study

    p = workdir / "study.toml"
    p.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_study(p)
    except StudyError as exc:
        _assert_clean(exc, text)
        assert str(exc).startswith(f"{p}: "), str(exc)
