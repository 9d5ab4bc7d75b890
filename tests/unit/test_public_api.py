"""The top-level API: ``import helidyn`` offers every public name lazily, ``__all__``, ``dir()`` and the
static (TYPE_CHECKING) imports agree, each name is its home module's object, and the package is typed."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import helidyn

ROOT = Path(__file__).resolve().parents[2]
INIT = ROOT / "src" / "helidyn" / "__init__.py"


def _type_checking_names():
    tree = ast.parse(INIT.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            for imp in node.body:
                assert isinstance(imp, ast.ImportFrom)
                for a in imp.names:
                    names[a.asname or a.name] = (imp.module, a.name)
    return names


def test_all_dir_and_the_static_imports_name_the_same_api():
    api = helidyn._API
    assert helidyn.__all__ == ["__version__", *api]
    assert set(helidyn.__all__) <= set(dir(helidyn))
    assert _type_checking_names() == api  # what editors and type checkers see is what loads


def test_the_everyday_names_are_there():
    for name in (
        "Helicopter",
        "load_helicopter",
        "trim",
        "TrimCondition",
        "linearize",
        "linearize_6dof",
        "linearize_full",
        "modes",
        "simulate",
        "batch_simulate",
        "ControlInputs",
        "Step",
        "Doublet",
        "DrydenTurbulence",
        "Envelope",
        "TimeHistory",
        "TrimResult",
        "LinearModel",
    ):
        assert name in helidyn.__all__, name


@pytest.mark.parametrize("name", sorted(helidyn._API))
def test_each_name_is_its_home_modules_object(name):
    module, attr = helidyn._API[name]
    assert getattr(helidyn, name) is getattr(importlib.import_module(module), attr)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="module 'helidyn' has no attribute 'trimm'"):
        helidyn.trimm  # noqa: B018


def test_import_helidyn_loads_nothing_heavy():
    code = (
        "import sys, helidyn; dir(helidyn); print(sorted(m for m in ('numpy', 'numba', 'scipy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_linearize_dispatches_and_names_the_choices():
    from helidyn.analysis.linearize import LinearizationError, linearize

    with pytest.raises(LinearizationError, match="model = 'app-i': allowed 'full', '6dof'"):
        linearize(object(), model="app-i")
    with pytest.raises(LinearizationError, match="cannot linearize <object object at .*>: give a TrimResult"):
        linearize(object())


def test_the_package_is_typed():
    assert (ROOT / "src" / "helidyn" / "py.typed").is_file()
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in data["tool"]["setuptools"]["package-data"]["helidyn"]
    extras = data["project"]["optional-dependencies"]
    assert any(r.startswith("pandas") for r in extras["pandas"])
    assert {"nbclient", "ipykernel"} <= {r.split(">")[0].split("[")[0] for r in extras["notebook"]}
