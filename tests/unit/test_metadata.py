"""Package metadata: the core without matplotlib, the extras, the citation of the software and the paper."""

import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_matplotlib_is_the_plot_extra_not_a_core_dependency():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = [d.split(">")[0].split("[")[0].strip().lower() for d in meta["dependencies"]]
    # shtab: shell completion, pure Python, 40 kB; setuptools: numba.pycc builds the ahead-of-time core with it
    assert names == ["numpy", "scipy", "numba", "shtab", "setuptools"]
    extras = meta["optional-dependencies"]
    assert extras["plot"] == ["matplotlib>=3.7"]
    for extra in ("test", "study"):  # the test suite and the studies' summary plots draw figures
        assert any(d.startswith("matplotlib") for d in extras[extra])
    assert meta["classifiers"] and meta["urls"]


def test_joystick_mappings_are_package_data():
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    data = pyproject["tool"]["setuptools"]["package-data"]["helidyn"]
    files = {p.name for p in (ROOT / "src/helidyn/realtime/pilots/mappings").glob("*.toml")}
    assert "realtime/pilots/mappings/*.toml" in data and len(files) == 5


def test_citation_cites_the_software_and_the_paper():
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert cff["version"] == meta["version"] and cff["license"] == "MIT"
    paper = cff["preferred-citation"]
    assert paper["title"] == "A Mathematical Model of a Single Main Rotor Helicopter for Piloted Simulation"
    assert [a["family-names"] for a in paper["authors"]] == ["Talbot", "Tinling", "Decker", "Chen"]
    assert (paper["number"], paper["year"]) == ("NASA TM-84281", 1982)
