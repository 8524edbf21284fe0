"""Whether numba compiles the optional kernels, and the decorator that does it.

numba is the optional ``fast`` extra (``make`` installs it). ``ENABLED`` is True when it
imports and ``HYPERGYM_NUMBA`` is not ``0``; :data:`njit` is then numba's (``cache=True``
writes the compiled code next to the module, so it is compiled once after an install or an
edit), and otherwise a decorator that leaves the function as it is, for the numpy code to run
instead. The kernels (:mod:`hypergym.envs.jit`, :mod:`controllers.jit`) and their callers test
``ENABLED`` of their own module, which tests can switch off.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

__all__ = ["ENABLED", "njit"]


def _plain(*args: Any, **kwargs: Any) -> Any:
    """``njit`` without numba: the function itself (with or without options)."""
    return args[0] if args and callable(args[0]) else (lambda f: f)


def _load() -> tuple[bool, Callable[..., Any]]:
    if os.environ.get("HYPERGYM_NUMBA", "1") == "0":
        return False, _plain
    try:
        from numba import njit as compiled
    except ImportError:  # pragma: no cover - numba is optional
        return False, _plain
    return True, compiled


_LOADED = _load()
ENABLED: bool = _LOADED[0]
"""Whether numba compiles the kernels (it imports and ``HYPERGYM_NUMBA`` is not ``0``)."""
njit: Callable[..., Any] = _LOADED[1]
"""numba's ``njit``, or, without it, a decorator that returns the function unchanged."""
