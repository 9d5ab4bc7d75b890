"""The documentation: the site builds, its command-line examples run, the generated reference is current.

* ``mkdocs build --strict`` succeeds (skipped when MkDocs, mkdocstrings or the Material theme is not
  installed: ``pip install -e ".[docs]"``).
* Every ``helidyn ...`` line in a fenced code block of ``docs/*.md`` runs and exits 0.  The commands of
  one page run in order in a fresh temporary directory (so ``out/...`` paths land there and a page may
  use the files an earlier command wrote); arguments naming files of the repository (``src/...``,
  ``docs/...``) are resolved against the repository root.  They run in process, through
  :func:`helidyn.cli.main.main` (the real entry points are run as subprocesses in ``test_cli.py``).
* The generated configuration reference in ``docs/configuration.md`` covers every key of the schema and
  equals what :mod:`helidyn.config.reference` renders now.
* The Bo-105 example file loads, is a hinged/hingeless rotor, documents every entry, and trims in hover
  and at 80 kt.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shlex
import subprocess
import sys
import tomllib
import traceback
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
BO105 = ROOT / "src" / "helidyn" / "config" / "data" / "bo105.toml"
REPO_PREFIXES = ("src/", "docs/", "tests/")
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})")


def _fenced_lines(text):
    """Lines inside fenced code blocks, with backslash continuations joined."""
    out, fence, buf = [], None, ""
    for line in text.splitlines():
        m = FENCE.match(line)
        if fence is None:
            if m:
                fence = m.group(2)[0] * len(m.group(2))
            continue
        if m and line.strip().startswith(fence) and not line.strip()[len(fence) :].strip():
            fence, buf = None, ""
            continue
        if line.rstrip().endswith("\\"):
            buf += line.rstrip()[:-1] + " "
            continue
        out.append(buf + line)
        buf = ""
    return out


def cli_examples(page: Path):
    """The ``helidyn`` command lines of one page, as argument lists (without the program name)."""
    cmds = []
    for line in _fenced_lines(page.read_text(encoding="utf-8")):
        s = line.strip()
        if s.startswith("$ "):
            s = s[2:]
        if s == "helidyn" or s.startswith("helidyn "):
            cmds.append(shlex.split(s, comments=True)[1:])
    return cmds


def _resolve(arg: str) -> str:
    head, sep, tail = arg.partition("=") if arg.startswith("--") else ("", "", arg)
    if tail.startswith(REPO_PREFIXES) and (ROOT / tail).exists():
        tail = str(ROOT / tail)
    return head + sep + tail


PAGES = sorted(p for p in DOCS.rglob("*.md") if cli_examples(p))


def test_the_docs_have_cli_examples():
    n = sum(len(cli_examples(p)) for p in PAGES)
    assert n >= 40, f"only {n} helidyn command lines found in fenced blocks of docs/"
    names = {p.relative_to(DOCS).as_posix() for p in PAGES}
    for page in ("quickstart.md", "howto/trim.md", "howto/simulate.md", "howto/fly.md", "configuration.md"):
        assert page in names


@pytest.mark.docs
@pytest.mark.parametrize("page", PAGES, ids=[p.relative_to(DOCS).as_posix() for p in PAGES])
def test_cli_examples_run(page, tmp_path, monkeypatch, capsys):
    from helidyn.cli.main import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    failures = []
    for args in cli_examples(page):
        argv = [_resolve(a) for a in args]
        capsys.readouterr()
        try:
            code, raised = main(argv), ""
        except Exception:  # as a process: a traceback and exit 1
            code, raised = 1, traceback.format_exc()
        out, err = capsys.readouterr()
        if code != 0:
            failures.append(f"helidyn {shlex.join(args)}\n  exit {code}: {(raised or err or out).strip()[-800:]}")
    assert not failures, f"{page.name}: {len(failures)} example(s) failed:\n" + "\n".join(failures)


def _missing_docs_tools():
    names = ("mkdocs", "mkdocstrings", "material", "mkdocs_jupyter")
    missing = [name for name in names if importlib.util.find_spec(name) is None]
    if (
        importlib.util.find_spec("mkdocstrings_handlers") is None
        or importlib.util.find_spec("mkdocstrings_handlers.python") is None
    ):
        missing.append("mkdocstrings-python")
    return missing


@pytest.mark.docs
def test_site_builds_strict(tmp_path):
    missing = _missing_docs_tools()
    if missing:
        pytest.skip(f"documentation tools not installed ({', '.join(missing)}): pip install -e '.[docs]'")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "-f",
            str(ROOT / "mkdocs.yml"),
            "-d",
            str(tmp_path / "site"),
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr[-4000:]
    for page in ("index.html", "configuration/index.html", "api/model/index.html", "howto/fly/index.html"):
        assert (tmp_path / "site" / page).is_file(), page
    tour = (tmp_path / "site" / "notebooks" / "tour" / "index.html").read_text(encoding="utf-8")
    assert "TrimResult" in tour and "image/png" in tour  # the notebook page, executed at the build
    for fig in ("body_axes.png", "rotor_azimuth.png", "stations.png"):
        assert (tmp_path / "site" / "figures" / fig).stat().st_size > 10_000, fig


def test_configuration_reference_covers_every_key():
    from helidyn.config.reference import extract_block
    from helidyn.config.schema import SECTIONS

    block = extract_block((DOCS / "configuration.md").read_text(encoding="utf-8"))
    block = block.split("### Short names")[0]  # the alias table follows the sections
    parts = re.split(r"^### `\[(\w+)\]`", block, flags=re.M)
    tables = dict(zip(parts[1::2], parts[2::2], strict=False))
    assert set(tables) == set(SECTIONS), "one table per schema section"
    for section, params in SECTIONS.items():
        rows = re.findall(r"^\| `(\w+)` \|", tables[section], flags=re.M)
        assert rows == [p.key for p in params], f"[{section}]: rows {rows}"
        for prm in params:
            if prm.mnemonic:
                assert f"`{prm.mnemonic}`" in tables[section], f"{section}.{prm.key}: mnemonic"


def test_configuration_reference_is_up_to_date():
    from helidyn.config.reference import extract_block, generated_block

    page = (DOCS / "configuration.md").read_text(encoding="utf-8")
    assert extract_block(page) == generated_block(), (
        "docs/configuration.md is out of date: run python -m helidyn.config.reference docs/configuration.md"
    )


def test_reference_renders_ranges_and_defaults():
    from helidyn.config.reference import allowed_values, default_value
    from helidyn.config.schema import lookup

    assert allowed_values(lookup("main_rotor.hinge_offset")[1]) == "[0, 0.25]"
    assert allowed_values(lookup("main_rotor.radius")[1]) == "> 0"
    assert allowed_values(lookup("main_rotor.blades")[1]) == "[2, 12], integer"
    assert allowed_values(lookup("main_rotor.type")[1]) == "`teetering` or `articulated`"
    assert default_value(lookup("main_rotor.rotation")[1]) == '`"ccw"`'
    assert default_value(lookup("mass.weight")[1]) == "required"


def _blocks(page: Path, language: str):
    return re.findall(rf"^```{language}\n(.*?)^```", page.read_text(encoding="utf-8"), flags=re.M | re.S)


def test_python_examples_compile():
    n = 0
    for page in sorted(DOCS.rglob("*.md")):
        for k, code in enumerate(_blocks(page, "python")):
            compile(code, f"{page.relative_to(DOCS)} python block {k + 1}", "exec")
            n += 1
    assert n >= 10


def test_toml_examples_are_valid():
    from helidyn.config.scas import scas_from_dict
    from helidyn.realtime.pilots import JoystickMapping

    scas = _blocks(DOCS / "howto" / "scas.md", "toml")
    mappings = _blocks(DOCS / "howto" / "fly.md", "toml")
    assert scas and mappings
    for text in scas:
        cfg = scas_from_dict(tomllib.loads(text), "docs/howto/scas.md")
        assert len(cfg.breakpoints) == 3
    for text in mappings:
        JoystickMapping.from_dict(tomllib.loads(text), "docs/howto/fly.md")


def test_bo105_documents_every_entry():
    from helidyn.config.schema import SECTIONS

    data = tomllib.loads(BO105.read_text(encoding="utf-8"))
    for section, params in SECTIONS.items():
        for prm in params:
            entry = data[section][prm.key]
            where = f"bo105.toml {section}.{prm.key}"
            assert isinstance(entry, dict), f"{where}: write a table with value, unit, symbol, name, source"
            assert entry.get("unit") == prm.unit and entry.get("symbol") and entry.get("name"), where
            assert entry.get("source") or entry.get("note"), f"{where}: no source"
            if prm.mnemonic:
                assert entry.get("mnemonic") == prm.mnemonic, where


def test_bo105_loads_and_trims():
    from helidyn.analysis.trim import trim
    from helidyn.config.loader import load_aircraft
    from helidyn.model.helicopter import Helicopter
    from helidyn.units import kt_to_fps

    ac = load_aircraft(BO105)
    mr = ac.main_rotor
    assert ac.name == "Bo-105" and mr.type == "articulated" and mr.blades == 4
    assert mr.hinge_offset > 0 and mr.flap_spring > 0
    heli = Helicopter(ac)
    for kt in (0.0, 80.0):
        res = trim(heli, airspeed=kt_to_fps(kt))
        assert res.success, res.summary()
        assert all(5.0 < v < 95.0 for v in res.controls_percent.values()), (kt, res.controls_percent)
        assert 200.0 < res.power_hp["total"] < ac.engine.power_max, (kt, res.power_hp)
