"""Tables to files: streaming CSV (every value exactly: it reads back to the same double), Parquet
blocks and JSON metadata.

Every JSON document helidyn writes is strict JSON (RFC 8259): :func:`jsonable` turns what JSON
cannot hold into what it can (a non-finite float, NaN or an infinity, becomes ``null``; NumPy
scalars and arrays become numbers and lists; anything else its ``str``), and :func:`dumps_json`
and :func:`write_json` never write ``NaN`` or ``Infinity``.

Long runs write as they go: :class:`BlockCsvWriter` and :class:`ParquetBlockWriter` write whole
blocks of a simulation history, so an interrupted run leaves a valid file up to its last block.
:func:`write_json` replaces a file atomically (a reader never sees half a document).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any


def jsonable(obj: Any) -> Any:
    """``obj`` as values strict JSON can hold: non-finite floats (NaN, +-inf) become None (``null``),
    NumPy scalars and arrays Python numbers and lists, tuples and sets lists, mapping keys strings,
    anything else its ``str``."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in obj]
    tolist = getattr(obj, "tolist", None)  # NumPy arrays and scalars
    if tolist is not None and type(obj).__module__ == "numpy":
        return jsonable(tolist())
    if isinstance(obj, complex):
        return {"real": jsonable(obj.real), "imag": jsonable(obj.imag)}
    return str(obj)


def dumps_json(obj: Any, *, indent: int | None = None) -> str:
    """``obj`` as one strict JSON document (:func:`jsonable`): no ``NaN``, no ``Infinity``."""
    return json.dumps(jsonable(obj), indent=indent, allow_nan=False)


def encode_rows(values):
    """CSV lines (no header) of a 2-D float array as ASCII bytes, each value the shortest text that
    reads back to the same double, exactly as Python's ``repr`` writes it (compiled:
    :func:`helidyn.io.csvtext.encode_block`)."""
    from helidyn.io.csvtext import encode_block

    return encode_block(values)


#: the fewest rows a thread of :func:`encode_row_parts` gets
PART_ROWS = 64


def encoder_threads() -> int:
    """Threads :func:`encode_row_parts` uses: the cores this process may use when the encoder's kernel
    is the ahead-of-time module's (serial, and it releases the GIL: :mod:`helidyn.aot`); 1 for the
    JIT's kernel (parallel itself, ``prange``) and for plain Python (the GIL)."""
    from helidyn.io import csvtext

    if type(csvtext._encode).__name__ != "builtin_function_or_method":  # a numba dispatcher or Python
        return 1
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def encode_row_parts(values, buffers=None) -> list:
    """:func:`encode_rows` of consecutive blocks of rows, one per thread of :func:`encoder_threads`,
    encoded side by side; joined in order they are :func:`encode_rows` of the whole array.

    ``buffers``: a list of ``uint8`` arrays (one per part, grown and kept in the list) to format
    into; the parts are then views of them, valid until the next call with that list.  A writer
    that keeps its list spares the system a fresh 25 bytes per value for every block (whose first
    touch cost the threads about as much as the formatting)."""
    import numpy as np

    from helidyn.io.csvtext import SLOT, encode_block

    values = np.ascontiguousarray(values, dtype=np.float64)
    rows = len(values)
    n = max(min(encoder_threads(), rows // PART_ROWS), 1)
    cuts = [b * rows // n for b in range(n + 1)]
    if buffers is not None:
        for b in range(n):
            need = (cuts[b + 1] - cuts[b]) * max(values.shape[1] * SLOT, 1)
            if b == len(buffers):
                buffers.append(np.empty(0, np.uint8))
            if buffers[b].size < need:
                buffers[b] = np.empty(need + need // 4, np.uint8)
    if n == 1:
        return [encode_block(values, buffers[0] if buffers is not None else None)]
    import threading

    parts: list = [None] * n

    def work(b):
        parts[b] = encode_block(values[cuts[b] : cuts[b + 1]], buffers[b] if buffers is not None else None)

    pool = [threading.Thread(target=work, args=(b,), name="helidyn-csv-encoder") for b in range(1, n)]
    for t in pool:
        t.start()
    work(0)
    for t in pool:
        t.join()
    if any(p is None for p in parts):  # a thread failed (no memory): the whole block in this one
        return [encode_block(values)]
    return parts


def _replace_regular_file(path: str) -> None:
    """Remove an earlier regular file at ``path`` (not a link, a device or a pipe) before it is written
    anew.  Truncating it in place, as ``open(path, "wb")`` does, makes ext4 write the new file out
    when it is closed (its ``auto_da_alloc`` guard for files rewritten in place): for a 2000 s run's
    385 MB history that close took 0.16-0.17 s here, against 0.03 s to remove the earlier file first.
    A new file is written back by the system in its own time."""
    try:
        if os.path.isfile(path) and not os.path.islink(path):
            os.unlink(path)
    except OSError:  # not ours to remove: open() reports what matters
        pass


class BlockCsvWriter:
    """A CSV file written a block of rows at a time: ``write_block(2-D float array)``, each block
    written through to the file, so the file is valid up to the last block whatever stops the
    writer.  A block the system cannot take whole (a full disk, a file-size limit) is cut back off
    the file before the error is raised: the file then ends with the last complete block."""

    def __init__(self, path: str, columns: Sequence[str]) -> None:
        self.path = str(path)
        self.columns = list(columns)
        _replace_regular_file(self.path)
        self._f = open(self.path, "wb", buffering=0)  # unbuffered: what write() took is in the file
        self._size = 0
        self._buffers: list = []  # the text's buffers, reused block after block (encode_row_parts)
        self._write((",".join(self.columns) + "\n").encode())

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        try:
            while view:
                n = self._f.write(view)
                view = view[n:]
        except OSError:
            try:
                self._f.truncate(self._size)
            finally:
                raise
        self._size += len(data)

    def write_block(self, rows) -> None:
        if len(rows):
            start = self._size
            try:
                for text in encode_row_parts(rows, self._buffers):
                    self._write(text)
            except OSError:  # whole blocks only: the parts already written go too
                self._f.truncate(start)
                self._size = start
                raise

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()


class ParquetBlockWriter:
    """A Parquet file (pyarrow) of float64 columns, a row group per block.  A Parquet file is only
    readable once closed (its footer comes last): a run stopped by a signal closes it, a killed
    process leaves an unreadable file, which is why CSV stays the default."""

    def __init__(self, path: str, columns: Sequence[str], metadata: dict | None = None) -> None:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ValueError(
                "the Parquet format needs pyarrow: pip install 'helidyn[parquet]' (or write CSV)"
            ) from None
        self._pa = pa
        self.path = str(path)
        self.columns = list(columns)
        meta = {"helidyn": dumps_json(metadata)} if metadata else None
        self._schema = pa.schema([(c, pa.float64()) for c in self.columns], metadata=meta)
        _replace_regular_file(self.path)
        self._w = pq.ParquetWriter(self.path, self._schema)

    def write_block(self, rows) -> None:
        if len(rows):
            arrays = [self._pa.array(rows[:, i]) for i in range(rows.shape[1])]
            self._w.write_table(self._pa.Table.from_arrays(arrays, schema=self._schema))

    def close(self) -> None:
        if self._w is not None:
            self._w.close()
            self._w = None


class DictCsvStream:
    """A CSV file of dict rows with fixed columns (missing keys left empty), flushed after each row;
    lines end with ``\\n``, as every CSV file helidyn writes."""

    def __init__(self, path: str, columns: Sequence[str]) -> None:
        self.path = str(path)
        self.columns = list(columns)
        self._f = open(self.path, "w", newline="")
        self._w = csv.DictWriter(self._f, fieldnames=self.columns, lineterminator="\n")
        self._w.writeheader()
        self._f.flush()

    def write(self, row: dict) -> None:
        self._w.writerow({k: row.get(k, "") for k in self.columns})
        self._f.flush()

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()


def write_dict_rows_csv(path: str, rows: Sequence[dict], columns: Sequence[str] | None = None) -> str:
    """Write dict rows (columns: those of the first row unless given); returns ``path``."""
    cols = list(columns) if columns is not None else list(rows[0])
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return str(path)


def write_json(path: str, obj: Any, *, indent: int = 1) -> str:
    """Write ``obj`` as strict JSON (:func:`dumps_json`: non-finite numbers as ``null``, other values
    JSON cannot hold as their ``str``), replacing ``path`` atomically; returns ``path``."""
    path = str(path)
    text = dumps_json(obj, indent=indent)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text + "\n")
    os.replace(tmp, path)
    return path


class SweepWriter:
    """Writes a trim sweep as it goes: ``<name>.csv`` (a row per point) and ``<name>.json`` (metadata
    and every point so far), for :func:`helidyn.analysis.sweep.sweep`'s ``on_point``.

    Parameters
    ----------
    output_dir : directory (created if missing).
    columns : the sweep's row columns (:data:`helidyn.analysis.sweep.COLUMNS`).
    variable, values : the swept variable and its values (internal units), recorded in the JSON.
    name : file stem.
    """

    def __init__(
        self, output_dir, columns: Sequence[str], variable: str, values: Sequence[float], name: str = "sweep"
    ) -> None:
        from pathlib import Path

        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        self.csv_path, self.json_path = str(out / f"{name}.csv"), str(out / f"{name}.json")
        self.variable, self.values = variable, [float(v) for v in values]
        self.rows: list[dict] = []
        self._csv = DictCsvStream(self.csv_path, columns)

    def payload(self, heli: Any, rows: list[dict] | None = None, **extra: Any) -> dict:
        """The JSON document of the sweep: metadata, ``extra`` entries and the points."""
        from helidyn import __version__

        return {
            "helidyn_version": __version__,
            "aircraft": heli.aircraft.name,
            "aircraft_source": heli.aircraft.source_file,
            "options": heli.options,
            "variable": self.variable,
            "values": self.values,
            **extra,
            "points": self.rows if rows is None else rows,
        }

    def __call__(self, row: dict, heli: Any) -> None:
        self.rows.append(row)
        self._csv.write(row)
        write_json(self.json_path, self.payload(heli))

    def close(self) -> None:
        self._csv.close()
