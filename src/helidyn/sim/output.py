"""Where a run's rows go: the column selection, the file (CSV or Parquet, a block at a time) and memory.

:class:`HistorySink` takes the blocks of a run (states, controls with gusts, model outputs at the
output steps), turns them into rows of the history columns (:func:`helidyn.sim.history.block`),
keeps the selected columns, writes them and, if asked, keeps them in memory.  A long run streamed
to disk holds one block at a time, so its memory does not grow with its length; its
:class:`~helidyn.sim.history.TimeHistory` then reads the file when its data is first asked for.
"""

from __future__ import annotations

import queue
import threading

import numpy as np

from helidyn.model.indices import CONTROL_NAMES, GUST_NAMES, STATE_NAMES
from helidyn.sim.history import COMPONENT_COLUMNS, OUTPUTS, block, columns

__all__ = ["COLUMN_GROUPS", "FORMATS", "HistorySink", "select_columns"]

#: names that stand for a group of columns in a column selection
COLUMN_GROUPS = {
    "all": None,
    "states": STATE_NAMES,
    "controls": tuple(f"u_{n}" for n in CONTROL_NAMES),
    "gusts": GUST_NAMES,
    "outputs": OUTPUTS,
    "commands": ("d_lon", "d_col", "d_lat", "d_ped"),
    "components": COMPONENT_COLUMNS,
}
FORMATS = ("csv", "parquet")
#: a history streamed to a file is also kept in memory up to this many values (64 MB)
IN_MEMORY_LIMIT_VALUES = 8_000_000


def select_columns(selection):
    """Column names of a selection: None or "all" for every column, else names and group names
    (:data:`COLUMN_GROUPS`) as a list or a comma-separated string; ``t`` always comes first.

    Raises ValueError naming the unknown entry and what is allowed."""
    every = columns()
    if selection is None:
        return every
    items = [s.strip() for s in selection.split(",")] if isinstance(selection, str) else list(selection)
    if not items or any(not isinstance(s, str) or not s for s in items):
        raise ValueError(f"columns {selection!r}: give column names or groups ({', '.join(COLUMN_GROUPS)})")
    chosen = ["t"]
    for s in items:
        if s in COLUMN_GROUPS:
            group = COLUMN_GROUPS[s]
            names = every if group is None else group
        elif s in every:
            names = (s,)
        else:
            raise ValueError(
                f"columns: unknown column {s!r}; use a group ({', '.join(COLUMN_GROUPS)}) "
                f"or a column name (helidyn simulate --list-columns, or docs/running.md)"
            )
        chosen += [n for n in names if n not in chosen]
    return tuple(chosen)


class HistorySink:
    """Rows of a run to a file and/or memory.

    ``names``: the selected columns; ``path``/``fmt``: the file ('csv' or 'parquet', None for no
    file); ``in_memory``: keep the rows (None: keep them unless the run, ``expected_rows`` long,
    would hold more than :data:`IN_MEMORY_LIMIT_VALUES` values and goes to a file).
    """

    def __init__(self, names, path=None, fmt="csv", in_memory=None, expected_rows=0, metadata=None):
        self.names = tuple(names)
        all_cols = columns()
        self._index = np.array([all_cols.index(n) for n in self.names])
        self._all = len(self.names) == len(all_cols)
        self.path = path
        self.rows = 0
        self.t_last = None
        if in_memory is None:
            in_memory = path is None or expected_rows * len(self.names) <= IN_MEMORY_LIMIT_VALUES
        if not in_memory and path is None:
            raise ValueError("in_memory=False needs an output file (output_dir=...)")
        self.in_memory = bool(in_memory)
        self._blocks: list[np.ndarray] = []
        self._writer = None
        if path is not None:
            from helidyn.io.tables import BlockCsvWriter, ParquetBlockWriter

            if fmt == "csv":
                self._writer = BlockCsvWriter(path, self.names)
            elif fmt == "parquet":
                self._writer = ParquetBlockWriter(path, self.names, metadata)
            else:
                raise ValueError(f"output format {fmt!r}: use one of {', '.join(FORMATS)}")
        self.fmt = fmt
        # the file is written by a thread of its own, so building and encoding a block's rows overlaps
        # computing the next (the compiled loop and the CSV encoder release the GIL); at most two
        # blocks wait, and with a file the thread also builds the rows kept in memory, in order
        self._queue: queue.Queue | None = None
        self._thread = None
        self._error: BaseException | None = None
        self._done = False
        if self._writer is not None:
            self._queue = queue.Queue(maxsize=2)
            self._thread = threading.Thread(target=self._write_blocks, name="helidyn-history-writer", daemon=True)
            self._thread.start()

    def _write_blocks(self):
        # one encoder thread while the run computes on the other core (numba's thread count is per
        # thread); the blocks left when the run has ended get every core
        try:
            from helidyn._jit import _numba

            if _numba is not None:
                _numba.set_num_threads(1)
        except Exception:  # pragma: no cover - the thread count is an optimisation only
            _numba = None
        while True:
            if self._done and _numba is not None:
                _numba.set_num_threads(_numba.config.NUMBA_NUM_THREADS)
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    rows = self._rows(*item)
                    if self.in_memory:
                        self._blocks.append(rows)
                    self._writer.write_block(rows)
                except BaseException as exc:  # reported by the next add() or by close()
                    self._error = exc

    def _raise_writer_error(self):
        if self._error is not None:
            exc, self._error = self._error, None
            raise exc

    def _rows(self, ts, xs, us, dgs):
        rows = block(ts, xs, us, dgs)
        return rows if self._all else np.ascontiguousarray(rows[:, self._index])

    def add(self, ts, xs, us, dgs):
        """Rows for the samples at times ``ts`` (states, controls with gusts, model outputs).

        The arrays may be the caller's work buffers: they are copied (to the writer thread) or used
        at once, never kept."""
        self._raise_writer_error()
        if len(ts) == 0:
            return
        if self._queue is not None:
            self._queue.put((np.array(ts), np.array(xs), np.array(us), np.array(dgs)))
        else:
            self._blocks.append(self._rows(ts, xs, us, dgs))
        self.rows += len(ts)
        self.t_last = float(ts[-1])

    def close(self):
        """Write what is queued, close the file; raises what the writer met (e.g. a full disk)."""
        if self._thread is not None:
            self._done = True
            self._queue.put(None)
            self._thread.join()
            self._thread = None
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        self._raise_writer_error()

    def data(self):
        """The rows kept in memory as a structured array (a view: no copy of the joined blocks); after
        :meth:`close` when there is a file (its thread builds them)."""
        dtype = np.dtype([(c, "f8") for c in self.names])
        if not self._blocks:
            return np.zeros(0, dtype=dtype)
        joined = np.ascontiguousarray(np.concatenate(self._blocks) if len(self._blocks) > 1 else self._blocks[0])
        return joined.view(dtype).reshape(len(joined))

    def loader(self):
        """A function that reads the history back from its file (for a run not kept in memory)."""
        path, names, fmt = self.path, self.names, self.fmt

        def load():
            return read_history_file(path, names, fmt)

        return load


def read_history_file(path, names=None, fmt=None):
    """A history file (CSV or Parquet) as a structured array of float columns."""
    fmt = fmt or ("parquet" if str(path).endswith(".parquet") else "csv")
    if fmt == "parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        names = tuple(table.column_names)
        values = np.column_stack([table.column(n).to_numpy() for n in names]) if names else np.zeros((0, 0))
    else:
        with open(path) as f:
            header = f.readline().strip().split(",")
        names = tuple(header)
        values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if values.size == 0:
            values = np.zeros((0, len(names)))
    values = np.ascontiguousarray(values, dtype=float)
    return values.view(np.dtype([(c, "f8") for c in names])).reshape(len(values))
