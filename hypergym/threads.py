"""One BLAS thread for work on many small matrices.

numpy and scipy each bring their own OpenBLAS, and OpenBLAS may split even the products and
factorisations of 10 x 10 matrices over its threads. For the small matrices of this package
(2 to 17 rows: transitions, Riccati steps, gains) the threads only add their hand-over, and on
a machine whose other cores are busy they wait for each other: the matrix exponentials of a
stack of 2,000 10 x 10 matrices took 293 ms with OpenBLAS's two threads beside another job and
27 ms with one, on the 2-core development machine, and the same bits. :func:`one_blas_thread`
runs a block with a single BLAS thread and restores the earlier setting on exit. Besides the
speed it makes the numbers independent of the machine's cores where a threaded LAPACK routine
would round differently with the thread count (a large LU, such as the minor-circle nominal's
Newton step).

The limit is process-wide, not per Python thread, and does not reach a BLAS library loaded
after the first call (torch's, for instance: torch keeps its own thread count).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy  # noqa: F401  (its OpenBLAS is loaded before the controller looks)
import scipy.linalg  # noqa: F401  (and scipy's)

__all__ = ["one_blas_thread"]

_controller: Any = None


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with one thread in every BLAS library loaded (numpy's and scipy's).

    Nested uses are fine: each restores what it found. Costs about 60 us per use (the first
    use about a millisecond, to find the libraries).
    """
    global _controller
    if _controller is None:
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    with _controller.limit(limits=1, user_api="blas"):
        yield
