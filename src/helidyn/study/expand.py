"""Case expansion: grids crossed with seeded random samples, in study order (see "Seeds and
determinism" in :mod:`helidyn.study`)."""

from __future__ import annotations

import dataclasses
import itertools
import zlib
from dataclasses import dataclass

import numpy as np

from helidyn.study.variables import CONDITION_DEFAULTS


@dataclass
class Case:
    """One case: its place in the study and every input value (display units, see helidyn.study)."""

    case: int
    case_id: str
    group: str
    index: int
    grid_index: int
    sample: int | None
    values: dict

    def to_dict(self):
        return dataclasses.asdict(self)


def _stream(seed, *words):
    """An independent random stream for (seed, words...): crc32 keeps it stable across runs."""
    key = [int(seed)] + [zlib.crc32(str(w).encode()) for w in words]
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(key)))


def _derived_seed(seed, group, sample):
    ss = np.random.SeedSequence([int(seed), zlib.crc32(group.encode()), zlib.crc32(b"turbulence"), int(sample)])
    return int(ss.generate_state(1, np.uint64)[0] & np.uint64(2**63 - 1))


def _draw(rng, d, n):
    kind = d["distribution"]
    if kind == "uniform":
        return [float(v) for v in rng.uniform(d["low"], d["high"], n)]
    if kind == "normal":
        return [float(v) for v in rng.normal(d["mean"], d["std"], n)]
    if kind == "triangular":
        return [float(v) for v in rng.triangular(d["low"], d["mode"], d["high"], n)]
    if kind == "integers":
        return [int(v) for v in rng.integers(d["low"], d["high"], n, endpoint=True)]
    idx = rng.choice(len(d["values"]), size=n, p=d.get("weights"))
    return [d["values"][int(i)] for i in idx]


def _expand(spec):
    cases = []
    k = 0
    for g in spec["groups"]:
        grid_vars = list(g["grid"])
        points = list(itertools.product(*(g["grid"][v] for v in grid_vars))) if grid_vars else [()]
        rnd = g["random"]
        n = rnd["n"] if rnd else 1
        samples = {v: _draw(_stream(spec["seed"], g["name"], v), d, n) for v, d in (rnd["vars"].items() if rnd else ())}
        sim = g["simulate"] is not None
        for gi, point in enumerate(points):
            for s in range(n):
                vals = dict(CONDITION_DEFAULTS)
                for v in spec["aircraft_columns"]:
                    vals[v] = g["aircraft_defaults"].get(v)
                vals.update(
                    {"input": "none", "turbulence": "off", "turbulence_seed": None}
                    if sim
                    else {"input": None, "turbulence": None, "turbulence_seed": None}
                )
                vals.update(g["fixed"])
                vals.update(zip(grid_vars, point, strict=False))
                vals.update({v: samples[v][s] for v in samples})
                if sim and vals["turbulence"] != "off" and vals["turbulence_seed"] is None:
                    vals["turbulence_seed"] = _derived_seed(spec["seed"], g["name"], s)
                idx = gi * n + s
                cases.append(Case(k, f"{g['name']}-{idx:06d}", g["name"], idx, gi, s if rnd else None, vals))
                k += 1
    return cases
