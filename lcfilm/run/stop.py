"""Stopping a run cleanly: SIGTERM (a batch scheduler's time limit) or SIGINT (Ctrl-C) asks the run to stop
at the next converged step, which every rank reaches together; there the run keeps everything up to it
(and a dynamic run writes a checkpoint), and its summary says ``interrupted``. At the signal itself the
results writer already says so in ``summary.json`` (``when_asked``): Open MPI 5's launcher, signalled, ends
its ranks about 0.2 s after forwarding the signal to them, before most steps converge. A second SIGINT (Ctrl-C
twice) stops at once (KeyboardInterrupt); a repeated SIGTERM does not, since a job's ranks get it twice
when a scheduler signals every process of the job and the launcher forwards it as well (Open MPI 5's
prterun does), and the scheduler's own deadline is its SIGKILL."""

from __future__ import annotations

import contextlib
import logging
import signal
import threading
from collections.abc import Callable

logger = logging.getLogger(__name__)


class RunInterrupted(Exception):
    """A stop asked for by a signal, taken at a converged step."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal_name = signal_name


class ResultsUnwritable(Exception):
    """A results file that a rank could not write (a full disk, a directory removed under the run): every
    rank stops at the same step on it."""


class _Request:
    def __init__(self):
        self.signal_name: str | None = None
        self.callbacks: list[Callable[[str], None]] = []  # called with the signal's name at the first signal


REQUEST = _Request()  # this process's pending stop (set by the handlers below)


def when_asked(callback: Callable[[str], None]) -> None:
    """Call ``callback(signal_name)`` at the first signal, from the handler: on this rank alone (no
    collectives), between two Python bytecodes of whatever the rank was doing."""
    REQUEST.callbacks.append(callback)


def forget(callback: Callable[[str], None]) -> None:
    if callback in REQUEST.callbacks:
        REQUEST.callbacks.remove(callback)


def _handler(number, frame) -> None:
    if REQUEST.signal_name is not None:
        if number == signal.SIGINT:
            raise KeyboardInterrupt  # Ctrl-C again: at once
        return  # SIGTERM again (the scheduler's and the launcher's): already stopping
    REQUEST.signal_name = signal.Signals(number).name
    for callback in list(REQUEST.callbacks):
        try:
            callback(REQUEST.signal_name)
        except Exception as error:  # noqa: BLE001 - the stop at the next step still comes; say why this did not
            logger.warning("on %s: %s: %s", REQUEST.signal_name, type(error).__name__, error)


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
        stopped_by = REQUEST.signal_name
        for number, handler in previous.items():
            signal.signal(number, handler)
        if stopped_by == "SIGTERM":
            # The launcher's forwarded copy may come while the ranks agree on their exit: the process is
            # ending on this SIGTERM already, so a repeat must not kill it before it has said so.
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        REQUEST.signal_name = None
        REQUEST.callbacks.clear()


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


__all__ = ["REQUEST", "ResultsUnwritable", "RunInterrupted", "StopObserver", "forget", "stop_on_signals",
           "when_asked"]
