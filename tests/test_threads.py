"""hypergym.threads: one BLAS thread inside the block, the earlier setting restored after."""

from __future__ import annotations

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from hypergym.models.discretize import expm_stack
from hypergym.threads import one_blas_thread


def _blas_threads() -> list[int]:
    return [d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"]


def test_one_thread_inside_and_restored_after() -> None:
    with threadpool_limits(2, user_api="blas"):  # a known outer setting, even on one core
        before = _blas_threads()
        assert before and all(n == 2 for n in before)
        with one_blas_thread():
            assert all(n == 1 for n in _blas_threads())
            with one_blas_thread():  # nested: the inner exit restores the outer's limit
                pass
            assert all(n == 1 for n in _blas_threads())
        assert _blas_threads() == before


def test_restored_after_an_exception() -> None:
    with threadpool_limits(2, user_api="blas"):
        before = _blas_threads()
        with pytest.raises(RuntimeError), one_blas_thread():
            raise RuntimeError("inside")
        assert _blas_threads() == before


def test_expm_stack_same_bits_whatever_the_threads() -> None:
    """The stack exponential runs on one thread; with two outside it gives the same bits."""
    M = np.random.default_rng(3).normal(size=(200, 10, 10)) * 0.05
    with threadpool_limits(1, user_api="blas"):
        one = expm_stack(M)
    with threadpool_limits(2, user_api="blas"):
        two = expm_stack(M)
        assert all(n == 2 for n in _blas_threads())  # expm_stack left the outer setting
    assert np.array_equal(one, two)


def test_expm_stack_runs_on_one_thread(monkeypatch: pytest.MonkeyPatch) -> None:
    import hypergym.models.discretize as d

    seen: list[list[int]] = []
    inner = d._expm_stack
    monkeypatch.setattr(d, "_expm_stack", lambda M: (seen.append(_blas_threads()), inner(M))[1])
    with threadpool_limits(2, user_api="blas"):
        d.expm_stack(np.eye(3)[None] * 0.1)
    assert seen and all(n == 1 for n in seen[0])
