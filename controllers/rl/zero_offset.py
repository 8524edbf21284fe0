r"""Policies whose action is zero at zero error, by construction.

A learned regulator's clean cost is dominated by what it commands at zero error: a constant
elevon offset of 0.3 deg costs several times the TV-LQR optimum over a full re-entry. These
policies remove that offset structurally. With ``g`` the network from the (normalised)
observation to the action's pre-activation, and ``z_0`` the observation with its state rows
zeroed (progress and scheduling kept),

.. math::

    \mu(z) = g(z) - g(z_0),

so ``mu(z_0) = 0`` for every point of the schedule, and the deterministic action is zero at
zero error. The exploration noise and the critics are unchanged. The normalisation must map a
zero state to a zero observation (a fixed scale without offset on the state rows,
:mod:`controllers.rl.tasks`), which a running ``VecNormalize`` does not.

The classes are drop-in ``policy`` arguments of stable-baselines3:

* :class:`ZeroOffsetPPOPolicy` (PPO, Gaussian mean);
* :class:`ZeroOffsetSACPolicy` (SAC, mean before the tanh squashing);
* :class:`ZeroOffsetTD3Policy` (TD3, the actor before its tanh).

Each takes ``n_states`` (the leading observation rows that are states) in ``policy_kwargs``.
The networks are altered before their optimisers are made, so saving and loading work as for
SB3's own policies.
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.sac.policies import Actor as SACActor
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import Actor as TD3Actor
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

__all__ = [
    "ZeroOffsetPPOPolicy",
    "ZeroOffsetSACPolicy",
    "ZeroOffsetTD3Policy",
    "ZeroStateDifference",
    "zero_state",
]


def zero_state(z: th.Tensor, n_states: int) -> th.Tensor:
    """``z`` with its first ``n_states`` rows (the states) set to zero."""
    z0 = z.clone()
    z0[..., :n_states] = 0.0
    return z0


class ZeroStateDifference(nn.Module):
    """``net(z) - net(z_0)``: zero whenever the state rows of ``z`` are zero.

    Parameters
    ----------
    net : nn.Module
        The network, from features (the flattened observation) to an output.
    n_states : int
        Leading feature rows that are states.
    """

    def __init__(self, net: nn.Module, n_states: int) -> None:
        super().__init__()
        if int(n_states) != n_states or n_states < 1:
            raise ValueError(f"n_states must be a positive integer, got {n_states!r}")
        self.net = net
        self.n_states = int(n_states)

    def forward(self, z: th.Tensor) -> th.Tensor:
        """The difference, one pass over ``z`` and ``z_0`` stacked."""
        both = self.net(th.cat([z, zero_state(z, self.n_states)], dim=0))
        a, b = th.split(both, z.shape[0], dim=0)
        return a - b


def _pop_states(kwargs: dict[str, Any]) -> int:
    if "n_states" not in kwargs:
        raise ValueError("a zero-offset policy needs policy_kwargs['n_states'] (the leading "
                         "observation rows that are states)")
    return int(kwargs.pop("n_states"))


class ZeroOffsetPPOPolicy(ActorCriticPolicy):
    """PPO's actor-critic with a Gaussian mean zero at zero error (module notes).

    The actor's hidden layers become a :class:`ZeroStateDifference` and the action layer
    loses its bias, so the mean is ``W (h(z) - h(z_0))``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.n_states = _pop_states(kwargs)
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        extractor: Any = self.mlp_extractor
        extractor.policy_net = ZeroStateDifference(extractor.policy_net, self.n_states)
        old = self.action_net
        assert isinstance(old, nn.Linear)
        self.action_net = nn.Linear(old.in_features, old.out_features, bias=False)
        if self.ortho_init:
            nn.init.orthogonal_(self.action_net.weight, gain=0.01)
        make: Any = self.optimizer_class
        self.optimizer = make(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_states"] = self.n_states
        return data


def _zero_offset_sac_actor(actor: SACActor, n_states: int) -> SACActor:
    target: Any = actor
    target.latent_pi = ZeroStateDifference(actor.latent_pi, n_states)
    old = actor.mu
    assert isinstance(old, nn.Linear)
    actor.mu = nn.Linear(old.in_features, old.out_features, bias=False)
    return actor


class ZeroOffsetSACPolicy(SACPolicy):
    """SAC's policy with a mean (before squashing) zero at zero error (module notes)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.n_states = _pop_states(kwargs)
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: Any = None) -> SACActor:
        """SB3's actor, its hidden layers differenced and its mean layer without bias."""
        return _zero_offset_sac_actor(super().make_actor(features_extractor), self.n_states)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_states"] = self.n_states
        return data


class ZeroOffsetTD3Policy(TD3Policy):
    """TD3's policy with an actor zero at zero error: ``tanh(g(z) - g(z_0))``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.n_states = _pop_states(kwargs)
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: Any = None) -> TD3Actor:
        """SB3's actor with its layers before the tanh differenced."""
        actor = super().make_actor(features_extractor)
        layers = list(actor.mu)
        assert isinstance(layers[-1], nn.Tanh)
        actor.mu = nn.Sequential(ZeroStateDifference(nn.Sequential(*layers[:-1]),
                                                     self.n_states), nn.Tanh())
        return actor

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_states"] = self.n_states
        return data
