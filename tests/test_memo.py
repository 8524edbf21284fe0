"""hypergym.memo.SeededMemo: built once per key, seeded values taken, least recent out."""

import pytest

from hypergym.memo import SeededMemo


def _counting():
    calls = []

    def build(a, b=None):
        calls.append((a, b))
        return [a, b]

    return calls, build


def test_a_key_is_built_once_and_the_same_object_returned():
    calls, build = _counting()
    memo = SeededMemo(build, maxsize=4)
    first = memo(1, 2)
    assert memo(1, 2) is first
    assert memo(1.0, 2) is first  # equal keys, as functools.lru_cache has them
    assert calls == [(1, 2)] and memo.builds == 1


def test_a_seeded_value_is_taken_instead_of_building():
    calls, build = _counting()
    memo = SeededMemo(build)
    made_elsewhere = ["from", "another process"]
    memo.seed((3, 4), made_elsewhere)
    assert memo(3, 4) is made_elsewhere
    assert calls == [] and memo.builds == 0
    assert (3, 4) in memo and (5, 6) not in memo


def test_a_value_already_held_is_not_replaced_by_a_seed():
    _, build = _counting()
    memo = SeededMemo(build)
    own = memo(7, 8)
    memo.seed((7, 8), ["other"])
    assert memo(7, 8) is own


def test_the_least_recently_used_value_goes_first():
    calls, build = _counting()
    memo = SeededMemo(build, maxsize=2)
    memo(1)
    memo(2)
    memo(1)  # 2 is now the least recently used
    memo(3)
    assert (1,) in memo and (3,) in memo and (2,) not in memo and len(memo) == 2
    memo(2)
    assert calls == [(1, None), (2, None), (3, None), (2, None)]
    memo.cache_clear()
    assert (1,) not in memo and len(memo) == 0


@pytest.mark.parametrize("maxsize", [0, -1, 2.0, True, "4"])
def test_a_bad_maxsize_is_refused_by_name(maxsize):
    with pytest.raises(ValueError, match=f"maxsize={maxsize!r} must be a positive integer"):
        SeededMemo(lambda: None, maxsize=maxsize)


def test_a_seed_key_must_be_a_tuple():
    memo = SeededMemo(lambda x: x)
    with pytest.raises(TypeError, match="key=5 must be a tuple"):
        memo.seed(5, 1)  # type: ignore[arg-type]
