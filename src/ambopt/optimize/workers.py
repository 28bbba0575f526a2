"""Local worker processes for ``--workers N``: a process pool whose workers end with
their driver and leave Ctrl-C to it.

Each worker is a fresh (spawned) interpreter with one BLAS thread (N workers with N
threads each on N cores oversubscribe and run an evaluation's small dense algebra 2-3×
slower, measured).  A worker ignores SIGINT, so that Ctrl-C in a terminal, which reaches
the whole process group, stops the driver alone and does not break the pool with a
traceback per worker; and it watches its parent, exiting within half a second of the
driver's end however the driver ends (SIGKILL included), where an orphaned worker would
otherwise finish its design and wait for work forever.  ``close`` stops the workers at
once: a design in progress is not finished, and it is not stored.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["LocalPool"]

_BLAS_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os._exit(1)


def _worker_init(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


class LocalPool:
    """A process pool of ``workers`` processes that ``renew`` replaces when it breaks."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        for var in _BLAS_VARS:  # read by the spawned workers at their NumPy import
            os.environ.setdefault(var, "1")
        self.current = self._make()

    def _make(self) -> ProcessPoolExecutor:
        ctx = multiprocessing.get_context("spawn")
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                   initializer=_worker_init, initargs=(os.getpid(),))  # fmt: skip

    def renew(self) -> ProcessPoolExecutor:
        """Stop the current pool (broken) and start a new one."""
        self._stop(self.current)
        self.current = self._make()
        return self.current

    def close(self) -> None:
        """Stop the workers now (idempotent)."""
        self._stop(self.current)

    @staticmethod
    def _stop(ex: ProcessPoolExecutor) -> None:
        procs = list((getattr(ex, "_processes", None) or {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=2.0)
            if p.is_alive():
                p.kill()
