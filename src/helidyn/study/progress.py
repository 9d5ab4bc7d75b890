"""Progress of a running study: :class:`ProgressInfo` and the default display on stderr."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass


@dataclass
class ProgressInfo:
    """State of a running study: counts include earlier sessions; rate and ETA this session's."""

    done: int
    failed: int
    total: int
    computed: int  # cases computed in this session
    remaining: int  # cases still to compute in this session
    elapsed_s: float
    rate: float  # cases/s in this session
    eta_s: float  # s, inf when unknown


def _fmt_s(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class ProgressPrinter:
    """Default progress display on stderr: one line rewritten in place on a terminal,
    a line every ``interval_s`` otherwise (logs, CI)."""

    def __init__(self, stream=None, interval_s=None):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.interval = interval_s if interval_s is not None else (0.2 if self.tty else 10.0)
        self._last = -math.inf
        self._shown = False

    def __call__(self, p: ProgressInfo, final=False):
        now = time.monotonic()
        if not final and now - self._last < self.interval:
            return
        self._last = now
        line = (
            f"  {p.done}/{p.total} cases done, {p.failed} failed; {p.rate:.1f} cases/s, "
            f"ETA {_fmt_s(p.eta_s) if p.remaining else '0:00'}"
        )
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K" + ("\n" if final else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self._shown = True
