"""helidyn: the helicopter model of NASA TM-84281 in Python.

The public API, loaded on first use (so ``import helidyn`` stays fast)::

    from helidyn import load_helicopter, trim, linearize, modes, simulate, ControlInputs, Doublet

    heli = load_helicopter()                            # the built-in AH-1G
    tr = trim(heli, airspeed="60kt", altitude="500ft")  # TrimResult
    ms = modes(linearize(tr))                           # ModeList: named modes, slowest first
    run = simulate(tr, "6s", inputs=ControlInputs(lon=Doublet(start=1, amplitude=0.5, width=1)))
    df = run.to_dataframe("outputs")                    # indexed by t (s); df.attrs["units"]

Quantities are numbers in the paper's internal units (ft, slug, lb, s, rad) or strings with a unit
(``"60kt"``, ``"500fpm"``, ``"3deg"``, ``"2000ft"``, ``"3deg/s"``, ``"10s"``: :mod:`helidyn.quantity`).
Results give labelled views: ``to_dict()`` (keys naming their units, ``airspeed_kt``, ``theta_deg``),
``to_dataframe()`` where they are tables, a one-line repr and an HTML table in notebooks.
Every name also lives in its home module (:data:`_API` says which).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: public name -> (home module, attribute)
_API = {
    # aircraft and model
    "Helicopter": ("helidyn.model.helicopter", "Helicopter"),
    "load_helicopter": ("helidyn.api", "load_helicopter"),
    "Aircraft": ("helidyn.config.loader", "Aircraft"),
    "load_aircraft": ("helidyn.config.loader", "load_aircraft"),
    "ConfigError": ("helidyn.config.loader", "ConfigError"),
    "load_scas": ("helidyn.config.scas", "load_scas"),
    # trim and sweeps
    "trim": ("helidyn.analysis.trim", "trim"),
    "TrimCondition": ("helidyn.analysis.trim", "TrimCondition"),
    "TrimResult": ("helidyn.analysis.trim", "TrimResult"),
    "TrimError": ("helidyn.analysis.trim", "TrimError"),
    "sweep": ("helidyn.analysis.sweep", "sweep"),
    "SweepResult": ("helidyn.analysis.sweep", "SweepResult"),
    # linear models and modes
    "linearize": ("helidyn.analysis.linearize", "linearize"),
    "linearize_6dof": ("helidyn.analysis.linearize", "linearize_6dof"),
    "linearize_full": ("helidyn.analysis.linearize", "linearize_full"),
    "LinearModel": ("helidyn.analysis.linearize", "LinearModel"),
    "LinearizationError": ("helidyn.analysis.linearize", "LinearizationError"),
    "derivative_table": ("helidyn.analysis.linearize", "derivative_table"),
    "frequency_response": ("helidyn.analysis.linearize", "frequency_response"),
    "modes": ("helidyn.analysis.modes", "modes"),
    "Mode": ("helidyn.analysis.modes", "Mode"),
    "ModeList": ("helidyn.analysis.modes", "ModeList"),
    "mode_table": ("helidyn.analysis.modes", "mode_table"),
    # simulation
    "simulate": ("helidyn.sim.run", "simulate"),
    "batch_simulate": ("helidyn.integrate.batch", "batch_simulate"),
    "TimeHistory": ("helidyn.sim.history", "TimeHistory"),
    "Envelope": ("helidyn.integrate.envelope", "Envelope"),
    "ControlInputs": ("helidyn.sim.inputs", "ControlInputs"),
    "Step": ("helidyn.sim.inputs", "Step"),
    "Pulse": ("helidyn.sim.inputs", "Pulse"),
    "Doublet": ("helidyn.sim.inputs", "Doublet"),
    "MultiStep": ("helidyn.sim.inputs", "MultiStep"),
    "Ramp": ("helidyn.sim.inputs", "Ramp"),
    "Sweep": ("helidyn.sim.inputs", "Sweep"),
    "CsvInput": ("helidyn.sim.inputs", "CsvInput"),
    "engine_failure": ("helidyn.sim.inputs", "engine_failure"),
    # environment
    "DrydenTurbulence": ("helidyn.environment.turbulence", "DrydenTurbulence"),
    "WindProfile": ("helidyn.environment.wind", "WindProfile"),
    # quantities
    "Quantity": ("helidyn.quantity", "Quantity"),
    "parse_quantity": ("helidyn.units", "parse_quantity"),
}
#: the public names (a literal list, for static tools; tests check it equals ``_API``)
__all__ = [
    "__version__",
    "Helicopter",
    "load_helicopter",
    "Aircraft",
    "load_aircraft",
    "ConfigError",
    "load_scas",
    "trim",
    "TrimCondition",
    "TrimResult",
    "TrimError",
    "sweep",
    "SweepResult",
    "linearize",
    "linearize_6dof",
    "linearize_full",
    "LinearModel",
    "LinearizationError",
    "derivative_table",
    "frequency_response",
    "modes",
    "Mode",
    "ModeList",
    "mode_table",
    "simulate",
    "batch_simulate",
    "TimeHistory",
    "Envelope",
    "ControlInputs",
    "Step",
    "Pulse",
    "Doublet",
    "MultiStep",
    "Ramp",
    "Sweep",
    "CsvInput",
    "engine_failure",
    "DrydenTurbulence",
    "WindProfile",
    "Quantity",
    "parse_quantity",
]

if TYPE_CHECKING:  # what static tools and editors see; at run time the names load on first use
    from helidyn.analysis.linearize import (
        LinearizationError,
        LinearModel,
        derivative_table,
        frequency_response,
        linearize,
        linearize_6dof,
        linearize_full,
    )
    from helidyn.analysis.modes import Mode, ModeList, mode_table, modes
    from helidyn.analysis.sweep import SweepResult, sweep
    from helidyn.analysis.trim import TrimCondition, TrimError, TrimResult, trim
    from helidyn.api import load_helicopter
    from helidyn.config.loader import Aircraft, ConfigError, load_aircraft
    from helidyn.config.scas import load_scas
    from helidyn.environment.turbulence import DrydenTurbulence
    from helidyn.environment.wind import WindProfile
    from helidyn.integrate.batch import batch_simulate
    from helidyn.integrate.envelope import Envelope
    from helidyn.model.helicopter import Helicopter
    from helidyn.quantity import Quantity
    from helidyn.sim.history import TimeHistory
    from helidyn.sim.inputs import (
        ControlInputs,
        CsvInput,
        Doublet,
        MultiStep,
        Pulse,
        Ramp,
        Step,
        Sweep,
        engine_failure,
    )
    from helidyn.sim.run import simulate
    from helidyn.units import parse_quantity


def __getattr__(name: str):
    if name in _API:
        import importlib

        mod, attr = _API[name]
        return getattr(importlib.import_module(mod), attr)
    raise AttributeError(f"module 'helidyn' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
