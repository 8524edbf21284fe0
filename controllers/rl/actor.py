"""A trained policy's deterministic actor in numpy, for fast evaluation through the envs.

:class:`NumpyActor` evaluates what SB3's ``predict(..., deterministic=True)`` returns on the
normalised observation (the Gaussian mean for PPO, the squashed mean for SAC, the actor for
TD3), with the zero-offset difference of :mod:`controllers.rl.zero_offset` where the policy
has it, in float64 rather than through torch: for one observation it is far faster, and it
acts on a batch of observations alike. It implements :class:`controllers.protocol.Controller`
(``reset``, ``act(obs, t)``) on the env's raw observations, normalising them itself.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers import jit
from controllers.protocol import unit_command
from controllers.rl.tasks import Normalizer

__all__ = ["NUMERICS", "NumpyActor", "network_layers", "tanh"]

FloatArray = NDArray[np.float64]
NUMERICS = "float64, exp-based tanh"
"""How the actor computes, hashed into a policy's fingerprint with its file
(:func:`controllers.rl.protocol.load_actor`): episodes that a comparison cached with other
arithmetic (the C library's tanh before 2026-12-22, which differs in rare last bits) are
flown again rather than mixed with new ones."""
Layer = tuple[FloatArray, FloatArray | None, Callable[[FloatArray], FloatArray] | None]


def tanh(v: FloatArray) -> FloatArray:
    """``tanh(v)`` in float64 through ``exp``: ``sign(v) (1 - e) / (1 + e)``.

    With ``e = exp(-2 |v|)`` in ``(0, 1]`` nothing overflows, and the result is odd bit for bit
    (``tanh(-v) = -tanh(v)``, zeros keep their sign). It is within 2.3e-16 of the C library's
    ``tanh`` (measured over ``[-40, 40]``; at most ``4 * 2^-52`` by its error analysis,
    ``tests/test_rl_actor.py``) and faster where numpy has no vectorised float64 ``tanh`` (it
    has one for AVX-512 only). A 2-D array is computed by a compiled loop where numba is
    installed (:func:`controllers.jit.tanh_rows`, the same operations): on an AVX2 machine,
    1.6 us on 2 rows of 64 units and 10 us on 22 (the numpy code: 5 and 14 us; numpy's
    ``tanh``: 2.3 and 20 us). The float32 command of an MLP hides the differences from the C
    library's ``tanh``, but for the rare value on a rounding boundary.

    Parameters
    ----------
    v : ndarray
        Any float64 array.

    Returns
    -------
    ndarray
        A new array of ``v``'s shape.
    """
    if jit.ENABLED and v.ndim == 2 and v.dtype == np.float64 and v.flags.c_contiguous:
        out = np.empty_like(v)
        jit.tanh_rows(v, out)  # the same operations, compiled: no numpy call per operation
        return out
    e = np.abs(v)
    e *= -2.0
    np.exp(e, out=e)
    d = e + 1.0
    np.subtract(1.0, e, out=e)
    e /= d
    return np.copysign(e, v, out=e)


def _tanh_layer(z: FloatArray) -> FloatArray:
    """:func:`tanh` of a layer's output, a new C-contiguous 2-D float64 array: in place."""
    if jit.ENABLED:
        jit.tanh_rows(z, z)  # element by element: each read before it is written
        return z
    return tanh(z)


def network_layers(module: Any) -> tuple[list[Layer], int | None]:
    """A torch MLP as numpy layers ``(W, b, activation)``, and its zero-state difference.

    Parameters
    ----------
    module : torch.nn.Module
        A ``Linear``, an activation (``Tanh``, ``ReLU``), a ``Sequential`` of them, or a
        :class:`~controllers.rl.zero_offset.ZeroStateDifference` around one.

    Returns
    -------
    layers : list
        In order; an activation applies after its layer.
    n_states : int or None
        The difference's ``n_states`` if the module (at its top) is one, else None.
    """
    import torch.nn as nn

    from controllers.rl.zero_offset import ZeroStateDifference

    acts: dict[type, Callable[[FloatArray], FloatArray]] = {
        nn.Tanh: _tanh_layer, nn.ReLU: lambda v: np.maximum(v, 0.0)}
    if isinstance(module, ZeroStateDifference):
        inner, _ = network_layers(module.net)
        return inner, module.n_states
    out: list[list[Any]] = []
    mods = list(module) if isinstance(module, nn.Sequential) else [module]
    for mod in mods:
        if isinstance(mod, nn.Linear):
            b = None if mod.bias is None else mod.bias.detach().double().numpy()
            out.append([mod.weight.detach().double().numpy(), b, None])
        elif type(mod) in acts and out:
            out[-1][2] = acts[type(mod)]
        elif isinstance(mod, nn.Sequential | ZeroStateDifference):
            raise ValueError(f"nested {type(mod).__name__} in a policy network is not supported")
        else:
            raise ValueError(f"unsupported layer {mod!r} in the policy network")
    return [(W, b, f) for W, b, f in out], None


def _run(layers: list[Layer], z: FloatArray) -> FloatArray:
    for W, b, f in layers:
        z = z @ W.T
        if b is not None:
            z += b  # in place: the product is a new array
        if f is not None:
            z = f(z)
    return z


class NumpyActor:
    """The deterministic actor of an SB3 PPO, SAC or TD3 MLP policy (module notes).

    Parameters
    ----------
    model : stable_baselines3 algorithm
        The trained model.
    normalizer : Normalizer
        The fixed normalisation it was trained with.
    name : str
        Its name in comparisons.
    """

    rowwise = True
    """Any batch acts row by row (:class:`~controllers.protocol.Controller`)."""

    def __init__(self, model: Any, normalizer: Normalizer, name: str = "learned") -> None:
        self.name = name
        self.fingerprint: str | None = None  # set by load_actor: the policy file's hash
        self.normalizer = normalizer
        self._offset = np.asarray(normalizer.offset)
        self._scale = np.asarray(normalizer.scale)
        pol = model.policy
        # (hidden part, its zero-state difference, head applied after the difference, squash)
        if hasattr(pol, "actor") and hasattr(pol.actor, "latent_pi"):  # SAC
            self._body, self._n0 = network_layers(pol.actor.latent_pi)
            self._head = network_layers(pol.actor.mu)[0]
            self._squash = True
        elif hasattr(pol, "actor"):  # TD3: mu = [difference of the layers], tanh
            mu = list(pol.actor.mu)
            self._body, self._n0 = network_layers(mu[0] if len(mu) == 2 else
                                                  type(pol.actor.mu)(*mu[:-1]))
            self._head = []
            self._squash = True
        else:  # PPO
            self._body, self._n0 = network_layers(pol.mlp_extractor.policy_net)
            self._head = network_layers(pol.action_net)[0]
            self._squash = False
        if self._n0 is not None and self._n0 != normalizer.n_states:
            raise ValueError(f"the policy differences {self._n0} state rows but the normaliser "
                             f"has {normalizer.n_states}")

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset: the actor is deterministic and memoryless."""

    def _hidden(self, z: FloatArray) -> FloatArray:
        """The hidden part of normalised observations ``z (N, n_obs)``.

        Less its zero-state value where the policy has the difference.
        """
        n0 = self._n0
        if n0 is not None and len(z) > 1 and not np.count_nonzero(z[1:, n0:] != z[0, n0:]):
            # every row has the same zero-state input (a batch at one step of the profile): its
            # hidden part once (twice for an even number of rows), subtracted from every row's.
            # BLAS rounds a row of an even number of rows as it rounds the row of the single
            # call's pair [z; z0], but the last row of an odd number through another kernel
            # that rounds differently; so the rows stay even, and the values are the same.
            z0 = z[:2 - len(z) % 2].copy()
            z0[:, :n0] = 0.0
            both = _run(self._body, np.concatenate([z, z0]))
            h = both[:len(z)] - both[len(z):len(z) + 1]
        elif n0 is not None:
            z0 = z.copy()
            z0[:, :n0] = 0.0
            both = _run(self._body, np.concatenate([z, z0]))
            h = both[:len(z)] - both[len(z):]
        else:
            h = _run(self._body, z)
        return h

    def actions(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        """Normalised actions of a batch of raw observations ``(N, n_obs) -> (N, m)``."""
        z = (np.asarray(obs, dtype=np.float64) - self._offset) / self._scale
        z = z.astype(np.float32).astype(np.float64)  # what SB3 is fed: float32
        h = self._hidden(z)
        a = _run(self._head, h)
        if self._squash:
            a = tanh(a)
        return unit_command(a)

    def act(self, obs: NDArray[Any], t: Any) -> NDArray[np.float32]:
        """Normalised command at one raw observation ``obs``, or at a batch (``t`` unused)."""
        o = np.asarray(obs)
        return self.actions(o) if o.ndim == 2 else self.actions(o[None])[0]
