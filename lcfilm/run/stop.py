"""Stopping a run cleanly: SIGTERM (a batch scheduler's time limit) or SIGINT (Ctrl-C) asks the run to stop
at the next converged step, which every rank reaches together; there the run keeps everything up to it
(and a dynamic run writes a checkpoint), and its summary says ``interrupted``. A second signal stops at
once (KeyboardInterrupt), as before."""

from __future__ import annotations

import contextlib
import signal
import threading


class RunInterrupted(Exception):
    """A stop asked for by a signal, taken at a converged step."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal_name = signal_name


class ResultsUnwritable(Exception):
    """A results file that a rank could not write (a full disk, a directory removed under the run): every
    rank stops at the same step on it."""


class _Request:
    signal_name: str | None = None


REQUEST = _Request()  # this process's pending stop (set by the handlers below)


def _handler(number, frame) -> None:
    if REQUEST.signal_name is not None:
        raise KeyboardInterrupt  # the second signal: at once
    REQUEST.signal_name = signal.Signals(number).name


@contextlib.contextmanager
def stop_on_signals():
    """SIGTERM and SIGINT ask the running solve to stop at its next converged step (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {number: signal.signal(number, _handler) for number in (signal.SIGTERM, signal.SIGINT)}
    REQUEST.signal_name = None
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        REQUEST.signal_name = None


class StopObserver:
    """Last of a run's observers: after each converged step, the ranks agree on whether any was asked to stop,
    and if so a dynamic run's checkpoint is written and the run stops there."""

    def __init__(self, checkpoints=None):
        self.checkpoints = checkpoints  # a CheckpointObserver, or None

    def on_step(self, run) -> None:
        asked = next((name for name in run.problem.comm.allgather(REQUEST.signal_name or "") if name), "")
        if asked:
            if self.checkpoints is not None:
                self.checkpoints.write(run)
            raise RunInterrupted(asked)

    def close(self, run) -> None:
        pass


__all__ = ["REQUEST", "ResultsUnwritable", "RunInterrupted", "StopObserver", "stop_on_signals"]
