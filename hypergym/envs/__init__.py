"""Gymnasium environments: specifications over the LTV plants of :mod:`hypergym.models`.

One generic scalar env, :class:`~hypergym.envs.ltv_env.LTVEnv`, and one native vector env,
:class:`~hypergym.envs.ltv_vector.LTVVectorEnv`, both over the batched core of
:mod:`hypergym.envs.core`; each registered id is a specification (:mod:`hypergym.envs.spec`):

* :class:`ReentryPitchEnv` (``hypergym/ReentryPitch-v0``) and :class:`ReentryPitchVectorEnv`;
* :class:`MinorCircleLongitudinalEnv`, :class:`MinorCircleLateralEnv` and the coupled
  :class:`MinorCircleEnv` (``hypergym/MinorCircleLongitudinal-v0``,
  ``hypergym/MinorCircleLateral-v0``, ``hypergym/MinorCircle-v0``) and their native vector envs
  :class:`MinorCircleLongitudinalVectorEnv`, :class:`MinorCircleLateralVectorEnv` and
  :class:`MinorCircleVectorEnv`;
* :class:`ReentryLateralEnv` and the coupled :class:`ReentryEnv`
  (``hypergym/ReentryLateral-v0``, ``hypergym/Reentry-v0``: the generic vehicle's entry) and
  :class:`ReentryLateralVectorEnv`, :class:`ReentryVectorEnv`.

``import hypergym`` registers the ids (:mod:`hypergym.envs.registration`); the environment
classes and the cost weights are imported from here lazily, so registering stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

from hypergym.envs.registration import (
    ENV_IDS,
    REENTRY_LATERAL_ID,
    REENTRY_PITCH_ID,
    REENTRY_PITCH_MAX_EPISODE_STEPS,
    register_envs,
)

__all__ = [
    "DEFAULT_Q",
    "DEFAULT_R",
    "ENV_IDS",
    "REENTRY_LATERAL_ID",
    "REENTRY_PITCH_ID",
    "REENTRY_PITCH_MAX_EPISODE_STEPS",
    "MinorCircleEnv",
    "MinorCircleLateralEnv",
    "MinorCircleLateralVectorEnv",
    "MinorCircleLongitudinalEnv",
    "MinorCircleLongitudinalVectorEnv",
    "MinorCircleVectorEnv",
    "ReentryEnv",
    "ReentryLateralEnv",
    "ReentryLateralVectorEnv",
    "ReentryPitchEnv",
    "ReentryPitchVectorEnv",
    "ReentryVectorEnv",
    "register_envs",
]

_LAZY = {
    "DEFAULT_Q": "hypergym.envs.reentry_pitch",
    "DEFAULT_R": "hypergym.envs.reentry_pitch",
    "MinorCircleEnv": "hypergym.envs.minor_circle",
    "MinorCircleLateralEnv": "hypergym.envs.minor_circle",
    "MinorCircleLongitudinalEnv": "hypergym.envs.minor_circle",
    "MinorCircleLateralVectorEnv": "hypergym.envs.minor_circle",
    "MinorCircleLongitudinalVectorEnv": "hypergym.envs.minor_circle",
    "MinorCircleVectorEnv": "hypergym.envs.minor_circle",
    "ReentryEnv": "hypergym.envs.reentry_lateral",
    "ReentryLateralEnv": "hypergym.envs.reentry_lateral",
    "ReentryVectorEnv": "hypergym.envs.reentry_lateral",
    "ReentryLateralVectorEnv": "hypergym.envs.reentry_lateral",
    "ReentryPitchEnv": "hypergym.envs.reentry_pitch",
    "ReentryPitchVectorEnv": "hypergym.envs.reentry_pitch",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
