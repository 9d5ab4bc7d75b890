"""Graceful interruption of a long run: SIGINT/SIGTERM set a flag the integration loop polls."""

from __future__ import annotations

import signal


class StopFlag:
    """Turns SIGINT/SIGTERM into a graceful stop of the integration loop."""

    def __init__(self):
        self.stop = False
        self._old = {}

    def __enter__(self):
        import threading

        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handler)
        return self

    def _handler(self, signum, frame):
        self.stop = True

    def __exit__(self, *exc):
        for sig, h in self._old.items():
            signal.signal(sig, h)
        return False
