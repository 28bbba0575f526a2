"""Small dense algebra in one BLAS thread, within a scope.

ambopt's dense linear algebra is small (closed loops of a few hundred states, circuit
solves of a few nodes): a second BLAS thread gains little on it, and on a loaded 2-core
machine the threads of two processes oversubscribe the cores, which made the eigenvalues
of the 296-state loop 6-60x slower (0.3-1.9 s against 0.03 s with one thread).  The
worker processes of a study start with one thread (``optimize.workers``); the in-process
paths (``analyze``, the inline runner, the test suite) take this scope instead.  It is
never set at import: a caller's own BLAS setting stays untouched outside the scope.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any

__all__ = ["one_blas_thread"]


@cache
def _controller() -> Any:
    """threadpoolctl's view of the BLAS libraries, found once (None without it).

    Finding the libraries walks the process's loaded objects (about 0.4 ms); both BLAS
    builds ambopt uses, NumPy's and SciPy's, are loaded before the view is made, so it
    stays complete for later calls.
    """
    try:
        import scipy.linalg  # noqa: F401 (loads SciPy's BLAS)
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - a declared dependency
        return None
    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limit the BLAS libraries NumPy and SciPy loaded to one thread inside the block.

    Yields
    ------
    None
        Inside the block the limit holds; it is lifted on leaving it (threadpoolctl).
    """
    controller = _controller()
    if controller is None:  # pragma: no cover - a declared dependency
        yield
        return
    with controller.limit(limits=1, user_api="blas"):
        yield
