"""Counters and timing of the real-time loop (:class:`LoopStats`).

:class:`~helidyn.realtime.loop.RealtimeLoop` keeps one in ``loop.stats`` and returns it
from :meth:`~helidyn.realtime.loop.RealtimeLoop.run`; ``helidyn fly`` writes its
:meth:`LoopStats.as_dict` beside a recording (:func:`helidyn.realtime.recording.stats_path`).
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field
from typing import Any

__all__ = ["LoopStats"]


@dataclass
class LoopStats:
    """Counters and timing of a :class:`~helidyn.realtime.loop.RealtimeLoop` (times in s, from the loop's clock)."""

    frames: int = 0  #: frames processed (stepped + paused)
    steps: int = 0  #: integration steps taken
    paused_frames: int = 0  #: frames processed while paused
    deadline_misses: int = 0  #: frames that finished after their deadline (paced runs only)
    catchup_frames: int = 0  #: extra frames run back to back because the loop was behind
    dropped_frames: int = 0  #: due frames skipped by the catch-up policy
    dropped_time: float = 0.0  #: simulated time given up, s (= dropped_frames * dt)
    max_lateness: float = 0.0  #: worst start of a frame after its slot time, s
    step_time_total: float = 0.0  #: sum of integration times, s
    step_time_max: float = 0.0  #: slowest integration step, s
    frame_time_total: float = 0.0  #: sum of whole-frame work times (input + step + outputs), s
    frame_time_max: float = 0.0  #: slowest frame, s
    input_errors: int = 0  #: input-source exceptions or invalid control vectors
    #: input the source rejected, by reason (a source's ``rejected`` mapping, e.g. network
    #: packets of the wrong size or with non-finite values; the loop holds its controls)
    input_rejected: dict[str, int] = field(default_factory=dict)
    input_clamped: int = 0  #: input values the source accepted after clamping them to the travel
    recorder_errors: int = 0  #: recorder exceptions
    faults: int = 0  #: divergences, envelope stops or model exceptions (each pauses the loop)
    #: how the flight ended: completed, or the latest fault's kind (ground impact, envelope exceeded,
    #: diverged, model error); the caller sets interrupted
    outcome: str = "completed"
    resets: int = 0  #: resets applied
    sink_errors: collections.Counter = field(default_factory=collections.Counter)  #: by sink name
    last_error: str | None = None  #: text of the latest counted error of any kind

    @property
    def step_time_mean(self) -> float:
        """Mean integration time per step, s (0 before the first step)."""
        return self.step_time_total / self.steps if self.steps else 0.0

    @property
    def frame_time_mean(self) -> float:
        """Mean work time per frame, s (0 before the first frame)."""
        return self.frame_time_total / self.frames if self.frames else 0.0

    @property
    def total_sink_errors(self) -> int:
        return sum(self.sink_errors.values())

    @property
    def total_input_rejected(self) -> int:
        """Input rejected by the source, all reasons together."""
        return sum(self.input_rejected.values())

    def rejected_text(self) -> str:
        """``3 (wrong_size 2, non_finite 1)``: the rejected input, with the count of each reason."""
        n = self.total_input_rejected
        if not n:
            return "0"
        return f"{n} (" + ", ".join(f"{k} {v}" for k, v in sorted(self.input_rejected.items()) if v) + ")"

    def as_dict(self) -> dict[str, Any]:
        """Plain dict of every counter and timing (for logs and recording headers)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("sink_errors", "input_rejected")}
        d["sink_errors"] = dict(self.sink_errors)
        d["input_rejected"] = dict(self.input_rejected)
        d["input_rejected_total"] = self.total_input_rejected
        d["step_time_mean"] = self.step_time_mean
        d["frame_time_mean"] = self.frame_time_mean
        return d

    def summary(self) -> str:
        return (
            f"{self.steps} steps in {self.frames} frames ({self.paused_frames} paused); "
            f"step {1e6 * self.step_time_mean:.1f} us mean / {1e6 * self.step_time_max:.1f} us max; "
            f"frame {1e6 * self.frame_time_mean:.1f} us mean / {1e6 * self.frame_time_max:.1f} us max; "
            f"{self.deadline_misses} deadline misses, {self.catchup_frames} catch-up frames, "
            f"{self.dropped_frames} dropped ({self.dropped_time:.3f} s); "
            f"errors: input {self.input_errors}, sinks {self.total_sink_errors}, "
            f"recorder {self.recorder_errors}, faults {self.faults}; "
            f"input rejected {self.rejected_text()}, clamped {self.input_clamped}"
        )
