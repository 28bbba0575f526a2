"""The scoped one-BLAS-thread limit (ambopt.threads)."""

from __future__ import annotations

from threadpoolctl import threadpool_info, threadpool_limits

from ambopt.threads import one_blas_thread


def _blas_threads() -> set[int]:
    return {int(i["num_threads"]) for i in threadpool_info() if i["user_api"] == "blas"}


def test_limit_holds_inside_and_is_lifted_after():
    # the suite runs inside one_blas_thread (conftest): open a two-thread scope first so
    # that leaving the inner scope has something to restore
    with threadpool_limits(limits=2, user_api="blas"):
        outer = _blas_threads()
        with one_blas_thread():
            assert _blas_threads() == {1}
            with one_blas_thread():  # nested: the cached view of the libraries is reused
                assert _blas_threads() == {1}
            assert _blas_threads() == {1}
        assert _blas_threads() == outer
