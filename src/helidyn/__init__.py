"""helidyn: the helicopter model of NASA TM-84281 in Python.

The small public API (loaded on first use, so ``import helidyn`` stays fast)::

    from helidyn import load_helicopter, trim, linearize_6dof, linearize_full, modes, simulate
    tr = trim(load_helicopter(), airspeed=100.0)     # ft/s
"""

__version__ = "0.1.0"

_API = {
    "Helicopter": ("helidyn.model.helicopter", "Helicopter"),
    "load_helicopter": ("helidyn.api", "load_helicopter"),
    "load_aircraft": ("helidyn.config.loader", "load_aircraft"),
    "load_scas": ("helidyn.config.scas", "load_scas"),
    "trim": ("helidyn.analysis.trim", "trim"),
    "TrimCondition": ("helidyn.analysis.trim", "TrimCondition"),
    "sweep": ("helidyn.analysis.sweep", "sweep"),
    "linearize_6dof": ("helidyn.analysis.linearize", "linearize_6dof"),
    "linearize_full": ("helidyn.analysis.linearize", "linearize_full"),
    "modes": ("helidyn.analysis.modes", "modes"),
    "simulate": ("helidyn.sim.run", "simulate"),
    "batch_simulate": ("helidyn.integrate.batch", "batch_simulate"),
    "Envelope": ("helidyn.integrate.envelope", "Envelope"),
    "ControlInputs": ("helidyn.sim.inputs", "ControlInputs"),
    "DrydenTurbulence": ("helidyn.environment.turbulence", "DrydenTurbulence"),
}
__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        import importlib

        mod, attr = _API[name]
        return getattr(importlib.import_module(mod), attr)
    raise AttributeError(f"module 'helidyn' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))
