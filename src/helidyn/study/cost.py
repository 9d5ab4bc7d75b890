"""Rough cost of a case on the reference machine: chooses in-process vs cluster and the batch size."""

from __future__ import annotations

# Cost of one case on the project's 2-core machine (warm numba cache, bench/study_bench.py), s.
# Used only to choose in-process vs cluster and the number of cases per Dask task.
_COST_TRIM_S = 0.0015
_COST_LINEARIZE_S = 0.004  # App. I model and modes
_COST_SIM_STEP_S = 3e-5  # RK4 step on simulate()'s compiled path (no turbulence)
_COST_SIM_TURB_STEP_S = 1.3e-4  # with Dryden turbulence (stepped from Python)


def _group_index(spec, name):
    for i, g in enumerate(spec["groups"]):
        if g["name"] == name:
            return i
    raise KeyError(name)


def _estimate(g):
    t = _COST_TRIM_S
    if "linearize" in g["compute"]:
        t += _COST_LINEARIZE_S
    if "simulate" in g["compute"]:
        turb = (
            g["fixed"].get("turbulence", "off") != "off"
            or "turbulence" in g["grid"]
            or "turbulence" in ((g["random"] or {}).get("vars") or {})
        )
        step = _COST_SIM_TURB_STEP_S if turb else _COST_SIM_STEP_S
        t += step * g["simulate"]["duration"] / g["simulate"]["dt"]
    return t
