"""controllers.compare.nominals: one nominal per distinct key, shipped, taken without a build.

The flights on a shipped nominal equal the driver's own bit for bit: across processes in
``tests/test_compare_distributed.py``; here in one process, from a pickled copy.
"""

import json
import pickle

import pytest

from controllers.compare import Scenario
from controllers.compare.designs import ENTRY_LATERAL
from controllers.compare.nominals import build_nominals, nominal_key, seed_nominals
from controllers.compare.runner import _shipped
from controllers.compare.scenarios import MC_DISTURBED
from controllers.compare.units import Job, WorkUnit, fly_job, fly_units
from controllers.engine import SerialExecutor
from hypergym.trajectories.minor_circle import PROFILES

LONG = Scenario("mc-long-fast", "minor-circle", loop="long", r_bar=0.5, eps=1e-2)
LAT = Scenario("mc-lat-fast-disturbed", "minor-circle", env_kwargs=MC_DISTURBED, loop="lat",
               r_bar=0.5, eps=1e-2)
ENTRY = Scenario("shuttle-x100", "shuttle", compression=100.0)


def test_the_scenarios_of_one_nominal_share_its_key():
    assert nominal_key(LONG) == nominal_key(LAT) == (
        "minor-circle", (0.5, 1e-2, None, "generic-delta"))
    assert nominal_key(Scenario("c", "minor-circle", loop="lat", vehicle="winged-cone")) != \
        nominal_key(Scenario("d", "minor-circle", loop="lat"))
    assert nominal_key(ENTRY) == nominal_key(Scenario("s", "shuttle", compression=3.0)) == (
        "entry", ("shuttle",))  # the memo keeps the profile uncompressed
    assert nominal_key(Scenario("e", ENTRY_LATERAL, compression=2, loop="lat")) == (
        "entry-lateral", (2.0,))


def test_a_nominal_is_the_memos_object_with_each_scenarios_steps():
    nom = build_nominals([LONG, LAT])
    assert nom.value is LONG.nominal() is LAT.nominal()
    env = LAT.make_env()
    assert nom.steps == {LONG.name: env.unwrapped.n_steps, LAT.name: env.unwrapped.n_steps}
    env.close()
    with pytest.raises(ValueError, match="do not share a nominal"):
        build_nominals([LONG, ENTRY])
    with pytest.raises(ValueError, match="at least one scenario"):
        build_nominals([])


def test_a_shipped_nominal_is_taken_and_flies_the_same_bits():
    units = tuple(WorkUnit(LAT, name, (0, 1)) for name in ("tv-lqr", "gms"))
    expected = fly_units(units)
    shipped = pickle.loads(pickle.dumps(build_nominals([LAT])))  # as a worker receives it
    assert shipped.value is not LAT.nominal()
    PROFILES.cache_clear()  # a worker that has built nothing
    builds = PROFILES.builds
    got = fly_job(Job(units, (shipped,)))
    assert PROFILES.builds == builds  # the nominal was taken, not built
    assert LAT.nominal() is shipped.value
    for e, g in zip(expected, got, strict=True):
        assert e.metrics.keys() == g.metrics.keys() == {0, 1}
        # as JSON text: every float by its shortest exact repr, NaN equal to NaN
        assert json.dumps(g.metrics, sort_keys=True) == json.dumps(e.metrics, sort_keys=True)


def test_each_nominal_is_built_once_then_its_jobs_fly_longest_first():
    circle = [Job((WorkUnit(sc, "open-loop", seeds),)) for sc, seeds in
              ((LONG, (0,)), (LAT, (0, 1, 2)), (LONG, (1, 2)))]
    entry = [Job((WorkUnit(ENTRY, "open-loop", (0, 1)),))]
    submitted = []

    def recording_submit(fn, *args):
        submitted.append((fn.__name__, args[0]))
        return SerialExecutor.submit(ex, fn, *args)

    ex = SerialExecutor()
    ex.submit = recording_submit  # type: ignore[method-assign]
    results = list(_shipped(ex, circle + entry))
    builds = [arg for name, arg in submitted if name == "build_nominals"]
    assert [[sc.name for sc in b] for b in builds] == [[LONG.name, LAT.name], [ENTRY.name]]
    flights = [arg for name, arg in submitted if name == "fly_job"]
    # the circle's jobs as its nominal came back, longest first (steps times rows); the two
    # nominals come back in either order
    assert [(j.units[0].scenario.name, j.units[0].seeds) for j in flights
            if j.units[0].scenario is not ENTRY] == [
        (LAT.name, (0, 1, 2)), (LONG.name, (1, 2)), (LONG.name, (0,))]
    assert len(flights) == 4
    assert all(len(j.nominals) == 1 and (j.nominals[0].memo, j.nominals[0].key) ==
               nominal_key(j.units[0].scenario) for j in flights)
    assert sorted((r[0].unit.scenario.name, r[0].unit.seeds) for r in results) == sorted(
        (j.units[0].scenario.name, j.units[0].seeds) for j in circle + entry)


def test_a_failed_nominal_stops_the_run_with_its_error():
    bad = Scenario("no-such-entry", "no-such-profile")
    with pytest.raises(ValueError, match="unknown profile 'no-such-profile'"):
        list(_shipped(SerialExecutor(), [Job((WorkUnit(bad, "open-loop", (0,)),))]))


def test_an_unknown_memo_is_refused_by_name():
    nom = build_nominals([LONG])
    bad = type(nom)("elsewhere", nom.key, nom.value, nom.steps)
    with pytest.raises(ValueError, match="unknown nominal memo 'elsewhere'"):
        seed_nominals([bad])
