"""Shared by the benchmark scripts: one run per process (so peak memory is its own), under mpirun."""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys


def peak_memory_mb() -> float:
    """Peak resident memory of this run, summed over its ranks (MB)."""
    from mpi4py import MPI

    return MPI.COMM_WORLD.allreduce(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, op=MPI.SUM) / 1024


def emit(row: dict) -> None:
    """Print a run's result row for the parent process (rank 0 only)."""
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        print("ROW " + json.dumps(row), flush=True)


def launch(script: str, arguments: list[str], ranks: int) -> tuple[dict | None, str]:
    """Run ``script --one ...arguments`` in a new process on ``ranks`` MPI ranks; (row, error)."""
    launcher = []
    if ranks > 1:
        launcher = [shutil.which("mpirun") or "mpirun", "--allow-run-as-root", "-n", str(ranks)]
    out = subprocess.run(launcher + [sys.executable, script, "--one", *arguments], capture_output=True, text=True)
    line = next((x for x in out.stdout.splitlines() if x.startswith("ROW ")), None)
    if line is None:
        return None, " ".join(out.stderr.strip().splitlines()[-1:])
    return json.loads(line[4:]), ""


def default_ranks(fallback: int = 1) -> int:
    return int(os.environ.get("LCFILM_BENCH_RANKS", str(fallback)))
