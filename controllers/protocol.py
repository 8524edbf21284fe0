"""The one interface every controller implements.

A controller is reset at the start of an episode with the nominal profile and a seed, then
asked for an action at each control step. GMS-scheduled, frozen-scheduled, time-varying LQR
and learned policies all implement it, so they run in the same loop and the same
environments.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Controller", "bound", "unit_command"]


@runtime_checkable
class Controller(Protocol):
    """A feedback law ``u = act(obs, t)``, for one observation or a batch.

    ``reset(profile, seed)`` starts an episode along ``profile`` (an
    :class:`~hypergym.trajectories.EntryProfile` or another nominal); ``act(obs, t)`` maps an
    environment observation (or a true state, for analysis loops) at time ``t`` (s) to the
    environment's normalised action.

    A controller may also say ``rowwise = True``: then a batch of any number of rows, at any
    times, acts row by row as the single calls would (no row depends on which block of an
    environment it was built on), and the comparison linearises it on all its samples at once
    (:func:`controllers.compare.handling.episode_gains`). Without it, a batch is taken to be
    the rows the controller was built for.
    """

    name: str

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Start an episode along ``profile`` with randomness seeded by ``seed``."""
        ...

    def act(self, obs: NDArray[np.floating[Any]], t: Any) -> NDArray[np.float32]:
        """Return the action for observation ``obs`` at time ``t`` (s).

        ``obs`` of shape ``(n_obs,)`` with a float ``t`` gives ``(m,)``; a batch ``(N, n_obs)``
        with times ``(N,)`` gives ``(N, m)``, each row what the single call would give.
        """
        ...


def bound(controller: Any, scenario: Any, env: Any) -> Any:
    """``controller`` ready to fly ``scenario`` in ``env``.

    A controller built on a scenario's nominal (one with a ``bind(scenario, env)`` method,
    such as :class:`~controllers.rl.residual.ResidualActor`) is bound to it; any other is
    returned as it is.
    """
    bind = getattr(controller, "bind", None)
    return controller if bind is None else bind(scenario, env)


def unit_command(a: Any) -> NDArray[np.float32]:
    """``a`` clipped to the normalised command range ``[-1, 1]``, as float32.

    The values are clipped in their own precision and rounded to float32 once on storing:
    what ``np.clip(a, -1.0, 1.0).astype(np.float32)`` gives, NaN kept, in two ufunc calls
    rather than through ``np.clip``'s Python wrapper (about 5 us a call, which a batched
    rollout pays at every step for every controller).
    """
    v = np.maximum(a, -1.0)
    out = np.empty(v.shape, dtype=np.float32)
    np.minimum(v, 1.0, out=out)
    return out
