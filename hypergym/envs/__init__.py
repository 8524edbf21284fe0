"""Gymnasium environments: thin shells over the LTV pitch model (spaces, reward, termination).

* :class:`ReentryPitchEnv` (``hypergym/ReentryPitch-v0``) and its native vector env
  :class:`ReentryPitchVectorEnv`, both over the batched physics core of
  :mod:`hypergym.envs.core`.

``import hypergym`` registers the ids (:mod:`hypergym.envs.registration`); the environment
classes and the cost weights are imported from here lazily, so registering stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

from hypergym.envs.registration import (
    ENV_IDS,
    REENTRY_PITCH_ID,
    REENTRY_PITCH_MAX_EPISODE_STEPS,
    register_envs,
)

__all__ = [
    "DEFAULT_Q",
    "DEFAULT_R",
    "ENV_IDS",
    "REENTRY_PITCH_ID",
    "REENTRY_PITCH_MAX_EPISODE_STEPS",
    "ReentryPitchEnv",
    "ReentryPitchVectorEnv",
    "register_envs",
]

_LAZY = {
    "DEFAULT_Q": "hypergym.envs.config",
    "DEFAULT_R": "hypergym.envs.config",
    "ReentryPitchEnv": "hypergym.envs.reentry_pitch",
    "ReentryPitchVectorEnv": "hypergym.envs.vector",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
