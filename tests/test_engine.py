"""The executors: serial in process, a local process pool, Dask distributed (a local cluster)."""

import math
import operator

import numpy as np
import pytest

from controllers.engine import EXECUTORS, SerialExecutor, open_executor, run_units


def test_the_serial_executor_runs_at_submit_and_holds_the_exception():
    ex = SerialExecutor()
    calls = []
    ok = ex.submit(calls.append, 1)
    assert calls == [1] and ok.done() and ok.result() is None
    bad = ex.submit(math.sqrt, -1.0)
    assert bad.done()
    with pytest.raises(ValueError, match="math domain error"):
        bad.result()


def _blas_threads():
    from threadpoolctl import threadpool_info

    return [d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"]


def test_the_serial_executor_runs_with_one_blas_thread_as_the_workers_do():
    from threadpoolctl import threadpool_limits

    with threadpool_limits(2, user_api="blas"):
        inside = SerialExecutor().submit(_blas_threads).result()
        assert all(n == 2 for n in _blas_threads())  # restored after the call
    assert inside and all(n == 1 for n in inside)


def test_serial_units_come_back_one_at_a_time_in_order():
    """Each result is handed back before the next unit starts: the caller can write it to the
    cache first, so an interrupted run loses at most the unit in flight."""
    started = []

    def job(u):
        started.append(u)
        return 10 * u

    with open_executor("serial") as ex:
        results = run_units(ex, job, [1, 2, 3])
        assert next(results) == 10 and started == [1]
        assert next(results) == 20 and started == [1, 2]
        assert list(results) == [30]


def test_a_failed_unit_stops_the_run_and_the_rest_is_not_started():
    started = []

    def job(u):
        started.append(u)
        if u == 2:
            raise RuntimeError("unit 2 failed")
        return u

    with open_executor("serial") as ex, pytest.raises(RuntimeError, match="unit 2 failed"):
        list(run_units(ex, job, [1, 2, 3, 4]))
    assert started == [1, 2]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"kind": "ray"}, r"executor='ray' is not one of \['serial', 'processes', 'dask'\]"),
    ({"kind": "processes", "workers": 0}, "workers=0 must be a positive integer"),
    ({"kind": "processes", "workers": True}, "workers=True must be a positive integer"),
    ({"kind": "processes", "workers": 2.0}, "workers=2.0 must be a positive integer"),
    ({"kind": "processes", "workers": "2"}, "workers='2' must be a positive integer"),
    ({"kind": "serial", "address": "tcp://localhost:8786"}, "needs executor='dask'"),
    ({"kind": "dask", "address": ""}, "address='' must be a scheduler address"),
    ({"kind": "dask", "address": 8786}, "address=8786 must be a scheduler address"),
])
def test_bad_executor_arguments_are_refused_by_name(kwargs, message):
    kind = kwargs.pop("kind")
    with pytest.raises(ValueError, match=message), open_executor(kind, **kwargs):
        pass


def test_a_numpy_worker_count_is_accepted():
    with open_executor("serial", workers=np.int64(2)) as ex:
        assert isinstance(ex, SerialExecutor)
    assert set(EXECUTORS) == {"serial", "processes", "dask"}


@pytest.mark.parametrize("kind", ["processes", "dask"])
def test_two_workers_give_what_the_serial_executor_gives(kind):
    """A pool of 2 local processes and a local Dask cluster of 2 workers, started and stopped
    here; results come back in completion order, so they are compared as sets of pairs."""
    units = list(range(6))
    with open_executor("serial") as ex:
        serial = list(run_units(ex, math.factorial, units))
    with open_executor(kind, workers=2) as ex:
        parallel = list(run_units(ex, math.factorial, units, in_flight=3))
    assert sorted(parallel) == sorted(serial) == [math.factorial(u) for u in units]
    with open_executor(kind, workers=2) as ex, pytest.raises(TypeError):
        list(run_units(ex, operator.neg, ["a string"]))  # a failure on a worker is raised here
