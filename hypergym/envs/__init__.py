"""Gymnasium environments: thin shells over the LTV pitch model (spaces, reward, termination).

* :class:`ReentryPitchEnv` (``hypergym/ReentryPitch-v0``) and its native vector env
  :class:`ReentryPitchVectorEnv`, both over the batched physics core of
  :mod:`hypergym.envs.core`.
* :class:`MinorCircleLongitudinalEnv`, :class:`MinorCircleLateralEnv` and the coupled
  :class:`MinorCircleEnv` (``hypergym/MinorCircleLongitudinal-v0``,
  ``hypergym/MinorCircleLateral-v0``, ``hypergym/MinorCircle-v0``) and their native vector envs
  :class:`MinorCircleLongitudinalVectorEnv`, :class:`MinorCircleLateralVectorEnv` and
  :class:`MinorCircleVectorEnv`, all over the n-state batched core of
  :mod:`hypergym.envs.ltv_core`.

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
    "MinorCircleEnv",
    "MinorCircleLateralEnv",
    "MinorCircleLateralVectorEnv",
    "MinorCircleLongitudinalEnv",
    "MinorCircleLongitudinalVectorEnv",
    "MinorCircleVectorEnv",
    "ReentryPitchEnv",
    "ReentryPitchVectorEnv",
    "register_envs",
]

_LAZY = {
    "DEFAULT_Q": "hypergym.envs.config",
    "DEFAULT_R": "hypergym.envs.config",
    "MinorCircleEnv": "hypergym.envs.minor_circle",
    "MinorCircleLateralEnv": "hypergym.envs.minor_circle",
    "MinorCircleLongitudinalEnv": "hypergym.envs.minor_circle",
    "MinorCircleLateralVectorEnv": "hypergym.envs.minor_circle_vector",
    "MinorCircleLongitudinalVectorEnv": "hypergym.envs.minor_circle_vector",
    "MinorCircleVectorEnv": "hypergym.envs.minor_circle_vector",
    "ReentryPitchEnv": "hypergym.envs.reentry_pitch",
    "ReentryPitchVectorEnv": "hypergym.envs.vector",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
