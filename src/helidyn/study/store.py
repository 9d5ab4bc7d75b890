"""Storage of a study directory: atomic JSON and Parquet writes, part files, the lock, results
and time histories (the layout is under "Output directory" in :mod:`helidyn.study`)."""

from __future__ import annotations

import json
import os
import shutil
import socket
from pathlib import Path

import numpy as np

from helidyn.study.catalogue import BOOKKEEPING_COLUMNS, FORMAT
from helidyn.study.errors import StudyError, _missing
from helidyn.study.spec import Study, _file_sha


def _need_pyarrow():
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ImportError(
            "helidyn studies write Parquet with pyarrow, which is not installed: pip install 'helidyn[study]'"
        ) from None


def _atomic_write_bytes(path: Path, data: bytes):
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _write_json(path: Path, obj):
    from helidyn.io.tables import dumps_json  # strict JSON: non-finite numbers as null

    _atomic_write_bytes(path, (dumps_json(obj, indent=1) + "\n").encode())


def _write_parquet(path: Path, table):
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(table, tmp, compression="zstd")
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _part_files(out: Path):
    d = out / "results"
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


def _completed(out: Path):
    """case_id -> (success, stage) of the rows on disk; a later part supersedes an earlier one."""
    import pyarrow.parquet as pq

    done = {}
    for p in _part_files(out):
        t = pq.read_table(p, columns=["case_id", "success", "stage"])
        for cid, ok, st in zip(
            t.column("case_id").to_pylist(),
            t.column("success").to_pylist(),
            t.column("stage").to_pylist(),
            strict=False,
        ):
            done[cid] = (ok, st)
    return done


def load_results(output_dir: str | Path, bookkeeping: bool = True):
    """All result rows of a study directory as a pyarrow Table, one row per case, in study order.

    Read from the part files, so it works on an unfinished study too.  A case computed again
    (``resume_study(retry_failed=True)``) appears once, with its latest result.
    ``bookkeeping=False`` drops :data:`BOOKKEEPING_COLUMNS` (what is left is deterministic).
    """
    _need_pyarrow()
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(output_dir)
    study = _study_of(out)
    schema = study.schema()
    parts = [pq.read_table(p, schema=schema) for p in _part_files(out)]
    if not parts:
        table = schema.empty_table()
    else:
        table = pa.concat_tables(parts)
        ids = table.column("case_id").to_pylist()
        last = {cid: i for i, cid in enumerate(ids)}
        if len(last) != len(ids):
            table = table.take(sorted(last.values()))
        table = table.sort_by([("case", "ascending")])
    if not bookkeeping:
        table = table.select([c for c in table.column_names if c not in BOOKKEEPING_COLUMNS])
    return table


def _study_of(out: Path) -> Study:
    p = out / "study.json"
    if not p.is_file():
        raise _missing(
            str(out),
            "study.json",
            "not a study output directory (no study.json); "
            "start one with run_study / helidyn study run FILE --output DIR",
        )
    d = json.loads(p.read_text())
    if d.get("spec", {}).get("format") != FORMAT:
        raise StudyError(str(p), "format", d.get("spec", {}).get("format"), f"this helidyn reads {FORMAT}")
    return Study(d["spec"], d.get("source", "<dict>"), d.get("text"))


def _check_sources(study: Study, label):
    """An aircraft or SCAS file edited since the study started would make a resumed study mix two models."""
    for g in study.spec["groups"]:
        for what in ("aircraft", "scas"):
            s = g[what]
            if s and s.get("sha256"):
                if not Path(s["source"]).is_file():
                    raise StudyError(label, f"group.{g['name']}.{what}", s["source"], "the file is gone")
                if _file_sha(s["source"]) != s["sha256"]:
                    raise StudyError(
                        label,
                        f"group.{g['name']}.{what}",
                        s["source"],
                        "the file changed since the study started; results would mix two "
                        "configurations (start a new study)",
                    )


class _Lock:
    """One writer per output directory; a lock left by a killed run (dead pid) is taken over."""

    def __init__(self, out: Path):
        self.path = out / ".lock"
        self.held = False

    def __enter__(self):
        me = f"{socket.gethostname()} {os.getpid()}"
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                try:
                    host, pid = self.path.read_text().split()
                    alive = host != socket.gethostname() or _pid_alive(int(pid))
                except (OSError, ValueError):
                    alive = False
                if alive:
                    raise StudyError(
                        str(self.path.parent),
                        "lock",
                        self.path.read_text().strip(),
                        "another run is writing this study directory (host pid); wait for it or stop it",
                    ) from None
                self.path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as f:
                f.write(me)
            self.held = True
            return self
        raise StudyError(str(self.path.parent), "lock", str(self.path), "could not take the lock")

    def __exit__(self, *exc):
        if self.held:
            self.path.unlink(missing_ok=True)
        return False


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _clear(out: Path):
    for name in ("study.json", "study.toml", "manifest.json", "results.parquet"):
        (out / name).unlink(missing_ok=True)
    for d in ("results", "histories", "summary", "summary.partial", "summary.partial.old"):
        shutil.rmtree(out / d, ignore_errors=True)


def _write_history(out: Path, row, hist, st: Study):
    import pyarrow as pa

    d = out / "histories"
    d.mkdir(exist_ok=True)
    table = pa.table({k: np.asarray(v, dtype=float) for k, v in hist.items()})
    table = table.replace_schema_metadata(
        {
            "case_id": row["case_id"],
            "study": st.name,
            "turbulence_seed": str(row.get("turbulence_seed")),
            "input": str(row.get("input")),
            "success": str(row["success"]),
            "message": row["message"],
        }
    )
    _write_parquet(d / f"{row['case_id']}.parquet", table)


def load_history(output_dir: str | Path, case_id: str) -> dict:
    """The kept time history of a case as ``{column: numpy array}`` (``t`` in s)."""
    import pyarrow.parquet as pq

    p = Path(output_dir) / "histories" / f"{case_id}.parquet"
    if not p.is_file():
        raise _missing(str(p), "history", "no time history for this case (is 'history' set in [group.simulate]?)")
    t = pq.read_table(p)
    return {n: t.column(n).to_numpy() for n in t.column_names}
