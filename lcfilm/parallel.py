"""What every rank must agree on: work done on rank 0 alone whose error must reach the others, and the
command's exit, which all ranks take together with one code."""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable
from typing import TypeVar

from mpi4py import MPI

T = TypeVar("T")

# How long a rank that has finished waits for the others before it takes them down: they are then stuck in a
# collective that the finished rank never joins (an error raised on one rank only).
EXIT_WAIT_S = 20.0
# How much later than rank 0 the other ranks exit with a non-zero code (``ExitAgreement.leave``).
EXIT_LAG_S = 0.5


def on_rank_zero(work: Callable[[], T], comm: MPI.Comm = MPI.COMM_WORLD) -> T | None:
    """Run ``work`` on rank 0; an error it raises is raised on every rank (the others get its value None)."""
    value, error = None, None
    if comm.rank == 0:
        try:
            value = work()
        except Exception as caught:  # noqa: BLE001 - handed to every rank below
            error = caught
    if comm.size > 1:
        error = comm.bcast(error, root=0)
    if error is not None:
        raise error
    return value


class ExitAgreement:
    """Made at the command's start (collectively, on a communicator of its own so that it never meets the
    solver's collectives); ``agree(code, line)`` at its end returns the exit code every rank takes (the
    largest) and the line rank 0 prints (that of the rank with the largest code). A rank whose peers do not
    come within ``EXIT_WAIT_S`` prints its own line and aborts them all with its code."""

    def __init__(self, comm: MPI.Comm = MPI.COMM_WORLD):
        self.comm = comm.Dup() if comm.size > 1 else comm

    def agree(self, code: int, line: str | None, wait: float = EXIT_WAIT_S) -> tuple[int, str | None]:
        comm = self.comm
        if comm.size == 1:
            return code, line
        if not self._all_come(wait):
            if line:
                print(line, flush=True, file=sys.stderr)
                # Let the launcher forward the line before the abort ends the job: Open MPI 5's dropped it
                # once (Debian 13's CI: exit code 3, no line).
                time.sleep(EXIT_LAG_S)
            comm.Abort(code or 3)
        codes = comm.allgather((code, line))
        worst = max(codes, key=lambda item: item[0])
        return worst[0], worst[1]

    def leave(self, code: int) -> None:
        """Before every rank exits with ``code``: rank 0, which prints, leaves first. A launcher that sees a
        rank exit with a non-zero code ends the job at once, and Open MPI 5's then drops the output of the
        ranks still running (measured: rank 0's `lcfilm:` line lost when rank 1 exited first)."""
        comm = self.comm
        if comm.size == 1 or code == 0:
            return
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):  # a launcher that no longer reads them
                stream.flush()
        if self._all_come(EXIT_WAIT_S) and comm.rank != 0:  # every rank has printed what it prints
            time.sleep(EXIT_LAG_S)

    def _all_come(self, wait: float) -> bool:
        """A barrier that gives up after ``wait`` s (False): a peer stuck elsewhere must not hang this rank."""
        request = self.comm.Ibarrier()
        deadline = time.monotonic() + wait
        while not request.Test():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.005)
        return True
