"""A per-process memo of expensive results that can also be handed results made elsewhere.

The nominals (an entry trajectory, a trimmed minor circle, the generic entry's 6-DoF
nominal) take seconds each and are memoised per process. A process pool or a cluster worker
would build each of them again in every process that meets it; with :class:`SeededMemo` the
driver has each built once, anywhere, and hands the result to the workers that need it
(:meth:`SeededMemo.seed`), which then take it instead of building their own. A seeded value
is the builder's own result, moved by pickling (arrays exactly as they were), so every number
computed from it is the same bit for bit.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["SeededMemo"]

V = TypeVar("V")


class SeededMemo(Generic[V]):
    """``build(*key)``, memoised by its arguments, least recently used first out.

    Parameters
    ----------
    build : callable
        Makes the value of a key from the key's items (positional arguments).
    maxsize : int
        Values kept at most (each nominal holds a few MB).

    Examples
    --------
    >>> squares = SeededMemo(lambda x: x * x, maxsize=4)
    >>> squares(3)
    9
    >>> squares.seed((5,), 26)  # a value made elsewhere: taken as it is
    >>> squares(5)
    26
    """

    def __init__(self, build: Callable[..., V], maxsize: int = 16) -> None:
        if not isinstance(maxsize, int) or isinstance(maxsize, bool) or maxsize < 1:
            raise ValueError(f"maxsize={maxsize!r} must be a positive integer")
        self.build = build
        self.maxsize = maxsize
        self._values: OrderedDict[tuple[Hashable, ...], V] = OrderedDict()
        self.builds = 0
        """How many values this process has built (seeded ones not counted)."""

    def __call__(self, *key: Hashable) -> V:
        """The value of ``key``: the memoised or seeded one, else built now and kept."""
        if key in self._values:
            self._values.move_to_end(key)
            return self._values[key]
        value = self.build(*key)
        self.builds += 1
        self._keep(key, value)
        return value

    def seed(self, key: tuple[Hashable, ...], value: V) -> None:
        """Keep ``value`` as the value of ``key`` unless one is already held.

        A value already held stays: it is the same result, and objects built on it keep
        pointing at it.
        """
        if not isinstance(key, tuple):
            raise TypeError(f"key={key!r} must be a tuple of the builder's arguments")
        if key in self._values:
            self._values.move_to_end(key)
            return
        self._keep(key, value)

    def __contains__(self, key: object) -> bool:
        return key in self._values

    def __len__(self) -> int:
        """How many values are held (at most ``maxsize``)."""
        return len(self._values)

    def cache_clear(self) -> None:
        """Forget every value (the next call of each key builds it again)."""
        self._values.clear()

    def _keep(self, key: tuple[Hashable, ...], value: V) -> None:
        self._values[key] = value
        while len(self._values) > self.maxsize:
            self._values.popitem(last=False)
